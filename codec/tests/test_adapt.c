/* Non-uniform selection (codec/wss_adapt.h): the drawn mesh is watertight
 * (every directed edge once, its reverse once, Euler characteristic of the
 * base) for random sets of split base edges and for the criteria on the
 * procedural shapes and a real mesh's base; eps_t = 0 and 1 give the base and
 * the uniform level exactly; the analytic counts equal the selection's;
 * selection from the whole decode and from the lattices wss_adapt_needed
 * names give the same mesh; dropped base triangles only hold back faces;
 * Figure 11's codes and Figure 13's inheritance on the paper's cases; the
 * detail criterion ranks first the edges of the triangle with the largest
 * displacement; the incremental listing of the view-dependent options
 * equals the listing from scratch over a player's views. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "../../tools/testdata.h"
#include "wss_adapt.h"
#include "wss_codec.h"

#define LEVELS 4
#define PI 3.14159265358979323846

typedef struct Obj {
    const char *name;
    WssLattice lat;
    WssSemiRegular *sr;
    WssAdapt *adapt;
    WssAdaptTemplates tmpl[LEVELS + 1];
    double lo[3], hi[3];
} Obj;

static int obj_make(Obj *o, const char *name, const WssMesh *m)
{
    char err[256] = "";
    memset(o, 0, sizeof *o);
    o->name = name;
    int rc = wss_sr_create(m->tri, m->nf, m->nv, LEVELS, &o->sr, err, sizeof err);
    CHECK(rc == 0, "%s: wss_sr_create: %s (%s)", name, wss_strerror(rc), err);
    if (rc)
        return rc;
    wss_lattice_fit(m, 16, &o->lat);
    wss_mesh_bounds(m, o->lo, o->hi);
    int32_t *q = malloc(3 * (size_t)m->nv * sizeof *q);
    for (int32_t v = 0; v < m->nv; v++)
        wss_lattice_quantise(&o->lat, m->pos + 3 * v, q + 3 * v);
    wss_sr_set_base(o->sr, q);
    free(q);
    for (int j = 0; j < LEVELS; j++)
        CHECK(wss_loop_predict(o->sr, j) == 0, "%s: predict %d", name, j);
    rc = wss_adapt_open(o->sr, &o->lat, LEVELS, &o->adapt);
    CHECK(rc == 0, "%s: wss_adapt_open: %s", name, wss_strerror(rc));
    for (int j = 0; j <= LEVELS && !rc; j++) {
        rc = wss_adapt_templates_build(o->sr, j, &o->tmpl[j]);
        CHECK(rc == 0, "%s: templates %d: %s", name, j, wss_strerror(rc));
    }
    return rc;
}

static void obj_free(Obj *o)
{
    for (int j = 0; j <= LEVELS; j++)
        wss_adapt_templates_free(&o->tmpl[j]);
    wss_adapt_close(o->adapt);
    wss_sr_free(o->sr);
}

static int cmp_i64(const void *a, const void *b)
{
    const int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* Closed and conforming: each directed edge once and its reverse once (a
 * T-junction leaves the long edge's reverse missing), no repeated corner,
 * and V - E + F equal to chi. With drop_ok, edges without their reverse are
 * allowed (dropped regions). Returns the number of distinct vertices. */
static int64_t check_watertight(const char *what, const int32_t *tri, int64_t nf, int64_t chi,
                                int drop_ok)
{
    int64_t *e = malloc((size_t)(3 * nf + 1) * sizeof *e);
    int64_t *v = malloc((size_t)(3 * nf + 1) * sizeof *v);
    int64_t degenerate = 0;
    for (int64_t f = 0; f < nf; f++) {
        const int32_t *t = tri + 3 * f;
        if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
            degenerate++;
        for (int k = 0; k < 3; k++) {
            e[3 * f + k] = (int64_t)t[k] << 32 | (uint32_t)t[(k + 1) % 3];
            v[3 * f + k] = t[k];
        }
    }
    qsort(e, (size_t)(3 * nf), sizeof *e, cmp_i64);
    qsort(v, (size_t)(3 * nf), sizeof *v, cmp_i64);
    int64_t dup = 0, unmatched = 0, nv = 0;
    for (int64_t i = 0; i < 3 * nf; i++) {
        if (i > 0 && e[i] == e[i - 1])
            dup++;
        const int64_t rev = (e[i] & 0xffffffff) << 32 | (e[i] >> 32);
        if (!bsearch(&rev, e, (size_t)(3 * nf), sizeof *e, cmp_i64))
            unmatched++;
        if (i == 0 || v[i] != v[i - 1])
            nv++;
    }
    CHECK(degenerate == 0, "%s: %lld degenerate triangles", what, (long long)degenerate);
    CHECK(dup == 0, "%s: %lld directed edges used twice", what, (long long)dup);
    if (!drop_ok) {
        CHECK(unmatched == 0, "%s: %lld edges without a neighbour (crack or T-junction)", what,
              (long long)unmatched);
        const int64_t edges = 3 * nf / 2;
        CHECK(nv - edges + nf == chi, "%s: V - E + F = %lld, base %lld", what,
              (long long)(nv - edges + nf), (long long)chi);
    }
    free(e);
    free(v);
    return nv;
}

