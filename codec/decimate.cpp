// Quadric-error decimation (M. Garland, P. Heckbert, "Surface simplification
// using quadric error metrics", SIGGRAPH 1997) through OpenMesh's decimater,
// with the boundary-preserving constraint planes of section 6.1 of that paper,
// the original vertices tracked to the faces that hold them (Klein, Liebich,
// Strasser, "Mesh reduction with error control", Visualization 1996): no
// face may turn over above them, and their one-sided Hausdorff distance picks
// the size of a bounded base; and a face floor per connected component. The
// one C++ adapter to OpenMesh::Decimater, behind wss_decimate and
// wss_decimate_bounded.
#include "wss_codec.h"
#include "decimate.h"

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

#include <algorithm>
#include <cfloat>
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

// Squared distance from p to triangle (a, b, c): the Voronoi regions of the
// corners, the sides, then the inside (Ericson, "Real-Time Collision
// Detection", 2005, section 5.1.5); a zero-area triangle is its three sides.
double seg_dist2(const OpenMesh::Vec3d &p, const OpenMesh::Vec3d &a, const OpenMesh::Vec3d &b)
{
    const OpenMesh::Vec3d ab = b - a;
    const double l2 = ab.sqrnorm();
    double t = l2 > 0.0 ? ((p - a) | ab) / l2 : 0.0;
    t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
    return (p - (a + ab * t)).sqrnorm();
}

double tri_dist2(const OpenMesh::Vec3d &p, const OpenMesh::Vec3d &a, const OpenMesh::Vec3d &b,
                 const OpenMesh::Vec3d &c)
{
    const OpenMesh::Vec3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab | ap, d2 = ac | ap;
    if (d1 <= 0.0 && d2 <= 0.0)
        return ap.sqrnorm();
    const OpenMesh::Vec3d bp = p - b;
    const double d3 = ab | bp, d4 = ac | bp;
    if (d3 >= 0.0 && d4 <= d3)
        return bp.sqrnorm();
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
        return (p - (a + ab * (d1 / (d1 - d3)))).sqrnorm();
    const OpenMesh::Vec3d cp = p - c;
    const double d5 = ab | cp, d6 = ac | cp;
    if (d6 >= 0.0 && d5 <= d6)
        return cp.sqrnorm();
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
        return (p - (a + ac * (d2 / (d2 - d6)))).sqrnorm();
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
        return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).sqrnorm();
    const double sum = va + vb + vc;
    if (!(sum > 0.0))
        return std::min(seg_dist2(p, a, b), std::min(seg_dist2(p, b, c), seg_dist2(p, c, a)));
    return (p - (a + ab * (vb / sum) + ac * (vc / sum))).sqrnorm();
}

// Where the original vertices went (after Klein, Liebich and Strasser 1996):
// every original vertex removed so far belongs to the face of the current
// mesh nearest to it, which gives the one-sided Hausdorff distance of the
// decimation at any time (max_distance) for the bounded mode's error curve.
// A collapse is legal only when each point of the faces around the vertex
// that goes, and that vertex itself, has a replacing face within the
// tolerance (unbounded unless set) that does not face away from the point's
// original normal: a face turned over above the original is refused even
// when each single collapse turns its normal by less than the flip limit.
// Each face's farthest point and the removed vertex are tested first, so
// refused collapses are refused after a few distances.
template <class MeshT>
class ModVertexDistanceT : public OpenMesh::Decimater::ModBaseT<MeshT> {
  public:
    DECIMATING_MODULE(ModVertexDistanceT, MeshT, VertexDistance);
    typedef OpenMesh::Vec3d Vec;

    explicit ModVertexDistanceT(MeshT &mesh) : Base(mesh, true)
    {
        mesh.add_property(pts_);
        mesh.add_property(worst_);
        mesh.add_property(worst_d2_);
        mesh.add_property(normal_);
    }
    ~ModVertexDistanceT() override
    {
        this->mesh().remove_property(pts_);
        this->mesh().remove_property(worst_);
        this->mesh().remove_property(worst_d2_);
        this->mesh().remove_property(normal_);
    }

    void set_tolerance(double tol) { tol2_ = tol * tol; }

    // The largest distance from a removed vertex to the face holding it.
    double max_distance()
    {
        const MeshT &m = this->mesh();
        double d2 = 0.0;
        for (auto f : m.faces())
            d2 = std::max(d2, m.property(worst_d2_, f));
        return std::sqrt(d2);
    }

