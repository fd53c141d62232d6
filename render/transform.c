/* Desktop vertex stage 1 (TMP in Equation 1 of Tack et al. 2004): modelview
 * and projection transform to homogeneous clip space and the six clip codes
 * of the canonical view volume -w <= x, y, z <= w (OpenGL 1.x, section 2.12). */
#include "internal.h"

void wss_rd_transform(WssRender *r, WssRenderCounters *k)
{
    const WssRenderMesh *m = r->mesh;
    const float *M = r->mvp;
    const float *p = m->pos;
    float *clip = r->clip;
    uint8_t *code = r->code;
    int32_t n = m->nv;
    int64_t clipped = 0;
    for (int32_t i = 0; i < n; i++) {
        float x = p[3 * i], y = p[3 * i + 1], z = p[3 * i + 2];
        float cx = M[0] * x + M[4] * y + M[8] * z + M[12];
        float cy = M[1] * x + M[5] * y + M[9] * z + M[13];
        float cz = M[2] * x + M[6] * y + M[10] * z + M[14];
        float cw = M[3] * x + M[7] * y + M[11] * z + M[15];
        clip[4 * i] = cx;
        clip[4 * i + 1] = cy;
        clip[4 * i + 2] = cz;
        clip[4 * i + 3] = cw;
        unsigned c = (cx < -cw) | (cx > cw) << 1 | (cy < -cw) << 2 | (cy > cw) << 3 |
                     (cz < -cw) << 4 | (cz > cw) << 5;
        code[i] = (uint8_t)c;
        clipped += c != 0;
    }
    k->clipped += clipped;
}
