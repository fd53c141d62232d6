/* wss-play: plays a scene (or one stream on an orbit) with the built-in
 * renderer, choosing every object's level before each frame so that the
 * frame fits a time budget (Tack et al. 2004, section 5.2.4), or with the
 * reactive and fixed baselines; headless, it logs the prediction beside the
 * measured time of every frame. */
#define _GNU_SOURCE
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#ifdef WSS_HAVE_SDL2
#include <SDL2/SDL.h>
#endif

#include "common.h"
#include "play_adapt.h"
#include "play_args.h"
#include "play_objects.h"
#include "testdata.h"
#include "wss_player.h"

static const char *const tool = PLAY_TOOL;

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* The thread's processor time: what the frame cost this thread, without the
 * time other processes sharing the core took from it. */
static double cpu_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int use_cpu_clock;

/* The clock frames are measured and controlled with (--clock). */
static double clock_ms(void) { return use_cpu_clock ? cpu_ms() : now_ms(); }

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double quantile(double *v, int n, double q)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    double pos = q * (n - 1);
    int i = (int)pos;
    if (i + 1 >= n)
        return v[n - 1];
    return v[i] + (pos - i) * (v[i + 1] - v[i]);
}

static int file_exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

/* A shipped scene: $WSS_SCENE_DIR, beside the build tree or the install, the
 * source tree this build came from, the configured install folder. */
static int find_scene(const char *name, char *out, size_t len)
{
    char exe[4096], dirs[6][4200];
    int nd = 0;
    const char *env = getenv("WSS_SCENE_DIR");
    if (env && *env)
        snprintf(dirs[nd++], sizeof dirs[0], "%s", env);
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
        exe[n] = '\0';
        char *slash = strrchr(exe, '/');
        if (slash) {
            *slash = '\0';
            snprintf(dirs[nd++], sizeof dirs[0], "%s/../scenes", exe);
            snprintf(dirs[nd++], sizeof dirs[0], "%s/../share/wss/scenes", exe);
        }
    }
#ifdef WSS_SCENE_SRC_DIR
    snprintf(dirs[nd++], sizeof dirs[0], "%s", WSS_SCENE_SRC_DIR);
#endif
#ifdef WSS_SCENE_INSTALL_DIR
    snprintf(dirs[nd++], sizeof dirs[0], "%s", WSS_SCENE_INSTALL_DIR);
#endif
    for (int i = 0; i < nd; i++) {
        int k = snprintf(out, len, "%s/%s.scene", dirs[i], name);
        if (k > 0 && (size_t)k < len && file_exists(out))
            return 0;
    }
    return -1;
}

/* ------------------------------------------------------------ the player */

typedef struct Player {
    const WssScene *sc;
    PlayObject *obj;
    WssDeviceProfile prof;
    WssEstimator *est;
    WssEstimatorKind kind;
    WssRenderSettings base;       /* the scene's settings */
    WssRenderSettings *objset;    /* per object (shading, material) */
    WssCamera cam;
    float (*model)[16];
    int *present;
    /* workloads of every option of every object for the frame (for the CSV) */
    WssWorkload *work;            /* nobj x (WSS_MAX_LEVELS + 1) */
    int per_level;                /* 1: one estimate per level (--per-level) */
    int quality_error;            /* PLAY_QUALITY_*: what the controller maximises (--quality) */
    WssAdaptErrors *uerr;         /* per object, --quality detail: the error each uniform
                                     level removes (its `uniform` and `area`) */
    /* --adapt: per object, the non-uniform path, its pricing input and the
     * frame's view in the object's coordinates; adapt_on 0 lists the uniform
     * levels only (the budget's reference frame) */
    PlayAdapt *ad;
    WssAdaptControlInput *aci;
    WssAdaptParams *view;
    int adapt_on;
    int view_needed;              /* 1: view-dependent options (silhouette, auto): the view
                                     made every frame */
    float *(*offset)[WSS_MAX_LEVELS + 1]; /* per object and level j >= 1: how far the level
                                     strays from each base triangle
                                     (wss_estimate_surface_offsets), the margin of the
                                     near-plane estimate; NULL: the estimator's default */
    int prune;                    /* 1: dominated options left out (predictive controller) */
    /* rebuilds priced into the frame that makes them (play_adapt_charge_rebuilds):
     * per object the measured rebuilds' time and triangles, summed, and the
     * same over every object (the rate of an object not yet rebuilt) */
    int charge;                   /* 1: on (predictive, --max-rebuilds > 0) */
    double rebuild_fixed;         /* --rebuild-ns as ms per triangle (0: measured) */
    double *rb_ms, *rb_tris, rb_all_ms, rb_all_tris;
    int opt_cap;                  /* options per object given to the predictive controller:
                                     128 shared by the objects, at least 8 each (its
                                     knapsack's time grows with the options it weighs) */
} Player;

/* Level j's workload from the top level's (section 5.1's extrapolation run
 * backwards): triangles and vertices are the mesh's own, spans and the
 * clipper's counts scale with the edge subdivision 2^j, pixels and the
 * clipped fraction stay, the set-up triangles scale with F. */
/* Of n triangles (or rows) sharing p pixel centres, the expected number that
 * hold at least one, with the centres falling as a Poisson process. */
static double holding(double n, double p)
{
    return n > 0 && p > 0 ? n * -expm1(-p / n) : 0.0;
}

static void derive_level(const WssWorkload *top, int L, int j, double nv, double nf,
                         WssWorkload *w)
{
    *w = *top;
    w->V = nv, w->F = nf;
    if (top->rejected || top->F <= 0)
        return;
    double k = ldexp(1.0, j - L);
    w->Vc = top->Vc * k, w->Fc = top->Fc * k;
    w->S = top->S * k;
    double setup = (1 - top->pculled) * (top->F + top->Fc) * (nf / top->F);
    double tris = w->F + w->Fc;
    double pc = tris > 0 ? 1 - setup / tris : 0;
    w->pculled = pc < 0 ? 0 : pc > 1 ? 1 : pc;
    /* Triangles and spans that hold a pixel (Fd, Sd): the estimator's Poisson
     * rule n (1 - exp(-P / n)) at this level's counts, corrected by the ratio
     * the top level's per-triangle estimate gives to the same rule on the
     * whole object (triangle sizes vary across an object); exact at j = L. */
    double top_setup = (1 - top->pculled) * (top->F + top->Fc);
    double hf = holding(top_setup, top->P), hs = holding(top->S, top->P);
    double fd = hf > 0 ? holding(setup, top->P) * (top->Fd / hf) : top->Fd;
    double sd = hs > 0 ? holding(w->S, top->P) * (top->Sd / hs) : top->Sd;
    w->Fd = fd < setup ? fd : setup;
    w->Sd = sd < w->S ? sd : w->S;
}

/* Object i's level j estimated before drawing (for the base estimator: the
 * base mesh with level j's own mesh beside it, which it reads only near the
 * near plane). */
static int estimate_level(Player *pl, int i, int j, WssWorkload *w)
{
    const PlayObject *po = &pl->obj[i];
    const PlayLevel *b = &po->lv[0], *d = &po->lv[j];
    WssEstimateObject eo = { 0 };
    if (pl->kind == WSS_EST_EXACT) {
        eo.nv = d->m.nv, eo.nf = d->m.nf, eo.pos = d->pos, eo.tri = d->tri;
    } else {
        eo.nv = b->m.nv, eo.nf = b->m.nf, eo.pos = b->pos, eo.tri = b->tri;
        eo.levels = j;
        eo.draw_nv = d->m.nv, eo.draw_nf = d->m.nf;
        eo.draw_pos = d->pos, eo.draw_tri = d->tri;
        eo.tri_offset = pl->offset[i][j];
    }
    eo.bounds = d->bounds;
    eo.model = pl->model[i];
    eo.mode = wss_model_mode(&pl->objset[i]);
    return wss_estimate(pl->est, pl->kind, &eo, &pl->cam, &pl->objset[i], w);
}

