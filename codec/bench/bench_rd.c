/* Rate-distortion and decoding speed of the WSS stream against Draco on real
 * meshes.
 *
 * Draco: the original mesh coded like `draco_encoder -qp N -cl 10` for
 * N = 7..14 (rd_draco.cpp). WSS: one stream with the encoder's defaults,
 * then decoded from many prefixes of it (byte budgets spaced evenly in log
 * bytes from the shortest prefix that decodes, the base mesh, to the whole
 * stream) and from the shortest prefix that holds each level. Every point
 * gets bytes, the project's metric against the original (Metro-style
 * symmetric RMS, Hausdorff, PSNR over the original's bounding-box diagonal:
 * wss_distance) and its decoding time (median of interleaved repeats: the
 * Draco library's DecodeMeshFromBuffer alone; ours wss_stream_read of the
 * prefix plus wss_reconstruct; no file I/O in either). Each budget is also
 * decoded one and two levels below the finest level its bits reach
 * (WssReadOptions.max_level: a decoder's parameter set is the pair of bytes
 * and finest level), and the summary gives, beside the default decode's
 * figures, the level that reaches each target PSNR fastest (rd_best_levels).
 *
 * Only the stream API is used (wss_stream_read on a prefix, wss_reconstruct,
 * wss_sr_to_mesh), so the harness measures any stream version that keeps it:
 * the level-scalable v0 of today and an embedded one later.
 *
 * Output, per mesh, in the output folder: NAME.csv (codec, param, bytes, psnr,
 * rms, hausdorff, decode_ms, triangles, decode_spread), NAME.dat and NAME.gp
 * (gnuplot), NAME.png (PSNR against bytes, decoding time against PSNR); and
 * summary.md / summary.csv over all meshes, also printed. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <md5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "../../tools/testdata.h"
#include "rd_bench.h"
#include "rd_draco.h"
#include "wss_codec.h"

#ifndef WSS_RD_OUT_DIR
#define WSS_RD_OUT_DIR "rd"
#endif
#ifndef WSS_CODEC_LIB
#define WSS_CODEC_LIB ""
#endif

static const char *const tool = "bench_rd";

/* The benchmark's meshes and their groups (rd_bench.h). */
static const struct {
    const char *name;
    int group;
} all_meshes[] = {
    {"bunny00", DENSE},  {"diplodocus", DENSE}, {"man", DENSE},   {"refined_elephant", DENSE},
    {"elephant", SMALL}, {"cow", SMALL},        {"homer", SMALL}, {"knot1", SMALL},
    {"mushroom", SMALL}, {"bones", SMALL},      {"fandisk", CAD},
};
#define NMESHES (sizeof all_meshes / sizeof all_meshes[0])
#define NMESHES (sizeof all_meshes / sizeof all_meshes[0])

/* ------------------------------------------------------------ utilities */

/* Decoding times are the thread's CPU time unless --wall: the machine is
 * shared, and a decode preempted by another program would otherwise carry
 * the other program's time. Both decoders are single-threaded. */
static int thread_clock = 1;

