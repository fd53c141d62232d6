// Mesh files: OFF, OBJ, PLY and STL (the one C++ adapter to OpenMesh for I/O).
// Text files are read by a strict double-precision scan here, binary ones by
// OpenMesh's readers, because OpenMesh 9.0's text readers are lenient and
// single precision (measured, see below).
//
// What OpenMesh 9.0's readers do with faulty input (probed with a recording
// importer; they all hand coordinates over as float, even for PLY "double"):
// - OFF: counts come from the header and are trusted; a token that does not
//   parse puts the stream in a failed state and the remaining vertices and
//   faces are filled with stale values; a short file repeats the last face;
//   "nan"/"inf" do not parse; out-of-range and negative indices are passed on
//   unchanged (negative ones as huge unsigned values, i.e. negative ints);
//   comment lines before the "OFF" line make the file unreadable.
// - OBJ: a "v" or "f" line that does not parse is dropped silently; indices
//   are passed on after the relative (negative) ones are resolved.
// - PLY: a value that does not parse reads as 0, faces of a short file come
//   out empty; indices are passed on unchanged.
// - STL: equal corners are merged into one vertex; facets whose corners merge
//   (degenerate) are dropped silently.
// OpenMesh 9.0's writers also write coordinates as float whatever the mesh's
// point type, and OBJ in fixed notation, so they cannot round-trip doubles.
//
// Hence text files are read here, strictly and in double precision, with one
// error per fault (which line, which element). Checked on the 138 meshes of
// libcgal-demo: OpenMesh's OFF reader misreads 3 valid ones (comment lines
// between the vertices, face colours without a C header) that this scan
// reads right, so for text the scan is the reader and OpenMesh is not asked.
// Binary files (OFF BINARY, binary PLY and STL: single precision formats) go
// through OpenMesh's readers into a recording importer, their face counts
// checked against their headers. Writing is done here, in text with 17
// significant digits, so that a write-read round trip is exact.

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <map>
#include <new>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "wss_codec.h"

namespace {

using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;
using OpenMesh::Vec2f;
using OpenMesh::Vec3d;
using OpenMesh::Vec3f;

enum Format { FMT_NONE, FMT_OFF, FMT_OBJ, FMT_PLY, FMT_STL };

Format format_of(const char *path)
{
    const char *dot = std::strrchr(path, '.');
    const char *slash = std::strrchr(path, '/');
    if (!dot || (slash && dot < slash))
        return FMT_NONE;
    static const struct { const char *ext; Format f; } table[] = {
        {".off", FMT_OFF}, {".obj", FMT_OBJ}, {".ply", FMT_PLY}, {".stl", FMT_STL}};
    for (const auto &t : table)
        if (strcasecmp(dot, t.ext) == 0)
            return t.f;
    return FMT_NONE;
}

// The error line: "<file>: <message>".
int fail(char *err, size_t errlen, int code, const char *path, const char *fmt, ...)
{
    if (err && errlen) {
        int n = std::snprintf(err, errlen, "%s: ", path);
        if (n >= 0 && (size_t)n < errlen) {
            va_list ap;
            va_start(ap, fmt);
            std::vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
            va_end(ap);
        }
    }
    return code;
}

// The raw mesh as a file gives it: triangles after fan splitting, indices
// not yet checked (int64, so that nothing is lost before validation).
struct Raw {
    std::vector<double> pos;
    std::vector<int64_t> tri;
    int64_t short_face = -1;   // first face with fewer than 3 corners
    int64_t faces = 0;         // faces (polygons) as the file counts them

    void add_polygon(const int64_t *idx, size_t n)
    {
        if (n < 3 && short_face < 0)
            short_face = faces;
        for (size_t k = 2; k < n; k++) {
            tri.push_back(idx[0]);
            tri.push_back(idx[k - 1]);
            tri.push_back(idx[k]);
        }
        faces++;
    }
};

// ------------------------------------------------------------- OpenMesh side

// Records what an OpenMesh reader hands over, without building a half-edge
// mesh (which would split non-manifold vertices and hide the faults).
class RawImporter : public OpenMesh::IO::BaseImporter {
public:
    Raw raw;