/* Selects, checks watertightness and the analytic counts; returns the
 * triangles (malloc'ed) and their count. */
static int32_t *select_checked(const Obj *o, int level, const uint8_t *codes, int drop_ok,
                               const char *what, int64_t *nf_out, int8_t **vlevel_out)
{
    const WssSemiRegular *sr = o->sr;
    int64_t ft = 0, vt = 0, nf = 0;
    CHECK(wss_adapt_count(sr, level, codes, &ft, &vt) == 0, "%s: count", what);
    int32_t *tri = malloc((size_t)(3 * ft + 3) * sizeof *tri);
    int8_t *vlevel = malloc((size_t)sr->nv[level]);
    int rc = wss_adapt_select(sr, level, codes, tri, ft, &nf, vlevel);
    CHECK(rc == 0, "%s: select: %s", what, wss_strerror(rc));
    CHECK(nf == ft, "%s: selection has %lld triangles, the analytic count %lld", what,
          (long long)nf, (long long)ft);
    const int64_t chi = (int64_t)sr->nbv - sr->nbe + sr->nbf;
    const int64_t nv = check_watertight(what, tri, nf, chi, drop_ok);
    CHECK(nv == vt, "%s: selection uses %lld vertices, the analytic count %lld", what,
          (long long)nv, (long long)vt);
    int64_t used = 0, bad = 0;
    for (int32_t i = 0; i < sr->nv[level]; i++) {
        used += vlevel[i] >= 0;
        bad += vlevel[i] > level;
    }
    CHECK(used == nv && bad == 0, "%s: vlevel marks %lld vertices (%lld beyond the level)", what,
          (long long)used, (long long)bad);
    /* The fast selection through templates is the same, ids and levels. */
    int32_t *fast = malloc((size_t)(3 * ft + 3) * sizeof *fast);
    int8_t *fvl = malloc((size_t)sr->nv[level]);
    int64_t nff = 0;
    rc = wss_adapt_select_fast(sr, &o->tmpl[level], codes, fast, ft, &nff, fvl);
    CHECK(rc == 0 && nff == nf && memcmp(fast, tri, 3 * (size_t)nf * sizeof *tri) == 0 &&
              memcmp(fvl, vlevel, (size_t)sr->nv[level]) == 0,
          "%s: the fast selection differs from the reference", what);
    free(fast);
    free(fvl);
    *nf_out = nf;
    if (vlevel_out)
        *vlevel_out = vlevel;
    else
        free(vlevel);
    return tri;
}

static uint64_t rng_next(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return *s >> 33;
}

static void test_random_edges(const Obj *o)
{
    const WssSemiRegular *sr = o->sr;
    uint8_t *split = malloc((size_t)sr->nbe), *codes = malloc((size_t)sr->nbf);
    const int density[] = {3, 15, 50, 85};
    uint64_t seed = 12345;
    for (int level = 1; level <= LEVELS; level++)
        for (int d = 0; d < 4; d++)
            for (int rep = 0; rep < 3; rep++) {
                for (int32_t e = 0; e < sr->nbe; e++)
                    split[e] = (int)(rng_next(&seed) % 100) < density[d];
                wss_adapt_codes_from_edges(sr, split, NULL, codes);
                char what[128];
                snprintf(what, sizeof what, "%s random %d%% level %d #%d", o->name, density[d],
                         level, rep);
                int64_t nf;
                free(select_checked(o, level, codes, 0, what, &nf, NULL));
            }
    free(split);
    free(codes);
}

static int cmp_tri(const void *a, const void *b)
{
    const int32_t *x = a, *y = b;
    for (int k = 0; k < 3; k++)
        if (x[k] != y[k])
            return x[k] < y[k] ? -1 : 1;
    return 0;
}