/* A hint to the processor: bring in object i's base mesh (positions and
 * triangles, the lines the base estimator reads; nothing where the compiler
 * has no prefetch). The frame's drawing has evicted them, and asked for while
 * the object before is estimated they arrive with its arithmetic instead of
 * one miss after another in the object's own transform. */
static void prefetch_base(const Player *pl, int i)
{
#if defined(__GNUC__) || defined(__clang__)
    if (i >= pl->sc->nobj || pl->kind == WSS_EST_EXACT)
        return;
    const PlayLevel *b = &pl->obj[i].lv[0];
    const char *p[2] = { (const char *)b->pos, (const char *)b->tri };
    const size_t n[2] = { (size_t)b->m.nv * 3 * sizeof *b->pos,
                          (size_t)b->m.nf * 3 * sizeof *b->tri };
    for (int k = 0; k < 2; k++) {
        if (!p[k] || !n[k])
            continue;
        for (size_t off = 0; off < n[k]; off += 64)
            __builtin_prefetch(p[k] + off);
        __builtin_prefetch(p[k] + n[k] - 1);
    }
#else
    (void)pl, (void)i;
#endif
}

/* Object i's measured rebuild time per triangle (ms), or every object's
 * while it has none; 0 before any rebuild was timed. */
static double rebuild_rate(const Player *pl, int i)
{
    if (pl->rebuild_fixed > 0)
        return pl->rebuild_fixed; /* --rebuild-ns: no measured time in the choice */
    if (pl->rb_tris && pl->rb_tris[i] > 0)
        return pl->rb_ms[i] / pl->rb_tris[i];
    return pl->rb_all_tris > 0 ? pl->rb_all_ms / pl->rb_all_tris : 0.0;
}

/* The controller's option list of object i: one option per level, estimated
 * before drawing (WssOptionsFn). The base-mesh and bounds estimators run once,
 * at the top level, and the other levels follow from it (derive_level), unless
 * --per-level asks for one estimate per level or the top level's estimate
 * met the near plane; the exact one draws each level's own mesh. */
static int object_options(void *user, int i, WssOption *opt, int max)
{
    Player *pl = user;
    const PlayObject *po = &pl->obj[i];
    int n = po->levels + 1 < max ? po->levels + 1 : max;
    int one_pass = pl->kind != WSS_EST_EXACT && !pl->per_level && n > 1;
    WssWorkload *work = &pl->work[i * (WSS_MAX_LEVELS + 1)];
    /* the lines the object's pricing reads, asked for now: the frame's
     * drawing evicted them, and the estimate below hides their misses */
    if (pl->adapt_on)
        play_adapt_prefetch(&pl->ad[i]);
    /* the next object drawn (the controller asks in order) */
    for (int k = i + 1; k < pl->sc->nobj; k++)
        if (pl->present[k]) {
            prefetch_base(pl, k);
            break;
        }
    int rc = estimate_level(pl, i, n - 1, &work[n - 1]);
    /* the top level counted on its own mesh near the near plane (the base
     * mesh is not the surface drawn there): so is every level, since
     * derive_level would keep the top level's pixels */
    if (one_pass && wss_estimator_near_triangles(pl->est) > 0)
        one_pass = 0;
    for (int j = 0; !rc && !one_pass && j < n - 1; j++)
        rc = estimate_level(pl, i, j, &work[j]);
    if (rc)
        return rc;
    if (one_pass)
        for (int j = 0; j < n - 1; j++)
            derive_level(&work[n - 1], n - 1, j, po->lv[j].m.nv, po->lv[j].m.nf, &work[j]);
    double scale = pl->prof.scale > 0 ? pl->prof.scale : 1.0;
    if (pl->adapt_on && n == po->levels + 1) {
        /* The non-uniform options priced on this frame's uniform workloads
         * (section 5.2.4: the estimator's counts of each level carry over to
         * the adapted meshes through their analytic V and F). */
        WssAdaptControlInput *ci = &pl->aci[i];
        wss_adapt_control_default_input(ci);
        ci->profile = &pl->prof, ci->uniform = work, ci->max_level = po->levels;
        ci->scale = scale;
        ci->twins = pl->ad[i].twins, ci->ntwins = pl->ad[i].nstat;
        pl->ad[i].px_per_unit = play_pixels_per_unit(&pl->cam, pl->sc->height, pl->model[i],
                                                     po->lv[0].bounds);
        int no = play_adapt_options(&pl->ad[i], ci, &pl->view[i], pl->quality_error,
                                    pl->prune, opt, pl->opt_cap < max ? pl->opt_cap : max);
        if (no > 0 && pl->charge)
            no = play_adapt_charge_rebuilds(&pl->ad[i], opt, no, rebuild_rate(pl, i), pl->prune);
        return no;
    }
    const double px = pl->quality_error == PLAY_QUALITY_DETAIL
        ? play_pixels_per_unit(&pl->cam, pl->sc->height, pl->model[i], po->lv[0].bounds) : 0.0;
    for (int j = 0; j < n; j++) {
        const WssWorkload *w = &work[j];
        opt[j].level = j;
        opt[j].eps_t = 1.0;
        opt[j].cost_ms = wss_model_object_ms(&pl->prof, w) * scale;
        /* quality: the triangles predicted to be set up on screen, the
         * screen-space edge length removed, or the geometric error removed
         * on screen (play_adapt.h) */
        double shown = (1.0 - w->pculled) * (w->F + w->Fc);
        opt[j].quality = w->rejected ? 0.0
                         : pl->quality_error == PLAY_QUALITY_DETAIL
                             ? play_detail_quality(w->P, px, pl->uerr[i].uniform[j],
                                                   pl->uerr[i].area)
                         : pl->quality_error == PLAY_QUALITY_EDGE ? w->P * (1.0 - ldexp(1.0, -j))
                                                                  : shown;
        opt[j].triangles = (double)po->lv[j].m.nf;
    }
    return n;
}

/* Equation 1's terms of one workload at profile p (scale applied): vertices
 * (transform and lighting), set-up triangles, spans, pixels; for the CSV's
 * residuals by term. Sums to wss_model_object_ms with the extra terms folded
 * into the triangle and span ones. */
static void model_terms(const WssDeviceProfile *p, const WssWorkload *w, double t[4])
{
    t[0] = t[1] = t[2] = t[3] = 0;
    if (w->rejected)
        return;
    WssWorkload v = *w;
    double sc = p->scale > 0 ? p->scale : 1.0, all = wss_model_object_ms(p, w) * sc;
    v.F = v.Fc = v.Fd = v.S = v.Sd = v.P = 0;
    t[0] = wss_model_object_ms(p, &v) * sc;
    int m = (unsigned)w->mode < WSS_MODE_COUNT && p->have_mode[w->mode] ? (int)w->mode
                                                                       : WSS_MODE_SMOOTH;
    t[2] = (w->S * p->trs[m].value + w->Sd * p->trn[m].value) * sc;
    t[3] = w->P * p->trp[m].value * sc;
    t[1] = all - t[0] - t[2] - t[3];
}

/* The CSV's residual columns: the frame priced with the same constants from
 * the counters the renderer reported (what a perfect estimator would have
 * predicted: the rest of the error is the model's), and per term the
 * estimated and the counted cost summed over the objects drawn; priced[i] is
 * the workload object i was chosen with (its level's or its adapted option's). */