    VertexHandle add_vertex(const Vec3f &p) override { return add_vertex(Vec3d(p)); }
    VertexHandle add_vertex(const Vec3d &p) override
    {
        raw.pos.insert(raw.pos.end(), {p[0], p[1], p[2]});
        return VertexHandle((int)(raw.pos.size() / 3 - 1));
    }
    VertexHandle add_vertex() override { return add_vertex(Vec3d(0, 0, 0)); }
    void set_point(VertexHandle vh, const Vec3f &p) override
    {
        size_t i = (size_t)vh.idx();
        if (vh.idx() >= 0 && 3 * i < raw.pos.size())
            for (int k = 0; k < 3; k++)
                raw.pos[3 * i + k] = p[k];
    }
    FaceHandle add_face(const VHandles &v) override
    {
        std::vector<int64_t> idx(v.size());
        for (size_t k = 0; k < v.size(); k++)
            idx[k] = v[k].idx();
        raw.add_polygon(idx.data(), idx.size());
        return FaceHandle((int)(raw.faces - 1));
    }
    size_t n_vertices() const override { return raw.pos.size() / 3; }
    size_t n_faces() const override { return (size_t)raw.faces; }
    size_t n_edges() const override { return 0; }

    // Everything else a reader may pass on (attributes, half-edge wiring of
    // the OM format) is not part of a WssMesh.
    HalfedgeHandle add_edge(VertexHandle, VertexHandle) override { return HalfedgeHandle(); }
    FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
    void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<Vec2f> &) override {}
    void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<Vec3f> &) override {}
    void set_face_texindex(FaceHandle, int) override {}
    void set_halfedge(VertexHandle, HalfedgeHandle) override {}
    void set_normal(VertexHandle, const Vec3f &) override {}
    void set_normal(VertexHandle, const Vec3d &) override {}
    void set_color(VertexHandle, const OpenMesh::Vec3uc &) override {}
    void set_color(VertexHandle, const OpenMesh::Vec4uc &) override {}
    void set_color(VertexHandle, const Vec3f &) override {}
    void set_color(VertexHandle, const OpenMesh::Vec4f &) override {}
    void set_texcoord(VertexHandle, const Vec2f &) override {}
    void set_status(VertexHandle, const OpenMesh::Attributes::StatusInfo &) override {}
    void set_next(HalfedgeHandle, HalfedgeHandle) override {}
    void set_face(HalfedgeHandle, FaceHandle) override {}
    void request_face_texcoords2D() override {}
    void set_texcoord(HalfedgeHandle, const Vec2f &) override {}
    void set_texcoord(VertexHandle, const Vec3f &) override {}
    void set_texcoord(HalfedgeHandle, const Vec3f &) override {}
    void set_status(HalfedgeHandle, const OpenMesh::Attributes::StatusInfo &) override {}
    void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3uc &) override {}
    void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4uc &) override {}
    void set_color(OpenMesh::EdgeHandle, const Vec3f &) override {}
    void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4f &) override {}
    void set_status(OpenMesh::EdgeHandle, const OpenMesh::Attributes::StatusInfo &) override {}
    void set_normal(FaceHandle, const Vec3f &) override {}
    void set_normal(FaceHandle, const Vec3d &) override {}
    void set_color(FaceHandle, const OpenMesh::Vec3uc &) override {}
    void set_color(FaceHandle, const OpenMesh::Vec4uc &) override {}
    void set_color(FaceHandle, const Vec3f &) override {}
    void set_color(FaceHandle, const OpenMesh::Vec4f &) override {}
    void set_status(FaceHandle, const OpenMesh::Attributes::StatusInfo &) override {}
    void add_texture_information(int, std::string) override {}
};

// OpenMesh reports through its own global streams; a library must not talk
// on stderr, so they are muted for the duration of a call.
struct QuietOpenMesh {
    bool err = omerr().is_enabled(), log = omlog().is_enabled(), out = omout().is_enabled();
    QuietOpenMesh() { omerr().disable(), omlog().disable(), omout().disable(); }
    ~QuietOpenMesh()
    {
        if (err) omerr().enable();
        if (log) omlog().enable();
        if (out) omout().enable();
    }
};

// --------------------------------------------------------------- text scans

