/* Tests of the player's scenes and controllers: the scene parser on good and
 * bad text, the camera path's interpolation, the greedy multiple-choice
 * knapsack against exhaustive search, the hysteresis band and the reactive
 * rule. Nothing here is timed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "wss_player.h"

static WssScene sc; /* large: not on the stack */

static const char good[] =
    "# a comment line\n"
    "scene test   # trailing comment\n"
    "size 320 240\n"
    "shading flat\n"
    "fov 60\n"
    "clip 0.1 20\n"
    "light directional 0 0 1\n"
    "light point 1 2 3 0.5 0.5 0.5\n"
    "camera 0 0 0 5 0 0 0\n"
    "camera 10 0 0 3 0 0 0 ease\n"
    "camera 20 4 0 3 0 0 0\n"
    "object a mesh:bunny00.off\n"
    "  levels 4\n"
    "  base-faces 300\n"
    "  fit 2\n"
    "  translate 1 2 3\n"
    "  rotate 90 0 1 0\n"
    "  scale 0.5\n"
    "  move 5 0 0 0\n"
    "  move 15 -2 0 0 ease\n"
    "  texture checker 64 8\n"
    "  color 1 0.5 0\n"
    "object b shape:torus:500\n"
    "  appear 30\n"
    "  texture wood.png\n"
    "object c stream.wss\n";

static void test_parse_good(void)
{
    char err[512] = "";
    int rc = wss_scene_parse(good, "good.scene", "/scenes", "/meshes", &sc, err, sizeof err);
    CHECK(rc == 0);
    if (rc) {
        fprintf(stderr, "  %s\n", err);
        return;
    }
    CHECK(!strcmp(sc.name, "test"));
    CHECK(sc.width == 320 && sc.height == 240 && sc.shading == WSS_SHADE_FLAT);
    CHECK(sc.fov_deg == 60 && sc.znear == 0.1 && sc.zfar == 20);
    CHECK(sc.nlights == 2 && sc.lights[1].type == WSS_LIGHT_POINT);
    CHECK(sc.lights[1].position[2] == 3.0f && sc.lights[1].diffuse[0] == 0.5f);
    CHECK(sc.ncam == 3 && sc.cam[1].ease == WSS_EASE_SMOOTH && sc.cam[0].ease == WSS_EASE_LINEAR);
    CHECK(sc.nobj == 3);
    const WssSceneObject *a = &sc.obj[0], *b = &sc.obj[1], *c = &sc.obj[2];
    CHECK(!strcmp(a->source, "/meshes/bunny00.off") && a->levels == 4 && a->base_faces == 300);
    CHECK(a->fit == 2 && a->translate[1] == 2 && a->rotate_deg == 90 && a->scale == 0.5);
    CHECK(a->nmoves == 2 && a->moves[1].v[0] == -2 && a->moves[1].ease == WSS_EASE_SMOOTH);
    CHECK(a->textured && !a->texture[0] && a->checker_size == 64 && a->checker_cell == 8);
    CHECK(a->color[1] == 0.5f);
    CHECK(!strcmp(b->source, "shape:torus:500") && b->appear == 30 && b->levels == 3);
    CHECK(b->textured && !strcmp(b->texture, "/scenes/wood.png"));
    CHECK(!strcmp(c->source, "/scenes/stream.wss") && !c->textured && c->scale == 1);
    /* the path's length: the latest key or appearance, plus one */
    CHECK(sc.frames == 31);
    CHECK(!wss_scene_object_present(b, 29) && wss_scene_object_present(b, 30));
    CHECK(wss_scene_object_present(a, 0));

    /* frames given explicitly win */
    char text[2048];
    snprintf(text, sizeof text, "%sframes 7\n", good);
    CHECK(wss_scene_parse(text, "x", NULL, NULL, &sc, err, sizeof err) == 0 && sc.frames == 7);
}

/* text must be refused with a message containing `want`. */
static void bad(const char *text, const char *want)
{
    char err[512] = "";
    int rc = wss_scene_parse(text, "bad.scene", NULL, NULL, &sc, err, sizeof err);
    CHECK(rc == WSS_ERR_PARSE);
    if (!strstr(err, want)) {
        fprintf(stderr, "  for %s\n  got '%s', want '%s'\n", text, err, want);
        failures++;
    }
}

