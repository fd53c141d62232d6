// Lossless base mesh coding through Google's Draco (edgebreaker connectivity,
// Rossignac 1999; parallelogram-predicted integer positions), with the decoded
// mesh renumbered into a canonical order: the one C++ file that reaches Draco,
// behind wss_base_encode / wss_base_decode in wss_codec.h.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <vector>

#include "wss_codec.h"

#ifdef WSS_HAVE_DRACO
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>
#endif

namespace {

// Whole lattice units: the low guard bits of every base coordinate are zero,
// so only q >> WSS_GUARD_BITS is coded.
constexpr int32_t kUnit = 1 << WSS_GUARD_BITS;
// |q| < 2^30 (conformance/SPEC.md, section 7): 22 bits of whole units.
constexpr int32_t kMaxUnits = 1 << (30 - WSS_GUARD_BITS);
// Sanity bound on decoded counts, far above any base mesh the encoder makes.
constexpr int64_t kMaxCount = int64_t(1) << 26;

int fail(int rc, char *err, size_t errlen, const char *msg)
{
    if (err && errlen)
        std::snprintf(err, errlen, "%s", msg);
    return rc;
}

} // namespace

#ifdef WSS_HAVE_DRACO

namespace {

int encode(const int32_t *q, int32_t nv, const int32_t *tri, int32_t nf, uint8_t **bytes,
           size_t *len, char *err, size_t errlen)
{
    draco::Mesh mesh;
    mesh.set_num_points(static_cast<uint32_t>(nv));
    draco::GeometryAttribute ga;
    ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_INT32, false,
            3 * sizeof(int32_t), 0);
    const int att_id = mesh.AddAttribute(ga, true, static_cast<uint32_t>(nv));
    if (att_id < 0)
        return fail(WSS_ERR_NOMEM, err, errlen, "Draco could not make the position attribute");
    draco::PointAttribute *att = mesh.attribute(att_id);
    for (int32_t v = 0; v < nv; v++) {
        int32_t u[3];
        for (int k = 0; k < 3; k++)
            u[k] = q[3 * int64_t(v) + k] / kUnit; // exact: checked to be a multiple
        att->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(v)), u);
    }
    mesh.SetNumFaces(static_cast<size_t>(nf));
    for (int32_t f = 0; f < nf; f++) {
        draco::Mesh::Face face;
        for (int k = 0; k < 3; k++)
            face[k] = draco::PointIndex(static_cast<uint32_t>(tri[3 * int64_t(f) + k]));
        mesh.SetFace(draco::FaceIndex(static_cast<uint32_t>(f)), face);
    }

    draco::Encoder enc;
    enc.SetSpeedOptions(0, 0); // draco_encoder -cl 10: the smallest output
    enc.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
    draco::EncoderBuffer buf;
    const draco::Status st = enc.EncodeMeshToBuffer(mesh, &buf);
    if (!st.ok()) {
        if (err && errlen)
            std::snprintf(err, errlen, "Draco could not encode the base mesh: %s", st.error_msg());
        return WSS_ERR_INVAL;
    }
    uint8_t *out = static_cast<uint8_t *>(std::malloc(buf.size() ? buf.size() : 1));
    if (!out)
        return fail(WSS_ERR_NOMEM, err, errlen, "out of memory");
    std::memcpy(out, buf.data(), buf.size());
    *bytes = out;
    *len = buf.size();
    return WSS_OK;
}

