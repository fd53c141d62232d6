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
    pa->price = malloc((size_t)pa->cap * sizeof *pa->price);
    pa->out_src = malloc((size_t)pa->cap * sizeof *pa->out_src);
    pa->front_src = malloc((size_t)pa->cap * sizeof *pa->front_src);
    pa->front_in = malloc((size_t)pa->cap * sizeof *pa->front_in);
    pa->front_price = malloc((size_t)pa->cap * sizeof *pa->front_price);
    pa->price_tol = PLAY_ADAPT_PRICE_TOL;
    pa->front_tol = PLAY_ADAPT_FRONT_TOL;
    if (!pa->stat || !pa->vd || !pa->in || !pa->priced || !pa->src || !pa->keep || !pa->price ||
        !pa->out_src || !pa->front_src || !pa->front_in || !pa->front_price) {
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
    /* the selection templates of every level now, not inside the first
     * frame that draws the level (they are the largest part of a first
     * build) */
    if ((rc = wss_adapt_prepare(pa->a)) != 0) {
        play_adapt_close(pa);
        return rc;
    }
    if ((mode == PLAY_ADAPT_SILHOUETTE || mode == PLAY_ADAPT_AUTO) &&
        (rc = wss_adapt_lister_open(pa->a, po->levels, &pa->lister)) != 0) {
        play_adapt_close(pa);
        return rc;
    }
    /* the twins, by level then eps_t (wss_adapt_control_twin's order) */
    pa->twins = malloc((size_t)(pa->nstat > 0 ? pa->nstat : 1) * sizeof *pa->twins);
    if (!pa->twins) {
        play_adapt_close(pa);
        return WSS_ERR_NOMEM;
    }
    memcpy(pa->twins, pa->stat, (size_t)pa->nstat * sizeof *pa->twins);
    qsort(pa->twins, (size_t)pa->nstat, sizeof *pa->twins, cmp_level_eps);
    /* each uniform level's own entry, which every frame's pricing reads */
    for (int j = 0; j <= WSS_MAX_LEVELS; j++) {
        const WssAdaptControlInput tc = {.twins = pa->twins, .ntwins = pa->nstat};
        const WssAdaptOption key = {.level = j, .eps_t = 1.0};
        const WssAdaptOption *t = wss_adapt_control_twin(&tc, &key);
        pa->utwin[j] = t ? (int)(t - pa->twins) : -1;
    }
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
    /* The largest adapted selection built once now: its buffers (the
     * context's and the texture and fixed-point copies) are allocated and
     * their pages touched at load. Built first inside a frame, a level-4
     * figure7 head of 100,000 triangles took 8-10 ms there against 1.2 ms
     * for the same rebuild later: the page faults of about 5 MB of new
     * buffers, not the selection. */
    int big = -1;
    for (int i = 0; i < pa->nstat; i++)
        if (pa->stat[i].eps_t < 1.0 && (big < 0 || pa->stat[i].triangles > pa->stat[big].triangles))
            big = i;
    if (!rc && big >= 0) {
        const WssAdaptParams p = {.level = pa->stat[big].level, .eps_t = pa->stat[big].eps_t};
        WssAdaptDrawn d;
        rc = wss_adapt_build(pa->a, &p, &d);
        if (!rc && d.nv > 0) {
            pa->uv = malloc(2 * (size_t)d.nv * sizeof *pa->uv);
            pa->xpos = malloc(3 * (size_t)d.nv * sizeof *pa->xpos);
            if (!pa->uv || !pa->xpos)
                rc = WSS_ERR_NOMEM;
            else {
                memset(pa->uv, 0, 2 * (size_t)d.nv * sizeof *pa->uv);
                memset(pa->xpos, 0, 3 * (size_t)d.nv * sizeof *pa->xpos);
                pa->buf_nv = d.nv;
            }
        }
    }
    if (rc)
        play_adapt_close(pa);
    return rc;
}

double play_detail_quality(double P, double px_per_unit, double removed, double area)
{
    return area > 0 && P > 0 && px_per_unit > 0 ? P * px_per_unit * removed / area : 0.0;
}

static void model_view_eye(const WssCamera *cam, const float model[16], double mv[16],
                           double eye[3]);

double play_pixels_per_unit(const WssCamera *cam, int height, const float model[16],
                            const float bounds[6])
{
    double mv[16], eye[3];
    model_view_eye(cam, model, mv, eye);
    double d2 = 0, r2 = 0;
    for (int k = 0; k < 3; k++) {
        const double c = 0.5 * ((double)bounds[k] + bounds[k + 3]);
        const double h = 0.5 * ((double)bounds[k + 3] - bounds[k]);
        d2 += (eye[k] - c) * (eye[k] - c);
        r2 += h * h;
    }
    /* proj[5] = cot(fovy / 2): the focal length in half picture heights */
    const double f = (double)cam->proj[5] * 0.5 * height;
    const double d = sqrt(d2 > r2 ? d2 : r2);
    return d > 0 ? f / d : 0.0;
}

