/* Mobile pipeline, per-object set-up (the paper's PocketGL profile, Tack et
 * al. 2004, section 2 and paper-notes section 2): the float camera, model and
 * lights are turned once per object into fixed-point matrices, object-space
 * light vectors and an intensity-to-colour table; the per-vertex and
 * per-pixel work that follows (mobile_vertex.c, mobile_clip.c,
 * mobile_raster.c) is integer only. This file and the stage timing are the
 * only float code of the profile. */
#define _POSIX_C_SOURCE 200809L
#include "mobile_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int32_t to_fix(double v, int frac)
{
    double s = ldexp(v, frac);
    s = s > 2147483647.0 ? 2147483647.0 : s < -2147483647.0 ? -2147483647.0 : s;
    return (int32_t)llround(s);
}

static double mean3(const float c[3]) { return (c[0] + c[1] + c[2]) / 3.0; }

static void normalise3(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0)
        v[0] /= l, v[1] /= l, v[2] /= l;
}

/* The object's box: given, or from the float positions, or from xpos. */
static void object_box(const WssRender *r, const int32_t *xpos, double lo[3], double hi[3])
{
    const WssRenderMesh *m = r->mesh;
    if (m->bounds) {
        for (int c = 0; c < 3; c++)
            lo[c] = m->bounds[c], hi[c] = m->bounds[3 + c];
        return;
    }
    int32_t a[3] = { 0, 0, 0 }, b[3] = { 0, 0, 0 };
    if (m->nv > 0)
        wss_rm_xbounds(m->nv, xpos, a, b);
    for (int c = 0; c < 3; c++)
        lo[c] = a[c] / 65536.0, hi[c] = b[c] / 65536.0;
}

/* Fixed-point modelview-projection: an exponent for the matrix (entries
 * below 2^28) and one for the clip coordinates (the object's box below 2^29
 * in every clip coordinate), so that the precision follows the object. */
static void setup_transform(WssRender *r, WssMobileState *ms, const int32_t *xpos)
{
    const float *M = r->mvp;
    double lo[3], hi[3];
    object_box(r, xpos, lo, hi);
    double mmax = 0, cmax = 0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 3; j++)
            mmax = fmax(mmax, fabs(M[j * 4 + i]));
    for (int k = 0; k < 8; k++) {
        double p[3] = { k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2] };
        for (int i = 0; i < 4; i++)
            cmax = fmax(cmax, fabs(M[i] * p[0] + M[4 + i] * p[1] + M[8 + i] * p[2] + M[12 + i]));
    }
    int ems = 0, ecs = 0;
    frexp(mmax > 0 ? mmax : 1, &ems);
    frexp(cmax > 0 ? cmax * 1.0001 : 1, &ecs);
    int mshift = 28 - ems, cshift = 29 - ecs;
    if (mshift > 40)
        mshift = 40;
    if (cshift > mshift + 16)
        cshift = mshift + 16;
    ms->tshift = mshift + 16 - cshift;
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 3; j++)
            ms->m[i][j] = to_fix(M[j * 4 + i], mshift);
        double t = ldexp(M[12 + i], mshift + 16);
        t = fmax(fmin(t, 4.0e18), -4.0e18);
        ms->t[i] = (int64_t)llround(t) + (ms->tshift > 0 ? (int64_t)1 << (ms->tshift - 1) : 0);
    }
    double ext = fmax(fmax(hi[0] - lo[0], hi[1] - lo[1]), hi[2] - lo[2]) * 65536.0;
    int eext = 0;
    frexp(ext > 1 ? ext : 1, &eext);
    ms->nshift = eext > 26 ? eext - 26 : 0;
    ms->sx = (int64_t)r->w * (WSS_SUBPIX / 2);
    ms->sy = (int64_t)r->h * (WSS_SUBPIX / 2);
}

/* Lights in object space: with a similarity modelview (rotation, uniform
 * scale, translation), n_eye . L_eye / |..| is the same in object space. */
