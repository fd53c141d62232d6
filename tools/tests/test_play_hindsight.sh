#!/bin/sh
# play-hindsight.py against a stand-in player with hand-set costs
# (play_hindsight_stub.py): at a 10 ms budget the best feasible choice is
# (2, 1), 1,800 triangles, feasible only because 95% of its frames (19 of
# 20) are within; the exhaustive search (the default for 9 choices) and the
# ascent both find it, the ascent in 6 runs; on three objects the ascent
# needs three legs (an exchange, then climbing again) to reach the best;
# usage and failures exit 2 and 1.
# Usage: test_play_hindsight.sh PLAY_HINDSIGHT_PY STUB_PY
set -u
tool="$1"
stub="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail=0
no() { echo "FAIL: $*" >&2; fail=1; }
python3 "$tool" --help >/dev/null || no "--help exits 0"
python3 "$tool" "python3 $stub" two 10 2 "$tmp/all" >"$tmp/all.txt" || no "exhaustive run"
[ "$(grep -c ' within ' "$tmp/all.txt")" = 10 ] || no "9 runs and the best line"
grep -q "^2,1 within 95.0% triangles 1800$" "$tmp/all.txt" || no "(2,1) at 95.0%"
grep -q "^2,2 within 0.0% triangles 2400$" "$tmp/all.txt" || no "(2,2) at 0%"
grep -q "^best 2,1 triangles 1800 within 95.0%$" "$tmp/all.txt" || no "exhaustive best (2,1)"
python3 "$tool" --ascent --json "python3 $stub" two 10 2 "$tmp/asc" >"$tmp/asc.json" ||
    no "ascent run"
python3 - "$tmp/asc.json" <<'PY' || no "ascent: best (2,1) in 6 runs, (2,2) tried"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["search"] == "ascent" and j["best"] == [2, 1] and j["triangles"] == 1800, j
assert [r["levels"] for r in j["runs"]] == [[0, 0], [1, 0], [2, 0], [2, 1], [2, 2], [1, 2]], j
PY
# three objects: one leg stops at (1,2,0), three legs reach the best, (0,2,2)
python3 "$tool" --ascent --legs 1 "python3 $stub" three 10 2 "$tmp/l1" | tail -n 1 |
    grep -q "^best 1,2,0 triangles 2300 " || no "one leg: (1,2,0)"
python3 "$tool" --ascent "python3 $stub" three 10 2 "$tmp/l3" >"$tmp/l3.txt" || no "legs run"
grep -q "^best 0,2,2 triangles 3600 " "$tmp/l3.txt" || no "legs: (0,2,2)"
grep -q "^0,2,1 within 100.0% triangles 2700$" "$tmp/l3.txt" || no "the second leg's exchange"
python3 "$tool" --legs 0 "python3 $stub" three 10 2 "$tmp/u" 2>/dev/null; [ $? = 2 ] ||
    no "--legs 0 exits 2"
python3 "$tool" --start 2,2 "python3 $stub" two 10 2 "$tmp/s" | grep -q "^best none" ||
    no "an infeasible start gives best none"
python3 "$tool" "python3 $stub" two x 2 "$tmp/u" 2>/dev/null; [ $? = 2 ] || no "bad budget exits 2"
python3 "$tool" --start 1 "python3 $stub" two 10 2 "$tmp/u" 2>/dev/null; [ $? = 2 ] ||
    no "--start of the wrong length exits 2"
python3 "$tool" "$tmp/no-such-player" scene 10 2 "$tmp/u" 2>/dev/null; [ $? = 1 ] ||
    no "a player that cannot run exits 1"
exit $fail
