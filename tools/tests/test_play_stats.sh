#!/bin/sh
# play-stats.py --worst on a hand-made CSV: each class of a frame above 10%
# (spread, one-frame, carried, estimator, model) and the counts line.
# Usage: test_play_stats.sh PLAY_STATS_PY
set -u
stats="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail=0
no() { echo "FAIL: $*" >&2; fail=1; }
# frame,predicted,measured,exact,noise,triangles,S,P: frames 0-2 and 4-6
# the same work at 1 ms; 3 the same work at 1.5 ms (one-frame); 4 back at
# 1 ms but predicted 1.4 (carried); 8 predicted 1.2 with draws spread 30%
# (spread); 11 predicted 1.3 where the counts price 1.0 (estimator); 14
# another workload predicted 1.3 (model)
{
    echo "frame,predicted_ms,measured_ms,overhead_ms,total_ms,budget_ms,noise,exact_ms,triangles,S,P"
    for f in 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16; do
        p=1.0 m=1.0 x=1.0 n=0.01 t=1000
        case $f in
        3) m=1.5 ;;
        4) p=1.4 x=1.4 ;;
        8) p=1.2 x=1.2 n=0.30 ;;
        11) p=1.3 ;;
        14) p=1.3 x=1.3 t=3000 ;;
        esac
        echo "$f,$p,$m,0,$m,2,$n,$x,$t,$t,$t"
    done
} >"$tmp/run.csv"
python3 "$stats" --worst "$tmp/run.csv" >"$tmp/out" || no "--worst run"
for want in "frame 3 .*class one-frame" "frame 4 .*class carried" "frame 8 .*class spread" \
    "frame 11 .*class estimator" "frame 14 .*class model"; do
    grep -q "$want" "$tmp/out" || no "expected: $want"
done
[ "$(grep -c ' class ' "$tmp/out")" = 5 ] || no "five frames above 10%"
grep -q "frames above 10%: carried 1, estimator 1, model 1, one-frame 1, spread 1" "$tmp/out" ||
    no "the counts line"
python3 "$stats" --worst 20 "$tmp/run.csv" 2>/dev/null | grep -q "frame 3 .*class one-frame" ||
    no "--worst 20 keeps the 33% frame"
python3 "$stats" --worst 60 "$tmp/run.csv" 2>/dev/null | grep -q " class " && no "--worst 60 lists nothing"
python3 "$stats" --worst >/dev/null 2>&1; [ $? = 2 ] || no "no CSV must exit 2"
python3 "$stats" --help >/dev/null || no "--help"
exit $fail
