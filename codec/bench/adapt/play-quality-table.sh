#!/bin/sh
# Equal-time table from play-quality.sh's data: for each time of the first
# mode's points (the uniform runs), or of TIMES ("2.5 3 3.5 ..." ms) when
# set, every mode's PSNR interpolated linearly in
# time between its two points that bracket it (its points sorted by time;
# "-" outside its range). Markdown rows on stdout.
# Usage: [TIMES="..."] play-quality-table.sh PLAY_QUALITY_DAT [MODE...]
set -eu
dat="$1"; shift
modes="${*:-uniform curvature silhouette}"
awk -v modes="$modes" -v times="${TIMES:-}" '
{ n[$1]++; t[$1, n[$1]] = $3; q[$1, n[$1]] = $4 }
function sort_mode(m,   i, j, x) {
    for (i = 2; i <= n[m]; i++)
        for (j = i; j > 1 && t[m, j] < t[m, j - 1]; j--) {
            x = t[m, j]; t[m, j] = t[m, j - 1]; t[m, j - 1] = x
            x = q[m, j]; q[m, j] = q[m, j - 1]; q[m, j - 1] = x
        }
}
function at(m, x,   i, f) {
    if (n[m] == 0 || x < t[m, 1] || x > t[m, n[m]]) return "-"
    for (i = 1; i < n[m]; i++)
        if (x <= t[m, i + 1]) {
            f = t[m, i + 1] > t[m, i] ? (x - t[m, i]) / (t[m, i + 1] - t[m, i]) : 0
            return sprintf("%.1f", q[m, i] + f * (q[m, i + 1] - q[m, i]))
        }
    return sprintf("%.1f", q[m, n[m]])
}
END {
    k = split(modes, ms, " ")
    for (i = 1; i <= k; i++) sort_mode(ms[i])
    printf "| time (ms) |"; for (i = 1; i <= k; i++) printf " %s dB |", ms[i]; printf "\n"
    printf "|---|"; for (i = 1; i <= k; i++) printf "---|"; printf "\n"
    nt = split(times, ts, " ")
    if (nt == 0)
        for (j = 1; j <= n[ms[1]]; j++) ts[++nt] = t[ms[1], j]
    for (j = 1; j <= nt; j++) {
        x = ts[j] + 0
        printf "| %.2f |", x
        for (i = 1; i <= k; i++) printf " %s |", at(ms[i], x)
        printf "\n"
    }
}' "$dat"
