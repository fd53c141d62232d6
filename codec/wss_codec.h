/*
 * WSS codec: triangle meshes, semi-regular meshes and bit-exact Loop synthesis.
 *
 * This is the one header users of the codec library include. Conventions:
 * - every function that can fail returns int: 0 on success or a negative
 *   WSS_ERR_* code; wss_strerror() names the code. Where a function takes
 *   `char *err, size_t errlen`, it also writes one line saying what was wrong
 *   (which file, which element) into that caller-owned buffer; err may be NULL.
 * - buffers a function returns are owned by the caller and freed with the
 *   matching wss_*_free() function.
 */
#ifndef WSS_CODEC_H
#define WSS_CODEC_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- errors */

enum {
    WSS_OK = 0,
    WSS_ERR_INVAL = -1,           /* bad argument */
    WSS_ERR_NOMEM = -2,           /* allocation failed */
    WSS_ERR_IO = -3,              /* file missing, unreadable or unwritable */
    WSS_ERR_PARSE = -4,           /* the file is not a mesh in a known format */
    WSS_ERR_EMPTY = -5,           /* no vertices or no faces */
    WSS_ERR_NONFINITE = -6,       /* a coordinate is NaN or infinite */
    WSS_ERR_INDEX = -7,           /* a face refers to a vertex that does not exist */
    WSS_ERR_DEGENERATE = -8,      /* a face repeats a vertex or has zero area */
    WSS_ERR_NONMANIFOLD_EDGE = -9,   /* an edge has more than two faces, or two
                                        faces that run it the same way */
    WSS_ERR_NONMANIFOLD_VERTEX = -10, /* a vertex's faces form more than one fan */
    WSS_ERR_VALENCE = -11,        /* a vertex has more neighbours than the weight tables cover */
    WSS_ERR_LIMIT = -12,          /* a size or level beyond what is supported */
    WSS_ERR_UNSUPPORTED = -13,    /* a format or feature this build lacks */
    WSS_ERR_CORRUPT = -14,        /* a stream is damaged or not a WSS stream */
};

/* A short, static English description of an error code. Never NULL. */
const char *wss_strerror(int code);

/* --------------------------------------------------------- triangle mesh */

/* A plain indexed triangle mesh. Faces are counter-clockwise seen from
 * outside. pos and tri are owned by the mesh (free with wss_mesh_free). */
typedef struct WssMesh {
    int32_t nv;      /* number of vertices */
    int32_t nf;      /* number of triangles */
    double *pos;     /* nv * 3 coordinates, x y z per vertex */
    int32_t *tri;    /* nf * 3 vertex indices */
} WssMesh;

/* Allocates room for nv vertices and nf triangles (contents undefined).
 * On failure *m is left empty. */
int wss_mesh_alloc(WssMesh *m, int32_t nv, int32_t nf);

/* Frees the arrays and zeroes *m. m may be NULL or already empty. */
void wss_mesh_free(WssMesh *m);

/* Checks that the mesh is one the codec accepts: at least one face, finite
 * coordinates, indices in range, no face repeating a vertex or with zero area,
 * every edge used by at most two faces in opposite directions, and every
 * vertex's faces forming a single fan. `what` names the mesh in the message
 * (e.g. its file name); it may be NULL. */
int wss_mesh_validate(const WssMesh *m, const char *what, char *err, size_t errlen);

/* Reads an OFF, OBJ, PLY or STL file (chosen by its extension) through
 * OpenMesh's readers. Polygons are split into triangle fans. The raw indices
 * are validated with wss_mesh_validate before anything else is done with
 * them. On failure *m is left empty and err names the file and the problem. */
int wss_mesh_read(const char *path, WssMesh *m, char *err, size_t errlen);

/* Writes a mesh as OFF, OBJ, PLY or STL, chosen by the extension of path.
 * The file is written to a temporary name beside it and renamed, so a failed
 * write leaves no half-written file. */
int wss_mesh_write(const char *path, const WssMesh *m, char *err, size_t errlen);

/* Axis-aligned bounding box of the vertices: lo[3], hi[3]. */
void wss_mesh_bounds(const WssMesh *m, double lo[3], double hi[3]);

/* Removes vertices no face refers to, renumbering the faces. */
int wss_mesh_compact(WssMesh *m);

