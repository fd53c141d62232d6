#!/bin/sh
# Quality against frame time over figure7 with the player's modes: for each
# budget, wss-play's predictive controller with --adapt uniform, curvature and
# silhouette writes every frame; quality is the image PSNR (of the mean
# squared error over every 10th frame, colour channels 0..1) against the same
# frame drawn from the finest uniform level (the full decoded mesh,
# --controller fixed at the top level), time the mean measured frame plus the
# controller's overhead. Output: OUT/play-quality.dat (mode, budget,
# mean ms, mean dB) and OUT/play-quality.png (gnuplot).
# Usage: [QUALITY=Q] [MODES="..."] play-quality.sh WSS_PLAY OUT [BUDGET_MS...]
# QUALITY, when set, is passed as --quality Q to the controlled runs (default:
# the player's own default); MODES defaults to "uniform curvature silhouette".
set -eu
play="$1"; out="$2"; shift 2
budgets="${*:-3 4 5 6 7 8}"
modes="${MODES:-uniform curvature silhouette}"
qual="${QUALITY:+--quality $QUALITY}"
mkdir -p "$out"
common="figure7 --headless --clock cpu --repeat 3"
taskset -c 1 "$play" $common --controller fixed --level 4 --png-dir "$out/ref" --json >"$out/ref.json" 2>/dev/null
: >"$out/play-quality.dat"
for mode in $modes; do
    for b in $budgets; do
        d="$out/$mode-$b"
        rm -rf "$d"
        taskset -c 1 "$play" $common --budget-ms "$b" --adapt "$mode" $qual --png-dir "$d" --json >"$d.json" 2>/dev/null
        ms=$(sed 's/.*"mean_total_ms": \([0-9.]*\).*/\1/' "$d.json")
        # PSNR of the mean squared error over the frames (identical frames
        # count as error 0, not as an arbitrary finite PSNR)
        for f in "$out"/ref/frame_*0.png; do
            e=$(compare -metric MSE "$f" "$d/$(basename "$f")" null: 2>&1 || true)
            e=${e#*(}; echo "${e%)*}"
        done | awk -v m="$mode" -v b="$b" -v ms="$ms" '{ s += $1; n++ }
            END { e = s / n; printf "%s %s %s %.3f\n", m, b, ms, (e > 0 ? 10 * log(1 / e) / log(10) : 99) }' \
            >>"$out/play-quality.dat"
        rm -rf "$d"
    done
done
gnuplot <<GP
set terminal pngcairo size 800,560
set output "$out/play-quality.png"
set title "figure7: image PSNR against the finest uniform level, by frame time${QUALITY:+ (--quality $QUALITY)}"
set xlabel "mean frame time incl. control (ms, thread CPU clock)"
set ylabel "PSNR (dB) of the mean squared error, every 10th frame"
set key bottom right
set grid
# each mode's points in order of time (a larger budget can run faster)
plot "< grep '^uniform' $out/play-quality.dat | sort -g -k3" using 3:4 with linespoints title "uniform levels", \
     "< grep '^curvature' $out/play-quality.dat | sort -g -k3" using 3:4 with linespoints title "static non-uniform (curvature)", \
     "< grep '^silhouette' $out/play-quality.dat | sort -g -k3" using 3:4 with linespoints title "view-dependent (silhouette)"
GP
