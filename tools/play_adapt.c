/* wss-play's non-uniform path: see play_adapt.h. */
#define _POSIX_C_SOURCE 200809L
#include "play_adapt.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

const char *play_adapt_mode_name(PlayAdaptMode m)
{
    switch (m) {
    case PLAY_ADAPT_CURVATURE: return "curvature";
    case PLAY_ADAPT_SILHOUETTE: return "silhouette";
    case PLAY_ADAPT_AUTO: return "auto";
    default: return "uniform";
    }
}

/* Room for every option of levels 0..L at every eps_t, both kinds. */
static int option_room(int levels)
{
    return 2 * (levels + 1) * (WSS_ADAPT_EPS_STEPS + 1);
}

static int cmp_level_eps(const void *pa, const void *pb)
{
    const WssAdaptOption *a = pa, *b = pb;
    if (a->level != b->level)
        return a->level - b->level;
    return (a->eps_t > b->eps_t) - (a->eps_t < b->eps_t);
}

int play_adapt_open(PlayAdapt *pa, PlayAdaptMode mode, const PlayObject *po)
{
    memset(pa, 0, sizeof *pa);
    pa->mode = mode;
    if (mode == PLAY_ADAPT_UNIFORM)
        return 0;
    if (!po->sr || po->levels < 0)
        return WSS_ERR_INVAL;
    pa->levels = po->levels;
    const float *b = po->lv[0].bounds;
    double d2 = 0;
    for (int k = 0; k < 3; k++) {
        d2 += (double)(b[k + 3] - b[k]) * (b[k + 3] - b[k]);
        pa->centre[k] = 0.5 * ((double)b[k] + b[k + 3]);
    }
    pa->radius = 0.5 * sqrt(d2);
    int rc = wss_adapt_open(po->sr, &po->lat, po->levels, &pa->a);
    if (rc)
        return rc;
    pa->cap = option_room(po->levels);
    pa->stat = malloc((size_t)pa->cap * sizeof *pa->stat);
    pa->vd = malloc((size_t)pa->cap * sizeof *pa->vd);
    pa->in = malloc((size_t)pa->cap * sizeof *pa->in);
    pa->priced = malloc((size_t)pa->cap * sizeof *pa->priced);
    pa->src = malloc((size_t)pa->cap * sizeof *pa->src);
    pa->keep = malloc((size_t)pa->cap * sizeof *pa->keep);
    if (!pa->stat || !pa->vd || !pa->in || !pa->priced || !pa->src || !pa->keep) {
        play_adapt_close(pa);
        return WSS_ERR_NOMEM;
    }
    /* Static options do not depend on the view: listed once (0.8 ms for a
     * 500-face base to level 4, RESULTS.md); in silhouette mode they are
     * not offered, only the twins of the view-dependent ones. */
    rc = wss_adapt_options(pa->a, NULL, po->levels, pa->stat, pa->cap);
    if (rc < 0) {
        play_adapt_close(pa);
        return rc;
    }
    pa->nstat = rc;
    /* the twins, by level then eps_t (wss_adapt_control_twin's order) */
    pa->twins = malloc((size_t)(pa->nstat > 0 ? pa->nstat : 1) * sizeof *pa->twins);
    if (!pa->twins) {
        play_adapt_close(pa);
        return WSS_ERR_NOMEM;
    }
    memcpy(pa->twins, pa->stat, (size_t)pa->nstat * sizeof *pa->twins);
    qsort(pa->twins, (size_t)pa->nstat, sizeof *pa->twins, cmp_level_eps);
    /* The error each static option removes, once (its codes do not depend
     * on the view): per option its codes and a sum over the base triangles. */
    rc = wss_adapt_errors_build(po->sr, &po->lat, po->levels, &pa->err);
    pa->removed = malloc((size_t)(pa->nstat > 0 ? pa->nstat : 1) * sizeof *pa->removed);
    uint8_t *codes = malloc((size_t)(po->sr->nbf > 0 ? po->sr->nbf : 1));
    if (!rc && (!pa->removed || !codes))
        rc = WSS_ERR_NOMEM;
    for (int i = 0; i < pa->nstat && !rc; i++) {
        const WssAdaptParams p = {.level = pa->twins[i].level, .eps_t = pa->twins[i].eps_t};
        rc = wss_adapt_codes(pa->a, &p, codes);
        if (!rc)
            pa->removed[i] = wss_adapt_errors_removed(&pa->err, p.level, codes);
    }
    free(codes);
    if (rc)
        play_adapt_close(pa);
    return rc;
}