/* Rotates each triangle so its smallest id comes first (orientation kept), then sorts. */
static void canonical(int32_t *tri, int64_t nf)
{
    for (int64_t f = 0; f < nf; f++) {
        int32_t *t = tri + 3 * f;
        while (t[0] > t[1] || t[0] > t[2]) {
            const int32_t a = t[0];
            t[0] = t[1], t[1] = t[2], t[2] = a;
        }
    }
    qsort(tri, (size_t)nf, 3 * sizeof *tri, cmp_tri);
}

static void test_criteria(const Obj *o, WssAdaptCriterion crit)
{
    const WssSemiRegular *sr = o->sr;
    uint8_t *codes = malloc((size_t)sr->nbf);
    const double eps[] = {0.0, 0.05, 0.2, 0.5, 0.8, 1.0};
    CHECK(wss_adapt_set_criterion(o->adapt, crit) == 0, "set criterion");
    for (int level = 1; level <= LEVELS; level++) {
        int64_t prev = -1;
        for (size_t i = 0; i < sizeof eps / sizeof eps[0]; i++) {
            WssAdaptParams p = {.level = level, .eps_t = eps[i]};
            CHECK(wss_adapt_codes(o->adapt, &p, codes) == 0, "codes");
            char what[128];
            snprintf(what, sizeof what, "%s %s eps %.2f level %d", o->name,
                     crit == WSS_ADAPT_DETAIL ? "detail" : "curvature", eps[i], level);
            int64_t nf;
            int8_t *vlevel;
            int32_t *tri = select_checked(o, level, codes, 0, what, &nf, &vlevel);
            CHECK(nf >= prev, "%s: fewer triangles than at a lower eps_t", what);
            prev = nf;
            if (eps[i] == 0.0) {
                CHECK(nf == sr->nbf && memcmp(tri, sr->base_tri, 3 * (size_t)nf * sizeof *tri) == 0,
                      "%s: not the base mesh", what);
            }
            if (eps[i] == 1.0) {
                int32_t *uni = malloc(3 * (size_t)sr->nf[level] * sizeof *uni);
                wss_sr_triangles(sr, level, uni);
                int ok = nf == sr->nf[level];
                if (ok) {
                    canonical(uni, nf), canonical(tri, nf);
                    ok = memcmp(uni, tri, 3 * (size_t)nf * sizeof *tri) == 0;
                }
                CHECK(ok, "%s: not the uniform level (%lld triangles, uniform %lld)", what,
                      (long long)nf, (long long)sr->nf[level]);
                int64_t off = 0;
                for (int32_t v = 0; v < sr->nv[level]; v++)
                    off += vlevel[v] != level;
                CHECK(off == 0, "%s: %lld vertices not drawn at the level", what, (long long)off);
                free(uni);
            }
            free(tri);
            free(vlevel);
        }
    }
    wss_adapt_set_criterion(o->adapt, WSS_ADAPT_CURVATURE);
    free(codes);
}

/* The detail criterion splits first an edge of the base triangle whose
 * finest level holds the largest displacement: one odd vertex of triangle t
 * is moved far off its parents' midpoint (by more than the whole object),
 * and the one edge split at eps_t = 1 / edges must be one of t's. */
static void test_detail_rank(const Obj *o)
{
    WssSemiRegular *sr = o->sr;
    const int32_t t = sr->nbf / 2;
    const int32_t id = wss_sr_vertex(sr, LEVELS, t, 1, 1);
    int32_t *q = sr->pos[LEVELS] + 3 * (size_t)id;
    const int32_t saved = q[0];
    q[0] = saved > 0 ? saved - (1 << 24) : saved + (1 << 24);
    WssAdapt *a = NULL;
    CHECK(wss_adapt_open(sr, &o->lat, LEVELS, &a) == 0, "%s: open", o->name);
    if (a) {
        CHECK(wss_adapt_set_criterion(a, WSS_ADAPT_DETAIL) == 0, "set criterion");
        CHECK(wss_adapt_set_criterion(a, (WssAdaptCriterion)7) != 0, "bad criterion accepted");
        uint8_t *codes = malloc((size_t)sr->nbf);
        WssAdaptParams p = {.level = LEVELS, .eps_t = 1.0 / sr->nbe};
        CHECK(wss_adapt_codes(a, &p, codes) == 0, "codes");
        int split_t = 0, split_all = 0;
        for (int32_t f = 0; f < sr->nbf; f++)
            for (int k = 0; k < 3; k++) {
                const int s = (codes[f] & WSS_ADAPT_SPLIT(k)) != 0;
                split_all += s;
                split_t += s && f == t;
            }
        /* One interior edge: split in its two faces, once in t. */
        CHECK(split_t == 1 && split_all == 2, "%s: detail rank: %d split in t, %d in all",
              o->name, split_t, split_all);
        free(codes);
        wss_adapt_close(a);
    }
    q[0] = saved;
}