static void test_parse_bad(void)
{
    const char *cam = "camera 0 0 0 5 0 0 0\n";
    char t[512];
    bad("object a shape:sphere\n", "bad.scene: no camera key");
    bad(cam, "bad.scene: no object");
    bad("camera 0 0 0 5\n", "bad.scene:1: 'camera' needs FRAME");
    bad("camera 0 0 0 5 0 0 x\n", "bad.scene:1: 'camera': 'x' is not a number");
    bad("camera 0 1 1 1 1 1 1\n", "the eye and the target are the same point");
    bad("camera 0 0 0 5 0 0 0 bouncy\n", "'bouncy' must be linear or ease");
    snprintf(t, sizeof t, "%scamera 0 0 0 4 0 0 0\n", cam);
    bad(t, "bad.scene:2: camera key at frame 0 does not follow");
    bad("size 0 10\n", "bad.scene:1: 'size' needs");
    bad("shading glossy\n", "'shading': 'glossy' must be flat, smooth or texture");
    bad("levels 3\n", "bad.scene:1: 'levels' comes before any 'object'");
    bad("wobble 3\n", "bad.scene:1: unknown directive 'wobble'");
    snprintf(t, sizeof t, "%s\n\nobject a shape:box\n  levels 99\n", cam);
    bad(t, "bad.scene:5: 'levels' needs a level from 0 to");
    snprintf(t, sizeof t, "%sobject a shape:box\nrotate 10 0 0 0\n", cam);
    bad(t, "bad.scene:3: 'rotate' needs DEG AX AY AZ with a non-zero axis");
    snprintf(t, sizeof t, "%sobject a shape:box\nscale -1\n", cam);
    bad(t, "'scale' needs a factor > 0");
    snprintf(t, sizeof t, "%sobject a shape:box\ncolor 2 0 0\n", cam);
    bad(t, "'color': components are from 0 to 1");
    snprintf(t, sizeof t, "%sobject a\n", cam);
    bad(t, "'object' needs a NAME and a SOURCE");
    snprintf(t, sizeof t, "%sobject a shape:box\nmove 10 0 0 0\nmove 10 1 0 0\n", cam);
    bad(t, "bad.scene:4: move key at frame 10 does not follow");
    bad("light spot 0 0 1\n", "'light': 'spot' must be directional or point");
    bad("clip 5 1\n", "'clip' needs 0 < NEAR < FAR");
}

