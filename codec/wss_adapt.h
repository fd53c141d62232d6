/*
 * WSS adapt: non-uniform and view-dependent selection of a semi-regular mesh
 * (Tack et al. 2004, section 5.2, Figures 11-13 and 15).
 *
 * Criteria run on the base mesh only and leave one code byte per base
 * triangle; the code of every finer triangle follows from its mother's
 * (inheritance, Figure 13), so the drawn triangles of any level are known
 * without looking at neighbours again, and their number can be counted
 * without subdividing anything (the table of Figure 15).
 *
 * The drawn mesh is always conforming: every edge of it is shared by exactly
 * two drawn triangles on a closed mesh (no crack, no T-junction), except where
 * view dependence drops whole back-facing base triangles.
 *
 * Positions: a drawn triangle of level j names vertex ids of the semi-regular
 * mesh (nested numbering: a coarse vertex keeps its id at every finer level).
 * A mixed-level mesh draws each vertex at the position of the finest level at
 * which a drawn triangle uses it (vlevel below). One id has one position, so
 * the geometry is as crack-free as the topology, and a base triangle needs
 * decoding only to the finest level of its own drawn triangles.
 *
 * Conventions as in wss_codec.h: int returns 0 or a negative WSS_ERR_* code;
 * pointers passed in stay owned by the caller and are only read during the
 * call unless a function says otherwise.
 */
#ifndef WSS_ADAPT_H
#define WSS_ADAPT_H

#include <stddef.h>
#include <stdint.h>

#include "wss_codec.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * The code byte of a triangle (base triangle or any descendant), relative to
 * its corners 0, 1, 2 in counter-clockwise order and its edges k = (k, k+1):
 *   bits 0-2  WSS_ADAPT_HOT(i):   corner i lies on a split base edge (an end
 *                                 point included): triangles around it refine;
 *   bits 3-5  WSS_ADAPT_SPLIT(k): edge k lies on a split base edge (then both
 *                                 its corners are hot);
 *   bit 7     WSS_ADAPT_DROP:     base triangle dropped (view dependence).
 * A triangle whose three edges are split is refined uniformly (code 1111 for
 * all its descendants).
 */
#define WSS_ADAPT_HOT(i) (1u << (i))
#define WSS_ADAPT_SPLIT(k) (1u << (3 + (k)))
#define WSS_ADAPT_DROP 0x80u

/*
 * The 4-bit subdivision code of Figure 11 for a triangle with code byte c:
 * bit i (i = 0, 1, 2) selects the corner child at corner i, bit 3 the inner
 * child. 0000: the triangle is drawn whole. One corner bit (one hot corner,
 * Figure 11.2): that corner child plus two temporary triangles for the rest.
 * Two or more bits: the four children are drawn, the selected ones refined
 * further; 1111 when every edge is split (Figure 11.8).
 */
unsigned wss_adapt_code4(unsigned c);

/* Code byte of child i (0, 1, 2: corner children, 3: inner child; corner
 * order as in the mother, inner child's corners are the midpoints of edges
 * 0, 1, 2) of a triangle with code byte c (Figure 13's inheritance). */
unsigned wss_adapt_child_code(unsigned c, int i);

/* ---------------------------------------------------------- criteria */

/* The criteria's view of one object, built once from its semi-regular mesh.
 * Opaque; holds the base normals, the edges sorted by dihedral dot product,
 * and per base triangle a cone of normals and a bounding sphere of its
 * patch. */
typedef struct WssAdapt WssAdapt;

/* Builds the criteria for sr (which must stay alive and unchanged while the
 * context is used) drawn up to `level` (<= sr->levels). lat maps world
 * coordinates (the eye) to sr's lattice. The cones cover the faces of every
 * level 0..level whose positions sr holds, widened by a margin (see adapt_criteria.c);
 * with only level 0 present they are the base normal plus that margin. */
int wss_adapt_open(const WssSemiRegular *sr, const WssLattice *lat, int level, WssAdapt **out);
void wss_adapt_close(WssAdapt *a);

/* How the static criterion ranks the base edges; eps_t is the share split,
 * highest ranked first, with either (0: the base mesh, 1: uniform). */
