#!/usr/bin/env bash
# Runs wss-encode (defaults) and wss-decode over every mesh of the test-mesh
# folder, each under a time bound, and writes a Markdown table: every mesh
# either encodes and decodes, or fails with one clear line saying why.
#   bash tools/robustness.sh BUILD_DIR [OUT.md] [SECONDS]
set -uo pipefail
build="${1:?usage: robustness.sh BUILD_DIR [OUT.md] [SECONDS]}"
out="${2:-/dev/stdout}"
limit="${3:-120}"
dir="$(bash "$(dirname "$0")/fetch-meshes.sh")" || exit 1
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
enc="$build/tools/wss-encode" dec="$build/tools/wss-decode"
ok=0 refused=0 crashed=0 timedout=0
{
    echo "| mesh | result | seconds | stream bytes | what it said |"
    echo "|---|---|---|---|---|"
    for f in "$dir"/*.off "$dir"/*.ply "$dir"/*.stl; do
        [ -e "$f" ] || continue
        name="$(basename "$f")"
        start=$(date +%s%N)
        timeout "$limit" "$enc" "$f" -o "$work/x.wss" >/dev/null 2>"$work/err"
        rc=$?
        ms=$((($(date +%s%N) - start) / 1000000))
        secs="$((ms / 1000)).$(((ms % 1000) / 100))"
        said="$(grep -m 1 '^wss-encode:' "$work/err" | sed "s|$dir/||g; s|$work/||g; s/|/\\\\|/g")"
        bytes=""
        if [ $rc = 0 ]; then
            bytes=$(stat -c %s "$work/x.wss")
            if "$dec" "$work/x.wss" -o "$work/x.off" 2>"$work/derr"; then
                result="encoded, decoded"
                ok=$((ok + 1))
            else
                result="encoded, DECODE FAILED"
                said="$(tail -n 1 "$work/derr")"
                crashed=$((crashed + 1))
            fi
            said="${said%% (*}"
        elif [ $rc = 124 ]; then
            result="TIME OUT (${limit} s)"
            timedout=$((timedout + 1))
        elif [ $rc = 1 ]; then
            result="refused"
            refused=$((refused + 1))
        else
            result="CRASH (exit $rc)"
            crashed=$((crashed + 1))
        fi
        echo "| $name | $result | $secs | $bytes | $said |"
        rm -f "$work/x.wss" "$work/x.off"
    done
    echo
    echo "$ok encoded and decoded, $refused refused with a reason, $timedout timed out, $crashed crashed or failed to decode."
} >"$out"
[ $((timedout + crashed)) = 0 ]
