/* Non-uniform operating points priced for the frame controller (Tack et al.
 * 2004, section 5.2.4): each option of wss_adapt_options gets a workload for
 * Equation 1 built from the uniform levels' workloads, with the parameters
 * section 5.2.3 discusses for non-uniform meshes: V and F counted on the base
 * mesh, S and P switching from the base mesh's to the uniform mesh's at eps',
 * pculled as measured with view dependence. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "wss_adapt_control.h"

void wss_adapt_control_default_input(WssAdaptControlInput *ci)
{
    memset(ci, 0, sizeof *ci);
    ci->eps_switch = 0.5;
    ci->span_rule = WSS_ADAPT_SPANS_BY_TRIANGLES;
    ci->pculled_vd = 0.45;
    ci->scale = 1.0;
}

static double ratio(double num, double den)
{
    return den > 0 ? num / den : 0.0;
}

/* Before (level, eps_t) a, in the twins' order. */
static int twin_before(const WssAdaptOption *t, int level, double eps_t)
{
    return t->level < level || (t->level == level && t->eps_t <= eps_t);
}

const WssAdaptOption *wss_adapt_control_twin(const WssAdaptControlInput *ci,
                                             const WssAdaptOption *o)
{
    if (!ci || !o || !ci->twins || ci->ntwins <= 0)
        return NULL;
    /* the last twin at or before (o->level, o->eps_t): binary search */
    int lo = 0, hi = ci->ntwins;
    while (lo < hi) {
        const int mid = lo + (hi - lo) / 2;
        if (twin_before(&ci->twins[mid], o->level, o->eps_t))
            lo = mid + 1;
        else
            hi = mid;
    }
    if (lo == 0)
        return NULL;
    const WssAdaptOption *t = &ci->twins[lo - 1];
    return t->level == o->level && !t->view_dependent ? t : NULL;
}

int wss_adapt_control_workload(const WssAdaptControlInput *ci, const WssAdaptOption *o,
                               WssWorkload *w)
{
    return wss_adapt_control_workload_info(ci, o, w, NULL);
}

int wss_adapt_control_workload_info(const WssAdaptControlInput *ci, const WssAdaptOption *o,
                                    WssWorkload *w, WssAdaptWorkloadInfo *info)
{
    if (!ci || !ci->uniform || !o || !w || o->level < 0 || o->level > ci->max_level)
        return WSS_ERR_INVAL;
    const WssWorkload *u = &ci->uniform[o->level];
    *w = *u;
    if (info)
        *info = (WssAdaptWorkloadInfo){.density = o->level, .span_lo = o->level,
                                       .span_hi = o->level, .span_t = 0, .pixels = o->level,
                                       .culled = o->level};
    if (o->eps_t == 1.0 && !o->view_dependent)
        return 0;
    /* The level whose triangle density is nearest: its per-triangle fractions. */
    int d = 0;
    double best = INFINITY;
    for (int j = 0; j <= o->level; j++) {
        const double f = ci->uniform[j].F;
        const double dist = f > 0 && o->triangles > 0 ? fabs(log((double)o->triangles / f)) : INFINITY;
        if (dist < best)
            best = dist, d = j;
    }
    const WssWorkload *dw = &ci->uniform[d];
    const WssWorkload *sp = o->eps_t < ci->eps_switch ? &ci->uniform[0] : u;
    double S = sp->S, Sd = sp->Sd, P = sp->P;
    /* A view-dependent option refines what is seen like its static twin
     * (below): its spans and pixels are the twin's. */
    const WssAdaptOption *twin = o->view_dependent ? wss_adapt_control_twin(ci, o) : NULL;
    if (twin && twin->triangles < o->triangles)
        twin = NULL;
    const double span_T = twin ? (double)twin->triangles : (double)o->triangles;
    if (ci->span_rule == WSS_ADAPT_SPANS_BY_TRIANGLES && span_T > 0) {
        /* Spans by the triangle count: a power law between the two uniform
         * levels whose counts bracket the option's (S grows as sqrt(F)
         * between uniform levels, 2^j against 4^j). Measured in the player
         * on figure7: the base mesh's S below eps' under-predicted a level-4
         * eps_t = 0.47 frame by a factor of 8 (12,775 spans priced, 109,733
         * drawn), which the controller then chose for its false cheapness. */
        const double T = span_T;
        int lo = 0;
        for (int j = 0; j <= o->level; j++)
            if (ci->uniform[j].F > 0 && ci->uniform[j].F <= T)
                lo = j;
        const int hi = lo < o->level ? lo + 1 : lo;
        const WssWorkload *a = &ci->uniform[lo], *b = &ci->uniform[hi];
        double t = 0;
        if (hi != lo && a->F > 0 && b->F > a->F)
            t = log(T / a->F) / log(b->F / a->F);
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        const double sa = a->S > 0 ? a->S : 1, sb = b->S > 0 ? b->S : 1;
        const double da = a->Sd > 0 ? a->Sd : 1, db = b->Sd > 0 ? b->Sd : 1;
        S = a->S > 0 && b->S > 0 ? sa * pow(sb / sa, t) : a->S + t * (b->S - a->S);
        Sd = a->Sd > 0 && b->Sd > 0 ? da * pow(db / da, t) : a->Sd + t * (b->Sd - a->Sd);
        P = u->P; /* the covered pixels hardly depend on the mesh (RESULTS.md) */
        if (info)
            info->span_lo = lo, info->span_hi = hi, info->span_t = t;
    } else if (info) {
        info->span_lo = info->span_hi = info->pixels = sp == u ? o->level : 0;
    }
    if (info)
        info->density = info->culled = d;
    const double F = (double)o->triangles, V = (double)o->vertices;
    w->V = V, w->F = F;
    w->Vc = ratio(dw->Vc, dw->V) * V;
    w->Fc = ratio(dw->Fc, dw->F) * F;
    w->Fd = ratio(dw->Fd, dw->F + dw->Fc) * (F + w->Fc);
    w->pclipped = dw->pclipped;
    w->pculled = o->view_dependent && ci->pculled_vd >= 0 ? ci->pculled_vd : dw->pculled;
    if (twin && F > 0) {
        /* The twin's culled triangles at the fraction of the uniform level of
         * its density, less those view dependence dropped. */
        int e = 0;
        double be = INFINITY;
        for (int j = 0; j <= o->level; j++) {
            const double f = ci->uniform[j].F;
            const double dist = f > 0 && twin->triangles > 0
                ? fabs(log((double)twin->triangles / f)) : INFINITY;
            if (dist < be)
                be = dist, e = j;
        }
        const WssWorkload *tw = &ci->uniform[e];
        if (info)
            info->culled = e;
        const double tF = (double)twin->triangles;
        const double tc = ratio(tw->Fc, tw->F) * tF;
        const double culled = tw->pculled * (tF + tc) - (tF - F);
        const double pc = culled / (F + w->Fc);
        w->pculled = pc < 0 ? 0 : pc > 1 ? 1 : pc;
        /* Likewise the vertices outside the frustum, which are not lit: the
         * twin's at that level's fraction, less those dropped. A patch is
         * dropped when it lies outside the frustum or faces away, so the
         * kept vertices are mostly inside; the uniform fraction priced the
         * near view of Table 1 (bunny00, level 3) at 90% clipped against
         * 45% counted, a fifth of the lit vertices. Exact where nothing
         * outside is dropped (the whole object in view: both 0), low where
         * back-facing patches inside the frustum are dropped too. */
        const double tV = (double)twin->vertices;
        if (tV >= V && V > 0) {
            const double clipped = tw->pclipped * tV - (tV - V);
            const double pv = clipped / V;
            w->pclipped = pv < 0 ? 0 : pv > 1 ? 1 : pv;
        }
    }
    w->S = S, w->P = P, w->Sd = Sd < S ? Sd : S;
    return 0;
}

