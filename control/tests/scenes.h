/* Test and benchmark scenes of the control module: a base mesh (a real mesh
 * decimated, or a procedural shape) Loop-subdivided to levels 0..4, seen from
 * views that include partial clipping by the sides and by the near plane.
 * Header-only: shared by control/tests and control/bench. */
#ifndef WSS_CONTROL_SCENES_H
#define WSS_CONTROL_SCENES_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testdata.h"
#include "wss_codec.h"
#include "wss_control.h"
#include "wss_render.h"

#define SC_LEVELS 5

/* One mesh ready to draw (float copies, normals, planar uv, fixed point). */
typedef struct ScMesh {
    WssRenderMesh m;
    float *pos, *nrm, *uv;
    int32_t *xpos, *tri;
    float bounds[6];
} ScMesh;

typedef struct ScObject {
    char name[64];
    int levels;                 /* levels built: 0..levels */
    ScMesh lv[SC_LEVELS];
    double lo[3], hi[3];        /* bounds of the base, for the camera */
} ScObject;

/* A view: the camera convention's az, el, dist, and a shift of the object
 * along the camera's right axis in bounding-box diagonals (to cut a side). */
typedef struct ScView {
    const char *name;
    double az, el, dist, shift;
} ScView;

static const ScView sc_views[] = {
    { "default 30,20,1.5", 30, 20, 1.5, 0.0 },
    { "far 200,10,4", 200, 10, 4.0, 0.0 },
    { "close 30,20,0.6 (sides cut)", 30, 20, 0.6, 0.0 },
    { "shifted 0,0,1.2 (left cut)", 0, 0, 1.2, 0.45 },
    { "near plane 90,0,0.3", 90, 0, 0.3, 0.0 },
};
#define SC_NVIEWS ((int)(sizeof sc_views / sizeof sc_views[0]))

static inline void sc_mesh_free(ScMesh *s)
{
    free(s->pos), free(s->nrm), free(s->uv), free(s->xpos), free(s->tri);
    memset(s, 0, sizeof *s);
}

static inline int sc_mesh_from(const WssMesh *w, ScMesh *s)
{
    memset(s, 0, sizeof *s);
    size_t nv = (size_t)w->nv, nf = (size_t)w->nf;
    s->pos = malloc(nv * 3 * sizeof *s->pos);
    s->nrm = malloc(nv * 3 * sizeof *s->nrm);
    s->uv = malloc(nv * 2 * sizeof *s->uv);
    s->xpos = malloc(nv * 3 * sizeof *s->xpos);
    s->tri = malloc(nf * 3 * sizeof *s->tri);
    if (!s->pos || !s->nrm || !s->uv || !s->xpos || !s->tri) {
        sc_mesh_free(s);
        return -1;
    }
    for (size_t i = 0; i < nv * 3; i++)
        s->pos[i] = (float)w->pos[i];
    memcpy(s->tri, w->tri, nf * 3 * sizeof *s->tri);
    wss_render_vertex_normals(w->nv, s->pos, w->nf, s->tri, s->nrm);
    wss_render_planar_uv(w->nv, s->pos, s->uv);
    if (wss_render_to_fixed(w->nv, s->pos, s->xpos)) {
        free(s->xpos);
        s->xpos = NULL;
    }
    for (int k = 0; k < 3; k++)
        s->bounds[k] = s->bounds[k + 3] = s->pos[k];
    for (size_t i = 1; i < nv; i++)
        for (int k = 0; k < 3; k++) {
            float v = s->pos[3 * i + k];
            s->bounds[k] = v < s->bounds[k] ? v : s->bounds[k];
            s->bounds[k + 3] = v > s->bounds[k + 3] ? v : s->bounds[k + 3];
        }
    s->m.nv = w->nv, s->m.nf = w->nf;
    s->m.pos = s->pos, s->m.normal = s->nrm, s->m.tri = s->tri, s->m.xpos = s->xpos;
    s->m.bounds = s->bounds;
    return 0;
}

/* base: a mesh already at base size; levels 0..levels are built from it. */
static inline int sc_object_make(const char *name, const WssMesh *base, int levels, ScObject *o)
{
    memset(o, 0, sizeof *o);
    snprintf(o->name, sizeof o->name, "%s", name);
    wss_mesh_bounds(base, o->lo, o->hi);
    char err[512];
    for (int l = 0; l <= levels; l++) {
        WssMesh m = { 0 };
        int rc = l == 0 ? wss_mesh_copy(&m, base)
                        : wss_subdivide_mesh(base, l, 0, 0, &m, err, sizeof err);
        if (rc || sc_mesh_from(&m, &o->lv[l])) {
            wss_mesh_free(&m);
            return -1;
        }
        wss_mesh_free(&m);
        o->levels = l;
    }
    return 0;
}

static inline void sc_object_free(ScObject *o)
{
    for (int l = 0; l < SC_LEVELS; l++)
        sc_mesh_free(&o->lv[l]);
}

/* A real mesh from the cache decimated to base_faces; -1 when absent. */
static inline int sc_object_real(const char *file, int base_faces, int levels, ScObject *o)
{
    char path[4096], err[1024];
    if (wss_testdata_mesh(file, path, sizeof path))
        return -1;
    WssMesh full = { 0 }, dec = { 0 };
    if (wss_mesh_read(path, &full, err, sizeof err))
        return -1;
    int rc = wss_decimate(&full, base_faces, &dec, err, sizeof err);
    wss_mesh_free(&full);
    if (!rc)
        rc = sc_object_make(file, &dec, levels, o);
    wss_mesh_free(&dec);
    return rc;
}

static inline int sc_object_shape(WssShape shape, int faces, int levels, ScObject *o)
{
    WssMesh m = { 0 };
    if (wss_shape_make(shape, faces, &m))
        return -1;
    int rc = sc_object_make(wss_shape_name(shape), &m, levels, o);
    wss_mesh_free(&m);
    return rc;
}

/* The camera of view v on object o, and the model matrix that shifts it. */
static inline void sc_camera(const ScObject *o, const ScView *v, int W, int H, WssCamera *cam,
                             float model[16])
{
    wss_camera_view(o->lo, o->hi, v->az, v->el, v->dist, W, H, cam);
    double d = 0;
    for (int k = 0; k < 3; k++)
        d += (o->hi[k] - o->lo[k]) * (o->hi[k] - o->lo[k]);
    d = sqrt(d);
    memset(model, 0, 16 * sizeof *model);
    for (int i = 0; i < 4; i++)
        model[i * 5] = 1.0f;
    /* the camera's right axis in world space is the first row of the view */
    for (int k = 0; k < 3; k++)
        model[12 + k] = (float)(v->shift * d * cam->view[k * 4]);
}

/* The estimator's view of level `level` of o, estimated from level `from`. */
static inline void sc_estimate_object(const ScObject *o, int from, int level, const float *model,
                                      WssModelMode mode, WssEstimateObject *eo)
{
    memset(eo, 0, sizeof *eo);
    const ScMesh *b = &o->lv[from], *d = &o->lv[level];
    eo->nv = b->m.nv, eo->nf = b->m.nf;
    eo->pos = b->pos, eo->tri = b->tri;
    eo->bounds = d->bounds;
    eo->model = model;
    eo->levels = level - from;
    eo->draw_nv = d->m.nv, eo->draw_nf = d->m.nf;
    eo->mode = mode;
}

#endif
