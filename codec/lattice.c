/* The quantisation lattice: world coordinates to the integers the synthesis
 * runs on. Base points sit on whole lattice units; synthesised points carry
 * WSS_GUARD_BITS more bits (conformance/SPEC.md, "Lattice"). */
#include <math.h>
#include <stdint.h>

#include "wss_codec.h"

int wss_lattice_fit(const WssMesh *m, int bits, WssLattice *lat)
{
    if (!m || !lat || m->nv <= 0 || bits < 8 || bits > 22)
        return WSS_ERR_INVAL;
    double lo[3], hi[3];
    wss_mesh_bounds(m, lo, hi);
    double side = 0.0;
    for (int c = 0; c < 3; c++) {
        lat->origin[c] = lo[c];
        if (hi[c] - lo[c] > side)
            side = hi[c] - lo[c];
    }
    if (!(side > 0.0) || !isfinite(side))
        return WSS_ERR_INVAL;
    lat->bits = bits;
    lat->step = side / (double)((1 << bits) - 1);
    return 0;
}

void wss_lattice_quantise(const WssLattice *lat, const double p[3], int32_t q[3])
{
    for (int c = 0; c < 3; c++) {
        /* Clamped so that a point far outside the box cannot overflow. */
        const double limit = (double)(INT32_MAX >> (WSS_GUARD_BITS + 1));
        double units = floor((p[c] - lat->origin[c]) / lat->step + 0.5);
        units = units < -limit ? -limit : units > limit ? limit : units;
        q[c] = (int32_t)units * (1 << WSS_GUARD_BITS);
    }
}

void wss_lattice_point(const WssLattice *lat, const int32_t q[3], double p[3])
{
    for (int c = 0; c < 3; c++)
        p[c] = lat->origin[c] + lat->step * ((double)q[c] / (double)(1 << WSS_GUARD_BITS));
}
