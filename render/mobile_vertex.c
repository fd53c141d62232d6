/* Mobile vertex stages (TMP, TL and TVL of Equation 1, Tack et al. 2004, for
 * the paper's fixed-point PocketGL profile): 64-bit integer transform of
 * 16.16 positions to clip space with codes for the near plane, the sides and
 * the guard band; intensity-only lighting (one intensity per vertex, OpenGL
 * 1.x's diffuse and ambient terms reduced to grey) in object space; the
 * projection to 28.4 sub-pixels with one integer reciprocal per vertex.
 * Integer only: compiled with -mgeneral-regs-only on x86-64. */
#include "mobile_internal.h"

#include <string.h>

void wss_rm_xbounds(int32_t nv, const int32_t *xpos, int32_t lo[3], int32_t hi[3])
{
    for (int c = 0; c < 3; c++)
        lo[c] = hi[c] = xpos[c];
    for (int32_t i = 1; i < nv; i++)
        for (int c = 0; c < 3; c++) {
            int32_t v = xpos[3 * i + c];
            lo[c] = v < lo[c] ? v : lo[c];
            hi[c] = v > hi[c] ? v : hi[c];
        }
}

void wss_rm_transform(WssRender *r, const int32_t *xpos, WssRenderCounters *k)
{
    const WssMobileState *ms = r->mob;
    int32_t n = r->mesh->nv;
    int32_t *clip = r->mclip;
    uint8_t *code = r->code;
    const int sh = ms->tshift;
    const int64_t m00 = ms->m[0][0], m01 = ms->m[0][1], m02 = ms->m[0][2], t0 = ms->t[0];
    const int64_t m10 = ms->m[1][0], m11 = ms->m[1][1], m12 = ms->m[1][2], t1 = ms->t[1];
    const int64_t m20 = ms->m[2][0], m21 = ms->m[2][1], m22 = ms->m[2][2], t2 = ms->t[2];
    const int64_t m30 = ms->m[3][0], m31 = ms->m[3][1], m32 = ms->m[3][2], t3 = ms->t[3];
    int64_t clipped = 0;
    for (int32_t i = 0; i < n; i++) {
        int64_t x = xpos[3 * i], y = xpos[3 * i + 1], z = xpos[3 * i + 2];
        int64_t cx = (m00 * x + m01 * y + m02 * z + t0) >> sh;
        int64_t cy = (m10 * x + m11 * y + m12 * z + t1) >> sh;
        int64_t cz = (m20 * x + m21 * y + m22 * z + t2) >> sh;
        int64_t cw = (m30 * x + m31 * y + m32 * z + t3) >> sh;
        clip[4 * i] = (int32_t)cx;
        clip[4 * i + 1] = (int32_t)cy;
        clip[4 * i + 2] = (int32_t)cz;
        clip[4 * i + 3] = (int32_t)cw;
        /* inside, the common case: -w <= x, y, z <= w in three unsigned tests */
        uint64_t w2 = (uint64_t)cw * 2;
        if (cw >= 0 && (uint64_t)(cx + cw) <= w2 && (uint64_t)(cy + cw) <= w2 &&
            (uint64_t)(cz + cw) <= w2) {
            code[i] = 0;
            continue;
        }
        unsigned c = (unsigned)(cx < -cw) | (unsigned)(cx > cw) << 1 |
                     (unsigned)(cy < -cw) << 2 | (unsigned)(cy > cw) << 3 |
                     (unsigned)(cz < -cw) << 4 | (unsigned)(cz > cw) << 5;
        if (c & ~(unsigned)CLIP_NEAR) {
            /* beyond a side: within the guard band it is still drawn in
             * screen space, beyond it, it is clipped like the near plane's */
            int64_t g = cw * (1 << WSS_RM_GUARD_BITS);
            if (cw < 1 || cx > g || cx < -g || cy > g || cy < -g || cz > WSS_RM_ZGUARD * cw)
                c |= CODE_GUARD;
        }
        code[i] = (uint8_t)c;
        clipped += (c & (CLIP_NEAR | CODE_GUARD)) != 0;
    }
    k->clipped += clipped;
}