typedef enum WssAdaptCriterion {
    WSS_ADAPT_CURVATURE = 0, /* lowest normal dot product of the two faces first (default) */
    WSS_ADAPT_DETAIL,        /* largest decoded detail first: summed distance of the odd
                                vertices of levels 1..the context's level inside the edge's
                                two faces from their parent edges' midpoints (what the
                                flat unsplit patch misses); needs those levels' positions,
                                else ranks like the edge index */
} WssAdaptCriterion;

/* Chooses the ranking every later call on a uses (codes, options, builds);
 * the default is WSS_ADAPT_CURVATURE. */
int wss_adapt_set_criterion(WssAdapt *a, WssAdaptCriterion c);

/* What to select. */
typedef struct WssAdaptParams {
    int level;           /* finest level drawn, 0..the context's level */
    double eps_t;        /* curvature threshold in [0, 1]: 0 the base mesh, 1 uniform
                            subdivision to `level`; in between, the share of base edges
                            split, in the context's ranking (wss_adapt_set_criterion;
                            default most bent, lowest normal dot product, first) */
    int view_dependent;  /* 1: also split silhouette edges and drop back-facing base
                            triangles for the eye below; default 0 */
    double eye[3];       /* camera position, world coordinates (view_dependent only) */
    int nplanes;         /* view_dependent only: 0 (default) or up to 6 half-spaces of
                            the view frustum, world coordinates, plane[k] = (a, b, c, d)
                            with a x + b y + c z + d >= 0 inside; a base triangle whose
                            patch's bounding sphere lies wholly outside one of them is
                            dropped like a back-facing one (nothing outside the frustum
                            is refined or drawn) */
    double plane[6][4];
} WssAdaptParams;

/* Fills codes[nbf] (code bytes of the base triangles) for p. With view
 * dependence, base triangles are dropped when they face away by
 * WSS_ADAPT_LAG_ANGLE more than the cone test needs (what wss_adapt_build
 * draws when it rebuilds, and what the options count). */
int wss_adapt_codes(const WssAdapt *a, const WssAdaptParams *p, uint8_t *codes);

/* The normal dot product below which an edge is split at eps_t (edges at the
 * threshold split by rank): the curvature criterion's threshold eps_t maps to
 * (whatever criterion is set). */
double wss_adapt_dot_threshold(const WssAdapt *a, double eps_t);

/* Codes from an explicit set of split base edges (split[nbe], 1 = split),
 * for tests and tools: hot corners and split-edge bits derived as for the
 * criteria; drop, if not NULL, marks base triangles dropped (nbf, 1 = drop). */
int wss_adapt_codes_from_edges(const WssSemiRegular *sr, const uint8_t *split,
                               const uint8_t *drop, uint8_t *codes);

/* ---------------------------------------------------------- counting */

/* Triangles and vertices the selection of codes at `level` draws, counted on
 * the base mesh alone (no subdivision): per base triangle from a table over
 * (code byte, levels left), vertices by Euler's formula per patch. Either
 * output may be NULL. sr needs only its topology. */
int wss_adapt_count(const WssSemiRegular *sr, int level, const uint8_t *codes,
                    int64_t *triangles, int64_t *vertices);

/* ---------------------------------------------------------- selection */

/*
 * (a) Selection from a uniformly decoded mesh: the drawn triangles of codes
 * at `level` (<= sr->levels) as sr vertex ids, base triangle by base
 * triangle, counter-clockwise. tri: caller-owned, room for 3 * max_tri ids
 * (wss_adapt_count gives the number); *nf receives the count
 * (WSS_ERR_LIMIT if max_tri is too small). vlevel, if not NULL, has sr->nv[level]
 * entries and receives per vertex id the level whose position it is drawn
 * at (-1: unused). sr needs only its topology.
 */
int wss_adapt_select(const WssSemiRegular *sr, int level, const uint8_t *codes, int32_t *tri,
                     int64_t max_tri, int64_t *nf, int8_t *vlevel);

/*
 * (b) What a partial decoder must produce: need[t] (nbf entries) receives
 * the finest level whose positions the selection reads inside base triangle
 * t (-1: t dropped). Decoding each base triangle's lattice to need[t] (and
 * nothing else) is enough for wss_adapt_mesh to give the same mesh as from
 * the uniform decode. Returns, in *points (if not NULL), the lattice points
 * that decode holds (sum over t of the points of t's grid at need[t]).
 */