static double decode_clock_ms(void)
{
    struct timespec ts;
    clock_gettime(thread_clock ? CLOCK_THREAD_CPUTIME_ID : CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median and (q3 - q1) / median of n samples (sorted in place). */
static void median_spread(double *t, int n, double *med, double *spread)
{
    qsort(t, (size_t)n, sizeof *t, cmp_double);
    *med = n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
    const double q1 = t[n / 4], q3 = t[(3 * n) / 4 < n ? (3 * n) / 4 : n - 1];
    *spread = *med > 0 ? (q3 - q1) / *med : 0;
}

static int mkdir_p(const char *path)
{
    char buf[4096];
    if (snprintf(buf, sizeof buf, "%s", path) >= (int)sizeof buf) return -1;
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/') continue;
        *p = '\0';
        if (mkdir(buf, 0777) && errno != EEXIST) return -1;
        *p = '/';
    }
    return mkdir(buf, 0777) && errno != EEXIST ? -1 : 0;
}

static int read_all(const char *path, uint8_t **bytes, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    size_t cap = 1 << 16, n = 0;
    uint8_t *b = malloc(cap);
    while (b) {
        n += fread(b + n, 1, cap - n, f);
        if (n < cap) break;
        uint8_t *nb = realloc(b, cap *= 2);
        if (!nb) {
            free(b);
            b = NULL;
        }
        b = nb;
    }
    const int bad = ferror(f);
    fclose(f);
    if (!b || bad) {
        free(b);
        return -1;
    }
    *bytes = b, *len = n;
    return 0;
}

static int write_all(const char *path, const uint8_t *bytes, size_t len)
{
    char tmp[4400];
    if (rd_pathf(tmp, sizeof tmp, "%s.%ld.tmp", path, (long)getpid())) return -1;
    FILE *f = fopen(tmp, "wb");
    if (!f) return -1;
    const int ok = fwrite(bytes, 1, len, f) == len;
    if (fclose(f) || !ok || rename(tmp, path)) {
        remove(tmp);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------ our codec */

/* The key of a cached stream: the mesh file's md5, the encoder settings and
 * the md5 of the codec library this program was linked with (its encoder
 * version: any change to the codec gives a new key). */
static int stream_key(const char *mesh_path, const char *name, int base_faces, int by_rate,
                      int by_rate_schedule, int levels, char *key, size_t len)
{
    char mesh_md5[33], lib_md5[33];
    if (!MD5File(mesh_path, mesh_md5)) return -1;
    if (!WSS_CODEC_LIB[0] || !MD5File(WSS_CODEC_LIB, lib_md5)) return -1;
    snprintf(key, len, "%s-%.12s-B%d%s-L%d%s-%.12s.wss", name, mesh_md5, base_faces,
             by_rate ? "r" : "", levels, by_rate_schedule ? "-S" : "", lib_md5);
    return 0;
}

/* Our stream of mesh m (levels 0: the encoder's default; o->base_faces and,
 * unless levels is given, o->levels), from the cache when it holds one. */
static int our_stream(const Options *o, const char *name, const char *path, const WssMesh *m,
                      int levels, uint8_t **bytes, size_t *len, double *encode_s)
{
    char key[256], file[4400], err[512];
    *encode_s = 0;
    /* The schedule is chosen for the measured stream only, not for the
     * extra throughput stream (its bytes are not measured). */
    const int choose = o->schedule_by_rate && !levels;
    if (!levels) levels = o->levels;
    const int cached = o->cache &&
                       !stream_key(path, name, o->base_faces, o->base_by_rate,
                                   o->schedule_by_rate, levels, key, sizeof key) &&
                       !rd_pathf(file, sizeof file, "%s/%s", o->cache_dir, key);
    if (cached && !read_all(file, bytes, len)) return 0;
    WssEncodeSettings s;
    wss_encode_default_settings(&s);
    if (levels > 0) s.levels = levels;
    if (o->base_faces > 0) s.base_faces = o->base_faces;
    s.base_by_rate = o->base_by_rate;
    WssCoded c;
    WssWriteOptions wo;
    wss_write_default_options(&wo);
    WssScheduleChoice ch = {0};
    const double t0 = now_ms();
    if (wss_encode(m, &s, &c, NULL, err, sizeof err) ||
        (choose && wss_choose_schedule(m, &c, NULL, 0, &wo, &ch, err, sizeof err)) ||
        wss_stream_write_ex(&c, &wo, bytes, len, err, sizeof err)) {
        fprintf(stderr, "%s: %s: encoding failed: %s\n", tool, path, err);
        return -1;
    }
    *encode_s = (now_ms() - t0) / 1e3;
    if (choose)
        fprintf(stderr, "%s: %s: layer schedule S_l %d, S_t %d (%d measured, %.1f s CPU)\n", tool,
                name, ch.level_shift, ch.tangent_shift, ch.candidates, ch.cpu_seconds);
    wss_coded_free(&c);
    if (cached && (mkdir_p(o->cache_dir) || write_all(file, *bytes, *len)))
        fprintf(stderr, "%s: cannot write the stream cache %s (going on without it)\n", tool, file);
    return 0;
}

/* Reads the first n bytes; *levels gets the finest level they hold (-1 when
 * they do not decode). */
static int prefix_levels(const uint8_t *bytes, size_t n)
{
    WssCoded c;
    int truncated;
    char err[256];
    if (wss_stream_read(bytes, n, &c, &truncated, err, sizeof err)) return -1;
    const int l = c.levels;
    wss_coded_free(&c);
    return l;
}

/* The shortest prefix that decodes with at least `level` levels (binary
 * search: a longer prefix never holds fewer levels), or 0 when none. */
static size_t shortest_prefix(const uint8_t *bytes, size_t len, int level)
{
    if (prefix_levels(bytes, len) < level) return 0;
    size_t lo = 0, hi = len; /* prefix_levels(lo) < level <= prefix_levels(hi) */
    while (hi - lo > 1) {
        const size_t mid = lo + (hi - lo) / 2;
        if (prefix_levels(bytes, mid) >= level)
            hi = mid;
        else
            lo = mid;
    }
    return hi;
}

/* Reads point p's prefix with its decoder parameters (its finest level). */
static int read_point(const Point *p, WssCoded *c, char *err, size_t errlen)
{
    WssReadOptions ro;
    wss_read_default_options(&ro);
    if (p->max_level > 0) ro.max_level = p->max_level;
    WssReadStatus st;
    return wss_stream_read_ex(p->data, p->bytes, &ro, c, &st, err, errlen);
}

/* Decodes point p (untimed): the mesh for the metric and the md5 by which
 * identical outputs share one measurement. */
static int our_decode(Point *p, WssMesh *out, char md5[33], WssLattice *lat, char *err,
                      size_t errlen)
{
    WssCoded c;
    int rc = read_point(p, &c, err, errlen);
    if (rc) return rc;
    if (p->level < 0 || p->level > c.levels) p->level = c.levels;
    WssSemiRegular *sr = NULL;
    if (!(rc = wss_reconstruct(&c, p->level, 1, &sr, err, errlen))) {
        uint8_t digest[16];
        wss_sr_md5(sr, p->level, digest, md5);
        p->triangles = sr->nf[p->level];
        rc = wss_sr_to_mesh(sr, &c.lattice, p->level, 0, out);
    }
    *lat = c.lattice;
    wss_sr_free(sr);
    wss_coded_free(&c);
    return rc;
}

/* One timed decode of point p: stream parsing and synthesis, as a player
 * does it from bytes in memory; freeing is outside the timed span. */
static double our_decode_ms(const Point *p, double *read_ms)
{
    WssCoded c;
    char err[256];
    WssSemiRegular *sr = NULL;
    const double t0 = decode_clock_ms();
    const int rc_read = read_point(p, &c, err, sizeof err);
    const double t1 = decode_clock_ms();
    const int rc = rc_read ? rc_read : wss_reconstruct(&c, p->level, 1, &sr, err, sizeof err);
    const double t = decode_clock_ms() - t0;
    *read_ms = t1 - t0;
    if (!rc_read) wss_coded_free(&c);
    wss_sr_free(sr);
    return rc ? -1 : t;
}

static double point_decode_ms(const Point *p, double *read_ms)
{
    *read_ms = NAN;
    return p->kind == 0 ? rd_draco_decode_ms(p->data, p->bytes, thread_clock)
                        : our_decode_ms(p, read_ms);
}

/* Checks that the library calls code like the tool: the original written as
 * OBJ (Draco reads PLY positions only as float32), `draco_encoder -qp N -cl 10` run on it, and the
 * file sizes compared. */
static int check_cli(const Options *o, const char *name, const WssMesh *m, Point *pts, int n)
{
    char ply[4400], drc[4400], qp[8], err[512];
    rd_pathf(ply, sizeof ply, "%s/%s.cli.obj", o->out_dir, name);
    rd_pathf(drc, sizeof drc, "%s/%s.cli.drc", o->out_dir, name);
    if (wss_mesh_write(ply, m, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", tool, err);
        return -1;
    }
    int bad = 0;
    for (int i = 0; i < n; i++) {
        if (pts[i].kind != 0) continue;
        snprintf(qp, sizeof qp, "%d", atoi(pts[i].param + 3));
        char *argv[] = {"draco_encoder", "-i", ply, "-o", drc, "-qp", qp, "-cl", "10", NULL};
        struct stat st;
        if (rd_run(argv, 0) || stat(drc, &st)) {
            printf("  draco_encoder -qp %s -cl 10: could not run\n", qp);
            bad = 1;
            continue;
        }
        printf("  draco_encoder -qp %s -cl 10: %lld bytes, library %zu bytes: %s\n", qp,
               (long long)st.st_size, pts[i].bytes,
               (size_t)st.st_size == pts[i].bytes ? "same" : "DIFFERENT");
        bad |= (size_t)st.st_size != pts[i].bytes;
    }
    remove(ply);
    remove(drc);
    return bad;
}

/* ------------------------------------------------------------ one mesh */

/* Decodes a Draco point (untimed) and measures it against the original. */
static void draco_measure(const Options *o, const WssMesh *m, Point *p, const char *name)
{
    char err[512];
    WssMesh out = {0};
    WssDistance d;
    p->psnr = p->rms = p->hausdorff = NAN;
    if (rd_draco_decode(p->data, p->bytes, &out, err, sizeof err) ||
        wss_distance(m, &out, o->samples, &d, err, sizeof err))
        fprintf(stderr, "%s: %s %s: %s\n", tool, name, p->param, err);
    else
        p->psnr = d.psnr, p->rms = d.rms, p->hausdorff = d.hausdorff;
    p->triangles = out.nf;
    wss_mesh_free(&out);
}

/* Decodes our point i (untimed) and measures it against the original m;
 * a point whose output has the md5 of an earlier one takes its figures. */
static void measure_ours(const Options *o, const WssMesh *m, const char *name, Point *pts,
                         char (*md5s)[33], int i)
{
    char err[512];
    Point *p = &pts[i];
    if (p->kind == 0) return; /* measured with Draco's points */
    p->psnr = p->rms = p->hausdorff = NAN;
    WssMesh out = {0};
    WssLattice lat;
    if (our_decode(p, &out, md5s[i], &lat, err, sizeof err)) {
        fprintf(stderr, "%s: %s %s: %s\n", tool, name, p->param, err);
        return;
    }
    int j = 0;
    while (j < i && (pts[j].kind == 0 || strcmp(md5s[j], md5s[i])))
        j++;
    if (j < i) {
        p->psnr = pts[j].psnr, p->rms = pts[j].rms, p->hausdorff = pts[j].hausdorff;
    } else {
        WssDistance d;
        if (wss_distance(m, &out, o->samples, &d, err, sizeof err))
            fprintf(stderr, "%s: %s %s: metric: %s\n", tool, name, p->param, err);
        else
            p->psnr = d.psnr, p->rms = d.rms, p->hausdorff = d.hausdorff;
    }
    wss_mesh_free(&out);
}

static int bench_mesh(const Options *o, const char *name, int group, Summary *sum)
{
    char file[64], path[4096], err[512];
    snprintf(file, sizeof file, "%s.off", name);
    if (wss_testdata_mesh(file, path, sizeof path)) {
        fprintf(stderr, "%s: %s not found in the mesh folder (tools/fetch-meshes.sh): skipped\n",
                tool, file);
        return 1;
    }
    const double t_start = now_ms();
    WssMesh m = {0};
    if (wss_mesh_read(path, &m, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", tool, err);
        return -1;
    }
    memset(sum, 0, sizeof *sum);
    sum->name = name, sum->group = group, sum->faces = m.nf;

    static Point pts[MAX_POINTS];
    int n = 0;
    /* Draco at -qp 7..14; where the fewest bytes among them already buy more
     * than the lowest target PSNR (a finely tessellated mesh), coarser qp are
     * added, down to 4, so that the target falls between two points. */
    uint8_t *draco_bytes[DRACO_QP_MAX + 1] = {0};
    int smallest = -1;
    for (int qp = DRACO_QP_MIN; qp <= DRACO_QP_MAX && qp >= DRACO_QP_LOWEST;) {
        Point *p = &pts[n];
        memset(p, 0, sizeof *p);
        size_t dlen;
        if (rd_draco_encode(&m, qp, DRACO_CL, &draco_bytes[qp], &dlen, err, sizeof err)) {
            fprintf(stderr, "%s: %s: %s\n", tool, path, err);
            free(draco_bytes[qp]);
            draco_bytes[qp] = NULL;
        } else {
            p->codec = "draco", p->kind = 0, p->data = draco_bytes[qp], p->bytes = dlen;
            snprintf(p->param, sizeof p->param, "qp=%d", qp);
            draco_measure(o, &m, p, name);
            if (smallest < 0 || p->bytes < pts[smallest].bytes) smallest = n;
            n++;
        }
        if (qp >= DRACO_QP_MIN && qp < DRACO_QP_MAX)
            qp++;
        else if (smallest >= 0 && pts[smallest].psnr > rd_targets[0])
            qp = qp == DRACO_QP_MAX ? DRACO_QP_MIN - 1 : qp - 1;
        else
            break;
    }

    uint8_t *stream = NULL, *tput_stream = NULL;
    size_t len = 0, tput_len = 0;
    double enc_s = 0, enc2_s = 0;
    if (our_stream(o, name, path, &m, 0, &stream, &len, &enc_s)) {
        wss_mesh_free(&m);
        return -1;
    }
    sum->stream_bytes = len;
    sum->levels = prefix_levels(stream, len);
    const size_t base = shortest_prefix(stream, len, 0);
    if (!base || sum->levels < 0) {
        fprintf(stderr, "%s: %s: our stream does not decode\n", tool, name);
        for (int qp = 0; qp <= DRACO_QP_MAX; qp++)
            free(draco_bytes[qp]);
        free(stream);
        wss_mesh_free(&m);
        return -1;
    }
    /* Byte budgets spaced evenly in log bytes from the base to the whole
     * stream (the last one is the whole stream). */
    for (int i = 0; i < o->budgets && n < MAX_POINTS; i++) {
        const double s = o->budgets > 1 ? (double)i / (o->budgets - 1) : 1;
        size_t b =
            (size_t)llround(exp(log((double)base) + s * (log((double)len) - log((double)base))));
        b = b < base ? base : b > len ? len : b;
        if (i && b == pts[n - 1].bytes) continue;
        Point *p = &pts[n++];
        memset(p, 0, sizeof *p);
        p->codec = "wss", p->kind = 1, p->data = stream, p->bytes = b, p->level = -1;
        snprintf(p->param, sizeof p->param, "bytes=%zu", b);
    }
    /* The shortest prefix of each level (for v0, the stream up to the end of
     * that level's chunk), decoded at that level. */
    for (int l = 0; l <= sum->levels && n < MAX_POINTS; l++) {
        Point *p = &pts[n];
        memset(p, 0, sizeof *p);
        p->bytes = shortest_prefix(stream, len, l);
        if (!p->bytes) continue;
        p->codec = "wss", p->kind = 2, p->data = stream, p->level = l;
        snprintf(p->param, sizeof p->param, "level=%d", l);
        n++;
    }
    const int n_points = n;
    /* The throughput of a whole decode at a finer level, when the default
     * stream stops short of it. */
    int tput_idx = -1;
    if (o->throughput_level > sum->levels && n < MAX_POINTS &&
        !our_stream(o, name, path, &m, o->throughput_level, &tput_stream, &tput_len, &enc2_s)) {
        Point *p = &pts[tput_idx = n++];
        memset(p, 0, sizeof *p);
        p->codec = "wss", p->kind = 3, p->data = tput_stream, p->bytes = tput_len, p->level = -1;
        snprintf(p->param, sizeof p->param, "full-L%d", o->throughput_level);
    }

    /* Distances, untimed; points that decode to the same mesh (same md5)
     * share one measurement. */
    char(*md5s)[33] = calloc(MAX_POINTS, sizeof *md5s);
    for (int i = 0; i < n; i++)
        measure_ours(o, &m, name, pts, md5s, i);
    /* A decoder's parameter set is (bytes, finest level): each byte budget
     * is also decoded at the one or two levels below the one its bits reach
     * (WssReadOptions.max_level), which reads and synthesises a quarter of
     * the vertices per level left out and may reach a target PSNR sooner in
     * time, if not in bytes. */
    const int n_budgets = n;
    for (int i = 0; i < n_budgets && n < MAX_POINTS; i++) {
        const Point *b = &pts[i];
        if (b->kind != 1 || isnan(b->psnr)) continue;
        for (int l = b->level - 1; l >= 1 && l >= b->level - 2 && n < MAX_POINTS; l--) {
            Point *p = &pts[n];
            memset(p, 0, sizeof *p);
            p->codec = "wss", p->kind = 4, p->data = b->data, p->bytes = b->bytes;
            p->level = -1, p->max_level = l;
            snprintf(p->param, sizeof p->param, "bytes=%zu;L%d", b->bytes, l);
            measure_ours(o, &m, name, pts, md5s, n++);
        }
    }
    free(md5s);

    /* Decoding times: every point once per round, rounds repeated, so that
     * the machine's slow and fast moments fall on all points alike. */
    for (int i = 0; i < n; i++) {
        pts[i].times = calloc((size_t)o->repeat, sizeof(double));
        pts[i].read_times = calloc((size_t)o->repeat, sizeof(double));
    }
    for (int r = 0; r < o->repeat; r++)
        for (int i = 0; i < n; i++)
            pts[i].times[r] = point_decode_ms(&pts[i], &pts[i].read_times[r]);
    double *spreads = calloc(n > 0 ? (size_t)n : 1, sizeof(double));
    for (int i = 0; i < n; i++) {
        median_spread(pts[i].times, o->repeat, &pts[i].decode_ms, &pts[i].spread);
        spreads[i] = pts[i].spread;
        double unused;
        median_spread(pts[i].read_times, o->repeat, &pts[i].read_ms, &unused);
        free(pts[i].times);
        free(pts[i].read_times);
        pts[i].times = pts[i].read_times = NULL;
    }
    median_spread(spreads, n, &sum->spread, &(double){0});
    free(spreads);

    /* Summary. */
    Point *by[2][MAX_POINTS];
    int nby[2] = {0, 0};
    for (int i = 0; i < n_points; i++)
        by[pts[i].kind != 0][nby[pts[i].kind != 0]++] = &pts[i];
    for (int c = 0; c < 2; c++) {
        qsort(by[c], (size_t)nby[c], sizeof by[c][0], rd_cmp_point_bytes);
        sum->max_psnr[c] = -INFINITY;
        for (int i = 0; i < nby[c]; i++)
            if (by[c][i]->psnr > sum->max_psnr[c]) sum->max_psnr[c] = by[c][i]->psnr;
        for (int t = 0; t < NTARGETS; t++) {
            sum->bytes_at[c][t] =
                rd_at_target(by[c], nby[c], rd_targets[t], &sum->ms_at[c][t], &sum->below_at[c][t]);
            sum->reach_bytes[c][t] = NAN;
            for (int i = nby[c] - 1; i >= 0; i--)
                if (by[c][i]->psnr >= rd_targets[t])
                    sum->reach_bytes[c][t] = (double)by[c][i]->bytes;
        }
    }
    rd_best_levels(pts, n, sum);
    for (int i = 0; i < n; i++) {
        const Point *p = &pts[i];
        const double tps = p->decode_ms > 0 ? p->triangles / (p->decode_ms * 1e-3) : NAN;
        if (p->kind == 0 && !strcmp(p->param, "qp=14"))
            sum->tput[0] = tps, sum->tput_tri[0] = p->triangles;
        if (p->kind == 1 && p->bytes == len) sum->tput[1] = tps, sum->tput_tri[1] = p->triangles;
        if (i == tput_idx) sum->tput[2] = tps, sum->tput_tri[2] = p->triangles;
    }
    sum->tput_level = tput_idx >= 0 ? o->throughput_level : sum->levels;

    /* The CSV lists the rate-distortion points by codec and bytes. */
    Point *sorted = malloc((size_t)n * sizeof *sorted);
    int k = 0;
    for (int c = 0; c < 2; c++)
        for (int i = 0; i < nby[c]; i++)
            sorted[k++] = *by[c][i];
    if (tput_idx >= 0) sorted[k++] = pts[tput_idx];
    for (int i = tput_idx >= 0 ? tput_idx + 1 : n_points; i < n; i++)
        sorted[k++] = pts[i];
    rd_write_mesh_outputs(o, name, sorted, k);
    if (o->check_cli && check_cli(o, name, &m, sorted, k))
        fprintf(stderr, "%s: %s: the Draco library and draco_encoder disagree\n", tool, name);
    free(sorted);

    for (int qp = 0; qp <= DRACO_QP_MAX; qp++)
        free(draco_bytes[qp]);
    free(stream);
    free(tput_stream);
    wss_mesh_free(&m);
    sum->seconds = (now_ms() - t_start) / 1e3;
    fprintf(stderr, "%s: %s done in %.1f s (encoding %.1f s%s)\n", tool, name, sum->seconds,
            enc_s + enc2_s, enc_s + enc2_s > 0 ? "" : ", streams from the cache");
    return 0;
}

/* ------------------------------------------------------------ main */

/* The summary's interpolation on points made up for it: exits 0 when every
 * figure is the one worked out by hand, 1 otherwise. */
static int self_test(void)
{
    static Point p[6] = {
        {.bytes = 1000, .psnr = 50, .decode_ms = 1}, {.bytes = 2000, .psnr = 58, .decode_ms = 9},
        {.bytes = 2000, .psnr = 60, .decode_ms = 2}, {.bytes = 4000, .psnr = 60, .decode_ms = 7},
        {.bytes = 8000, .psnr = 80, .decode_ms = 4}, {.bytes = 9000, .psnr = NAN, .decode_ms = 5},
    };
    Point *pp[6];
    for (int i = 0; i < 6; i++)
        pp[i] = &p[i];
    struct {
        double target, bytes, ms;
        int below;
    } want[] = {
        {70, 4000, 3, 0}, /* halfway from (2000, 60) to (8000, 80) in PSNR: the geometric mean */
        {55, sqrt(2e6), 1.5, 0}, /* (4000, 60) is not on the envelope, (2000, 58) is replaced */
        {45, 1000, 1, 1},        /* below the first point */
        {80, 8000, 4, 0},        /* the last point itself */
        {90, NAN, NAN, 0},       /* never reached */
    };
    int bad = 0;
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
        double ms;
        int below;
        const double b = rd_at_target(pp, 6, want[k].target, &ms, &below);
        const int ok = isnan(want[k].bytes)
                           ? isnan(b) && isnan(ms)
                           : fabs(b - want[k].bytes) < 1e-9 * want[k].bytes &&
                                 fabs(ms - want[k].ms) < 1e-12 && below == want[k].below;
        printf("%s: target %.0f dB: %.6g bytes, %.6g ms, below %d: %s\n", tool, want[k].target, b,
               ms, below, ok ? "ok" : "WRONG");
        bad |= !ok;
    }
    /* The level chosen per target: a four-level stream, three budgets
     * decoded at their finest level (4) and one level below (kind 4). At 60
     * dB the finest series interpolates halfway from (2000, 56, 4 ms) to
     * (4000, 64, 8 ms): 6 ms, 2828 bytes; level 3's from (2000, 58, 2 ms) to
     * (4000, 62, 3 ms): 2.5 ms, 2828 bytes, the faster. At 70 dB level 3
     * never gets there (its best is 66 dB), so the finest series holds both
     * figures: (4000, 64, 8) to (8000, 76, 14): 11 ms at 5657 bytes. */
    static Point q[7] = {
        {.kind = 1, .level = 4, .bytes = 2000, .psnr = 56, .decode_ms = 4},
        {.kind = 4, .max_level = 3, .bytes = 2000, .psnr = 58, .decode_ms = 2},
        {.kind = 1, .level = 4, .bytes = 4000, .psnr = 64, .decode_ms = 8},
        {.kind = 4, .max_level = 3, .bytes = 4000, .psnr = 62, .decode_ms = 3},
        {.kind = 1, .level = 4, .bytes = 8000, .psnr = 76, .decode_ms = 14},
        {.kind = 4, .max_level = 3, .bytes = 8000, .psnr = 66, .decode_ms = 4},
        {.kind = 0, .bytes = 1000, .psnr = 90, .decode_ms = 0.5}, /* Draco's: not ours */
    };
    Point *qq[3] = {&q[0], &q[2], &q[4]};
    Summary s = {.levels = 4};
    for (int t = 0; t < NTARGETS; t++)
        s.bytes_at[1][t] = rd_at_target(qq, 3, rd_targets[t], &s.ms_at[1][t], &s.below_at[1][t]);
    rd_best_levels(q, 7, &s);
    const double r2 = 2000 * sqrt(2.0);
    const int ok = fabs(s.best_ms[0] - 2.5) < 1e-12 && s.best_ms_level[0] == 3 &&
                   fabs(s.best_ms_bytes[0] - r2) < 1e-9 * r2 && s.best_bytes_level[0] == 0 &&
                   fabs(s.best_bytes[0] - r2) < 1e-9 * r2 && fabs(s.best_ms[1] - 11) < 1e-12 &&
                   s.best_ms_level[1] == 0 && fabs(s.best_bytes[1] - 2 * r2) < 1e-9 * r2;
    printf("%s: level per target: 60 dB %.6g ms (L%d, %.6g bytes), 70 dB %.6g ms (L%d, %.6g "
           "bytes): %s\n",
           tool, s.best_ms[0], s.best_ms_level[0], s.best_ms_bytes[0], s.best_ms[1],
           s.best_ms_level[1], s.best_bytes[1], ok ? "ok" : "WRONG");
    bad |= !ok;
    return bad;
}

static void usage(void)
{
    printf(
        "Usage: %s [--quick] [--meshes A,B,...] [--out DIR] [--repeat K] [--budgets N]\n"
        "                [--samples N] [--throughput-level L] [--cache DIR | --no-cache]\n"
        "                [--base-faces N] [--base-by-rate] [--levels L] [--no-charts] [--wall]\n"
        "                [--schedule-by-rate]\n"
        "                [--check-cli]\n"
        "                [--self-test]\n"
        "Rate-distortion and decoding time of WSS stream prefixes against Draco -qp %d..%d -cl %d\n"
        "on the real test meshes (dense: bunny00 diplodocus man refined_elephant; small: elephant\n"
        "cow homer knot1 mushroom bones; fandisk reported on its own).\n\n"
        "  --quick               fewer budgets (12), repeats (3) and metric samples (2e5), no\n"
        "                        extra throughput stream\n"
        "  --meshes A,B,...      only these meshes\n"
        "  --out DIR             output folder (default %s)\n"
        "  --repeat K            timed decodes per point (default 9)\n"
        "  --budgets N           byte budgets of the WSS stream (default 30)\n"
        "  --samples N           metric samples per surface (default: wss_distance's, 1e6)\n"
        "  --throughput-level L  also encode to level L (default 5) for the full-decode\n"
        "                        throughput when the default stream stops short of it; 0: off\n"
        "  --cache DIR           where encoded streams are kept between runs (default\n"
        "                        $XDG_CACHE_HOME/wss/streams or ~/.cache/wss/streams)\n"
        "  --no-cache            always encode\n"
        "  --base-faces N        our encoder's base faces (default: the encoder's choice)\n"
        "  --base-by-rate        our encoder's base size chosen by its bytes at 60 dB\n"
        "  --schedule-by-rate    the writer's layer shifts chosen by rate (wss-encode\n"
        "                        --schedule-by-rate), not the defaults S_l 1, S_t 4\n"
        "  --levels L            our encoder's finest level (default: the encoder's, 4)\n"
        "  --self-test           check the summary's interpolation on made-up points, exit\n"
        "  --no-charts           write the gnuplot files but do not run gnuplot\n"
        "  --check-cli           compare the library's Draco sizes with draco_encoder's files\n"
        "  -h, --help            this text\n",
        tool, DRACO_QP_MIN, DRACO_QP_MAX, DRACO_CL, WSS_RD_OUT_DIR);
}

static void usage_error(const char *msg, const char *arg)
{
    fprintf(stderr, "%s: %s%s%s (--help for usage)\n", tool, msg, arg ? ": " : "", arg ? arg : "");
    exit(2);
}

static long parse_num(const char *s, long lo, long hi, const char *opt)
{
    char *end;
    errno = 0;
    const double v = strtod(s, &end);
    if (errno || end == s || *end || v < lo || v > hi || v != floor(v))
        usage_error("bad value for", opt);
    return (long)v;
}

int main(int argc, char **argv)
{
    Options o = {0};
    o.repeat = -1, o.budgets = -1, o.samples = -1, o.throughput_level = -1;
    o.charts = 1, o.cache = 1, o.thread_clock = 1, o.out_dir = WSS_RD_OUT_DIR;
    static char cache_dir[4096];
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const int has = i + 1 < argc;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage();
            return 0;
        } else if (!strcmp(a, "--quick")) {
            o.quick = 1;
        } else if (!strcmp(a, "--no-charts")) {
            o.charts = 0;
        } else if (!strcmp(a, "--no-cache")) {
            o.cache = 0;
        } else if (!strcmp(a, "--wall")) {
            o.thread_clock = 0;
        } else if (!strcmp(a, "--check-cli")) {
            o.check_cli = 1;
        } else if (!strcmp(a, "--base-by-rate")) {
            o.base_by_rate = 1;
        } else if (!strcmp(a, "--schedule-by-rate")) {
            o.schedule_by_rate = 1;
        } else if (!has &&
                   (!strcmp(a, "--meshes") || !strcmp(a, "--out") || !strcmp(a, "--repeat") ||
                    !strcmp(a, "--budgets") || !strcmp(a, "--samples") ||
                    !strcmp(a, "--throughput-level") || !strcmp(a, "--cache") ||
                    !strcmp(a, "--base-faces") || !strcmp(a, "--levels"))) {
            usage_error("a value is missing after", a);
        } else if (!strcmp(a, "--meshes")) {
            o.only = argv[++i];
        } else if (!strcmp(a, "--out")) {
            o.out_dir = argv[++i];
        } else if (!strcmp(a, "--cache")) {
            o.cache_dir = argv[++i];
        } else if (!strcmp(a, "--repeat")) {
            o.repeat = (int)parse_num(argv[++i], 1, 10000, a);
        } else if (!strcmp(a, "--budgets")) {
            o.budgets =
                (int)parse_num(argv[++i], 1, MAX_POINTS - DRACO_QP_MAX - WSS_MAX_LEVELS - 4, a);
        } else if (!strcmp(a, "--samples")) {
            o.samples = parse_num(argv[++i], 1000, 100000000, a);
        } else if (!strcmp(a, "--self-test")) {
            return self_test();
        } else if (!strcmp(a, "--base-faces")) {
            o.base_faces = (int)parse_num(argv[++i], 4, 10000000, a);
        } else if (!strcmp(a, "--levels")) {
            o.levels = (int)parse_num(argv[++i], 1, WSS_MAX_LEVELS, a);
        } else if (!strcmp(a, "--throughput-level")) {
            o.throughput_level = (int)parse_num(argv[++i], 0, WSS_MAX_LEVELS, a);
        } else {
            usage_error("unknown argument", a);
        }
    }
    thread_clock = o.thread_clock;
    if (o.repeat < 0) o.repeat = o.quick ? 3 : 9;
    if (o.budgets < 0) o.budgets = o.quick ? 12 : 30;
    if (o.samples < 0) o.samples = o.quick ? 200000 : 0;
    if (o.throughput_level < 0) o.throughput_level = o.quick ? 0 : 5;
    if (!o.cache_dir) {
        const char *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
        if (xdg && *xdg)
            snprintf(cache_dir, sizeof cache_dir, "%s/wss/streams", xdg);
        else
            snprintf(cache_dir, sizeof cache_dir, "%s/.cache/wss/streams", home ? home : ".");
        o.cache_dir = cache_dir;
    }
    if (o.only) {
        /* Every name given must be one of the benchmark's meshes. */
        char buf[1024];
        snprintf(buf, sizeof buf, "%s", o.only);
        for (char *t = strtok(buf, ","); t; t = strtok(NULL, ",")) {
            size_t k = 0;
            while (k < NMESHES && strcmp(all_meshes[k].name, t))
                k++;
            if (k == NMESHES) usage_error("not one of the benchmark's meshes", t);
        }
    }
    if (mkdir_p(o.out_dir)) {
        fprintf(stderr, "%s: %s: cannot create the output folder\n", tool, o.out_dir);
        return 1;
    }

    Summary sums[NMESHES];
    int n = 0, failed = 0;
    const double t0 = now_ms();
    for (size_t k = 0; k < NMESHES; k++) {
        if (o.only) {
            char buf[1024];
            int want = 0;
            snprintf(buf, sizeof buf, "%s", o.only);
            for (char *t = strtok(buf, ","); t; t = strtok(NULL, ","))
                want |= !strcmp(t, all_meshes[k].name);
            if (!want) continue;
        }
        const int rc = bench_mesh(&o, all_meshes[k].name, all_meshes[k].group, &sums[n]);
        if (rc == 0)
            n++;
        else if (rc < 0)
            failed = 1;
    }
    if (!n) {
        printf("%s: no test meshes found (tools/fetch-meshes.sh): skipped\n", tool);
        return failed ? 1 : WSS_TEST_SKIP;
    }
    char path[4400];
    rd_pathf(path, sizeof path, "%s/summary.md", o.out_dir);
    FILE *f = fopen(path, "w");
    if (f) {
        rd_report(f, &o, sums, n);
        fclose(f);
    }
    rd_write_summary_csv(&o, sums, n);
    rd_report(stdout, &o, sums, n);
    printf("Total %.1f s. CSV, charts and summary in %s\n", (now_ms() - t0) / 1e3, o.out_dir);
    return failed;
}
