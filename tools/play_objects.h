/* wss-play's objects: every level of a scene object ready to draw, made from
 * a stream, or from a mesh encoded on first use and cached by content. */
#ifndef WSS_PLAY_OBJECTS_H
#define WSS_PLAY_OBJECTS_H

#include <stdio.h>

#include "wss_player.h"

/* One level as the renderer and the estimators take it. */
typedef struct PlayLevel {
    WssRenderMesh m;
    float *pos, *nrm, *uv;
    int32_t *xpos, *tri;
    float bounds[6];
} PlayLevel;

typedef struct PlayObject {
    int levels;                        /* finest level: lv[0..levels] */
    PlayLevel lv[WSS_MAX_LEVELS + 1];
    WssTexture tex;                    /* when textured */
    int cached;                        /* 1: the stream came from the cache */
    WssSemiRegular *sr;                /* every level's positions, kept when loaded with
                                          keep_sr (the non-uniform selection reads it) */
    WssLattice lat;                    /* sr's lattice */
} PlayObject;

/* Loads scene object o at its levels for `profile`; a mesh source is encoded
 * (progress on log) and cached under $XDG_CACHE_HOME/wss/streams (or
 * ~/.cache/wss/streams) keyed by the mesh's content, the encoder settings and
 * the project version. keep_sr: the uniform decode stays in out->sr (for
 * non-uniform selection); else it is freed once the levels are made. err
 * names the object and its source. */
int play_object_load(const WssSceneObject *o, WssRenderProfile profile, int keep_sr, FILE *log,
                     PlayObject *out, char *err, size_t errlen);

void play_object_free(PlayObject *p);

#endif
