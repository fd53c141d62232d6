/* The error a selection removes (codec/wss_adapt.h, wss_adapt_errors_*): on
 * a square sheet whose right half carries decoded details (bumps added to
 * every level) and whose left half is flat, the non-uniform selection that
 * refines the bumpy half to level 4 costs fewer triangles than uniform
 * level 4 and more than uniform level 3 (so uniform level 3 is what uniform
 * subdivision offers within its cost), removes more error than uniform level
 * 3 by the tabulated measure, and is measured closer (symmetric RMS and mean
 * distance, wss_distance) to the finest level; the selection that
 * refines the flat half instead is worse on both, so the measure ranks the
 * options as the measured error does. Also: uniform codes remove exactly the
 * tabulated uniform sums, the base mesh removes nothing, shares lie in [0, 1]. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "wss_adapt.h"
#include "wss_codec.h"

#define LEVELS 4
#define N 6 /* base squares per side: 72 base triangles */

/* A flat N x N sheet over [0, 1]^2 in the plane z = 0. */
static int make_sheet(WssMesh *m)
{
    int rc = wss_mesh_alloc(m, (N + 1) * (N + 1), 2 * N * N);
    if (rc)
        return rc;
    for (int j = 0; j <= N; j++)
        for (int i = 0; i <= N; i++) {
            double *p = m->pos + 3 * (j * (N + 1) + i);
            p[0] = (double)i / N, p[1] = (double)j / N, p[2] = 0;
        }
    int32_t *t = m->tri;
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++) {
            const int32_t a = j * (N + 1) + i, b = a + 1, c = a + N + 1, d = c + 1;
            t[0] = a, t[1] = b, t[2] = d, t[3] = a, t[4] = d, t[5] = c;
            t += 6;
        }
    return 0;
}

/* World x of level-j vertex id. */
static double world_x(const WssSemiRegular *sr, const WssLattice *lat, int j, int32_t id)
{
    double p[3];
    wss_lattice_point(lat, sr->pos[j] + 3 * (size_t)id, p);
    return p[0];
}

/* Loop prediction of every level, with a detail on the new vertices of the
 * right half (x > 0.5): a deterministic bump along z, halving per level as
 * a smooth surface's details do. */
static void synthesise(WssSemiRegular *sr, const WssLattice *lat)
{
    const double unit = lat->step / (double)(1 << WSS_GUARD_BITS);
    for (int j = 0; j < LEVELS; j++) {
        CHECK(wss_loop_predict(sr, j) == 0, "predict %d", j);
        const double amp = 0.04 * ldexp(1.0, -j);
        for (int32_t id = sr->nv[j]; id < sr->nv[j + 1]; id++) {
            if (world_x(sr, lat, j + 1, id) <= 0.5 + 1e-9)
                continue;
            const double bump = amp * sin(12.9898 * id + 4.1414 * j);
            sr->pos[j + 1][3 * (size_t)id + 2] += (int32_t)lround(bump / unit);
        }
    }
}

/* Codes splitting the base edges with a face on one side of x = 0.5 (side 1:
 * the right, bumpy half; 0: the left, flat half; -1: every edge). */
static void codes_for_side(const WssSemiRegular *sr, const WssLattice *lat, int side,
                           uint8_t *codes)
{
    uint8_t *split = calloc((size_t)sr->nbe, 1);
    for (int32_t e = 0; e < sr->nbe && split; e++) {
        int ok = side < 0;
        for (int k = 0; k < 2; k++) {
            const int32_t f = sr->edge_face[2 * e + k];
            if (f < 0)
                continue;
            double cx = 0;
            for (int c = 0; c < 3; c++)
                cx += world_x(sr, lat, 0, sr->base_tri[3 * f + c]) / 3;
            ok |= (cx > 0.5) == (side == 1);
        }
        split[e] = (uint8_t)ok;
    }
    CHECK(split && wss_adapt_codes_from_edges(sr, split, NULL, codes) == 0, "codes");
    free(split);
}

/* The drawn mesh of codes at level L and its distance to the finest level. */
static int measured(const WssSemiRegular *sr, const WssLattice *lat, const WssMesh *fine,
                    const uint8_t *codes, int L, int64_t *tris, WssDistance *d)
{
    int64_t nf = 0;
    CHECK(wss_adapt_count(sr, L, codes, &nf, NULL) == 0, "count");
    int32_t *tri = malloc(3 * (size_t)(nf + 1) * sizeof *tri);
    int8_t *vl = malloc((size_t)sr->nv[L]);
    int64_t got = 0;
    int rc = tri && vl ? wss_adapt_select(sr, L, codes, tri, nf, &got, vl) : WSS_ERR_NOMEM;
    WssMesh m = {0};
    if (!rc)
        rc = wss_adapt_mesh(sr, lat, L, tri, got, vl, &m, NULL);
    char err[256] = "";
    if (!rc)
        rc = wss_distance(fine, &m, 200000, d, err, sizeof err);
    if (rc)
        fprintf(stderr, "measuring level %d: %s %s\n", L, wss_strerror(rc), err);
    *tris = got;
    wss_mesh_free(&m);
    free(tri), free(vl);
    return rc;
}