// A cursor over the file's bytes with line numbers for the messages.
struct Text {
    const char *p, *end;
    long line = 1;
    char comment;   // comment character of the format, or 0

    Text(const std::string &s, char c) : p(s.data()), end(s.data() + s.size()), comment(c) {}

    void skip_space()
    {
        while (p < end) {
            if (*p == '\n') {
                line++;
                p++;
            } else if (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\f' || *p == '\v') {
                p++;
            } else if (comment && *p == comment) {
                while (p < end && *p != '\n')
                    p++;
            } else {
                break;
            }
        }
    }
    // Next token on the current line only ("" at the end of the line).
    std::string token_on_line()
    {
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\r'))
            p++;
        if (comment && p < end && *p == comment)
            return std::string();
        const char *b = p;
        while (p < end && !std::isspace((unsigned char)*p))
            p++;
        return std::string(b, p);
    }
    std::string token()
    {
        skip_space();
        return token_on_line();
    }
    void skip_line()
    {
        while (p < end && *p != '\n')
            p++;
    }
};

bool to_double(const std::string &t, double *x)
{
    if (t.empty())
        return false;
    char *e;
    *x = std::strtod(t.c_str(), &e);
    return *e == '\0';
}

bool to_int(const std::string &t, int64_t *x)
{
    if (t.empty())
        return false;
    char *e;
    errno = 0;
    long long v = std::strtoll(t.c_str(), &e, 10);
    if (*e != '\0' || errno == ERANGE)
        return false;
    *x = v;
    return true;
}

struct Scan {
    Raw raw;
    bool binary = false;        // left to OpenMesh
    int64_t header_faces = -1;  // face count a binary header claims
    int code = 0;               // error found by the scan
};

#define SCAN_FAIL(code_, ...)                                                   \
    do {                                                                        \
        s.code = fail(err, errlen, code_, path, __VA_ARGS__);                   \
        return s;                                                               \
    } while (0)

// Sanity bound on a count read from a header: every element takes at least
// two bytes of text, so larger counts are lies (and must not be allocated).
bool plausible(int64_t n, size_t bytes) { return n >= 0 && n <= (int64_t)bytes / 2 && n < INT32_MAX / 3; }

Scan scan_off(const std::string &buf, const char *path, char *err, size_t errlen)
{
    Scan s;
    Text t(buf, '#');
    std::string h = t.token();
    size_t k = 0;
    bool normals = false;
    if (h.compare(0, 2, "ST") == 0)
        k += 2;
    if (k < h.size() && h[k] == 'C')
        k++;
    if (k < h.size() && h[k] == 'N')
        normals = true, k++;
    if (k < h.size() && (h[k] == '4' || h[k] == 'n'))
        SCAN_FAIL(WSS_ERR_UNSUPPORTED, "line %ld: '%s': only 3-D OFF files are supported", t.line,
                  h.c_str());
    if (h.compare(k, std::string::npos, "OFF") != 0)
        SCAN_FAIL(WSS_ERR_PARSE, "line %ld: not an OFF file (no OFF header)", t.line);
    long header_line = t.line;
    std::string next = t.token_on_line();
    if (next == "BINARY") {
        s.binary = true;
        return s;
    }
    int64_t nv = 0, nf = 0, ne = 0;
    if (!to_int(next.empty() ? t.token() : next, &nv) || !to_int(t.token(), &nf) ||
        !to_int(t.token(), &ne))
        SCAN_FAIL(WSS_ERR_PARSE, "line %ld: expected the vertex, face and edge counts",
                  header_line);
    if (!plausible(nv, buf.size()) || !plausible(nf, buf.size()))
        SCAN_FAIL(WSS_ERR_PARSE, "header claims %lld vertices and %lld faces, more than a file of "
                  "%zu bytes can hold", (long long)nv, (long long)nf, buf.size());
    t.skip_line();
    s.raw.pos.resize(3 * (size_t)nv);
    for (int64_t v = 0; v < nv; v++) {
        t.skip_space();
        if (t.p >= t.end)
            SCAN_FAIL(WSS_ERR_PARSE, "file ends at vertex %lld of %lld", (long long)v,
                      (long long)nv);
        for (int c = 0; c < 3; c++) {
            std::string tok = t.token_on_line();
            if (!to_double(tok, &s.raw.pos[3 * v + c]))
                SCAN_FAIL(WSS_ERR_PARSE, "line %ld: vertex %lld: '%s' is not a coordinate", t.line,
                          (long long)v, tok.c_str());
        }
        if (normals)
            for (int c = 0; c < 3; c++)
                if (t.token_on_line().empty())
                    SCAN_FAIL(WSS_ERR_PARSE, "line %ld: vertex %lld lacks its normal", t.line,
                              (long long)v);
        t.skip_line();   // colours and texture coordinates
    }
    std::vector<int64_t> idx;
    for (int64_t f = 0; f < nf; f++) {
        t.skip_space();
        if (t.p >= t.end)
            SCAN_FAIL(WSS_ERR_PARSE, "file ends at face %lld of %lld", (long long)f,
                      (long long)nf);
        int64_t n;
        std::string tok = t.token_on_line();
        if (!to_int(tok, &n) || n < 0 || n > (int64_t)buf.size())
            SCAN_FAIL(WSS_ERR_PARSE, "line %ld: face %lld: '%s' is not a corner count", t.line,
                      (long long)f, tok.c_str());
        idx.resize((size_t)n);
        for (int64_t c = 0; c < n; c++) {
            tok = t.token_on_line();
            if (!to_int(tok, &idx[c]))
                SCAN_FAIL(WSS_ERR_PARSE, "line %ld: face %lld: '%s' is not a vertex index",
                          t.line, (long long)f, tok.c_str());
        }
        s.raw.add_polygon(idx.data(), idx.size());
        t.skip_line();   // colours
    }
    return s;
}

