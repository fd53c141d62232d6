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
# the host taken out of the choices: with the calibrated model, no drift
# check, a frozen margin, a fixed expected overhead and a fixed rebuild
# price, two runs of one budget choose alike frame for frame (prediction,
# levels, eps_t, criteria, triangles sent, kept); only the times may differ.
# The budget is one where the choices change along the path.
for mode in curvature silhouette; do
    for k in 1 2; do
        "$play" "$src/play_tiny.scene" $common --frames 30 --budget-ms 0.17 --adapt $mode \
            --model calibrated --margin 1.1 --overhead-ms 0.002 --rebuild-ns 10 \
            --csv "$tmp/fz$k.csv" >/dev/null 2>&1 || no "frozen $mode run $k"
        awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
                 { print $c["frame"], $c["predicted_ms"], $c["level"], $c["eps_t"], $c["criterion"],
                         $c["sent"], $c["kept"] }' "$tmp/fz$k.csv" >"$tmp/fz$k.choices"
    done
    [ "$(wc -l <"$tmp/fz1.choices")" = 30 ] || no "frozen $mode: 30 frames expected"
    cmp -s "$tmp/fz1.choices" "$tmp/fz2.choices" || no "frozen $mode: two runs chose differently"
    [ "$(cut -d' ' -f3,4 "$tmp/fz1.choices" | sort -u | wc -l)" -ge 3 ] ||
        no "frozen $mode: the budget must make the choices change along the path"
done
"$play" "$src/play_tiny.scene" $common --margin 0.9 >/dev/null 2>&1; [ $? = 2 ] || no "--margin < 1 must exit 2"
"$play" "$src/play_tiny.scene" $common --rebuild-ns 0 >/dev/null 2>&1; [ $? = 2 ] || no "--rebuild-ns 0 must exit 2"
"$play" "$src/play_tiny.scene" $common --overhead-ms x >/dev/null 2>&1; [ $? = 2 ] || no "--overhead-ms x must exit 2"
# --scale holds the predictions' scale: at a fixed level the prediction at
# scale 2 is twice the prediction at scale 1, frame for frame
for k in 1 2; do
    "$play" "$src/play_tiny.scene" $common --frames 4 --controller fixed --level 1 --model calibrated \
        --scale $k --csv "$tmp/sc$k.csv" >/dev/null 2>&1 || no "--scale $k run"
done
paste -d, "$tmp/sc1.csv" "$tmp/sc2.csv" | awk -F, -v n="$(head -n 1 "$tmp/sc1.csv" | tr ',' '\n' | wc -l)" \
    'NR > 1 { d = $(n + 2) - 2 * $2; if (d < -0.0002 || d > 0.0002) bad = 1 } END { exit bad }' ||
    no "--scale 2 must predict twice --scale 1"
"$play" "$src/play_tiny.scene" $common --scale 0 >/dev/null 2>&1; [ $? = 2 ] || no "--scale 0 must exit 2"
# a single shape plays on an orbit; --json gives one object
"$play" shape:sphere:80 $common --frames 2 --json >"$tmp/j" 2>/dev/null || no "orbit run"
grep -q '"within_pct"' "$tmp/j" || no "json summary"
exit $fail
