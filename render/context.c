/* The renderer's context: settings, framebuffer (colour + depth), per-frame
 * bookkeeping and the draw call that runs the stages of Equation 1 (Tack et
 * al. 2004, section 2) one after the other. */
#define _POSIX_C_SOURCE 200809L
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

const char *wss_render_strerror(int code)
{
    switch (code) {
    case WSS_OK: return "success";
    case WSS_ERR_INVAL: return "invalid argument";
    case WSS_ERR_NOMEM: return "out of memory";
    case WSS_ERR_IO: return "file missing, unreadable or unwritable";
    case WSS_ERR_PARSE: return "not a file of the expected format";
    case WSS_ERR_EMPTY: return "empty";
    case WSS_ERR_LIMIT: return "beyond a supported size";
    case WSS_ERR_UNSUPPORTED: return "not supported by this build";
    default: return "unknown error";
    }
}

void wss_render_default_settings(WssRenderSettings *s)
{
    memset(s, 0, sizeof *s);
    s->width = 640;
    s->height = 480;
    s->profile = WSS_PROFILE_DESKTOP;
    s->shading = WSS_SHADE_SMOOTH;
    s->tex_perspective = 1;
    s->tex_bilinear = 0;
    s->lighting = 1;
    for (int i = 0; i < WSS_RENDER_MAX_LIGHTS; i++) {
        WssLight *l = &s->lights[i];
        l->enabled = i == 0;
        l->type = WSS_LIGHT_DIRECTIONAL;
        l->position[2] = 1.0f;
        for (int c = 0; c < 3; c++) {
            l->diffuse[c] = 1.0f;
            l->specular[c] = 1.0f;
        }
        l->attenuation[0] = 1.0f;
        l->spot_dir[2] = -1.0f;
        l->spot_cutoff = 90.0f;
    }
    for (int c = 0; c < 3; c++) {
        s->material.ambient[c] = 0.2f;
        s->material.diffuse[c] = 0.8f;
        s->global_ambient[c] = 0.2f;
    }
    s->cull = WSS_CULL_BACK;
    s->object_rejection = 1;
    s->clear_color = 0xff000000u;
}

static int check_settings(const WssRenderSettings *s)
{
    if (s->width < 1 || s->height < 1 || s->width > WSS_RENDER_MAX_SIZE ||
        s->height > WSS_RENDER_MAX_SIZE)
        return WSS_ERR_LIMIT;
    if ((unsigned)s->profile > WSS_PROFILE_MOBILE || (unsigned)s->shading > WSS_SHADE_TEXTURE ||
        (unsigned)s->cull > WSS_CULL_NONE)
        return WSS_ERR_INVAL;
    return 0;
}

int wss_render_configure(WssRender *r, const WssRenderSettings *s)
{
    int err = check_settings(s);
    if (err)
        return err;
    if (s->profile == WSS_PROFILE_MOBILE && (r->tex.width > WSS_RENDER_MAX_TEXTURE_MOBILE ||
                                             r->tex.height > WSS_RENDER_MAX_TEXTURE_MOBILE))
        return WSS_ERR_LIMIT; /* the texture set for the desktop is too big for mobile */
    if (!r->color || s->width != r->w || s->height != r->h) {
        size_t n = (size_t)s->width * s->height;
        uint32_t *c = malloc(n * sizeof *c);
        float *d = malloc(n * sizeof *d);
        int32_t *md = malloc(n * sizeof *md);
        if (!c || !d || !md) {
            free(c), free(d), free(md);
            return WSS_ERR_NOMEM;
        }
        free(r->color), free(r->depth), free(r->mdepth);
        r->color = c, r->depth = d, r->mdepth = md;
        r->w = s->width, r->h = s->height;
    }
    r->s = *s;
    if (r->s.profile == WSS_PROFILE_MOBILE)
        r->s.tex_bilinear = 0;
    return 0;
}

int wss_render_open(WssRender **out, const WssRenderSettings *s)
{
    *out = NULL;
    WssRender *r = calloc(1, sizeof *r);
    if (!r)
        return WSS_ERR_NOMEM;
    int err = wss_render_configure(r, s);
    if (err) {
        free(r);
        return err;
    }
    wss_render_begin_frame(r);
    *out = r;
    return 0;
}

