/* wss-play's adapt path (tools/play_adapt.c) on a procedural sphere: the
 * camera seen from the object (eye and frustum planes), the options each
 * mode gives the controller (cheapest first, quality rising, the mode's kind
 * only, the uniform top level present), and for every option the mesh drawn:
 * its triangle count equals the option's analytic count, and a static
 * selection of the closed sphere is watertight (every directed edge once,
 * its reverse once). With the camera near the surface, view dependence drops
 * patches outside the frustum and behind the object. The pricing cache
 * against pricing from scratch (check_cache). Synthetic profile and
 * workloads: no timing. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../check.h"
#include "play_adapt.h"

#define LEVELS 3

static void make_profile(WssDeviceProfile *p)
{
    memset(p, 0, sizeof *p);
    p->version = WSS_DEVICE_PROFILE_VERSION;
    p->width = 640, p->height = 480;
    p->tfixed.value = 0.2;
    p->tmp.value = 2e-5, p->tvl.value = 1e-5, p->tl.value = 1e-5;
    p->have_mode[WSS_MODE_SMOOTH] = 1;
    p->trf[WSS_MODE_SMOOTH].value = 6e-5;
    p->trd[WSS_MODE_SMOOTH].value = 1e-5;
    p->trs[WSS_MODE_SMOOTH].value = 4e-5;
    p->trn[WSS_MODE_SMOOTH].value = 1e-5;
    p->trp[WSS_MODE_SMOOTH].value = 3e-6;
    p->scale = 1;
}

static int cmp_edge(const void *pa, const void *pb)
{
    const int64_t a = *(const int64_t *)pa, b = *(const int64_t *)pb;
    return (a > b) - (a < b);
}

/* 1 when every directed edge of m occurs at most once and, if closed, its
 * reverse occurs too. */
static int edges_ok(const WssRenderMesh *m, int closed)
{
    int64_t *e = malloc(3 * (size_t)m->nf * sizeof *e);
    if (!e)
        return 0;
    for (int32_t f = 0; f < m->nf; f++)
        for (int k = 0; k < 3; k++)
            e[3 * f + k] = (int64_t)m->tri[3 * f + k] * m->nv + m->tri[3 * f + (k + 1) % 3];
    const size_t n = 3 * (size_t)m->nf;
    qsort(e, n, sizeof *e, cmp_edge);
    int ok = 1;
    for (size_t i = 1; i < n && ok; i++)
        ok = e[i] != e[i - 1];
    for (size_t i = 0; i < n && ok && closed; i++) {
        const int64_t r = (e[i] % m->nv) * m->nv + e[i] / m->nv;
        ok = bsearch(&r, e, n, sizeof *e, cmp_edge) != NULL;
    }
    free(e);
    return ok;
}

/* The player's object by hand: every uniform level of sr as a drawable mesh. */
static void make_object(WssSemiRegular *sr, const WssLattice *lat, PlayObject *po)
{
    memset(po, 0, sizeof *po);
    po->sr = sr, po->lat = *lat, po->levels = LEVELS;
    for (int j = 0; j <= LEVELS; j++) {
        WssMesh m = {0};
        CHECK(wss_sr_to_mesh(sr, lat, j, 0, &m) == 0, "level %d mesh", j);
        PlayLevel *s = &po->lv[j];
        s->pos = malloc(3 * (size_t)m.nv * sizeof *s->pos);
        s->tri = malloc(3 * (size_t)m.nf * sizeof *s->tri);
        for (int32_t i = 0; i < 3 * m.nv; i++)
            s->pos[i] = (float)m.pos[i];
        memcpy(s->tri, m.tri, 3 * (size_t)m.nf * sizeof *s->tri);
        for (int k = 0; k < 3; k++)
            s->bounds[k] = 1e30f, s->bounds[k + 3] = -1e30f;
        for (int32_t i = 0; i < m.nv; i++)
            for (int k = 0; k < 3; k++) {
                s->bounds[k] = fminf(s->bounds[k], s->pos[3 * i + k]);
                s->bounds[k + 3] = fmaxf(s->bounds[k + 3], s->pos[3 * i + k]);
            }
        s->m = (WssRenderMesh){.nv = m.nv, .nf = m.nf, .pos = s->pos, .tri = s->tri,
                               .bounds = s->bounds};
        wss_mesh_free(&m);
    }
}

static void free_object(PlayObject *po)
{
    for (int j = 0; j <= LEVELS; j++)
        free(po->lv[j].pos), free(po->lv[j].tri);
}

/* Every option of `mode` for camera cam: the list's order and kinds, and
 * every option's mesh (view-dependent ones each from a fresh context, so
 * that no lag keeps an older mesh). Returns the fewest triangles of a
 * view-dependent option at the top level and eps_t = 1 (-1: none). */