typedef struct Ranked {
    WssOption o;
    int src;
} Ranked;

static int cmp_ranked(const void *pa, const void *pb)
{
    const Ranked *a = pa, *b = pb;
    if (a->o.cost_ms != b->o.cost_ms)
        return a->o.cost_ms < b->o.cost_ms ? -1 : 1;
    if (a->o.quality != b->o.quality)
        return a->o.quality > b->o.quality ? -1 : 1;
    if (a->o.eps_t != b->o.eps_t)
        return a->o.eps_t > b->o.eps_t ? -1 : 1;
    return (a->src > b->src) - (a->src < b->src);
}

int wss_adapt_control_options(const WssAdaptControlInput *ci, const WssAdaptOption *in, int n,
                              WssOption *out, int *src, int max_out)
{
    if (!ci || !ci->profile || !ci->uniform || (!in && n > 0) || n < 0 || max_out < 0 ||
        (!out && max_out > 0) || ci->max_level < 0 || ci->max_level > WSS_MAX_LEVELS)
        return WSS_ERR_INVAL;
    Ranked *r = malloc((size_t)(n > 0 ? n : 1) * sizeof *r);
    if (!r)
        return WSS_ERR_NOMEM;
    const double scale = ci->scale > 0 ? ci->scale : 1.0;
    const double f0 = ci->uniform[0].F;
    int m = 0;
    for (int i = 0; i < n; i++) {
        if (in[i].level > ci->max_level)
            continue;
        WssWorkload w;
        int rc = wss_adapt_control_workload(ci, &in[i], &w);
        if (rc) {
            free(r);
            return rc;
        }
        const WssWorkload *u = &ci->uniform[in[i].level];
        double q = 0;
        if (!u->rejected) {
            /* Exactly the uniform rule at eps_t = 1; elsewhere the even-spread
             * edge length of a mesh of that many triangles. */
            const double keep = in[i].eps_t == 1.0 && !in[i].view_dependent
                ? ldexp(1.0, -in[i].level)
                : (in[i].triangles > 0 ? sqrt(f0 / (double)in[i].triangles) : 1.0);
            q = u->P * (1.0 - (keep > 1 ? 1 : keep));
        }
        r[m].o = (WssOption){.level = in[i].level, .eps_t = in[i].eps_t,
                             .cost_ms = wss_model_object_ms(ci->profile, &w) * scale,
                             .quality = q, .triangles = (double)in[i].triangles};
        r[m++].src = i;
    }
    qsort(r, (size_t)m, sizeof *r, cmp_ranked);
    const int k = m < max_out ? m : max_out;
    for (int i = 0; i < k; i++) {
        out[i] = r[i].o;
        if (src)
            src[i] = r[i].src;
    }
    free(r);
    return k;
}
