// Quadric-error decimation (M. Garland, P. Heckbert, "Surface simplification
// using quadric error metrics", SIGGRAPH 1997) through OpenMesh's decimater,
// with the boundary-preserving constraint planes of section 6.1 of that paper.
// The one C++ adapter to OpenMesh::Decimater, behind wss_decimate.
#include "wss_codec.h"

// OpenMesh's property arrays push_back default-constructed VectorT values,
// which are uninitialised by design (they are written right after); gcc sees
// through the inlining and warns inside the library's headers.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
// QuadricT needs the vector traits the mesh headers bring in.
#include <OpenMesh/Core/Geometry/QuadricT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

namespace {

struct DecTraits : public OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
    typedef OpenMesh::Vec3d Normal;
    VertexAttributes(OpenMesh::Attributes::Status);
    EdgeAttributes(OpenMesh::Attributes::Status);
    FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
};
typedef OpenMesh::TriMesh_ArrayKernelT<DecTraits> DecMesh;
typedef OpenMesh::Geometry::QuadricT<double> Quadric;

// Weight of a boundary constraint plane relative to the face quadrics. Face
// quadrics are weighted by area and boundary planes by squared edge length, so
// both are length^4; a large factor makes sliding a boundary vertex off the
// boundary line expensive, while sliding along a straight boundary stays free.
const double kBoundaryWeight = 100.0;

// ModQuadricT plus, for every boundary edge, the plane through the edge
// perpendicular to its face (Garland-Heckbert 6.1). OpenMesh's module keeps its
// quadrics private, so the boundary planes live in a second vertex property
// that is summed in the same way on every collapse.
template <class MeshT>
class ModBoundaryQuadricT : public OpenMesh::Decimater::ModQuadricT<MeshT> {
    typedef OpenMesh::Decimater::ModQuadricT<MeshT> Inner;

  public:
    typedef ModBoundaryQuadricT<MeshT> Self;
    typedef OpenMesh::Decimater::ModHandleT<Self> Handle;
    typedef typename Inner::CollapseInfo CollapseInfo;

    explicit ModBoundaryQuadricT(MeshT &mesh) : Inner(mesh) { mesh.add_property(bq_); }
    ~ModBoundaryQuadricT() override { this->mesh().remove_property(bq_); }

    const std::string &name() const override
    {
        static const std::string n("BoundaryQuadric");
        return n;
    }

    void initialize() override
    {
        Inner::initialize();
        MeshT &m = this->mesh();
        for (auto v : m.vertices())
            m.property(bq_, v).clear();
        for (auto h : m.halfedges()) {
            if (!m.is_boundary(h))
                continue;
            // h runs along the hole; its opposite belongs to the face.
            auto inner = m.opposite_halfedge_handle(h);
            auto f = m.face_handle(inner);
            OpenMesh::Vec3d p = m.point(m.from_vertex_handle(h));
            OpenMesh::Vec3d q = m.point(m.to_vertex_handle(h));
            OpenMesh::Vec3d e = q - p;
            OpenMesh::Vec3d n = m.calc_face_normal(f);
            OpenMesh::Vec3d c = e % n;
            double len = c.norm();
            if (!(len > 0.0))
                continue;
            c /= len;
            Quadric plane(c[0], c[1], c[2], -(c | p));
            plane *= kBoundaryWeight * e.sqrnorm();
            m.property(bq_, m.from_vertex_handle(h)) += plane;
            m.property(bq_, m.to_vertex_handle(h)) += plane;
        }
        // Interior edges where the surface folds back (the rims of thin parts
        // such as ears and fingers) get the same perpendicular planes. Plain
        // quadrics are blind to a thin sheet: its front and back planes both
        // contain the sheet, so pulling the rim inwards costs nothing and the
        // part shrinks out of the base, where no remesh can find it again.
        for (auto h : m.halfedges()) {
            if (m.is_boundary(h) || m.is_boundary(m.opposite_halfedge_handle(h)))
                continue;
            const auto f = m.face_handle(h), g = m.face_handle(m.opposite_halfedge_handle(h));
            const OpenMesh::Vec3d nf = m.calc_face_normal(f), ng = m.calc_face_normal(g);
            if ((nf | ng) > -0.1)
                continue; /* the surface turns by less than ~96 degrees: no thin rim */
            const OpenMesh::Vec3d p = m.point(m.from_vertex_handle(h));
            const OpenMesh::Vec3d e = m.point(m.to_vertex_handle(h)) - p;
            OpenMesh::Vec3d c = e % nf;
            const double len = c.norm();
            if (!(len > 0.0))
                continue;
            c /= len;
            Quadric plane(c[0], c[1], c[2], -(c | p));
            plane *= kBoundaryWeight * e.sqrnorm();
            m.property(bq_, m.from_vertex_handle(h)) += plane;
            m.property(bq_, m.to_vertex_handle(h)) += plane;
        }
    }

