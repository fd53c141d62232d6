/* The base-mesh estimator where an object crosses the near plane: with the
 * mesh drawn given (draw_pos, draw_tri), the base triangles near the plane
 * are counted on their children in it (control/estimate.c), against the
 * renderer's counters on that mesh. Procedural shapes and, when the mesh
 * cache is there, clip-sweep's knot, Loop-subdivided to level 3, moved
 * through the near plane and past the eye (0.85 to 1.15 diagonals towards the
 * camera of view AZ,15,1) in steps of 0.02 diagonal as in clip-sweep (whose
 * frames there the base mesh priced at four to eight times the pixels drawn);
 * eight azimuths (four for the knot), both profiles, with the default margin
 * and with the surface's measured offset (as wss-play passes it).
 *
 * Bounds, in every case where the surface drawn crosses the near plane (not
 * only its box): P within 25% and S within 35% of the counted values:
 * the base estimator's own per-case bounds away from the near plane
 * (test_estimate.c). The children near the plane are counted as level-0
 * triangles, and exactly where a plane cuts them, so the hybrid is held to
 * what the extrapolation achieves where it is valid. The plain base estimate
 * must miss that bound in some case (else the sweep does not reach the
 * failure it is about), and away from the near plane the hybrid must equal it
 * to the last bit. */
#include "scenes.h"

static int failures;

static double rel(double e, double m) { return fabs(e - m) / (fabs(m) > 1 ? fabs(m) : 1); }

#define LIM_P 0.25
#define LIM_S 0.35
#define MIN_PIXELS 2000.0 /* cases drawing less are too small to judge by a ratio */

/* How far level L strays from o's base triangles (offset: 2 x nf floats), and
 * the largest ratio of that to a triangle's longest edge. */
static double offsets_of(const ScObject *o, int L, float *offset)
{
    WssEstimateObject eo;
    sc_estimate_object(o, 0, L, NULL, WSS_MODE_SMOOTH, &eo);
    eo.draw_pos = o->lv[L].pos, eo.draw_tri = o->lv[L].tri;
    if (wss_estimate_surface_offsets(&eo, offset) != 0)
        return -1;
    double worst = 0;
    for (int32_t f = 0; f < eo.nf; f++) {
        double e2 = 0;
        for (int j = 0; j < 3; j++) {
            const float *a = eo.pos + 3 * eo.tri[3 * f + j];
            const float *b = eo.pos + 3 * eo.tri[3 * f + (j + 1) % 3];
            double d2 = 0;
            for (int k = 0; k < 3; k++)
                d2 += ((double)a[k] - b[k]) * ((double)a[k] - b[k]);
            e2 = d2 > e2 ? d2 : e2;
        }
        double r = e2 > 0 ? offset[2 * f] / sqrt(e2) : 0;
        worst = r > worst ? r : worst;
    }
    return worst;
}

/* The estimator's default margin (no tri_offset) assumes the surface within
 * one longest edge of its base triangles: check it on the meshes tested. */
static void check_offset(const ScObject *o, const float *offset)
{
    double r = offsets_of(o, 3, (float *)offset);
    printf("%s: level 3 within %.2f longest edges of its base triangles\n", o->name, r);
    if (!(r >= 0 && r <= 1.0)) {
        fprintf(stderr, "FAIL %s: the surface leaves the default near-plane margin (%.2f)\n",
                o->name, r);
        failures++;
    }
}

/* clip-sweep's near plane is 0.05 beside a knot of diagonal ~2.8 (0.018 of
 * it), the camera convention's 0.01 of the diagonal: the test takes the
 * scene's, so that the base mesh's offset from the surface weighs as there */
#define NEAR_FACTOR 1.8

/* Moves cam's near plane to n (an OpenGL perspective projection: only its
 * depth row changes). */
static void near_plane(WssCamera *cam, double n)
{
    double f = cam->zfar;
    cam->proj[10] = (float)(-(f + n) / (f - n));
    cam->proj[14] = (float)(-2.0 * f * n / (f - n));
    cam->znear = (float)n;
}

/* 1 when mesh d has vertices on both sides of cam's near plane (the surface
 * drawn crosses it, not only its box). */
static int crosses_near(const ScMesh *d, const WssCamera *cam, const float model[16])
{
    int front = 0, behind = 0;
    for (int32_t i = 0; i < d->m.nv; i++) {
        double p[3], e[4], c[4];
        for (int k = 0; k < 3; k++)
            p[k] = d->pos[3 * i + k] + model[12 + k]; /* model: a translation */
        for (int r = 0; r < 4; r++)
            e[r] = cam->view[r] * p[0] + cam->view[4 + r] * p[1] + cam->view[8 + r] * p[2] +
                   cam->view[12 + r];
        for (int r = 0; r < 4; r++)
            c[r] = cam->proj[r] * e[0] + cam->proj[4 + r] * e[1] + cam->proj[8 + r] * e[2] +
                   cam->proj[12 + r] * e[3];
        if (c[2] + c[3] >= 0)
            front = 1;
        else
            behind = 1;
    }
    return front && behind;
}

