/* The rendering-time model: Equation 1 of Tack et al. 2004 (section 4.1) as
 * restated in the project's paper notes, per renderer profile and rendering
 * mode, with Tfixed paid once per frame and one bracket per object. */
#include <math.h>
#include <string.h>

#include "wss_control.h"

static const char *const mode_names[WSS_MODE_COUNT] = {
    "flat", "smooth", "tex-persp", "tex-affine", "tex-persp-bilinear", "tex-affine-bilinear",
};

const char *wss_model_mode_name(WssModelMode m)
{
    return (unsigned)m < WSS_MODE_COUNT ? mode_names[m] : NULL;
}

WssModelMode wss_model_mode(const WssRenderSettings *s)
{
    if (s->shading == WSS_SHADE_FLAT)
        return WSS_MODE_FLAT;
    if (s->shading == WSS_SHADE_SMOOTH)
        return WSS_MODE_SMOOTH;
    int bil = s->tex_bilinear && s->profile == WSS_PROFILE_DESKTOP;
    if (s->tex_perspective)
        return bil ? WSS_MODE_TEX_PERSP_BILINEAR : WSS_MODE_TEX_PERSP;
    return bil ? WSS_MODE_TEX_AFFINE_BILINEAR : WSS_MODE_TEX_AFFINE;
}

int wss_model_mode_supported(WssRenderProfile p, WssModelMode m)
{
    if ((unsigned)m >= WSS_MODE_COUNT)
        return 0;
    return p == WSS_PROFILE_DESKTOP || m <= WSS_MODE_TEX_AFFINE;
}

void wss_model_mode_apply(WssModelMode m, WssRenderSettings *s)
{
    s->shading = m == WSS_MODE_FLAT ? WSS_SHADE_FLAT
               : m == WSS_MODE_SMOOTH ? WSS_SHADE_SMOOTH : WSS_SHADE_TEXTURE;
    s->tex_perspective = m == WSS_MODE_TEX_PERSP || m == WSS_MODE_TEX_PERSP_BILINEAR;
    s->tex_bilinear = m == WSS_MODE_TEX_PERSP_BILINEAR || m == WSS_MODE_TEX_AFFINE_BILINEAR;
}

void wss_workload_from_counters(const WssRenderCounters *k, const WssRenderSettings *s,
                                WssWorkload *w)
{
    memset(w, 0, sizeof *w);
    w->rejected = k->rejected > 0 && k->rejected == k->objects;
    w->mode = wss_model_mode(s);
    w->V = (double)k->V;
    w->F = (double)k->F;
    w->Vc = (double)k->Vc;
    w->Fc = (double)k->Fc;
    w->pclipped = k->V > 0 ? (double)k->clipped / (double)k->V : 0.0;
    double tris = (double)(k->F + k->Fc);
    w->pculled = tris > 0 ? 1.0 - (double)k->setup / tris : 0.0;
    w->S = (double)k->S;
    w->P = (double)k->P;
    int lights = 0;
    for (int i = 0; i < WSS_RENDER_MAX_LIGHTS; i++)
        lights += s->lighting && s->lights[i].enabled;
    w->L = lights;
    w->pshaded = k->light_evals > 0 ? (double)k->light_hits / (double)k->light_evals : 0.5;
    w->Fd = (double)k->drawn;
    w->Sd = (double)k->spans_drawn;
    w->light_fast = k->lit > 0 ? (double)k->lit_fast / (double)k->lit : 0.0;
}

int wss_constant_significant(const WssConstant *c)
{
    return c->se >= 0 && fabs(c->value) >= 3.0 * c->se;
}

double wss_model_object_ms(const WssDeviceProfile *p, const WssWorkload *w)
{
    if (w->rejected)
        return 0.0;
    int m = (unsigned)w->mode < WSS_MODE_COUNT && p->have_mode[w->mode] ? (int)w->mode
                                                                       : WSS_MODE_SMOOTH;
    double t = (w->V + w->Vc) * p->tmp.value;
    /* lit vertices: the general path (the paper's TVL + L pshaded TL) or the
     * renderer's one-light fast path, whose cost is its own (a profile
     * without tvl1 charges the general path's for both) */
    double general = w->L * w->pshaded * p->tl.value + p->tvl.value;
    double fast = p->tvl1.value != 0.0 ? p->tvl1.value : general;
    double lf = w->light_fast < 0 ? 0 : w->light_fast > 1 ? 1 : w->light_fast;
    t += (1.0 - w->pclipped) * w->V * (lf * fast + (1.0 - lf) * general);
    t += (1.0 - w->pculled) * (w->F + w->Fc) * p->trf[m].value;
    t += w->Fd * p->trd[m].value;
    t += w->S * p->trs[m].value;
    t += w->Sd * p->trn[m].value;
    t += w->P * p->trp[m].value;
    return t;
}

double wss_model_frame_ms(const WssDeviceProfile *p, const WssWorkload *w, int n)
{
    double t = p->tfixed.value;
    for (int i = 0; i < n; i++)
        t += wss_model_object_ms(p, &w[i]);
    return t * (p->scale > 0 ? p->scale : 1.0);
}