    float collapse_priority(const CollapseInfo &ci) override
    {
        float err = Inner::collapse_priority(ci);
        if (err < 0.0f)
            return err;
        Quadric q = this->mesh().property(bq_, ci.v0);
        q += this->mesh().property(bq_, ci.v1);
        return float(double(err) + q(ci.p1));
    }

    void postprocess_collapse(const CollapseInfo &ci) override
    {
        Inner::postprocess_collapse(ci);
        this->mesh().property(bq_, ci.v1) += this->mesh().property(bq_, ci.v0);
    }

  private:
    OpenMesh::VPropHandleT<Quadric> bq_;
};

typedef OpenMesh::Decimater::DecimaterT<DecMesh> Decimater;
typedef ModBoundaryQuadricT<DecMesh>::Handle HQuadric;
typedef OpenMesh::Decimater::ModNormalFlippingT<DecMesh>::Handle HNormalFlip;
typedef OpenMesh::Decimater::ModAspectRatioT<DecMesh>::Handle HAspect;

// Strict first, relaxed only if decimation stalls far above the target. On
// meshes with thin features or already poor triangles the strict limits can
// leave no legal collapse; then the target matters more than the last degrees
// of normal change, and 90 degrees still refuses every real flip. The aspect
// module always allows a collapse that improves the worst triangle around it.
struct Stage {
    double max_normal_deg;  // largest face-normal change of one collapse
    float max_aspect;       // longest edge over height allowed for new triangles
};
const Stage kStages[] = {
    {35.0, 5.0f},
    {50.0, 10.0f},
    {70.0, 25.0f},
    {90.0, 1e6f},
};
// Accept the result of a stage when it is within this factor of the target.
const double kStallFactor = 1.3;