/* Deep copy; *dst is overwritten (not freed first). */
int wss_mesh_copy(WssMesh *dst, const WssMesh *src);

/* ------------------------------------------------------------ decimation */

/* Quadric-error decimation (Garland and Heckbert 1997) with OpenMesh's
 * decimater to about target_faces triangles. The topology is kept (genus,
 * boundary loops), boundary vertices stay on the boundary, collapses that
 * flip a normal or make slivers are refused. The result may have more faces
 * than asked when no further collapse is legal. in is not modified; *out is
 * overwritten. */
int wss_decimate(const WssMesh *in, int32_t target_faces, WssMesh *out,
                 char *err, size_t errlen);

/* ---------------------------------------------------------------- metric */

/* Distances between two surfaces (Metro's symmetric L2, Cignoni et al. 1998):
 * dense area-uniform samples on each surface, closest points on the other
 * through Embree point queries. All distances are in the units of the meshes. */
typedef struct WssDistance {
    double rms_ab, rms_ba;   /* one-sided RMS: samples of a to b, of b to a */
    double rms;              /* symmetric RMS: the larger of the two */
    double hausdorff;        /* largest sampled distance, either way */
    double mean;             /* mean of the two one-sided mean distances */
    double diag;             /* bounding-box diagonal of a (the reference) */
    double psnr;             /* 20 log10(diag / rms); +inf when rms is 0 */
    int64_t samples_a, samples_b;
} WssDistance;

/* samples_per_mesh: samples on each surface (0: a default of 1,000,000 or
 * 10 per face, whichever is more). Deterministic for the same inputs. */
int wss_distance(const WssMesh *a, const WssMesh *b, int64_t samples_per_mesh,
                 WssDistance *d, char *err, size_t errlen);

/* ------------------------------------------------------ procedural shapes */

typedef enum WssShape {
    WSS_SHAPE_SPHERE = 0,   /* icosphere, closed, genus 0 */
    WSS_SHAPE_TORUS,        /* closed, genus 1 */
    WSS_SHAPE_BOX,          /* cube with sharp corners and edges */
    WSS_SHAPE_DISK,         /* open disk: one boundary loop */
    WSS_SHAPE_GENUS3,       /* closed, genus 3: a slab with three holes */
    WSS_SHAPE_COUNT
} WssShape;

/* Builds a procedural shape with roughly `faces` triangles (at least a
 * shape-specific minimum). Deterministic: same arguments, same mesh. */
int wss_shape_make(WssShape shape, int faces, WssMesh *m);

/* The shape's name ("sphere", "torus", "box", "disk", "genus3"), or NULL. */
const char *wss_shape_name(WssShape shape);

/* The shape with that name, or -1. */
int wss_shape_from_name(const char *name);

/* ------------------------------------------------------ quantisation lattice */

/* Guard bits carried below the lattice unit by every synthesised coordinate,
 * so that rounding does not build up across levels. */
#define WSS_GUARD_BITS 8

/* The integer lattice coordinates live on. A lattice coordinate q (int32,
 * with WSS_GUARD_BITS fractional bits) stands for the point
 *     origin + step * q / 2^WSS_GUARD_BITS.
 * bits is the number of bits spanning the longest side of the box. */
typedef struct WssLattice {
    double origin[3];   /* lower corner of the bounding box */
    double step;        /* size of one lattice unit */
    int bits;           /* lattice bits over the longest side (8..22) */
} WssLattice;

/* Fits a lattice of `bits` bits to the bounding box of m. */
int wss_lattice_fit(const WssMesh *m, int bits, WssLattice *lat);

/* World point to lattice coordinate, rounded to a whole lattice unit (the low
 * WSS_GUARD_BITS bits are zero), and back. */
void wss_lattice_quantise(const WssLattice *lat, const double p[3], int32_t q[3]);
void wss_lattice_point(const WssLattice *lat, const int32_t q[3], double p[3]);

/* --------------------------------------------------------- semi-regular mesh */

#define WSS_MAX_LEVELS 8      /* finest subdivision level supported */
#define WSS_MAX_VALENCE 128   /* largest base vertex valence the weight tables cover */