static int64_t check_mode(PlayAdaptMode mode, const PlayObject *po, const WssCamera *cam,
                          const WssAdaptControlInput *ci)
{
    PlayAdapt pa;
    CHECK(play_adapt_open(&pa, mode, po) == 0, "open %s", play_adapt_mode_name(mode));
    WssAdaptParams view;
    play_adapt_view(cam, NULL, &view);
    WssOption opt[1024];
    const int n = play_adapt_options(&pa, ci, &view, 0, 1, opt, 1024);
    CHECK(n > LEVELS + 1, "%s: %d options", play_adapt_mode_name(mode), n);
    int64_t top_vd = -1;
    int have_top = 0;
    for (int k = 0; k < n; k++) {
        const WssAdaptOption *o = play_adapt_source(&pa, k);
        CHECK(o != NULL, "source %d", k);
        if (!o)
            break;
        if (k > 0) {
            CHECK(opt[k].cost_ms > opt[k - 1].cost_ms, "%s: not cheapest first at %d",
                  play_adapt_mode_name(mode), k);
            CHECK(opt[k].quality > opt[k - 1].quality, "%s: quality not rising at %d",
                  play_adapt_mode_name(mode), k);
        }
        CHECK(opt[k].level == o->level && opt[k].eps_t == o->eps_t &&
                  opt[k].triangles == (double)o->triangles,
              "option %d and its source differ", k);
        if (mode == PLAY_ADAPT_CURVATURE)
            CHECK(!o->view_dependent, "curvature: a view-dependent option");
        if (mode == PLAY_ADAPT_SILHOUETTE)
            CHECK(o->view_dependent, "silhouette: a static option");
        have_top |= o->level == LEVELS && o->eps_t == 1.0;
        if (o->view_dependent && o->level == LEVELS && o->eps_t == 1.0)
            top_vd = top_vd < 0 || o->triangles < top_vd ? o->triangles : top_vd;
        PlayAdapt fresh, *use = &pa;
        if (o->view_dependent) {
            CHECK(play_adapt_open(&fresh, mode, po) == 0, "open");
            use = &fresh;
        }
        const WssRenderMesh *m = NULL;
        int rebuilt = 0;
        CHECK(play_adapt_mesh(use, po, o, &view, 1, 0, &m, &rebuilt) == 0, "mesh %d", k);
        if (m) {
            CHECK(m->nf == o->triangles, "%s: option %d (level %d eps_t %g vd %d): %d triangles "
                  "drawn, %lld counted", play_adapt_mode_name(mode), k, o->level, o->eps_t,
                  o->view_dependent, (int)m->nf, (long long)o->triangles);
            CHECK(m->nv == o->vertices, "%s: option %d: %d vertices drawn, %lld counted",
                  play_adapt_mode_name(mode), k, (int)m->nv, (long long)o->vertices);
            CHECK(edges_ok(m, !o->view_dependent), "%s: option %d: %s",
                  play_adapt_mode_name(mode), k,
                  o->view_dependent ? "a directed edge twice" : "not watertight");
            if (o->eps_t == 1.0 && !o->view_dependent)
                CHECK(m == &po->lv[o->level].m, "uniform option not drawn from its level");
            else
                CHECK(m->uv != NULL && m->bounds != NULL, "adapted mesh without uv or bounds");
        }
        if (use != &pa)
            play_adapt_close(&fresh);
    }
    CHECK(have_top, "%s: the top level at eps_t = 1 is not offered", play_adapt_mode_name(mode));
    /* The same frame asked again gives the same list. */
    WssOption again[1024];
    int same = play_adapt_options(&pa, ci, &view, 0, 1, again, 1024) == n;
    for (int k = 0; k < n && same; k++)
        same = again[k].level == opt[k].level && again[k].eps_t == opt[k].eps_t &&
               again[k].cost_ms == opt[k].cost_ms && again[k].quality == opt[k].quality &&
               again[k].triangles == opt[k].triangles;
    CHECK(same, "%s: a second listing differs", play_adapt_mode_name(mode));
    /* Thinned to 6: at most 6, the cheapest and the dearest of the pruned
     * list kept, still cheapest first. */
    WssOption thin[8];
    const int nt = play_adapt_options(&pa, ci, &view, 0, 1, thin, 6);
    CHECK(nt >= 2 && nt <= 6 && thin[0].cost_ms == opt[0].cost_ms &&
              thin[nt - 1].cost_ms == opt[n - 1].cost_ms,
          "%s: thinned to %d", play_adapt_mode_name(mode), nt);
    for (int k = 1; k < nt; k++)
        CHECK(thin[k].cost_ms > thin[k - 1].cost_ms, "thinned list not cheapest first");
    /* Unpruned (fixed and reactive controllers): every option of the mode,
     * each level's eps_t = 1 among them. */
    const int all = play_adapt_options(&pa, ci, &view, 0, 0, again, 1024);
    CHECK(all == pa.nin && all >= n, "%s: unpruned %d of %d", play_adapt_mode_name(mode), all,
          pa.nin);
    for (int j = 0; j <= LEVELS; j++) {
        int found = 0;
        for (int k = 0; k < all; k++)
            found |= again[k].level == j && again[k].eps_t == 1.0;
        CHECK(found, "%s: unpruned: level %d eps_t 1 missing", play_adapt_mode_name(mode), j);
    }
    /* The detail quality: cheapest first with rising quality when pruned, and
     * a static uniform option's quality is its level's tabulated error
     * removed, on screen (unpruned, every option of the mode). */
    pa.px_per_unit = play_pixels_per_unit(cam, 480, NULL, po->lv[0].bounds);
    CHECK(pa.px_per_unit > 0, "pixels per unit %g", pa.px_per_unit);
    const int nd = play_adapt_options(&pa, ci, &view, PLAY_QUALITY_DETAIL, 1, again, 1024);
    CHECK(nd > 1, "%s: detail: %d options", play_adapt_mode_name(mode), nd);
    for (int k = 1; k < nd; k++)
        CHECK(again[k].cost_ms > again[k - 1].cost_ms && again[k].quality > again[k - 1].quality,
              "%s: detail: not cheapest first with rising quality at %d",
              play_adapt_mode_name(mode), k);
    const int ad = play_adapt_options(&pa, ci, &view, PLAY_QUALITY_DETAIL, 0, again, 1024);
    int uniform_ok = 1, seen = 0;
    for (int k = 0; k < ad; k++) {
        const WssAdaptOption *o = play_adapt_source(&pa, k);
        if (!o || o->view_dependent || o->eps_t != 1.0)
            continue;
        const double want = play_detail_quality(ci->uniform[o->level].P, pa.px_per_unit,
                                                pa.err.uniform[o->level], pa.err.area);
        uniform_ok &= fabs(again[k].quality - want) <= 1e-9 * (fabs(want) + 1e-300);
        seen++;
    }
    CHECK(uniform_ok && (mode == PLAY_ADAPT_SILHOUETTE || seen == LEVELS + 1),
          "%s: detail: uniform options' quality (%d seen)", play_adapt_mode_name(mode), seen);
    play_adapt_close(&pa);
    return top_vd;
}

/* What the pricing checks start from: the camera's view, the test profile,
 * a copy of the uniform workloads (the checks change them) and the
 * controller's input reading both. */
static void rig(const WssCamera *cam, const WssWorkload *uni0, WssAdaptParams *view,
                WssDeviceProfile *prof, WssWorkload *uni, WssAdaptControlInput *ci)
{
    play_adapt_view(cam, NULL, view);
    make_profile(prof);
    memcpy(uni, uni0, (LEVELS + 1) * sizeof *uni);
    wss_adapt_control_default_input(ci);
    ci->profile = prof, ci->uniform = uni, ci->max_level = LEVELS;
}

/* The pricing cache against pricing from scratch, over frames whose uniform
 * workloads and profile change: with tolerance 0 (only unchanged levels
 * reuse) the lists are equal bit for bit, the online model's new constants
 * and a new view-dependent listing included; with the default tolerance, a
 * change of every level's counts and fractions by one factor is followed
 * exactly (to rounding: each term is one level's term times a constant),
 * independent changes of up to a factor of 2 to within 0.1% of the price,
 * the uniform levels exactly, and nothing is priced from scratch until a
 * level turns rejected. */