    void initialize() override
    {
        MeshT &m = this->mesh();
        pool_.clear();
        pool_normal_.clear();
        for (auto f : m.faces()) {
            m.property(pts_, f).clear();
            m.property(worst_, f) = -1;
            m.property(worst_d2_, f) = 0.0;
        }
        // The original's area-weighted vertex normals (unnormalised face
        // normals summed), kept with each vertex through the collapses.
        for (auto v : m.vertices()) {
            Vec n(0.0, 0.0, 0.0);
            for (auto h : m.voh_range(v)) {
                if (m.is_boundary(h))
                    continue;
                const Vec a = m.point(v), b = m.point(m.to_vertex_handle(h)),
                          c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
                n += (b - a) % (c - a);
            }
            const double len = n.norm();
            m.property(normal_, v) = len > 0.0 ? n / len : n;
        }
    }

    float collapse_priority(const CollapseInfo &ci) override
    {
        MeshT &m = this->mesh();
        // The faces that replace those around v0: v0's other faces with v0 at p1.
        tris_.clear();
        tri_normals_.clear();
        for (auto f : m.vf_range(ci.v0)) {
            if (f == ci.fl || f == ci.fr)
                continue;
            for (auto v : m.fv_range(f))
                tris_.push_back(v == ci.v0 ? ci.p1 : m.point(v));
            const size_t t = tris_.size() - 3;
            Vec n = (tris_[t + 1] - tris_[t]) % (tris_[t + 2] - tris_[t]);
            const double len = n.norm();
            tri_normals_.push_back(len > 0.0 ? n / len : n);
        }
        if (!near(ci.p0, m.property(normal_, ci.v0)))
            return float(Base::ILLEGAL_COLLAPSE);
        for (auto f : m.vf_range(ci.v0)) {
            const int32_t w = m.property(worst_, f);
            if (w >= 0 && !near(pool_[(size_t)w], pool_normal_[(size_t)w]))
                return float(Base::ILLEGAL_COLLAPSE);
        }
        for (auto f : m.vf_range(ci.v0))
            for (int32_t i : m.property(pts_, f))
                if (!near(pool_[(size_t)i], pool_normal_[(size_t)i]))
                    return float(Base::ILLEGAL_COLLAPSE);
        return float(Base::LEGAL_COLLAPSE);
    }

    // Takes the points of the faces around v0, which are all the collapse
    // changes; postprocess_collapse hands them, and v0 itself, to the nearest
    // of the faces that keep their place with v1 for v0. Points never move to
    // faces of vertices outside v0's ring, whose legality the decimater's
    // heap holds without a new test.
    void preprocess_collapse(const CollapseInfo &ci) override
    {
        MeshT &m = this->mesh();
        moved_.clear();
        faces_.clear();
        for (auto f : m.vf_range(ci.v0)) {
            take(f);
            if (f != ci.fl && f != ci.fr)
                faces_.push_back(f);
        }
    }

    void postprocess_collapse(const CollapseInfo &ci) override
    {
        MeshT &m = this->mesh();
        if (faces_.empty())
            return;
        moved_.push_back((int32_t)pool_.size());
        pool_.push_back(ci.p0);
        pool_normal_.push_back(m.property(normal_, ci.v0));
        for (int32_t i : moved_) {
            double best = INFINITY;
            size_t bf = 0;
            for (size_t k = 0; k < faces_.size(); k++) {
                auto fv = m.cfv_iter(faces_[k]);
                const Vec &a = m.point(*fv), &b = m.point(*++fv), &c = m.point(*++fv);
                const double d2 = tri_dist2(pool_[(size_t)i], a, b, c);
                if (d2 < best)
                    best = d2, bf = k;
            }
            m.property(pts_, faces_[bf]).push_back(i);
            if (best > m.property(worst_d2_, faces_[bf]) || m.property(worst_, faces_[bf]) < 0) {
                m.property(worst_d2_, faces_[bf]) = best;
                m.property(worst_, faces_[bf]) = i;
            }
        }
    }

  private:
    // A replacing face within the tolerance of p that does not face away
    // from the original's normal n there: a surface that passes near a point
    // but turned over (a pleat, the far side of a flattened part) does not
    // represent it.
    bool near(const Vec &p, const Vec &n) const
    {
        for (size_t t = 0; t + 2 < tris_.size(); t += 3)
            if ((tri_normals_[t / 3] | n) >= kMinCos &&
                tri_dist2(p, tris_[t], tris_[t + 1], tris_[t + 2]) <= tol2_)
                return true;
        return false;
    }

