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
stats() {
python3 - "$1" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
n = len(rows)
b = float(rows[0]["budget_ms"])
within = sum(float(r["total_ms"]) <= 1.05 * b for r in rows)
w2 = [r for r in rows if 120 <= int(r["frame"]) <= 130]
within2 = sum(float(r["total_ms"]) <= 1.05 * b for r in w2)
err = sorted(abs(float(r["predicted_ms"]) - float(r["measured_ms"])) / float(r["measured_ms"]) for r in rows)
noise = sorted(float(r["noise"]) for r in rows)
tot = sum(float(r["total_ms"]) for r in rows)
over = sum(float(r["overhead_ms"]) for r in rows)
tris = sum(float(r["triangles"]) for r in rows) / n
ad = [r for r in rows if "criterion" in r and any(c in ("curvature","silhouette") for c in r["criterion"].split("|"))]
s = "budget %.2f within %.1f%% (120-130: %d/%d) tris %.0f overhead %.2f%% err mean %.1f p95 %.1f max %.1f noise %.1f%% frames %d" % (b, 100 * within / n, within2, len(w2), tris, 100 * over / tot,
      100 * sum(err) / n, 100 * err[int(0.95 * (n - 1))], 100 * err[-1], 100 * noise[n // 2], n)
if ad:
    e2 = [abs(float(r["predicted_ms"]) - float(r["measured_ms"])) / float(r["measured_ms"]) for r in ad]
    w3 = sum(float(r["total_ms"]) <= 1.05 * b for r in ad)
    s += " | adapted frames %d: within %.1f%% err mean %.1f" % (len(ad), 100 * w3 / len(ad), 100 * sum(e2) / len(ad))
print(s)
PY
}
run() { name=$1; shift; "$play" "$@" --headless --csv "$out/$name.csv" > "$out/$name.log" 2>&1; echo "$name rc=$? $(stats "$out/$name.csv")"; }
for s in figure7 house clip-sweep; do
  run $s-desktop $s --budget-fraction 0.5
  run $s-mobile $s --budget-fraction 0.5 --profile mobile
done
for s in figure7 house; do
  run $s-reactive $s --budget-fraction 0.5 --controller reactive
  run $s-curvature $s --budget-fraction 0.5 --adapt curvature
done