// Draco's output order depends on the order it was given, so coding its
// output again need not give it back. Renumbering into an order that depends
// only on the mesh itself makes the decoded base a fixed point of coding,
// which lets a stream writer code the base again and find the same vertex
// numbers the coefficients refer to. Vertices go by coordinates, then (for
// vertices sharing a lattice point) by face count and the sum of their
// faces' other corners; triangles start at their lowest vertex (orientation
// kept) and go in lexicographic order.
bool canonical_order(int32_t *q, int64_t nv, int32_t *tri, int64_t nf) noexcept
try {
    struct Key {
        int64_t k[7];
        int32_t id;
    };
    std::vector<Key> key(static_cast<size_t>(nv));
    for (int64_t v = 0; v < nv; v++) {
        Key &e = key[size_t(v)];
        for (int c = 0; c < 3; c++)
            e.k[c] = q[3 * v + c];
        for (int c = 3; c < 7; c++)
            e.k[c] = 0;
        e.id = static_cast<int32_t>(v);
    }
    for (int64_t f = 0; f < nf; f++)
        for (int k = 0; k < 3; k++) {
            Key &e = key[size_t(tri[3 * f + k])];
            e.k[3]++;
            for (int c = 0; c < 3; c++)
                e.k[4 + c] += int64_t(q[3 * tri[3 * f + (k + 1) % 3] + c]) +
                              q[3 * tri[3 * f + (k + 2) % 3] + c];
        }
    std::stable_sort(key.begin(), key.end(), [](const Key &a, const Key &b) {
        return std::lexicographical_compare(a.k, a.k + 7, b.k, b.k + 7);
    });
    std::vector<int32_t> renum(static_cast<size_t>(nv));
    std::vector<int32_t> old_q(q, q + 3 * nv);
    for (int64_t v = 0; v < nv; v++) {
        const int32_t o = key[size_t(v)].id;
        renum[size_t(o)] = static_cast<int32_t>(v);
        for (int c = 0; c < 3; c++)
            q[3 * v + c] = old_q[3 * size_t(o) + c];
    }
    std::vector<std::array<int32_t, 3>> face(static_cast<size_t>(nf));
    for (int64_t f = 0; f < nf; f++) {
        int32_t a = renum[size_t(tri[3 * f])], b = renum[size_t(tri[3 * f + 1])],
                c = renum[size_t(tri[3 * f + 2])];
        while (a > b || a > c) { // rotate until the lowest corner leads
            const int32_t t = a;
            a = b, b = c, c = t;
        }
        face[size_t(f)] = {a, b, c};
    }
    std::sort(face.begin(), face.end());
    for (int64_t f = 0; f < nf; f++)
        for (int k = 0; k < 3; k++)
            tri[3 * f + k] = face[size_t(f)][size_t(k)];
    return true;
} catch (const std::bad_alloc &) {
    return false;
}

// Draco's decoder sizes its corner table from the counts at the head of the
// connectivity, before it has read what they describe (a hostile payload of a
// few kilobytes asked it for 2.3 GB). So those counts are read here first,
// from the layout of the bitstream version 2.2 that Draco 1.5 writes (its
// published bitstream spec: the header, then ParseEdgebreakerConnectivityData),
// and a payload is refused unless it is that version, an edgebreaker mesh
// without metadata, whose counts fit the limits. Returns 0 with the counts,
// or WSS_ERR_CORRUPT.
int read_varint(const uint8_t *b, size_t len, size_t *off, uint32_t *v)
{
    uint64_t x = 0;
    for (int i = 0; i < 5; i++) {
        if (*off >= len)
            return WSS_ERR_CORRUPT;
        const uint8_t c = b[(*off)++];
        x |= uint64_t(c & 0x7f) << (7 * i);
        if (!(c & 0x80)) {
            if (x > 0xffffffffu)
                return WSS_ERR_CORRUPT;
            *v = uint32_t(x);
            return 0;
        }
    }
    return WSS_ERR_CORRUPT;
}

int connectivity_counts(const uint8_t *b, size_t len, uint32_t *nverts, uint32_t *nfaces,
                        uint32_t *nsplit)
{
    // "DRACO", major 2, minor 2, encoder type 1 (mesh), method 1 (edgebreaker),
    // flags (uint16, bit 15: metadata), then the traversal type (uint8)
    if (len < 12 || std::memcmp(b, "DRACO", 5) != 0 || b[5] != 2 || b[6] != 2 || b[7] != 1 ||
        b[8] != 1 || (b[10] & 0x80))
        return WSS_ERR_CORRUPT;
    size_t off = 12;
    uint32_t nsym = 0;
    if (read_varint(b, len, &off, nverts) || read_varint(b, len, &off, nfaces) || off >= len)
        return WSS_ERR_CORRUPT;
    off++; // num_attribute_data
    if (read_varint(b, len, &off, &nsym) || read_varint(b, len, &off, nsplit))
        return WSS_ERR_CORRUPT;
    return 0;
}