static void csv_residuals(char *buf, size_t len, const Player *pl, const int *choice,
                          const WssRenderCounters *per, const WssWorkload *priced)
{
    double est[4] = { 0 }, cnt[4] = { 0 }, t[4];
    double exact = pl->prof.tfixed.value * (pl->prof.scale > 0 ? pl->prof.scale : 1.0);
    for (int i = 0; i < pl->sc->nobj; i++) {
        if (choice[i] < 0)
            continue;
        WssWorkload w;
        wss_workload_from_counters(&per[i], &pl->objset[i], &w);
        model_terms(&pl->prof, &w, t);
        for (int k = 0; k < 4; k++)
            cnt[k] += t[k], exact += t[k];
        model_terms(&pl->prof, &priced[i], t);
        for (int k = 0; k < 4; k++)
            est[k] += t[k];
    }
    snprintf(buf, len, ",%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f", exact, est[0], cnt[0],
             est[1], cnt[1], est[2], cnt[2], est[3], cnt[3]);
}

static void frame_setup(Player *pl, int f)
{
    const WssScene *sc = pl->sc;
    wss_scene_camera(sc, f, &pl->cam);
    for (int i = 0; i < sc->nobj; i++) {
        pl->present[i] = wss_scene_object_present(&sc->obj[i], f);
        wss_scene_object_model(&sc->obj[i], f, pl->model[i]);
        if (pl->view && pl->view_needed)
            play_adapt_view(&pl->cam, pl->model[i], &pl->view[i]);
    }
    /* the first object's base mesh (object_options asks for the others') */
    for (int i = 0; i < sc->nobj; i++)
        if (pl->present[i]) {
            prefetch_base(pl, i);
            break;
        }
}

/* Draws the frame with the chosen meshes; returns its wall time and, in
 * *cpu, its processor time. */
static double draw_frame(Player *pl, WssRender *r, const int *choice,
                         const WssRenderMesh *const *mesh, WssRenderCounters *per,
                         WssRenderCounters *total, int *rc_out, double *cpu)
{
    const WssScene *sc = pl->sc;
    const WssTexture *bound = NULL;
    double c0 = cpu_ms(), t0 = now_ms();
    wss_render_begin_frame(r);
    for (int i = 0; i < sc->nobj; i++) {
        memset(&per[i], 0, sizeof per[i]);
        if (choice[i] < 0 || mesh[i]->nf == 0)
            continue; /* absent, or every patch dropped by view dependence */
        const PlayObject *po = &pl->obj[i];
        int rc = wss_render_configure(r, &pl->objset[i]);
        if (!rc && sc->obj[i].textured && bound != &po->tex) {
            rc = wss_render_set_texture(r, &po->tex);
            bound = &po->tex;
        }
        if (!rc)
            rc = wss_render_draw(r, mesh[i], pl->model[i], &pl->cam, &per[i]);
        if (rc)
            *rc_out = rc;
    }
    wss_render_end_frame(r, total);
    double t = now_ms() - t0;
    *cpu = cpu_ms() - c0;
    return t;
}

/* Warm-up before the first logged frame: as a real player draws a first
 * frame before it starts timing, frame 0's view is drawn WARMUP_FRAMES times,
 * object i at level min(k, its finest) in warm-up k (so that the online model
 * sees the triangle, span and pixel terms move apart, not one workload), each
 * timed like a logged frame (the median of `repeat` draws) and fed to the
 * online model. The calibrated constants then meet the scene's own meshes and
 * the caches' state before the controller's first choice, which is what made
 * the first frame the worst predicted (RESULTS.md: house's frame 0). Nothing
 * of it reaches the controller, the CSV or the summary. */
#define WARMUP_FRAMES 5

static int warm_up(Player *pl, WssRender *r, WssModelOnline *online, int repeat, int cpu_clock,
                   WssRenderCounters *per, WssWorkload *drawn, int *choice,
                   const WssRenderMesh **mesh, double *times)
{
    const WssScene *sc = pl->sc;
    frame_setup(pl, 0);
    for (int k = 0; k < WARMUP_FRAMES; k++) {
        for (int i = 0; i < sc->nobj; i++) {
            choice[i] = !pl->present[i] ? -1 : k < pl->obj[i].levels ? k : pl->obj[i].levels;
            mesh[i] = choice[i] < 0 ? NULL : &pl->obj[i].lv[choice[i]].m; /* uniform levels */
        }
        WssRenderCounters tot;
        int drc = 0;
        for (int j = 0; j < repeat; j++) {
            double cpu, wall = draw_frame(pl, r, choice, mesh, per, &tot, &drc, &cpu);
            times[j] = cpu_clock ? cpu : wall;
        }
        if (drc)
            return drc;
        int nd = 0;
        for (int i = 0; i < sc->nobj; i++)
            if (choice[i] >= 0)
                wss_workload_from_counters(&per[i], &pl->objset[i], &drawn[nd++]);
        wss_model_online_update(online, drawn, nd, quantile(times, repeat, 0.5));
        wss_model_online_profile(online, &pl->prof);
    }
    return 0;
}

static void pin_one_core(void)
{
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) != 0)
        return;
    int last = -1;
    for (int c = 0; c < CPU_SETSIZE; c++)
        if (CPU_ISSET(c, &set))
            last = c;
    if (last < 0)
        return;
    CPU_ZERO(&set);
    CPU_SET(last, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0)
        fprintf(stderr, "%s: note: cannot pin to core %d\n", tool, last);
}

/* A scene for one input: the object at the origin, the camera orbiting it
 * once in 240 frames at the design notes' default elevation and distance. */
static void orbit_scene(const char *in, WssScene *sc)
{
    memset(sc, 0, sizeof *sc);
    snprintf(sc->name, sizeof sc->name, "orbit");
    sc->width = 640, sc->height = 480, sc->shading = WSS_SHADE_SMOOTH, sc->fov_deg = 45;
    sc->frames = 240;
    sc->nobj = 1;
    WssSceneObject *o = &sc->obj[0];
    snprintf(o->name, sizeof o->name, "object");
    snprintf(o->source, sizeof o->source, "%s", in);
    o->levels = 3;
    o->scale = 1, o->fit_scale = 1;
    o->rotate_axis[1] = o->spin_axis[1] = 1;
    o->color[0] = o->color[1] = o->color[2] = 0.8f;
    o->checker_size = 128, o->checker_cell = 16;
}

static void orbit_camera(WssScene *sc, const PlayObject *po)
{
    const float *b = po->lv[0].bounds;
    double c[3], d = 0;
    for (int k = 0; k < 3; k++) {
        c[k] = 0.5 * (b[k] + b[k + 3]);
        d += (b[k + 3] - b[k]) * (b[k + 3] - b[k]);
    }
    d = sqrt(d);
    sc->ncam = 9;
    for (int i = 0; i < 9; i++) {
        double az = i * 45 * 3.14159265358979 / 180, el = 20 * 3.14159265358979 / 180;
        WssSceneKey *k = &sc->cam[i];
        k->frame = i * 30;
        k->v[0] = c[0] + 1.5 * d * cos(el) * sin(az);
        k->v[1] = c[1] + 1.5 * d * sin(el);
        k->v[2] = c[2] + 1.5 * d * cos(el) * cos(az);
        memcpy(k->v + 3, c, sizeof c);
    }
    sc->znear = 0.01 * d, sc->zfar = 2.5 * d;
}

/* The scene named by IN: a file, a shipped scene, or one object on an orbit. */
static void load_scene(const char *in, WssScene *sc, int *orbit)
{
    char mesh_dir[4096], path[4300], err[1024];
    int have_meshes = wss_testdata_dir(mesh_dir, sizeof mesh_dir) == 0;
    size_t n = strlen(in);
    *orbit = 0;
    const char *file = NULL;
    if (n > 6 && !strcmp(in + n - 6, ".scene"))
        file = in;
    else if (!strchr(in, '/') && !strchr(in, '.') && strncmp(in, "shape:", 6) &&
             find_scene(in, path, sizeof path) == 0)
        file = path;
    if (file) {
        if (wss_scene_read(file, have_meshes ? mesh_dir : NULL, sc, err, sizeof err))
            wss_tool_fail(tool, "%s", err);
        return;
    }
    if (!strncmp(in, "shape:", 6) || file_exists(in)) {
        orbit_scene(in, sc);
        *orbit = 1;
        return;
    }
    wss_tool_fail(tool, "%s: no such file, and not a shipped scene (figure7, house, "
                        "clip-sweep)", in);
}