Scan scan_obj(const std::string &buf, const char *path, char *err, size_t errlen)
{
    Scan s;
    Text t(buf, '#');
    std::vector<int64_t> idx;
    while (true) {
        t.skip_space();
        if (t.p >= t.end)
            break;
        long line = t.line;
        std::string key = t.token_on_line();
        if (key == "v") {
            for (int c = 0; c < 3; c++) {
                double x;
                std::string tok = t.token_on_line();
                if (!to_double(tok, &x))
                    SCAN_FAIL(WSS_ERR_PARSE, "line %ld: '%s' is not a coordinate", line,
                              tok.c_str());
                s.raw.pos.push_back(x);
            }
        } else if (key == "f") {
            idx.clear();
            int64_t nv = (int64_t)(s.raw.pos.size() / 3);
            for (std::string tok; !(tok = t.token_on_line()).empty();) {
                int64_t i;
                if (!to_int(tok.substr(0, tok.find('/')), &i))
                    SCAN_FAIL(WSS_ERR_PARSE, "line %ld: '%s' is not a vertex reference", line,
                              tok.c_str());
                // 1-based; negative counts back from the last vertex so far
                int64_t at = i > 0 ? i - 1 : nv + i;
                if (i == 0 || at < 0)
                    SCAN_FAIL(WSS_ERR_INDEX, "line %ld: face %lld refers to vertex %lld, which "
                              "does not exist", line, (long long)s.raw.faces, (long long)i);
                idx.push_back(at);
            }
            s.raw.add_polygon(idx.data(), idx.size());
        }
        t.skip_line();
    }
    return s;
}