double play_detail_quality(double P, double px_per_unit, double removed, double area)
{
    return area > 0 && P > 0 && px_per_unit > 0 ? P * px_per_unit * removed / area : 0.0;
}

double play_pixels_per_unit(const WssCamera *cam, int height, const float model[16],
                            const float bounds[6])
{
    WssAdaptParams v;
    play_adapt_view(cam, model, &v);
    double d2 = 0, r2 = 0;
    for (int k = 0; k < 3; k++) {
        const double c = 0.5 * ((double)bounds[k] + bounds[k + 3]);
        const double h = 0.5 * ((double)bounds[k + 3] - bounds[k]);
        d2 += (v.eye[k] - c) * (v.eye[k] - c);
        r2 += h * h;
    }
    /* proj[5] = cot(fovy / 2): the focal length in half picture heights */
    const double f = (double)cam->proj[5] * 0.5 * height;
    const double d = sqrt(d2 > r2 ? d2 : r2);
    return d > 0 ? f / d : 0.0;
}

void play_adapt_close(PlayAdapt *pa)
{
    wss_adapt_close(pa->a);
    free(pa->stat), free(pa->vd), free(pa->in), free(pa->priced), free(pa->src), free(pa->keep);
    free(pa->twins);
    free(pa->uv), free(pa->xpos);
    wss_adapt_errors_free(&pa->err);
    free(pa->removed);
    memset(pa, 0, sizeof *pa);
}

/* ------------------------------------------------------------------ view */

/* c = a b, 4x4 column-major. */
static void mul4(const double *a, const double *b, double *c)
{
    for (int col = 0; col < 4; col++)
        for (int row = 0; row < 4; row++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += a[4 * k + row] * b[4 * col + k];
            c[4 * col + row] = s;
        }
}

void play_adapt_view(const WssCamera *cam, const float model[16], WssAdaptParams *view)
{
    double v[16], p[16], m[16], mv[16], pmv[16];
    for (int i = 0; i < 16; i++)
        v[i] = cam->view[i], p[i] = cam->proj[i], m[i] = model ? model[i] : (i % 5 == 0);
    mul4(v, m, mv);
    mul4(p, mv, pmv);
    /* The eye: the point mv maps to the origin, -A^-1 t for mv = [A t]
     * (A inverted by its cofactors; placements are rotations and uniform
     * scales, never singular). */
    const double a00 = mv[0], a10 = mv[1], a20 = mv[2], a01 = mv[4], a11 = mv[5], a21 = mv[6],
                 a02 = mv[8], a12 = mv[9], a22 = mv[10];
    const double c00 = a11 * a22 - a12 * a21, c01 = a02 * a21 - a01 * a22, c02 = a01 * a12 - a02 * a11;
    const double c10 = a12 * a20 - a10 * a22, c11 = a00 * a22 - a02 * a20, c12 = a02 * a10 - a00 * a12;
    const double c20 = a10 * a21 - a11 * a20, c21 = a01 * a20 - a00 * a21, c22 = a00 * a11 - a01 * a10;
    const double det = a00 * c00 + a01 * c10 + a02 * c20;
    const double t[3] = { mv[12], mv[13], mv[14] };
    const double inv = det != 0 ? 1.0 / det : 0.0;
    view->eye[0] = -(c00 * t[0] + c01 * t[1] + c02 * t[2]) * inv;
    view->eye[1] = -(c10 * t[0] + c11 * t[1] + c12 * t[2]) * inv;
    view->eye[2] = -(c20 * t[0] + c21 * t[1] + c22 * t[2]) * inv;
    /* The frustum's planes from the rows of proj * view * model (Gribb and
     * Hartmann 2001): row 3 plus or minus rows 0, 1, 2, inside >= 0. */
    view->nplanes = 6;
    for (int k = 0; k < 6; k++) {
        const int r = k / 2;
        const double sgn = k % 2 ? -1.0 : 1.0;
        for (int c = 0; c < 4; c++)
            view->plane[k][c] = pmv[4 * c + 3] + sgn * pmv[4 * c + r];
    }
}

