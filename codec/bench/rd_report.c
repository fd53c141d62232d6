/* The output side of the rate-distortion benchmark: the interpolation of a
 * codec's bytes at a target PSNR, per-mesh CSV and gnuplot charts, and the
 * summary tables. */
#define _POSIX_C_SOURCE 200809L
#include <fcntl.h>
#include <math.h>
#include <spawn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "rd_bench.h"

extern char **environ;

static const char *const tool = "bench_rd";

const char *const rd_group_name[] = {"dense", "small", "fandisk"};
const double rd_targets[NTARGETS] = {60.0, 70.0};

int rd_pathf(char *buf, size_t len, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    const int n = vsnprintf(buf, len, fmt, ap);
    va_end(ap);
    return n < 0 || (size_t)n >= len ? -1 : 0;
}

int rd_run(char *const argv[], int verbose)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    if (!verbose) {
        posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
        posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    }
    pid_t pid;
    const int rc = posix_spawnp(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc) return -1;
    int st;
    if (waitpid(pid, &st, 0) < 0) return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* ------------------------------------------------------------ summary */

/* The rate (and decoding time) a codec needs for a target PSNR. Its points
 * are first reduced to their upper envelope (sorted by bytes, each point kept
 * only when its PSNR beats every shorter one: a longer prefix that decodes to
 * the same level adds bytes and nothing else); between the two envelope
 * points around the target, log(bytes) and the decoding time are taken as
 * linear in PSNR. NAN when the codec never reaches the target; *below = 1
 * when its first point already exceeds it (the figure is then that point's,
 * an upper bound). */
int rd_cmp_point_bytes(const void *a, const void *b)
{
    const Point *x = *(Point *const *)a, *y = *(Point *const *)b;
    if (x->bytes != y->bytes) return (x->bytes > y->bytes) - (x->bytes < y->bytes);
    return (x->kind > y->kind) - (x->kind < y->kind);
}

double rd_at_target(Point *const *pts, int n, double target, double *ms, int *below)
{
    const Point *env[MAX_POINTS];
    int ne = 0;
    for (int i = 0; i < n; i++) {
        const Point *p = pts[i];
        if (isnan(p->psnr)) continue;
        if (ne && p->bytes == env[ne - 1]->bytes && p->psnr > env[ne - 1]->psnr)
            env[ne - 1] = p;
        else if (!ne || p->psnr > env[ne - 1]->psnr)
            env[ne++] = p;
    }
    *ms = NAN, *below = 0;
    if (!ne || env[ne - 1]->psnr < target) return NAN;
    if (env[0]->psnr >= target) {
        *below = 1;
        *ms = env[0]->decode_ms;
        return (double)env[0]->bytes;
    }
    for (int i = 1; i < ne; i++) {
        if (env[i]->psnr < target) continue;
        const Point *a = env[i - 1], *b = env[i];
        const double s = (target - a->psnr) / (b->psnr - a->psnr);
        *ms = a->decode_ms + s * (b->decode_ms - a->decode_ms);
        return exp(log((double)a->bytes) + s * (log((double)b->bytes) - log((double)a->bytes)));
    }
    return NAN;
}

/* Ours with the decoder's finest level as a parameter (a decoder's
 * parameter set is the pair (bytes, finest level)): per level L, the series
 * of byte budgets decoded up to at most L (kind 1 points whose bits stop at
 * L or below, which decode the same either way, and kind 4 points with
 * max_level L); per target, the level whose series reaches it in the
 * shortest time (interpolated as in rd_at_target), and the fewest bytes over
 * all levels. The default series (sum->ms_at[1], sum->bytes_at[1]) is a
 * candidate too, as level 0. */