int main(void)
{
    WssMesh base = {0};
    CHECK(make_sheet(&base) == 0, "sheet");
    WssLattice lat;
    wss_lattice_fit(&base, 16, &lat);
    WssSemiRegular *sr = NULL;
    char err[256] = "";
    int rc = wss_sr_create(base.tri, base.nf, base.nv, LEVELS, &sr, err, sizeof err);
    CHECK(rc == 0, "wss_sr_create: %s", err);
    if (rc)
        return 1;
    int32_t *q = malloc(3 * (size_t)base.nv * sizeof *q);
    for (int32_t v = 0; v < base.nv; v++)
        wss_lattice_quantise(&lat, base.pos + 3 * v, q + 3 * v);
    wss_sr_set_base(sr, q);
    free(q);
    synthesise(sr, &lat);

    WssAdaptErrors e;
    CHECK(wss_adapt_errors_build(sr, &lat, LEVELS, &e) == 0, "errors build");
    CHECK(e.nbf == sr->nbf && e.level == LEVELS && fabs(e.area - 1.0) < 0.02,
          "errors: nbf %d level %d area %g (the sheet's 1)", e.nbf, e.level, e.area);
    int shares_ok = 1;
    for (size_t i = 0; i < (size_t)(LEVELS + 1) * 64 * (LEVELS + 1); i++)
        shares_ok &= e.share[i] >= 0 && e.share[i] <= 1;
    CHECK(shares_ok, "a share outside [0, 1]");

    uint8_t *all = malloc((size_t)sr->nbf), *none = calloc((size_t)sr->nbf, 1);
    uint8_t *bumpy = malloc((size_t)sr->nbf), *flat = malloc((size_t)sr->nbf);
    codes_for_side(sr, &lat, -1, all);
    codes_for_side(sr, &lat, 1, bumpy);
    codes_for_side(sr, &lat, 0, flat);
    for (int k = 0; k <= LEVELS; k++) {
        const double r = wss_adapt_errors_removed(&e, k, all);
        CHECK(fabs(r - e.uniform[k]) <= 1e-9 * (e.uniform[LEVELS] + 1e-30),
              "uniform level %d removes %g, tabulated %g", k, r, e.uniform[k]);
        CHECK(wss_adapt_errors_removed(&e, k, none) == 0, "the base mesh removes error at %d", k);
        if (k > 0)
            CHECK(e.uniform[k] > e.uniform[k - 1], "uniform level %d removes no more than %d", k,
                  k - 1);
    }

    WssMesh fine = {0};
    CHECK(wss_sr_to_mesh(sr, &lat, LEVELS, 0, &fine) == 0, "finest mesh");
    int64_t t_u3 = 0, t_u4 = 0, t_b = 0, t_f = 0;
    WssDistance d_u3, d_b, d_f, d_u4;
    rc = measured(sr, &lat, &fine, all, LEVELS - 1, &t_u3, &d_u3);
    rc = rc ? rc : measured(sr, &lat, &fine, all, LEVELS, &t_u4, &d_u4);
    rc = rc ? rc : measured(sr, &lat, &fine, bumpy, LEVELS, &t_b, &d_b);
    rc = rc ? rc : measured(sr, &lat, &fine, flat, LEVELS, &t_f, &d_f);
    const double q_u3 = e.uniform[LEVELS - 1], q_b = wss_adapt_errors_removed(&e, LEVELS, bumpy),
                 q_f = wss_adapt_errors_removed(&e, LEVELS, flat);
    if (rc == WSS_ERR_UNSUPPORTED) {
        fprintf(stderr, "no distance metric in this build (Embree): the measured part is skipped\n");
    } else {
        CHECK(rc == 0, "measuring the selections");
        printf("uniform 3: %lld triangles, removed %.4g, rms %.4g, hausdorff %.4g\n",
               (long long)t_u3, q_u3, d_u3.rms, d_u3.hausdorff);
        printf("bumpy half at 4: %lld triangles, removed %.4g, rms %.4g, hausdorff %.4g\n",
               (long long)t_b, q_b, d_b.rms, d_b.hausdorff);
        printf("flat half at 4: %lld triangles, removed %.4g, rms %.4g, hausdorff %.4g\n",
               (long long)t_f, q_f, d_f.rms, d_f.hausdorff);
        printf("uniform 4: %lld triangles, rms %.4g\n", (long long)t_u4, d_u4.rms);
        /* Equal cost: uniform level 3 is the best uniform option within the
         * non-uniform one's triangles, and both non-uniform ones cost alike. */
        CHECK(t_u3 <= t_b && t_b < t_u4 && t_u3 <= t_f && t_f < t_u4,
              "counts: uniform 3 %lld, bumpy %lld, flat %lld, uniform 4 %lld", (long long)t_u3,
              (long long)t_b, (long long)t_f, (long long)t_u4);
        CHECK(q_b > q_u3, "the bumpy half's option removes %g, uniform level 3 %g", q_b, q_u3);
        /* RMS and mean, not Hausdorff: the largest distance of a mixed
         * selection sits in its transition, where a triangle of a coarse
         * level uses a vertex at that level's position, which the finer
         * levels' smoothing has since moved by about a detail's size. */
        CHECK(d_b.rms < d_u3.rms && d_b.mean < d_u3.mean,
              "measured: bumpy half rms %g mean %g, uniform 3 rms %g mean %g", d_b.rms, d_b.mean,
              d_u3.rms, d_u3.mean);
        CHECK(q_f < q_b && d_f.rms > d_b.rms, "flat half: removed %g rms %g against %g %g", q_f,
              d_f.rms, q_b, d_b.rms);
        CHECK(q_f < q_u3 && d_f.rms > d_u3.rms,
              "flat half: removed %g rms %g, uniform 3 %g %g", q_f, d_f.rms, q_u3, d_u3.rms);
    }
    CHECK(wss_adapt_errors_build(NULL, &lat, 1, &e) != 0, "NULL mesh accepted");
    CHECK(wss_adapt_errors_removed(NULL, 1, all) == 0, "NULL table");

    wss_mesh_free(&fine);
    free(all), free(none), free(bumpy), free(flat);
    wss_adapt_errors_free(&e);
    wss_sr_free(sr);
    wss_mesh_free(&base);
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    return failures ? 1 : 0;
}
