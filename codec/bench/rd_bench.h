/* Internal to the rate-distortion benchmark (bench_rd.c, rd_report.c): its
 * settings, measured points and per-mesh summaries, and the output side
 * (CSV, gnuplot charts, the summary tables). */
#ifndef WSS_RD_BENCH_H
#define WSS_RD_BENCH_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* The benchmark's mesh groups: dense scans and models (tens of thousands of
 * triangles), small models (a few thousand), and fandisk (CAD, creases),
 * reported on its own. */
enum { DENSE, SMALL, CAD };
extern const char *const rd_group_name[]; /* by group: "dense", "small", "fandisk" */

#define DRACO_QP_MIN    7
#define DRACO_QP_MAX    14
#define DRACO_CL        10
#define DRACO_QP_LOWEST 4
#define MAX_POINTS      256
#define NTARGETS        2
extern const double rd_targets[NTARGETS]; /* the summary's target PSNRs, dB */

typedef struct Options {
    int quick;
    int repeat;             /* timed decodes per point */
    int budgets;            /* byte budgets of our stream */
    int64_t samples;        /* metric samples per surface (0: wss_distance's default) */
    int throughput_level;   /* level of the extra stream for the throughput figure (0: none) */
    int base_faces, levels; /* our encoder's settings (0: its defaults) */
    int base_by_rate;       /* the encoder's base size chosen by rate (WssEncodeSettings) */
    int schedule_by_rate;   /* 1: the writer's layer shifts chosen by rate
                               (wss_choose_schedule); 0 (default): S_l 1, S_t 4 */
    int charts, cache, check_cli;
    int thread_clock; /* decodes timed by the thread's CPU clock (else wall time) */
    const char *out_dir, *cache_dir, *only;
} Options;

typedef struct Point {
    const char *codec;   /* "draco" or "wss" */
    char param[32];      /* qp=N, bytes=B, level=L */
    int kind;            /* 0 Draco, 1 our byte budget, 2 our level prefix, 3 our extra stream,
                            4 our byte budget decoded at a coarser level (max_level) */
    const uint8_t *data; /* what the decoder is given */
    size_t bytes;
    int level;     /* ours: level reconstructed */
    int max_level; /* ours: the decoder's finest level (WssReadOptions.max_level), 0: all */
    double psnr, rms, hausdorff;
    int64_t triangles;
    double decode_ms, spread; /* median of the repeats, (q3 - q1) / median */
    double read_ms;           /* ours: median of the stream-reading part */
    double *times, *read_times;
} Point;

typedef struct Summary {
    const char *name;
    int group;
    int32_t faces;
    size_t stream_bytes;
    int levels;
    double bytes_at[2][NTARGETS]; /* [0] Draco, [1] ours; NAN: not reached */
    int below_at[2][NTARGETS];    /* 1: the codec's first point is already above */
    double ms_at[2][NTARGETS];
    double reach_bytes[2][NTARGETS]; /* the smallest decodable point at or above the target */
    /* Ours with the decoder's parameter set (bytes, finest level) chosen per
     * target: the figures of the level whose points give the shortest decode
     * time at the target, and that level; the fewest bytes over all levels. */
    double best_ms[NTARGETS], best_ms_bytes[NTARGETS], best_bytes[NTARGETS];
    int best_ms_level[NTARGETS], best_bytes_level[NTARGETS];
    double max_psnr[2];
    double tput[3]; /* triangles/s: Draco qp max, ours finest, ours extra level */
    int64_t tput_tri[3];
    int tput_level;
    double spread; /* median spread of all timed points */
    double seconds;
} Summary;

/* snprintf into a path buffer; -1 when the path does not fit. */
int rd_pathf(char *buf, size_t len, const char *fmt, ...);

/* Runs argv (searching PATH) with stdout and stderr sent to /dev/null unless
 * verbose; returns its exit status, or -1 when it could not run. */
int rd_run(char *const argv[], int verbose);

/* The rate a codec needs for a target PSNR, from its points sorted by bytes
 * (details at the definition); *ms gets the decoding time there. */
double rd_at_target(Point *const *pts, int n, double target, double *ms, int *below);

/* Orders points by bytes, then by kind (qsort on Point pointers). */
int rd_cmp_point_bytes(const void *a, const void *b);

/* sum->best_*: ours with the decoder's finest level chosen per target, from
 * the n points (details at the definition); needs sum->levels, ms_at and
 * bytes_at filled. */
void rd_best_levels(Point *pts, int n, Summary *sum);

/* NAME.csv, NAME.dat, NAME.gp in o->out_dir, and NAME.png through gnuplot
 * when o->charts. */
void rd_write_mesh_outputs(const Options *o, const char *name, const Point *pts, int n);

/* The summary tables (markdown) of n meshes, and the same as CSV. */
void rd_report(FILE *f, const Options *o, const Summary *s, int n);
void rd_write_summary_csv(const Options *o, const Summary *s, int n);

#endif /* WSS_RD_BENCH_H */