// PLY: the header is parsed here for both encodings; the body only for ascii.
Scan scan_ply(const std::string &buf, const char *path, char *err, size_t errlen)
{
    Scan s;
    struct Prop { std::string name; bool list; };
    struct Elem { std::string name; int64_t count; std::vector<Prop> props; };
    std::vector<Elem> elems;
    Text t(buf, 0);
    if (t.token() != "ply")
        SCAN_FAIL(WSS_ERR_PARSE, "not a PLY file (no 'ply' magic)");
    bool ascii = false;
    while (true) {
        t.skip_space();
        if (t.p >= t.end)
            SCAN_FAIL(WSS_ERR_PARSE, "header has no end_header");
        long line = t.line;
        std::string key = t.token_on_line();
        if (key == "end_header") {
            t.skip_line();
            if (t.p < t.end)
                t.p++;   // the body starts right after this newline
            t.line++;
            break;
        } else if (key == "format") {
            std::string f = t.token_on_line();
            ascii = f == "ascii";
            if (!ascii && f != "binary_little_endian" && f != "binary_big_endian")
                SCAN_FAIL(WSS_ERR_PARSE, "line %ld: unknown PLY format '%s'", line, f.c_str());
        } else if (key == "element") {
            Elem e;
            e.name = t.token_on_line();
            if (!to_int(t.token_on_line(), &e.count) || !plausible(e.count, buf.size()))
                SCAN_FAIL(WSS_ERR_PARSE, "line %ld: bad count of element '%s'", line,
                          e.name.c_str());
            elems.push_back(e);
        } else if (key == "property") {
            if (elems.empty())
                SCAN_FAIL(WSS_ERR_PARSE, "line %ld: property before any element", line);
            Prop pr;
            std::string type = t.token_on_line();
            pr.list = type == "list";
            if (pr.list)
                t.token_on_line(), t.token_on_line();
            pr.name = t.token_on_line();
            if (pr.name.empty())
                SCAN_FAIL(WSS_ERR_PARSE, "line %ld: property without a name", line);
            elems.back().props.push_back(pr);
        } else if (key != "comment" && key != "obj_info") {
            SCAN_FAIL(WSS_ERR_PARSE, "line %ld: unknown header line '%s'", line, key.c_str());
        }
        t.skip_line();
    }
    const Elem *ve = nullptr, *fe = nullptr;
    for (const Elem &e : elems) {
        if (e.name == "vertex")
            ve = &e;
        if (e.name == "face")
            fe = &e;
    }
    if (!ve)
        SCAN_FAIL(WSS_ERR_PARSE, "no vertex element");
    if (!ascii) {
        s.binary = true;
        s.header_faces = fe ? fe->count : 0;
        return s;
    }
    int xyz[3] = {-1, -1, -1};
    for (size_t k = 0; k < ve->props.size(); k++)
        for (int c = 0; c < 3; c++)
            if (ve->props[k].name == std::string(1, (char)('x' + c)) && !ve->props[k].list)
                xyz[c] = (int)k;
    if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)
        SCAN_FAIL(WSS_ERR_PARSE, "the vertex element lacks x, y or z");
    std::vector<int64_t> idx;
    for (const Elem &e : elems) {
        for (int64_t i = 0; i < e.count; i++) {
            double p[3] = {0, 0, 0};
            for (const Prop &pr : e.props) {
                std::string tok = t.token();
                if (tok.empty())
                    SCAN_FAIL(WSS_ERR_PARSE, "file ends in %s %lld of %lld", e.name.c_str(),
                              (long long)i, (long long)e.count);
                bool polygon = &e == fe && (pr.name == "vertex_indices" || pr.name == "vertex_index");
                if (pr.list) {
                    int64_t n;
                    if (!to_int(tok, &n) || n < 0 || n > (int64_t)buf.size())
                        SCAN_FAIL(WSS_ERR_PARSE, "line %ld: '%s' is not a list length", t.line,
                                  tok.c_str());
                    idx.resize((size_t)n);
                    for (int64_t c = 0; c < n; c++) {
                        tok = t.token();
                        if (!to_int(tok, &idx[c]) && !(!polygon && !tok.empty()))
                            SCAN_FAIL(WSS_ERR_PARSE, "line %ld: %s %lld: '%s' is not an index",
                                      t.line, e.name.c_str(), (long long)i, tok.c_str());
                    }
                    if (polygon)
                        s.raw.add_polygon(idx.data(), idx.size());
                    continue;
                }
                double x;
                if (!to_double(tok, &x))
                    SCAN_FAIL(WSS_ERR_PARSE, "line %ld: %s %lld: '%s' is not a number", t.line,
                              e.name.c_str(), (long long)i, tok.c_str());
                if (&e == ve)
                    for (int c = 0; c < 3; c++)
                        if (&pr - e.props.data() == xyz[c])
                            p[c] = x;
            }
            if (&e == ve)
                s.raw.pos.insert(s.raw.pos.end(), {p[0], p[1], p[2]});
        }
    }
    return s;
}