void set_err(char *err, size_t errlen, const char *fmt, ...)
{
    if (!err || errlen == 0)
        return;
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

int build_mesh(const WssMesh *in, DecMesh &mesh, char *err, size_t errlen)
{
    std::vector<DecMesh::VertexHandle> vh((size_t)in->nv);
    for (int32_t v = 0; v < in->nv; v++) {
        const double *p = in->pos + 3 * (size_t)v;
        vh[(size_t)v] = mesh.add_vertex(DecMesh::Point(p[0], p[1], p[2]));
    }
    for (int32_t f = 0; f < in->nf; f++) {
        const int32_t *t = in->tri + 3 * (size_t)f;
        for (int k = 0; k < 3; k++) {
            if (t[k] < 0 || t[k] >= in->nv) {
                set_err(err, errlen, "decimate: face %d refers to vertex %d of %d", f, t[k],
                        in->nv);
                return WSS_ERR_INDEX;
            }
        }
        auto fh = mesh.add_face(vh[(size_t)t[0]], vh[(size_t)t[1]], vh[(size_t)t[2]]);
        // The input was validated manifold; OpenMesh refusing a face means it
        // was not, and decimating a partial mesh would change its topology.
        if (!fh.is_valid()) {
            set_err(err, errlen, "decimate: face %d (%d %d %d) is not manifold with the others",
                    f, t[0], t[1], t[2]);
            return WSS_ERR_NONMANIFOLD_EDGE;
        }
    }
    return 0;
}

// Copies the live faces and the vertices they use into a fresh WssMesh.
int extract(DecMesh &mesh, WssMesh *out)
{
    // Used vertices keep their relative order, so a mesh that needed no
    // collapse comes back exactly as it went in.
    std::vector<int32_t> remap(mesh.n_vertices(), -1);
    int32_t nv = 0, nf = 0;
    for (auto f : mesh.faces()) {
        nf++;
        for (auto v : mesh.fv_range(f))
            remap[(size_t)v.idx()] = 0;
    }
    for (auto &r : remap)
        if (r == 0)
            r = nv++;
    int ret = wss_mesh_alloc(out, nv, nf);
    if (ret)
        return ret;
    for (auto v : mesh.vertices()) {
        int32_t r = remap[(size_t)v.idx()];
        if (r < 0)
            continue;
        const DecMesh::Point &p = mesh.point(v);
        for (int k = 0; k < 3; k++)
            out->pos[3 * (size_t)r + (size_t)k] = p[k];
    }
    int32_t *t = out->tri;
    for (auto f : mesh.faces())
        for (auto v : mesh.fv_range(f))
            *t++ = remap[(size_t)v.idx()];
    return 0;
}

int decimate(const WssMesh *in, int32_t target, WssMesh *out, char *err, size_t errlen)
{
    DecMesh mesh;
    int ret = build_mesh(in, mesh, err, errlen);
    if (ret)
        return ret;
    if (target < in->nf) {
        mesh.request_face_normals();
        mesh.update_face_normals();
        Decimater dec(mesh);
        HQuadric hq;
        HNormalFlip hn;
        HAspect ha;
        dec.add(hq);
        dec.add(hn);
        dec.add(ha);
        dec.module(hq).unset_max_err();
        if (!dec.initialize()) {
            set_err(err, errlen, "decimate: OpenMesh's decimater did not initialise");
            return WSS_ERR_INVAL;
        }
        for (const Stage &s : kStages) {
            dec.module(hn).set_max_normal_deviation(s.max_normal_deg);
            dec.module(ha).set_aspect_ratio(s.max_aspect);
            dec.decimate_to_faces(0, (size_t)target);
            // decimate_to_faces counts deleted faces until they are collected.
            mesh.garbage_collection();
            if ((double)mesh.n_faces() <= kStallFactor * (double)target)
                break;
        }
    }
    mesh.garbage_collection();
    return extract(mesh, out);
}

} // namespace

extern "C" int wss_decimate(const WssMesh *in, int32_t target_faces, WssMesh *out, char *err,
                            size_t errlen)
{
    if (!in || !out || !in->pos || !in->tri || in->nv <= 0 || in->nf <= 0 || target_faces < 1) {
        set_err(err, errlen, "decimate: bad argument");
        return WSS_ERR_INVAL;
    }
    WssMesh res = {0, 0, nullptr, nullptr};
    int ret;
    try {
        ret = decimate(in, target_faces, &res, err, errlen);
    } catch (const std::bad_alloc &) {
        set_err(err, errlen, "decimate: out of memory");
        ret = WSS_ERR_NOMEM;
    } catch (const std::exception &e) {
        set_err(err, errlen, "decimate: %s", e.what());
        ret = WSS_ERR_INVAL;
    } catch (...) {
        set_err(err, errlen, "decimate: unexpected failure in OpenMesh");
        ret = WSS_ERR_INVAL;
    }
    if (ret) {
        wss_mesh_free(&res);
        return ret;
    }
    *out = res;
    return 0;
}