static void setup_lights(WssRender *r, WssMobileState *ms)
{
    const WssRenderSettings *s = &r->s;
    const WssMaterial *mat = &s->material;
    const float *mv = r->mvm;
    double A[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            A[i][j] = mv[j * 4 + i];
    /* similarity: columns orthogonal with equal lengths */
    double len[3];
    for (int j = 0; j < 3; j++)
        len[j] = sqrt(A[0][j] * A[0][j] + A[1][j] * A[1][j] + A[2][j] * A[2][j]);
    double scale = (len[0] + len[1] + len[2]) / 3.0;
    int sim = scale > 0;
    for (int j = 0; j < 3 && sim; j++) {
        if (fabs(len[j] - scale) > 1e-4 * scale)
            sim = 0;
        for (int k = j + 1; k < 3; k++) {
            double d = A[0][j] * A[0][k] + A[1][j] * A[1][k] + A[2][j] * A[2][k];
            if (fabs(d) > 1e-4 * scale * scale)
                sim = 0;
        }
    }
    ms->similarity = sim;
    /* the normal matrix scaled so its largest entry is about 1 (2.30) */
    double nmax = 0;
    for (int i = 0; i < 9; i++)
        nmax = fmax(nmax, fabs(r->nrm[i]));
    for (int i = 0; i < 9; i++)
        ms->nrm[i] = to_fix(nmax > 0 ? r->nrm[i] / nmax : 0, 30);

    double md = mean3(mat->diffuse);
    double norm = md > 0 ? md : 1.0;
    ms->lighting = s->lighting;
    double base = 0;
    for (int c = 0; c < 3; c++)
        base += mat->emission[c] + s->global_ambient[c] * mat->ambient[c];
    ms->base_intensity = to_fix(base / 3.0 / norm, 16);

    /* eye to object: p_obj = A^-1 (p_eye - t); directions by A^T (rotation part) */
    double inv[3][3], det;
    {
        double co[3][3];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
                co[i][j] = A[i1][j1] * A[i2][j2] - A[i1][j2] * A[i2][j1];
            }
        det = A[0][0] * co[0][0] + A[0][1] * co[0][1] + A[0][2] * co[0][2];
        if (fabs(det) < 1e-300)
            det = 1;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                inv[i][j] = co[j][i] / det;
    }
    int n = 0;
    for (int li = 0; li < WSS_RENDER_MAX_LIGHTS; li++) {
        const WssLight *l = &s->lights[li];
        if (!l->enabled)
            continue;
        MLight *o = &ms->light[n++];
        memset(o, 0, sizeof *o);
        double amb = 0;
        for (int c = 0; c < 3; c++)
            amb += l->ambient[c] * mat->ambient[c];
        o->ambient = to_fix(amb / 3.0 / norm, 16);
        double dif = 0;
        for (int c = 0; c < 3; c++)
            dif += l->diffuse[c] * mat->diffuse[c];
        o->diffuse = to_fix(dif / 3.0 / norm, 16);
        if (l->type == WSS_LIGHT_DIRECTIONAL) {
            o->type = MLIGHT_DIRECTIONAL;
            /* n_eye . L = n_obj . (N^T L) */
            double L[3] = { l->position[0], l->position[1], l->position[2] }, Lo[3];
            normalise3(L);
            for (int c = 0; c < 3; c++)
                Lo[c] = r->nrm[c] * L[0] + r->nrm[3 + c] * L[1] + r->nrm[6 + c] * L[2];
            if (sim) {
                normalise3(Lo);
                for (int c = 0; c < 3; c++)
                    o->dir[c] = to_fix(Lo[c], 30);
            } else {
                for (int c = 0; c < 3; c++) /* used with the eye-space normal */
                    o->dir[c] = to_fix(L[c], 30);
            }
            continue;
        }
        o->type = l->type == WSS_LIGHT_SPOT ? MLIGHT_SPOT : MLIGHT_POINT;
        double pe[3] = { l->position[0] - mv[12], l->position[1] - mv[13], l->position[2] - mv[14] };
        for (int i = 0; i < 3; i++) {
            double p = inv[i][0] * pe[0] + inv[i][1] * pe[1] + inv[i][2] * pe[2];
            o->pos[i] = (int64_t)llround(fmax(fmin(p, 32767.0), -32767.0) * 65536.0);
        }
        const float *k = l->attenuation;
        o->attenuated = !(k[0] == 1.0f && k[1] == 0.0f && k[2] == 0.0f);
        /* eye distance = scale x object distance */
        o->k0 = (int64_t)llround(k[0] * 65536.0);
        o->k1 = (int64_t)llround(k[1] * scale * 65536.0);
        o->k2 = (int64_t)llround(k[2] * scale * scale * 65536.0);
        o->spot_cos = INT32_MIN;
        if (o->type == MLIGHT_SPOT) {
            double sd[3] = { l->spot_dir[0], l->spot_dir[1], l->spot_dir[2] }, so[3];
            for (int i = 0; i < 3; i++)
                so[i] = inv[i][0] * sd[0] + inv[i][1] * sd[1] + inv[i][2] * sd[2];
            normalise3(so);
            for (int c = 0; c < 3; c++)
                o->spot_dir[c] = to_fix(so[c], 30);
            if (l->spot_cutoff < 90.0f)
                o->spot_cos = to_fix(cos(l->spot_cutoff * 3.14159265358979323846 / 180.0), 30);
            o->spot_exp = (int)lrint(l->spot_exponent);
        }
    }
    ms->nlights = n;
}