// STL: ascii unless the size matches the binary layout (80-byte header,
// facet count, 50 bytes a facet); a binary header may also start "solid".
Scan scan_stl(const std::string &buf, const char *path, char *err, size_t errlen)
{
    Scan s;
    if (buf.size() >= 84) {
        uint32_t n;
        std::memcpy(&n, buf.data() + 80, 4);   // little-endian, as on our hosts
        if (84 + 50 * (uint64_t)n == buf.size()) {
            s.binary = true;
            s.header_faces = n;
            return s;
        }
    }
    Text t(buf, 0);
    if (t.token() != "solid")
        SCAN_FAIL(WSS_ERR_PARSE, "not an STL file (neither 'solid' nor a binary layout)");
    // Equal corners are one vertex, numbered by first appearance (as
    // OpenMesh's reader numbers them).
    std::map<std::array<double, 3>, int64_t> ids;
    int64_t corners[3];
    int nc = 0;
    long facet_line = 0;
    for (std::string tok; !(tok = t.token()).empty();) {
        if (tok == "facet") {
            nc = 0;
            facet_line = t.line;
        } else if (tok == "vertex") {
            std::array<double, 3> p;
            for (int c = 0; c < 3; c++) {
                std::string x = t.token();
                if (!to_double(x, &p[c]))
                    SCAN_FAIL(WSS_ERR_PARSE, "line %ld: '%s' is not a coordinate", t.line,
                              x.c_str());
            }
            if (nc == 3)
                SCAN_FAIL(WSS_ERR_PARSE, "line %ld: facet with more than 3 vertices", t.line);
            auto it = ids.emplace(p, (int64_t)ids.size()).first;
            if (it->second == (int64_t)s.raw.pos.size() / 3)
                s.raw.pos.insert(s.raw.pos.end(), p.begin(), p.end());
            corners[nc++] = it->second;
        } else if (tok == "endfacet") {
            if (nc != 3)
                SCAN_FAIL(WSS_ERR_PARSE, "line %ld: facet with %d vertices", facet_line, nc);
            s.raw.add_polygon(corners, 3);
            nc = 0;
        }
    }
    return s;
}

Scan scan(Format f, const std::string &buf, const char *path, char *err, size_t errlen)
{
    switch (f) {
    case FMT_OFF: return scan_off(buf, path, err, errlen);
    case FMT_OBJ: return scan_obj(buf, path, err, errlen);
    case FMT_PLY: return scan_ply(buf, path, err, errlen);
    default: return scan_stl(buf, path, err, errlen);
    }
}

// Hands the raw arrays to the validator, which reports the first fault.
int raw_to_mesh(const Raw &raw, const char *path, WssMesh *m, char *err, size_t errlen)
{
    size_t nv = raw.pos.size() / 3, nf = raw.tri.size() / 3;
    if (nv > (size_t)INT32_MAX / 3 || nf > (size_t)INT32_MAX / 3)
        return fail(err, errlen, WSS_ERR_LIMIT, path, "%zu vertices, %zu triangles: too many",
                    nv, nf);
    if (raw.short_face >= 0)
        return fail(err, errlen, WSS_ERR_DEGENERATE, path, "face %lld has fewer than 3 corners",
                    (long long)raw.short_face);
    for (size_t c = 0; c < raw.tri.size(); c++)
        if (raw.tri[c] < 0 || raw.tri[c] >= (int64_t)nv)
            return fail(err, errlen, WSS_ERR_INDEX, path,
                        "face %zu refers to vertex %lld, outside 0..%zd", c / 3,
                        (long long)raw.tri[c], (ssize_t)nv - 1);
    int r = wss_mesh_alloc(m, (int32_t)nv, (int32_t)nf);
    if (r < 0)
        return fail(err, errlen, r, path, "%s", wss_strerror(r));
    std::copy(raw.pos.begin(), raw.pos.end(), m->pos);
    for (size_t c = 0; c < raw.tri.size(); c++)
        m->tri[c] = (int32_t)raw.tri[c];
    r = wss_mesh_validate(m, path, err, errlen);
    if (r < 0)
        wss_mesh_free(m);
    return r;
}

