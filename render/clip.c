/* Desktop clipper (Vc and Fc in Equation 1 of Tack et al. 2004): Sutherland-
 * Hodgman clipping of a triangle against the planes of the canonical view
 * volume in homogeneous clip space (OpenGL 1.x, section 2.12), before any
 * division by w. New vertices get linearly interpolated colour and texture
 * coordinates, as the specification asks. */
#include "internal.h"

#include <string.h>

typedef struct CV {
    float p[4];          /* clip coordinates */
    float c[3], u, v;    /* colour 0..255, texture coordinates */
    int32_t orig;        /* mesh vertex, or -1 for a vertex the clipper made */
} CV;

static float plane_dist(const float p[4], int plane)
{
    switch (plane) {
    case 0: return p[3] + p[0];
    case 1: return p[3] - p[0];
    case 2: return p[3] + p[1];
    case 3: return p[3] - p[1];
    case 4: return p[3] + p[2];
    default: return p[3] - p[2];
    }
}

/* The point where edge (a inside, b outside) meets the plane. Always computed
 * from the inside end so that the two triangles sharing an edge make the very
 * same vertex, and the clipped mesh stays watertight. */
static void intersect(const CV *a, float da, const CV *b, float db, CV *o)
{
    float t = da / (da - db);
    for (int i = 0; i < 4; i++)
        o->p[i] = a->p[i] + t * (b->p[i] - a->p[i]);
    for (int i = 0; i < 3; i++)
        o->c[i] = a->c[i] + t * (b->c[i] - a->c[i]);
    o->u = a->u + t * (b->u - a->u);
    o->v = a->v + t * (b->v - a->v);
    o->orig = -1;
}

int wss_rd_clip_triangle(WssRender *r, const int32_t idx[3], RVert *out, WssRenderCounters *k)
{
    CV buf[2][12];
    int n = 3;
    CV *in = buf[0], *tmp = buf[1];
    unsigned any = 0;
    for (int j = 0; j < 3; j++) {
        int32_t i = idx[j];
        if (!(r->code[i] & CODE_LIT))
            wss_rd_light_one(r, i, k);
        const RVert *s = &r->sv[i];
        memcpy(in[j].p, r->clip + 4 * i, sizeof in[j].p);
        in[j].c[0] = s->r, in[j].c[1] = s->g, in[j].c[2] = s->b;
        in[j].u = s->u, in[j].v = s->v;
        in[j].orig = i;
        any |= r->code[i] & 0x3f;
    }
    for (int plane = 0; plane < 6 && n >= 3; plane++) {
        if (!(any & (1u << plane)))
            continue;
        int m = 0;
        float dprev = plane_dist(in[n - 1].p, plane);
        const CV *prev = &in[n - 1];
        for (int j = 0; j < n; j++) {
            const CV *cur = &in[j];
            float d = plane_dist(cur->p, plane);
            if (d >= 0) {
                if (dprev < 0)
                    intersect(cur, d, prev, dprev, &tmp[m++]);
                tmp[m++] = *cur;
            } else if (dprev >= 0) {
                intersect(prev, dprev, cur, d, &tmp[m++]);
            }
            prev = cur;
            dprev = d;
        }
        CV *sw = in;
        in = tmp;
        tmp = sw;
        n = m;
    }
    if (n < 3)
        return 0;
    for (int j = 0; j < n; j++) {
        if (in[j].orig >= 0) {
            out[j] = r->sv[in[j].orig];
            if (r->code[in[j].orig] & 0x3f) /* lit on demand, never viewport-mapped */
                wss_rd_viewport(r, in[j].p, &out[j]);
        } else {
            k->Vc++;
            wss_rd_viewport(r, in[j].p, &out[j]);
            out[j].r = in[j].c[0], out[j].g = in[j].c[1], out[j].b = in[j].c[2];
            out[j].u = in[j].u, out[j].v = in[j].v;
        }
    }
    return n;
}
