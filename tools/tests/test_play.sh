#!/bin/sh
# wss-play headless on a tiny scene: exit codes, the CSV's columns and row
# count, the per-object values and the controllers' levels (never times).
# Usage: test_play.sh WSS_PLAY SRCDIR
set -u
play="$1"
src="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
export XDG_CACHE_HOME="$tmp/cache"
fail=0
no() { echo "FAIL: $*" >&2; fail=1; }
common="--headless --no-drift --no-pin --device $src/play_tiny.profile --repeat 1"

"$play" --help >/dev/null || no "--help"
"$play" >/dev/null 2>&1; [ $? = 2 ] || no "no input must exit 2"
"$play" "$src/play_tiny.scene" --controller sometimes >/dev/null 2>&1; [ $? = 2 ] || no "bad controller must exit 2"
"$play" "$src/play_tiny.scene" --adapt sideways $common >/dev/null 2>&1; [ $? = 2 ] || no "bad --adapt must exit 2"
"$play" "$tmp/missing.scene" $common >/dev/null 2>"$tmp/err"; [ $? = 1 ] || no "missing scene must exit 1"
grep -q "missing.scene" "$tmp/err" || no "the message must name the missing file"
printf 'camera 0 0 0 4 0 0 0\nobject a shape:box\nlevels x\n' >"$tmp/bad.scene"
"$play" "$tmp/bad.scene" $common >/dev/null 2>"$tmp/err"; [ $? = 1 ] || no "bad scene must exit 1"
[ "$(wc -l <"$tmp/err")" = 1 ] || no "bad scene: one line on stderr"
grep -q "bad.scene:3:" "$tmp/err" || no "bad scene: the message names file and line"

# predictive, five frames
"$play" "$src/play_tiny.scene" $common --frames 5 --budget-ms 50 --csv "$tmp/p.csv" >"$tmp/sum" 2>"$tmp/log" ||
    { cat "$tmp/log" >&2; no "predictive run"; }
[ "$(wc -l <"$tmp/p.csv")" = 6 ] || no "header + 5 rows expected, got $(wc -l <"$tmp/p.csv")"
head -n 1 "$tmp/p.csv" | tr ',' '\n' >"$tmp/cols"
for c in frame predicted_ms measured_ms overhead_ms level eps_t triangles V F S P pclipped pculled noise estimator; do
    grep -qx "$c" "$tmp/cols" || no "column $c missing"
done
grep -q "encoding ball" "$tmp/log" || no "the first use encodes the mesh with a progress line"
grep -q "5 of 5 frames\|of 5 frames" "$tmp/sum" || no "summary line"
# per-object values joined with |: the ring is absent on frames 0 and 1
awk -F, 'NR > 1 { split($8, l, "|"); if (length(l) != 2) bad = 1;
                  if ($1 < 2 && l[2] != -1) bad = 1; if ($1 >= 2 && l[2] < 0) bad = 1;
                  if ($15 !~ /\|/ || $16 !~ /\|/) bad = 1 }
         END { exit bad }' "$tmp/p.csv" || no "per-object columns"
# the second run finds the streams in the cache
"$play" "$src/play_tiny.scene" $common --frames 2 --csv "$tmp/q.csv" >/dev/null 2>"$tmp/log2" || no "second run"
grep -q "encoding" "$tmp/log2" && no "the second run must not encode again"

# fixed at level 1: every present object at level 1 (the ring's top is 1)
"$play" "$src/play_tiny.scene" $common --frames 4 --controller fixed --level 1 --csv "$tmp/f.csv" >/dev/null 2>&1 ||
    no "fixed run"
awk -F, 'NR > 1 && $1 >= 2 && $8 != "1|1" { bad = 1 } END { exit bad }' "$tmp/f.csv" || no "fixed levels"
# reactive starts at level 0
"$play" "$src/play_tiny.scene" $common --frames 3 --controller reactive --csv "$tmp/r.csv" >/dev/null 2>&1 ||
    no "reactive run"