static int same_list(const WssOption *a, int na, const WssOption *b, int nb)
{
    int same = na == nb;
    for (int k = 0; k < na && same; k++)
        same = a[k].level == b[k].level && a[k].eps_t == b[k].eps_t &&
               a[k].cost_ms == b[k].cost_ms && a[k].quality == b[k].quality &&
               a[k].triangles == b[k].triangles;
    return same;
}

static void check_cache(PlayAdaptMode mode, const PlayObject *po, const WssCamera *cam,
                        const WssWorkload *uni0)
{
    const char *name = play_adapt_mode_name(mode);
    PlayAdapt pa, ref;
    CHECK(play_adapt_open(&pa, mode, po) == 0 && play_adapt_open(&ref, mode, po) == 0, "open");
    WssAdaptParams view;
    WssDeviceProfile prof;
    WssWorkload uni[LEVELS + 1];
    WssAdaptControlInput ci;
    rig(cam, uni0, &view, &prof, uni, &ci);
    static WssOption a[1024], b[1024];
    uint32_t seed = 12345;
    /* tolerance 0: frames alternate between repeating the workloads (new
     * profile constants only) and moving them */
    pa.price_tol = 0;
    for (int f = 0; f < 12; f++) {
        prof.trf[WSS_MODE_SMOOTH].value = 6e-5 * (1 + 0.01 * f);
        prof.trp[WSS_MODE_SMOOTH].value = 3e-6 * (1 - 0.005 * f);
        prof.scale = 1 + 0.02 * f;
        ci.scale = prof.scale;
        if (f % 2)
            for (int j = 0; j <= LEVELS; j++) {
                seed = seed * 1103515245u + 12345u;
                uni[j].P *= 1 + 1e-3 * (double)(seed >> 24) / 256.0;
                uni[j].pculled = 0.45 + 0.1 * (double)((seed >> 8) & 0xff) / 256.0;
            }
        if (f % 4 == 3) {
            /* the eye moves: the view-dependent options are listed again,
             * the static ones keep their prices */
            const double t = 0.4;
            const double x = view.eye[0], z = view.eye[2];
            view.eye[0] = cos(t) * x - sin(t) * z, view.eye[2] = sin(t) * x + cos(t) * z;
        }
        for (int prune = 0; prune < 2; prune++) {
            const int na = play_adapt_options(&pa, &ci, &view, f % 3 == 0, prune, a, 1024);
            ref.have_ref = 0;
            const int nb = play_adapt_options(&ref, &ci, &view, f % 3 == 0, prune, b, 1024);
            CHECK(na > 0 && same_list(a, na, b, nb), "%s: frame %d prune %d: cached list differs "
                  "from scratch (tolerance 0)", name, f, prune);
        }
    }
    CHECK(pa.reuses > 0 && pa.pricings > 0, "%s: tolerance 0: %lld reused, %lld priced", name,
          (long long)pa.reuses, (long long)pa.pricings);
    CHECK(mode == PLAY_ADAPT_CURVATURE || pa.vd_lists > 1, "%s: listed %lld times", name,
          (long long)pa.vd_lists);
    play_adapt_view(cam, NULL, &view);
    /* the default tolerance */
    pa.price_tol = PLAY_ADAPT_PRICE_TOL;
    pa.have_ref = 0;
    memcpy(uni, uni0, sizeof uni);
    make_profile(&prof);
    ci.scale = 1;
    play_adapt_options(&pa, &ci, &view, 0, 0, a, 1024);
    const int64_t pricings = pa.pricings;
    for (int f = 0; f < 12; f++) {
        /* f even: one factor on every level's counts; odd: each its own;
         * from frame 8 on, by up to a factor of 2 */
        const double amp = f < 8 ? 0.09 : 0.7;
        const double g = 1 + amp * sin(1.0 + f);
        for (int j = 0; j <= LEVELS; j++) {
            seed = seed * 1103515245u + 12345u;
            const double h = f % 2 ? 1 + amp * ((double)(seed >> 16) / 32768.0 - 1) : g;
            uni[j].Vc = uni0[j].Vc * h, uni[j].Fc = uni0[j].Fc * h, uni[j].Fd = uni0[j].Fd * h;
            uni[j].S = uni0[j].S * h, uni[j].Sd = uni0[j].Sd * h, uni[j].P = uni0[j].P * h;
            uni[j].pculled = 0.5 - 0.2 * (h - 1), uni[j].pclipped = 0.1 + 0.05 * (h - 1);
        }
        const int na = play_adapt_options(&pa, &ci, &view, 0, 0, a, 1024);
        ref.have_ref = 0;
        const int nb = play_adapt_options(&ref, &ci, &view, 0, 0, b, 1024);
        CHECK(na == nb, "%s: %d and %d options", name, na, nb);
        double worst = 0;
        for (int k = 0; k < na && na == nb; k++) {
            /* the same option in the other list (the orders may differ) */
            const WssAdaptOption *o = play_adapt_source(&pa, k);
            int m = -1;
            for (int i = 0; i < nb && m < 0; i++) {
                const WssAdaptOption *p = play_adapt_source(&ref, i);
                if (p->level == o->level && p->eps_t == o->eps_t &&
                    p->view_dependent == o->view_dependent && p->triangles == o->triangles)
                    m = i;
            }
            CHECK(m >= 0, "%s: option %d missing from scratch", name, k);
            if (m < 0)
                continue;
            const double e = fabs(a[k].cost_ms - b[m].cost_ms) / b[m].cost_ms;
            worst = e > worst ? e : worst;
            if (o->eps_t == 1.0 && !o->view_dependent)
                CHECK(a[k].cost_ms == b[m].cost_ms && a[k].quality == b[m].quality,
                      "%s: uniform level %d not exact from the cache", name, o->level);
        }
        /* every term but the spans follows exactly; the spans' first-order
         * mix is within tol^2 / 8 of the power law */
        CHECK(worst <= (f % 2 ? 1e-3 : 1e-12), "%s: frame %d: cached price off by %.3g", name, f,
              worst);
    }
    CHECK(pa.pricings == pricings, "%s: %lld options priced from scratch", name,
          (long long)(pa.pricings - pricings));
    /* A level turning rejected: the options reading it priced from scratch,
     * the others (levels back at the reference) from the cache, the list as
     * from scratch. */
    memcpy(uni, uni0, sizeof uni);
    uni[LEVELS].rejected = 1;
    const int64_t reuses = pa.reuses;
    const int na = play_adapt_options(&pa, &ci, &view, 0, 1, a, 1024);
    ref.have_ref = 0;
    const int nb = play_adapt_options(&ref, &ci, &view, 0, 1, b, 1024);
    CHECK(same_list(a, na, b, nb), "%s: a level rejected: differs from scratch", name);
    CHECK(pa.pricings > pricings && pa.reuses > reuses, "%s: a level rejected: "
          "%lld from scratch, %lld from the cache", name, (long long)(pa.pricings - pricings),
          (long long)(pa.reuses - reuses));
    play_adapt_close(&pa);
    play_adapt_close(&ref);
}