const WssRenderSettings *wss_render_settings(const WssRender *r) { return &r->s; }

static void free_vertex_buffers(WssRender *r)
{
    free(r->clip), free(r->code), free(r->sv), free(r->mv), free(r->mclip);
    free(r->normals), free(r->mtex), free(r->mnormals);
    r->clip = NULL, r->code = NULL, r->sv = NULL, r->mv = NULL, r->mclip = NULL;
    r->normals = NULL, r->mtex = NULL, r->mnormals = NULL;
    r->cap = 0;
}

void wss_render_close(WssRender *r)
{
    if (!r)
        return;
    free_vertex_buffers(r);
    free(r->color), free(r->depth), free(r->mdepth);
    free(r->mob);
    wss_texture_free(&r->tex);
    free(r);
}

static int grow(WssRender *r, int32_t nv)
{
    if (nv <= r->cap)
        return 0;
    free_vertex_buffers(r);
    size_t n = (size_t)nv;
    r->clip = malloc(n * 4 * sizeof *r->clip);
    r->code = malloc(n);
    r->sv = malloc(n * sizeof *r->sv);
    r->mv = malloc(n * sizeof *r->mv);
    r->mclip = malloc(n * 4 * sizeof *r->mclip);
    r->normals = malloc(n * 3 * sizeof *r->normals);
    r->mtex = malloc(n * sizeof *r->mtex);
    r->mnormals = malloc(n * 3 * sizeof *r->mnormals);
    if (!r->clip || !r->code || !r->sv || !r->mv || !r->mclip || !r->normals || !r->mtex ||
        !r->mnormals) {
        free_vertex_buffers(r);
        return WSS_ERR_NOMEM;
    }
    r->cap = nv;
    return 0;
}

int wss_render_set_texture(WssRender *r, const WssTexture *t)
{
    wss_texture_free(&r->tex);
    if (!t)
        return 0;
    if (t->width < 1 || t->height < 1 || !t->texels)
        return WSS_ERR_INVAL;
    int lim = r->s.profile == WSS_PROFILE_MOBILE ? WSS_RENDER_MAX_TEXTURE_MOBILE
                                                 : WSS_RENDER_MAX_TEXTURE;
    if (t->width > lim || t->height > lim)
        return WSS_ERR_LIMIT;
    size_t n = (size_t)t->width * t->height;
    r->tex.texels = malloc(n * sizeof *r->tex.texels);
    if (!r->tex.texels)
        return WSS_ERR_NOMEM;
    memcpy(r->tex.texels, t->texels, n * sizeof *r->tex.texels);
    r->tex.width = t->width;
    r->tex.height = t->height;
    return 0;
}

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

void wss_render_begin_frame(WssRender *r)
{
    double t0 = r->s.stage_timing ? now_ms() : 0;
    size_t n = (size_t)r->w * r->h;
    uint32_t cc = r->s.clear_color;
    for (size_t i = 0; i < n; i++)
        r->color[i] = cc;
    if (r->s.profile == WSS_PROFILE_MOBILE) {
        for (size_t i = 0; i < n; i++)
            r->mdepth[i] = 1 << 30; /* 1.0 in 2.30: the far plane, in screen space */
    } else {
        for (size_t i = 0; i < n; i++)
            r->depth[i] = 1.0f;
    }
    memset(&r->frame, 0, sizeof r->frame);
    if (r->s.stage_timing)
        r->frame.ms[WSS_STAGE_CLEAR] = now_ms() - t0;
}

static void add_counters(WssRenderCounters *a, const WssRenderCounters *b)
{
    a->objects += b->objects;
    a->rejected += b->rejected;
    a->V += b->V, a->F += b->F, a->clipped += b->clipped;
    a->lit += b->lit, a->lit_clip += b->lit_clip;
    a->light_evals += b->light_evals, a->light_hits += b->light_hits;
    a->Vc += b->Vc, a->Fc += b->Fc, a->outside += b->outside;
    a->culled += b->culled, a->setup += b->setup;
    a->S += b->S, a->P += b->P, a->written += b->written, a->texels += b->texels;
    a->raster += b->raster, a->drawn += b->drawn, a->spans_drawn += b->spans_drawn;
    a->box_small += b->box_small, a->lit_fast += b->lit_fast;
    for (int i = 0; i < WSS_STAGE_COUNT; i++)
        a->ms[i] += b->ms[i];
}