/* wss_adapt_build's normals: those of the uniform level each vertex is drawn
 * at, so at eps_t = 1 they are the drawn mesh's own area-weighted normals;
 * in between they are unit vectors close to the drawn mesh's own (at a
 * transition between levels one can lean by tens of degrees, as the coarser
 * level's normal averages a wider neighbourhood; none turns over). */
static void test_build_normals(const Obj *o)
{
    for (int level = 1; level <= LEVELS; level++)
        for (int e = 0; e < 2; e++) {
            WssAdaptParams p = {.level = level, .eps_t = e ? 1.0 : 0.3};
            WssAdaptDrawn dr;
            CHECK(wss_adapt_build(o->adapt, &p, &dr) == 0, "build");
            double *acc = calloc(3 * (size_t)dr.nv, sizeof *acc);
            for (int32_t f = 0; f < dr.nf; f++) {
                const int32_t *t = dr.tri + 3 * f;
                double a[3], b[3];
                for (int k = 0; k < 3; k++)
                    a[k] = dr.pos[3 * t[1] + k] - dr.pos[3 * t[0] + k],
                    b[k] = dr.pos[3 * t[2] + k] - dr.pos[3 * t[0] + k];
                const double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                                     a[0] * b[1] - a[1] * b[0]};
                for (int i = 0; i < 3; i++)
                    for (int k = 0; k < 3; k++)
                        acc[3 * t[i] + k] += c[k];
            }
            double worst_diff = 0, worst_dot = 1, worst_len = 0, mean_dot = 0;
            for (int32_t v = 0; v < dr.nv; v++) {
                const double *q = acc + 3 * v;
                const float *n = dr.normal + 3 * v;
                const double l = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
                const double ln = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
                double d = 0, dot = 0;
                for (int k = 0; k < 3; k++) {
                    d = fmax(d, fabs(q[k] / l - n[k]));
                    dot += q[k] / l * n[k];
                }
                worst_diff = fmax(worst_diff, d);
                worst_dot = fmin(worst_dot, dot);
                mean_dot += dot / dr.nv;
                worst_len = fmax(worst_len, fabs(ln - 1));
            }
            free(acc);
            CHECK(worst_len < 1e-5, "%s level %d: normals not unit (%g)", o->name, level, worst_len);
            if (e)
                CHECK(worst_diff < 1e-4, "%s level %d uniform: normals differ by %g", o->name,
                      level, worst_diff);
            else
                CHECK(worst_dot > 0 && mean_dot > 0.99,
                      "%s level %d eps 0.3: normals off the mesh's: worst dot %g, mean %g",
                      o->name, level, worst_dot, mean_dot);
        }
}

static void eye_at(const Obj *o, double az, double el, double dist, double eye[3])
{
    const double a = az * PI / 180, e = el * PI / 180;
    double diag = 0, c[3];
    for (int k = 0; k < 3; k++) {
        diag += (o->hi[k] - o->lo[k]) * (o->hi[k] - o->lo[k]);
        c[k] = 0.5 * (o->lo[k] + o->hi[k]);
    }
    diag = sqrt(diag);
    eye[0] = c[0] + dist * diag * cos(e) * sin(a);
    eye[1] = c[1] + dist * diag * sin(e);
    eye[2] = c[2] + dist * diag * cos(e) * cos(a);
}

/* View dependence: the kept part is the non-dropped selection's own
 * triangles, and every triangle in a dropped base triangle faces away. */