static void test_interpolation(void)
{
    WssSceneKey k[3] = { 0 };
    k[0].frame = 0, k[0].v[0] = 0, k[0].v[1] = 10;
    k[1].frame = 10, k[1].v[0] = 1, k[1].v[1] = 20, k[1].ease = WSS_EASE_SMOOTH;
    k[2].frame = 20, k[2].v[0] = 3, k[2].v[1] = 20;
    double v[2];
    wss_scene_keys_at(k, 3, 2, -5, v); /* before the first key it holds */
    CHECK(v[0] == 0 && v[1] == 10);
    wss_scene_keys_at(k, 3, 2, 5, v); /* linear half way */
    CHECK(fabs(v[0] - 0.5) < 1e-12 && fabs(v[1] - 15) < 1e-12);
    wss_scene_keys_at(k, 3, 2, 10, v); /* on a key */
    CHECK(v[0] == 1 && v[1] == 20);
    wss_scene_keys_at(k, 3, 2, 12.5, v); /* smoothstep(0.25) = 0.15625 */
    CHECK(fabs(v[0] - (1 + 2 * 0.15625)) < 1e-12);
    wss_scene_keys_at(k, 3, 2, 15, v); /* smoothstep is symmetric: half way at half time */
    CHECK(fabs(v[0] - 2) < 1e-12);
    wss_scene_keys_at(k, 3, 2, 99, v); /* past the end the last key holds */
    CHECK(v[0] == 3 && v[1] == 20);
    wss_scene_keys_at(k, 1, 2, 7, v);
    CHECK(v[0] == 0);

    /* the camera: the eye maps to the origin, the target onto -Z */
    char err[256];
    CHECK(wss_scene_parse("camera 0 1 2 3 1 2 -7\nobject a shape:box\n", "c", NULL, NULL, &sc,
                          err, sizeof err) == 0);
    WssCamera cam;
    wss_scene_camera(&sc, 0, &cam);
    const float *m = cam.view;
    float e[3] = { 1, 2, 3 }, t[3] = { 1, 2, -7 }, pe[3], pt[3];
    for (int r = 0; r < 3; r++) {
        pe[r] = m[r] * e[0] + m[4 + r] * e[1] + m[8 + r] * e[2] + m[12 + r];
        pt[r] = m[r] * t[0] + m[4 + r] * t[1] + m[8 + r] * t[2] + m[12 + r];
    }
    CHECK(fabsf(pe[0]) < 1e-5f && fabsf(pe[1]) < 1e-5f && fabsf(pe[2]) < 1e-5f);
    CHECK(fabsf(pt[0]) < 1e-5f && fabsf(pt[1]) < 1e-5f && fabsf(pt[2] + 10) < 1e-4f);

    /* the placement: a fitted object's box centre lands on its translation */
    WssSceneObject o;
    memset(&o, 0, sizeof o);
    o.scale = 2, o.fit = 1, o.rotate_axis[1] = 1, o.spin_axis[1] = 1, o.rotate_deg = 90;
    o.translate[0] = 5;
    double lo[3] = { 0, 0, 0 }, hi[3] = { 2, 2, 1 }; /* diagonal 3 */
    wss_scene_object_fit(&o, lo, hi);
    CHECK(fabs(o.fit_scale - 1.0 / 3) < 1e-12 && o.pivot[0] == 1 && o.pivot[2] == 0.5);
    float model[16];
    wss_scene_object_model(&o, 0, model);
    float c[3] = { 1, 1, 0.5f }, x[3] = { 2, 1, 0.5f };
    for (int r = 0; r < 3; r++)
        pe[r] = model[r] * c[0] + model[4 + r] * c[1] + model[8 + r] * c[2] + model[12 + r];
    CHECK(fabsf(pe[0] - 5) < 1e-5f && fabsf(pe[1]) < 1e-5f && fabsf(pe[2]) < 1e-5f);
    /* +X of the mesh, 1 unit, is 2/3 unit along -Z after 90 degrees about +Y */
    for (int r = 0; r < 3; r++)
        pt[r] = model[r] * x[0] + model[4 + r] * x[1] + model[8 + r] * x[2] + model[12 + r];
    CHECK(fabsf(pt[0] - 5) < 1e-5f && fabsf(pt[2] + 2.0f / 3) < 1e-5f);
}

/* ------------------------------------------------------------ knapsack */

/* The optimum by exhaustive search: the best choice whose cost fits, or 0
 * (every object at its option 0, which is always drawn). */
static double brute(const WssOptionList *l, int n, double cap, int i, double used, double q)
{
    if (i == n)
        return used <= cap + 1e-12 ? q : 0;
    double best = 0;
    for (int j = 0; j < l[i].n; j++) {
        double r = brute(l, n, cap, i + 1, used + l[i].opt[j].cost_ms, q + l[i].opt[j].quality);
        best = r > best ? r : best;
    }
    return best;
}

static uint32_t rng = 12345;
static double uniform(void)
{
    rng = rng * 1664525u + 1013904223u;
    return (rng >> 8) / 16777216.0;
}

