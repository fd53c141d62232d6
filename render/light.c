/* Desktop vertex stage 2 (L * pshaded * TL + TVL in Equation 1 of Tack et al.
 * 2004): OpenGL 1.x fixed-function lighting (specification 1.5, section
 * 2.14.1: ambient, diffuse, specular; directional, point with attenuation,
 * spot with cut-off; infinite viewer) of the vertices inside the view volume,
 * and their viewport mapping (section 2.11.1). Runs before face culling. */
#include "internal.h"

#include <math.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

/* Round to nearest (even), like lrintf, without its library call. */
static inline int32_t round_i32(float x)
{
#if defined(__SSE2__)
    return _mm_cvtss_si32(_mm_set_ss(x));
#else
    return (int32_t)lrintf(x);
#endif
}

/* Window position of a clip-space point: x right, y down, depth in [0, 1],
 * the position snapped to sub-pixels. */
void wss_rd_viewport(const WssRender *r, const float clip[4], RVert *o)
{
    float iw = 1.0f / clip[3];
    float sx = (clip[0] * iw + 1.0f) * (0.5f * (float)r->w);
    float sy = (1.0f - clip[1] * iw) * (0.5f * (float)r->h);
    o->X = round_i32(sx * (float)WSS_SUBPIX);
    o->Y = round_i32(sy * (float)WSS_SUBPIX);
    o->z = (clip[2] * iw + 1.0f) * 0.5f;
    o->iw = iw;
}

static float powi_f(float b, float e)
{
    return e == 0.0f ? 1.0f : powf(b, e);
}