/* The standing frontier (front_stale, price_front) against the lists found
 * from scratch, pruned as the predictive controller takes them, over frames
 * whose workloads, profile and pixel scale move: (a) every option given out
 * is priced as from scratch (within the cache's tolerance, the uniform
 * levels exactly), cheapest first with rising quality; (b) a factor common
 * to every term of every level, to the profile and to the qualities keeps
 * the frontier, and it is then exactly the list from scratch; (c) moves
 * within front_tol keep it (priced alone), a move beyond finds it again, and
 * the list is then the list from scratch option for option; (d) front_tol 0
 * with price_tol 0 gives the lists from scratch bit for bit. */
static int find_option(const PlayAdapt *pa, int n, const WssAdaptOption *o)
{
    for (int i = 0; i < n; i++) {
        const WssAdaptOption *p = play_adapt_source(pa, i);
        if (p && p->level == o->level && p->eps_t == o->eps_t &&
            p->view_dependent == o->view_dependent && p->triangles == o->triangles)
            return i;
    }
    return -1;
}

static void check_front(PlayAdaptMode mode, const PlayObject *po, const WssCamera *cam,
                        const WssWorkload *uni0)
{
    const char *name = play_adapt_mode_name(mode);
    PlayAdapt pa, ref, zero;
    CHECK(play_adapt_open(&pa, mode, po) == 0 && play_adapt_open(&ref, mode, po) == 0 &&
              play_adapt_open(&zero, mode, po) == 0, "open");
    zero.front_tol = 0, zero.price_tol = 0;
    WssAdaptParams view;
    WssDeviceProfile prof;
    WssWorkload uni[LEVELS + 1];
    WssAdaptControlInput ci;
    rig(cam, uni0, &view, &prof, uni, &ci);
    static WssOption a[64], b[64], z[64], zr[64];
    const double px0 = play_pixels_per_unit(cam, 480, NULL, po->lv[0].bounds);
    uint32_t seed = 777;
    int held_common = 0, held_small = 0, found_big = 0;
    for (int j = 0; j <= LEVELS; j++)
        uni[j].Vc = 0.3 * uni[j].V;
    double px = px0;
    for (int f = 0; f < 24; f++) {
        /* from the last frame's: f % 3 == 0, one factor on everything (up and
         * down in turn); 1, each term of each level its own, within 0.4%;
         * 2, one level's pixels by 30% */
        const int kind = f % 3;
        const double g = (f / 3) % 2 ? 1 / 1.06 : 1.06;
        if (kind == 0 && f > 0) {
            /* every term times g: the meshes' V and F stay, so V + Vc,
             * (1 - pclipped) V and the set-up triangles are scaled through
             * Vc, pclipped and pculled */
            for (int j = 0; j <= LEVELS; j++) {
                WssWorkload *w = &uni[j];
                w->Vc = g * (w->V + w->Vc) - w->V;
                w->pclipped = 1 - g * (1 - w->pclipped);
                w->pculled = 1 - g * (1 - w->pculled);
                w->Fd *= g, w->S *= g, w->Sd *= g, w->P *= g;
            }
            prof.tmp.value *= g, prof.tvl.value *= g, prof.tl.value *= g;
            prof.trf[WSS_MODE_SMOOTH].value *= g, prof.trd[WSS_MODE_SMOOTH].value *= g;
            prof.trs[WSS_MODE_SMOOTH].value *= g, prof.trn[WSS_MODE_SMOOTH].value *= g;
            prof.trp[WSS_MODE_SMOOTH].value *= g;
            px *= g;
        } else if (f > 0) {
            for (int j = 0; j <= LEVELS; j++) {
                double h[6];
                for (int k = 0; k < 6; k++) {
                    seed = seed * 1103515245u + 12345u;
                    h[k] = 1 + 0.004 * ((double)(seed >> 16) / 32768.0 - 1);
                }
                uni[j].Vc *= h[0], uni[j].Fc *= h[1], uni[j].Fd *= h[2];
                uni[j].S *= h[3], uni[j].Sd *= h[4], uni[j].P *= h[5];
            }
            if (kind == 2)
                uni[f % (LEVELS + 1)].P *= 1.3;
        }
        pa.px_per_unit = ref.px_per_unit = zero.px_per_unit = px;
        const int64_t finds = pa.front_finds, hits = pa.front_hits;
        play_adapt_prefetch(&pa); /* a hint only: must change nothing */
        const int na = play_adapt_options(&pa, &ci, &view, PLAY_QUALITY_DETAIL, 1, a, 8);
        /* the frontier's contiguous copies (read when it stands) are the
         * entries of the list they were taken from */
        CHECK(pa.front_valid && pa.nfront == na, "%s: frame %d: frontier of %d for %d options",
              name, f, pa.nfront, na);
        for (int k = 0; k < pa.nfront; k++) {
            const WssAdaptOption *o = &pa.in[pa.front_src[k]], *c = &pa.front_in[k];
            const PlayAdaptPrice *q = &pa.price[pa.front_src[k]], *r = &pa.front_price[k];
            int eq = o->level == c->level && o->eps_t == c->eps_t &&
                     o->view_dependent == c->view_dependent && o->triangles == c->triangles &&
                     o->vertices == c->vertices && q->quality == r->quality &&
                     q->twin_F == r->twin_F && q->twin_V == r->twin_V && q->exact == r->exact &&
                     q->info.density == r->info.density && q->info.span_lo == r->info.span_lo &&
                     q->info.span_hi == r->info.span_hi && q->info.span_t == r->info.span_t &&
                     q->info.pixels == r->info.pixels && q->info.culled == r->info.culled;
            for (int m = 0; m < PLAY_ADAPT_TERMS; m++)
                eq = eq && q->T[m] == r->T[m];
            CHECK(eq, "%s: frame %d: frontier copy %d differs from its entry", name, f, k);
        }
        ref.have_ref = 0;
        const int nb = play_adapt_options(&ref, &ci, &view, PLAY_QUALITY_DETAIL, 1, b, 8);
        CHECK(na > 1 && nb > 1, "%s: frame %d: %d and %d options", name, f, na, nb);
        /* (a) */
        static WssOption all[2048];
        ref.have_ref = 0;
        const int nall = play_adapt_options(&ref, &ci, &view, PLAY_QUALITY_DETAIL, 0, all, 2048);
        for (int k = 0; k < na; k++) {
            if (k > 0)
                CHECK(a[k].cost_ms > a[k - 1].cost_ms && a[k].quality > a[k - 1].quality,
                      "%s: frame %d: not cheapest first with rising quality at %d", name, f, k);
            const WssAdaptOption *o = play_adapt_source(&pa, k);
            const int m = o ? find_option(&ref, nall, o) : -1;
            CHECK(m >= 0, "%s: frame %d: option %d not in the list from scratch", name, f, k);
            if (m < 0)
                continue;
            const double e = fabs(a[k].cost_ms - all[m].cost_ms) / all[m].cost_ms;
            const double eq = fabs(a[k].quality - all[m].quality) / (fabs(all[m].quality) + 1e-300);
            CHECK(e <= 1e-3 && eq <= 1e-9, "%s: frame %d: option %d priced %.3g (quality %.3g) "
                  "off", name, f, k, e, eq);
            if (o->eps_t == 1.0 && !o->view_dependent)
                CHECK(a[k].cost_ms == all[m].cost_ms, "%s: uniform level %d not exact", name,
                      o->level);
        }
        /* the options of the pruned list from scratch, in its order */
        ref.have_ref = 0;
        play_adapt_options(&ref, &ci, &view, PLAY_QUALITY_DETAIL, 1, b, 8);
        int same = na == nb;
        for (int k = 0; k < na && same; k++) {
            const WssAdaptOption *o = play_adapt_source(&pa, k), *p = play_adapt_source(&ref, k);
            same = o->level == p->level && o->eps_t == p->eps_t &&
                   o->view_dependent == p->view_dependent && o->triangles == p->triangles &&
                   fabs(a[k].cost_ms - b[k].cost_ms) <= 1e-3 * b[k].cost_ms;
        }
        const int held = pa.front_hits > hits, found = pa.front_finds > finds;
        CHECK(held + found == 1, "%s: frame %d: held %d found %d", name, f, held, found);
        if (kind == 1 && f > 3)
            CHECK(held, "%s: frame %d: moves within 0.4%% found the frontier again", name, f);
        if (f > 0 && kind == 0) {
            /* (b); a view-dependent option's set-up triangles mix its
             * twin's culling with the triangles it drops, so for those the
             * factor is not common and only the rule is asked */
            CHECK(held && (same || mode != PLAY_ADAPT_CURVATURE), "%s: frame %d: a common factor: "
                  "held %d, same %d", name, f, held, same);
            held_common += held;
        }
        if (kind == 1 && f > 3)
            held_small += held;
        if (kind == 2) {
            /* (c): a level's pixels against the others' by 30% */
            CHECK(found && same, "%s: frame %d: a 30%% move: found %d, same %d", name, f, found,
                  same);
            found_big += found;
        }
        /* (d) */
        const int nz = play_adapt_options(&zero, &ci, &view, PLAY_QUALITY_DETAIL, 1, z, 8);
        ref.have_ref = 0;
        const int nzr = play_adapt_options(&ref, &ci, &view, PLAY_QUALITY_DETAIL, 1, zr, 8);
        CHECK(same_list(z, nz, zr, nzr), "%s: frame %d: front_tol 0 differs from scratch", name,
              f);
    }
    CHECK(held_common > 0 && held_small > 0 && found_big > 0 && zero.front_hits == 0,
          "%s: held %d (common) %d (small), found %d, zero tolerance held %lld", name,
          held_common, held_small, found_big, (long long)zero.front_hits);
    play_adapt_close(&pa);
    play_adapt_close(&ref);
    play_adapt_close(&zero);
}

