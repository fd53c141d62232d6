#!/usr/bin/env bash
# Charts of wss-play's headless CSV files (gnuplot, PNG).
#   tools/play-charts.sh [-o DIR] CSV...
# For every CSV: NAME-time.png, the predicted and the measured frame time per
# frame with the budget (the paper's Figure 7). With several CSVs also
# controllers.png, every run's whole frame time (measured + control overhead)
# against the budget, and estimators.png, each run's mean prediction error
# against its mean overhead (one point per CSV, labelled by its estimator).
set -euo pipefail
out=""
if [ "${1:-}" = "-o" ]; then
    out="$2"
    shift 2
fi
if [ $# -lt 1 ] || [ "${1:-}" = "-h" ] || [ "${1:-}" = "--help" ]; then
    sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'
    [ $# -ge 1 ] && exit 0 || exit 2
fi
command -v gnuplot >/dev/null || { echo "play-charts.sh: gnuplot is not installed" >&2; exit 1; }
for f in "$@"; do
    [ -r "$f" ] || { echo "play-charts.sh: $f: cannot read" >&2; exit 1; }
    head -n 1 "$f" | grep -q '^frame,predicted_ms,measured_ms,overhead_ms,total_ms,budget_ms' ||
        { echo "play-charts.sh: $f: not a wss-play CSV" >&2; exit 1; }
done
[ -n "$out" ] || out="$(dirname "$1")"
mkdir -p "$out"

name() { basename "$1" .csv; }
budget() { awk -F, 'NR == 2 { print $6; exit }' "$1"; }

for f in "$@"; do
    n="$(name "$f")"
    gnuplot <<GP
set terminal pngcairo size 900,500 font ",10"
set output "$out/$n-time.png"
set datafile separator ","
set title "$n: predicted and measured frame time"
set xlabel "frame"
set ylabel "ms"
set key top left
set grid
plot "$f" using 1:3 with lines lw 2 lc rgb "#1f77b4" title "measured (median of repeats)", \
     "" using 1:2 with lines lw 2 dt 2 lc rgb "#d62728" title "predicted before drawing", \
     "" using 1:4 with lines lw 1 lc rgb "#2ca02c" title "estimation + control", \
     $(budget "$f") with lines lw 1 lc rgb "black" title "budget"
GP
    echo "$out/$n-time.png"
done

if [ $# -gt 1 ]; then
    plots=""
    for f in "$@"; do
        plots="$plots \"$f\" using 1:5 with lines lw 2 title \"$(name "$f")\","
    done
    b="$(budget "$1")"
    gnuplot <<GP
set terminal pngcairo size 900,500 font ",10"
set output "$out/controllers.png"
set datafile separator ","
set title "whole frame time (measured + control overhead) against the budget"
set xlabel "frame"
set ylabel "ms"
set key top left
set grid
plot $plots $b with lines lw 1 lc rgb "black" title "budget", 1.05 * $b with lines dt 3 lc rgb "black" title "budget + 5%"
GP
    echo "$out/controllers.png"
    pts="$out/estimators.dat"
    : >"$pts"
    for f in "$@"; do
        awk -F, -v n="$(name "$f")" 'NR > 1 && $3 > 0 { e += ($2 > $3 ? $2 - $3 : $3 - $2) / $3;
                                     o += $4 / $5; k++; est = $21 }
             END { if (k) printf "%.4f %.4f %s:%s\n", 100 * o / k, 100 * e / k, n, est }' "$f" >>"$pts"
    done
    gnuplot <<GP
set terminal pngcairo size 700,500 font ",10"
set output "$out/estimators.png"
set title "prediction error against estimation overhead"
set xlabel "overhead, % of the frame"
set ylabel "mean |predicted - measured| / measured, %"
set grid
set offsets 0.5, 0.5, 1, 1
plot "$pts" using 1:2 with points pt 7 ps 1.5 notitle, "" using 1:2:3 with labels offset 0,1 notitle
GP
    echo "$out/estimators.png"
fi