static void test_view_dependent(const Obj *o)
{
    const WssSemiRegular *sr = o->sr;
    uint8_t *codes = malloc((size_t)sr->nbf), *plain = malloc((size_t)sr->nbf);
    const double views[][3] = {{30, 20, 1.5}, {200, -10, 1.2}, {90, 60, 3.0}};
    int64_t dropped_any = 0;
    for (int level = 1; level <= LEVELS; level += 3)
        for (int v = 0; v < 3; v++) {
            WssAdaptParams p = {.level = level, .eps_t = 0.1, .view_dependent = 1};
            eye_at(o, views[v][0], views[v][1], views[v][2], p.eye);
            CHECK(wss_adapt_codes(o->adapt, &p, codes) == 0, "codes");
            int64_t dropped = 0;
            for (int32_t t = 0; t < sr->nbf; t++) {
                plain[t] = codes[t] & 0x7f;
                dropped += (codes[t] & WSS_ADAPT_DROP) != 0;
            }
            char what[128];
            snprintf(what, sizeof what, "%s view %d level %d", o->name, v, level);
            int64_t nf, nf_all;
            int8_t *vl;
            int32_t *tri = select_checked(o, level, codes, 1, what, &nf, NULL);
            int32_t *all = select_checked(o, level, plain, 0, what, &nf_all, &vl);
            CHECK((dropped > 0) == (nf < nf_all), "%s: %lld dropped, but %lld of %lld kept", what,
                  (long long)dropped, (long long)nf, (long long)nf_all);
            dropped_any += dropped;
            /* Walk both lists base triangle by base triangle. */
            int64_t counts_off = 0, front = 0, i = 0, k = 0;
            const double scale = (double)(1 << WSS_GUARD_BITS) / o->lat.step;
            double eye[3];
            for (int c = 0; c < 3; c++)
                eye[c] = (p.eye[c] - o->lat.origin[c]) * scale;
            for (int32_t t = 0; t < sr->nbf; t++) {
                int64_t n1;
                uint8_t one = plain[t];
                WssSemiRegular view = *sr;
                view.nbf = 1; /* one base triangle's count, from the topology's arrays */
                view.base_tri = sr->base_tri + 3 * t;
                view.face_edge = sr->face_edge + 3 * t;
                wss_adapt_count(&view, level, &one, &n1, NULL);
                if (codes[t] & WSS_ADAPT_DROP) {
                    for (int64_t f = k; f < k + n1; f++) {
                        const int32_t *tr = all + 3 * f;
                        double q[3][3];
                        for (int a = 0; a < 3; a++)
                            for (int c = 0; c < 3; c++)
                                q[a][c] = sr->pos[vl[tr[a]]][3 * (size_t)tr[a] + c];
                        double u[3], w[3], d[3], n[3];
                        for (int c = 0; c < 3; c++)
                            u[c] = q[1][c] - q[0][c], w[c] = q[2][c] - q[0][c],
                            d[c] = eye[c] - q[0][c];
                        n[0] = u[1] * w[2] - u[2] * w[1];
                        n[1] = u[2] * w[0] - u[0] * w[2];
                        n[2] = u[0] * w[1] - u[1] * w[0];
                        front += n[0] * d[0] + n[1] * d[1] + n[2] * d[2] > 0;
                    }
                } else {
                    counts_off += memcmp(tri + 3 * i, all + 3 * k, 3 * (size_t)n1 * sizeof *tri) != 0;
                    i += n1;
                }
                k += n1;
            }
            CHECK(counts_off == 0 && i == nf && k == nf_all,
                  "%s: kept triangles differ from the plain selection", what);
            CHECK(front == 0, "%s: %lld front-facing triangles dropped", what, (long long)front);
            free(tri);
            free(all);
            free(vl);
        }
    CHECK(dropped_any > 0, "%s: no view dropped anything", o->name);
    free(codes);
    free(plain);
}

/* A player's orbit in small steps (half a degree a frame): whatever
 * wss_adapt_build returns (rebuilt, kept by its lag rule or kept without
 * running the criteria), every face of every level 0..level inside a base
 * triangle it dropped faces away from the current eye. */
static void test_build_orbit(const Obj *o)
{
    const WssSemiRegular *sr = o->sr;
    const double scale = (double)(1 << WSS_GUARD_BITS) / o->lat.step;
    for (int level = 2; level <= LEVELS; level += 2) {
        int64_t front = 0, dropped = 0, kept = 0;
        for (int f = 0; f < 120; f++) {
            WssAdaptParams p = {.level = level, .eps_t = 0.2, .view_dependent = 1};
            eye_at(o, 30 + 0.5 * f, 20, 1.5, p.eye);
            WssAdaptDrawn dr;
            CHECK(wss_adapt_build(o->adapt, &p, &dr) == 0, "build");
            kept += !dr.changed;
            double eye[3];
            for (int c = 0; c < 3; c++)
                eye[c] = (p.eye[c] - o->lat.origin[c]) * scale;
            for (int j = 0; j <= level; j++) {
                const int64_t per = (int64_t)1 << (2 * j);
                int32_t *tri = malloc(3 * (size_t)sr->nf[j] * sizeof *tri);
                wss_sr_triangles(sr, j, tri);
                for (int32_t t = 0; t < sr->nbf; t++) {
                    if (!(dr.codes[t] & WSS_ADAPT_DROP))
                        continue;
                    dropped += j == 0;
                    for (int64_t g = t * per; g < (t + 1) * per; g++) {
                        const int32_t *tr = tri + 3 * g;
                        double q[3][3], u[3], w[3], d[3], n[3];
                        for (int a = 0; a < 3; a++)
                            for (int c = 0; c < 3; c++)
                                q[a][c] = sr->pos[j][3 * (size_t)tr[a] + c];
                        for (int c = 0; c < 3; c++)
                            u[c] = q[1][c] - q[0][c], w[c] = q[2][c] - q[0][c],
                            d[c] = eye[c] - q[0][c];
                        n[0] = u[1] * w[2] - u[2] * w[1];
                        n[1] = u[2] * w[0] - u[0] * w[2];
                        n[2] = u[0] * w[1] - u[1] * w[0];
                        front += n[0] * d[0] + n[1] * d[1] + n[2] * d[2] > 0;
                    }
                }
                free(tri);
            }
        }
        CHECK(front == 0, "%s orbit level %d: %lld front-facing faces in dropped patches", o->name,
              level, (long long)front);
        CHECK(dropped > 0 && kept > 0, "%s orbit level %d: %lld dropped, %lld frames kept",
              o->name, level, (long long)dropped, (long long)kept);
    }
}