static void test_knapsack(void)
{
    /* a known optimum: two objects, levels cost 1, 2, 4, 8 ms, qualities with
     * diminishing returns; in 6 ms the best is (4, 2) ms: quality 6 + 3 */
    WssOption a[4] = { { 0, 1, 1, 0, 0 }, { 1, 1, 2, 4, 0 }, { 2, 1, 4, 6, 0 }, { 3, 1, 8, 7, 0 } };
    WssOption b[4] = { { 0, 1, 1, 0, 0 }, { 1, 1, 2, 3, 0 }, { 2, 1, 4, 3.5, 0 },
                       { 3, 1, 8, 3.6, 0 } };
    WssOptionList l[2] = { { 4, a }, { 4, b } };
    int ch[2];
    double q = wss_knapsack_greedy(l, 2, 6, ch); /* gains per ms: a1 4, b1 3, a2 1, ... */
    CHECK(ch[0] == 2 && ch[1] == 1 && fabs(q - 9) < 1e-12);
    CHECK(fabs(brute(l, 2, 6, 0, 0, 0) - 9) < 1e-12);
    q = wss_knapsack_greedy(l, 2, 2, ch); /* only the cheapest fit */
    CHECK(ch[0] == 0 && ch[1] == 0 && q == 0);
    q = wss_knapsack_greedy(l, 2, 0.5, ch); /* even they do not: still drawn */
    CHECK(ch[0] == 0 && ch[1] == 0);

    /* an option that is cheaper than its predecessor and better is taken */
    WssOption c[2] = { { 0, 1, 3, 0, 0 }, { 1, 0.5, 2, 1, 0 } };
    WssOptionList lc = { 2, c };
    wss_knapsack_greedy(&lc, 1, 3, ch);
    CHECK(ch[0] == 1);

    /* random instances: always feasible, within the largest single gain of
     * the optimum, and optimal whenever every list is convex and the
     * capacity is met exactly by the greedy walk */
    for (int it = 0; it < 300; it++) {
        WssOption opt[4][5];
        WssOptionList ll[4];
        int n = 2 + it % 3;
        double maxgain = 0;
        for (int i = 0; i < n; i++) {
            double cost = 0.2 + uniform(), qual = 0, gain = 1 + 3 * uniform();
            ll[i].n = 5;
            ll[i].opt = opt[i];
            for (int j = 0; j < 5; j++) {
                opt[i][j] = (WssOption){ j, 1.0, cost, qual, 0 };
                cost *= 2 + 2 * uniform();
                qual += gain;
                gain *= it % 2 ? 0.5 : 0.3 + uniform(); /* odd: convex lists */
            }
            if (opt[i][4].quality > maxgain)
                maxgain = opt[i][4].quality;
        }
        double cap = 5 + 60 * uniform();
        int ch4[4];
        double g = wss_knapsack_greedy(ll, n, cap, ch4), best = brute(ll, n, cap, 0, 0, 0);
        double used = 0, gq = 0, base = 0;
        for (int i = 0; i < n; i++) {
            used += opt[i][ch4[i]].cost_ms, gq += opt[i][ch4[i]].quality;
            base += opt[i][0].cost_ms;
        }
        CHECK(fabs(gq - g) < 1e-9);
        CHECK(used <= cap + 1e-9 || used == base);
        CHECK(g <= best + 1e-9);
        CHECK(g >= best - maxgain - 1e-9);
    }
}

/* The knapsack as a plain reference: the same greedy walk and pairwise
 * exchanges, every pair of options visited (wss_knapsack_greedy skips the
 * partners whose best gain or least cost change cannot beat the best pair
 * found; it must choose exactly the same). */
static double knapsack_reference(const WssOptionList *lists, int n, double capacity_ms, int *choice)
{
    double q = 0, left = capacity_ms;
    for (int i = 0; i < n; i++) {
        choice[i] = lists[i].n > 0 ? 0 : -1;
        if (lists[i].n > 0)
            q += lists[i].opt[0].quality, left -= lists[i].opt[0].cost_ms;
    }
    for (;;) {
        int bi = -1, bj = -1;
        double best = 0, best_dq = 0;
        for (int i = 0; i < n; i++) {
            if (choice[i] < 0)
                continue;
            const WssOption *cur = &lists[i].opt[choice[i]];
            for (int j = choice[i] + 1; j < lists[i].n; j++) {
                const WssOption *o = &lists[i].opt[j];
                double dq = o->quality - cur->quality, dc = o->cost_ms - cur->cost_ms;
                if (dq <= 0 || dc > left)
                    continue;
                double ratio = dc > 0 ? dq / dc : INFINITY;
                if (bi < 0 || ratio > best || (ratio == best && dq > best_dq))
                    bi = i, bj = j, best = ratio, best_dq = dq;
            }
        }
        if (bi < 0)
            break;
        left -= lists[bi].opt[bj].cost_ms - lists[bi].opt[choice[bi]].cost_ms;
        q += best_dq;
        choice[bi] = bj;
    }
    for (int round = 0; round < 4 * n + 4; round++) {
        int bi = -1, bj = -1, bk = -1, bl = -1;
        double best_dq = 1e-12;
        for (int i = 0; i < n; i++) {
            if (choice[i] < 0)
                continue;
            const WssOption *ci = &lists[i].opt[choice[i]];
            for (int j = 0; j < lists[i].n; j++) {
                double dqi = lists[i].opt[j].quality - ci->quality;
                double dci = lists[i].opt[j].cost_ms - ci->cost_ms;
                for (int k = 0; k < n; k++) {
                    if (k == i || choice[k] < 0)
                        continue;
                    const WssOption *ck = &lists[k].opt[choice[k]];
                    for (int l = 0; l < lists[k].n; l++) {
                        double dq = dqi + lists[k].opt[l].quality - ck->quality;
                        double dc = dci + lists[k].opt[l].cost_ms - ck->cost_ms;
                        if (dq > best_dq && dc <= left)
                            bi = i, bj = j, bk = k, bl = l, best_dq = dq;
                    }
                }
            }
        }
        if (bi < 0)
            break;
        left -= lists[bi].opt[bj].cost_ms - lists[bi].opt[choice[bi]].cost_ms;
        left -= lists[bk].opt[bl].cost_ms - lists[bk].opt[choice[bk]].cost_ms;
        q += best_dq;
        choice[bi] = bj, choice[bk] = bl;
    }
    return q;
}