awk -F, 'NR == 2 && $8 != "0|-1" { bad = 1 } END { exit bad }' "$tmp/r.csv" || no "reactive first level"
# --adapt: every mode plays; the CSV names each object's criterion, eps_t and
# the triangles sent; fixed at level 1 in silhouette mode draws the
# view-dependent eps_t = 1 selection of level 1
for mode in curvature silhouette auto; do
    "$play" "$src/play_tiny.scene" $common --frames 4 --budget-ms 50 --adapt $mode \
        --csv "$tmp/a_$mode.csv" >"$tmp/asum" 2>"$tmp/alog" || { cat "$tmp/alog" >&2; no "--adapt $mode run"; }
    head -n 1 "$tmp/a_$mode.csv" | tr ',' '\n' >"$tmp/acols"
    for c in adapt criterion sent rebuilt eps_t; do
        grep -qx "$c" "$tmp/acols" || no "--adapt $mode: column $c missing"
    done
    grep -q "adapted mesh" "$tmp/asum" || no "--adapt $mode: summary of the adapted frames"
done
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "criterion") k = i }
         NR > 1 { split($k, c, "|"); if (c[1] != "curvature" && c[1] != "uniform") bad = 1 }
         END { exit bad }' "$tmp/a_curvature.csv" || no "curvature mode drew another criterion"
"$play" "$src/play_tiny.scene" $common --frames 4 --controller fixed --level 1 --adapt silhouette \
    --csv "$tmp/fs.csv" >/dev/null 2>&1 || no "fixed silhouette run"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "criterion") k = i }
         NR > 1 && $1 >= 2 && ($8 != "1|1" || $9 != "1|1" || $k != "silhouette|silhouette") { bad = 1 }
         END { exit bad }' "$tmp/fs.csv" || no "fixed silhouette: level 1, eps_t 1, view-dependent"
# --budget-fraction: F x the measured top-level cost of the frame the log
# names (the run's own draws, so only the relation is checked, not a time);
# --budget-predicted: F x the predicted one (the tiny profile, no drift check)
"$play" "$src/play_tiny.scene" $common --frames 4 --budget-fraction 0.5 --csv "$tmp/b.csv" \
    >/dev/null 2>"$tmp/blog" || { cat "$tmp/blog" >&2; no "--budget-fraction run"; }
m=$(sed -n 's/.*measured top-level cost of frame [0-9]* (\([0-9.]*\) ms.*/\1/p' "$tmp/blog")
[ -n "$m" ] || no "--budget-fraction: the log names the measured top-level cost"
awk -F, -v m="$m" 'NR == 2 { d = $6 - 0.5 * m; if (d < -0.002 || d > 0.002) bad = 1 } END { exit bad }' \
    "$tmp/b.csv" || no "--budget-fraction: budget = 0.5 x the measured cost ($m ms)"
"$play" "$src/play_tiny.scene" $common --frames 4 --budget-fraction 0.5 --budget-predicted \
    --csv "$tmp/bp.csv" >/dev/null 2>"$tmp/bplog" || no "--budget-predicted run"
pr=$(sed -n 's/.*predicted top-level cost of frame [0-9]* (\([0-9.]*\) ms.*/\1/p' "$tmp/bplog")
[ -n "$pr" ] || no "--budget-predicted: the log names the predicted top-level cost"
awk -F, -v m="$pr" 'NR == 2 { d = $6 - 0.5 * m; if (d < -0.002 || d > 0.002) bad = 1 } END { exit bad }' \
    "$tmp/bp.csv" || no "--budget-predicted: budget = 0.5 x the predicted cost ($pr ms)"
# a single shape plays on an orbit; --json gives one object
"$play" shape:sphere:80 $common --frames 2 --json >"$tmp/j" 2>/dev/null || no "orbit run"
grep -q '"within_pct"' "$tmp/j" || no "json summary"
exit $fail