/* The colour of vertex i (0..255 per channel) and its texture coordinates. */
static void shade(const WssRender *r, int32_t i, RVert *o, WssRenderCounters *k)
{
    const WssRenderMesh *m = r->mesh;
    const WssRenderSettings *s = &r->s;
    if (m->uv) {
        o->u = m->uv[2 * i];
        o->v = m->uv[2 * i + 1];
    } else {
        o->u = o->v = 0.0f;
    }
    const WssMaterial *mat = &s->material;
    if (!s->lighting) {
        o->r = mat->diffuse[0] * 255.0f;
        o->g = mat->diffuse[1] * 255.0f;
        o->b = mat->diffuse[2] * 255.0f;
        return;
    }
    const float *N = r->nrm, *on = r->obj_normals + 3 * i;
    float n[3];
    for (int c = 0; c < 3; c++)
        n[c] = N[c * 3] * on[0] + N[c * 3 + 1] * on[1] + N[c * 3 + 2] * on[2];
    float nl = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    if (nl > 0.0f) {
        nl = 1.0f / sqrtf(nl);
        n[0] *= nl, n[1] *= nl, n[2] *= nl;
    }
    float col[3];
    for (int c = 0; c < 3; c++)
        col[c] = mat->emission[c] + s->global_ambient[c] * mat->ambient[c];
    int have_eye = 0;
    float e[3] = { 0, 0, 0 };
    for (int li = 0; li < WSS_RENDER_MAX_LIGHTS; li++) {
        const WssLight *l = &s->lights[li];
        if (!l->enabled)
            continue;
        k->light_evals++;
        float L[3], att = 1.0f;
        if (l->type == WSS_LIGHT_DIRECTIONAL) {
            L[0] = l->position[0], L[1] = l->position[1], L[2] = l->position[2];
            float ll = sqrtf(L[0] * L[0] + L[1] * L[1] + L[2] * L[2]);
            if (ll > 0.0f)
                L[0] /= ll, L[1] /= ll, L[2] /= ll;
        } else {
            if (!have_eye) {
                const float *M = r->mvm, *p = m->pos + 3 * i;
                for (int c = 0; c < 3; c++)
                    e[c] = M[c] * p[0] + M[4 + c] * p[1] + M[8 + c] * p[2] + M[12 + c];
                have_eye = 1;
            }
            L[0] = l->position[0] - e[0];
            L[1] = l->position[1] - e[1];
            L[2] = l->position[2] - e[2];
            float d = sqrtf(L[0] * L[0] + L[1] * L[1] + L[2] * L[2]);
            if (d > 0.0f)
                L[0] /= d, L[1] /= d, L[2] /= d;
            att = 1.0f / (l->attenuation[0] + l->attenuation[1] * d + l->attenuation[2] * d * d);
            if (l->type == WSS_LIGHT_SPOT) {
                const float *sd = l->spot_dir;
                float sl = sqrtf(sd[0] * sd[0] + sd[1] * sd[1] + sd[2] * sd[2]);
                float cs = -(L[0] * sd[0] + L[1] * sd[1] + L[2] * sd[2]) / (sl > 0 ? sl : 1);
                float cut = cosf(l->spot_cutoff * 0.017453292519943295f);
                if (l->spot_cutoff < 90.0f && cs < cut)
                    continue; /* outside the cone: no contribution at all */
                att *= powi_f(cs > 0 ? cs : 0, l->spot_exponent);
            }
        }
        float ndl = n[0] * L[0] + n[1] * L[1] + n[2] * L[2];
        for (int c = 0; c < 3; c++)
            col[c] += att * l->ambient[c] * mat->ambient[c];
        if (ndl <= 0.0f)
            continue;
        k->light_hits++;
        float h[3] = { L[0], L[1], L[2] + 1.0f };
        float hl = sqrtf(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
        float ndh = hl > 0 ? (n[0] * h[0] + n[1] * h[1] + n[2] * h[2]) / hl : 0;
        float spec = ndh > 0 ? powi_f(ndh, mat->shininess) : 0;
        for (int c = 0; c < 3; c++)
            col[c] += att * (ndl * l->diffuse[c] * mat->diffuse[c] +
                             spec * l->specular[c] * mat->specular[c]);
    }
    for (int c = 0; c < 3; c++)
        col[c] = (col[c] < 0 ? 0 : col[c] > 1 ? 1 : col[c]) * 255.0f;
    o->r = col[0], o->g = col[1], o->b = col[2];
}

/* Only one light, directional, no specular: the convention's case, kept as a
 * tight loop because every frame of the tools and benchmarks runs it. */
static int simple_case(const WssRender *r)
{
    const WssRenderSettings *s = &r->s;
    if (!s->lighting || !r->obj_normals || r->mesh->uv)
        return 0;
    int n = 0;
    for (int li = 0; li < WSS_RENDER_MAX_LIGHTS; li++)
        if (s->lights[li].enabled) {
            const WssLight *l = &s->lights[li];
            if (li != 0 || l->type != WSS_LIGHT_DIRECTIONAL)
                return 0;
            n++;
        }
    const WssMaterial *m = &s->material;
    for (int c = 0; c < 3; c++)
        if (m->specular[c] != 0.0f || s->lights[0].ambient[c] != 0.0f)
            return 0;
    return n == 1;
}

void wss_rd_light_one(WssRender *r, int32_t i, WssRenderCounters *k)
{
    shade(r, i, &r->sv[i], k);
    r->code[i] |= CODE_LIT;
    k->lit_clip++;
}

void wss_rd_light(WssRender *r, WssRenderCounters *k)
{
    int32_t n = r->mesh->nv;
    uint8_t *code = r->code;
    const float *clip = r->clip;
    RVert *sv = r->sv;
    int64_t lit = 0;
    if (simple_case(r)) {
        const WssRenderSettings *s = &r->s;
        const WssLight *l = &s->lights[0];
        float L[3] = { l->position[0], l->position[1], l->position[2] };
        float ll = sqrtf(L[0] * L[0] + L[1] * L[1] + L[2] * L[2]);
        if (ll > 0)
            L[0] /= ll, L[1] /= ll, L[2] /= ll;
        float base[3], dif[3];
        for (int c = 0; c < 3; c++) {
            base[c] = s->material.emission[c] + s->global_ambient[c] * s->material.ambient[c];
            dif[c] = l->diffuse[c] * s->material.diffuse[c];
        }
        /* the light direction taken back to object space: n_eye . L = n_obj . (N^T L) */
        const float *N = r->nrm, *on = r->obj_normals;
        float Lo[3];
        for (int c = 0; c < 3; c++)
            Lo[c] = N[c] * L[0] + N[3 + c] * L[1] + N[6 + c] * L[2];
        int64_t hits = 0;
        for (int32_t i = 0; i < n; i++) {
            if (code[i])
                continue;
            RVert *o = &sv[i];
            const float *q = on + 3 * i;
            float ex = N[0] * q[0] + N[1] * q[1] + N[2] * q[2];
            float ey = N[3] * q[0] + N[4] * q[1] + N[5] * q[2];
            float ez = N[6] * q[0] + N[7] * q[1] + N[8] * q[2];
            float len2 = ex * ex + ey * ey + ez * ez;
            float ndl = q[0] * Lo[0] + q[1] * Lo[1] + q[2] * Lo[2];
            ndl = len2 > 0.0f ? ndl / sqrtf(len2) : ndl;
            float d = ndl > 0.0f ? ndl : 0.0f;
            hits += ndl > 0.0f;
            float cr = base[0] + d * dif[0], cg = base[1] + d * dif[1], cb = base[2] + d * dif[2];
            o->r = (cr > 1.0f ? 1.0f : cr) * 255.0f;
            o->g = (cg > 1.0f ? 1.0f : cg) * 255.0f;
            o->b = (cb > 1.0f ? 1.0f : cb) * 255.0f;
            o->u = o->v = 0.0f;
            wss_rd_viewport(r, clip + 4 * i, o);
            code[i] = CODE_LIT;
            lit++;
        }
        k->light_evals += lit;
        k->light_hits += hits;
        k->lit += lit;
        k->lit_fast += lit;
        return;
    }
    for (int32_t i = 0; i < n; i++) {
        if (code[i])
            continue;
        shade(r, i, &sv[i], k);
        wss_rd_viewport(r, clip + 4 * i, &sv[i]);
        code[i] = CODE_LIT;
        lit++;
    }
    k->lit += lit;
}