/*
 * A semi-regular mesh: a base triangle mesh (level 0) and its uniform
 * subdivisions. Vertex numbering is nested: level j+1 has the vertices of
 * level j (same numbers) followed by one new vertex per edge of level j, in
 * the order documented in conformance/SPEC.md (new vertices on base edges by
 * base edge, then new vertices inside base triangles by triangle). Every
 * vertex of level j is also addressed by (base triangle t, u, v), its
 * barycentric lattice position: with n = 2^j, 0 <= u, v and u + v <= n, the
 * point corner0 + u/n (corner1 - corner0) + v/n (corner2 - corner0).
 * Triangles of level j are listed base triangle by base triangle, each as the
 * n^2 lattice triangles of its grid, so a region of base triangles is a
 * contiguous range.
 *
 * Positions are kept per level (even vertices move from level to level, Loop
 * being approximating). The struct is read-only to users; build and free it
 * with the functions below.
 */
typedef struct WssSemiRegular WssSemiRegular;

struct WssSemiRegular {
    int32_t nbv, nbf, nbe;      /* base vertices, triangles, edges */
    int32_t *base_tri;          /* 3 * nbf corners */
    int32_t *base_edge;         /* 2 * nbe endpoints, lower id first */
    int32_t *edge_face;         /* 2 * nbe: the faces beside an edge, -1 on a boundary */
    int32_t *face_edge;         /* 3 * nbf: edge k of face f joins its corners k and k+1 (mod 3) */
    int levels;                 /* finest level whose topology is built */
    int32_t nv[WSS_MAX_LEVELS + 1];   /* vertices of each level */
    int64_t nf[WSS_MAX_LEVELS + 1];   /* triangles of each level */
    int32_t *pos[WSS_MAX_LEVELS + 1]; /* 3 * nv[j] lattice coordinates of level j, or NULL */
    struct WssSrTopology *topo;       /* stencils and lattice maps (private) */
};

/* Builds the topology of a semi-regular mesh over the base triangles tri
 * (nbf faces over nbv vertices) up to `levels`. The base must pass
 * wss_mesh_validate's topology checks, every vertex must be used, and no
 * vertex may have more than WSS_MAX_VALENCE neighbours. tri is copied. */
int wss_sr_create(const int32_t *tri, int32_t nbf, int32_t nbv, int levels,
                  WssSemiRegular **out, char *err, size_t errlen);

void wss_sr_free(WssSemiRegular *sr);

/* Sets level 0's positions (3 * nbv lattice coordinates, copied). */
int wss_sr_set_base(WssSemiRegular *sr, const int32_t *q);

/* Loop prediction: computes pos[j + 1] from pos[j] with the fixed-point Loop
 * masks of the spec (even and odd rules, boundary creases). pos[j + 1] is
 * allocated on first use. Details, where a decoder has them, are added to
 * pos[j + 1] afterwards. */
int wss_loop_predict(WssSemiRegular *sr, int j);

/* The same through the plain reference kernel (generic adjacency, no
 * precomputed stencils); bit-identical to wss_loop_predict. */
int wss_loop_predict_ref(WssSemiRegular *sr, int j);

/* Loop limit positions of level j's vertices (3 * nv[j] lattice coordinates,
 * caller-owned) and, if normals is not NULL, unit limit normals (3 * nv[j]). */
int wss_loop_limit(const WssSemiRegular *sr, int j, int32_t *limit, float *normals);

/* Allocates a buffer for a large mesh array (huge pages where the system has
 * them, which makes first use of a fresh level much cheaper). Free with free(). */
void *wss_buffer_alloc(size_t bytes);

/* Triangles of level j (3 * nf[j] vertex ids, caller-owned buffer). */
int wss_sr_triangles(const WssSemiRegular *sr, int j, int32_t *tri);

/* Vertex id of lattice point (t, u, v) of level j, or -1 when out of range. */
int32_t wss_sr_vertex(const WssSemiRegular *sr, int j, int32_t t, int32_t u, int32_t v);

/* Where vertex id was born: the level b at which it first appears and its
 * lattice position (t, u, v) at that level (for a vertex shared by several
 * base triangles, its position in one of them). */
int wss_sr_locate(const WssSemiRegular *sr, int32_t id, int *level, int32_t *t, int32_t *u,
                  int32_t *v);

/* The two level-j vertices whose edge vertex id (nv[j] <= id < nv[j + 1]) of
 * level j + 1 is the midpoint. */