void play_adapt_close(PlayAdapt *pa)
{
    wss_adapt_lister_close(pa->lister);
    wss_adapt_close(pa->a);
    free(pa->stat), free(pa->vd), free(pa->in), free(pa->priced), free(pa->src), free(pa->keep);
    free(pa->twins), free(pa->price), free(pa->out_src), free(pa->front_src);
    free(pa->front_in), free(pa->front_price);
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

/* The model-view matrix of cam and model (mv) and the eye in object
 * coordinates: the point mv maps to the origin, -A^-1 t for mv = [A t] (A
 * inverted by its cofactors; placements are rotations and uniform scales,
 * never singular). play_pixels_per_unit needs only the eye: it takes this
 * part alone, without the projection's product and the planes. */
static void model_view_eye(const WssCamera *cam, const float model[16], double mv[16],
                           double eye[3])
{
    double v[16], m[16];
    for (int i = 0; i < 16; i++)
        v[i] = cam->view[i], m[i] = model ? model[i] : (i % 5 == 0);
    mul4(v, m, mv);
    const double a00 = mv[0], a10 = mv[1], a20 = mv[2], a01 = mv[4], a11 = mv[5], a21 = mv[6],
                 a02 = mv[8], a12 = mv[9], a22 = mv[10];
    const double c00 = a11 * a22 - a12 * a21, c01 = a02 * a21 - a01 * a22, c02 = a01 * a12 - a02 * a11;
    const double c10 = a12 * a20 - a10 * a22, c11 = a00 * a22 - a02 * a20, c12 = a02 * a10 - a00 * a12;
    const double c20 = a10 * a21 - a11 * a20, c21 = a01 * a20 - a00 * a21, c22 = a00 * a11 - a01 * a10;
    const double det = a00 * c00 + a01 * c10 + a02 * c20;
    const double t[3] = { mv[12], mv[13], mv[14] };
    const double inv = det != 0 ? 1.0 / det : 0.0;
    eye[0] = -(c00 * t[0] + c01 * t[1] + c02 * t[2]) * inv;
    eye[1] = -(c10 * t[0] + c11 * t[1] + c12 * t[2]) * inv;
    eye[2] = -(c20 * t[0] + c21 * t[1] + c22 * t[2]) * inv;
}

void play_adapt_view(const WssCamera *cam, const float model[16], WssAdaptParams *view)
{
    double p[16], mv[16], pmv[16];
    model_view_eye(cam, model, mv, view->eye);
    for (int i = 0; i < 16; i++)
        p[i] = cam->proj[i];
    mul4(p, mv, pmv);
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

/* ------------------------------------------------------------- pricing */

/* The terms of w that Equation 1 multiplies by the profile's constants
 * (PLAY_ADAPT_TERMS, in wss_model_object_ms's order of operations). */
static void workload_terms(const WssWorkload *w, double *T)
{
    T[0] = w->V + w->Vc;
    T[1] = (1.0 - w->pclipped) * w->V;
    T[2] = (1.0 - w->pculled) * (w->F + w->Fc);
    T[3] = w->Fd;
    T[4] = w->S;
    T[5] = w->Sd;
    T[6] = w->P;
}

/* The constants Equation 1 multiplies the terms by for a workload with u's
 * mode, lights and fast-path share (an option's workload copies those from
 * its uniform level); terms_ms sums them in wss_model_object_ms's order, so
 * the same terms give the same bits. c[7] = 1 for a rejected level (costs 0). */
static void level_coefs(const WssDeviceProfile *p, const WssWorkload *u, double *c)
{
    const int m = (unsigned)u->mode < WSS_MODE_COUNT && p->have_mode[u->mode] ? (int)u->mode
                                                                             : WSS_MODE_SMOOTH;
    const double general = u->L * u->pshaded * p->tl.value + p->tvl.value;
    const double fast = p->tvl1.value != 0.0 ? p->tvl1.value : general;
    const double lf = u->light_fast < 0 ? 0 : u->light_fast > 1 ? 1 : u->light_fast;
    c[0] = p->tmp.value;
    c[1] = lf * fast + (1.0 - lf) * general;
    c[2] = p->trf[m].value, c[3] = p->trd[m].value, c[4] = p->trs[m].value;
    c[5] = p->trn[m].value, c[6] = p->trp[m].value;
    c[7] = u->rejected ? 1.0 : 0.0;
}

static double terms_ms(const double *c, const double *T)
{
    if (c[7] != 0)
        return 0.0;
    double t = T[0] * c[0];
    t += T[1] * c[1];
    t += T[2] * c[2];
    t += T[3] * c[3];
    t += T[4] * c[4];
    t += T[5] * c[5];
    t += T[6] * c[6];
    return t;
}

/* The controller's order: cheapest first, then higher quality, then higher
 * eps_t, then the list's order (a total order: sorting from any start gives
 * the same list). */
static int priced_before(const WssOption *a, int sa, const WssOption *b, int sb)
{
    if (a->cost_ms != b->cost_ms)
        return a->cost_ms < b->cost_ms;
    if (a->quality != b->quality)
        return a->quality > b->quality;
    if (a->eps_t != b->eps_t)
        return a->eps_t > b->eps_t;
    return sa < sb;
}

/* Insertion sort of priced[0..n-1] (with src): linear on the nearly sorted
 * lists of consecutive frames. */
static void sort_priced(PlayAdapt *pa, int n)
{
    for (int k = 1; k < n; k++) {
        const WssOption o = pa->priced[k];
        const int s = pa->src[k];
        int j = k;
        for (; j > 0 && priced_before(&o, s, &pa->priced[j - 1], pa->src[j - 1]); j--)
            pa->priced[j] = pa->priced[j - 1], pa->src[j] = pa->src[j - 1];
        pa->priced[j] = o, pa->src[j] = s;
    }
}

/* 1 when uniform level j's reference must be made again: the level changed
 * between rejected and drawn, a term that was 0 is no more (its ratio is
 * undefined), or, with tol 0, anything changed. */
static int level_moved(const PlayAdapt *pa, const WssAdaptControlInput *ci, const double *T, int j,
                       double tol)
{
    if (ci->uniform[j].rejected != pa->ref_rejected[j])
        return 1;
    for (int k = 0; k < PLAY_ADAPT_TERMS; k++) {
        const double r = pa->ref_T[j][k];
        if (tol > 0 ? r == 0 && T[k] != 0 : T[k] != r)
            return 1;
    }
    return 0;
}

/* 1 when option q's price reads a level marked in bad. */
static int uses_level(const PlayAdaptPrice *q, int level, const int *bad)
{
    const WssAdaptWorkloadInfo *f = &q->info;
    return bad[level] || bad[f->density] || bad[f->span_lo] || bad[f->span_hi] ||
           bad[f->culled] || bad[f->pixels];
}

/* The factor by which term k of an option of info f follows the uniform
 * levels' term ratios r. Every term but the spans is
 * one level's term times a constant of the option (wss_adapt_control_workload:
 * V + Vc, (1 - pclipped) V, the set-up triangles and Fd are that level's
 * over its V or F, times the option's), so it follows that level's ratio
 * exactly. S and Sd follow a power law between two levels: the factor is
 * ra^(1 - t) rb^t, its first-order mix (1 - t) ra + t rb when the two ratios
 * differ by at most tol (relative error below tol^2 / 8), else the power
 * itself. */
static double term_factor(const WssAdaptWorkloadInfo *f, const double r[][PLAY_ADAPT_TERMS],
                          const double lr[][2], double tol, int k)
{
    switch (k) {
    case 2: return r[f->culled][2];
    case 4:
    case 5: {
        const double ra = r[f->span_lo][k], rb = r[f->span_hi][k], t = f->span_t;
        if (ra == rb || t == 0)
            return ra;
        if (fabs(ra - rb) <= tol || !(ra > 0) || !(rb > 0))
            return (1.0 - t) * ra + t * rb;
        /* the levels' logarithms taken once a frame (level_state), not per
         * option: the same value, bit for bit */
        return exp((1.0 - t) * lr[f->span_lo][k - 4] + t * lr[f->span_hi][k - 4]);
    }
    case 6: return r[f->pixels][6];
    default: return r[f->density][k];
    }
}

/* What this frame's pricing reads from the uniform levels (level_state). */
typedef struct LevelState {
    int L, all, anybad;
    double scale, tol;
    double T[WSS_MAX_LEVELS + 1][PLAY_ADAPT_TERMS];
    double uq[WSS_MAX_LEVELS + 1];
    int bad[WSS_MAX_LEVELS + 1];
    double r[WSS_MAX_LEVELS + 1][PLAY_ADAPT_TERMS];
    double lr[WSS_MAX_LEVELS + 1][2]; /* log of r's span terms (4, 5) where > 0 */
    double qr[WSS_MAX_LEVELS + 1], coef[WSS_MAX_LEVELS + 1][8], ucost[WSS_MAX_LEVELS + 1];
} LevelState;

/* The uniform levels' terms, qualities and costs for this frame, and their
 * ratios to the cache's references; a level whose reference must be made
 * again (level_moved) gets it now (s->bad). */
static int level_state(PlayAdapt *pa, const WssAdaptControlInput *ci, int quality_error,
                       LevelState *s)
{
    if (!ci->profile || !ci->uniform || ci->max_level < 0 || ci->max_level > WSS_MAX_LEVELS)
        return WSS_ERR_INVAL;
    const int L = ci->max_level;
    s->L = L;
    s->scale = ci->scale > 0 ? ci->scale : 1.0;
    s->tol = pa->price_tol > 0 ? pa->price_tol : 0;
    for (int j = 0; j <= L; j++)
        workload_terms(&ci->uniform[j], s->T[j]);
    /* the uniform levels' own qualities (the quality rule's, whatever it is):
     * an adapted option's follows its level's */
    for (int j = 0; j <= L; j++) {
        const WssAdaptOption key = {.level = j, .eps_t = 1.0};
        const WssAdaptOption *t = ci->twins == pa->twins && j <= pa->levels && pa->utwin[j] >= 0
            ? &pa->twins[pa->utwin[j]] : wss_adapt_control_twin(ci, &key);
        s->uq[j] = option_quality(pa, ci, t && t->eps_t == 1.0 ? t : &key, quality_error);
    }
    s->all = !pa->have_ref || pa->ref_levels != L || pa->ref_quality != quality_error;
    s->anybad = 0;
    for (int j = 0; j <= L; j++) {
        s->bad[j] = s->all || level_moved(pa, ci, s->T[j], j, s->tol);
        s->anybad |= s->bad[j];
        if (s->bad[j]) {
            memcpy(pa->ref_T[j], s->T[j], sizeof s->T[j]);
            pa->ref_q[j] = s->uq[j], pa->ref_rejected[j] = ci->uniform[j].rejected;
        }
    }
    for (int j = 0; j <= L; j++) {
        level_coefs(ci->profile, &ci->uniform[j], s->coef[j]);
        s->ucost[j] = wss_model_object_ms(ci->profile, &ci->uniform[j]) * s->scale;
        for (int k = 0; k < PLAY_ADAPT_TERMS; k++)
            s->r[j][k] = pa->ref_T[j][k] != 0 ? s->T[j][k] / pa->ref_T[j][k] : 1.0;
        for (int k = 0; k < 2; k++)
            s->lr[j][k] = s->r[j][4 + k] > 0 ? log(s->r[j][4 + k]) : 0.0;
        s->qr[j] = pa->ref_q[j] != 0 ? s->uq[j] / pa->ref_q[j] : 1.0;
    }
    return 0;
}

/* Option o (of pa->in, or its frontier copy) priced from its cache entry q
 * (it is neither new nor reads a level in s->bad): its terms times the
 * factors of the levels they came from, with this frame's profile. */
static void price_cached(const WssAdaptOption *o, const PlayAdaptPrice *q,
                         const WssAdaptControlInput *ci, const LevelState *s, WssOption *out)
{
    *out = (WssOption){.level = o->level, .eps_t = o->eps_t, .triangles = (double)o->triangles};
    if (q->exact) {
        out->cost_ms = s->ucost[o->level];
        out->quality = s->uq[o->level];
        return;
    }
    double t[PLAY_ADAPT_TERMS];
    for (int m = 0; m < PLAY_ADAPT_TERMS; m++)
        t[m] = q->T[m] * term_factor(&q->info, s->r, s->lr, s->tol, m);
    t[5] = t[5] < t[4] ? t[5] : t[4];
    if (o->view_dependent) {
        /* the culled triangles from the twin, or pculled_vd
         * (wss_adapt_control_workload): not one level's term times
         * a constant, so made again */
        const WssWorkload *dw = &ci->uniform[q->info.density];
        const double F = (double)o->triangles;
        const double Fc = (dw->F > 0 ? dw->Fc / dw->F : 0.0) * F;
        double pc = ci->pculled_vd >= 0 ? ci->pculled_vd : dw->pculled;
        if (q->twin_F > 0) {
            const WssWorkload *tw = &ci->uniform[q->info.culled];
            const double tc = (tw->F > 0 ? tw->Fc / tw->F : 0.0) * q->twin_F;
            pc = (tw->pculled * (q->twin_F + tc) - (q->twin_F - F)) / (F + Fc);
            pc = pc < 0 ? 0 : pc > 1 ? 1 : pc;
            /* and the lit vertices: the twin's clipped ones less those dropped */
            const double V = (double)o->vertices;
            if (q->twin_V >= V && V > 0) {
                double pv = (tw->pclipped * q->twin_V - (q->twin_V - V)) / V;
                pv = pv < 0 ? 0 : pv > 1 ? 1 : pv;
                t[1] = (1.0 - pv) * V;
            }
        }
        t[2] = (1.0 - pc) * (F + Fc);
    }
    out->cost_ms = terms_ms(s->coef[o->level], t) * s->scale;
    out->quality = q->quality * s->qr[o->level];
}

/* A hint to the processor: bring in the lines that hold [p, p + n)
 * (nothing where the compiler has no prefetch). */
static void prefetch_range(const void *p, size_t n)
{
#if defined(__GNUC__) || defined(__clang__)
    const char *c = p;
    for (size_t k = 0; k < n; k += 64)
        __builtin_prefetch(c + k);
    if (n > 0)
        __builtin_prefetch(c + n - 1);
#else
    (void)p, (void)n;
#endif
}

/*
 * Prices pa->in into pa->priced / pa->src, sorted (priced_before). Each
 * option keeps its Equation 1 terms at the uniform levels' reference
 * workloads (those it was priced from scratch at) and the levels they came
 * from (wss_adapt_control_workload_info). Later frames price it from those
 * terms, each times the ratio of the same term of the level it came from,
 * now to then (term_factor; the view-dependent options' set-up triangles,
 * which mix two levels' culling, made again), with this frame's profile
 * (the online model changes it every frame; the price is linear in its
 * constants) and its quality scaled as its uniform level's. An option new to
 * the list, or reading a level whose reference must be made again
 * (level_moved), is priced from scratch (wss_adapt_control_workload_info and
 * wss_model_object_ms, as wss_adapt_control_options); the uniform levels
 * always exactly. Unchanged workloads give exactly the prices from scratch.
 */
static int price_options(PlayAdapt *pa, const WssAdaptControlInput *ci, int quality_error,
                         const LevelState *s)
{
    const int L = s->L, all = s->all;
    const int *bad = s->bad;
    const double tol = s->tol;
    const double (*r)[PLAY_ADAPT_TERMS] = s->r;
    const double *qr = s->qr;
    int n = pa->nout_priced;
    if (all || !pa->order_valid) {
        /* the list changed: in its own order, sorted below */
        n = 0;
        for (int i = 0; i < pa->nin; i++)
            if (pa->in[i].level <= L)
                pa->src[n++] = i;
    }
    /* src follows the last order, not the entries': the entries a few
     * steps ahead are asked for, or each one is a miss (the frame's drawing
     * evicted the list) */
    enum { AHEAD = 6 };
    for (int k = 0; k < AHEAD && k < n; k++) {
        prefetch_range(&pa->in[pa->src[k]], sizeof *pa->in);
        prefetch_range(&pa->price[pa->src[k]], sizeof *pa->price);
    }
    for (int k = 0; k < n; k++) {
        const int i = pa->src[k];
        if (k + AHEAD < n) {
            prefetch_range(&pa->in[pa->src[k + AHEAD]], sizeof *pa->in);
            prefetch_range(&pa->price[pa->src[k + AHEAD]], sizeof *pa->price);
        }
        const WssAdaptOption *o = &pa->in[i];
        PlayAdaptPrice *q = &pa->price[i];
        WssOption *out = &pa->priced[k];
        *out = (WssOption){.level = o->level, .eps_t = o->eps_t,
                           .triangles = (double)o->triangles};
        if (!all && i < pa->fresh_from && (q->exact || !uses_level(q, o->level, bad))) {
            price_cached(o, q, ci, s, out);
            pa->reuses++;
            continue;
        }
        /* from scratch */
        WssWorkload w;
        int rc = wss_adapt_control_workload_info(ci, o, &w, &q->info);
        if (rc)
            return rc;
        double t[PLAY_ADAPT_TERMS];
        workload_terms(&w, t);
        q->exact = o->eps_t == 1.0 && !o->view_dependent;
        const WssAdaptOption *tw = o->view_dependent ? wss_adapt_control_twin(ci, o) : NULL;
        q->twin_F = tw && tw->triangles >= o->triangles && o->triangles > 0 ? (double)tw->triangles
                                                                             : 0;
        q->twin_V = q->twin_F > 0 ? (double)tw->vertices : 0;
        /* kept relative to the levels' references (the factor the cache
         * would apply now taken off: 1 for the levels just priced) */
        for (int m = 0; m < PLAY_ADAPT_TERMS; m++) {
            const double g = term_factor(&q->info, r, s->lr, tol, m);
            q->T[m] = g > 0 ? t[m] / g : t[m];
        }
        /* the quality of a view-dependent option is its static twin's; the
         * detail quality reads a static option's error removed through its
         * twin entry (itself) */
        const WssAdaptOption *qo = o->view_dependent                  ? tw
                                   : quality_error == PLAY_QUALITY_DETAIL ? wss_adapt_control_twin(ci, o)
                                                                         : o;
        const double quality = option_quality(pa, ci, qo ? qo : o, quality_error);
        q->quality = qr[o->level] > 0 ? quality / qr[o->level] : quality;
        out->cost_ms = wss_model_object_ms(ci->profile, &w) * s->scale;
        out->quality = quality;
        pa->pricings++;
    }
    sort_priced(pa, n);
    pa->ref_levels = L, pa->ref_quality = quality_error;
    pa->nout_priced = n;
    pa->fresh_from = pa->nin;
    pa->have_ref = 1, pa->order_valid = 1;
    return n;
}

/* ------------------------------------------------------------ frontier */

/* Widens [lo, hi] by now / ref; 0 when one of the two is 0 and the other
 * not (no ratio: the frontier must be found again). */
static int widen(double ref, double now, double *lo, double *hi)
{
    if (ref == 0 || now == 0)
        return ref == now;
    const double x = now / ref;
    *lo = x < *lo ? x : *lo;
    *hi = x > *hi ? x : *hi;
    return 1;
}

/*
 * 1 when the options given out last (the pruned and thinned frontier) must
 * be found again among every option rather than priced alone. Every cost is
 * a positive sum of the uniform levels' terms times the profile's constants
 * (price_cached), so when each term of every level moved by a factor within
 * [a, b] since the frontier was found, and each constant within [c, d],
 * each option's cost moved by a factor within [ac, bd]: one option's cost
 * against another's by at most bd / ac. A factor common to every cost (a
 * drift scale, the object coming closer) and one common to every quality
 * (pixels per unit) change neither the dominance nor the thinning. So the
 * frontier stands while bd / ac and the qualities' spread stay within
 * 1 + front_tol: an option left out is then dearer by at most that share,
 * for no more quality, than one offered (the thinning to max options
 * already spaces them (dearest / cheapest)^(1 / (max - 1)) apart). The bound
 * holds for constants >= 0; a constant fitted below 0 (a term the
 * calibration cannot tell from 0) loosens it by that term's share of the
 * cost. Also found again: a new list, a level reference made again,
 * another quality rule or room, and auto mode's added costs moving by
 * more than front_tol.
 */
static int front_stale(const PlayAdapt *pa, const LevelState *s, int quality_error, int max,
                       double add_list, double add_tri)
{
    const double tol = pa->front_tol;
    if (!(tol > 0) || !(pa->price_tol > 0) || !pa->front_valid || s->all || s->anybad ||
        !pa->order_valid || pa->fresh_from < pa->nin || max != pa->front_max ||
        quality_error != pa->front_quality || s->L != pa->front_levels)
        return 1;
    if (fabs(add_list - pa->front_add[0]) > tol * pa->front_add[0] ||
        fabs(add_tri - pa->front_add[1]) > tol * pa->front_add[1])
        return 1;
    double a = INFINITY, b = 0, c = INFINITY, d = 0, qa = INFINITY, qb = 0;
    for (int j = 0; j <= s->L; j++) {
        if (s->coef[j][7] != pa->front_coef[j][7])
            return 1;
        for (int k = 0; k < PLAY_ADAPT_TERMS; k++)
            if (!widen(pa->front_T[j][k], s->T[j][k], &a, &b) ||
                !widen(pa->front_coef[j][k], s->coef[j][k], &c, &d))
                return 1;
        if (!widen(pa->front_uq[j], s->uq[j], &qa, &qb))
            return 1;
    }
    const double cost_spread = a <= b && c <= d ? (b * d) / (a * c) : 1.0;
    const double q_spread = qa <= qb ? qb / qa : 1.0;
    return cost_spread > 1 + tol || q_spread > 1 + tol;
}

/* The frontier just given out, and what it was found at (front_stale). */
static void front_keep(PlayAdapt *pa, const LevelState *s, int quality_error, int max,
                       double add_list, double add_tri)
{
    pa->nfront = pa->nout;
    memcpy(pa->front_src, pa->out_src, (size_t)pa->nout * sizeof *pa->front_src);
    /* the frontier's options and prices side by side, so that the frames that
     * price it alone read a few contiguous lines (play_adapt_prefetch), not
     * entries scattered over the whole list */
    for (int k = 0; k < pa->nout; k++) {
        pa->front_in[k] = pa->in[pa->out_src[k]];
        pa->front_price[k] = pa->price[pa->out_src[k]];
    }
    const size_t rows = (size_t)s->L + 1; /* the levels level_state filled */
    memcpy(pa->front_T, s->T, rows * sizeof s->T[0]);
    memcpy(pa->front_coef, s->coef, rows * sizeof s->coef[0]);
    memcpy(pa->front_uq, s->uq, rows * sizeof s->uq[0]);
    pa->front_add[0] = add_list, pa->front_add[1] = add_tri;
    pa->front_max = max, pa->front_quality = quality_error, pa->front_levels = s->L;
    pa->front_valid = pa->nout > 0;
    pa->front_finds++;
}

/* The standing frontier priced alone (price_cached, the prices the full
 * list would give them), cheapest first, dominated ones left out. */
static int price_front(PlayAdapt *pa, const WssAdaptControlInput *ci, const LevelState *s,
                       double add_list, double add_tri, WssOption *opt)
{
    int m = 0;
    for (int k = 0; k < pa->nfront; k++) {
        const int i = pa->front_src[k];
        const WssAdaptOption *fo = &pa->front_in[k];
        WssOption o;
        price_cached(fo, &pa->front_price[k], ci, s, &o);
        if (fo->view_dependent)
            o.cost_ms += add_list + add_tri * (double)fo->triangles;
        /* insertion in the controller's order (priced_before) */
        int j = m;
        for (; j > 0 && priced_before(&o, i, &opt[j - 1], pa->out_src[j - 1]); j--)
            opt[j] = opt[j - 1], pa->out_src[j] = pa->out_src[j - 1];
        opt[j] = o, pa->out_src[j] = i;
        m++;
    }
    pa->reuses += m;
    int n = 0;
    double best = -INFINITY;
    for (int k = 0; k < m; k++) {
        if (opt[k].quality <= best)
            continue;
        if (n > 0 && opt[k].cost_ms == opt[n - 1].cost_ms)
            n--;
        best = opt[k].quality;
        opt[n] = opt[k], pa->out_src[n] = pa->out_src[k];
        n++;
    }
    pa->nout = n;
    pa->front_hits++;
    return n;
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
        /* the static ones are pa->stat, listed once; the view-dependent
         * ones from the last listing's counts, only the base triangles
         * whose view test changed counted again */
        int64_t recounted = 0;
        const int n = wss_adapt_lister_options(pa->lister, view, pa->vd, pa->cap, &recounted);
        if (n < 0)
            return n;
        pa->nvd = n;
        pa->vd_recounted += recounted;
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
    if (want_vd && view && pa->price_overhead) {
        const int moved = pa->have_move && view_moved(&pa->move_view, view, pa->centre, pa->radius);
        if (moved || !pa->have_move)
            pa->move_view = *view, pa->have_move = 1;
        pa->move_rate = 0.9 * pa->move_rate + 0.1 * moved;
    }
    if (listed || !pa->in_valid) {
        pa->nin = 0;
        for (int i = 0; i < pa->nstat && pa->mode != PLAY_ADAPT_SILHOUETTE; i++)
            pa->in[pa->nin++] = pa->stat[i];
        /* the static part stands (priced as before), the view-dependent
         * options from there on are new */
        pa->fresh_from = pa->in_valid && pa->order_valid ? pa->nin : 0;
        pa->order_valid = 0;
        if (want_vd && pa->have_vd)
            for (int i = 0; i < pa->nvd && pa->nin < pa->cap; i++)
                pa->in[pa->nin++] = pa->vd[i];
        pa->in_valid = 1;
        /* the option an object out of view is given (below): of equal
         * prices (0) and qualities (0), priced_before's first */
        pa->off_pick = -1;
        for (int i = 0; i < pa->nin; i++)
            if (pa->in[i].level <= pa->levels &&
                (pa->off_pick < 0 || pa->in[i].eps_t > pa->in[pa->off_pick].eps_t))
                pa->off_pick = i;
    }
    /* An object out of view (every level rejected) costs 0 at every option
     * and removes nothing: pruned, its list is the one option priced_before
     * puts first (the highest eps_t, then the first listed), given without
     * pricing the others (house: a quarter of its objects a frame). Not in
     * auto mode, whose view-dependent options carry their own costs. */
    int off = prune && !pa->price_overhead && pa->off_pick >= 0 &&
              pa->in[pa->off_pick].level <= ci->max_level && ci->uniform;
    for (int j = 0; off && j <= ci->max_level; j++)
        off = ci->uniform[j].rejected;
    if (off) {
        const WssAdaptOption *o = &pa->in[pa->off_pick];
        opt[0] = (WssOption){.level = o->level, .eps_t = o->eps_t, .cost_ms = 0.0,
                             .quality = 0.0, .triangles = (double)o->triangles};
        pa->out_src[0] = pa->off_pick;
        pa->nout = 1;
        pa->off_hits++;
        return 1;
    }
    WssAdaptControlInput c2 = *ci;
    if (!c2.twins)
        c2.twins = pa->twins, c2.ntwins = pa->nstat;
    ci = &c2;
    LevelState s;
    int rc = level_state(pa, ci, quality_error, &s);
    if (rc)
        return rc;
    /* auto mode: a view-dependent option's own cost a frame, add_list +
     * add_tri x its triangles: listed and rebuilt at the rate the view
     * moves, kept (lag check) otherwise. Measured on the frames that drew
     * view dependence, the rate on every frame: before, the mean time of
     * the frames that drew it per triangle was charged to every frame, so
     * one rebuild in Table 1's near view (0.32 ms for 3,968 triangles, the
     * view then still for 20 frames) priced it out for the rest of the run. */
    const double rate = pa->move_rate;
    const double add_list = pa->price_overhead
        ? pa->vd_list_ms * rate + (pa->vd_checks ? pa->vd_check_ms / (double)pa->vd_checks : 0.0)
        : 0.0;
    const double add_tri = pa->price_overhead && pa->vd_build_tris > 0
        ? pa->vd_build_ms / pa->vd_build_tris * rate : 0.0;
    if (prune && !front_stale(pa, &s, quality_error, max, add_list, add_tri))
        return price_front(pa, ci, &s, add_list, add_tri, opt);
    int n = price_options(pa, ci, quality_error, &s);
    if (n < 0)
        return n;
    if (n == 0)
        return WSS_ERR_INVAL;
    if (pa->price_overhead) {
        for (int k = 0; k < n; k++)
            if (pa->in[pa->src[k]].view_dependent)
                pa->priced[k].cost_ms += add_list + add_tri * (double)pa->in[pa->src[k]].triangles;
        /* the added cost can reorder the list: cheapest first again */
        sort_priced(pa, n);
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
    for (int k = 0; k < m; k++) {
        opt[k] = pa->priced[pa->keep[k]];
        pa->out_src[k] = pa->src[pa->keep[k]];
    }
    pa->nout = m;
    if (prune)
        front_keep(pa, &s, quality_error, max, add_list, add_tri);
    else
        pa->front_valid = 0;
    return m;
}

void play_adapt_prefetch(const PlayAdapt *pa)
{
    if (!pa->a)
        return;
    prefetch_range(pa, sizeof *pa);
    if (pa->front_valid) {
        prefetch_range(pa->front_in, (size_t)pa->nfront * sizeof *pa->front_in);
        prefetch_range(pa->front_price, (size_t)pa->nfront * sizeof *pa->front_price);
        prefetch_range(pa->front_src, (size_t)pa->nfront * sizeof *pa->front_src);
        prefetch_range(pa->out_src, (size_t)pa->nfront * sizeof *pa->out_src);
    }
    /* each uniform level's own entry and error removed (level_state) */
    for (int j = 0; j <= pa->levels && j <= WSS_MAX_LEVELS; j++)
        if (pa->utwin[j] >= 0) {
            prefetch_range(&pa->twins[pa->utwin[j]], 1);
            if (pa->removed)
                prefetch_range(&pa->removed[pa->utwin[j]], 1);
        }
}

const WssAdaptOption *play_adapt_source(const PlayAdapt *pa, int k)
{
    if (!pa->a || k < 0 || k >= pa->nout)
        return NULL;
    return &pa->in[pa->out_src[k]];
}

/* ---------------------------------------------------------------- mesh */

static int adapt_mesh(PlayAdapt *pa, const PlayObject *po, const WssAdaptOption *o,
                      const WssAdaptParams *view, int textured, int mobile,
                      const WssRenderMesh **m, int *rebuilt);

static double thread_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

int play_adapt_mesh(PlayAdapt *pa, const PlayObject *po, const WssAdaptOption *o,
                    const WssAdaptParams *view, int textured, int mobile,
                    const WssRenderMesh **m, int *rebuilt)
{
    if (!(pa->price_overhead && o && o->view_dependent))
        return adapt_mesh(pa, po, o, view, textured, mobile, m, rebuilt);
    /* auto mode: what a view-dependent mesh costs, a rebuild per triangle
     * and a frame that keeps it (play_adapt_options prices them) */
    const double t0 = thread_ms();
    const int rc = adapt_mesh(pa, po, o, view, textured, mobile, m, rebuilt);
    const double ms = thread_ms() - t0;
    if (*rebuilt) {
        pa->vd_build_ms += ms;
        pa->vd_build_tris += (double)(o->triangles > 0 ? o->triangles : 1);
    } else {
        pa->vd_check_ms += ms;
        pa->vd_checks++;
    }
    return rc;
}

static int adapt_mesh(PlayAdapt *pa, const PlayObject *po, const WssAdaptOption *o,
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
    pa->have_built = !o->view_dependent;
    if (pa->have_built)
        pa->built = *o;
    *m = &pa->m;
    return 0;
}

int play_adapt_needs_rebuild(const PlayAdapt *pa, const WssAdaptOption *o)
{
    if (!pa || !o || o->view_dependent || o->eps_t >= 1.0)
        return 0;
    return !(pa->have_built && pa->built.level == o->level && pa->built.eps_t == o->eps_t);
}

int play_adapt_plan_rebuilds(int n, const int *need, const double *cost, const int *wait,
                             double slack_ms, int max_rebuilds, int *defer)
{
    int made = 0;
    double spent = 0;
    for (int i = 0; i < n; i++)
        defer[i] = need[i] != 0;
    /* the longest waiting first, then object order: a wait is bounded by the
     * objects ahead of it (each frame makes at least one rebuild) */
    while (made < max_rebuilds) {
        int best = -1;
        for (int i = 0; i < n; i++)
            if (defer[i] && (best < 0 || wait[i] > wait[best]))
                best = i;
        if (best < 0)
            break;
        if (made > 0 && !(spent + cost[best] <= slack_ms))
            break;
        defer[best] = 0;
        spent += cost[best];
        made++;
    }
    return made;
}

int play_adapt_substitute(const PlayAdapt *pa, const double *cost, int levels, double built_cost,
                          double chosen_cost, WssAdaptOption *o, double *o_cost)
{
    int best = -2; /* -1: the built mesh; j >= 0: uniform level j */
    double best_cost = 0;
    const int have = pa && pa->have_built;
    /* the dearest that fits in the chosen option's cost: the frame then
     * stays within what the controller planned */
    for (int j = -1; j <= levels; j++) {
        if (j < 0 && !have)
            continue;
        const double c = j < 0 ? built_cost : cost[j];
        if (c <= chosen_cost && (best == -2 || c > best_cost))
            best = j, best_cost = c;
    }
    if (best == -2)
        for (int j = -1; j <= levels; j++) {
            if (j < 0 && !have)
                continue;
            const double c = j < 0 ? built_cost : cost[j];
            if (best == -2 || c < best_cost)
                best = j, best_cost = c;
        }
    if (best == -1) {
        *o = pa->built;
    } else {
        *o = (WssAdaptOption){ .level = best, .eps_t = 1.0 };
        if (pa && best <= pa->levels && pa->utwin[best] >= 0) {
            o->triangles = pa->twins[pa->utwin[best]].triangles;
            o->vertices = pa->twins[pa->utwin[best]].vertices;
        }
    }
    *o_cost = best_cost;
    return best == -1;
}

double play_adapt_rebuild_charge(const PlayAdapt *pa, const WssAdaptOption *o, double ms_per_tri)
{
    if (!(ms_per_tri > 0) || !play_adapt_needs_rebuild(pa, o))
        return 0.0;
    return ms_per_tri * (double)(o->triangles > 0 ? o->triangles : 1);
}

int play_adapt_charge_rebuilds(PlayAdapt *pa, WssOption *opt, int n, double ms_per_tri, int prune)
{
    if (!pa || !pa->a || n <= 0 || n > pa->nout || !(ms_per_tri > 0))
        return n;
    int charged = 0;
    for (int k = 0; k < n; k++) {
        const double c = play_adapt_rebuild_charge(pa, &pa->in[pa->out_src[k]], ms_per_tri);
        opt[k].cost_ms += c;
        charged |= c > 0;
    }
    if (!charged)
        return n;
    /* cheapest first again (the controller's order), with the sources */
    for (int k = 1; k < n; k++) {
        const WssOption o = opt[k];
        const int i = pa->out_src[k];
        int j = k;
        for (; j > 0 && priced_before(&o, i, &opt[j - 1], pa->out_src[j - 1]); j--)
            opt[j] = opt[j - 1], pa->out_src[j] = pa->out_src[j - 1];
        opt[j] = o, pa->out_src[j] = i;
    }
    int m = n;
    if (prune) {
        /* an option that now costs more than a cheaper one for no more
         * quality is never the predictive controller's choice */
        m = 0;
        double best = -INFINITY;
        for (int k = 0; k < n; k++) {
            if (opt[k].quality <= best)
                continue;
            if (m > 0 && opt[k].cost_ms == opt[m - 1].cost_ms)
                m--;
            best = opt[k].quality;
            opt[m] = opt[k], pa->out_src[m] = pa->out_src[k];
            m++;
        }
    }
    pa->nout = m;
    return m;
}
