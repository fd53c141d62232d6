/* Procedural test shapes: an icosphere (Loop-style 1:4 splits of an
 * icosahedron, projected), a torus, a creased box and a genus-3 slab built
 * from integer-lattice quad patches, and a flat disk of hexagonal rings. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "wss_codec.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static const char *const shape_names[WSS_SHAPE_COUNT] = {"sphere", "torus", "box", "disk",
                                                          "genus3"};

const char *wss_shape_name(WssShape shape)
{
    return (unsigned)shape < WSS_SHAPE_COUNT ? shape_names[shape] : NULL;
}

int wss_shape_from_name(const char *name)
{
    for (int s = 0; name && s < WSS_SHAPE_COUNT; s++)
        if (strcmp(name, shape_names[s]) == 0)
            return s;
    return -1;
}

/* Largest resolution that the generators accept: keeps nf well inside int32. */
#define MAX_FACES (1 << 26)

/* ---------------------------------------------------------------- sphere */

/* Midpoint vertex of edge (a, b), created once: an open-addressing table
 * keyed by the sorted pair. */
typedef struct {
    uint64_t *key;
    int32_t *val;
    size_t cap;
} EdgeTable;

static int32_t edge_mid(EdgeTable *t, WssMesh *m, int32_t *nv, int32_t a, int32_t b)
{
    uint64_t k = a < b ? ((uint64_t)a << 32 | (uint32_t)b) : ((uint64_t)b << 32 | (uint32_t)a);
    size_t h = (size_t)((k * 0x9E3779B97F4A7C15ull) >> 20) & (t->cap - 1);
    while (t->key[h] != UINT64_MAX) {
        if (t->key[h] == k)
            return t->val[h];
        h = (h + 1) & (t->cap - 1);
    }
    int32_t v = (*nv)++;
    for (int c = 0; c < 3; c++)
        m->pos[3 * v + c] = 0.5 * (m->pos[3 * a + c] + m->pos[3 * b + c]);
    t->key[h] = k;
    t->val[h] = v;
    return v;
}

static int make_sphere(int faces, WssMesh *m)
{
    int levels = 0;
    /* 20 * 4^L nearest to the request on a log scale: within a factor 2. */
    while (levels < 10 && 20.0 * pow(4.0, levels + 0.5) < faces)
        levels++;
    int32_t nf = 20 << (2 * levels);
    int32_t nv = nf / 2 + 2;
    int r = wss_mesh_alloc(m, nv, nf);
    if (r < 0)
        return r;
    const double g = (1.0 + sqrt(5.0)) / 2.0;
    /* Cyclic permutations of (+-1, +-g, 0); 2 in the table stands for g. */
    static const int8_t ico_v[12][3] = {{-1, 2, 0}, {1, 2, 0},  {-1, -2, 0}, {1, -2, 0},
                                        {0, -1, 2}, {0, 1, 2},  {0, -1, -2}, {0, 1, -2},
                                        {2, 0, -1}, {2, 0, 1},  {-2, 0, -1}, {-2, 0, 1}};
    /* Counter-clockwise seen from outside. */
    static const int8_t ico_f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10},
                                        {0, 10, 11}, {1, 5, 9},  {5, 11, 4},  {11, 10, 2},
                                        {10, 7, 6}, {7, 1, 8},  {3, 9, 4},   {3, 4, 2},
                                        {3, 2, 6},  {3, 6, 8},  {3, 8, 9},   {4, 9, 5},
                                        {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (int v = 0; v < 12; v++)
        for (int c = 0; c < 3; c++) {
            int x = ico_v[v][c];
            m->pos[3 * v + c] = x == 2 ? g : x == -2 ? -g : x;
        }
    for (int f = 0; f < 20; f++)
        for (int c = 0; c < 3; c++)
            m->tri[3 * f + c] = ico_f[f][c];

    int32_t cur_nf = 20, cur_nv = 12;
    int32_t *next = malloc((size_t)nf * 3 * sizeof *next);
    EdgeTable t = {NULL, NULL, 1};
    while (t.cap < (size_t)nf * 2)
        t.cap <<= 1;
    t.key = malloc(t.cap * sizeof *t.key);
    t.val = malloc(t.cap * sizeof *t.val);
    if (!next || !t.key || !t.val) {
        free(next);
        free(t.key);
        free(t.val);
        wss_mesh_free(m);
        return WSS_ERR_NOMEM;
    }
    for (int l = 0; l < levels; l++) {
        memset(t.key, 0xff, t.cap * sizeof *t.key);
        for (int32_t f = 0; f < cur_nf; f++) {
            int32_t a = m->tri[3 * f], b = m->tri[3 * f + 1], c = m->tri[3 * f + 2];
            int32_t ab = edge_mid(&t, m, &cur_nv, a, b), bc = edge_mid(&t, m, &cur_nv, b, c),
                    ca = edge_mid(&t, m, &cur_nv, c, a);
            int32_t q[12] = {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca};
            memcpy(next + 12 * (size_t)f, q, sizeof q);
        }
        cur_nf *= 4;
        memcpy(m->tri, next, (size_t)cur_nf * 3 * sizeof *next);
    }
    free(next);
    free(t.key);
    free(t.val);
    for (int32_t v = 0; v < nv; v++) {
        double *p = m->pos + 3 * v;
        double s = 1.0 / sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        p[0] *= s, p[1] *= s, p[2] *= s;
    }
    return WSS_OK;
}