/* Auto mode's price of view dependence (price_overhead): a view-dependent
 * option costs, over its price without it, the listing and a rebuild of its
 * triangles at the rate the view moves, plus a kept frame's check; a view
 * that does not move charges the check alone (a rebuild measured once is not
 * charged to every frame). Static options cost the same either way. */
static void check_overhead_price(const PlayObject *po, const WssCamera *cam,
                                 const WssAdaptControlInput *ci)
{
    PlayAdapt pa, plain;
    CHECK(play_adapt_open(&pa, PLAY_ADAPT_AUTO, po) == 0 &&
              play_adapt_open(&plain, PLAY_ADAPT_AUTO, po) == 0, "open");
    WssAdaptParams view;
    play_adapt_view(cam, NULL, &view);
    pa.price_overhead = 1;
    pa.vd_build_ms = 1.0, pa.vd_build_tris = 1000;
    pa.vd_check_ms = 0.06, pa.vd_checks = 3;
    static WssOption a[2048], b[2048];
    for (int f = 0; f < 3; f++) {
        if (f == 2) /* as after frames that moved; the first frame's listing was timed */
            pa.move_rate = 0.5, pa.vd_list_ms = 0.1;
        const int na = play_adapt_options(&pa, ci, &view, 0, 0, a, 2048);
        const int nb = play_adapt_options(&plain, ci, &view, 0, 0, b, 2048);
        CHECK(na == nb && na > 0, "frame %d: %d and %d options", f, na, nb);
        /* the view did not move: the rate decays by 0.9 a frame */
        const double rate = f == 2 ? 0.45 : 0.0;
        int seen = 0;
        for (int k = 0; k < na && na == nb; k++) {
            const WssAdaptOption *o = play_adapt_source(&pa, k);
            const int m = find_option(&plain, nb, o);
            CHECK(m >= 0, "frame %d: option %d missing", f, k);
            if (m < 0)
                continue;
            const double add = o->view_dependent
                ? 0.1 * rate + 0.02 + 1e-3 * rate * (double)o->triangles : 0.0;
            CHECK(fabs(a[k].cost_ms - b[m].cost_ms - add) <= 1e-9 * (1 + b[m].cost_ms),
                  "frame %d: option %d (vd %d, %lld triangles): %.9g against %.9g + %.9g", f, k,
                  o->view_dependent, (long long)o->triangles, a[k].cost_ms, b[m].cost_ms, add);
            seen += o->view_dependent;
        }
        CHECK(seen > 0 && fabs(pa.move_rate - rate) < 1e-12, "frame %d: %d view-dependent, "
              "rate %g", f, seen, pa.move_rate);
    }
    play_adapt_close(&pa);
    play_adapt_close(&plain);
}