int wss_sr_parent_edge(const WssSemiRegular *sr, int j, int32_t id, int32_t ab[2]);

/* Level j as a plain mesh in world coordinates (limit positions if limit). */
int wss_sr_to_mesh(const WssSemiRegular *sr, const WssLattice *lat, int j, int limit,
                   WssMesh *out);

/* One call for tools: quantise `in` to a lattice of `bits` bits (0: 16),
 * Loop-subdivide it `levels` times and return the finest level (its limit
 * positions if limit) in world coordinates. */
int wss_subdivide_mesh(const WssMesh *in, int levels, int bits, int limit, WssMesh *out,
                       char *err, size_t errlen);

/* ------------------------------------------------------------- coded mesh */

/* Everything a WSS stream carries, decoded: the lattice, the base mesh (in
 * the order the base coder returns it, which the whole encoder works in),
 * and quantised wavelet coefficients per level. The stream formats (v0 now,
 * the embedded v1 later) write and read this; the encoder fills it, the
 * decoder's synthesis (wss_reconstruct) consumes it. */
typedef struct WssCoded {
    WssLattice lattice;
    int32_t nbv, nbf;        /* base vertices and triangles */
    int32_t *base_q;         /* 3 * nbv lattice coordinates (whole lattice units: low
                                WSS_GUARD_BITS bits zero) */
    int32_t *base_tri;       /* 3 * nbf vertex ids */
    int levels;              /* finest level with coefficients (0: base only) */
    int32_t quant_step;      /* detail quantisation step, in 1/2^WSS_GUARD_BITS lattice units */
    int base_shift;          /* progressive base (version 1, SPEC 10.9): the base chunk codes
                                the coordinates without their base_shift low bits, which follow
                                as bit planes among the layers; the base is numbered in the
                                canonical order of that coarse base. 0: coded whole */
    /* coeff[j] (j = 1..levels): 3 integers per vertex of level j (nv[j] of the
     * semi-regular mesh over the base): the detail's components along the
     * local normal, first and second tangent, in units of quant_step.
     * coeff[0] is unused (NULL). Freed by wss_coded_free only: a region
     * decode's may lie in one block of pages with the mesh's positions. */
    int32_t *coeff[WSS_MAX_LEVELS + 1];
    /* Filled by the version-1 reader (NULL / 0 otherwise): the region of
     * each base face and, per region, whether its packets were decoded. */
    int32_t nregions;
    int32_t *face_region;     /* nbf region numbers */
    uint8_t *region_decoded;  /* nregions flags: decoded at every level */
    uint8_t *region_levels;   /* nregions: the finest level whose packets of the
                                 region were decoded (0: none); the margin of a
                                 region decode thins out with the level (SPEC 10.7);
                                 with border precincts, those of its inner precinct */
    uint8_t *border_levels;   /* nregions, with border precincts (NULL without): the
                                 finest level whose border packets were decoded */
    int border_level;         /* with border precincts: the coarsest level that has
                                 them (the inner precincts of the levels below hold
                                 every vertex of their region, SPEC 10.3) */
    uint8_t *face_levels;     /* nbf, from a region decode with a restricted synthesis
                                 (NULL: every face at every level): the finest level at
                                 which wss_reconstruct synthesises (predicts) each base
                                 face; the vertices of no such face keep zero positions */
    uint8_t *face_detail_levels; /* nbf, with face_levels: the finest level at which
                                 the details are added on each face (SPEC 10.7; NULL:
                                 those of face_levels) */
    /* Private: the semi-regular mesh the version-1 reader built (topology
     * only), which wss_reconstruct takes over instead of building it again
     * when asked for the same level, and the block of pages a region
     * decode's coefficients lie in (shared with that mesh, so either can be
     * freed first); freed by wss_coded_free. */
    struct WssCodedCache *cache;
} WssCoded;

/* Frees the arrays and zeroes *c. */
void wss_coded_free(WssCoded *c);

/* ---------------------------------------------------------------- encoder */