/* 1 when the view moved enough since `was` for the view-dependent counts to
 * be listed again: the eye, seen from any point of the object, turned by
 * more than half WSS_ADAPT_LAG_ANGLE (as wss_adapt_build's own test), or a
 * frustum plane that cuts the object's sphere turned by as much or moved by
 * 10% of the object's radius (the counts then lag the view by that much;
 * the mesh drawn does not). */
static int view_moved(const WssAdaptParams *was, const WssAdaptParams *now, const double *centre,
                      double radius)
{
    const double half = 0.5 * WSS_ADAPT_LAG_ANGLE;
    double d2 = 0, e2 = 0;
    for (int k = 0; k < 3; k++) {
        d2 += (now->eye[k] - was->eye[k]) * (now->eye[k] - was->eye[k]);
        e2 += (was->eye[k] - centre[k]) * (was->eye[k] - centre[k]);
    }
    /* the eye's distance to the nearest point of the object's sphere */
    const double gap = sqrt(e2) - radius;
    if (sqrt(d2) > (gap > 0.05 * radius ? sin(half) * gap : 0.05 * radius))
        return 1;
    if (was->nplanes != now->nplanes)
        return 1;
    /* The planes matter only while one of them cuts the object's sphere (in
     * the old view or the new): wholly inside, or wholly outside one plane,
     * in both views, no patch changes sides. */
    int cut = 0;
    for (int v = 0; v < 2 && !cut; v++) {
        const WssAdaptParams *p = v ? now : was;
        int out = 0, straddle = 0;
        for (int k = 0; k < p->nplanes; k++) {
            const double *q = p->plane[k];
            const double l = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
            const double d = l > 0 ? (q[0] * centre[0] + q[1] * centre[1] + q[2] * centre[2] + q[3]) / l
                                   : 0;
            out |= d < -radius;
            straddle |= fabs(d) <= radius;
        }
        cut = !out && straddle;
    }
    if (!cut)
        return 0;
    for (int k = 0; k < now->nplanes; k++) {
        const double *a = was->plane[k], *b = now->plane[k];
        const double la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        const double lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        if (!(la > 0) || !(lb > 0))
            return 1;
        const double c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (la * lb);
        if (c < cos(half) || fabs(a[3] / la - b[3] / lb) > 0.1 * radius)
            return 1;
    }
    return 0;
}

/* ------------------------------------------------------------- options */

static double option_quality(const PlayAdapt *pa, const WssAdaptControlInput *ci,
                             const WssAdaptOption *o, int quality_error)
{
    const WssWorkload *u = &ci->uniform[o->level];
    if (u->rejected)
        return 0.0;
    if (quality_error == PLAY_QUALITY_DETAIL) {
        /* o is a static option of pa->twins (a view-dependent one is priced
         * by its twin): its error removed was summed at open */
        if (!pa->removed || !ci->twins || o < ci->twins || o >= ci->twins + ci->ntwins ||
            ci->twins != pa->twins)
            return 0.0;
        return play_detail_quality(u->P, pa->px_per_unit, pa->removed[o - ci->twins],
                                   pa->err.area);
    }
    if (quality_error) {
        const double f0 = ci->uniform[0].F;
        const double keep = o->eps_t == 1.0 && !o->view_dependent
            ? ldexp(1.0, -o->level)
            : (o->triangles > 0 ? sqrt(f0 / (double)o->triangles) : 1.0);
        return u->P * (1.0 - (keep > 1 ? 1 : keep));
    }
    WssWorkload w;
    if (wss_adapt_control_workload(ci, o, &w))
        return 0.0;
    return (1.0 - w.pculled) * (w.F + w.Fc);
}