static void render_settings(const WssScene *sc, WssRenderProfile profile, WssRenderSettings *s)
{
    wss_render_default_settings(s);
    s->width = sc->width, s->height = sc->height, s->profile = profile;
    s->shading = sc->shading;
    if (sc->nlights > 0) {
        for (int i = 0; i < WSS_RENDER_MAX_LIGHTS; i++)
            s->lights[i].enabled = 0;
        for (int i = 0; i < sc->nlights; i++) {
            WssLight l = s->lights[i];
            l.enabled = 1;
            l.type = sc->lights[i].type;
            memcpy(l.position, sc->lights[i].position, sizeof l.position);
            memcpy(l.diffuse, sc->lights[i].diffuse, sizeof l.diffuse);
            memcpy(l.specular, sc->lights[i].specular, sizeof l.specular);
            s->lights[i] = l;
        }
    }
}

/* The budget of --budget-fraction F: F x the cost of the path's costliest
 * frame with every object at its top level. That cost is what the frame
 * takes to draw, so it is measured: the frames of the highest predicted cost
 * at the top levels (BUDGET_FRAMES of them, the calibrated constants times
 * the drift check's scale ranking them) are drawn at the top levels, `repeat`
 * times each after one untimed draw, with the run's clock, and the largest
 * median is the cost. The prediction alone is not the cost: the drift check
 * divides out the calibration's own ratio on its reference frames, so the
 * calibrated constants' error on the scene's meshes is left in it (house on
 * desktop: predicted 0.6-0.75 of the measured top level), and a budget taken
 * from it was smaller than the budget's definition, by as much as that error
 * moves between calibrations. With measure 0 (--budget-predicted) the
 * prediction is taken, as before. */
#define BUDGET_FRAMES 8

typedef struct BudgetRef {
    double predicted_ms, measured_ms; /* of the costliest frame */
    int frame;                        /* which frame, -1 none */
} BudgetRef;

static double budget_from_path(Player *pl, WssRender *r, int frames, double fraction,
                               int measure, int repeat, int cpu_clock, WssRenderCounters *per,
                               int *choice, const WssRenderMesh **mesh, double *times,
                               BudgetRef *ref)
{
    const WssScene *sc = pl->sc;
    WssOption opt[WSS_MAX_LEVELS + 1];
    int top[BUDGET_FRAMES];
    double tpred[BUDGET_FRAMES];
    int ntop = 0;
    const int adapt_on = pl->adapt_on;
    pl->adapt_on = 0; /* the uniform top levels */
    for (int f = 0; f < frames; f++) {
        frame_setup(pl, f);
        double t = pl->prof.tfixed.value * (pl->prof.scale > 0 ? pl->prof.scale : 1);
        for (int i = 0; i < sc->nobj; i++)
            if (pl->present[i]) {
                int n = object_options(pl, i, opt, WSS_MAX_LEVELS + 1);
                if (n > 0)
                    t += opt[n - 1].cost_ms;
            }
        /* kept sorted, costliest first */
        int k = ntop < BUDGET_FRAMES ? ntop++ : BUDGET_FRAMES;
        if (k == BUDGET_FRAMES && !(t > tpred[BUDGET_FRAMES - 1]))
            continue;
        if (k == BUDGET_FRAMES)
            k--;
        for (; k > 0 && tpred[k - 1] < t; k--)
            tpred[k] = tpred[k - 1], top[k] = top[k - 1];
        tpred[k] = t, top[k] = f;
    }
    pl->adapt_on = adapt_on;
    *ref = (BudgetRef){ ntop ? tpred[0] : 0, 0, ntop ? top[0] : -1 };
    if (!measure || ntop == 0)
        return fraction * ref->predicted_ms;
    double worst = 0;
    for (int k = 0; k < ntop; k++) {
        frame_setup(pl, top[k]);
        for (int i = 0; i < sc->nobj; i++) {
            choice[i] = pl->present[i] ? pl->obj[i].levels : -1;
            mesh[i] = choice[i] < 0 ? NULL : &pl->obj[i].lv[choice[i]].m;
        }
        WssRenderCounters tot;
        int drc = 0;
        double cpu;
        draw_frame(pl, r, choice, mesh, per, &tot, &drc, &cpu); /* caches warm */
        for (int j = 0; j < repeat; j++) {
            double wall = draw_frame(pl, r, choice, mesh, per, &tot, &drc, &cpu);
            times[j] = cpu_clock ? cpu : wall;
        }
        if (drc)
            wss_tool_fail(tool, "%s: frame %d at the top levels: drawing failed: %s", sc->name,
                          top[k], wss_render_strerror(drc));
        double m = quantile(times, repeat, 0.5);
        if (m > worst)
            worst = m, *ref = (BudgetRef){ tpred[k], m, top[k] };
    }
    return fraction * worst;
}

static void join_int(FILE *f, const int *v, int n)
{
    for (int i = 0; i < n; i++)
        fprintf(f, "%s%d", i ? "|" : "", v[i]);
}