static inline int bits64(uint64_t v) { return v ? 64 - __builtin_clzll(v) : 0; }

static uint64_t isqrt64(uint64_t v);

void wss_rm_normals(WssRender *r, const int32_t *xpos)
{
    const WssRenderMesh *m = r->mesh;
    int64_t *acc = r->mnormals;
    const int sh = r->mob->nshift;
    int32_t nv = m->nv;
    memset(acc, 0, (size_t)nv * 3 * sizeof *acc);
    for (int32_t f = 0; f < m->nf; f++) {
        const int32_t *t = m->tri + 3 * f;
        if ((uint32_t)t[0] >= (uint32_t)nv || (uint32_t)t[1] >= (uint32_t)nv ||
            (uint32_t)t[2] >= (uint32_t)nv)
            continue;
        const int32_t *a = xpos + 3 * t[0], *b = xpos + 3 * t[1], *c = xpos + 3 * t[2];
        int64_t e1[3], e2[3];
        for (int j = 0; j < 3; j++)
            e1[j] = ((int64_t)b[j] - a[j]) >> sh, e2[j] = ((int64_t)c[j] - a[j]) >> sh;
        /* below 2^55 each: 256 faces a vertex cannot overflow the sums */
        int64_t n[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                         e1[0] * e2[1] - e1[1] * e2[0] };
        for (int k = 0; k < 3; k++)
            for (int j = 0; j < 3; j++)
                acc[3 * t[k] + j] += n[j];
    }
    for (int32_t i = 0; i < nv; i++) {
        int64_t *v = acc + 3 * i;
        uint64_t mx = 0;
        for (int j = 0; j < 3; j++)
            mx |= (uint64_t)(v[j] < 0 ? -v[j] : v[j]);
        if (!mx) {
            v[0] = 0, v[1] = 0, v[2] = (int64_t)1 << 30; /* unused vertex: (0, 0, 1) */
            continue;
        }
        int s = bits64(mx) - 30;
        int64_t q[3];
        for (int j = 0; j < 3; j++)
            q[j] = s > 0 ? v[j] >> s : v[j] * ((int64_t)1 << -s);
        int64_t len = (int64_t)isqrt64((uint64_t)(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]));
        for (int j = 0; j < 3; j++)
            v[j] = len > 0 ? q[j] * ((int64_t)1 << 30) / len : 0;
    }
}

/* Integer square root (floor) of v. */
static uint64_t isqrt64(uint64_t v)
{
    if (v < 2)
        return v;
    uint64_t x = (uint64_t)1 << ((bits64(v) + 1) / 2); /* >= sqrt(v) */
    for (;;) {
        uint64_t y = (x + v / x) / 2;
        if (y >= x)
            return x;
        x = y;
    }
}

static inline uint32_t load_bits(const float *p)
{
    uint32_t b;
    memcpy(&b, p, sizeof b);
    return b;
}

static inline int64_t dot3(const int32_t a[3], const int32_t b[3])
{
    return (int64_t)a[0] * b[0] + (int64_t)a[1] * b[1] + (int64_t)a[2] * b[2];
}

/* Q30 power by squaring. */
static int64_t pow_q30(int64_t b, int e)
{
    int64_t r = (int64_t)1 << 30;
    while (e > 0) {
        if (e & 1)
            r = (r * b) >> 30;
        b = (b * b) >> 30;
        e >>= 1;
    }
    return r;
}

