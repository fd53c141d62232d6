#!/usr/bin/env bash
# Runs wss-encode (defaults) and wss-decode over every mesh of the test-mesh
# folder, each under a time bound, and writes a Markdown table: every mesh
# either encodes and decodes, or fails with one clear line saying why.
#   bash tools/robustness.sh BUILD_DIR [OUT.md] [CPU_SECONDS]
# The bound is on the encoder's CPU time (ulimit -t), so that a core shared
# with other work does not turn a slow encode into a false "hang"; a wall
# bound of ten times as much still catches an encoder that blocks without
# computing.
set -uo pipefail
build="${1:?usage: robustness.sh BUILD_DIR [OUT.md] [CPU_SECONDS]}"
out="${2:-/dev/stdout}"
limit="${3:-60}"
wall=$((limit * 10))
dir="$(bash "$(dirname "$0")/fetch-meshes.sh")" || exit 1
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
enc="$build/tools/wss-encode" dec="$build/tools/wss-decode"
command -v /usr/bin/time >/dev/null || { echo "robustness.sh: /usr/bin/time missing (Debian package time; tools/dev.sh deps)" >&2; exit 1; }
ok=0 refused=0 crashed=0 timedout=0
{
    echo "| mesh | result | CPU s | wall s | stream bytes | what it said |"
    echo "|---|---|---|---|---|---|"
    for f in "$dir"/*.off "$dir"/*.ply "$dir"/*.stl; do
        [ -e "$f" ] || continue
        name="$(basename "$f")"
        # GNU time reports the encoder's own CPU time even when a bound kills it.
        /usr/bin/time -f '%U %S %e' -o "$work/time" timeout "$wall" \
            bash -c 'ulimit -t "$0"; exec "$@"' "$limit" "$enc" "$f" -o "$work/x.wss" \
            >/dev/null 2>"$work/err"
        rc=$?
        read -r usr sys real < <(tail -n 1 "$work/time")
        cpu=$(awk -v u="$usr" -v s="$sys" 'BEGIN { printf "%.1f", u + s }')
        secs=$(awk -v r="$real" 'BEGIN { printf "%.1f", r }')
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
        elif [ $rc = 124 ] || [ $rc = 152 ] || [ $rc = 137 ]; then
            # 124: the wall bound; 152 (SIGXCPU) / 137 (SIGKILL): the CPU bound
            result="TIME OUT (${limit} s CPU)"
            timedout=$((timedout + 1))
        elif [ $rc = 1 ]; then
            result="refused"
            refused=$((refused + 1))
        else
            result="CRASH (exit $rc)"
            crashed=$((crashed + 1))
        fi
        echo "| $name | $result | $cpu | $secs | $bytes | $said |"
        rm -f "$work/x.wss" "$work/x.off"
    done
    echo
    echo "$ok encoded and decoded, $refused refused with a reason, $timedout timed out, $crashed crashed or failed to decode."
} >"$out"
[ $((timedout + crashed)) = 0 ]