typedef struct WssEncodeSettings {
    int32_t base_faces;  /* fewest base triangles: exceeded where fewer would lose a thin
                            part (SPEC section 9); default 0: 200 */
    int levels;          /* finest level, 1..WSS_MAX_LEVELS; default 4 */
    int bits;            /* lattice bits over the longest side, 8..22; default 16 */
    double quant;        /* detail quantisation step in lattice units; default 1.0 */
    int even_details;    /* 1: details on every vertex of a level; 0: on new (odd)
                            vertices only, even ones left where Loop puts them; default 1 */
    int base_shift;      /* low bits of the base coordinates sent as refinement planes of a
                            version-1 stream (SPEC 10.9), 0..15; fewer where the coarse base
                            would put two vertices on one point; default 9 */
    int base_by_rate;    /* 1: with the default base size, also encode the bases of the
                            bounds 1/96 and 1/128 and of the size ceiling (a quarter of the
                            faces within 200..2000) and keep the stream with the fewest
                            bytes at 60 dB (SPEC section 9; about four times the encoding
                            time and a measurement of each); default 0 */
    double base_bound;   /* the base's fidelity bound: every original vertex within this
                            share of the diagonal of the base (SPEC section 9); 0: the
                            default, 1/64 */
    int tip_rounds;      /* re-encodes at most this many times with the original vertices
                            near the output's flipped triangles kept in the base (thin
                            parts' tips, SPEC section 9); 0: never; default 3 */
    int lost_rounds;     /* re-encodes at most this many times with the original vertices
                            farthest from the output kept in the base (a part the base
                            lost, SPEC section 9); 0: never; default 2 */
    int verbose;         /* progress lines on stderr; default 0 */
} WssEncodeSettings;

void wss_encode_default_settings(WssEncodeSettings *s);

/* What the encoder measured, per level j (index j = 1..levels). */
typedef struct WssEncodeStats {
    int32_t base_faces;                      /* faces of the base actually used */
    int64_t samples[WSS_MAX_LEVELS + 1];     /* new surface samples (odd vertices) */
    int64_t fallbacks[WSS_MAX_LEVELS + 1];   /* samples the normal ray missed: closest point used */
    int64_t repaired[WSS_MAX_LEVELS + 1];    /* samples moved to undo a fold-over or wrong sheet */
    double remesh_rms[WSS_MAX_LEVELS + 1];   /* RMS distance, reconstruction to remesh targets,
                                                in lattice units */
    double even_rms[WSS_MAX_LEVELS + 1];     /* the same over even vertices only */
    double normal_energy[WSS_MAX_LEVELS + 1];/* share of detail energy in the normal component */
    char md5[WSS_MAX_LEVELS + 1][33];        /* md5 (wss_sr_md5) of the encoder's own
                                                reconstruction of each level: a decoder
                                                must reproduce it */
    double seconds;                          /* wall time of the whole encode */
    double cpu_seconds;                      /* processor time of the whole encode */
} WssEncodeStats;

/* Encodes `in` (validated, manifold) into *out. stats may be NULL. */
int wss_encode(const WssMesh *in, const WssEncodeSettings *s, WssCoded *out, WssEncodeStats *stats,
               char *err, size_t errlen);

/* ---------------------------------------------------------------- decoder */

/* Synthesis of a coded mesh up to `level` (<= c->levels): Loop prediction
 * of each level plus the level's details (unless details is 0: pure Loop
 * prediction from the base). The result is bit-exact (conformance/SPEC.md).
 * The first call at the level a version-1 reader built its mesh to takes
 * that mesh over from c (c->cache), so two threads must not reconstruct
 * from one WssCoded at the same time. */
int wss_reconstruct(const WssCoded *c, int level, int details, WssSemiRegular **out, char *err,
                    size_t errlen);

/* ---------------------------------------------------------- base coding */

/* Lossless coding of a base mesh's lattice integers with Draco (edgebreaker,
 * integer attribute, no quantisation). Draco may reorder vertices and faces:
 * the encoder continues from wss_base_decode's output, never from its input.
 * *bytes is malloc'ed (caller frees). */
int wss_base_encode(const int32_t *q, int32_t nv, const int32_t *tri, int32_t nf, uint8_t **bytes,
                    size_t *len, char *err, size_t errlen);
int wss_base_decode(const uint8_t *bytes, size_t len, int32_t **q, int32_t *nv, int32_t **tri,
                    int32_t *nf, char *err, size_t errlen);
