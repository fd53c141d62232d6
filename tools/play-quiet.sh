#!/usr/bin/env bash
# The player's figures with the tool's defaults (wall clock, 9 draws a frame):
# per scene and profile the predictive controller at half the top level's cost,
# the reactive baseline and the curvature adaptation on figure7 and house; one
# summary line per run (within budget + 5%, the abrupt change's frames 120-130,
# triangles, overhead, prediction error mean / p95 / max, repeat noise, and the
# adapted frames apart). Meant for a machine with nothing else running.
#   tools/play-quiet.sh BUILD OUTDIR
set -u
[ $# -eq 2 ] || { echo "usage: $0 BUILD OUTDIR" >&2; exit 2; }
b=$1; out=$2; mkdir -p "$out"
play=$b/tools/wss-play
stats() { python3 "$(dirname "$0")/play-stats.py" "$1"; }
run() { name=$1; shift; "$play" "$@" --headless --csv "$out/$name.csv" > "$out/$name.log" 2>&1; echo "$name rc=$? $(stats "$out/$name.csv")"; }
for s in figure7 house clip-sweep; do
  run $s-desktop $s --budget-fraction 0.5
  run $s-mobile $s --budget-fraction 0.5 --profile mobile
done
for s in figure7 house; do
  run $s-reactive $s --budget-fraction 0.5 --controller reactive
  run $s-curvature $s --budget-fraction 0.5 --adapt curvature
done
