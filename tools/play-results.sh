#!/usr/bin/env bash
# The controller and player figures of RESULTS.md: every run of wss-play they
# come from, and one summary line per run.
#   tools/play-results.sh BUILD OUTDIR [wall|cpu] [REPEAT]
# Per scene (figure7, house): the fixed controller at the top level measures
# the top level's cost; the budget is half its 95th-percentile frame; then the
# predictive and reactive controllers and every fixed level (for figure7 also
# every pair of per-object levels) run under that budget. clip-sweep and the
# estimator variants add prediction-error data. Charts with play-charts.sh.
set -euo pipefail
build="$1"
out="$2"
clock="${3:-cpu}"
repeat="${4:-5}"
play="$build/tools/wss-play"
mkdir -p "$out"
common=(--headless --clock "$clock" --repeat "$repeat")

# summary CSV: within % (total <= budget + 5%), mean triangles, overhead %,
# prediction error mean / p95 / max (%), median repeat noise (%)
stats() { python3 "$(dirname "$0")/play-stats.py" --columns "$1"; }
# half the top level's cost: its 95th percentile frame (whole frame, overhead
# included), so that one preempted frame does not set the budget
half_p95() {
    python3 -c 'import csv, sys
t = sorted(float(r["total_ms"]) for r in csv.DictReader(open(sys.argv[1])))
print("%.3f" % (t[int(0.95 * (len(t) - 1))] / 2))' "$1"
}
run() { # name args...
    local name="$1"
    shift
    "$play" "$@" "${common[@]}" --csv "$out/$name.csv" >"$out/$name.sum" 2>"$out/$name.log"
    echo "$name $(stats "$out/$name.csv")" | tee -a "$out/summary.txt"
}
: >"$out/summary.txt"
echo "# run within% mean_triangles overhead% err_mean% err_p95% err_max% noise%" >>"$out/summary.txt"

for scene in figure7 house; do
    top=4
    [ "$scene" = house ] && top=3
    run "$scene-fixed-top" "$scene" --controller fixed --level "$top"
    budget=$(half_p95 "$out/$scene-fixed-top.csv")
    echo "$scene budget $budget" | tee -a "$out/summary.txt"
    run "$scene-predictive" "$scene" --budget-ms "$budget"
    run "$scene-reactive" "$scene" --budget-ms "$budget" --controller reactive
    for l in $(seq 0 "$top"); do
        run "$scene-fixed-$l" "$scene" --budget-ms "$budget" --controller fixed --level "$l"
    done
    if [ "$scene" = figure7 ]; then
        for a in 0 1 2 3 4; do
            for b in 0 1 2 3 4; do
                run "figure7-fixed-$a-$b" figure7 --budget-ms "$budget" --controller fixed --level "$a,$b"
            done
        done
        run figure7-est-per-level figure7 --budget-ms "$budget" --per-level
        run figure7-est-exact figure7 --budget-ms "$budget" --estimator exact
        run figure7-est-bounds figure7 --budget-ms "$budget" --estimator bounds
    fi
done
run clip-sweep-fixed-top clip-sweep --controller fixed --level 3
budget=$(half_p95 "$out/clip-sweep-fixed-top.csv")
run clip-sweep-predictive clip-sweep --budget-ms "$budget"
