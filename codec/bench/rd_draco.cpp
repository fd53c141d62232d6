// Whole-mesh Draco coding for the rate-distortion benchmark: the thin C++
// file that reaches the Draco library on the benchmark's side (the codec's
// own Draco adapter, base_draco.cpp, codes lattice integers losslessly; this
// one quantises float positions the way draco_encoder does).
#include "rd_draco.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <time.h>

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>

namespace
{

int fail(int rc, char *err, size_t errlen, const char *what, const char *msg)
{
    if (err && errlen)
        std::snprintf(err, errlen, "%s%s%s", what, msg && *msg ? ": " : "", msg ? msg : "");
    return rc;
}

int encode(const WssMesh *m, int qp, int cl, uint8_t **bytes, size_t *len, char *err, size_t errlen)
{
    draco::Mesh mesh;
    mesh.set_num_points(static_cast<uint32_t>(m->nv));
    draco::GeometryAttribute ga;
    ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
            3 * sizeof(float), 0);
    const int att_id = mesh.AddAttribute(ga, true, static_cast<uint32_t>(m->nv));
    if (att_id < 0)
        return fail(WSS_ERR_NOMEM, err, errlen, "Draco could not make the position attribute", "");
    draco::PointAttribute *att = mesh.attribute(att_id);
    for (int32_t v = 0; v < m->nv; v++) {
        // A mesh file read by draco_encoder holds single precision positions.
        const float p[3] = {static_cast<float>(m->pos[3 * int64_t(v)]),
                            static_cast<float>(m->pos[3 * int64_t(v) + 1]),
                            static_cast<float>(m->pos[3 * int64_t(v) + 2])};
        att->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(v)), p);
    }
    mesh.SetNumFaces(static_cast<size_t>(m->nf));
    for (int32_t f = 0; f < m->nf; f++) {
        draco::Mesh::Face face;
        for (int k = 0; k < 3; k++)
            face[k] = draco::PointIndex(static_cast<uint32_t>(m->tri[3 * int64_t(f) + k]));
        mesh.SetFace(draco::FaceIndex(static_cast<uint32_t>(f)), face);
    }

    // draco_encoder (tools/draco_encoder.cc): speed = 10 - cl for both the
    // encoder and the decoder speed, position quantisation -qp; the encoder
    // picks edgebreaker itself at these speeds.
    draco::Encoder enc;
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, qp);
    enc.SetSpeedOptions(10 - cl, 10 - cl);
    draco::EncoderBuffer buf;
    const draco::Status st = enc.EncodeMeshToBuffer(mesh, &buf);
    if (!st.ok()) return fail(WSS_ERR_INVAL, err, errlen, "Draco encoding failed", st.error_msg());
    *len = buf.size();
    *bytes = static_cast<uint8_t *>(std::malloc(buf.size() ? buf.size() : 1));
    if (!*bytes) return fail(WSS_ERR_NOMEM, err, errlen, "out of memory", "");
    std::memcpy(*bytes, buf.data(), buf.size());
    return 0;
}

int decode(const uint8_t *bytes, size_t len, WssMesh *out, char *err, size_t errlen)
{
    draco::DecoderBuffer db;
    db.Init(reinterpret_cast<const char *>(bytes), len);
    draco::Decoder dec;
    auto res = dec.DecodeMeshFromBuffer(&db);
    if (!res.ok())
        return fail(WSS_ERR_CORRUPT, err, errlen, "Draco decoding failed",
                    res.status().error_msg());
    const std::unique_ptr<draco::Mesh> mesh = std::move(res).value();
    const draco::PointAttribute *att = mesh->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    if (!att) return fail(WSS_ERR_CORRUPT, err, errlen, "Draco stream without positions", "");
    int rc = wss_mesh_alloc(out, static_cast<int32_t>(mesh->num_points()),
                            static_cast<int32_t>(mesh->num_faces()));
    if (rc) return fail(rc, err, errlen, "out of memory", "");
    for (uint32_t p = 0; p < mesh->num_points(); p++) {
        float v[3];
        att->GetMappedValue(draco::PointIndex(p), v);
        for (int k = 0; k < 3; k++)
            out->pos[3 * int64_t(p) + k] = v[k];
    }
    for (uint32_t f = 0; f < mesh->num_faces(); f++) {
        const draco::Mesh::Face &face = mesh->face(draco::FaceIndex(f));
        for (int k = 0; k < 3; k++)
            out->tri[3 * int64_t(f) + k] = static_cast<int32_t>(face[k].value());
    }
    return 0;
}

} // namespace

extern "C" int rd_draco_encode(const WssMesh *m, int qp, int cl, uint8_t **bytes, size_t *len,
                               char *err, size_t errlen)
{
    if (!m || !bytes || !len || qp < 1 || qp > 30 || cl < 0 || cl > 10) return WSS_ERR_INVAL;
    try {
        return encode(m, qp, cl, bytes, len, err, errlen);
    } catch (const std::exception &e) {
        return fail(WSS_ERR_NOMEM, err, errlen, "Draco encoding failed", e.what());
    }
}

extern "C" int rd_draco_decode(const uint8_t *bytes, size_t len, WssMesh *out, char *err,
                               size_t errlen)
{
    if (!bytes || !out) return WSS_ERR_INVAL;
    try {
        return decode(bytes, len, out, err, errlen);
    } catch (const std::exception &e) {
        return fail(WSS_ERR_NOMEM, err, errlen, "Draco decoding failed", e.what());
    }
}

namespace
{

double clock_ms(int thread_clock)
{
    struct timespec ts;
    clock_gettime(thread_clock ? CLOCK_THREAD_CPUTIME_ID : CLOCK_MONOTONIC, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

} // namespace

extern "C" double rd_draco_decode_ms(const uint8_t *bytes, size_t len, int thread_clock)
{
    try {
        draco::DecoderBuffer db;
        db.Init(reinterpret_cast<const char *>(bytes), len);
        draco::Decoder dec;
        const double t0 = clock_ms(thread_clock);
        auto res = dec.DecodeMeshFromBuffer(&db);
        const double t1 = clock_ms(thread_clock);
        if (!res.ok()) return -1;
        return t1 - t0;
    } catch (const std::exception &) {
        return -1;
    }
}