void rd_best_levels(Point *pts, int n, Summary *sum)
{
    for (int t = 0; t < NTARGETS; t++) {
        sum->best_ms[t] = sum->ms_at[1][t], sum->best_ms_bytes[t] = sum->bytes_at[1][t];
        sum->best_bytes[t] = sum->bytes_at[1][t];
        sum->best_ms_level[t] = sum->best_bytes_level[t] = 0;
    }
    for (int l = 1; l <= sum->levels; l++) {
        Point *ser[MAX_POINTS];
        int ns = 0;
        for (int i = 0; i < n && ns < MAX_POINTS; i++)
            if ((pts[i].kind == 1 && pts[i].level <= l) ||
                (pts[i].kind == 4 && pts[i].max_level == l))
                ser[ns++] = &pts[i];
        qsort(ser, (size_t)ns, sizeof ser[0], rd_cmp_point_bytes);
        for (int t = 0; t < NTARGETS; t++) {
            double ms;
            int below;
            const double b = rd_at_target(ser, ns, rd_targets[t], &ms, &below);
            if (isnan(b)) continue;
            if (!(ms >= sum->best_ms[t]))
                sum->best_ms[t] = ms, sum->best_ms_bytes[t] = b, sum->best_ms_level[t] = l;
            if (!(b >= sum->best_bytes[t])) sum->best_bytes[t] = b, sum->best_bytes_level[t] = l;
        }
    }
}

/* ------------------------------------------------------------ output */

void rd_write_mesh_outputs(const Options *o, const char *name, const Point *pts, int n)
{
    char path[4400];
    rd_pathf(path, sizeof path, "%s/%s.csv", o->out_dir, name);
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "%s: cannot write %s\n", tool, path);
        return;
    }
    fprintf(f, "codec,param,bytes,psnr,rms,hausdorff,decode_ms,triangles,decode_spread,read_ms\n");
    for (int i = 0; i < n; i++)
        fprintf(f, "%s,%s,%zu,%.4f,%.6g,%.6g,%.4f,%lld,%.3f,%.4f\n", pts[i].codec, pts[i].param,
                pts[i].bytes, pts[i].psnr, pts[i].rms, pts[i].hausdorff, pts[i].decode_ms,
                (long long)pts[i].triangles, pts[i].spread, pts[i].read_ms);
    fclose(f);

    /* gnuplot data: one block per series (Draco, our byte budgets, our level
     * prefixes), blocks separated by two blank lines (gnuplot's `index`). */
    rd_pathf(path, sizeof path, "%s/%s.dat", o->out_dir, name);
    if (!(f = fopen(path, "w"))) return;
    for (int kind = 0; kind < 3; kind++) {
        fprintf(f, "# %s\n# bytes psnr decode_ms label\n",
                kind == 0   ? "Draco"
                : kind == 1 ? "WSS byte budgets"
                            : "WSS level prefixes");
        int any = 0;
        /* Draco's line runs in qp order (its bytes need not grow with qp);
         * ours in byte order. */
        for (int qp = kind ? 0 : 1; qp <= (kind ? 0 : 30); qp++)
            for (int i = 0; i < n; i++)
                if (pts[i].kind == kind && isfinite(pts[i].psnr) &&
                    (kind || atoi(pts[i].param + 3) == qp)) {
                    fprintf(f, "%zu %.4f %.4f %s\n", pts[i].bytes, pts[i].psnr, pts[i].decode_ms,
                            pts[i].param);
                    any = 1;
                }
        if (!any) fprintf(f, "1 NaN NaN none\n");
        fprintf(f, "\n\n");
    }
    fclose(f);

    rd_pathf(path, sizeof path, "%s/%s.gp", o->out_dir, name);
    if (!(f = fopen(path, "w"))) return;
    fprintf(f,
            "# %s: PSNR against bytes and decoding time against PSNR, WSS and Draco.\n"
            "# Run from this folder: gnuplot %s.gp\n"
            "set terminal pngcairo noenhanced size 1500,560 font ',11'\n"
            "set output '%s.png'\n"
            "set multiplot layout 1,2 title '%s: WSS stream prefixes against Draco (-qp %d..%d -cl "
            "%d)'\n"
            "set grid\nset key bottom right\n"
            "# the summary's target PSNRs\n"
            "set arrow 1 from graph 0, first 60 to graph 1, first 60 nohead dt 2 lc rgb 'gray40'\n"
            "set arrow 2 from graph 0, first 70 to graph 1, first 70 nohead dt 2 lc rgb 'gray40'\n"
            "set logscale x\nset format x '%%.0s%%c'\n"
            "set xlabel 'bytes (log scale)'\nset ylabel 'PSNR (dB)'\n"
            "plot '%s.dat' index 0 using 1:2 with linespoints lw 2 pt 7 title 'Draco', \\\n"
            "     '' index 1 using 1:2 with linespoints lw 2 pt 5 title 'WSS, byte budget', \\\n"
            "     '' index 2 using 1:2 with points pt 9 ps 2 title 'WSS, shortest prefix of each "
            "level'\n"
            "unset logscale x\nset format x '%%g'\nset logscale y\n"
            "set xlabel 'PSNR (dB)'\nset ylabel 'decoding time (ms, log scale; median)'\n"
            "set key top left\n"
            "set arrow 1 from first 60, graph 0 to first 60, graph 1 nohead dt 2 lc rgb 'gray40'\n"
            "set arrow 2 from first 70, graph 0 to first 70, graph 1 nohead dt 2 lc rgb 'gray40'\n"
            "plot '%s.dat' index 0 using 2:3 with linespoints lw 2 pt 7 title 'Draco "
            "DecodeMeshFromBuffer', \\\n"
            "     '' index 1 using 2:3 with linespoints lw 2 pt 5 title 'WSS read + reconstruct, "
            "byte budget', \\\n"
            "     '' index 2 using 2:3 with points pt 9 ps 2 title 'WSS, shortest prefix of each "
            "level'\n"
            "unset multiplot\n",
            name, name, name, name, DRACO_QP_MIN, DRACO_QP_MAX, DRACO_CL, name, name);
    fclose(f);
    if (o->charts) {
        char gp[300];
        snprintf(gp, sizeof gp, "%s.gp", name);
        char *argv[] = {"gnuplot", gp, NULL};
        char cwd[4096];
        if (!getcwd(cwd, sizeof cwd) || chdir(o->out_dir)) return;
        const int rc = rd_run(argv, 1);
        if (chdir(cwd)) {
            fprintf(stderr, "%s: cannot return to %s\n", tool, cwd);
            exit(1);
        }
        if (rc)
            fprintf(stderr, "%s: gnuplot %s/%s failed (is gnuplot installed?): no chart\n", tool,
                    o->out_dir, gp);
    }
}

