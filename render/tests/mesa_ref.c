/* OSMesa adapter (Mesa 22, gallium llvmpipe / softpipe) behind mesa_ref.h,
 * built with WSS_HAVE_OSMESA; without it every call reports failure. */
#define _POSIX_C_SOURCE 200809L
#include "mesa_ref.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef WSS_HAVE_OSMESA
#include <GL/gl.h>
#include <GL/osmesa.h>

struct WssMesaRef {
    OSMesaContext ctx;
    int w, h;
    uint8_t *buf;
};

WssMesaRef *wss_mesa_open(const char *driver, int width, int height)
{
    setenv("GALLIUM_DRIVER", driver, 1);
    setenv("LP_NUM_THREADS", "0", 1);
    WssMesaRef *m = calloc(1, sizeof *m);
    if (!m)
        return NULL;
    m->w = width, m->h = height;
    m->buf = malloc((size_t)width * height * 4);
    m->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (!m->buf || !m->ctx) {
        wss_mesa_close(m);
        return NULL;
    }
    if (!OSMesaMakeCurrent(m->ctx, m->buf, GL_UNSIGNED_BYTE, width, height)) {
        wss_mesa_close(m);
        return NULL;
    }
    OSMesaPixelStore(OSMESA_Y_UP, 0);
    return m;
}

void wss_mesa_close(WssMesaRef *m)
{
    if (!m)
        return;
    if (m->ctx)
        OSMesaDestroyContext(m->ctx);
    free(m->buf);
    free(m);
}

const char *wss_mesa_renderer(WssMesaRef *m)
{
    if (!OSMesaMakeCurrent(m->ctx, m->buf, GL_UNSIGNED_BYTE, m->w, m->h))
        return "?";
    return (const char *)glGetString(GL_RENDERER);
}

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double wss_mesa_draw(WssMesaRef *m, const WssRenderMesh *mesh, const WssCamera *cam,
                     uint32_t *rgba)
{
    if (!mesh->normal || !mesh->pos)
        return -1;
    if (!OSMesaMakeCurrent(m->ctx, m->buf, GL_UNSIGNED_BYTE, m->w, m->h))
        return -1;
    /* state set every frame, as cheap as it is: the frame is self-contained */
    glViewport(0, 0, m->w, m->h);
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixf(cam->proj);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    const GLfloat dir[4] = { 0, 0, 1, 0 };
    glLightfv(GL_LIGHT0, GL_POSITION, dir);
    glLoadMatrixf(cam->view);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glShadeModel(GL_SMOOTH);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glClearColor(0, 0, 0, 1);
    glClearDepth(1.0);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, mesh->pos);
    glNormalPointer(GL_FLOAT, 0, mesh->normal);
    glFinish();
    double t0 = now_ms();
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDrawElements(GL_TRIANGLES, 3 * mesh->nf, GL_UNSIGNED_INT, mesh->tri);
    glFinish();
    double ms = now_ms() - t0;
    if (glGetError() != GL_NO_ERROR)
        return -1;
    if (rgba) {
        const uint8_t *b = m->buf;
        for (size_t i = 0; i < (size_t)m->w * m->h; i++)
            rgba[i] = (uint32_t)b[4 * i] | (uint32_t)b[4 * i + 1] << 8 |
                      (uint32_t)b[4 * i + 2] << 16 | (uint32_t)b[4 * i + 3] << 24;
    }
    return ms;
}

#else

struct WssMesaRef {
    int unused;
};

WssMesaRef *wss_mesa_open(const char *driver, int width, int height)
{
    (void)driver, (void)width, (void)height;
    return NULL;
}
void wss_mesa_close(WssMesaRef *m) { (void)m; }
const char *wss_mesa_renderer(WssMesaRef *m)
{
    (void)m;
    return "none";
}
double wss_mesa_draw(WssMesaRef *m, const WssRenderMesh *mesh, const WssCamera *cam,
                     uint32_t *rgba)
{
    (void)m, (void)mesh, (void)cam, (void)rgba;
    return -1;
}

#endif