/* The counts a base payload's Draco connectivity declares (its vertex slots
 * and faces), read without decoding it: a reader compares them with the
 * stream header's before letting Draco allocate for them. 0, or
 * WSS_ERR_CORRUPT when the payload is not a Draco 2.2 edgebreaker mesh. */
int wss_base_counts(const uint8_t *bytes, size_t len, int64_t *nverts, int64_t *nfaces);

/* ---------------------------------------------------------------- stream */

#define WSS_MAX_LAYERS 64   /* quality layers a version-1 stream may have */

/* Serialises a coded mesh as a stream (conformance/SPEC.md) with the default
 * write options: version 1, the embedded stream (section 10). *bytes is
 * malloc'ed (caller frees). */
int wss_stream_write(const WssCoded *c, uint8_t **bytes, size_t *len, char *err, size_t errlen);

/* Parses a stream of either version (by its header); `len` is the prefix
 * available. Counts and sizes are checked against the length before anything
 * is allocated. A stream cut short decodes what its complete parts hold
 * (version 0: whole levels; version 1: complete packets, with the bit planes
 * not received reconstructed at the middle of their interval) and returns
 * WSS_OK with *truncated = 1; c->levels says which levels it holds. Damaged
 * streams fail with WSS_ERR_CORRUPT. */
int wss_stream_read(const uint8_t *bytes, size_t len, WssCoded *c, int *truncated, char *err,
                    size_t errlen);

/* The layout of a stream without decoding its coefficients: header fields,
 * the size and checksum state of every part, and the vertex and triangle
 * counts of every level (from the base mesh, which is decoded when its
 * checksum holds). For wss-info and diagnostics. */
typedef struct WssStreamInfo {
    int version;
    int flags;
    WssLattice lattice;
    int32_t quant_step;
    int32_t nbv, nbf;                         /* base counts the header announces */
    int levels;                               /* levels the header announces */
    int complete_levels;                      /* levels whose chunks are wholly present */
    size_t total_bytes;                       /* bytes given */
    size_t header_bytes;                      /* fixed header, magic included */
    size_t part_bytes[WSS_MAX_LEVELS + 1];    /* [0]: base chunk, [j]: level j chunk
                                                 (chunk headers included; 0 if absent) */
    int part_crc_ok[WSS_MAX_LEVELS + 1];      /* 1 checksum holds, 0 mismatch, -1 absent */
    int base_decoded;                         /* the base mesh decoded and its topology holds */
    int32_t nv[WSS_MAX_LEVELS + 1];           /* vertices per level, when base_decoded */
    int64_t nf[WSS_MAX_LEVELS + 1];           /* triangles per level, when base_decoded */
    size_t trailing_bytes;                    /* bytes after the last announced level */
    /* Version 1 only (SPEC section 10). */
    int order;                                /* WSS_ORDER_QUALITY or WSS_ORDER_LEVEL */
    int top_plane, level_shift, tangent_shift;
    int nlayers;                              /* quality layers */
    int32_t nregions, region_size;            /* regions and the faces asked per region */
    size_t index_bytes;                       /* section tables, heads and checks included */
    size_t layer_bytes[WSS_MAX_LAYERS];       /* packet bytes per layer (complete packets) */
    int32_t packets, packets_nonempty;        /* complete packets listed */
    int base_shift, base_first_layer;         /* progressive base (SPEC 10.9): planes and the
                                                 layer of the first; 0, 0 without */
    size_t base_refine_bytes;                 /* its head and complete planes */
} WssStreamInfo;

/* Fills *info; fails (WSS_ERR_CORRUPT) only when the header itself is
 * unreadable (bad magic, version, header checksum, or cut short). */
int wss_stream_info(const uint8_t *bytes, size_t len, WssStreamInfo *info, char *err,
                    size_t errlen);

/* ------------------------------------------- embedded stream (version 1) */

/* The embedded stream (conformance/SPEC.md, section 10) is scalable by level,
 * by quality layer (bit planes) and by region (groups of base triangles):
 * packets (level, layer, region), each with its length and checksum in a
 * section table in front of it. These options choose how it is cut, and how
 * a decoder reads a part of it. */

/* Vertex rings of base faces around the faces a region decode must get
 * exactly right whose regions it must also decode (SPEC 10.7). */
#define WSS_REGION_MARGIN 4

enum { WSS_ORDER_QUALITY = 0, WSS_ORDER_LEVEL = 1 };