    void take(typename MeshT::FaceHandle f)
    {
        std::vector<int32_t> &p = this->mesh().property(pts_, f);
        moved_.insert(moved_.end(), p.begin(), p.end());
        p.clear();
        this->mesh().property(worst_, f) = -1;
        this->mesh().property(worst_d2_, f) = 0.0;
    }

    // Cosine between a replacing face and the original vertex normal below
    // which the face does not count as near: about 107 degrees, past the
    // sideways normals of a thin part's rim.
    static constexpr double kMinCos = -0.3;
    double tol2_ = INFINITY;
    std::vector<Vec> pool_;  // removed vertices' positions, by point id
    std::vector<Vec> pool_normal_; // and their original normals
    std::vector<Vec> tri_normals_; // unit normals of the replacing faces
    std::vector<Vec> tris_;  // corners of the replacing faces, three per face
    std::vector<int32_t> moved_;
    std::vector<typename MeshT::FaceHandle> faces_;
    OpenMesh::FPropHandleT<std::vector<int32_t>> pts_; // point ids held by a face
    OpenMesh::FPropHandleT<int32_t> worst_;            // the farthest of them, -1: none
    OpenMesh::FPropHandleT<double> worst_d2_;          // its squared distance
    OpenMesh::VPropHandleT<Vec> normal_;               // a vertex's original unit normal
};

// Refuses a collapse that would take a connected component below its floor of
// faces. Quadric costs scale with area, so a small separate part (a bone of a
// skeleton, a screw of an assembly) is all cheap collapses and would otherwise
// shrink to a tetrahedron or less while the big part keeps its faces; the base
// then lacks the part and no remesh over it can find it again. Collapses never
// join components, so a per-vertex component label stays valid throughout.
template <class MeshT>
class ModComponentFloorT : public OpenMesh::Decimater::ModBaseT<MeshT> {
  public:
    DECIMATING_MODULE(ModComponentFloorT, MeshT, ComponentFloor);

    explicit ModComponentFloorT(MeshT &mesh) : Base(mesh, true) { mesh.add_property(comp_); }
    ~ModComponentFloorT() override { this->mesh().remove_property(comp_); }

    // Labels the components and sets each floor: min(faces, max(kMinFaces,
    // kAreaShare * target * area share)). target: the face count aimed at.
    void set_floors(int32_t target)
    {
        MeshT &m = this->mesh();
        const size_t nv = m.n_vertices();
        std::vector<int32_t> parent(nv);
        for (size_t i = 0; i < nv; i++)
            parent[i] = (int32_t)i;
        auto find = [&parent](int32_t x) {
            while (parent[(size_t)x] != x) {
                parent[(size_t)x] = parent[(size_t)parent[(size_t)x]];
                x = parent[(size_t)x];
            }
            return x;
        };
        for (auto f : m.faces()) {
            int32_t first = -1;
            for (auto v : m.fv_range(f)) {
                if (first < 0) {
                    first = v.idx();
                    continue;
                }
                const int32_t a = find(first), b = find(v.idx());
                if (a != b)
                    parent[(size_t)std::max(a, b)] = std::min(a, b);
            }
        }
        std::vector<int32_t> label(nv, -1);
        int32_t nc = 0;
        for (auto v : m.vertices()) {
            const int32_t r = find(v.idx());
            if (label[(size_t)r] < 0)
                label[(size_t)r] = nc++;
            m.property(comp_, v) = label[(size_t)r];
        }
        faces_.assign((size_t)nc, 0);
        floor_.assign((size_t)nc, 0);
        locked_.assign((size_t)nc, 0);
        std::vector<double> area((size_t)nc, 0.0);
        double total = 0.0;
        for (auto f : m.faces()) {
            const int32_t c = m.property(comp_, *m.fv_begin(f));
            faces_[(size_t)c]++;
            const double a = m.calc_face_area(f);
            area[(size_t)c] += a;
            total += a;
        }
        for (int32_t c = 0; c < nc; c++) {
            const double share = total > 0.0 ? area[(size_t)c] / total : 0.0;
            const int64_t want = std::max<int64_t>(kMinFaces, (int64_t)(kAreaShare * target * share));
            floor_[(size_t)c] = std::min<int64_t>(faces_[(size_t)c], want);
            lock_if_full(c);
        }
    }

