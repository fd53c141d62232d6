/* The codec's public header on its own compiles as strict C99 and as
 * strict C17 (built twice, with -pedantic), and says enough to subdivide. */
#include "wss_codec.h"

int main(void)
{
    const double pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    const int32_t tri[] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3};
    WssMesh in = {4, 4, (double *)pos, (int32_t *)tri}, out = {0, 0, 0, 0};
    char err[128];
    if (wss_subdivide_mesh(&in, 2, 16, 0, &out, err, sizeof err) != WSS_OK)
        return 1;
    const int ok = out.nf == 4 * 16 && out.nv == 4 + 6 * 3 + 4 * 3; /* corners, 3 per edge, 3 inside each face */
    wss_mesh_free(&out);
    return ok ? 0 : 1;
}