int wss_adapt_needed(const WssSemiRegular *sr, int level, const uint8_t *codes, int8_t *need,
                     int64_t *points);

/* The drawn mesh in world coordinates: the nf triangles tri selected at
 * `level` (from wss_adapt_select) renumbered over the vertices they use, in
 * order of first use, each at sr->pos[vlevel[id]] (which sr must hold for
 * those vertices). *out is overwritten; vmap, if not NULL, receives the sr id
 * of each output vertex (out->nv entries, malloc'ed, the caller frees). */
int wss_adapt_mesh(const WssSemiRegular *sr, const WssLattice *lat, int level, const int32_t *tri,
                   int64_t nf, const int8_t *vlevel, WssMesh *out, int32_t **vmap);

/*
 * The fast selection (same output as wss_adapt_select): per code byte, the
 * drawn triangles of one base triangle at `level` as indices into its grid,
 * built once; selecting then copies them through each base triangle's ids.
 * Fields are read-only to users.
 */
typedef struct WssAdaptTemplates {
    int level;
    int64_t first[65];   /* triangles of code c: first[c] .. first[c + 1] - 1 */
    int32_t *index;      /* 3 grid indices per template triangle */
    int8_t *tri_level;   /* each template triangle's level */
} WssAdaptTemplates;

int wss_adapt_templates_build(const WssSemiRegular *sr, int level, WssAdaptTemplates *out);
void wss_adapt_templates_free(WssAdaptTemplates *t);

/* wss_adapt_select through templates built for sr at tp->level. */
int wss_adapt_select_fast(const WssSemiRegular *sr, const WssAdaptTemplates *tp, const uint8_t *codes,
                          int32_t *tri, int64_t max_tri, int64_t *nf, int8_t *vlevel);

/* With view dependence, wss_adapt_build keeps its last mesh (changed = 0)
 * without running the criteria while the eye has turned by less than half
 * WSS_ADAPT_LAG_ANGLE since that mesh was built, seen from any point of the
 * object (the silhouette's splits then lag by that much); beyond, it keeps
 * it while no base triangle it dropped has turned towards the eye and it
 * lacks at most this share of the split edges the eye now asks for. */
#define WSS_ADAPT_LAG 0.10
/* and its rebuilt meshes drop only base triangles that face away by this
 * many more radians than the cone test needs, so they stay valid while the
 * eye turns by about as much. */
#define WSS_ADAPT_LAG_ANGLE 0.15

/*
 * The one call for a player: codes for p, fast selection, and the drawn mesh
 * renumbered over its vertices (first-use order, as wss_adapt_mesh) with
 * float world positions and normals (each vertex at its vlevel). The arrays are owned by
 * the context and valid until its next build or close; they grow only when a
 * larger selection than any before is built. The context needs positions of
 * every level 0..its level (a uniform decode).
 */
typedef struct WssAdaptDrawn {
    int32_t nv, nf;
    const float *pos;    /* 3 * nv world coordinates */
    const float *normal; /* 3 * nv unit vertex normals: each vertex's area-weighted normal
                            in the uniform mesh of the level it is drawn at (computed once
                            per level at open, so a rebuild sums no normals) */
    const int32_t *tri;  /* 3 * nf indices into pos, counter-clockwise */
    const int32_t *ids;  /* nv semi-regular vertex ids */
    const uint8_t *codes;/* nbf code bytes the mesh was built from */
    int changed;         /* 0: the last build is returned as it was: same codes at the
                            same level (section 5.2.4: adapt only on change), or, with
                            view dependence, still valid within WSS_ADAPT_LAG */
} WssAdaptDrawn;

int wss_adapt_build(WssAdapt *a, const WssAdaptParams *p, WssAdaptDrawn *out);

/* Builds now the selection templates of every level of the context, which
 * wss_adapt_build otherwise builds on the first build of each level (a
 * player calls it at load, out of the frames' time). */
int wss_adapt_prepare(WssAdapt *a);

/* ---------------------------------------------------------- options */

/* One operating point of an object. */
typedef struct WssAdaptOption {
    int level;
    double eps_t;
    int view_dependent;
    int64_t triangles, vertices;   /* counted by wss_adapt_count */
} WssAdaptOption;