/* The incremental lister against wss_adapt_options_view, option for option,
 * over a player's views: an orbit in 1-degree steps (few triangles counted
 * again), jumps of 40 degrees, a near eye, a frustum plane sweeping through
 * the object, and a change of criterion between listings. */
static void test_lister(Obj *o)
{
    const WssSemiRegular *sr = o->sr;
    for (int max_level = LEVELS - 1; max_level <= LEVELS; max_level++) {
        WssAdaptLister *l = NULL;
        CHECK(wss_adapt_lister_open(o->adapt, max_level, &l) == 0, "%s: lister", o->name);
        if (!l)
            return;
        static WssAdaptOption a[1024], b[1024];
        int64_t recount_small = 0, small = 0, differ = 0;
        double c[3], diag = 0;
        for (int k = 0; k < 3; k++) {
            c[k] = 0.5 * (o->lo[k] + o->hi[k]);
            diag += (o->hi[k] - o->lo[k]) * (o->hi[k] - o->lo[k]);
        }
        diag = sqrt(diag);
        /* the last level with half the views */
        const int nviews = max_level == LEVELS ? 44 : 22, step = max_level == LEVELS ? 1 : 2;
        for (int f = 0; f < nviews * step; f += step) {
            WssAdaptParams v = {.view_dependent = 1};
            const double az = f < 20 ? 30 + f : f < 30 ? 50 + 40 * (f - 20) : 10 + 6 * f;
            eye_at(o, az, 20 - f, f >= 30 && f < 37 ? 0.6 : 1.5, v.eye);
            if (f >= 37) {
                /* a plane through the object, turning and moving */
                const double t = 0.5 * (f - 37);
                v.nplanes = 1;
                v.plane[0][0] = cos(t), v.plane[0][1] = sin(t), v.plane[0][2] = 0.3;
                v.plane[0][3] = -(v.plane[0][0] * c[0] + v.plane[0][1] * c[1] +
                                  v.plane[0][2] * c[2]) + 0.04 * diag * (f - 40);
            }
            if (f == 24)
                wss_adapt_set_criterion(o->adapt, WSS_ADAPT_DETAIL);
            if (f == 34)
                wss_adapt_set_criterion(o->adapt, WSS_ADAPT_CURVATURE);
            int64_t recounted = -1;
            const int na = wss_adapt_lister_options(l, &v, a, 1024, &recounted);
            const int nb = wss_adapt_options_view(o->adapt, &v, max_level, b, 1024);
            int same = na == nb && na > 0;
            for (int i = 0; i < na && same; i++)
                same = a[i].level == b[i].level && a[i].eps_t == b[i].eps_t &&
                       a[i].view_dependent == 1 && b[i].view_dependent == 1 &&
                       a[i].triangles == b[i].triangles && a[i].vertices == b[i].vertices;
            differ += !same;
            CHECK(same, "%s: level %d view %d: the lister's %d options differ from the %d "
                  "listed from scratch", o->name, max_level, f, na, nb);
            CHECK(f > 0 || recounted == sr->nbf, "%s: first listing counted %lld of %d",
                  o->name, (long long)recounted, (int)sr->nbf);
            if (f > 0 && f < 20)
                recount_small += recounted, small++;
        }
        /* 1-degree steps count again a small share of the base */
        CHECK(small > 0 && recount_small < small * (int64_t)sr->nbf / 4,
              "%s: 1-degree steps counted %lld triangles of %d a step", o->name,
              (long long)(small ? recount_small / small : 0), (int)sr->nbf);
        CHECK(differ == 0, "%s: %lld listings differ", o->name, (long long)differ);
        wss_adapt_lister_close(l);
    }
}