/* An object out of view (every level rejected): pruned, its list is the one
 * option the whole list puts first (unpruned: every price and quality 0),
 * given without pricing the others; back in view, the list is again the
 * one from scratch. */
static void check_out_of_view(PlayAdaptMode mode, const PlayObject *po, const WssCamera *cam,
                              const WssWorkload *uni0)
{
    const char *name = play_adapt_mode_name(mode);
    PlayAdapt pa, ref;
    CHECK(play_adapt_open(&pa, mode, po) == 0 && play_adapt_open(&ref, mode, po) == 0, "open");
    WssAdaptParams view;
    WssDeviceProfile prof;
    WssWorkload uni[LEVELS + 1];
    WssAdaptControlInput ci;
    rig(cam, uni0, &view, &prof, uni, &ci);
    static WssOption a[2048], b[2048];
    pa.px_per_unit = ref.px_per_unit = play_pixels_per_unit(cam, 480, NULL, po->lv[0].bounds);
    for (int f = 0; f < 4; f++) {
        for (int j = 0; j <= LEVELS; j++)
            uni[j].rejected = f == 1 || f == 2;
        const int64_t hits = pa.off_hits;
        const int na = play_adapt_options(&pa, &ci, &view, PLAY_QUALITY_DETAIL, 1, a, 8);
        if (f == 1 || f == 2) {
            const int nb = play_adapt_options(&ref, &ci, &view, PLAY_QUALITY_DETAIL, 0, b, 2048);
            int zero = nb > 0;
            for (int k = 0; k < nb; k++)
                zero &= b[k].cost_ms == 0 && b[k].quality == 0;
            const WssAdaptOption *o = play_adapt_source(&pa, 0), *p = play_adapt_source(&ref, 0);
            CHECK(na == 1 && zero && pa.off_hits == hits + 1 && o && p && o == &pa.in[pa.off_pick] &&
                      o->level == p->level && o->eps_t == p->eps_t &&
                      o->view_dependent == p->view_dependent && same_list(a, 1, b, 1),
                  "%s: frame %d: out of view: %d options", name, f, na);
        } else {
            ref.have_ref = 0;
            const int nb = play_adapt_options(&ref, &ci, &view, PLAY_QUALITY_DETAIL, 1, b, 8);
            CHECK(pa.off_hits == hits && na > 1 && na == nb, "%s: frame %d: in view: %d and %d",
                  name, f, na, nb);
            for (int k = 0; k < na && na == nb; k++)
                CHECK(fabs(a[k].cost_ms - b[k].cost_ms) <= 1e-3 * b[k].cost_ms &&
                          a[k].quality == b[k].quality,
                      "%s: frame %d: option %d", name, f, k);
        }
    }
    play_adapt_close(&pa);
    play_adapt_close(&ref);
}

/* Rebuilds spread over frames: the plan (longest waiting first, at least one
 * a frame, then only within the slack and the cap), whether an option needs
 * a rebuild, and what a waiting object draws instead. */