/* ------------------------------------------------------------ report */

static void fmt_bytes(char *buf, size_t len, double b, int below)
{
    if (isnan(b))
        snprintf(buf, len, "not reached");
    else
        snprintf(buf, len, "%s%.1f KB", below ? "≤ " : "", b / 1000);
}

static void fmt_ms(char *buf, size_t len, double ms)
{
    if (isnan(ms))
        snprintf(buf, len, "—");
    else
        snprintf(buf, len, "%.2f", ms);
}

void rd_report(FILE *f, const Options *o, const Summary *s, int n)
{
    char bf[16] = "default", lv[16] = "default";
    if (o->base_faces) snprintf(bf, sizeof bf, "%d", o->base_faces);
    if (o->levels) snprintf(lv, sizeof lv, "%d", o->levels);
    fprintf(f,
            "Rate-distortion against Draco (-qp %d..%d -cl %d, and coarser qp down to 4 where -qp "
            "7 is already above 60 dB); WSS: one stream with the encoder's "
            "defaults, decoded from %d byte budgets and from each level's shortest prefix. "
            "Metric samples per surface: %lld%s. Decoding time (%s): median of %d interleaved "
            "repeats.\n"
            "Bytes at a target PSNR: log(bytes) linear in PSNR between the two neighbouring points "
            "of each codec's upper envelope (for a level-scalable stream this interpolates between "
            "levels, which the stream cannot decode in between); decoding time linear in PSNR "
            "between the same points. '≤': the codec's smallest point is already above the target. "
            "'WSS decodable': the smallest measured WSS point at or above the target.\n"
            "WSS encoder settings: base faces %s%s, levels %s.\n\n",
            DRACO_QP_MIN, DRACO_QP_MAX, DRACO_CL, o->budgets, (long long)o->samples,
            o->samples ? "" : " (wss_distance's default: max(10^6, 10 per face))",
            o->thread_clock ? "the thread's CPU time" : "wall clock", o->repeat, bf,
            o->base_by_rate ? " (chosen by rate)" : "", lv);
    for (int g = DENSE; g <= CAD; g++) {
        int any = 0;
        for (int i = 0; i < n; i++)
            any |= s[i].group == g;
        if (!any) continue;
        fprintf(f, "### %s meshes\n\n", rd_group_name[g]);
        fprintf(
            f,
            "| mesh | faces | WSS stream (levels) | Draco @60 | WSS @60 | ratio @60 | WSS "
            "decodable @60 "
            "| Draco @70 | WSS @70 | ratio @70 | WSS decodable @70 | WSS max PSNR | Draco max PSNR "
            "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        for (int i = 0; i < n; i++) {
            if (s[i].group != g) continue;
            char b[4][32], r[2][32], d[2][32];
            for (int t = 0; t < NTARGETS; t++) {
                fmt_bytes(b[2 * t], sizeof b[0], s[i].bytes_at[0][t], s[i].below_at[0][t]);
                fmt_bytes(b[2 * t + 1], sizeof b[0], s[i].bytes_at[1][t], s[i].below_at[1][t]);
                fmt_bytes(d[t], sizeof d[t], s[i].reach_bytes[1][t], 0);
                const double ratio = s[i].bytes_at[1][t] / s[i].bytes_at[0][t];
                if (isnan(ratio))
                    snprintf(r[t], sizeof r[t], "—");
                else
                    snprintf(r[t], sizeof r[t], "%.2f", ratio);
            }
            fprintf(f,
                    "| %s | %d | %zu (%d) | %s | %s | %s | %s | %s | %s | %s | %s | %.1f dB | %.1f "
                    "dB |\n",
                    s[i].name, s[i].faces, s[i].stream_bytes, s[i].levels, b[0], b[1], r[0], d[0],
                    b[2], b[3], r[1], d[1], s[i].max_psnr[1], s[i].max_psnr[0]);
        }
        fprintf(
            f, "\n| mesh | Draco ms @60 | WSS ms @60 | WSS/Draco @60 | Draco ms @70 | WSS ms @70 | "
               "WSS/Draco @70 | Draco full decode (qp 14) | WSS full decode (finest level) | WSS "
               "full decode, extra stream | timing spread "
               "|\n|---|---|---|---|---|---|---|---|---|---|---|\n");
        for (int i = 0; i < n; i++) {
            if (s[i].group != g) continue;
            char m[4][32], r[2][32], t[3][64];
            for (int k = 0; k < NTARGETS; k++) {
                fmt_ms(m[2 * k], sizeof m[0], s[i].ms_at[0][k]);
                fmt_ms(m[2 * k + 1], sizeof m[0], s[i].ms_at[1][k]);
                fmt_ms(r[k], sizeof r[k], s[i].ms_at[1][k] / s[i].ms_at[0][k]);
            }
            for (int k = 0; k < 3; k++) {
                if (s[i].tput[k] > 0)
                    snprintf(t[k], sizeof t[k], "%.2f M tri/s (%lld tri%s)", s[i].tput[k] / 1e6,
                             (long long)s[i].tput_tri[k], k == 2 ? "" : "");
                else
                    snprintf(t[k], sizeof t[k], "—");
            }
            char lvl[16] = "";
            if (s[i].tput[2] > 0) snprintf(lvl, sizeof lvl, ", L%d", s[i].tput_level);
            fprintf(f, "| %s | %s | %s | %s | %s | %s | %s | %s | %s (L%d) | %s%s | %.0f%% |\n",
                    s[i].name, m[0], m[1], r[0], m[2], m[3], r[1], t[0], t[1], s[i].levels, t[2],
                    lvl, 100 * s[i].spread);
        }
        /* The decoder's (bytes, finest level) chosen per target (bench_rd.c:
         * each budget also decoded one and two levels below the level its
         * bits reach); "finest": the default decode above is the best. */
        fprintf(f,
                "\nWSS with the decoder's finest level chosen per target (the fastest level at "
                "the target, and the fewest bytes over all levels):\n\n"
                "| mesh | WSS ms @60 (level, bytes) | WSS/Draco @60 | WSS ms @70 (level, bytes) | "
                "WSS/Draco @70 | fewest bytes @60 (level), ratio | @70 |\n"
                "|---|---|---|---|---|---|---|\n");
        for (int i = 0; i < n; i++) {
            if (s[i].group != g) continue;
            char c[NTARGETS][64], r[NTARGETS][32], b[NTARGETS][64];
            for (int k = 0; k < NTARGETS; k++) {
                char lv[16], lb[16];
                if (s[i].best_ms_level[k])
                    snprintf(lv, sizeof lv, "L%d", s[i].best_ms_level[k]);
                else
                    snprintf(lv, sizeof lv, "finest");
                if (s[i].best_bytes_level[k])
                    snprintf(lb, sizeof lb, "L%d", s[i].best_bytes_level[k]);
                else
                    snprintf(lb, sizeof lb, "finest");
                if (isnan(s[i].best_ms[k]))
                    snprintf(c[k], sizeof c[k], "—");
                else
                    snprintf(c[k], sizeof c[k], "%.2f (%s, %.1f KB)", s[i].best_ms[k], lv,
                             s[i].best_ms_bytes[k] / 1000);
                fmt_ms(r[k], sizeof r[k], s[i].best_ms[k] / s[i].ms_at[0][k]);
                if (isnan(s[i].best_bytes[k]))
                    snprintf(b[k], sizeof b[k], "—");
                else
                    snprintf(b[k], sizeof b[k], "%.1f KB (%s), %.2f", s[i].best_bytes[k] / 1000,
                             lb, s[i].best_bytes[k] / s[i].bytes_at[0][k]);
            }
            fprintf(f, "| %s | %s | %s | %s | %s | %s | %s |\n", s[i].name, c[0], r[0], c[1], r[1],
                    b[0], b[1]);
        }
        fprintf(f, "\n");
    }
}

