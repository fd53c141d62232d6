// The adapter to OpenSubdiv (Far: TopologyRefiner, PrimvarRefiner), the
// reference the codec's integer Loop synthesis is held against.
#include "osd_ref.h"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <vector>

using namespace OpenSubdiv;

namespace {

struct Point {
    double x[3];
    void Clear(void * = nullptr) { x[0] = x[1] = x[2] = 0.0; }
    void AddWithWeight(Point const &p, double w)
    {
        x[0] += w * p.x[0];
        x[1] += w * p.x[1];
        x[2] += w * p.x[2];
    }
};

Far::TopologyRefiner *make_refiner(const int32_t *tri, int32_t nf, int32_t nv)
{
    std::vector<int> per_face(static_cast<size_t>(nf), 3);
    Far::TopologyDescriptor desc;
    desc.numVertices = nv;
    desc.numFaces = nf;
    desc.numVertsPerFace = per_face.data();
    desc.vertIndicesPerFace = reinterpret_cast<const Far::Index *>(tri);
    Sdc::Options opts;
    opts.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
    using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
    return Factory::Create(desc, Factory::Options(Sdc::SCHEME_LOOP, opts));
}

double ms_since(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

struct WssOsdRef {
    std::unique_ptr<Far::TopologyRefiner> refiner;
    std::vector<std::vector<Point>> pos;
};

extern "C" WssOsdRef *wss_osd_refine(const int32_t *tri, int32_t nf, int32_t nv, const double *pos,
                                     int levels)
{
    try {
        auto r = std::make_unique<WssOsdRef>();
        r->refiner.reset(make_refiner(tri, nf, nv));
        if (!r->refiner)
            return nullptr;
        Far::TopologyRefiner::UniformOptions uo(levels);
        uo.fullTopologyInLastLevel = true; // Limit() needs the last level's full topology
        r->refiner->RefineUniform(uo);
        r->pos.resize(static_cast<size_t>(levels) + 1);
        r->pos[0].resize(static_cast<size_t>(nv));
        for (int32_t v = 0; v < nv; v++)
            for (int k = 0; k < 3; k++)
                r->pos[0][v].x[k] = pos[3 * static_cast<size_t>(v) + k];
        Far::PrimvarRefinerReal<double> primvar(*r->refiner);
        for (int j = 1; j <= levels; j++) {
            r->pos[j].resize(static_cast<size_t>(r->refiner->GetLevel(j).GetNumVertices()));
            Point *src = r->pos[j - 1].data(), *dst = r->pos[j].data();
            primvar.Interpolate(j, src, dst);
        }
        return r.release();
    } catch (const std::exception &e) {
        std::fprintf(stderr, "OpenSubdiv: %s\n", e.what());
        return nullptr;
    }
}

extern "C" void wss_osd_free(WssOsdRef *r)
{
    delete r;
}

extern "C" int32_t wss_osd_vertex_count(const WssOsdRef *r, int level)
{
    return r->refiner->GetLevel(level).GetNumVertices();
}

extern "C" const double *wss_osd_positions(const WssOsdRef *r, int level)
{
    return r->pos[static_cast<size_t>(level)][0].x;
}

extern "C" int32_t wss_osd_vertex_child(const WssOsdRef *r, int level, int32_t v)
{
    return r->refiner->GetLevel(level).GetVertexChildVertex(v);
}

extern "C" int32_t wss_osd_edge_child(const WssOsdRef *r, int level, int32_t a, int32_t b)
{
    const Far::TopologyLevel &l = r->refiner->GetLevel(level);
    const Far::Index e = l.FindEdge(a, b);
    return Far::IndexIsValid(e) ? l.GetEdgeChildVertex(e) : -1;
}

extern "C" int wss_osd_limit(const WssOsdRef *r, double *out)
{
    try {
        const size_t last = r->pos.size() - 1;
        std::vector<Point> lim(r->pos[last].size());
        Far::PrimvarRefinerReal<double> primvar(*r->refiner);
        const Point *src = r->pos[last].data();
        Point *dst = lim.data();
        primvar.Limit(src, dst);
        for (size_t v = 0; v < lim.size(); v++)
            for (int k = 0; k < 3; k++)
                out[3 * v + k] = lim[v].x[k];
        return 0;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "OpenSubdiv: %s\n", e.what());
        return -1;
    }
}

extern "C" int wss_osd_time(const int32_t *tri, int32_t nf, int32_t nv, const double *pos,
                            int levels, int repeats, double *topology_ms, double *interpolate_ms,
                            int64_t *faces)
{
    try {
        std::vector<double> topo, interp;
        for (int rep = 0; rep < repeats; rep++) {
            auto t0 = std::chrono::steady_clock::now();
            std::unique_ptr<Far::TopologyRefiner> refiner(make_refiner(tri, nf, nv));
            if (!refiner)
                return -1;
            refiner->RefineUniform(Far::TopologyRefiner::UniformOptions(levels));
            topo.push_back(ms_since(t0));

            std::vector<Point> buf(static_cast<size_t>(refiner->GetNumVerticesTotal()));
            for (int32_t v = 0; v < nv; v++)
                for (int k = 0; k < 3; k++)
                    buf[v].x[k] = pos[3 * static_cast<size_t>(v) + k];
            Far::PrimvarRefinerReal<double> primvar(*refiner);
            t0 = std::chrono::steady_clock::now();
            Point *src = buf.data();
            for (int j = 1; j <= levels; j++) {
                Point *dst = src + refiner->GetLevel(j - 1).GetNumVertices();
                primvar.Interpolate(j, src, dst);
                src = dst;
            }
            interp.push_back(ms_since(t0));
            *faces = refiner->GetLevel(levels).GetNumFaces();
        }
        std::sort(topo.begin(), topo.end());
        std::sort(interp.begin(), interp.end());
        *topology_ms = topo[topo.size() / 2];
        *interpolate_ms = interp[interp.size() / 2];
        return 0;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "OpenSubdiv: %s\n", e.what());
        return -1;
    }
}
