/* Reference renderer for tests and benchmarks: Mesa's OSMesa (OpenGL 1.x
 * fixed function, vertex arrays) set up with the design notes' camera and
 * lighting convention, so that its pictures can be compared with ours. */
#ifndef WSS_MESA_REF_H
#define WSS_MESA_REF_H

#include "wss_render.h"

typedef struct WssMesaRef WssMesaRef;

/* driver: "llvmpipe" or "softpipe" (GALLIUM_DRIVER; LP_NUM_THREADS=0 is set
 * too, so llvmpipe rasterises on the calling thread). NULL when OSMesa is
 * missing from the build or the context cannot be made. */
WssMesaRef *wss_mesa_open(const char *driver, int width, int height);
void wss_mesa_close(WssMesaRef *m);

/* The GL_RENDERER string of the context. */
const char *wss_mesa_renderer(WssMesaRef *m);

/* Draws one frame (clear, draw, glFinish): smooth shading, one white
 * directional light along the view, default material, back faces culled.
 * mesh->normal is required. If rgba is not NULL it receives width x height
 * pixels, top row first, in the renderer's RGBA8 layout. Returns the frame
 * time in milliseconds, or a negative number on failure. */
double wss_mesa_draw(WssMesaRef *m, const WssRenderMesh *mesh, const WssCamera *cam,
                     uint32_t *rgba);

#endif
