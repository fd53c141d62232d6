/* The geometric error a non-uniform selection removes (codec/wss_adapt.h,
 * "error removed"): per base triangle (patch) and level, the error volume
 * that level's new vertices remove, tabulated once from the decoded levels;
 * and per (code byte, level) the share of each level's points that a
 * selection draws (Figures 11 and 13's subdivision codes walked through the
 * templates). An option's quality is then a sum over its patches, so uniform
 * and non-uniform options are measured alike (Tack et al. 2004, section 5.2
 * ranks operating points by quality at equal time; the measure here is the
 * distance of each new vertex of level j from the midpoint of its parent edge
 * at level j - 1, the Loop displacement plus the decoded wavelet detail of
 * section 3: what the flat patch of the coarser level misses there). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "adapt_internal.h"
#include "sr_internal.h"
#include "wss_adapt.h"

/* Points of a patch's lattice at level j: (2^j + 1)(2^j + 2) / 2. */
static int64_t grid_points(int j)
{
    const int64_t n = (int64_t)1 << j;
    return (n + 1) * (n + 2) / 2;
}

/* Area of base triangle t, lattice units squared. */
static double base_area(const WssSemiRegular *sr, int32_t t)
{
    const int32_t *c = sr->base_tri + 3 * (size_t)t;
    const int32_t *p0 = sr->pos[0] + 3 * (size_t)c[0], *p1 = sr->pos[0] + 3 * (size_t)c[1],
                  *p2 = sr->pos[0] + 3 * (size_t)c[2];
    double e1[3], e2[3];
    for (int k = 0; k < 3; k++)
        e1[k] = (double)p1[k] - p0[k], e2[k] = (double)p2[k] - p0[k];
    const double x = e1[1] * e2[2] - e1[2] * e2[1], y = e1[2] * e2[0] - e1[0] * e2[2],
                 z = e1[0] * e2[1] - e1[1] * e2[0];
    return 0.5 * sqrt(x * x + y * y + z * z);
}

/* share[(k * 64 + c) * (L + 1) + j]: the points born at level j that the
 * template of code c at level k uses, over all points born at j in a patch. */
static int build_shares(const WssSemiRegular *sr, int L, double *share)
{
    const int F = sr->topo->finest;
    const int64_t nfine = (int64_t)1 << F, gsize = grid_points(F);
    int8_t *birth = malloc((size_t)gsize);
    uint8_t *used = malloc((size_t)gsize);
    if (!birth || !used) {
        free(birth), free(used);
        return WSS_ERR_NOMEM;
    }
    for (int64_t v = 0; v <= nfine; v++)
        for (int64_t u = 0; u + v <= nfine; u++) {
            int j = 0;
            while (j < F && (u % ((int64_t)1 << (F - j)) || v % ((int64_t)1 << (F - j))))
                j++;
            birth[wss_grid_index(nfine, u, v)] = (int8_t)j;
        }
    int rc = 0;
    for (int k = 0; k <= L && !rc; k++) {
        WssAdaptTemplates tp;
        rc = wss_adapt_templates_build(sr, k, &tp);
        for (unsigned c = 0; c < 64 && !rc; c++) {
            memset(used, 0, (size_t)gsize);
            for (int64_t i = 3 * tp.first[c]; i < 3 * tp.first[c + 1]; i++)
                used[tp.index[i]] = 1;
            int64_t count[WSS_MAX_LEVELS + 1] = {0};
            for (int64_t g = 0; g < gsize; g++)
                if (used[g])
                    count[birth[g]]++;
            double *s = share + ((size_t)k * 64 + c) * (size_t)(L + 1);
            for (int j = 0; j <= L; j++) {
                const int64_t born = j ? grid_points(j) - grid_points(j - 1) : 3;
                s[j] = (double)count[j] / (double)born;
            }
        }
        wss_adapt_templates_free(&tp);
    }
    free(birth), free(used);
    return rc;
}

int wss_adapt_errors_build(const WssSemiRegular *sr, const WssLattice *lat, int level,
                           WssAdaptErrors *out)
{
    if (!sr || !lat || !out || level < 0 || level > sr->levels || !sr->pos[0])
        return WSS_ERR_INVAL;
    memset(out, 0, sizeof *out);
    const size_t L1 = (size_t)level + 1;
    out->level = level;
    out->nbf = sr->nbf;
    out->patch = calloc((size_t)sr->nbf * L1, sizeof *out->patch);
    out->share = malloc(L1 * 64 * L1 * sizeof *out->share);
    out->uniform = calloc(L1, sizeof *out->uniform);
    if (!out->patch || !out->share || !out->uniform) {
        wss_adapt_errors_free(out);
        return WSS_ERR_NOMEM;
    }
    int rc = build_shares(sr, level, out->share);
    if (rc) {
        wss_adapt_errors_free(out);
        return rc;
    }
    /* lattice units to world units */
    const double unit = lat->step / (double)(1 << WSS_GUARD_BITS);
    for (int32_t t = 0; t < sr->nbf; t++) {
        const double area = base_area(sr, t) * unit * unit;
        out->area += area;
        for (int j = 1; j <= level; j++) {
            if (!sr->pos[j] || !sr->pos[j - 1])
                continue;
            /* the patch's area times the mean distance of its level-j points:
             * the volume between the level-(j-1) patch and the level-j one */
            const double mean = wss_adapt_born_distance(sr, j, t, 0.0) * unit /
                                (double)(grid_points(j) - grid_points(j - 1));
            out->patch[(size_t)t * L1 + j] = area * mean;
        }
    }
    for (int k = 1; k <= level; k++) {
        double s = 0;
        for (int32_t t = 0; t < sr->nbf; t++)
            s += out->patch[(size_t)t * L1 + k];
        out->uniform[k] = out->uniform[k - 1] + s;
    }
    return 0;
}

void wss_adapt_errors_free(WssAdaptErrors *e)
{
    if (!e)
        return;
    free(e->patch), free(e->share), free(e->uniform);
    memset(e, 0, sizeof *e);
}

double wss_adapt_errors_removed(const WssAdaptErrors *e, int level, const uint8_t *codes)
{
    if (!e || !e->patch || !codes || level < 0 || level > e->level)
        return 0.0;
    const size_t L1 = (size_t)e->level + 1;
    double sum = 0;
    for (int32_t t = 0; t < e->nbf; t++) {
        if (codes[t] & WSS_ADAPT_DROP)
            continue;
        const double *s = e->share + ((size_t)level * 64 + (codes[t] & 0x3fu)) * L1;
        const double *p = e->patch + (size_t)t * L1;
        for (int j = 1; j <= level; j++)
            sum += s[j] * p[j];
    }
    return sum;
}