int decode(const uint8_t *bytes, size_t len, int32_t **q_out, int32_t *nv_out, int32_t **tri_out,
           int32_t *nf_out, char *err, size_t errlen)
{
    uint32_t cv = 0, cf = 0, cs = 0;
    if (connectivity_counts(bytes, len, &cv, &cf, &cs) != 0)
        return fail(WSS_ERR_CORRUPT, err, errlen,
                    "the base mesh is not a Draco 2.2 edgebreaker mesh without metadata");
    if (cf < 1 || cf > kMaxCount || cv > kMaxCount || cs > cf)
        return fail(WSS_ERR_CORRUPT, err, errlen, "the base mesh's Draco counts are impossible");
    draco::DecoderBuffer db;
    db.Init(reinterpret_cast<const char *>(bytes), len);
    auto type = draco::Decoder::GetEncodedGeometryType(&db);
    if (!type.ok() || type.value() != draco::TRIANGULAR_MESH)
        return fail(WSS_ERR_CORRUPT, err, errlen, "the base mesh is not a Draco triangle mesh");
    draco::Decoder dec;
    auto so = dec.DecodeMeshFromBuffer(&db);
    if (!so.ok()) {
        if (err && errlen)
            std::snprintf(err, errlen, "Draco could not decode the base mesh: %s",
                          so.status().error_msg());
        return WSS_ERR_CORRUPT;
    }
    std::unique_ptr<draco::Mesh> mesh = std::move(so).value();
    if (!mesh)
        return fail(WSS_ERR_CORRUPT, err, errlen, "Draco returned no base mesh");
    const int64_t nv = mesh->num_points(), nf = mesh->num_faces();
    if (nv < 3 || nf < 1 || nv > kMaxCount || nf > kMaxCount)
        return fail(WSS_ERR_CORRUPT, err, errlen, "the base mesh has an impossible size");
    const draco::PointAttribute *att =
        mesh->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    if (!att || att->num_components() != 3 || att->data_type() != draco::DT_INT32 ||
        att->size() == 0 || mesh->num_attributes() != 1)
        return fail(WSS_ERR_CORRUPT, err, errlen,
                    "the base mesh does not have exactly one integer xyz position attribute");

    int32_t *q = static_cast<int32_t *>(std::malloc(3 * size_t(nv) * sizeof(int32_t)));
    int32_t *tri = static_cast<int32_t *>(std::malloc(3 * size_t(nf) * sizeof(int32_t)));
    if (!q || !tri) {
        std::free(q);
        std::free(tri);
        return fail(WSS_ERR_NOMEM, err, errlen, "out of memory");
    }
    const char *bad = nullptr;
    for (int64_t v = 0; v < nv && !bad; v++) {
        const draco::AttributeValueIndex avi =
            att->mapped_index(draco::PointIndex(static_cast<uint32_t>(v)));
        int32_t u[3];
        if (avi.value() >= att->size() || !att->ConvertValue<int32_t>(avi, 3, u)) {
            bad = "a base vertex has no position";
            break;
        }
        for (int k = 0; k < 3; k++) {
            if (u[k] <= -kMaxUnits || u[k] >= kMaxUnits) {
                bad = "a base coordinate is outside the lattice";
                break;
            }
            q[3 * v + k] = u[k] * kUnit;
        }
    }
    for (int64_t f = 0; f < nf && !bad; f++) {
        const draco::Mesh::Face &face = mesh->face(draco::FaceIndex(static_cast<uint32_t>(f)));
        for (int k = 0; k < 3; k++) {
            const uint32_t id = face[k].value();
            if (id >= uint64_t(nv)) {
                bad = "a base face refers to a vertex that does not exist";
                break;
            }
            tri[3 * f + k] = static_cast<int32_t>(id);
        }
        if (!bad && (tri[3 * f] == tri[3 * f + 1] || tri[3 * f] == tri[3 * f + 2] ||
                     tri[3 * f + 1] == tri[3 * f + 2]))
            bad = "a base face repeats a vertex";
    }
    if (bad) {
        std::free(q);
        std::free(tri);
        return fail(WSS_ERR_CORRUPT, err, errlen, bad);
    }
    if (!canonical_order(q, nv, tri, nf)) {
        std::free(q);
        std::free(tri);
        return fail(WSS_ERR_NOMEM, err, errlen, "out of memory");
    }
    *q_out = q;
    *tri_out = tri;
    *nv_out = static_cast<int32_t>(nv);
    *nf_out = static_cast<int32_t>(nf);
    return WSS_OK;
}

} // namespace

