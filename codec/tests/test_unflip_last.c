/* The finest level's last repair (wss_remesh_unflip_last, remesh_unflip.c).
 * First on a thin part: a flattened icosphere (two sheets 1/10 of its radius
 * apart at the middle) remeshed over a flattened icosahedron at level 2, all
 * targets on the original. Checked: a clean level is left as it is (nothing
 * moved, the targets unchanged); one vertex of the top sheet planted on the
 * bottom sheet, beyond a neighbour, folds its ring, and the repair takes
 * every flipped triangle away, moving only that vertex and its ring and
 * keeping every target on the original; a second run gives the same
 * targets. Then at a corner where three sheets meet (corner_case below): the
 * flat chart of the original there (remesh_chart.c) and a fold no vertex
 * alone can undo, which the chart's layout of the disk around it does. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "../remesh.h"
#include "../remesh_chart.h"
#include "../surface.h"
#include "wss_codec.h"

#define SQUASH 0.05 /* z scale of the sphere: a thin part */
#define LEVELS 2

static void squash(double *p)
{
    p[2] *= SQUASH;
}

/* The point of the original nearest p on the faces facing the ellipsoid's
 * normal at p (its own sheet). */
static int place(const WssSurface *s, const double *p, double *out, int32_t *face)
{
    const double n[3] = {p[0], p[1], p[2] / (SQUASH * SQUASH)};
    WssSurfaceFilter flt = {n, 0.3 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), NULL, 0, NULL, 0};
    WssSurfaceHit h;
    if (wss_surface_closest(s, p, INFINITY, &flt, &h) != 1)
        return 0;
    memcpy(out, h.p, sizeof h.p);
    *face = h.face;
    return 1;
}

/* The farthest of the nv points pts from the original. */
static double farthest_off(const WssSurface *s, const double *pts, int32_t nv)
{
    double far = 0.0;
    for (int32_t v = 0; v < nv; v++) {
        WssSurfaceHit h;
        if (wss_surface_closest(s, pts + 3 * (int64_t)v, INFINITY, NULL, &h) == 1)
            far = fmax(far, h.dist);
    }
    return far;
}

/* Deterministic: the last repair run again on again and face2 (copies of
 * the first run's input) gives the first run's target and face. */
static void check_rerun(const WssSurface *s, const WssSemiRegular *sr, int levels, double *again, int32_t *face2,
                        uint8_t *moved, const double *target, const int32_t *face, const char *what)
{
    const int32_t nv = sr->nv[levels];
    memset(moved, 0, (size_t)nv);
    int64_t left = -1;
    wss_remesh_unflip_last(s, sr, levels, again, NULL, NULL, again, face2, moved, &left);
    CHECK(!memcmp(again, target, 3 * (size_t)nv * sizeof *again) && !memcmp(face2, face, (size_t)nv * sizeof *face2),
          "%s: a second run gives the same targets", what);
}

/* A cube (12 faces) remeshed at level 3 over itself, every target on the
 * original. The chart around a corner of the cube spans three right angles
 * and maps points of its faces there and back. The first two rings of that
 * corner at level 3 reflected in the chart (each vertex at the mirror image
 * of its place across the chart's first axis) reverse the fan around the
 * corner: its triangles face inwards, and no vertex moved alone
 * turns a reversed fan back (without the chart's layout one flipped
 * triangle is left). The last repair must leave no flipped triangle, with
 * every target on the original, moving only vertices within a few ring
 * steps of the corner. */
