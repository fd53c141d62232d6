#!/bin/sh
# Quality against frame time over figure7 with the player's modes: for each
# budget, wss-play's predictive controller with --adapt uniform, curvature and
# silhouette writes every frame; quality is the image PSNR (colour channels
# 0..1) against the same frame drawn from the finest uniform level (the full
# decoded mesh, --controller fixed at the top level), time the mean measured
# frame plus the controller's overhead (thread CPU clock).
#
# The per-frame errors are kept (every STEP-th frame, default 2), and ROUNDS
# rounds (default 3) are run, each round taking every budget and, within a
# budget, every mode one after the other (so that the modes compared at a
# budget share the machine's state). play-quality-paired.py turns them into
# paired per-frame differences at equal time.
#
# Output in OUT: play-quality.dat (mode, budget, mean ms over the rounds,
# PSNR of the mean squared error over every kept frame of every round),
# play-quality-frames.dat (mode budget round frame mean_total_ms mse),
# play-quality-runs.dat (mode budget round and the run's summary: within%,
# overhead%, mean |error|%, adapted frames, their within% and mean |error|%),
# the runs' CSVs (MODE-BUDGET-rROUND.csv) and play-quality.png (gnuplot).
# Usage: [QUALITY=Q] [MODES="..."] [STEP=K] [ROUNDS=R] [FIRST_ROUND=N] [EXTRA="flags"]
#        [JOBS=J] [CORE=C] [REF=DIR] play-quality.sh WSS_PLAY OUT [BUDGET_MS...]
# QUALITY, when set, is passed as --quality Q to the controlled runs (default:
# the player's own default); MODES defaults to "uniform curvature silhouette";
# EXTRA is added to every controlled run (e.g. "--model calibrated --scale S
# --margin M --overhead-ms X --rebuild-ns R": the host taken out of the
# choices, so that every round of a budget draws the same frames); JOBS
# compares run at once, on the other core than CORE (the timed one, default
# 1); REF, when set, is the reference frames of an earlier run (its ref/
# folder) instead of drawing them again; FIRST_ROUND numbers the rounds from N
# (default 1), so that rounds run apart can be pooled.
set -eu
play="$1"; out="$2"; shift 2
budgets="${*:-3 4 5 6 7 8}"
modes="${MODES:-uniform curvature silhouette}"
qual="${QUALITY:+--quality $QUALITY}"
step="${STEP:-2}"
rounds="${ROUNDS:-3}"
extra="${EXTRA:-}"
mkdir -p "$out"
common="figure7 --headless --clock cpu --repeat 3"
core="${CORE:-1}"; cmpcore=$((1 - core))
refdir="${REF:-$out/ref}"
if [ -z "${REF:-}" ]; then
    rm -rf "$out/ref"
    taskset -c "$core" "$play" $common --controller fixed --level 4 --png-dir "$out/ref" --json >"$out/ref.json" 2>/dev/null
fi
refs=$(ls "$refdir"/frame_*.png | awk -v s="$step" '{ f = $0; sub(/.*frame_0*/, "", f); sub(/\.png$/, "", f); if (f % s == 0) print $0 }')
: >"$out/play-quality-frames.dat"
: >"$out/play-quality-runs.dat"
field() { sed "s/.*\"$1\": \([-0-9.]*\).*/\1/" "$2"; }
r="${FIRST_ROUND:-1}"; k=0
while [ "$r" -lt "$((${FIRST_ROUND:-1} + rounds))" ]; do
    for b in $budgets; do
        for mode in $modes; do
            d="$out/$mode-$b"
            rm -rf "$d"
            taskset -c "$core" "$play" $common --budget-ms "$b" --adapt "$mode" $qual $extra \
                --png-dir "$d" --csv "$out/$mode-$b-r$r.csv" --json >"$d.json" 2>/dev/null
            ms=$(field mean_total_ms "$d.json")
            echo "$mode $b $r $(field within_pct "$d.json") $(field overhead_pct "$d.json")" \
                "$(field mean_abs_err_pct "$d.json") $(field adapted_frames "$d.json")" \
                "$(field adapted_within_pct "$d.json") $(field adapted_mean_abs_err_pct "$d.json")" \
                >>"$out/play-quality-runs.dat"
            # the frames compared beside the next runs (each compare is
            # mostly process start-up), off the timed core
            k=$((k + 1)); mv "$d" "$out/cmp-$k"
            (for f in $refs; do echo "$f"; done |
                taskset -c "$cmpcore" xargs -P "${JOBS:-6}" -I{} sh -c \
                    'e=$(compare -metric MSE "$1" "$2/$(basename "$1")" null: 2>&1 || true)
                     n=$(basename "$1" .png); e=${e#*(}; echo "$3 ${n#frame_} $4 ${e%)*}"' \
                    sh {} "$out/cmp-$k" "$mode $b $r" "$ms" >"$out/cmp-$k.dat"
             rm -rf "$out/cmp-$k") &
        done
    done
    r=$((r + 1))
done
wait
i=1
while [ "$i" -le "$k" ]; do
    sort -k4n "$out/cmp-$i.dat" >>"$out/play-quality-frames.dat"; rm -f "$out/cmp-$i.dat"
    i=$((i + 1))
done
# the pooled points: mean time of the rounds, PSNR of the mean squared error
# over every kept frame of every round (identical frames count as error 0,
# not as an arbitrary finite PSNR)
awk '{ k = $1 " " $2; if (!(k in n)) order[++nk] = k
       n[k]++; s[k] += $6; if (!((k, $3) in seen)) { seen[k, $3] = 1; t[k] += $5; nr[k]++ } }
     END { for (i = 1; i <= nk; i++) { k = order[i]; e = s[k] / n[k]
           printf "%s %.4f %.3f\n", k, t[k] / nr[k], (e > 0 ? 10 * log(1 / e) / log(10) : 99) } }' \
    "$out/play-quality-frames.dat" | sort -k1,1 -k2g >"$out/play-quality.dat"
gnuplot <<GP
set terminal pngcairo size 800,560
set output "$out/play-quality.png"
set title "figure7: image PSNR against the finest uniform level, by frame time${QUALITY:+ (--quality $QUALITY)}"
set xlabel "mean frame time incl. control (ms, thread CPU clock)"
set ylabel "PSNR (dB) of the mean squared error, 1 frame in $step, $rounds rounds"
set key bottom right
set grid
# each mode's points in order of time (a larger budget can run faster)
plot "< grep '^uniform' $out/play-quality.dat | sort -g -k3" using 3:4 with linespoints title "uniform levels", \
     "< grep '^curvature' $out/play-quality.dat | sort -g -k3" using 3:4 with linespoints title "static non-uniform (curvature)", \
     "< grep '^silhouette' $out/play-quality.dat | sort -g -k3" using 3:4 with linespoints title "view-dependent (silhouette)"
GP