/* Random lists like the player's (cheapest first; qualities mostly rising,
 * some falling, some equal), up to 16 objects of up to 12 options, and
 * lists with equal costs: the same choice and quality as the reference. */
static void test_knapsack_reference(void)
{
    static WssOption opt[16][12];
    WssOptionList ll[16];
    int differ = 0;
    for (int it = 0; it < 3000; it++) {
        const int n = 1 + (int)(16 * uniform());
        for (int i = 0; i < n; i++) {
            const int m = 1 + (int)(12 * uniform());
            double cost = 0.01 + 0.5 * uniform(), qual = 100 * uniform();
            ll[i].n = m, ll[i].opt = opt[i];
            for (int j = 0; j < m; j++) {
                opt[i][j] = (WssOption){ j, 1.0, cost, qual, 0 };
                cost *= it % 7 == 0 && uniform() < 0.3 ? 1.0 : 1 + 2.5 * uniform();
                const double u = uniform();
                qual += u < 0.2 ? -20 * uniform() : u < 0.3 ? 0 : 500 * uniform();
            }
        }
        const double cap = 8 * uniform();
        int a[16], b[16];
        const double qa = wss_knapsack_greedy(ll, n, cap, a);
        const double qb = knapsack_reference(ll, n, cap, b);
        int same = qa == qb;
        for (int i = 0; i < n; i++)
            same &= a[i] == b[i];
        differ += !same;
    }
    CHECK(differ == 0);
}

/* ---------------------------------------------------------- controllers */

typedef struct Synth {
    double scale; /* multiplies every cost */
    double tris;
} Synth;

/* Two objects of four levels, costs 1, 4, 16, 64 ms times the scale. */
static int synth_options(void *user, int i, WssOption *opt, int max)
{
    const Synth *s = user;
    int n = 4 < max ? 4 : max;
    for (int j = 0; j < n; j++) {
        opt[j].level = j, opt[j].eps_t = 1.0;
        opt[j].cost_ms = s->scale * pow(4.0, j) * (i ? 0.5 : 1.0);
        opt[j].quality = (1 - ldexp(1.0, -j)) * (i ? 500 : 1000);
        opt[j].triangles = 100 * pow(4.0, j);
    }
    return n;
}