int read_mesh(const char *path, WssMesh *m, char *err, size_t errlen)
{
    Format f = format_of(path);
    if (f == FMT_NONE)
        return fail(err, errlen, WSS_ERR_UNSUPPORTED, path,
                    "unknown file extension (OFF, OBJ, PLY or STL expected)");
    FILE *fp = std::fopen(path, "rb");
    if (!fp)
        return fail(err, errlen, WSS_ERR_IO, path, "cannot open: %s", std::strerror(errno));
    std::string buf;
    char chunk[1 << 16];
    size_t n;
    while ((n = std::fread(chunk, 1, sizeof chunk, fp)) > 0)
        buf.append(chunk, n);
    bool bad = std::ferror(fp);
    std::fclose(fp);
    if (bad)
        return fail(err, errlen, WSS_ERR_IO, path, "read error");

    Scan s = scan(f, buf, path, err, errlen);
    if (s.code < 0)
        return s.code;
    if (!s.binary)
        return raw_to_mesh(s.raw, path, m, err, errlen);

    RawImporter imp;
    OpenMesh::IO::Options opt;
    opt += OpenMesh::IO::Options::Binary;
    bool ok;
    {
        QuietOpenMesh quiet;
        ok = OpenMesh::IO::IOManager().read(path, imp, opt);
    }
    if (!ok)
        return fail(err, errlen, WSS_ERR_PARSE, path, "OpenMesh cannot read this binary file");
    if (s.header_faces >= 0 && imp.raw.faces != s.header_faces)
        return fail(err, errlen, f == FMT_STL ? WSS_ERR_DEGENERATE : WSS_ERR_PARSE, path,
                    "the header lists %lld faces, the reader delivered %lld%s",
                    (long long)s.header_faces, (long long)imp.raw.faces,
                    f == FMT_STL ? " (it drops degenerate facets)" : "");
    if (imp.raw.faces == 0)
        return fail(err, errlen, WSS_ERR_EMPTY, path, "no faces");
    return raw_to_mesh(imp.raw, path, m, err, errlen);
}

// ------------------------------------------------------------------ writing

bool write_body(FILE *fp, Format f, const WssMesh *m)
{
    const double *p = m->pos;
    const int32_t *t = m->tri;
    switch (f) {
    case FMT_OFF:
        std::fprintf(fp, "OFF\n%d %d 0\n", m->nv, m->nf);
        for (int32_t v = 0; v < m->nv; v++)
            std::fprintf(fp, "%.17g %.17g %.17g\n", p[3 * v], p[3 * v + 1], p[3 * v + 2]);
        for (int32_t i = 0; i < m->nf; i++)
            std::fprintf(fp, "3 %d %d %d\n", t[3 * i], t[3 * i + 1], t[3 * i + 2]);
        break;
    case FMT_OBJ:
        std::fprintf(fp, "# %d vertices, %d triangles\n", m->nv, m->nf);
        for (int32_t v = 0; v < m->nv; v++)
            std::fprintf(fp, "v %.17g %.17g %.17g\n", p[3 * v], p[3 * v + 1], p[3 * v + 2]);
        for (int32_t i = 0; i < m->nf; i++)
            std::fprintf(fp, "f %d %d %d\n", t[3 * i] + 1, t[3 * i + 1] + 1, t[3 * i + 2] + 1);
        break;
    case FMT_PLY:
        std::fprintf(fp,
                     "ply\nformat ascii 1.0\nelement vertex %d\nproperty double x\n"
                     "property double y\nproperty double z\nelement face %d\n"
                     "property list uchar int vertex_indices\nend_header\n",
                     m->nv, m->nf);
        for (int32_t v = 0; v < m->nv; v++)
            std::fprintf(fp, "%.17g %.17g %.17g\n", p[3 * v], p[3 * v + 1], p[3 * v + 2]);
        for (int32_t i = 0; i < m->nf; i++)
            std::fprintf(fp, "3 %d %d %d\n", t[3 * i], t[3 * i + 1], t[3 * i + 2]);
        break;
    default:
        std::fprintf(fp, "solid wss\n");
        for (int32_t i = 0; i < m->nf; i++) {
            const double *a = p + 3 * t[3 * i], *b = p + 3 * t[3 * i + 1], *c = p + 3 * t[3 * i + 2];
            double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
            double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            double nrm[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                             u[0] * w[1] - u[1] * w[0]};
            double len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
            if (len > 0)
                nrm[0] /= len, nrm[1] /= len, nrm[2] /= len;
            std::fprintf(fp, "facet normal %.9g %.9g %.9g\n outer loop\n", nrm[0], nrm[1], nrm[2]);
            for (const double *q : {a, b, c})
                std::fprintf(fp, "  vertex %.17g %.17g %.17g\n", q[0], q[1], q[2]);
            std::fprintf(fp, " endloop\nendfacet\n");
        }
        std::fprintf(fp, "endsolid wss\n");
        break;
    }
    return !std::ferror(fp);
}