#define CORNER_LEVELS 3
#define CORNER_RINGS 2
static void corner_case(void)
{
    WssMesh cube = {0};
    WssSurface *s = NULL;
    WssSemiRegular *sr = NULL;
    char err[256] = "";
    CHECK(wss_shape_make(WSS_SHAPE_BOX, 12, &cube) == 0 && cube.nf == 12, "cube");
    CHECK(failures || wss_surface_create(&cube, &s) == 0, "cube surface");
    CHECK(failures || wss_sr_create(cube.tri, cube.nf, cube.nv, CORNER_LEVELS, &sr, err, sizeof err) == 0,
          "cube sr: %s", err);
    if (failures)
        return;
    const int32_t c = 0; /* a corner of the cube, and of the base */
    WssCornerChart ch;
    CHECK(wss_chart_init(s, c, &ch) == 1, "a chart at the corner");
    CHECK(fabs(ch.total - 1.5 * 3.14159265358979323846) < 1e-12, "three right angles at the corner (%.15g)",
          ch.total);
    for (int i = 0; i < ch.n; i++) {
        /* A point inside each face of the fan, there and back. */
        const int32_t *t = cube.tri + 3 * (int64_t)ch.face[i];
        double p[3], uv[2], back[3];
        int32_t f = -1;
        for (int k = 0; k < 3; k++)
            p[k] = 0.6 * cube.pos[3 * (int64_t)t[0] + k] + 0.25 * cube.pos[3 * (int64_t)t[1] + k] +
                   0.15 * cube.pos[3 * (int64_t)t[2] + k];
        CHECK(wss_chart_map(&ch, p, 1e-12, uv) == 1, "face %d's point on the chart", ch.face[i]);
        wss_chart_unmap(&ch, uv, back, &f);
        CHECK(f == ch.face[i] && sqrt((back[0] - p[0]) * (back[0] - p[0]) + (back[1] - p[1]) * (back[1] - p[1]) +
                                      (back[2] - p[2]) * (back[2] - p[2])) < 1e-12,
              "face %d's point back from the chart (face %d)", ch.face[i], f);
    }
    const double far[3] = {5.0, 5.0, 5.0};
    double uv0[2];
    CHECK(wss_chart_map(&ch, far, 1e-6, uv0) == 0, "a point off the fan is not on the chart");

    const int32_t nv = sr->nv[CORNER_LEVELS];
    const int64_t ntri = sr->nf[CORNER_LEVELS];
    double *target = malloc(3 * (size_t)nv * sizeof *target), *again = malloc(3 * (size_t)nv * sizeof *again);
    double *start = malloc(3 * (size_t)nv * sizeof *start);
    int32_t *face = malloc((size_t)nv * sizeof *face), *face2 = malloc((size_t)nv * sizeof *face2);
    int32_t *tri = malloc(3 * (size_t)ntri * sizeof *tri);
    uint8_t *moved = calloc((size_t)nv, 1);
    if (!target || !again || !start || !face || !face2 || !tri || !moved) {
        CHECK(0, "memory");
        return;
    }
    /* Level by level: each new vertex at its parent edge's midpoint (on a
     * face of the cube: every edge of the levels lies in one base face). */
    memcpy(target, cube.pos, 3 * (size_t)cube.nv * sizeof *target);
    for (int j = 0; j < CORNER_LEVELS; j++)
        for (int32_t id = sr->nv[j]; id < sr->nv[j + 1]; id++) {
            int32_t ab[2];
            CHECK(wss_sr_parent_edge(sr, j, id, ab) == 0, "parent edge of %d", id);
            for (int k = 0; k < 3; k++)
                target[3 * (int64_t)id + k] = 0.5 * (target[3 * (int64_t)ab[0] + k] + target[3 * (int64_t)ab[1] + k]);
        }
    for (int32_t v = 0; v < nv; v++) {
        WssSurfaceHit h;
        CHECK(wss_surface_closest(s, target + 3 * (int64_t)v, INFINITY, NULL, &h) == 1 && h.dist < 1e-12,
              "vertex %d on the cube", v);
        face[v] = h.face;
    }
    wss_sr_triangles(sr, CORNER_LEVELS, tri);
    CHECK(wss_remesh_count_flips(s, tri, ntri, target, NULL) == 0, "the remeshed cube has no flip");
    memcpy(start, target, 3 * (size_t)nv * sizeof *start);

    /* The corner's first two rings, reflected in the chart. */
    uint8_t *ring = calloc((size_t)nv, 1);
    if (!ring) {
        CHECK(0, "memory");
        return;
    }
    ring[c] = 1;
    for (int r = 1; r <= CORNER_RINGS; r++)
        for (int64_t t = 0; t < ntri; t++) {
            int in = 0;
            for (int k = 0; k < 3; k++)
                in |= ring[tri[3 * t + k]] == r;
            for (int k = 0; k < 3 && in; k++)
                if (!ring[tri[3 * t + k]])
                    ring[tri[3 * t + k]] = (uint8_t)(r + 1);
        }
    int nring = 0;
    for (int32_t v = 0; v < nv; v++) {
        if (ring[v] < 2)
            continue;
        double uv[2], p[3];
        CHECK(wss_chart_map(&ch, target + 3 * (int64_t)v, 1e-12, uv) == 1, "ring vertex %d on the chart", v);
        uv[1] = -uv[1];
        wss_chart_unmap(&ch, uv, p, &face[v]);
        memcpy(target + 3 * (int64_t)v, p, sizeof p);
        nring++;
    }
    free(ring);
    const int64_t folded = wss_remesh_count_flips(s, tri, ntri, target, NULL);
    CHECK(nring >= 3 && folded >= 3, "the reflected ring (%d vertices) reverses the fan (%lld flipped)", nring,
          (long long)folded);

    memcpy(again, target, 3 * (size_t)nv * sizeof *again);
    memcpy(face2, face, (size_t)nv * sizeof *face2);
    int64_t left = -1;
    const int64_t n = wss_remesh_unflip_last(s, sr, CORNER_LEVELS, target, NULL, NULL, target, face, moved, &left);
    const int64_t after = wss_remesh_count_flips(s, tri, ntri, target, NULL);
    printf("cube corner, level %d: reflected ring of %d: %lld flipped, after the last repair %lld (%lld moved)\n",
           CORNER_LEVELS, nring, (long long)folded, (long long)after, (long long)n);
    CHECK(after == 0 && left == 0, "%lld flipped triangles left at the corner (reported %lld)", (long long)after,
          (long long)left);
    /* Near the corner only: a ring step is 2 / 2^levels. */
    const double step = 2.0 / (1 << CORNER_LEVELS);
    double farthest = 0.0;
    for (int32_t v = 0; v < nv; v++) {
        const double *p = start + 3 * (int64_t)v, *o = cube.pos + 3 * (int64_t)c;
        if (moved[v])
            farthest = fmax(farthest, sqrt((p[0] - o[0]) * (p[0] - o[0]) + (p[1] - o[1]) * (p[1] - o[1]) +
                                           (p[2] - o[2]) * (p[2] - o[2])));
    }
    CHECK(farthest <= (CORNER_RINGS + 4) * step * sqrt(2.0) + 1e-12, "the moved vertices stay near the corner (%g)",
          farthest);
    const double off = farthest_off(s, target, nv);
    CHECK(off < 1e-9, "every target on the cube (farthest %g)", off);
    check_rerun(s, sr, CORNER_LEVELS, again, face2, moved, target, face, "cube corner");
    free(target), free(again), free(start), free(face), free(face2), free(tri), free(moved);
    wss_sr_free(sr);
    wss_surface_free(s);
    wss_mesh_free(&cube);
}