static void run(const ScObject *o, int az_step, int *plain_missed, int *cases)
{
    const int L = 3;
    WssRenderSettings s;
    wss_render_default_settings(&s);
    WssRender *r = NULL;
    WssEstimator *est = NULL;
    if (wss_render_open(&r, &s) || wss_estimator_open(&est)) {
        fprintf(stderr, "cannot open the renderer or the estimator\n");
        exit(1);
    }
    double worst_p = 0, worst_s = 0, worst_plain = 0;
    float *offset = malloc((size_t)o->lv[0].m.nf * 2 * sizeof *offset);
    if (!offset || offsets_of(o, L, offset) < 0) {
        fprintf(stderr, "FAIL %s: no surface offsets\n", o->name);
        exit(1);
    }
    check_offset(o, offset);
    for (int prof = 0; prof < 2; prof++) {
        s.profile = prof ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
        if (wss_render_configure(r, &s))
            exit(1);
        for (int az = 0; az < 360; az += az_step)
        for (int measured = 0; measured < 2; measured++) {
            for (int di = 0; di <= 15; di++) {
                /* the camera of view az,15,1 with the object moved towards
                 * it by 0.85..1.15 diagonals: the surface reaches the near
                 * plane, passes through it and the eye, and leaves behind */
                double dist = 0.85 + 0.02 * di;
                WssCamera cam;
                wss_camera_view(o->lo, o->hi, az, 15, 1.0, s.width, s.height, &cam);
                near_plane(&cam, NEAR_FACTOR * cam.znear);
                float model[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
                double diag = cam.znear / (0.01 * NEAR_FACTOR);
                for (int k = 0; k < 3; k++) /* the view's third row: from the centre to the eye */
                    model[12 + k] = (float)(dist * diag * cam.view[k * 4 + 2]);
                const ScMesh *d = &o->lv[L];
                WssRenderCounters k;
                wss_render_begin_frame(r);
                wss_render_draw(r, &d->m, model, &cam, NULL);
                wss_render_end_frame(r, &k);
                WssWorkload m;
                wss_workload_from_counters(&k, &s, &m);
                WssEstimateObject eo;
                sc_estimate_object(o, 0, L, model, WSS_MODE_SMOOTH, &eo);
                WssWorkload plain, hyb;
                int near = wss_estimate_near_plane(&eo, &cam, &s);
                if (wss_estimate(est, WSS_EST_BASE, &eo, &cam, &s, &plain))
                    exit(1);
                eo.draw_pos = d->pos, eo.draw_tri = d->tri;
                eo.tri_offset = measured ? offset : NULL;
                if (wss_estimate(est, WSS_EST_BASE, &eo, &cam, &s, &hyb))
                    exit(1);
                if (!near) {
                    if (memcmp(&plain, &hyb, sizeof hyb) != 0) {
                        fprintf(stderr, "FAIL %s az %d dist %.2f: not across the near plane, "
                                        "yet the estimate changed\n", o->name, az, dist);
                        failures++;
                    }
                    continue;
                }
                if (k.rejected || m.P < MIN_PIXELS || !crosses_near(d, &cam, model))
                    continue;
                double ep = rel(hyb.P, m.P), es = rel(hyb.S, m.S), eb = rel(plain.P, m.P);
                (*cases)++;
                *plain_missed += eb > LIM_P;
                worst_p = ep > worst_p ? ep : worst_p;
                worst_s = es > worst_s ? es : worst_s;
                worst_plain = eb > worst_plain ? eb : worst_plain;
                if (ep > LIM_P || es > LIM_S) {
                    fprintf(stderr,
                            "FAIL %s %s az %d dist %.2f margin %s: P %.0f estimated, %.0f "
                            "counted (base only %.0f); S %.0f, %.0f (base only %.0f)\n",
                            o->name, prof ? "mobile" : "desktop", az, dist,
                            measured ? "measured" : "default", hyb.P, m.P, plain.P,
                            hyb.S, m.S, plain.S);
                    failures++;
                }
            }
        }
    }
    printf("%s: worst P error %.1f%% (base only %.1f%%), S %.1f%%\n", o->name, 100 * worst_p,
           100 * worst_plain, 100 * worst_s);
    free(offset);
    wss_estimator_close(est);
    wss_render_close(r);
}

/* A flat surface over its base mesh (a disk's interior: offsets 0) skips the
 * near-plane test without its per-triangle edge length: its estimate must be
 * the one the test gives a surface a hair off its base triangles (1e-6 of an
 * edge, which the test refuses as flat all the same), to the last bit, in
 * every view of a sweep through the near plane. */
static void flat_skip(void)
{
    ScObject o;
    if (sc_object_shape(WSS_SHAPE_DISK, 200, 2, &o)) {
        fprintf(stderr, "cannot make the disk\n");
        exit(1);
    }
    const int L = 2;
    int32_t nf = o.lv[0].m.nf;
    float *zero = calloc((size_t)nf * 2, sizeof *zero);
    float *hair = malloc((size_t)nf * 2 * sizeof *hair);
    if (!zero || !hair)
        exit(1);
    for (int32_t f = 0; f < nf; f++) {
        double e2 = 0;
        for (int j = 0; j < 3; j++) {
            const float *a = o.lv[0].pos + 3 * o.lv[0].tri[3 * f + j];
            const float *b = o.lv[0].pos + 3 * o.lv[0].tri[3 * f + (j + 1) % 3];
            double d2 = 0;
            for (int k = 0; k < 3; k++)
                d2 += ((double)a[k] - b[k]) * ((double)a[k] - b[k]);
            e2 = d2 > e2 ? d2 : e2;
        }
        hair[2 * f] = hair[2 * f + 1] = (float)(1e-6 * sqrt(e2));
    }
    WssRenderSettings s;
    wss_render_default_settings(&s);
    WssEstimator *est = NULL;
    if (wss_estimator_open(&est))
        exit(1);
    int near_views = 0, drawn = 0;
    for (int prof = 0; prof < 2; prof++) {
        s.profile = prof ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
        for (int az = 0; az < 360; az += 30)
            for (int di = 0; di <= 15; di++) {
                WssCamera cam;
                /* seen from either side at a slant (the floor of a room), moved
                 * through the near plane */
                wss_camera_view(o.lo, o.hi, az, az % 60 ? 40 : -40, 1.0, s.width, s.height, &cam);
                float model[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
                double diag = 0, dist = 0.85 + 0.02 * di;
                for (int k = 0; k < 3; k++)
                    diag += (o.hi[k] - o.lo[k]) * (o.hi[k] - o.lo[k]);
                diag = sqrt(diag);
                for (int k = 0; k < 3; k++)
                    model[12 + k] = (float)(dist * diag * cam.view[k * 4 + 2]);
                WssEstimateObject eo;
                sc_estimate_object(&o, 0, L, model, WSS_MODE_SMOOTH, &eo);
                eo.draw_pos = o.lv[L].pos, eo.draw_tri = o.lv[L].tri;
                near_views += wss_estimate_near_plane(&eo, &cam, &s);
                WssWorkload wz, wh;
                eo.tri_offset = zero;
                if (wss_estimate(est, WSS_EST_BASE, &eo, &cam, &s, &wz))
                    exit(1);
                eo.tri_offset = hair;
                if (wss_estimate(est, WSS_EST_BASE, &eo, &cam, &s, &wh))
                    exit(1);
                drawn += !wz.rejected && wz.P > 0;
                if (memcmp(&wz, &wh, sizeof wz) != 0) {
                    fprintf(stderr, "FAIL disk %s az %d dist %.2f: the flat skip changed the "
                                    "estimate (P %.17g against %.17g)\n",
                            prof ? "mobile" : "desktop", az, dist, wz.P, wh.P);
                    failures++;
                }
            }
    }
    printf("disk: flat offsets, %d views across the near plane, %d drawing\n", near_views, drawn);
    if (near_views < 20 || drawn < 20) {
        fprintf(stderr, "FAIL: the flat sweep does not reach the near plane (%d views, %d "
                        "drawing)\n", near_views, drawn);
        failures++;
    }
    free(zero), free(hair);
    wss_estimator_close(est);
    sc_object_free(&o);
}

int main(void)
{
    flat_skip();
    /* Not the genus-3 slab: seen edge-on, its base mesh misses S by half
     * wherever the camera is (the extrapolation's own error, which
     * test_estimate bounds), so it would not test the near plane. */
    const WssShape shapes[] = { WSS_SHAPE_SPHERE, WSS_SHAPE_TORUS };
    int missed = 0, cases = 0;
    for (size_t i = 0; i < sizeof shapes / sizeof shapes[0]; i++) {
        ScObject o;
        if (sc_object_shape(shapes[i], 200, 3, &o)) {
            fprintf(stderr, "cannot make %s\n", wss_shape_name(shapes[i]));
            return 1;
        }
        run(&o, 45, &missed, &cases);
        sc_object_free(&o);
    }
    /* clip-sweep's knot at its base size, when the mesh cache is there (four
     * azimuths: its level 3 is the costliest mesh drawn here) */
    ScObject knot;
    if (sc_object_real("knot1.off", 400, 3, &knot) == 0) {
        run(&knot, 90, &missed, &cases);
        sc_object_free(&knot);
    } else {
        printf("knot1.off not in the mesh cache: procedural shapes only\n");
    }
    printf("%d cases across the near plane, the base mesh alone beyond %.0f%% in %d\n", cases,
           100 * LIM_P, missed);
    if (cases < 20 || missed == 0) {
        fprintf(stderr, "FAIL: the sweep does not reach the near-plane failure (%d cases, %d "
                        "missed by the base mesh alone)\n", cases, missed);
        failures++;
    }
    return failures ? 1 : 0;
}
