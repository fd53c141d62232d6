/* Mobile pipeline set-up (placeholder until the fixed-point pipeline lands). */
#include "internal.h"

int wss_rm_prepare(WssRender *r)
{
    (void)r;
    return WSS_ERR_UNSUPPORTED;
}

int wss_rm_draw(WssRender *r, const int32_t *xpos, WssRenderCounters *k, double *ms)
{
    (void)r, (void)xpos, (void)k, (void)ms;
    return WSS_ERR_UNSUPPORTED;
}