/* ----------------------------------------------------------------- torus */

static int make_torus(int faces, WssMesh *m)
{
    /* n around the ring, k around the tube, n = 2k as the radii are 1 : 0.4
     * (keeps the grid cells roughly square); 2 n k = 4 k^2 triangles. */
    int k = (int)lround(sqrt(faces / 4.0));
    if (k < 3)
        k = 3;
    int n = 2 * k;
    int r = wss_mesh_alloc(m, n * k, 2 * n * k);
    if (r < 0)
        return r;
    const double R = 1.0, rr = 0.4;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < k; j++) {
            double u = 2.0 * M_PI * i / n, v = 2.0 * M_PI * j / k;
            double *p = m->pos + 3 * (i * k + j);
            p[0] = (R + rr * cos(v)) * cos(u);
            p[1] = (R + rr * cos(v)) * sin(u);
            p[2] = rr * sin(v);
        }
    int32_t *t = m->tri;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < k; j++) {
            int32_t a = i * k + j, b = ((i + 1) % n) * k + j, c = ((i + 1) % n) * k + (j + 1) % k,
                    d = i * k + (j + 1) % k;
            /* dp/du x dp/dv points away from the tube's core circle. */
            t[0] = a, t[1] = b, t[2] = c, t[3] = a, t[4] = c, t[5] = d;
            t += 6;
        }
    return WSS_OK;
}

/* ------------------------------------------------------------------ disk */

static int make_disk(int faces, WssMesh *m)
{
    /* Ring q (q = 1..n) has 6q vertices at radius q/n; 6 n^2 triangles. */
    int n = (int)lround(sqrt(faces / 6.0));
    if (n < 1)
        n = 1;
    int32_t nv = 1 + 3 * n * (n + 1), nf = 6 * n * n;
    int r = wss_mesh_alloc(m, nv, nf);
    if (r < 0)
        return r;
    m->pos[0] = m->pos[1] = m->pos[2] = 0.0;
    for (int q = 1; q <= n; q++) {
        int32_t first = 1 + 3 * q * (q - 1);
        for (int j = 0; j < 6 * q; j++) {
            double a = 2.0 * M_PI * j / (6 * q), rad = (double)q / n;
            double *p = m->pos + 3 * (first + j);
            p[0] = rad * cos(a);
            p[1] = rad * sin(a);
            p[2] = 0.0;
        }
    }
    int32_t *t = m->tri;
    for (int q = 1; q <= n; q++) {
        int32_t in0 = q == 1 ? 0 : 1 + 3 * (q - 1) * (q - 2), out0 = 1 + 3 * q * (q - 1);
        int nin = 6 * (q - 1), nout = 6 * q;
        for (int s = 0; s < 6; s++) {
            /* Sector s of the strip between rings q - 1 and q, counter-
             * clockwise seen from +z (angles grow counter-clockwise). */
            for (int j = 0; j < q; j++) {
                int32_t i0 = q == 1 ? 0 : in0 + (s * (q - 1) + j) % nin;
                int32_t o0 = out0 + (s * q + j) % nout, o1 = out0 + (s * q + j + 1) % nout;
                t[0] = i0, t[1] = o0, t[2] = o1;
                t += 3;
                if (j < q - 1) {
                    int32_t i1 = in0 + (s * (q - 1) + j + 1) % nin;
                    t[0] = i0, t[1] = o1, t[2] = i1;
                    t += 3;
                }
            }
        }
    }
    return WSS_OK;
}