static void check_rebuilds(const PlayObject *po, const WssAdaptControlInput *ci)
{
    const int need[5] = {1, 0, 1, 1, 1}, wait[5] = {0, 0, 2, 0, 1};
    const double cost[5] = {0.1, 0.1, 0.1, 0.1, 0.1};
    int defer[5];
    CHECK(play_adapt_plan_rebuilds(5, need, cost, wait, 0.25, 4, defer) == 2 && defer[0] &&
              !defer[1] && !defer[2] && defer[3] && !defer[4],
          "plan: slack for two: %d %d %d %d %d", defer[0], defer[1], defer[2], defer[3], defer[4]);
    CHECK(play_adapt_plan_rebuilds(5, need, cost, wait, 0, 4, defer) == 1 && !defer[2] &&
              defer[0] && defer[3] && defer[4],
          "plan: no slack: not the longest waiting alone");
    CHECK(play_adapt_plan_rebuilds(5, need, cost, wait, 100, 2, defer) == 2 && !defer[2] &&
              !defer[4] && defer[0] && defer[3],
          "plan: the cap");
    CHECK(play_adapt_plan_rebuilds(5, need, cost, wait, 100, 100, defer) == 4 &&
              !defer[0] && !defer[1] && !defer[2] && !defer[3] && !defer[4],
          "plan: room for all");
    const double inf[5] = {INFINITY, INFINITY, INFINITY, INFINITY, INFINITY};
    CHECK(play_adapt_plan_rebuilds(5, need, inf, wait, 100, 100, defer) == 1 && !defer[2],
          "plan: an unknown cost makes one");
    const int none[5] = {0};
    CHECK(play_adapt_plan_rebuilds(5, none, cost, wait, 100, 100, defer) == 0 && !defer[0] &&
              !defer[2],
          "plan: nothing to make");
    /* every object asking every frame, no slack: each gets its turn within
     * five frames, as the caller keeps the waits */
    int w[5] = {0}, turns[5] = {0};
    const int all[5] = {1, 1, 1, 1, 1};
    for (int f = 0; f < 5; f++) {
        CHECK(play_adapt_plan_rebuilds(5, all, cost, w, 0, 4, defer) == 1, "plan: frame %d", f);
        for (int i = 0; i < 5; i++)
            defer[i] ? w[i]++ : (w[i] = 0, turns[i]++);
    }
    for (int i = 0; i < 5; i++)
        CHECK(turns[i] == 1, "plan: object %d had %d turns in five frames", i, turns[i]);

    PlayAdapt pa;
    CHECK(play_adapt_open(&pa, PLAY_ADAPT_CURVATURE, po) == 0, "open");
    WssOption opt[256];
    WssAdaptParams view = {0};
    const int n = play_adapt_options(&pa, ci, &view, PLAY_QUALITY_TRIANGLES, 0, opt, 256);
    CHECK(n > 2, "%d options", n);
    const WssAdaptOption *a = NULL, *b = NULL, *u = NULL;
    for (int k = 0; k < n; k++) {
        const WssAdaptOption *o = play_adapt_source(&pa, k);
        if (o->eps_t < 1 && o->level == LEVELS && o->triangles > po->lv[0].m.nf) {
            if (!a)
                a = o;
            else if (!b && o->triangles != a->triangles)
                b = o;
        }
        if (o->eps_t == 1 && o->level == 1)
            u = o;
    }
    CHECK(a && b && u, "no two adapted options at the top level and uniform level 1");
    if (!a || !b || !u) {
        play_adapt_close(&pa);
        return;
    }
    const WssAdaptOption oa = *a, ob = *b, ou = *u;
    CHECK(play_adapt_needs_rebuild(&pa, &oa) && !play_adapt_needs_rebuild(&pa, &ou),
          "before any build: adapted %d, uniform %d", play_adapt_needs_rebuild(&pa, &oa),
          play_adapt_needs_rebuild(&pa, &ou));
    const WssRenderMesh *m = NULL;
    int rebuilt = 0;
    CHECK(play_adapt_mesh(&pa, po, &oa, &view, 0, 0, &m, &rebuilt) == 0 && rebuilt, "build a");
    CHECK(!play_adapt_needs_rebuild(&pa, &oa) && play_adapt_needs_rebuild(&pa, &ob),
          "after a: a %d, b %d", play_adapt_needs_rebuild(&pa, &oa),
          play_adapt_needs_rebuild(&pa, &ob));
    CHECK(play_adapt_mesh(&pa, po, &ou, &view, 0, 0, &m, &rebuilt) == 0 && !rebuilt &&
              m == &po->lv[1].m, "uniform level 1 drawn from its own mesh");
    CHECK(!play_adapt_needs_rebuild(&pa, &oa), "a's mesh not kept while uniform is drawn");
    /* the substitute: the dearest of the built mesh and the uniform levels
     * within the chosen option's cost, else the cheapest */
    const double ucost[LEVELS + 1] = {1, 2, 4, 8};
    WssAdaptOption s;
    double sc = 0;
    CHECK(play_adapt_substitute(&pa, ucost, LEVELS, 3, 3.5, &s, &sc) == 1 && sc == 3 &&
              s.level == oa.level && s.eps_t == oa.eps_t,
          "substitute within 3.5: level %d eps %g cost %g", s.level, s.eps_t, sc);
    CHECK(play_adapt_mesh(&pa, po, &s, &view, 0, 0, &m, &rebuilt) == 0 && !rebuilt &&
              m->nf == oa.triangles, "the built mesh drawn again: rebuilt %d, %d triangles",
          rebuilt, m ? (int)m->nf : -1);
    CHECK(play_adapt_substitute(&pa, ucost, LEVELS, 3, 5, &s, &sc) == 0 && sc == 4 &&
              s.level == 2 && s.eps_t == 1 && s.triangles == po->lv[2].m.nf,
          "substitute within 5: level %d cost %g triangles %lld", s.level, sc,
          (long long)s.triangles);
    CHECK(play_adapt_substitute(&pa, ucost, LEVELS, 3, 0.5, &s, &sc) == 0 && sc == 1 &&
              s.level == 0, "substitute below every cost: level %d cost %g", s.level, sc);
    pa.have_built = 0;
    CHECK(play_adapt_substitute(&pa, ucost, LEVELS, 3, 3.5, &s, &sc) == 0 && sc == 2 &&
              s.level == 1, "no built mesh: level %d cost %g", s.level, sc);
    play_adapt_close(&pa);

    /* Rebuilds priced into their options: with a's mesh built, every other
     * adapted option costs rate x its triangles more, a and the uniform
     * levels nothing; the list stays cheapest first with rising quality, its
     * sources follow, and a charge large enough leaves only what needs no
     * rebuild. */
    CHECK(play_adapt_open(&pa, PLAY_ADAPT_CURVATURE, po) == 0, "open");
    const int np = play_adapt_options(&pa, ci, &view, PLAY_QUALITY_TRIANGLES, 1, opt, 256);
    CHECK(np > 2, "%d pruned options", np);
    const WssAdaptOption *first = NULL;
    for (int k = 0; k < np && !first; k++)
        if (play_adapt_source(&pa, k)->eps_t < 1)
            first = play_adapt_source(&pa, k);
    CHECK(first != NULL, "no adapted option in the pruned list");
    if (!first) {
        play_adapt_close(&pa);
        return;
    }
    const WssAdaptOption built = *first;
    CHECK(play_adapt_mesh(&pa, po, &built, &view, 0, 0, &m, &rebuilt) == 0, "build");
    WssOption before[256];
    WssAdaptOption srcs[256];
    memcpy(before, opt, (size_t)np * sizeof *opt);
    for (int k = 0; k < np; k++)
        srcs[k] = *play_adapt_source(&pa, k);
    const double rate = 1e-5;
    const int nc = play_adapt_charge_rebuilds(&pa, opt, np, rate, 1);
    CHECK(nc >= 1 && nc <= np, "charged: %d of %d", nc, np);
    int unch = 0;
    for (int k = 0; k < nc; k++) {
        const WssAdaptOption *o = play_adapt_source(&pa, k);
        CHECK(o && o->level == opt[k].level && o->eps_t == opt[k].eps_t, "charged %d: source", k);
        if (k > 0)
            CHECK(opt[k].cost_ms > opt[k - 1].cost_ms && opt[k].quality > opt[k - 1].quality,
                  "charged %d: not cheapest first with rising quality", k);
        int was = -1;
        for (int q = 0; q < np; q++)
            if (srcs[q].level == o->level && srcs[q].eps_t == o->eps_t)
                was = q;
        CHECK(was >= 0, "charged %d: not in the list before", k);
        if (was < 0)
            continue;
        const int needs = o->eps_t < 1 && !(o->level == built.level && o->eps_t == built.eps_t);
        const double want = before[was].cost_ms + (needs ? rate * (double)o->triangles : 0.0);
        CHECK(fabs(opt[k].cost_ms - want) <= 1e-12 * (1 + want), "charged %d: cost %.9g, want %.9g",
              k, opt[k].cost_ms, want);
        CHECK(fabs(play_adapt_rebuild_charge(&pa, o, rate) - (needs ? rate * (double)o->triangles : 0)) < 1e-15,
              "charged %d: the charge", k);
        unch += !needs;
    }
    CHECK(unch >= 2, "the built option and a uniform level are kept: %d", unch);
    const int nb = play_adapt_options(&pa, ci, &view, PLAY_QUALITY_TRIANGLES, 1, opt, 256);
    const int nh = play_adapt_charge_rebuilds(&pa, opt, nb, 1e3, 1);
    for (int k = 0; k < nh; k++)
        CHECK(play_adapt_rebuild_charge(&pa, play_adapt_source(&pa, k), 1e3) == 0,
              "a huge charge: option %d still needs a rebuild", k);
    CHECK(play_adapt_charge_rebuilds(&pa, opt, nh, 0, 1) == nh, "no rate: no change");
    play_adapt_close(&pa);
}