/* Intensity (16.16) of vertex i, and its texture coordinates. */
static void shade(const WssRender *r, const int32_t *xpos, int32_t i, MVert *o, MTex *tx,
                  WssRenderCounters *k)
{
    const WssMobileState *ms = r->mob;
    const WssRenderMesh *m = r->mesh;
    if (tx && m->uv) {
        tx->u = wss_rm_float_bits_to_fixed(load_bits(m->uv + 2 * i), 16);
        tx->v = wss_rm_float_bits_to_fixed(load_bits(m->uv + 2 * i + 1), 16);
    } else if (tx) {
        tx->u = tx->v = 0;
    }
    if (!ms->lighting) {
        o->i = 1 << 16;
        return;
    }
    int32_t n[3];
    if (r->obj_normals) {
        const float *nf = r->obj_normals + 3 * i;
        for (int c = 0; c < 3; c++)
            n[c] = wss_rm_float_bits_to_fixed(load_bits(nf + c), 30);
    } else {
        for (int c = 0; c < 3; c++)
            n[c] = (int32_t)r->mnormals[3 * i + c];
    }
    int32_t ne[3];
    if (!ms->similarity) {
        /* eye-space normal through the normal matrix, renormalised */
        const int32_t *N = ms->nrm;
        int64_t e[3];
        for (int c = 0; c < 3; c++)
            e[c] = ((int64_t)N[3 * c] * n[0] + (int64_t)N[3 * c + 1] * n[1] +
                    (int64_t)N[3 * c + 2] * n[2]) >> 30;
        uint64_t l2 = (uint64_t)(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        int64_t len = (int64_t)isqrt64(l2);
        for (int c = 0; c < 3; c++)
            ne[c] = len > 0 ? (int32_t)(e[c] * ((int64_t)1 << 30) / len) : 0;
    }
    int64_t I = ms->base_intensity;
    for (int li = 0; li < ms->nlights; li++) {
        const MLight *l = &ms->light[li];
        k->light_evals++;
        int64_t ndl, att = 1 << 16;
        if (l->type == MLIGHT_DIRECTIONAL) {
            ndl = dot3(ms->similarity ? n : ne, l->dir) >> 30;
        } else {
            const int32_t *p = xpos + 3 * i;
            int64_t L[3] = { l->pos[0] - p[0], l->pos[1] - p[1], l->pos[2] - p[2] };
            uint64_t mx = 0;
            for (int c = 0; c < 3; c++)
                mx |= (uint64_t)(L[c] < 0 ? -L[c] : L[c]);
            int s = bits64(mx) - 30;
            s = s < 0 ? 0 : s;
            int32_t Ls[3] = { (int32_t)(L[0] >> s), (int32_t)(L[1] >> s), (int32_t)(L[2] >> s) };
            int64_t d = (int64_t)isqrt64((uint64_t)dot3(Ls, Ls));
            if (d < 1)
                d = 1;
            /* in object space: exact for a similarity modelview, an
             * approximation under non-uniform scales */
            ndl = dot3(n, Ls) / d;
            if (l->attenuated) {
                int64_t dq = d << s; /* 16.16 object distance */
                int64_t den = l->k0 + ((l->k1 * dq) >> 16) + ((((l->k2 * dq) >> 16) * dq) >> 16);
                att = den > 0 ? ((int64_t)1 << 32) / den : (int64_t)1 << 32;
            }
            if (l->type == MLIGHT_SPOT) {
                int64_t cs = -dot3(l->spot_dir, Ls) / d;
                if (l->spot_cos != INT32_MIN && cs < l->spot_cos)
                    continue; /* outside the cone: no contribution at all */
                att = (att * pow_q30(cs > 0 ? cs : 0, l->spot_exp)) >> 30;
            }
        }
        int64_t c = l->ambient;
        if (ndl > 0) {
            k->light_hits++;
            c += (ndl * l->diffuse) >> 30;
        }
        I += (att * c) >> 16;
    }
    const int64_t top = (int64_t)(WSS_RM_LUT_SIZE - 1) << 8;
    o->i = (int32_t)(I < 0 ? 0 : I > top ? top : I);
}

void wss_rm_light_one(WssRender *r, const int32_t *xpos, int32_t i, WssRenderCounters *k)
{
    shade(r, xpos, i, &r->mv[i], r->s.shading == WSS_SHADE_TEXTURE ? &r->mtex[i] : NULL, k);
    r->code[i] |= CODE_LIT;
    k->lit_clip++;
}

/* A unit normal's component (|v| <= 1) from its float bits to 2.30,
 * without branches: the mantissa shifted by the exponent. */
static inline int32_t unit_to_q30(uint32_t bits)
{
    int e = (int)(bits >> 23 & 0xff);
    e = e > 127 ? 127 : e;
    int sh = 127 - e;
    sh = sh > 62 ? 62 : sh;
    int64_t v = (int64_t)((bits & 0x7fffff) | 0x800000) << 7 >> sh;
    int64_t neg = -(int64_t)(bits >> 31);
    return (int32_t)((v ^ neg) - neg);
}

/* The convention's case (one directional light, a similarity modelview, no
 * texture coordinates) as a tight loop: I = I0 + max(0, n . L) d. */
static int simple_case(const WssRender *r)
{
    const WssMobileState *ms = r->mob;
    return ms->lighting && ms->similarity && ms->nlights == 1 &&
           ms->light[0].type == MLIGHT_DIRECTIONAL && r->s.shading != WSS_SHADE_TEXTURE;
}

static int64_t light_simple(WssRender *r, WssRenderCounters *k)
{
    const WssMobileState *ms = r->mob;
    const MLight *l = &ms->light[0];
    const int64_t L0 = l->dir[0], L1 = l->dir[1], L2 = l->dir[2], dif = l->diffuse;
    const int64_t I0 = (int64_t)ms->base_intensity + l->ambient;
    const int64_t top = (int64_t)(WSS_RM_LUT_SIZE - 1) << 8;
    const float *nf = r->obj_normals;
    const int64_t *ni = r->mnormals;
    const int32_t *clip = r->mclip;
    uint8_t *code = r->code;
    MVert *mv = r->mv;
    int32_t n = r->mesh->nv;
    int64_t lit = 0, hits = 0;
    for (int32_t i = 0; i < n; i++) {
        if (code[i] & (CLIP_NEAR | CODE_GUARD))
            continue;
        MVert *o = &mv[i];
        int64_t ndl;
        if (nf)
            ndl = (unit_to_q30(load_bits(nf + 3 * i)) * L0 +
                   unit_to_q30(load_bits(nf + 3 * i + 1)) * L1 +
                   unit_to_q30(load_bits(nf + 3 * i + 2)) * L2) >> 30;
        else
            ndl = (ni[3 * i] * L0 + ni[3 * i + 1] * L1 + ni[3 * i + 2] * L2) >> 30;
        hits += ndl > 0;
        int64_t I = I0 + (ndl > 0 ? (ndl * dif) >> 30 : 0);
        o->i = (int32_t)(I < 0 ? 0 : I > top ? top : I);
        wss_rm_project(ms, clip + 4 * i, o, NULL);
        code[i] |= CODE_LIT;
        lit++;
    }
    k->light_evals += lit;
    k->light_hits += hits;
    return lit;
}

void wss_rm_light(WssRender *r, const int32_t *xpos, WssRenderCounters *k)
{
    const WssMobileState *ms = r->mob;
    int32_t n = r->mesh->nv;
    uint8_t *code = r->code;
    const int32_t *clip = r->mclip;
    MVert *mv = r->mv;
    int64_t lit = 0;
    if (simple_case(r)) {
        int64_t lit_simple = light_simple(r, k);
        k->lit += lit_simple;
        k->lit_fast += lit_simple;
        return;
    }
    int textured = r->s.shading == WSS_SHADE_TEXTURE;
    for (int32_t i = 0; i < n; i++) {
        if (code[i] & (CLIP_NEAR | CODE_GUARD))
            continue;
        MTex *tx = textured ? &r->mtex[i] : NULL;
        shade(r, xpos, i, &mv[i], tx, k);
        wss_rm_project(ms, clip + 4 * i, &mv[i], tx);
        code[i] |= CODE_LIT;
        lit++;
    }
    k->lit += lit;
}