int main(void)
{
    WssMesh orig = {0}, base = {0};
    WssSurface *s = NULL;
    WssSemiRegular *sr = NULL;
    char err[256] = "";
    CHECK(wss_shape_make(WSS_SHAPE_SPHERE, 1280, &orig) == 0 && wss_shape_make(WSS_SHAPE_SPHERE, 20, &base) == 0,
          "shapes");
    if (failures)
        return 1;
    for (int32_t v = 0; v < orig.nv; v++)
        squash(orig.pos + 3 * (int64_t)v);
    CHECK(wss_surface_create(&orig, &s) == 0, "surface");
    CHECK(wss_sr_create(base.tri, base.nf, base.nv, LEVELS, &sr, err, sizeof err) == 0, "sr: %s", err);
    if (failures)
        return 1;
    /* Level by level on the unit sphere (edge midpoints pushed out to it),
     * then squashed and placed on the original's sheet. */
    const int32_t nv = sr->nv[LEVELS];
    const int64_t ntri = sr->nf[LEVELS];
    double *unit = calloc(3 * (size_t)nv, sizeof *unit), *target = malloc(3 * (size_t)nv * sizeof *target);
    double *again = malloc(3 * (size_t)nv * sizeof *again);
    int32_t *face = malloc((size_t)nv * sizeof *face), *face2 = malloc((size_t)nv * sizeof *face2);
    int32_t *tri = malloc(3 * (size_t)ntri * sizeof *tri);
    uint8_t *moved = calloc((size_t)nv, 1);
    if (!unit || !target || !again || !face || !face2 || !tri || !moved)
        return 1;
    for (int32_t v = 0; v < base.nv; v++) {
        const double *p = base.pos + 3 * (int64_t)v;
        const double r = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        for (int k = 0; k < 3; k++)
            unit[3 * (int64_t)v + k] = p[k] / r;
    }
    for (int j = 0; j < LEVELS; j++)
        for (int32_t id = sr->nv[j]; id < sr->nv[j + 1]; id++) {
            int32_t ab[2];
            CHECK(wss_sr_parent_edge(sr, j, id, ab) == 0, "parent edge of %d", id);
            double m[3], r = 0.0;
            for (int k = 0; k < 3; k++)
                m[k] = unit[3 * (int64_t)ab[0] + k] + unit[3 * (int64_t)ab[1] + k], r += m[k] * m[k];
            for (int k = 0; k < 3; k++)
                unit[3 * (int64_t)id + k] = m[k] / sqrt(r);
        }
    for (int32_t v = 0; v < nv; v++) {
        double p[3];
        memcpy(p, unit + 3 * (int64_t)v, sizeof p);
        squash(p);
        CHECK(place(s, p, target + 3 * (int64_t)v, face + v), "vertex %d placed", v);
    }
    wss_sr_triangles(sr, LEVELS, tri);
    CHECK(wss_remesh_count_flips(s, tri, ntri, target, NULL) == 0, "the remeshed thin part has no flip");

    /* A clean level: nothing moves. */
    memcpy(again, target, 3 * (size_t)nv * sizeof *again);
    int64_t left = -1;
    int64_t n = wss_remesh_unflip_last(s, sr, LEVELS, again, NULL, NULL, again, face, moved, &left);
    CHECK(n == 0 && left == 0 && !memcmp(again, target, 3 * (size_t)nv * sizeof *again),
          "clean level: %lld moved, %lld left", (long long)n, (long long)left);

    /* The odd vertex of the top sheet nearest its middle, planted on the
     * bottom sheet beyond its first neighbour (the reflection of its place
     * across that neighbour's, mirrored to z < 0). */
    int32_t v = -1;
    for (int32_t id = sr->nv[LEVELS - 1]; id < nv; id++) {
        const double *u = unit + 3 * (int64_t)id;
        if (u[2] > 0.0 && (v < 0 || u[0] * u[0] + u[1] * u[1] < unit[3 * (int64_t)v] * unit[3 * (int64_t)v] +
                                                               unit[3 * (int64_t)v + 1] * unit[3 * (int64_t)v + 1]))
            v = id;
    }
    int32_t nb = -1;
    for (int64_t t = 0; t < ntri && nb < 0; t++)
        for (int k = 0; k < 3; k++)
            if (tri[3 * t + k] == v)
                nb = tri[3 * t + (k + 1) % 3];
    CHECK(v >= 0 && nb >= 0, "a vertex to plant");
    if (failures)
        return 1;
    double q[3];
    for (int k = 0; k < 3; k++)
        q[k] = 2.0 * unit[3 * (int64_t)nb + k] - unit[3 * (int64_t)v + k];
    q[2] = -fabs(q[2]);
    squash(q);
    CHECK(place(s, q, target + 3 * (int64_t)v, face + v), "planted vertex placed");
    const int64_t planted = wss_remesh_count_flips(s, tri, ntri, target, NULL);
    CHECK(planted > 0, "the planted vertex folds its ring (%lld flipped)", (long long)planted);

    memcpy(again, target, 3 * (size_t)nv * sizeof *again);
    memcpy(face2, face, (size_t)nv * sizeof *face2);
    memset(moved, 0, (size_t)nv);
    n = wss_remesh_unflip_last(s, sr, LEVELS, target, NULL, NULL, target, face, moved, &left);
    const int64_t after = wss_remesh_count_flips(s, tri, ntri, target, NULL);
    printf("thin part, level %d: planted vertex %d: %lld flipped, after the last repair %lld (%lld moved), "
           "vertex at z %.4f\n",
           LEVELS, v, (long long)planted, (long long)after, (long long)n, target[3 * (int64_t)v + 2]);
    CHECK(n > 0, "the repair moves a vertex (%lld moved)", (long long)n);
    CHECK(after == 0 && left == 0, "%lld flipped triangles left (reported %lld)", (long long)after,
          (long long)left);
    /* Only the fold's vertices move: the planted one and its ring. */
    for (int32_t u = 0; u < nv; u++) {
        int near = u == v;
        for (int64_t t = 0; t < ntri && !near && moved[u]; t++)
            near = (tri[3 * t] == v || tri[3 * t + 1] == v || tri[3 * t + 2] == v) &&
                   (tri[3 * t] == u || tri[3 * t + 1] == u || tri[3 * t + 2] == u);
        CHECK(!moved[u] || near, "vertex %d moved, away from the fold", u);
    }
    const double far = farthest_off(s, target, nv);
    CHECK(far < 1e-9, "every target on the original (farthest %g)", far);
    check_rerun(s, sr, LEVELS, again, face2, moved, target, face, "thin part");

    free(unit), free(target), free(again), free(face), free(face2), free(tri), free(moved);
    wss_sr_free(sr);
    wss_surface_free(s);
    wss_mesh_free(&orig);
    wss_mesh_free(&base);
    corner_case();
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    else
        printf("unflip_last: all checks passed\n");
    return failures != 0;
}