    float collapse_priority(const CollapseInfo &ci) override
    {
        const int32_t c = this->mesh().property(comp_, ci.v0);
        const int64_t removed = (ci.fl.is_valid() ? 1 : 0) + (ci.fr.is_valid() ? 1 : 0);
        return faces_[(size_t)c] - removed < floor_[(size_t)c] ? float(Base::ILLEGAL_COLLAPSE)
                                                               : float(Base::LEGAL_COLLAPSE);
    }

    void postprocess_collapse(const CollapseInfo &ci) override
    {
        const int32_t c = this->mesh().property(comp_, ci.v1);
        faces_[(size_t)c] -= (ci.fl.is_valid() ? 1 : 0) + (ci.fr.is_valid() ? 1 : 0);
        lock_if_full(c);
    }

  private:
    // The decimater's heap keeps collapses it tested before this component
    // shrank and only tests whether a vertex is locked when it takes one, so
    // a component at its floor has its vertices locked.
    void lock_if_full(int32_t c)
    {
        if (locked_[(size_t)c] || faces_[(size_t)c] >= floor_[(size_t)c] + 2)
            return;
        MeshT &m = this->mesh();
        for (auto v : m.vertices())
            if (m.property(comp_, v) == c)
                m.status(v).set_locked(true);
        locked_[(size_t)c] = 1;
    }

    // Twenty faces is an icosahedron: a closed part keeps a volume and its
    // place; half the target shared by area lets larger parts keep more.
    static constexpr int64_t kMinFaces = 20;
    static constexpr double kAreaShare = 0.5;
    OpenMesh::VPropHandleT<int32_t> comp_;
    std::vector<int64_t> faces_, floor_;
    std::vector<char> locked_;
};

typedef OpenMesh::Decimater::DecimaterT<DecMesh> Decimater;
typedef ModBoundaryQuadricT<DecMesh>::Handle HQuadric;
typedef OpenMesh::Decimater::ModNormalFlippingT<DecMesh>::Handle HNormalFlip;
typedef OpenMesh::Decimater::ModAspectRatioT<DecMesh>::Handle HAspect;
typedef ModVertexDistanceT<DecMesh>::Handle HDistance;
typedef ModComponentFloorT<DecMesh>::Handle HFloor;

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

// Bounded mode walks the error curve downwards: from the ceiling, face
// counts shrink by kCurveStep while the vertices removed stay within the
// bound, and the last mesh that held it is the result. The quadric order of
// the collapses is the same as for a plain target; the bound only chooses
// where to stop. (Refusing collapses by a distance bound while decimating, a
// tolerance raised step by step, spreads the error evenly instead, which
// measured worse: thin slabs and fingers lost their rims.)
const double kCurveStep = 7.0 / 8.0;

struct Plan {
    int32_t target;  // faces to reach (bounded mode: the fewest faces)
    int32_t ceiling; // bounded mode: the most faces; 0: plain target
    double bound;    // bounded mode: the one-sided distance to hold, share of the diagonal
    const uint8_t *keep; // original vertices never removed (may be NULL)
};

double diagonal(const DecMesh &mesh)
{
    OpenMesh::Vec3d lo(DBL_MAX, DBL_MAX, DBL_MAX), hi(-DBL_MAX, -DBL_MAX, -DBL_MAX);
    for (auto v : mesh.vertices()) {
        lo.minimize(mesh.point(v));
        hi.maximize(mesh.point(v));
    }
    return (hi - lo).norm();
}