#endif // WSS_HAVE_DRACO

extern "C" int wss_base_encode(const int32_t *q, int32_t nv, const int32_t *tri, int32_t nf,
                               uint8_t **bytes, size_t *len, char *err, size_t errlen)
{
    if (!bytes || !len)
        return WSS_ERR_INVAL;
    *bytes = nullptr;
    *len = 0;
    if (!q || !tri || nv < 3 || nf < 1 || nv > kMaxCount || nf > kMaxCount)
        return fail(WSS_ERR_INVAL, err, errlen, "the base mesh is empty or too large");
    for (int64_t i = 0; i < 3 * int64_t(nv); i++)
        if (q[i] % kUnit != 0 || q[i] <= -int64_t(kMaxUnits) * kUnit ||
            q[i] >= int64_t(kMaxUnits) * kUnit)
            return fail(WSS_ERR_INVAL, err, errlen,
                        "a base coordinate is not a whole lattice unit within 2^30");
    for (int64_t i = 0; i < 3 * int64_t(nf); i++)
        if (tri[i] < 0 || tri[i] >= nv)
            return fail(WSS_ERR_INDEX, err, errlen, "a base face refers to a missing vertex");
#ifdef WSS_HAVE_DRACO
    try {
        return encode(q, nv, tri, nf, bytes, len, err, errlen);
    } catch (const std::bad_alloc &) {
        return fail(WSS_ERR_NOMEM, err, errlen, "out of memory in Draco");
    } catch (...) {
        return fail(WSS_ERR_INVAL, err, errlen, "Draco failed while encoding the base mesh");
    }
#else
    return fail(WSS_ERR_UNSUPPORTED, err, errlen, "this build has no Draco: base coding is off");
#endif
}

extern "C" int wss_base_counts(const uint8_t *bytes, size_t len, int64_t *nverts, int64_t *nfaces)
{
    uint32_t cv = 0, cf = 0, cs = 0;
    if (!bytes || connectivity_counts(bytes, len, &cv, &cf, &cs) != 0)
        return WSS_ERR_CORRUPT;
    // the split symbols add vertex slots of their own (Draco's corner table
    // holds num_encoded_vertices + num_encoded_split_symbols vertices)
    *nverts = int64_t(cv) + cs;
    *nfaces = cf;
    return 0;
}

extern "C" int wss_base_decode(const uint8_t *bytes, size_t len, int32_t **q, int32_t *nv,
                               int32_t **tri, int32_t *nf, char *err, size_t errlen)
{
    if (!q || !nv || !tri || !nf)
        return WSS_ERR_INVAL;
    *q = nullptr;
    *tri = nullptr;
    *nv = *nf = 0;
    if (!bytes || len == 0)
        return fail(WSS_ERR_CORRUPT, err, errlen, "the base mesh payload is empty");
#ifdef WSS_HAVE_DRACO
    try {
        return decode(bytes, len, q, nv, tri, nf, err, errlen);
    } catch (const std::bad_alloc &) {
        return fail(WSS_ERR_NOMEM, err, errlen, "out of memory in Draco");
    } catch (...) {
        return fail(WSS_ERR_CORRUPT, err, errlen, "Draco failed while decoding the base mesh");
    }
#else
    return fail(WSS_ERR_UNSUPPORTED, err, errlen, "this build has no Draco: base coding is off");
#endif
}