typedef struct WssWriteOptions {
    int version;        /* 1 (default): embedded; 0: the level-by-level version 0 */
    int order;          /* WSS_ORDER_QUALITY (default: layer by layer, so a byte prefix
                           gives the best quality for its size) or WSS_ORDER_LEVEL */
    int regions;        /* regions asked for, >= 1 (default 8); the partition makes
                           about this many (SPEC 10.3) */
    int level_shift;    /* layers by which each finer level's bit planes come later
                           than the coarser level's, 0..3 (default 1) */
    int tangent_shift;  /* layers by which tangent components come later than normal
                           ones, 0..8 (default 4: the best bytes at equal PSNR on bunny00,
                           RESULTS.md) */
    int base_layer_offset; /* layers by which a progressive base's planes come later than the
                              default rule puts them (SPEC 10.9), may be negative; default 0 */
    int border;         /* 1: border precincts (SPEC 10.3), each region's vertices within
                           3 edges of another region in packets of their own, so that a
                           region decode takes only those of its neighbours; 0: one
                           precinct per region */
    int whole;          /* 1 (default): the levels below the first with border precincts
                           (levels 1 and 2 of a stream of 3 or more) coded whole, as one
                           precinct (SPEC 10.3), which every decode reads; 0: by region */
} WssWriteOptions;

void wss_write_default_options(WssWriteOptions *o);

/* wss_stream_write with options (o NULL: the defaults). */
int wss_stream_write_ex(const WssCoded *c, const WssWriteOptions *o, uint8_t **bytes, size_t *len,
                        char *err, size_t errlen);

/* The version-1 layer schedule chosen by rate (codec/schedule.c, SPEC 9 item
 * 5): writes c with o's shifts and with the npairs other (S_l, S_t) pairs
 * (pairs NULL: a built-in few around the defaults),
 * measures each stream's bytes at 60 and 70 dB (the decoder's reconstruction
 * of byte prefixes against the original `in`, wss_distance) and sets o's
 * shifts to the pair with the smallest product of the two that is no worse
 * than o's own at either target (o's own when none is). Deterministic. */
#define WSS_SCHEDULE_TARGETS 2
#define WSS_SCHEDULE_MAX 16                  /* pairs measured at most, o's own included */
typedef struct WssScheduleChoice {
    int level_shift, tangent_shift;          /* the pair chosen */
    int candidates;                          /* schedules measured, o's own included */
    int pair[WSS_SCHEDULE_MAX][2];           /* each one's (S_l, S_t), o's own first */
    double pair_bytes[WSS_SCHEDULE_MAX][WSS_SCHEDULE_TARGETS]; /* and its bytes at 60, 70 dB */
    int evals;                               /* prefixes decoded and measured */
    double bytes[WSS_SCHEDULE_TARGETS];      /* the chosen pair's bytes at 60 and 70 dB
                                                (NAN: not reached) */
    double default_bytes[WSS_SCHEDULE_TARGETS]; /* o's own pair's */
    double cpu_seconds;                      /* processor time of the choice */
} WssScheduleChoice;

int wss_choose_schedule(const WssMesh *in, const WssCoded *c, const int (*pairs)[2], int npairs,
                        WssWriteOptions *o, WssScheduleChoice *ch, char *err, size_t errlen);

/* The project's PSNR (wss_distance, `samples` per mesh) of the decoder's
 * reconstruction of the first k bytes of stream b against `in`, every level
 * of the prefix decoded; -INFINITY when the prefix does not decode (it ends
 * inside the base) or a step fails. The chooser's measure of a prefix. */
double wss_prefix_psnr(const WssMesh *in, const uint8_t *b, size_t k, int64_t samples);