/* ------------------------------------------- lattice patches: box, genus3 */

/* Shapes made of planar quad grids on an integer lattice. Vertices are keyed
 * by their lattice point, so patches that meet share vertices exactly. */
typedef struct {
    int64_t *key;    /* per corner while building */
    int64_t nc, cap;
    int64_t dim;     /* lattice points per axis, for the keys */
} Patches;

static int patch_push(Patches *p, int64_t x, int64_t y, int64_t z)
{
    if (p->nc == p->cap) {
        int64_t cap = p->cap ? 2 * p->cap : 4096;
        int64_t *k = realloc(p->key, (size_t)cap * sizeof *k);
        if (!k)
            return WSS_ERR_NOMEM;
        p->key = k;
        p->cap = cap;
    }
    p->key[p->nc++] = (x * p->dim + y) * p->dim + z;
    return WSS_OK;
}

/* A grid of nu x nv cells from lattice point o along steps du, dv; its
 * triangles face along du x dv. */
static int patch_grid(Patches *p, const int o[3], const int du[3], const int dv[3], int nu, int nv)
{
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < nv; j++) {
            int64_t c[4][3];
            static const int ci[4] = {0, 1, 1, 0}, cj[4] = {0, 0, 1, 1};
            for (int q = 0; q < 4; q++)
                for (int a = 0; a < 3; a++)
                    c[q][a] = o[a] + (int64_t)(i + ci[q]) * du[a] + (int64_t)(j + cj[q]) * dv[a];
            static const int tri[6] = {0, 1, 2, 0, 2, 3};
            for (int q = 0; q < 6; q++)
                if (patch_push(p, c[tri[q]][0], c[tri[q]][1], c[tri[q]][2]) < 0)
                    return WSS_ERR_NOMEM;
        }
    return WSS_OK;
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* Welds the corners into a mesh: lattice point l goes to scale * l + shift. */
static int patch_finish(Patches *p, double scale, double shift, WssMesh *m)
{
    int64_t *uniq = malloc((size_t)(p->nc ? p->nc : 1) * sizeof *uniq);
    if (!uniq)
        return WSS_ERR_NOMEM;
    memcpy(uniq, p->key, (size_t)p->nc * sizeof *uniq);
    qsort(uniq, (size_t)p->nc, sizeof *uniq, cmp_i64);
    int64_t nu = 0;
    for (int64_t i = 0; i < p->nc; i++)
        if (nu == 0 || uniq[nu - 1] != uniq[i])
            uniq[nu++] = uniq[i];
    int r = wss_mesh_alloc(m, (int32_t)nu, (int32_t)(p->nc / 3));
    if (r < 0) {
        free(uniq);
        return r;
    }
    for (int64_t v = 0; v < nu; v++) {
        int64_t k = uniq[v];
        m->pos[3 * v + 2] = scale * (double)(k % p->dim) + shift;
        m->pos[3 * v + 1] = scale * (double)((k / p->dim) % p->dim) + shift;
        m->pos[3 * v + 0] = scale * (double)(k / p->dim / p->dim) + shift;
    }
    for (int64_t c = 0; c < p->nc; c++) {
        const int64_t *hit = bsearch(&p->key[c], uniq, (size_t)nu, sizeof *uniq, cmp_i64);
        m->tri[c] = (int32_t)(hit - uniq);
    }
    free(uniq);
    return WSS_OK;
}