/* (b): positions outside the lattices wss_adapt_needed names are poisoned;
 * the mesh built from them must equal the one from the whole decode. */
static void test_needed(const Obj *o)
{
    const WssSemiRegular *sr = o->sr;
    uint8_t *codes = malloc((size_t)sr->nbf);
    int8_t *need = malloc((size_t)sr->nbf);
    for (int vd = 0; vd < 2; vd++)
        for (int level = 2; level <= LEVELS; level += 2) {
            WssAdaptParams p = {.level = level, .eps_t = 0.15, .view_dependent = vd};
            eye_at(o, 30, 20, 1.5, p.eye);
            wss_adapt_codes(o->adapt, &p, codes);
            int64_t points = 0, nf;
            CHECK(wss_adapt_needed(sr, level, codes, need, &points) == 0, "needed");
            int8_t *vl;
            int32_t *tri = select_checked(o, level, codes, vd, "needed", &nf, &vl);
            WssSemiRegular masked = *sr;
            int32_t *store[WSS_MAX_LEVELS + 1] = {0};
            for (int j = 0; j <= level; j++) {
                store[j] = malloc(3 * (size_t)sr->nv[j] * sizeof(int32_t));
                for (int64_t i = 0; i < 3 * (int64_t)sr->nv[j]; i++)
                    store[j][i] = INT32_MIN;
                for (int32_t t = 0; t < sr->nbf; t++) {
                    if (need[t] < j)
                        continue;
                    const int32_t n = 1 << j;
                    for (int32_t v = 0; v <= n; v++)
                        for (int32_t u = 0; u + v <= n; u++) {
                            const int32_t id = wss_sr_vertex(sr, j, t, u, v);
                            memcpy(store[j] + 3 * (size_t)id, sr->pos[j] + 3 * (size_t)id,
                                   3 * sizeof(int32_t));
                        }
                }
                masked.pos[j] = store[j];
            }
            int64_t poisoned = 0;
            for (int64_t i = 0; i < 3 * nf; i++)
                poisoned += masked.pos[vl[tri[i]]][3 * (size_t)tri[i]] == INT32_MIN;
            CHECK(poisoned == 0, "level %d vd %d: %lld corners read outside the needed lattices",
                  level, vd, (long long)poisoned);
            WssMesh a = {0}, b = {0};
            CHECK(wss_adapt_mesh(sr, &o->lat, level, tri, nf, vl, &a, NULL) == 0, "mesh a");
            CHECK(wss_adapt_mesh(&masked, &o->lat, level, tri, nf, vl, &b, NULL) == 0, "mesh b");
            /* The player's one call gives the same mesh in floats as the
             * reference path from the codes it used (with view dependence
             * those drop with a wider margin, WSS_ADAPT_LAG_ANGLE). */
            WssAdaptDrawn dr;
            CHECK(wss_adapt_build(o->adapt, &p, &dr) == 0, "build");
            int64_t nfr = 0;
            int8_t *vr;
            int32_t *tr = select_checked(o, level, dr.codes, vd, "build", &nfr, &vr);
            WssMesh c = {0};
            CHECK(wss_adapt_mesh(sr, &o->lat, level, tr, nfr, vr, &c, NULL) == 0, "mesh c");
            int same = dr.nv == c.nv && dr.nf == c.nf &&
                       memcmp(dr.tri, c.tri, 3 * (size_t)c.nf * sizeof *c.tri) == 0;
            for (int64_t i = 0; same && i < 3 * (int64_t)c.nv; i++)
                same = dr.pos[i] == (float)c.pos[i];
            wss_mesh_free(&c);
            free(tr);
            free(vr);
            CHECK(same, "%s level %d vd %d: wss_adapt_build differs from wss_adapt_mesh", o->name,
                  level, vd);
            CHECK(a.nv == b.nv && a.nf == b.nf &&
                      memcmp(a.pos, b.pos, 3 * (size_t)a.nv * sizeof *a.pos) == 0 &&
                      memcmp(a.tri, b.tri, 3 * (size_t)a.nf * sizeof *a.tri) == 0,
                  "%s level %d vd %d: selections (a) and (b) differ", o->name, level, vd);
            int64_t uniform = 0;
            for (int32_t t = 0; t < sr->nbf; t++)
                uniform += ((int64_t)(1 << level) + 1) * ((1 << level) + 2) / 2;
            CHECK(points < uniform, "%s: the needed lattices are not smaller than uniform",
                  o->name);
            wss_mesh_free(&a), wss_mesh_free(&b);
            for (int j = 0; j <= level; j++)
                free(store[j]);
            free(tri);
            free(vl);
        }
    free(codes);
    free(need);
}