int write_mesh(const char *path, const WssMesh *m, char *err, size_t errlen)
{
    Format f = format_of(path);
    if (f == FMT_NONE)
        return fail(err, errlen, WSS_ERR_UNSUPPORTED, path,
                    "unknown file extension (OFF, OBJ, PLY or STL expected)");
    if (!m || m->nv < 0 || m->nf < 0 || (m->nv && !m->pos) || (m->nf && !m->tri))
        return fail(err, errlen, WSS_ERR_INVAL, path, "not a mesh");
    for (int64_t c = 0; c < 3 * (int64_t)m->nf; c++)
        if (m->tri[c] < 0 || m->tri[c] >= m->nv)
            return fail(err, errlen, WSS_ERR_INDEX, path, "face %lld refers to vertex %d",
                        (long long)(c / 3), m->tri[c]);
    for (int64_t i = 0; i < 3 * (int64_t)m->nv; i++)
        if (!std::isfinite(m->pos[i]))
            return fail(err, errlen, WSS_ERR_NONFINITE, path,
                        "vertex %lld has a non-finite coordinate", (long long)(i / 3));

    // A temporary name beside the target, so that rename() is atomic.
    std::string tmp(path);
    size_t slash = tmp.rfind('/');
    tmp.insert(slash == std::string::npos ? 0 : slash + 1, ".");
    tmp += ".XXXXXX";
    int fd = mkstemp(&tmp[0]);
    if (fd < 0)
        return fail(err, errlen, WSS_ERR_IO, path, "cannot create a file beside it: %s",
                    std::strerror(errno));
    FILE *fp = fdopen(fd, "w");
    if (!fp) {
        close(fd);
        unlink(tmp.c_str());
        return fail(err, errlen, WSS_ERR_NOMEM, path, "fdopen failed");
    }
    // mkstemp makes the file private; a mesh is an ordinary file.
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    bool ok = write_body(fp, f, m);
    ok = (std::fclose(fp) == 0) && ok;
    if (!ok || std::rename(tmp.c_str(), path) != 0) {
        int e = errno;
        unlink(tmp.c_str());
        return fail(err, errlen, WSS_ERR_IO, path, "write failed: %s", std::strerror(e));
    }
    return WSS_OK;
}

} // namespace

extern "C" int wss_mesh_read(const char *path, WssMesh *m, char *err, size_t errlen)
{
    if (err && errlen)
        err[0] = '\0';
    if (!m)
        return WSS_ERR_INVAL;
    std::memset(m, 0, sizeof *m);
    if (!path)
        return fail(err, errlen, WSS_ERR_INVAL, "(null)", "no file name");
    try {
        return read_mesh(path, m, err, errlen);
    } catch (const std::bad_alloc &) {
        wss_mesh_free(m);
        return fail(err, errlen, WSS_ERR_NOMEM, path, "out of memory");
    } catch (const std::exception &e) {
        wss_mesh_free(m);
        return fail(err, errlen, WSS_ERR_PARSE, path, "reader failed: %s", e.what());
    } catch (...) {
        wss_mesh_free(m);
        return fail(err, errlen, WSS_ERR_PARSE, path, "reader failed");
    }
}

extern "C" int wss_mesh_write(const char *path, const WssMesh *m, char *err, size_t errlen)
{
    if (err && errlen)
        err[0] = '\0';
    if (!path)
        return fail(err, errlen, WSS_ERR_INVAL, "(null)", "no file name");
    try {
        return write_mesh(path, m, err, errlen);
    } catch (const std::bad_alloc &) {
        return fail(err, errlen, WSS_ERR_NOMEM, path, "out of memory");
    } catch (...) {
        return fail(err, errlen, WSS_ERR_IO, path, "writer failed");
    }
}