int main(void)
{
    WssMesh m = {0};
    CHECK(wss_shape_make(WSS_SHAPE_SPHERE, 160, &m) == 0, "shape");
    char err[256] = "";
    WssSemiRegular *sr = NULL;
    CHECK(wss_sr_create(m.tri, m.nf, m.nv, LEVELS, &sr, err, sizeof err) == 0, "sr: %s", err);
    if (!sr)
        return 1;
    WssLattice lat;
    wss_lattice_fit(&m, 16, &lat);
    int32_t *q = malloc(3 * (size_t)m.nv * sizeof *q);
    for (int32_t v = 0; v < m.nv; v++)
        wss_lattice_quantise(&lat, m.pos + 3 * v, q + 3 * v);
    wss_sr_set_base(sr, q);
    free(q);
    for (int j = 0; j < LEVELS; j++)
        CHECK(wss_loop_predict(sr, j) == 0, "predict");
    PlayObject po;
    make_object(sr, &lat, &po);

    double lo[3], hi[3];
    wss_mesh_bounds(&m, lo, hi);
    WssCamera cam;
    wss_camera_view(lo, hi, 30, 20, 1.5, 640, 480, &cam);

    /* The eye seen from the object: for the identity placement, the point the
     * view maps to the origin; for a placement, the same point brought back. */
    WssAdaptParams view;
    play_adapt_view(&cam, NULL, &view);
    double e[3];
    for (int r = 0; r < 3; r++)
        e[r] = cam.view[12 + r] + cam.view[r] * view.eye[0] + cam.view[4 + r] * view.eye[1] +
               cam.view[8 + r] * view.eye[2];
    CHECK(fabs(e[0]) + fabs(e[1]) + fabs(e[2]) < 1e-4, "eye maps to %g %g %g", e[0], e[1], e[2]);
    const float model[16] = {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 1, -3, 0.5f, 1};
    WssAdaptParams placed;
    play_adapt_view(&cam, model, &placed);
    for (int k = 0; k < 3; k++)
        CHECK(fabs((2 * placed.eye[k] + model[12 + k]) - view.eye[k]) < 1e-4,
              "placed eye %d: %g", k, placed.eye[k]);
    /* The object's centre is inside the six planes, the eye's mirror image
     * behind the camera is outside one. */
    const double c[3] = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
    int inside = 1, behind = 1;
    for (int k = 0; k < 6; k++) {
        const double *p = view.plane[k];
        inside &= p[0] * c[0] + p[1] * c[1] + p[2] * c[2] + p[3] >= 0;
        double b[3];
        for (int i = 0; i < 3; i++)
            b[i] = 2 * view.eye[i] - c[i];
        behind &= p[0] * b[0] + p[1] * b[1] + p[2] * b[2] + p[3] >= 0;
    }
    CHECK(view.nplanes == 6 && inside, "centre outside the frustum");
    CHECK(!behind, "a point behind the camera inside the frustum");

    /* Uniform workloads: growing S with the level, P nearly constant. */
    WssWorkload uni[LEVELS + 1];
    for (int j = 0; j <= LEVELS; j++) {
        memset(&uni[j], 0, sizeof uni[j]);
        uni[j].mode = WSS_MODE_SMOOTH;
        uni[j].V = sr->nv[j], uni[j].F = sr->nf[j];
        uni[j].pculled = 0.5, uni[j].pclipped = 0;
        uni[j].S = 1500.0 * (1 << j), uni[j].Sd = 1400.0 * (1 << j);
        uni[j].P = 40000 + 200 * j;
        uni[j].Fd = 0.5 * sr->nf[j] / (1 + j);
        uni[j].L = 1, uni[j].pshaded = 0.5, uni[j].light_fast = 1;
    }
    WssDeviceProfile prof;
    make_profile(&prof);
    WssAdaptControlInput ci;
    wss_adapt_control_default_input(&ci);
    ci.profile = &prof, ci.uniform = uni, ci.max_level = LEVELS;

    check_mode(PLAY_ADAPT_CURVATURE, &po, &cam, &ci);
    check_rebuilds(&po, &ci);
    for (int i = 0; i <= LEVELS; i++)
        uni[i].Vc = 0.05 * uni[i].V, uni[i].Fc = 0.04 * uni[i].F, uni[i].pclipped = 0.1;
    check_cache(PLAY_ADAPT_CURVATURE, &po, &cam, uni);
    check_cache(PLAY_ADAPT_SILHOUETTE, &po, &cam, uni);
    check_cache(PLAY_ADAPT_AUTO, &po, &cam, uni);
    check_front(PLAY_ADAPT_CURVATURE, &po, &cam, uni);
    check_front(PLAY_ADAPT_SILHOUETTE, &po, &cam, uni);
    check_overhead_price(&po, &cam, &ci);
    check_out_of_view(PLAY_ADAPT_CURVATURE, &po, &cam, uni);
    check_out_of_view(PLAY_ADAPT_SILHOUETTE, &po, &cam, uni);
    for (int i = 0; i <= LEVELS; i++)
        uni[i].Vc = 0, uni[i].Fc = 0, uni[i].pclipped = 0;
    const int64_t far_vd = check_mode(PLAY_ADAPT_SILHOUETTE, &po, &cam, &ci);
    check_mode(PLAY_ADAPT_AUTO, &po, &cam, &ci);
    /* Near the surface, looking along it: most patches lie outside the
     * frustum or face away, and view dependence draws far fewer triangles
     * at the top level than from afar. */
    WssCamera near;
    wss_camera_view(lo, hi, 30, 20, 0.45, 640, 480, &near);
    const int64_t near_vd = check_mode(PLAY_ADAPT_SILHOUETTE, &po, &near, &ci);
    CHECK(far_vd > 0 && far_vd < sr->nf[LEVELS], "far: %lld of %d triangles", (long long)far_vd,
          (int)sr->nf[LEVELS]);
    CHECK(near_vd > 0 && near_vd < far_vd, "near: %lld triangles, far %lld", (long long)near_vd,
          (long long)far_vd);

    PlayAdapt none;
    CHECK(play_adapt_open(&none, PLAY_ADAPT_UNIFORM, &po) == 0 && none.a == NULL, "uniform mode");
    play_adapt_prefetch(&none); /* no context: nothing to fetch, nothing read */
    play_adapt_close(&none);
    free_object(&po);
    wss_sr_free(sr);
    wss_mesh_free(&m);
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    return failures ? 1 : 0;
}