int main(int argc, char **argv)
{
    Options op;
    play_parse_args(argc, argv, &op);
    static WssScene sc;
    int orbit = 0;
    load_scene(op.in, &sc, &orbit);
    char err[1200] = "";
    int rc = 0;

    Player pl = { 0 };
    pl.sc = &sc;
    pl.kind = op.est;
    pl.per_level = op.per_level;
    pl.quality_error = op.quality_error; /* PLAY_QUALITY_*, its default set by play_parse_args */
    int nobj = sc.nobj;
    pl.obj = calloc((size_t)nobj, sizeof *pl.obj);
    pl.objset = calloc((size_t)nobj, sizeof *pl.objset);
    pl.model = calloc((size_t)nobj, sizeof *pl.model);
    pl.present = calloc((size_t)nobj, sizeof *pl.present);
    pl.work = calloc((size_t)nobj * (WSS_MAX_LEVELS + 1), sizeof *pl.work);
    int *choice = calloc((size_t)nobj, sizeof *choice);
    int *lvl = calloc((size_t)nobj, sizeof *lvl);
    WssRenderCounters *per = calloc((size_t)nobj, sizeof *per);
    if (!pl.obj || !pl.objset || !pl.model || !pl.present || !pl.work || !choice || !lvl || !per)
        wss_tool_fail(tool, "out of memory");
    for (int i = 0; i < nobj; i++)
        if (play_object_load(&sc.obj[i], op.profile,
                             op.adapt != PLAY_ADAPT_UNIFORM ||
                                 pl.quality_error == PLAY_QUALITY_DETAIL,
                             stderr, &pl.obj[i], err, sizeof err))
            wss_tool_fail(tool, "%s: %s", sc.name, err);
    pl.offset = calloc((size_t)nobj, sizeof *pl.offset);
    if (!pl.offset)
        wss_tool_fail(tool, "out of memory");
    for (int i = 0; i < nobj; i++) {
        const PlayObject *po = &pl.obj[i];
        for (int j = 1; j <= po->levels; j++) {
            WssEstimateObject eo = { .nv = po->lv[0].m.nv, .nf = po->lv[0].m.nf,
                                     .pos = po->lv[0].pos, .tri = po->lv[0].tri, .levels = j,
                                     .draw_nv = po->lv[j].m.nv, .draw_nf = po->lv[j].m.nf,
                                     .draw_pos = po->lv[j].pos, .draw_tri = po->lv[j].tri };
            float *off = malloc((size_t)po->lv[0].m.nf * 2 * sizeof *off);
            if (off && wss_estimate_surface_offsets(&eo, off) != 0)
                free(off), off = NULL; /* not the semi-regular layout: the default */
            pl.offset[i][j] = off;
        }
    }
    if (pl.quality_error == PLAY_QUALITY_DETAIL) {
        pl.uerr = calloc((size_t)nobj, sizeof *pl.uerr);
        if (!pl.uerr)
            wss_tool_fail(tool, "out of memory");
        for (int i = 0; i < nobj; i++)
            if ((rc = wss_adapt_errors_build(pl.obj[i].sr, &pl.obj[i].lat, pl.obj[i].levels,
                                             &pl.uerr[i])) != 0)
                wss_tool_fail(tool, "%s: object %s: cannot measure its details: %s", sc.name,
                              sc.obj[i].name, wss_strerror(rc));
    }
    const WssRenderMesh **mesh = calloc((size_t)nobj, sizeof *mesh);
    WssWorkload *priced = calloc((size_t)nobj, sizeof *priced);
    if (!mesh || !priced)
        wss_tool_fail(tool, "out of memory");
    if (op.adapt != PLAY_ADAPT_UNIFORM) {
        pl.ad = calloc((size_t)nobj, sizeof *pl.ad);
        pl.aci = calloc((size_t)nobj, sizeof *pl.aci);
        pl.view = calloc((size_t)nobj, sizeof *pl.view);
        if (!pl.ad || !pl.aci || !pl.view)
            wss_tool_fail(tool, "out of memory");
        for (int i = 0; i < nobj; i++)
            if ((rc = play_adapt_open(&pl.ad[i], (PlayAdaptMode)op.adapt, &pl.obj[i])) != 0)
                wss_tool_fail(tool, "%s: object %s: cannot set up --adapt %s: %s", sc.name,
                              sc.obj[i].name, play_adapt_mode_name((PlayAdaptMode)op.adapt),
                              wss_strerror(rc));
        pl.adapt_on = 1;
        pl.view_needed = op.adapt == PLAY_ADAPT_SILHOUETTE || op.adapt == PLAY_ADAPT_AUTO;
        for (int i = 0; i < nobj; i++)
            pl.ad[i].price_overhead = op.adapt == PLAY_ADAPT_AUTO;
        pl.prune = op.kind == WSS_CONTROL_PREDICTIVE;
        pl.charge = pl.prune && op.max_rebuilds > 0;
        pl.rebuild_fixed = op.rebuild_ns > 0 ? op.rebuild_ns * 1e-6 : 0;
        pl.rb_ms = calloc((size_t)nobj, sizeof *pl.rb_ms);
        pl.rb_tris = calloc((size_t)nobj, sizeof *pl.rb_tris);
        if (!pl.rb_ms || !pl.rb_tris)
            wss_tool_fail(tool, "out of memory");
        pl.opt_cap = pl.prune ? (128 / nobj > 8 ? 128 / nobj : 8) : INT32_MAX;
    }
    for (int i = 0; i < nobj; i++) {
        const float *b = pl.obj[i].lv[0].bounds;
        double lo[3] = { b[0], b[1], b[2] }, hi[3] = { b[3], b[4], b[5] };
        wss_scene_object_fit(&sc.obj[i], lo, hi);
    }
    if (orbit)
        orbit_camera(&sc, &pl.obj[0]);

    render_settings(&sc, op.profile, &pl.base);
    for (int i = 0; i < nobj; i++) {
        pl.objset[i] = pl.base;
        if (sc.obj[i].textured)
            pl.objset[i].shading = WSS_SHADE_TEXTURE;
        else if (pl.objset[i].shading == WSS_SHADE_TEXTURE)
            pl.objset[i].shading = WSS_SHADE_SMOOTH; /* nothing to sample */
        memcpy(pl.objset[i].material.diffuse, sc.obj[i].color, sizeof sc.obj[i].color);
    }

    if (op.pin)
        pin_one_core();
    if (wss_profile_obtain(op.device, op.profile, sc.width, sc.height, stderr, &pl.prof, err,
                           sizeof err))
        wss_tool_fail(tool, "%s", err[0] ? err : "cannot obtain a device profile");
    use_cpu_clock = op.cpu_clock;
    if (op.scale > 0)
        pl.prof.scale = op.scale; /* --scale: held, not measured */
    if (op.drift) {
        /* three short checks, the median: one preempted check on a shared
         * machine does not set the scale for the whole run */
        double ratio[3];
        int ok = 1;
        for (int k = 0; k < 3 && ok; k++)
            /* the library's reference sequence on the run's clock: the
             * profile's reference ratio was measured on the same frames */
            ok = wss_profile_drift_check_clock(&pl.prof, 100, !op.cpu_clock, &ratio[k]) == 0;
        if (ok) {
            pl.prof.scale = quantile(ratio, 3, 0.5);
            fprintf(stderr, "%s: drift check (%s clock): predictions scaled by %.3f (checks "
                            "%.3f %.3f %.3f, the calibration's own ratio %.3f divided out)\n",
                    tool, op.cpu_clock ? "cpu" : "wall", pl.prof.scale, ratio[0], ratio[1],
                    ratio[2], pl.prof.reference);
        } else {
            pl.prof.scale = 1;
            fprintf(stderr, "%s: note: the drift check failed; the profile is used as is\n", tool);
        }
    }
    if (wss_estimator_open(&pl.est))
        wss_tool_fail(tool, "out of memory");
    /* only the counts the profile prices (the default: Equation 1's own) */
    wss_estimator_set_terms(pl.est, wss_profile_terms(&pl.prof));

    int frames = op.frames > 0 ? (int)op.frames : sc.frames;
    WssControlSettings cs;
    wss_control_default_settings(&cs);
    cs.kind = op.kind;
    cs.margin_fixed = op.margin; /* --margin; 0: learned from the frames */
    WssRender *r = NULL;
    rc = wss_render_open(&r, &pl.base);
    if (rc)
        wss_tool_fail(tool, "cannot create the renderer: %s", wss_render_strerror(rc));
    double *times = malloc((size_t)op.repeat * sizeof *times);
    if (!times)
        wss_tool_fail(tool, "out of memory");
    cs.budget_ms = op.budget;
    if (op.budget_fraction > 0) {
        BudgetRef br;
        cs.budget_ms = budget_from_path(&pl, r, frames, op.budget_fraction, !op.budget_predicted,
                                        (int)op.repeat, op.cpu_clock, per, choice, mesh, times,
                                        &br);
        if (op.budget_predicted)
            fprintf(stderr, "%s: budget %.3f ms = %g x the predicted top-level cost of frame %d "
                            "(%.3f ms)\n",
                    tool, cs.budget_ms, op.budget_fraction, br.frame, br.predicted_ms);
        else
            fprintf(stderr, "%s: budget %.3f ms = %g x the measured top-level cost of frame %d "
                            "(%.3f ms, %s clock; predicted %.3f ms)\n",
                    tool, cs.budget_ms, op.budget_fraction, br.frame, br.measured_ms,
                    op.cpu_clock ? "cpu" : "wall", br.predicted_ms);
    }
    cs.fixed_level = (int)op.level;
    if (op.nlevels > 1) {
        if (op.nlevels != nobj)
            wss_tool_usage_error(tool, "--level lists %d levels for %d objects", op.nlevels, nobj);
        cs.fixed_levels = op.levels;
    }
    cs.max_options = pl.adapt_on ? 2 * (WSS_MAX_LEVELS + 1) * (WSS_ADAPT_EPS_STEPS + 1)
                                 : WSS_MAX_LEVELS + 1;
    /* Online refinement: each drawn frame's exact counters and measured time
     * refine Equation 1's constants (recursive least squares, control/
     * model_online.c); the next frame is predicted with them before it is
     * drawn, so the controller stays predictive while the constants follow
     * what this scene's triangles really cost on this device now. */
    WssModelOnline *online = NULL;
    WssWorkload *drawn = calloc((size_t)nobj, sizeof *drawn);
    if (!drawn)
        wss_tool_fail(tool, "out of memory");
    if (op.online) {
        online = malloc(sizeof *online);
        if (!online)
            wss_tool_fail(tool, "out of memory");
        wss_model_online_init(online, &pl.prof);
    }
    WssController *ctl = NULL;
    if (wss_controller_open(&ctl, &cs, nobj))
        wss_tool_fail(tool, "cannot set up the controller (budget %g ms)", cs.budget_ms);

#ifdef WSS_HAVE_SDL2
    SDL_Window *win = NULL;
    SDL_Renderer *sdl = NULL;
    SDL_Texture *screen = NULL;
    if (!op.headless) {
        if (SDL_Init(SDL_INIT_VIDEO) != 0)
            wss_tool_fail(tool, "cannot open a window (%s); use --headless", SDL_GetError());
        win = SDL_CreateWindow("wss-play", SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED,
                               sc.width, sc.height, 0);
        sdl = win ? SDL_CreateRenderer(win, -1, 0) : NULL;
        screen = sdl ? SDL_CreateTexture(sdl, SDL_PIXELFORMAT_RGBA32,
                                         SDL_TEXTUREACCESS_STREAMING, sc.width, sc.height)
                     : NULL;
        if (!screen)
            wss_tool_fail(tool, "cannot open a window (%s); use --headless", SDL_GetError());
    }
#else
    if (!op.headless)
        wss_tool_fail(tool, "this build has no SDL2 window; use --headless");
#endif

    FILE *csv = NULL;
    if (op.csv) {
        csv = strcmp(op.csv, "-") ? fopen(op.csv, "w") : stdout;
        if (!csv)
            wss_tool_fail(tool, "%s: cannot write", op.csv);
        fprintf(csv, "frame,predicted_ms,measured_ms,overhead_ms,total_ms,budget_ms,noise,"
                     "level,eps_t,triangles,V,F,S,P,pclipped,pculled,est_S,est_P,objects,"
                     "controller,estimator,kept,wall_ms,cpu_ms,clock,model,exact_ms,est_vertex_ms,"
                     "cnt_vertex_ms,est_tri_ms,cnt_tri_ms,est_span_ms,cnt_span_ms,est_pixel_ms,"
                     "cnt_pixel_ms,adapt,criterion,sent,rebuilt\n");
    }
    FILE *sum = csv == stdout ? stderr : stdout;
    if (op.png_dir)
        mkdir(op.png_dir, 0755);

    double *walls = malloc((size_t)op.repeat * sizeof *walls);
    double *cpus = malloc((size_t)op.repeat * sizeof *cpus);
    double *errs = malloc((size_t)frames * sizeof *errs);
    double *noises = malloc((size_t)frames * sizeof *noises);
    if (!walls || !cpus || !errs || !noises)
        wss_tool_fail(tool, "out of memory");
    double overhead_hist[8] = { 0 }, sum_over = 0, sum_total = 0, sum_tris = 0, sum_meas = 0;
    int ad_frames = 0, ad_within = 0; /* frames drawing an adapted mesh */
    double ad_err = 0;
    const WssAdaptOption **src = calloc((size_t)nobj, sizeof *src);
    int *rebuilt = calloc((size_t)nobj, sizeof *rebuilt);
    /* rebuilds spread over frames (play_adapt_plan_rebuilds): per object
     * whether its choice needs one, its expected time, the frames it has
     * waited, whether it waits this frame, and what it draws meanwhile */
    int *need = calloc((size_t)nobj, sizeof *need), *wait = calloc((size_t)nobj, sizeof *wait);
    int *defer = calloc((size_t)nobj, sizeof *defer);
    double *rcost = calloc((size_t)nobj, sizeof *rcost), *rchg = calloc((size_t)nobj, sizeof *rchg);
    WssAdaptOption *subst = calloc((size_t)nobj, sizeof *subst);
    long long deferred = 0, rebuilds_made = 0;
    if (!src || !rebuilt || !need || !wait || !defer || !rcost || !rchg || !subst)
        wss_tool_fail(tool, "out of memory");
    int within = 0, done = 0, quit = 0;
    if (online && frames > 0) {
        rc = warm_up(&pl, r, online, (int)op.repeat, op.cpu_clock, per, drawn, choice, mesh, times);
        if (rc)
            wss_tool_fail(tool, "%s: warm-up: drawing failed: %s", sc.name, wss_render_strerror(rc));
    }
    for (int f = 0; f < frames && !quit; f++) {
        /* estimation and control, before anything is drawn */
        /* the controller's own cost, expected as the median of the last 8
         * frames' (a preempted frame does not inflate it) */
        double hist[8];
        int nh = f < 8 ? f : 8;
        memcpy(hist, overhead_hist, sizeof hist);
        double expect_over = op.overhead_ms >= 0 ? op.overhead_ms /* --overhead-ms */
                           : nh ? quantile(hist, nh, 0.5) : 0;
        double t0 = clock_ms();
        frame_setup(&pl, f);
        WssChoice ci;
        double tfixed = pl.prof.tfixed.value * (pl.prof.scale > 0 ? pl.prof.scale : 1);
        rc = wss_controller_choose(ctl, object_options, &pl, pl.present, tfixed, expect_over,
                                   choice, &ci);
        if (rc)
            wss_tool_fail(tool, "%s: frame %d: estimation failed: %s", sc.name, f,
                          wss_strerror(rc));
        /* the chosen meshes: a uniform level's own, or the adapted selection
         * (built here, so its cost counts in the overhead) */
        int adapted = 0;
        double slack_back = 0, charged = 0; /* rebuild charges: in the chosen costs, of rebuilds made */
        if (pl.adapt_on && op.max_rebuilds > 0) {
            /* the rebuilds this frame makes: those that fit in its slack,
             * the longest waiting first (the rest keep a mesh they have) */
            for (int i = 0; i < nobj; i++) {
                need[i] = 0, defer[i] = 0, rchg[i] = 0;
                if (choice[i] < 0)
                    continue;
                const WssAdaptOption *o = play_adapt_source(&pl.ad[i], choice[i]);
                need[i] = play_adapt_needs_rebuild(&pl.ad[i], o);
                const double rate = rebuild_rate(&pl, i);
                rcost[i] = rate > 0 ? rate * (double)o->triangles : INFINITY;
                /* a rebuild already priced into its option is in the chosen
                 * cost: it counts as slack here, not twice */
                rchg[i] = need[i] && pl.charge ? play_adapt_rebuild_charge(&pl.ad[i], o, rate) : 0;
                slack_back += rchg[i];
            }
            double slack = ci.capacity_ms - (ci.predicted_ms - tfixed) + slack_back;
            play_adapt_plan_rebuilds(nobj, need, rcost, wait, slack, (int)op.max_rebuilds, defer);
        }
        double scale = pl.prof.scale > 0 ? pl.prof.scale : 1.0;
        for (int i = 0; i < nobj; i++) {
            mesh[i] = NULL, src[i] = NULL, rebuilt[i] = 0;
            if (choice[i] < 0)
                continue;
            if (!pl.adapt_on) {
                mesh[i] = &pl.obj[i].lv[wss_controller_options(ctl, i).opt[choice[i]].level].m;
                continue;
            }
            src[i] = play_adapt_source(&pl.ad[i], choice[i]);
            if (op.max_rebuilds > 0 && defer[i]) {
                /* its turn has not come: a mesh it has, no dearer than its
                 * choice, and the frame's prediction with that one's price */
                const WssWorkload *wk = &pl.work[i * (WSS_MAX_LEVELS + 1)];
                double ucost[WSS_MAX_LEVELS + 1], bcost = 0;
                for (int j = 0; j <= pl.obj[i].levels; j++)
                    ucost[j] = wss_model_object_ms(&pl.prof, &wk[j]) * scale;
                WssWorkload bw;
                if (pl.ad[i].have_built &&
                    wss_adapt_control_workload(&pl.aci[i], &pl.ad[i].built, &bw) == 0)
                    bcost = wss_model_object_ms(&pl.prof, &bw) * scale;
                const double chosen = wss_controller_options(ctl, i).opt[choice[i]].cost_ms;
                double scost;
                play_adapt_substitute(&pl.ad[i], ucost, pl.obj[i].levels, bcost, chosen,
                                      &subst[i], &scost);
                ci.predicted_ms += scost - chosen;
                src[i] = &subst[i];
                wait[i]++, deferred++;
            } else if (need[i]) {
                wait[i] = 0;
                charged += rchg[i];
            }
            /* a rebuild's time, for the plan's expected costs (the clock
             * read only around the meshes that rebuild: a thread-clock read
             * is a system call) */
            const int timed = play_adapt_needs_rebuild(&pl.ad[i], src[i]);
            const double tb = timed ? clock_ms() : 0;
            rc = play_adapt_mesh(&pl.ad[i], &pl.obj[i], src[i], &pl.view[i], sc.obj[i].textured,
                                 op.profile == WSS_PROFILE_MOBILE, &mesh[i], &rebuilt[i]);
            if (rc)
                wss_tool_fail(tool, "%s: frame %d: object %s: adapted mesh: %s", sc.name, f,
                              sc.obj[i].name, wss_strerror(rc));
            if (timed && rebuilt[i]) {
                const double ms = clock_ms() - tb;
                const double tris = (double)(src[i]->triangles > 0 ? src[i]->triangles : 1);
                pl.rb_ms[i] += ms, pl.rb_tris[i] += tris;
                pl.rb_all_ms += ms, pl.rb_all_tris += tris;
                rebuilds_made++;
            }
            adapted |= src[i]->eps_t < 1.0 || src[i]->view_dependent;
        }
        /* the rebuilds made were priced into their options (so the frame's
         * total fits the budget); the prediction of the drawing leaves them
         * out: they are overhead, timed as such */
        ci.predicted_ms -= charged;
        double overhead = clock_ms() - t0;
        overhead_hist[f % 8] = overhead;

        WssRenderCounters tot;
        int drc = 0;
        for (long k = 0; k < op.repeat; k++) {
            walls[k] = draw_frame(&pl, r, choice, mesh, per, &tot, &drc, &cpus[k]);
            times[k] = op.cpu_clock ? cpus[k] : walls[k];
        }
        double wall_med = quantile(walls, (int)op.repeat, 0.5);
        double cpu_med = quantile(cpus, (int)op.repeat, 0.5);
        if (drc)
            wss_tool_fail(tool, "%s: frame %d: drawing failed: %s", sc.name, f,
                          wss_render_strerror(drc));
        double q1 = quantile(times, (int)op.repeat, 0.25), q3 = quantile(times, (int)op.repeat, 0.75);
        double meas = quantile(times, (int)op.repeat, 0.5);
        double noise = meas > 0 ? (q3 - q1) / meas : 0;
        double total = meas + overhead;
        wss_controller_feedback(ctl, total);
        /* the workload each drawn object was priced with: its uniform level's
         * estimate, or the adapted option's (an option index is not a level) */
        for (int i = 0; i < nobj; i++) {
            lvl[i] = -1;
            if (choice[i] < 0)
                continue;
            lvl[i] = src[i] ? src[i]->level : wss_controller_options(ctl, i).opt[choice[i]].level;
            priced[i] = pl.work[i * (WSS_MAX_LEVELS + 1) + lvl[i]];
            WssWorkload aw;
            if (src[i] && wss_adapt_control_workload(&pl.aci[i], src[i], &aw) == 0)
                priced[i] = aw;
        }
        char resid[256] = "";
        if (csv)
            csv_residuals(resid, sizeof resid, &pl, choice, per, priced); /* before the update */
        if (online) {
            int nd = 0;
            for (int i = 0; i < nobj; i++)
                if (choice[i] >= 0)
                    wss_workload_from_counters(&per[i], &pl.objset[i], &drawn[nd++]);
            /* the prediction the frame was chosen with: the residual's
             * persistence then carries the estimator's lasting errors too */
            wss_model_online_update_predicted(online, drawn, nd, meas, ci.predicted_ms);
            wss_model_online_profile(online, &pl.prof);
        }

        errs[done] = meas > 0 ? fabs(ci.predicted_ms - meas) / meas : 0;
        noises[done] = noise;
        within += total <= 1.05 * cs.budget_ms;
        if (adapted) {
            ad_frames++;
            ad_within += total <= 1.05 * cs.budget_ms;
            ad_err += errs[done];
        }
        sum_over += overhead, sum_total += total, sum_meas += meas;
        double tris = 0, est_S = 0, est_P = 0;
        for (int i = 0; i < nobj; i++) {
            if (choice[i] < 0)
                continue;
            const WssWorkload *w = &priced[i];
            if (!w->rejected) {
                est_S += w->S, est_P += w->P;
                tris += (double)(per[i].setup);
            }
        }
        sum_tris += tris;
        if (csv) {
            fprintf(csv, "%d,%.4f,%.4f,%.4f,%.4f,%.3f,%.4f,", f, ci.predicted_ms, meas, overhead,
                    total, cs.budget_ms, noise);
            join_int(csv, lvl, nobj);
            fputc(',', csv);
            for (int i = 0; i < nobj; i++) {
                if (choice[i] < 0)
                    fprintf(csv, "%s-", i ? "|" : "");
                else
                    fprintf(csv, "%s%.5g", i ? "|" : "",
                            src[i] ? src[i]->eps_t
                                   : wss_controller_options(ctl, i).opt[choice[i]].eps_t);
            }
            fprintf(csv, ",%lld,%lld,%lld,%lld,%lld,", (long long)tot.setup, (long long)tot.V,
                    (long long)tot.F, (long long)tot.S, (long long)tot.P);
            for (int i = 0; i < nobj; i++)
                fprintf(csv, "%s%.4f", i ? "|" : "",
                        per[i].V ? (double)per[i].clipped / (double)per[i].V : 0.0);
            fputc(',', csv);
            for (int i = 0; i < nobj; i++) {
                double t = (double)(per[i].F + per[i].Fc);
                fprintf(csv, "%s%.4f", i ? "|" : "", t > 0 ? 1.0 - per[i].setup / t : 0.0);
            }
            fprintf(csv, ",%.0f,%.0f,%d,%s,%s%s,%d,%.4f,%.4f,%s,%s%s", est_S, est_P, nobj,
                    op.kind == WSS_CONTROL_PREDICTIVE ? "predictive"
                    : op.kind == WSS_CONTROL_REACTIVE ? "reactive" : "fixed",
                    wss_estimator_name(op.est),
                    op.per_level && op.est != WSS_EST_EXACT ? "-per-level" : "", ci.kept, wall_med, cpu_med,
                    op.cpu_clock ? "cpu" : "wall", online ? "online" : "calibrated", resid);
            /* the adapt columns: mode, per object the criterion drawn
             * (uniform, curvature, silhouette), triangles sent, rebuilt */
            fprintf(csv, ",%s,", play_adapt_mode_name((PlayAdaptMode)op.adapt));
            for (int i = 0; i < nobj; i++)
                fprintf(csv, "%s%s", i ? "|" : "",
                        choice[i] < 0 ? "-"
                        : !src[i] || (src[i]->eps_t == 1.0 && !src[i]->view_dependent) ? "uniform"
                        : src[i]->view_dependent ? "silhouette" : "curvature");
            fputc(',', csv);
            for (int i = 0; i < nobj; i++) {
                if (choice[i] < 0)
                    fprintf(csv, "%s-", i ? "|" : "");
                else
                    fprintf(csv, "%s%d", i ? "|" : "", (int)mesh[i]->nf);
            }
            fputc(',', csv);
            for (int i = 0; i < nobj; i++)
                fprintf(csv, "%s%d", i ? "|" : "", rebuilt[i]);
            fputc('\n', csv);
        }
        if (op.png_dir) {
            char png[4200];
            snprintf(png, sizeof png, "%s/frame_%05d.png", op.png_dir, f);
            if ((rc = wss_render_write_png(r, png)) != 0)
                wss_tool_fail(tool, "%s: cannot write: %s", png, wss_render_strerror(rc));
        }
#ifdef WSS_HAVE_SDL2
        if (screen) {
            SDL_UpdateTexture(screen, NULL, wss_render_color(r), sc.width * 4);
            SDL_RenderClear(sdl);
            SDL_RenderCopy(sdl, screen, NULL, NULL);
            SDL_RenderPresent(sdl);
            SDL_Event ev;
            while (SDL_PollEvent(&ev))
                if (ev.type == SDL_QUIT ||
                    (ev.type == SDL_KEYDOWN && ev.key.keysym.sym == SDLK_ESCAPE))
                    quit = 1;
        }
#endif
        done++;
    }
    double noise_med = done ? quantile(noises, done, 0.5) : 0;
    double mean_err = 0;
    for (int i = 0; i < done; i++)
        mean_err += errs[i] / (done ? done : 1);
    double p95 = done ? quantile(errs, done, 0.95) : 0, emax = done ? errs[done - 1] : 0;
    const char *cname = op.kind == WSS_CONTROL_PREDICTIVE ? "predictive"
                        : op.kind == WSS_CONTROL_REACTIVE ? "reactive" : "fixed";
    if (op.json) {
        fprintf(sum, "{\"scene\": ");
        if (sum == stdout)
            wss_tool_json_string(sc.name);
        else
            fprintf(sum, "\"%s\"", orbit ? "orbit" : "scene");
        fprintf(sum, ", \"controller\": \"%s\", \"estimator\": \"%s\", \"frames\": %d, "
                     "\"budget_ms\": %.4f, \"within\": %d, \"within_pct\": %.2f, "
                     "\"mean_abs_err_pct\": %.3f, \"p95_err_pct\": %.3f, \"max_err_pct\": %.3f, "
                     "\"noise_pct\": %.3f, \"mean_total_ms\": %.4f, \"mean_measured_ms\": %.4f, "
                     "\"mean_overhead_ms\": %.4f, \"overhead_pct\": %.3f, "
                     "\"mean_triangles\": %.1f, \"scale\": %.4f, \"clock\": \"%s\", \"model\": \"%s\", "
                     "\"adapt\": \"%s\", \"adapted_frames\": %d, \"adapted_within_pct\": %.2f, "
                     "\"adapted_mean_abs_err_pct\": %.3f, \"rebuilds\": %lld, "
                     "\"rebuilds_deferred\": %lld, \"max_rebuilds\": %ld}\n",
                cname, wss_estimator_name(op.est), done, cs.budget_ms, within,
                done ? 100.0 * within / done : 0, 100 * mean_err, 100 * p95, 100 * emax,
                100 * noise_med, done ? sum_total / done : 0, done ? sum_meas / done : 0,
                done ? sum_over / done : 0, sum_total > 0 ? 100 * sum_over / sum_total : 0,
                done ? sum_tris / done : 0, pl.prof.scale, op.cpu_clock ? "cpu" : "wall",
                online ? "online" : "calibrated", play_adapt_mode_name((PlayAdaptMode)op.adapt),
                ad_frames, ad_frames ? 100.0 * ad_within / ad_frames : 0,
                ad_frames ? 100 * ad_err / ad_frames : 0, rebuilds_made, deferred,
                op.max_rebuilds);
    } else {
        fprintf(sum,
                "%s: %s, %s controller, %s estimator, %s model, %s clock, budget %.2f ms: %d of %d frames within "
                "budget+5%% (%.1f%%); prediction error mean %.1f%%, p95 %.1f%%, max %.1f%% "
                "(repeat noise %.1f%%); overhead %.3f ms (%.2f%% of the frame); "
                "mean triangles %.0f\n",
                tool, sc.name, cname, wss_estimator_name(op.est), online ? "online" : "calibrated",
                op.cpu_clock ? "cpu" : "wall",
                cs.budget_ms, within, done,
                done ? 100.0 * within / done : 0, 100 * mean_err, 100 * p95, 100 * emax,
                100 * noise_med, done ? sum_over / done : 0,
                sum_total > 0 ? 100 * sum_over / sum_total : 0, done ? sum_tris / done : 0);
        if (op.adapt != PLAY_ADAPT_UNIFORM)
            fprintf(sum, "%s: --adapt %s: %d frames drew an adapted mesh, %.1f%% of them within "
                         "budget+5%%, their prediction error mean %.1f%%\n",
                    tool, play_adapt_mode_name((PlayAdaptMode)op.adapt), ad_frames,
                    ad_frames ? 100.0 * ad_within / ad_frames : 0,
                    ad_frames ? 100 * ad_err / ad_frames : 0);
        if (op.adapt != PLAY_ADAPT_UNIFORM) {
            int64_t pr = 0, re = 0, ff = 0, fh = 0, oh = 0;
            for (int i = 0; i < nobj; i++) {
                pr += pl.ad[i].pricings, re += pl.ad[i].reuses;
                ff += pl.ad[i].front_finds, fh += pl.ad[i].front_hits, oh += pl.ad[i].off_hits;
            }
            fprintf(sum, "%s: options priced from scratch %lld times, from the cache %lld times; "
                         "the frontier found %lld times, priced alone %lld times; an object out "
                         "of view given one option %lld times\n",
                    tool, (long long)pr, (long long)re, (long long)ff, (long long)fh,
                    (long long)oh);
        }
        if (op.adapt != PLAY_ADAPT_UNIFORM) {
            int64_t lists = 0, builds = 0, rebuilds = 0;
            for (int i = 0; i < nobj; i++)
                lists += pl.ad[i].vd_lists, builds += pl.ad[i].builds, rebuilds += pl.ad[i].rebuilds;
            fprintf(sum, "%s: view-dependent options listed %lld times, adapted meshes built %lld "
                         "times (%lld rebuilt) over %d frames and %d objects\n",
                    tool, (long long)lists, (long long)builds, (long long)rebuilds, done, nobj);
        }
    }
    if (csv && csv != stdout && fclose(csv) != 0)
        wss_tool_fail(tool, "%s: write error", op.csv);
#ifdef WSS_HAVE_SDL2
    if (screen) {
        SDL_DestroyTexture(screen);
        SDL_DestroyRenderer(sdl);
        SDL_DestroyWindow(win);
        SDL_Quit();
    }
#endif
    free(times), free(walls), free(cpus), free(errs), free(noises);
    wss_render_close(r);
    wss_controller_close(ctl);
    wss_estimator_close(pl.est);
    for (int i = 0; i < nobj; i++) {
        if (pl.ad)
            play_adapt_close(&pl.ad[i]);
        play_object_free(&pl.obj[i]);
    }
    free(pl.ad), free(pl.aci), free(pl.view), free(mesh), free(priced), free(src), free(rebuilt);
    free(need), free(wait), free(defer), free(rcost), free(rchg), free(subst);
    free(pl.rb_ms), free(pl.rb_tris);
    for (int i = 0; pl.uerr && i < nobj; i++)
        wss_adapt_errors_free(&pl.uerr[i]);
    free(pl.uerr);
    free(pl.obj), free(pl.objset), free(pl.model), free(pl.present), free(pl.work);
    for (int i = 0; pl.offset && i < nobj; i++)
        for (int j = 0; j <= WSS_MAX_LEVELS; j++)
            free(pl.offset[i][j]);
    free(pl.offset);
    free(choice), free(lvl), free(per), free(drawn), free(online);
    return 0;
}