static void test_hysteresis(void)
{
    WssControlSettings s;
    wss_control_default_settings(&s);
    s.budget_ms = 30;
    WssController *c = NULL;
    CHECK(wss_controller_open(&c, &s, 2) == 0);
    Synth sy = { 1.0, 0 };
    int ch[2];
    WssChoice ci;
    int present[2] = { 1, 1 };
    CHECK(wss_controller_choose(c, synth_options, &sy, present, 1.0, 0.0, ch, &ci) == 0);
    /* capacity 29: object 0 at level 2 (16) and object 1 at level 2 (8) */
    CHECK(ch[0] == 2 && ch[1] == 2 && fabs(ci.predicted_ms - 25) < 1e-9 && !ci.kept);
    /* costs wobbling by a few percent around the budget line: no switching */
    int switches = 0, last0 = ch[0], last1 = ch[1];
    for (int f = 0; f < 40; f++) {
        sy.scale = 1.0 + 0.1 * sin(f * 0.7); /* 25 ms +- 2.5: always fits */
        CHECK(wss_controller_choose(c, synth_options, &sy, present, 1.0, 0.0, ch, &ci) == 0);
        switches += ch[0] != last0 || ch[1] != last1;
        last0 = ch[0], last1 = ch[1];
        CHECK(ci.predicted_ms <= s.budget_ms);
    }
    CHECK(switches == 0);
    /* when the choice no longer fits it is left at once */
    sy.scale = 1.3; /* 32.5 ms */
    CHECK(wss_controller_choose(c, synth_options, &sy, present, 1.0, 0.0, ch, &ci) == 0);
    CHECK(!ci.kept && ci.predicted_ms <= s.budget_ms);
    /* an object leaving the frame frees its share; coming back it starts low */
    sy.scale = 1.0;
    present[1] = 0;
    CHECK(wss_controller_choose(c, synth_options, &sy, present, 1.0, 0.0, ch, &ci) == 0);
    CHECK(ch[1] == -1 && ch[0] == 2);
    present[1] = 1;
    CHECK(wss_controller_choose(c, synth_options, &sy, present, 1.0, 0.0, ch, &ci) == 0);
    CHECK(ci.predicted_ms <= s.budget_ms);
    /* overhead is taken off the budget */
    sy.scale = 1.0;
    CHECK(wss_controller_choose(c, synth_options, &sy, present, 1.0, 20.0, ch, &ci) == 0);
    CHECK(fabs(ci.capacity_ms - 9) < 1e-12 && ci.predicted_ms - 1.0 <= 9 + 1e-9);
    wss_controller_close(c);

    /* without hysteresis a small gain flips the choice; with it, it does not */
    for (int h = 0; h < 2; h++) {
        s.hysteresis = h ? 0.05 : 0.0;
        s.budget_ms = 23.5; /* capacity 22.5: (16, 2) then a little more room */
        CHECK(wss_controller_open(&c, &s, 2) == 0);
        sy.scale = 1.0;
        wss_controller_choose(c, synth_options, &sy, present, 1.0, 0.0, ch, &ci);
        int a0 = ch[0], a1 = ch[1];
        sy.scale = 0.9; /* (16, 8) * 0.9 = 21.6 now fits in 22.5 but not in 0.95 x 22.5 */
        wss_controller_choose(c, synth_options, &sy, present, 1.0, 0.0, ch, &ci);
        if (h)
            CHECK(ch[0] == a0 && ch[1] == a1 && ci.kept);
        else
            CHECK(ch[0] != a0 || ch[1] != a1);
        wss_controller_close(c);
    }
}

/* Object 0 of a quality far above object 1's (a wall filling the screen
 * beside a small object): (cost, quality) (1, 0), (2, 1e6); object 1: (1, 0),
 * (5, 100), (8, 200), its costs times the scale. */
static int dominant_options(void *user, int i, WssOption *opt, int max)
{
    const Synth *s = user;
    static const double cost[2][3] = { { 1, 2, 0 }, { 1, 5, 8 } }, qual[2][3] = { { 0, 1e6, 0 }, { 0, 100, 200 } };
    const int n = (i ? 3 : 2) < max ? (i ? 3 : 2) : max;
    for (int j = 0; j < n; j++)
        opt[j] = (WssOption){ j, 1.0, cost[i][j] * (i ? s->scale : 1.0), qual[i][j], 100 * pow(4.0, j) };
    return n;
}

/* The hysteresis band judges the objects whose choice changes: a gain on a
 * small object is taken although the frame's total, held up by the large
 * one, grows by 1e-4 only. */
static void test_hysteresis_changed(void)
{
    WssControlSettings s;
    wss_control_default_settings(&s);
    s.budget_ms = 7; /* capacity 6 with tfixed 1 */
    WssController *c = NULL;
    CHECK(wss_controller_open(&c, &s, 2) == 0);
    Synth sy = { 1.0, 0 };
    int ch[2], present[2] = { 1, 1 };
    WssChoice ci;
    CHECK(wss_controller_choose(c, dominant_options, &sy, present, 1.0, 0.0, ch, &ci) == 0);
    CHECK(ch[0] == 1 && ch[1] == 0); /* (2 + 5) does not fit in 6 */
    sy.scale = 0.5; /* object 1's second option now costs 2.5: (2 + 2.5) fits in 0.95 x 6 */
    CHECK(wss_controller_choose(c, dominant_options, &sy, present, 1.0, 0.0, ch, &ci) == 0);
    CHECK(ch[0] == 1 && ch[1] == 1 && !ci.kept);
    /* and a choice that changes nothing stays */
    CHECK(wss_controller_choose(c, dominant_options, &sy, present, 1.0, 0.0, ch, &ci) == 0);
    CHECK(ch[0] == 1 && ch[1] == 1 && ci.kept);
    wss_controller_close(c);
}

/* One object: (level, eps_t) = (3, 0), (0, 1), (2, 0.5), (2, 1), (2, 1),
 * (3, 1), cheapest first. */