// held: the largest distance from a removed vertex to the result's face that
// holds it, as a share of the diagonal (an upper bound of the one-sided
// Hausdorff distance from the original's vertices).
int decimate(const WssMesh *in, const Plan &plan, WssMesh *out, double *held, char *err,
             size_t errlen)
{
    DecMesh mesh;
    int ret = build_mesh(in, mesh, err, errlen);
    if (ret)
        return ret;
    *held = 0.0;
    const int32_t first = plan.ceiling > 0 ? plan.ceiling : plan.target;
    if (first >= in->nf && plan.target >= in->nf)
        return extract(mesh, out);
    mesh.request_face_normals();
    mesh.update_face_normals();
    // A locked vertex is never the one a halfedge collapse removes
    // (BaseDecimaterT::is_collapse_legal), and a halfedge collapse keeps the
    // other vertex where it is: kept vertices stay at their original places.
    if (plan.keep)
        for (auto v : mesh.vertices())
            if (plan.keep[v.idx()])
                mesh.status(v).set_locked(true);
    const double diag = diagonal(mesh);
    const double scale = diag > 0.0 ? 1.0 / diag : 0.0;
    Decimater dec(mesh);
    HQuadric hq;
    HNormalFlip hn;
    HAspect ha;
    HDistance hd;
    HFloor hf;
    dec.add(hq);
    dec.add(hn);
    dec.add(ha);
    dec.add(hf); // cheap and rarely refusing: before the distance test
    dec.add(hd);
    dec.module(hq).unset_max_err();
    dec.module(hf).set_floors(plan.target);
    if (!dec.initialize()) {
        set_err(err, errlen, "decimate: OpenMesh's decimater did not initialise");
        return WSS_ERR_INVAL;
    }
    // Strict limits first; relaxed (for good) when they stall far above goal.
    size_t stage = 0;
    auto run = [&](int32_t goal) {
        int32_t nf = (int32_t)mesh.n_faces();
        for (; stage < sizeof kStages / sizeof kStages[0]; stage++) {
            dec.module(hn).set_max_normal_deviation(kStages[stage].max_normal_deg);
            dec.module(ha).set_aspect_ratio(kStages[stage].max_aspect);
            if (goal < nf)
                dec.decimate_to_faces(0, (size_t)goal);
            // decimate_to_faces counts deleted faces until they are collected.
            mesh.garbage_collection();
            nf = (int32_t)mesh.n_faces();
            if ((double)nf <= kStallFactor * (double)goal)
                break;
        }
        stage = std::min(stage, sizeof kStages / sizeof kStages[0] - 1);
        return nf;
    };
    if (plan.ceiling <= 0) {
        run(plan.target);
        *held = dec.module(hd).max_distance() * scale;
        return extract(mesh, out);
    }
    int32_t nf = run(plan.ceiling);
    double d = dec.module(hd).max_distance() * scale;
    *held = d;
    if ((ret = extract(mesh, out)) != 0 || d > plan.bound)
        return ret; // the ceiling does not hold the bound: the ceiling it is
    while (nf > plan.target) {
        const int32_t goal = std::max(plan.target, (int32_t)(kCurveStep * nf));
        const int32_t got = run(goal);
        if (got >= nf)
            break; // no further collapse is legal
        nf = got;
        d = dec.module(hd).max_distance() * scale;
        if (d > plan.bound)
            break;
        WssMesh next = {0, 0, nullptr, nullptr};
        if ((ret = extract(mesh, &next)) != 0)
            return ret;
        wss_mesh_free(out);
        *out = next;
        *held = d;
    }
    return 0;
}

int guarded(const WssMesh *in, const Plan &plan, WssMesh *out, double *held, char *err,
            size_t errlen)
{
    WssMesh res = {0, 0, nullptr, nullptr};
    int ret;
    try {
        ret = decimate(in, plan, &res, held, err, errlen);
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

} // namespace

extern "C" int wss_decimate(const WssMesh *in, int32_t target_faces, WssMesh *out, char *err,
                            size_t errlen)
{
    if (!in || !out || !in->pos || !in->tri || in->nv <= 0 || in->nf <= 0 || target_faces < 1) {
        set_err(err, errlen, "decimate: bad argument");
        return WSS_ERR_INVAL;
    }
    double held;
    return guarded(in, Plan{target_faces, 0, 0.0, nullptr}, out, &held, err, errlen);
}

extern "C" int wss_decimate_bounded(const WssMesh *in, int32_t min_faces, int32_t max_faces,
                                    double max_dist, const uint8_t *keep, WssMesh *out,
                                    double *held, char *err, size_t errlen)
{
    if (!in || !out || !in->pos || !in->tri || in->nv <= 0 || in->nf <= 0 || min_faces < 1 ||
        max_faces < min_faces || !(max_dist > 0.0)) {
        set_err(err, errlen, "decimate: bad argument");
        return WSS_ERR_INVAL;
    }
    double h;
    const int ret = guarded(in, Plan{min_faces, max_faces, max_dist, keep}, out, &h, err, errlen);
    if (held)
        *held = h;
    return ret;
}