/* The grid of eps_t values options are listed at: 0, 1/32, ..., 1. */
#define WSS_ADAPT_EPS_STEPS 32

/*
 * Operating points for a controller: every level 0..max_level at every eps_t
 * of the grid, without view dependence and, when eye is not NULL, with it
 * (eye in world coordinates). Duplicates (same level, same counts, same
 * view dependence) keep the highest eps_t. Sorted by triangles (then by
 * higher eps_t), so a controller picks, among those that fit, the highest
 * eps_t. Returns the number written (at most max_opts) or a negative code.
 */
int wss_adapt_options(const WssAdapt *a, const double *eye, int max_level, WssAdaptOption *opts,
                      int max_opts);

/* The same with the view of `view` (its eye and frustum planes; level and
 * eps_t are ignored): view-dependent options counted as wss_adapt_build
 * draws them for that view, and the static ones unless view->view_dependent
 * is 1 (then only the view-dependent ones). view NULL: static options only. */
int wss_adapt_options_view(const WssAdapt *a, const WssAdaptParams *view, int max_level,
                           WssAdaptOption *opts, int max_opts);

/*
 * Incremental listing of the view-dependent options (a player lists them
 * again whenever the view moves). The lister keeps, per eps_t step and
 * level, the counts and each base triangle's view state (dropped, silhouette
 * edges, silhouette-hot corners); a new view counts again only the base
 * triangles whose own view state or whose corners' changed, and their edge
 * neighbours. The options are those of wss_adapt_options_view(a, view with
 * view_dependent = 1, max_level, ...), equal option for option. The lister
 * reads a, which must outlive it; a change of a's criterion makes the next
 * listing count every triangle. *recounted (if not NULL) receives the base
 * triangles counted again (all of them on the first listing).
 */
typedef struct WssAdaptLister WssAdaptLister;

int wss_adapt_lister_open(const WssAdapt *a, int max_level, WssAdaptLister **out);
void wss_adapt_lister_close(WssAdaptLister *l);
int wss_adapt_lister_options(WssAdaptLister *l, const WssAdaptParams *view, WssAdaptOption *opts,
                             int max_opts, int64_t *recounted);

/* ---------------------------------------------------------- error removed */

/*
 * What a selection buys, as geometry: per base triangle (patch) t and level
 * j, the error volume level j's new vertices remove in t (the patch's area
 * times the mean distance of those vertices from the midpoints of their
 * parent edges at level j - 1: the Loop displacement plus the decoded
 * detail, what the flat coarser patch misses), and per (level k, code byte
 * c) the share of a patch's level-j vertices that the selection at level k
 * draws. Built once per object from the decoded levels; an option's error
 * removed is then a sum over its patches (wss_adapt_errors_removed), the
 * same measure for uniform and non-uniform options. World units. Fields are
 * read-only to users.
 */
typedef struct WssAdaptErrors {
    int level;        /* levels 0..level tabulated */
    int32_t nbf;
    double *patch;    /* nbf * (level + 1): patch[t * (level + 1) + j], world units^3;
                         0 at j = 0 and where sr lacks level j or j - 1 */
    double *share;    /* (level + 1) * 64 * (level + 1):
                         share[(k * 64 + c) * (level + 1) + j] in [0, 1] */
    double *uniform;  /* level + 1: removed by uniform level k (every patch, levels 1..k) */
    double area;      /* summed base triangle areas, world units^2 */
} WssAdaptErrors;

/* Builds e for sr (positions of levels 0..level, or as many as sr holds)
 * with lattice lat; sr is only read during the call. */
int wss_adapt_errors_build(const WssSemiRegular *sr, const WssLattice *lat, int level,
                           WssAdaptErrors *e);
void wss_adapt_errors_free(WssAdaptErrors *e);

/* Error volume (world units^3) the selection of codes (nbf code bytes, as
 * wss_adapt_codes fills them) at `level` (<= e->level) removes: over the
 * base triangles not dropped, the sum over j = 1..level of the share of
 * level j its code draws times its patch[j]. Equals e->uniform[level] for
 * uniform codes; 0 for the base mesh or on bad arguments. */
double wss_adapt_errors_removed(const WssAdaptErrors *e, int level, const uint8_t *codes);

#ifdef __cplusplus
}
#endif

#endif /* WSS_ADAPT_H */