int play_adapt_options(PlayAdapt *pa, const WssAdaptControlInput *ci, const WssAdaptParams *view,
                       int quality_error, int prune, WssOption *opt, int max)
{
    if (!pa->a || !ci || max < 1)
        return WSS_ERR_INVAL;
    const int want_vd = pa->mode == PLAY_ADAPT_SILHOUETTE || pa->mode == PLAY_ADAPT_AUTO;
    /* auto mode, drawn without view dependence for a while: the counts are
     * refreshed only every 8th frame (their listing is most of its cost) */
    const int rest = pa->price_overhead && pa->static_streak >= 8 && pa->since_list < 8;
    pa->since_list++;
    int listed = 0;
    if (want_vd && view && !(rest && pa->have_vd) &&
        (!pa->have_vd || view_moved(&pa->vd_view, view, pa->centre, pa->radius))) {
        struct timespec t0, t1;
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
        /* the static ones are pa->stat, listed once */
        WssAdaptOption *all = malloc((size_t)pa->cap * sizeof *all);
        if (!all)
            return WSS_ERR_NOMEM;
        WssAdaptParams v = *view;
        v.view_dependent = 1; /* the view-dependent ones only */
        int n = wss_adapt_options_view(pa->a, &v, pa->levels, all, pa->cap);
        if (n < 0) {
            free(all);
            return n;
        }
        pa->nvd = 0;
        for (int i = 0; i < n; i++)
            if (all[i].view_dependent)
                pa->vd[pa->nvd++] = all[i];
        free(all);
        pa->vd_view = *view;
        pa->have_vd = 1;
        pa->vd_lists++;
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
        const double ms = (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) * 1e-6;
        pa->vd_list_ms = pa->vd_lists == 1 ? ms : 0.9 * pa->vd_list_ms + 0.1 * ms;
        pa->since_list = 0;
        listed = 1;
    }
    if (want_vd)
        pa->vd_rate = 0.9 * pa->vd_rate + 0.1 * listed;
    pa->nin = 0;
    for (int i = 0; i < pa->nstat && pa->mode != PLAY_ADAPT_SILHOUETTE; i++)
        pa->in[pa->nin++] = pa->stat[i];
    if (want_vd && pa->have_vd)
        for (int i = 0; i < pa->nvd && pa->nin < pa->cap; i++)
            pa->in[pa->nin++] = pa->vd[i];
    WssAdaptControlInput c2 = *ci;
    if (!c2.twins)
        c2.twins = pa->twins, c2.ntwins = pa->nstat;
    ci = &c2;
    int n = wss_adapt_control_options(ci, pa->in, pa->nin, pa->priced, pa->src, pa->cap);
    if (n < 0)
        return n;
    if (n == 0)
        return WSS_ERR_INVAL;
    for (int k = 0; k < n; k++) {
        const WssAdaptOption *o = &pa->in[pa->src[k]];
        const WssAdaptOption *q = o->view_dependent || quality_error == PLAY_QUALITY_DETAIL
            ? wss_adapt_control_twin(ci, o) : o;
        pa->priced[k].quality = option_quality(pa, ci, q ? q : o, quality_error);
        if (pa->price_overhead && o->view_dependent)
            pa->priced[k].cost_ms += pa->vd_list_ms * pa->vd_rate;
    }
    if (pa->price_overhead) {
        /* the added cost can reorder the list: cheapest first again */
        for (int k = 1; k < n; k++)
            for (int j = k; j > 0 && pa->priced[j].cost_ms < pa->priced[j - 1].cost_ms; j--) {
                const WssOption t = pa->priced[j];
                pa->priced[j] = pa->priced[j - 1], pa->priced[j - 1] = t;
                const int u = pa->src[j];
                pa->src[j] = pa->src[j - 1], pa->src[j - 1] = u;
            }
    }
    /* Cheapest first; with prune an option is given out only when its
     * quality beats every cheaper one's (the others are dominated; equal
     * costs: the one of highest quality). */
    int m = 0;
    double best = -INFINITY;
    for (int k = 0; k < n; k++) {
        if (prune) {
            if (pa->priced[k].quality <= best)
                continue;
            if (m > 0 && pa->priced[k].cost_ms == pa->priced[pa->keep[m - 1]].cost_ms)
                m--; /* same cost, more quality: replaces it */
            best = pa->priced[k].quality;
        }
        pa->keep[m++] = k;
    }
    if (m > max) {
        /* More than the caller takes: thinned to about max options spread
         * evenly in log cost, the cheapest and the dearest kept (the
         * controller's knapsack time grows with the options it weighs). */
        const double c0 = pa->priced[pa->keep[0]].cost_ms, c1 = pa->priced[pa->keep[m - 1]].cost_ms;
        const double step = c0 > 0 && c1 > c0 && max > 1 ? pow(c1 / c0, 1.0 / (max - 1)) : 1.0;
        int t = 1;
        double next = c0 * step;
        for (int k = 1; k < m - 1 && t < max - 1; k++)
            if (pa->priced[pa->keep[k]].cost_ms >= next) {
                pa->keep[t++] = pa->keep[k];
                next = pa->priced[pa->keep[k]].cost_ms * step;
            }
        pa->keep[t++] = pa->keep[m - 1];
        m = t;
    }
    for (int k = 0; k < m; k++)
        opt[k] = pa->priced[pa->keep[k]];
    pa->nout = m;
    return m;
}