/* Whole-object rejection (a = 0): all eight box corners outside one plane. */
static int rejected_whole(const WssRender *r, const WssRenderMesh *m)
{
    float lo[3], hi[3];
    if (m->bounds) {
        memcpy(lo, m->bounds, sizeof lo);
        memcpy(hi, m->bounds + 3, sizeof hi);
    } else if (m->pos) {
        for (int c = 0; c < 3; c++)
            lo[c] = hi[c] = m->pos[c];
        for (int32_t i = 1; i < m->nv; i++)
            for (int c = 0; c < 3; c++) {
                float v = m->pos[i * 3 + c];
                lo[c] = v < lo[c] ? v : lo[c];
                hi[c] = v > hi[c] ? v : hi[c];
            }
    } else {
        return 0;
    }
    unsigned all = 0x3f;
    const float *M = r->mvp;
    for (int k = 0; k < 8; k++) {
        float p[3] = { k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2] };
        float q[4];
        for (int i = 0; i < 4; i++)
            q[i] = M[i] * p[0] + M[4 + i] * p[1] + M[8 + i] * p[2] + M[12 + i];
        unsigned c = 0;
        c |= q[0] < -q[3] ? CLIP_LEFT : 0;
        c |= q[0] > q[3] ? CLIP_RIGHT : 0;
        c |= q[1] < -q[3] ? CLIP_BOTTOM : 0;
        c |= q[1] > q[3] ? CLIP_TOP : 0;
        c |= q[2] < -q[3] ? CLIP_NEAR : 0;
        c |= q[2] > q[3] ? CLIP_FAR : 0;
        all &= c;
    }
    return all != 0;
}