/* Figure 11's cases and Figure 13's inheritance on one triangle. */
static void test_codes(void)
{
    /* One split edge (edge 0, corners 0 and 1): the children along it and the
     * inner one (1011), and the children along the edge inherit 1011. */
    const unsigned one = WSS_ADAPT_HOT(0) | WSS_ADAPT_HOT(1) | WSS_ADAPT_SPLIT(0);
    CHECK(wss_adapt_code4(one) == 0xb, "one split edge: code %x", wss_adapt_code4(one));
    CHECK(wss_adapt_code4(wss_adapt_child_code(one, 0)) == 0xb, "corner child 0 inherits 1011");
    CHECK(wss_adapt_code4(wss_adapt_child_code(one, 1)) == 0xb, "corner child 1 inherits 1011");
    /* The inner child touches the edge at its corner 0 (the edge's midpoint) only. */
    CHECK(wss_adapt_code4(wss_adapt_child_code(one, 3)) == 0x1, "inner child: code %x",
          wss_adapt_code4(wss_adapt_child_code(one, 3)));
    CHECK(wss_adapt_code4(wss_adapt_child_code(one, 2)) == 0, "far corner child is drawn whole");
    /* A corner on a split edge elsewhere: that corner's child only (Figure 11.2). */
    CHECK(wss_adapt_code4(WSS_ADAPT_HOT(2)) == 0x4, "one hot corner");
    CHECK(wss_adapt_code4(wss_adapt_child_code(WSS_ADAPT_HOT(2), 2)) == 0x4, "corner inherits");
    /* All edges split: 1111, inherited by every child. */
    const unsigned all = 0x3f;
    CHECK(wss_adapt_code4(all) == 0xf, "all split");
    for (int i = 0; i < 4; i++)
        CHECK(wss_adapt_child_code(all, i) == all, "child %d of 1111", i);
    CHECK(wss_adapt_code4(0) == 0, "nothing split");
}

static void run(const char *name, const WssMesh *m)
{
    Obj o;
    if (obj_make(&o, name, m) == 0) {
        test_random_edges(&o);
        test_criteria(&o, WSS_ADAPT_CURVATURE);
        test_criteria(&o, WSS_ADAPT_DETAIL);
        test_detail_rank(&o);
        test_build_normals(&o);
        test_build_orbit(&o);
        test_view_dependent(&o);
        test_needed(&o);
        test_lister(&o);
        /* The options list is sorted, ends at the uniform level, has eps_t = 1 there. */
        WssAdaptOption opts[1024];
        double eye[3];
        eye_at(&o, 30, 20, 1.5, eye);
        const int n = wss_adapt_options(o.adapt, eye, LEVELS, opts, 1024);
        CHECK(n > 0, "%s: options %d", name, n);
        int sorted = 1, uniform = 0;
        for (int i = 1; i < n; i++)
            sorted &= opts[i].triangles >= opts[i - 1].triangles;
        for (int i = 0; i < n; i++)
            uniform |= !opts[i].view_dependent && opts[i].level == LEVELS &&
                       opts[i].triangles == o.sr->nf[LEVELS] && opts[i].eps_t == 1.0;
        CHECK(sorted && uniform, "%s: options not sorted or no uniform option", name);
    }
    obj_free(&o);
}

int main(void)
{
    test_codes();
    const WssShape shapes[] = {WSS_SHAPE_SPHERE, WSS_SHAPE_TORUS, WSS_SHAPE_GENUS3};
    for (size_t s = 0; s < sizeof shapes / sizeof shapes[0]; s++) {
        WssMesh m = {0};
        CHECK(wss_shape_make(shapes[s], 160, &m) == 0, "shape");
        run(wss_shape_name(shapes[s]), &m);
        wss_mesh_free(&m);
    }
    char path[4096], err[256];
    if (wss_testdata_mesh("elephant.off", path, sizeof path) == 0) {
        WssMesh in = {0}, base = {0};
        if (wss_mesh_read(path, &in, err, sizeof err) == 0 &&
            wss_decimate(&in, 200, &base, err, sizeof err) == 0)
            run("elephant base", &base);
        else
            CHECK(0, "elephant: %s", err);
        wss_mesh_free(&in), wss_mesh_free(&base);
    } else {
        fprintf(stderr, "elephant.off not found: the real-mesh case is skipped\n");
    }
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    return failures ? 1 : 0;
}