typedef struct WssReadOptions {
    int max_level;              /* finest level to decode; -1 (default): all */
    int max_layer;              /* last quality layer to decode; -1 (default): all */
    const uint8_t *region_mask; /* NULL (default): all regions; else region_count flags,
                                   nonzero: decode that region (not owned) */
    int32_t region_count;
    int margin;                 /* 1 (default): also decode the regions within
                                   WSS_REGION_MARGIN rings of the asked ones, so that the
                                   asked faces come out exactly as in a full decode */
    int midpoint;               /* 1 (default): planes not received put a significant
                                   coefficient at the middle of its interval; 0: at the
                                   lower end (truncation) */
    int reference;              /* 1: the plain reference range decoder (same output,
                                   slower); default 0: the fast one */
    int stop_level;             /* 1 (default): a truncated stream decodes up to the
                                   finest level with a significant (nonzero)
                                   coefficient; 0: up to the finest level with a
                                   decoded packet, even if its details are all zero
                                   (version 1; SPEC 10.6 step 6) */
    int whole_synthesis;        /* with region_mask: 0 (default): the synthesis runs only
                                   on the faces an asked face depends on at each level
                                   (SPEC 10.7: at level j the faces within 2 vertex rings
                                   of them at level 1, 1 ring at the finer levels, the
                                   asked faces only for the finest level's details), the
                                   others keeping zero positions,
                                   c->face_levels says which; 1: on every base face */
} WssReadOptions;

void wss_read_default_options(WssReadOptions *o);

typedef struct WssReadStatus {
    int version;
    int truncated;           /* the stream ended before its last packet */
    size_t bytes_used;       /* up to the end of the last complete packet or table read */
    int32_t packets_decoded; /* packets decoded (empty ones included) */
    int32_t packets_skipped; /* complete packets not asked for (level, layer or region) */
    size_t packet_bytes;     /* bytes of the packets decoded */
    int layers_complete;     /* layers wholly read (of the levels and regions asked) */
    /* Thread CPU time of the version-1 reader's stages, in ms (a profile for
     * the benches; 0 for version 0): WSS_STAGE_*. */
    double stage_ms[5];
} WssReadStatus;
enum {
    WSS_STAGE_BASE,    /* header, base mesh and the section scan */
    WSS_STAGE_MESH,    /* the semi-regular mesh's topology and lattice map */
    WSS_STAGE_LAYOUT,  /* regions, owners, precincts, parents, margins */
    WSS_STAGE_PACKETS, /* the walk over the sections: the packets decoded */
    WSS_STAGE_FINISH   /* midpoints, progressive base, bookkeeping */
};

/* wss_stream_read with options (opt NULL: the defaults) and a status (st may
 * be NULL). Regions not decoded have zero coefficients. Version-0 streams
 * honour max_level only. */
int wss_stream_read_ex(const uint8_t *bytes, size_t len, const WssReadOptions *opt, WssCoded *c,
                       WssReadStatus *st, char *err, size_t errlen);

/* The base faces that a decode of c (from wss_stream_read_ex, version 1)
 * reproduces bit for bit at every level: exact[f] = 1 when every face within
 * WSS_REGION_MARGIN vertex rings of f lies in a region with decoded[r] != 0,
 * or (for the decode c holds, from c->region_levels) when every level's margin
 * of f, which thins out with the level (SPEC 10.7), lies in regions decoded to
 * that level
 * (decoded: c->region_decoded, or any set of c->nregions flags). exact has
 * c->nbf entries (caller-owned). */
int wss_region_exact_faces(const WssCoded *c, const uint8_t *decoded, uint8_t *exact);

/* One packet of a version-1 stream, for wss-info. */
typedef struct WssPacketInfo {
    int level, layer;
    int32_t region;
    int border;              /* a border precinct's packet (SPEC 10.3) */
    size_t offset, length;
    int check_ok;            /* its 16-bit check holds */
} WssPacketInfo;

/* Lists up to max packets of a version-1 stream (the complete ones, in
 * stream order) into packets (caller-owned) and fills *info; *count gets how
 * many complete packets there are. */
int wss_stream_packets(const uint8_t *bytes, size_t len, WssStreamInfo *info,
                       WssPacketInfo *packets, int32_t max, int32_t *count, char *err,
                       size_t errlen);

/* --------------------------------------------------------- serialisation */

/* md5 of level j of sr over the spec's binary serialisation: the magic
 * "WSSM", nv and nf (uint32 little-endian), then the lattice coordinates
 * (int32 little-endian, x y z per vertex) and the triangles' vertex ids
 * (uint32 little-endian). digest is 16 bytes; hex, if not NULL, gets 33 chars. */
int wss_sr_md5(const WssSemiRegular *sr, int j, uint8_t digest[16], char hex[33]);

#ifdef __cplusplus
}
#endif

#endif /* WSS_CODEC_H */