int wss_render_draw(WssRender *r, const WssRenderMesh *m, const float *model,
                    const WssCamera *cam, WssRenderCounters *obj)
{
    static const float ident[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
    WssRenderCounters k;
    memset(&k, 0, sizeof k);
    if (obj)
        memset(obj, 0, sizeof *obj);
    if (!m || !cam || m->nv < 0 || m->nf < 0 || (m->nf > 0 && !m->tri))
        return WSS_ERR_INVAL;
    int mobile = r->s.profile == WSS_PROFILE_MOBILE;
    if (!m->pos && !(mobile && m->xpos))
        return WSS_ERR_INVAL;
    int err = grow(r, m->nv);
    if (err)
        return err;

    wss_rd_mat_mul(r->mvm, cam->view, model ? model : ident);
    wss_rd_mat_mul(r->mvp, cam->proj, r->mvm);
    wss_rd_normal_matrix(r->mvm, r->nrm);
    r->mesh = m;
    k.objects = 1;
    k.V = m->nv;
    k.F = m->nf;
    int timing = r->s.stage_timing;

    if (r->s.object_rejection && rejected_whole(r, m)) {
        k.rejected = 1;
        goto done;
    }

    double t0 = timing ? now_ms() : 0, t1;
    r->obj_normals = m->normal;
    int need_normals = r->s.lighting && !m->normal;
    if (need_normals && m->pos && !mobile) { /* mobile: integer normals of its own */
        wss_render_vertex_normals(m->nv, m->pos, m->nf, m->tri, r->normals);
        r->obj_normals = r->normals;
    }
    if (mobile) {
        int32_t *tmp = NULL;
        const int32_t *xpos = m->xpos;
        if (!xpos) {
            /* not part of the fixed-point pipeline: callers that care convert once */
            tmp = malloc((size_t)m->nv * 3 * sizeof *tmp);
            if (!tmp)
                return WSS_ERR_NOMEM;
            err = wss_render_to_fixed(m->nv, m->pos, tmp);
            if (err) {
                free(tmp);
                return err;
            }
            xpos = tmp;
        }
        err = wss_rm_prepare(r);
        if (!err)
            err = wss_rm_draw(r, xpos, &k, timing ? k.ms : NULL);
        free(tmp);
        if (err)
            return err;
        goto done;
    }

    wss_rd_transform(r, &k);
    if (timing) {
        t1 = now_ms();
        k.ms[WSS_STAGE_TRANSFORM] = t1 - t0;
        t0 = t1;
    }
    wss_rd_light(r, &k);
    if (timing) {
        t1 = now_ms();
        k.ms[WSS_STAGE_LIGHT] = t1 - t0;
        t0 = t1;
    }
    wss_rd_triangles(r, &k);
    if (timing)
        k.ms[WSS_STAGE_TRIANGLE] = now_ms() - t0;

done:
    add_counters(&r->frame, &k);
    if (obj)
        *obj = k;
    return 0;
}

void wss_render_end_frame(WssRender *r, WssRenderCounters *frame)
{
    if (frame)
        *frame = r->frame;
}

const uint32_t *wss_render_color(const WssRender *r) { return r->color; }

const float *wss_render_depth(WssRender *r)
{
    if (r->s.profile == WSS_PROFILE_MOBILE) {
        /* the mobile pipeline keeps 2.30 depth: expose it as float on request */
        size_t n = (size_t)r->w * r->h;
        for (size_t i = 0; i < n; i++)
            r->depth[i] = (float)((double)r->mdepth[i] / 1073741824.0);
    }
    return r->depth;
}

int wss_render_write_png(const WssRender *r, const char *path)
{
    return wss_png_write_rgba(path, r->color, r->w, r->h);
}

void wss_render_debug_hits(WssRender *r, uint16_t *hits) { r->hits = hits; }

void wss_render_vertex_normals(int32_t nv, const float *pos, int32_t nf, const int32_t *tri,
                               float *normal)
{
    memset(normal, 0, (size_t)nv * 3 * sizeof *normal);
    for (int32_t f = 0; f < nf; f++) {
        const int32_t *t = tri + 3 * f;
        if (t[0] < 0 || t[1] < 0 || t[2] < 0 || t[0] >= nv || t[1] >= nv || t[2] >= nv)
            continue;
        const float *a = pos + 3 * t[0], *b = pos + 3 * t[1], *c = pos + 3 * t[2];
        float e1[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
        float e2[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
        float n[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                       e1[0] * e2[1] - e1[1] * e2[0] };
        for (int k = 0; k < 3; k++)
            for (int c2 = 0; c2 < 3; c2++)
                normal[3 * t[k] + c2] += n[c2];
    }
    for (int32_t i = 0; i < nv; i++) {
        float *n = normal + 3 * i;
        float l = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (l > 0) {
            n[0] /= l, n[1] /= l, n[2] /= l;
        } else {
            n[0] = 0, n[1] = 0, n[2] = 1;
        }
    }
}

void wss_render_planar_uv(int32_t nv, const float *pos, float *uv)
{
    if (nv <= 0)
        return;
    float lo[2] = { pos[0], pos[1] }, hi[2] = { pos[0], pos[1] };
    for (int32_t i = 1; i < nv; i++)
        for (int c = 0; c < 2; c++) {
            float v = pos[3 * i + c];
            lo[c] = v < lo[c] ? v : lo[c];
            hi[c] = v > hi[c] ? v : hi[c];
        }
    for (int32_t i = 0; i < nv; i++)
        for (int c = 0; c < 2; c++) {
            float d = hi[c] - lo[c];
            uv[2 * i + c] = d > 0 ? (pos[3 * i + c] - lo[c]) / d : 0.0f;
        }
}

int wss_render_to_fixed(int32_t nv, const float *pos, int32_t *xpos)
{
    for (int64_t i = 0; i < (int64_t)nv * 3; i++) {
        float v = pos[i];
        if (!(v > -32767.0f && v < 32767.0f))
            return WSS_ERR_LIMIT;
        xpos[i] = (int32_t)lrintf(v * 65536.0f);
    }
    return 0;
}