static int mixed_options(void *user, int i, WssOption *opt, int max)
{
    (void)user, (void)i;
    static const WssOption o[6] = { { 3, 0.0, 0.9, 0, 0 }, { 0, 1.0, 1.0, 0, 0 },
                                    { 2, 0.5, 2.0, 1, 0 }, { 2, 1.0, 3.0, 2, 0 },
                                    { 2, 1.0, 3.5, 2, 0 }, { 3, 1.0, 5.0, 3, 0 } };
    const int n = max < 6 ? max : 6;
    memcpy(opt, o, (size_t)n * sizeof *opt);
    return n;
}

static void test_reactive_fixed(void)
{
    WssControlSettings s;
    wss_control_default_settings(&s);
    s.kind = WSS_CONTROL_REACTIVE;
    s.budget_ms = 10;
    WssController *c = NULL;
    CHECK(wss_controller_open(&c, &s, 2) == 0);
    Synth sy = { 1.0, 0 };
    int ch[2], present[2] = { 1, 1 };
    WssChoice ci;
    CHECK(wss_controller_choose(c, synth_options, &sy, present, 0.5, 0, ch, &ci) == 0);
    CHECK(ch[0] == 0 && ch[1] == 0 && wss_controller_reactive_level(c) == 0);
    /* up only after react_hold (3) frames under 0.3 x budget */
    wss_controller_feedback(c, 2.0);
    wss_controller_feedback(c, 2.0);
    CHECK(wss_controller_reactive_level(c) == 0);
    wss_controller_feedback(c, 2.0);
    CHECK(wss_controller_reactive_level(c) == 1);
    /* a frame in between resets the count */
    wss_controller_feedback(c, 2.0);
    wss_controller_feedback(c, 5.0);
    wss_controller_feedback(c, 2.0);
    wss_controller_feedback(c, 2.0);
    CHECK(wss_controller_reactive_level(c) == 1);
    wss_controller_feedback(c, 2.0);
    CHECK(wss_controller_reactive_level(c) == 2);
    CHECK(wss_controller_choose(c, synth_options, &sy, present, 0.5, 0, ch, &ci) == 0);
    CHECK(ch[0] == 2 && ch[1] == 2); /* one level for all, whatever it costs */
    /* over budget: one level down at once */
    wss_controller_feedback(c, 10.5);
    CHECK(wss_controller_reactive_level(c) == 1);
    wss_controller_feedback(c, 50);
    wss_controller_feedback(c, 50);
    CHECK(wss_controller_reactive_level(c) == 0);
    /* never beyond the top level the objects have (3) */
    for (int i = 0; i < 30; i++)
        wss_controller_feedback(c, 0.1);
    CHECK(wss_controller_reactive_level(c) == 3);
    wss_controller_close(c);

    s.kind = WSS_CONTROL_FIXED;
    s.fixed_level = 2;
    CHECK(wss_controller_open(&c, &s, 2) == 0);
    CHECK(wss_controller_choose(c, synth_options, &sy, present, 0.5, 0, ch, &ci) == 0);
    CHECK(ch[0] == 2 && ch[1] == 2 && fabs(ci.predicted_ms - (0.5 + 16 + 8)) < 1e-9);
    wss_controller_close(c);
    s.fixed_level = 7; /* beyond the top: the top */
    CHECK(wss_controller_open(&c, &s, 2) == 0);
    CHECK(wss_controller_choose(c, synth_options, &sy, present, 0.5, 0, ch, &ci) == 0);
    CHECK(ch[0] == 3 && ch[1] == 3);
    wss_controller_close(c);
    int per[2] = { 1, 2 }; /* one level per object */
    s.fixed_levels = per;
    CHECK(wss_controller_open(&c, &s, 2) == 0);
    per[0] = 3; /* copied at open */
    CHECK(wss_controller_choose(c, synth_options, &sy, present, 0.5, 0, ch, &ci) == 0);
    CHECK(ch[0] == 1 && ch[1] == 2);
    wss_controller_close(c);
    s.fixed_levels = NULL;
    /* a non-uniform list whose cheapest option is a higher level's (the base
     * mesh at level 3, eps_t 0): the fixed controller still takes the level
     * asked for, at its highest eps_t, the cheaper of equals */
    s.fixed_level = 2;
    CHECK(wss_controller_open(&c, &s, 1) == 0);
    CHECK(wss_controller_choose(c, mixed_options, NULL, NULL, 0.5, 0, ch, &ci) == 0);
    CHECK(ch[0] == 3);
    wss_controller_close(c);
    s.budget_ms = -1;
    CHECK(wss_controller_open(&c, &s, 2) == WSS_ERR_INVAL);
}

