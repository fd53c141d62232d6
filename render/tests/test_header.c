/* The public header on its own compiles as strict C17 and says enough to
 * open a context and draw. */
#include "wss_render.h"

int main(void)
{
    WssRenderSettings s;
    wss_render_default_settings(&s);
    s.width = 8, s.height = 8;
    WssRender *r = NULL;
    if (wss_render_open(&r, &s))
        return 1;
    const float pos[] = { -1, -1, 0, 1, -1, 0, 0, 1, 0 };
    const int32_t tri[] = { 0, 1, 2 };
    WssRenderMesh m = { .nv = 3, .nf = 1, .pos = pos, .tri = tri };
    double lo[3] = { -1, -1, 0 }, hi[3] = { 1, 1, 0 };
    WssCamera cam;
    wss_camera_view(lo, hi, 0, 0, 1.5, 8, 8, &cam);
    WssRenderCounters k;
    wss_render_begin_frame(r);
    int rc = wss_render_draw(r, &m, NULL, &cam, NULL);
    wss_render_end_frame(r, &k);
    wss_render_close(r);
    return rc || k.F != 1 || k.P <= 0;
}