void rd_write_summary_csv(const Options *o, const Summary *s, int n)
{
    char path[4400];
    rd_pathf(path, sizeof path, "%s/summary.csv", o->out_dir);
    FILE *f = fopen(path, "w");
    if (!f) return;
    fprintf(
        f,
        "mesh,group,faces,stream_bytes,levels,draco_bytes_60,wss_bytes_60,ratio_60,draco_bytes_70,"
        "wss_bytes_70,ratio_70,wss_max_psnr,draco_max_psnr,draco_ms_60,wss_ms_60,draco_ms_70,"
        "wss_ms_70,draco_tri_per_s,wss_tri_per_s,wss_extra_tri_per_s,wss_extra_level,spread,"
        "wss_best_ms_60,wss_best_ms_level_60,wss_best_ms_70,wss_best_ms_level_70\n");
    for (int i = 0; i < n; i++)
        fprintf(
            f,
            "%s,%s,%d,%zu,%d,%.0f,%.0f,%.4f,%.0f,%.0f,%.4f,%.3f,%.3f,%.4f,%.4f,%.4f,%.4f,%.0f,%.0f,"
            "%.0f,%d,%.3f,%.4f,%d,%.4f,%d\n",
            s[i].name, rd_group_name[s[i].group], s[i].faces, s[i].stream_bytes, s[i].levels,
            s[i].bytes_at[0][0], s[i].bytes_at[1][0], s[i].bytes_at[1][0] / s[i].bytes_at[0][0],
            s[i].bytes_at[0][1], s[i].bytes_at[1][1], s[i].bytes_at[1][1] / s[i].bytes_at[0][1],
            s[i].max_psnr[1], s[i].max_psnr[0], s[i].ms_at[0][0], s[i].ms_at[1][0],
            s[i].ms_at[0][1], s[i].ms_at[1][1], s[i].tput[0], s[i].tput[1], s[i].tput[2],
            s[i].tput_level, s[i].spread, s[i].best_ms[0], s[i].best_ms_level[0], s[i].best_ms[1],
            s[i].best_ms_level[1]);
    fclose(f);
}