/* colour(i) = i x material diffuse, clamped: with a white light this is the
 * desktop's colour for the same intensity. */
static void setup_lut(WssRender *r, WssMobileState *ms)
{
    const WssMaterial *mat = &r->s.material;
    float key[4] = { mat->diffuse[0], mat->diffuse[1], mat->diffuse[2], (float)r->s.lighting };
    if (ms->lut_ready && !memcmp(key, ms->lut_key, sizeof key))
        return;
    double md = mean3(mat->diffuse);
    double b[3];
    for (int c = 0; c < 3; c++)
        b[c] = md > 0 ? mat->diffuse[c] : 1.0;
    for (int i = 0; i < WSS_RM_LUT_SIZE; i++) {
        uint32_t v = 0xff000000u;
        for (int c = 0; c < 3; c++) {
            double x = b[c] * (i / 256.0) * 255.0 + 0.5;
            int q = (int)(x > 255 ? 255 : x);
            v |= (uint32_t)q << (8 * c);
        }
        ms->lut[i] = v;
    }
    memcpy(ms->lut_key, key, sizeof key);
    ms->lut_ready = 1;
}

int wss_rm_prepare(WssRender *r)
{
    if (!r->mob) {
        r->mob = calloc(1, sizeof *r->mob);
        if (!r->mob)
            return WSS_ERR_NOMEM;
    }
    setup_lights(r, r->mob);
    setup_lut(r, r->mob);
    return 0;
}

int wss_rm_draw(WssRender *r, const int32_t *xpos, WssRenderCounters *k, double *ms)
{
    double t0 = ms ? now_ms() : 0, t1;
    setup_transform(r, r->mob, xpos);
    if (r->s.lighting && !r->mesh->normal)
        wss_rm_normals(r, xpos);
    wss_rm_transform(r, xpos, k);
    if (ms) {
        t1 = now_ms();
        ms[WSS_STAGE_TRANSFORM] = t1 - t0;
        t0 = t1;
    }
    wss_rm_light(r, xpos, k);
    if (ms) {
        t1 = now_ms();
        ms[WSS_STAGE_LIGHT] = t1 - t0;
        t0 = t1;
    }
    wss_rm_triangles(r, xpos, k);
    if (ms)
        ms[WSS_STAGE_TRIANGLE] = now_ms() - t0;
    return 0;
}