const WssAdaptOption *play_adapt_source(const PlayAdapt *pa, int k)
{
    if (!pa->a || k < 0 || k >= pa->nout)
        return NULL;
    return &pa->in[pa->src[pa->keep[k]]];
}

/* ---------------------------------------------------------------- mesh */

int play_adapt_mesh(PlayAdapt *pa, const PlayObject *po, const WssAdaptOption *o,
                    const WssAdaptParams *view, int textured, int mobile,
                    const WssRenderMesh **m, int *rebuilt)
{
    *rebuilt = 0;
    if (!o || o->level < 0 || o->level > po->levels)
        return WSS_ERR_INVAL;
    pa->static_streak = o->view_dependent ? 0 : pa->static_streak + 1;
    if (o->eps_t == 1.0 && !o->view_dependent) {
        *m = &po->lv[o->level].m;
        return 0;
    }
    if (!pa->a)
        return WSS_ERR_INVAL;
    WssAdaptParams p = { 0 };
    if (o->view_dependent && view)
        p = *view;
    p.level = o->level, p.eps_t = o->eps_t, p.view_dependent = o->view_dependent;
    WssAdaptDrawn d;
    int rc = wss_adapt_build(pa->a, &p, &d);
    if (rc)
        return rc;
    pa->builds++;
    if (d.changed || pa->m.pos != d.pos || pa->m.nf != d.nf) {
        *rebuilt = 1;
        pa->rebuilds++;
        if ((textured || mobile) && d.nv > pa->buf_nv) {
            float *uv = realloc(pa->uv, 2 * (size_t)d.nv * sizeof *uv);
            if (uv)
                pa->uv = uv;
            int32_t *x = realloc(pa->xpos, 3 * (size_t)d.nv * sizeof *x);
            if (x)
                pa->xpos = x;
            if (!uv || !x)
                return WSS_ERR_NOMEM;
            pa->buf_nv = d.nv;
        }
        if (textured)
            wss_render_planar_uv(d.nv, d.pos, pa->uv);
        if (mobile && (rc = wss_render_to_fixed(d.nv, d.pos, pa->xpos)) != 0)
            return rc;
        for (int k = 0; k < 3; k++)
            pa->bounds[k] = pa->bounds[k + 3] = d.nv ? d.pos[k] : 0.0f;
        for (int32_t i = 1; i < d.nv; i++)
            for (int k = 0; k < 3; k++) {
                const float v = d.pos[3 * i + k];
                pa->bounds[k] = v < pa->bounds[k] ? v : pa->bounds[k];
                pa->bounds[k + 3] = v > pa->bounds[k + 3] ? v : pa->bounds[k + 3];
            }
        pa->m = (WssRenderMesh){ .nv = d.nv, .nf = d.nf, .pos = d.pos,
                                 .xpos = mobile ? pa->xpos : NULL, .normal = d.normal,
                                 .uv = textured ? pa->uv : NULL, .tri = d.tri,
                                 .bounds = pa->bounds };
    }
    *m = &pa->m;
    return 0;
}