static int make_box(int faces, WssMesh *m)
{
    /* 6 sides of n x n cells, 2 triangles each. */
    int n = (int)lround(sqrt(faces / 12.0));
    if (n < 1)
        n = 1;
    Patches p = {NULL, 0, 0, n + 1};
    /* Each side: origin, then two steps whose cross product is outward. */
    static const int sides[6][3][3] = {
        {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  /* z = n, +z */
        {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}},  /* z = 0, -z */
        {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},  /* x = n, +x */
        {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}},  /* x = 0, -x */
        {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}},  /* y = n, +y */
        {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}},  /* y = 0, -y */
    };
    int r = WSS_OK;
    for (int s = 0; s < 6 && r == WSS_OK; s++) {
        int o[3] = {sides[s][0][0] * n, sides[s][0][1] * n, sides[s][0][2] * n};
        r = patch_grid(&p, o, sides[s][1], sides[s][2], n, n);
    }
    if (r == WSS_OK)
        r = patch_finish(&p, 2.0 / n, -1.0, m);
    free(p.key);
    return r;
}

/* A 7 x 3 slab of unit cells, one cell thick, with through-holes in cells
 * (1,1), (3,1), (5,1): every hole is ringed by solid cells, so the surface
 * is a closed 2-manifold of genus 3. */
static int solid_cell(int x, int y)
{
    if (x < 0 || x >= 7 || y < 0 || y >= 3)
        return 0;
    return !(y == 1 && (x == 1 || x == 3 || x == 5));
}

static int make_genus3(int faces, WssMesh *m)
{
    /* 18 solid cells top and bottom, 32 wall cells, s x s sub-cells each,
     * 2 triangles a sub-cell: 136 s^2. */
    int s = (int)lround(sqrt(faces / 136.0));
    if (s < 1)
        s = 1;
    Patches p = {NULL, 0, 0, 7 * (int64_t)s + 1};
    int r = WSS_OK;
    const int ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1};
    const int nx[3] = {-1, 0, 0}, ny[3] = {0, -1, 0};
    for (int x = 0; x < 7 && r == WSS_OK; x++)
        for (int y = 0; y < 3 && r == WSS_OK; y++) {
            if (!solid_cell(x, y))
                continue;
            int X = x * s, Y = y * s;
            int top[3] = {X, Y, s}, bot[3] = {X, Y, 0};
            r = patch_grid(&p, top, ex, ey, s, s);
            if (r == WSS_OK)
                r = patch_grid(&p, bot, ey, ex, s, s);
            /* Walls where the neighbour is empty, facing it. */
            if (r == WSS_OK && !solid_cell(x + 1, y)) {
                int o[3] = {X + s, Y, 0};
                r = patch_grid(&p, o, ey, ez, s, s);
            }
            if (r == WSS_OK && !solid_cell(x - 1, y)) {
                int o[3] = {X, Y + s, 0};
                r = patch_grid(&p, o, ny, ez, s, s);
            }
            if (r == WSS_OK && !solid_cell(x, y + 1)) {
                int o[3] = {X + s, Y + s, 0};
                r = patch_grid(&p, o, nx, ez, s, s);
            }
            if (r == WSS_OK && !solid_cell(x, y - 1)) {
                int o[3] = {X, Y, 0};
                r = patch_grid(&p, o, ex, ez, s, s);
            }
        }
    if (r == WSS_OK)
        r = patch_finish(&p, 1.0 / s, 0.0, m);
    free(p.key);
    return r;
}

int wss_shape_make(WssShape shape, int faces, WssMesh *m)
{
    if (!m)
        return WSS_ERR_INVAL;
    memset(m, 0, sizeof *m);
    if (faces > MAX_FACES)
        return WSS_ERR_LIMIT;
    switch (shape) {
    case WSS_SHAPE_SPHERE: return make_sphere(faces, m);
    case WSS_SHAPE_TORUS: return make_torus(faces, m);
    case WSS_SHAPE_BOX: return make_box(faces, m);
    case WSS_SHAPE_DISK: return make_disk(faces, m);
    case WSS_SHAPE_GENUS3: return make_genus3(faces, m);
    default: return WSS_ERR_INVAL;
    }
}