/* The predictive controller's margin: after frames measured 20% above their
 * prediction it fills budget / 1.2 (the 0.9 quantile of equal ratios is the
 * ratio), not before 8 frames, never below 1, and none with quantile 0. */
static void test_margin(void)
{
    for (int off = 0; off < 2; off++) {
        WssControlSettings s;
        wss_control_default_settings(&s);
        s.budget_ms = 30;
        if (off)
            s.margin_quantile = 0;
        WssController *c = NULL;
        CHECK(wss_controller_open(&c, &s, 2) == 0);
        Synth sy = { 1.0, 0 };
        int ch[2], present[2] = { 1, 1 };
        WssChoice ci;
        for (int f = 0; f < 20; f++) {
            CHECK(wss_controller_choose(c, synth_options, &sy, present, 1.0, 0.0, ch, &ci) == 0);
            if (f < 8 || off)
                CHECK(ci.margin == 1.0 && fabs(ci.capacity_ms - 29) < 1e-12);
            else
                CHECK(fabs(ci.margin - 1.2) < 1e-12 && fabs(ci.capacity_ms - (25 - 1)) < 1e-9);
            CHECK(ci.predicted_ms <= s.budget_ms / ci.margin + 1e-9);
            wss_controller_feedback(c, 1.2 * ci.predicted_ms);
        }
        /* frames faster than predicted give no margin below 1 */
        for (int f = 0; f < 64; f++) {
            wss_controller_choose(c, synth_options, &sy, present, 1.0, 0.0, ch, &ci);
            wss_controller_feedback(c, 0.7 * ci.predicted_ms);
        }
        wss_controller_choose(c, synth_options, &sy, present, 1.0, 0.0, ch, &ci);
        CHECK(ci.margin == 1.0);
        wss_controller_close(c);
    }
    /* a frozen margin: the same factor from the first frame on, whatever
     * the frames measure (slower, then faster than predicted) */
    {
        WssControlSettings s;
        wss_control_default_settings(&s);
        s.budget_ms = 30, s.margin_fixed = 1.25;
        WssController *c = NULL;
        CHECK(wss_controller_open(&c, &s, 2) == 0);
        Synth sy = { 1.0, 0 };
        int ch[2], present[2] = { 1, 1 };
        WssChoice ci;
        for (int f = 0; f < 40; f++) {
            CHECK(wss_controller_choose(c, synth_options, &sy, present, 1.0, 0.5, ch, &ci) == 0);
            CHECK(ci.margin == 1.25 && fabs(ci.capacity_ms - (30 / 1.25 - 1 - 0.5)) < 1e-12);
            wss_controller_feedback(c, (f < 20 ? 1.6 : 0.5) * ci.predicted_ms);
        }
        wss_controller_close(c);
    }
    /* invalid settings */
    WssControlSettings s;
    wss_control_default_settings(&s);
    WssController *c = NULL;
    s.margin_fixed = 0.9; /* a margin below 1 would overfill the budget */
    CHECK(wss_controller_open(&c, &s, 1) == WSS_ERR_INVAL);
    s.margin_fixed = INFINITY;
    CHECK(wss_controller_open(&c, &s, 1) == WSS_ERR_INVAL);
    s.margin_fixed = NAN;
    CHECK(wss_controller_open(&c, &s, 1) == WSS_ERR_INVAL);
    s.margin_fixed = 0;
    s.margin_quantile = 1.5;
    CHECK(wss_controller_open(&c, &s, 1) == WSS_ERR_INVAL);
    s.margin_quantile = 0.9, s.margin_frames = WSS_MARGIN_MAX_FRAMES + 1;
    CHECK(wss_controller_open(&c, &s, 1) == WSS_ERR_INVAL);
}

int main(void)
{
    test_parse_good();
    test_parse_bad();
    test_interpolation();
    test_knapsack();
    test_knapsack_reference();
    test_hysteresis();
    test_hysteresis_changed();
    test_margin();
    test_reactive_fixed();
    if (failures)
        fprintf(stderr, "%d checks failed\n", failures);
    return failures ? 1 : 0;
}
