#!/bin/sh
# wss-render with a stream as input: it draws the semi-regular mesh the
# decoder makes, so its counters equal those of the same level decoded to a
# mesh file first; a level the stream does not hold, or a level asked of a
# mesh, is one line on stderr naming the file (exit 1).
# Usage: test_render_stream.sh WSS-ENCODE WSS-DECODE WSS-RENDER
set -u
ENC=$1 DEC=$2 REN=$3
T=$(mktemp -d "${TMPDIR:-/tmp}/wss-render-stream.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT INT TERM
fails=0
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }
counters() { tr ',{}' '\n\n\n' <"$1" | grep -E '"(V|F|Vc|Fc|culled|clipped|S|P)":' | tr -d ' '; }

"$ENC" shape:torus:600 -o "$T/t.wss" --levels 2 >/dev/null 2>"$T/err" ||
    { echo "encoder failed: $(cat "$T/err")" >&2; exit 1; }
for L in 0 1 2; do
    "$DEC" "$T/t.wss" --level $L -o "$T/t$L.off" 2>"$T/err" || fail "decode level $L: $(cat "$T/err")"
    "$REN" "$T/t.wss" --level $L --json >"$T/s$L.json" 2>"$T/err" || fail "render stream level $L: $(cat "$T/err")"
    "$REN" "$T/t$L.off" --json >"$T/m$L.json" 2>"$T/err" || fail "render mesh level $L: $(cat "$T/err")"
    [ -n "$(counters "$T/s$L.json")" ] || fail "level $L: no counters in the JSON"
    [ "$(counters "$T/s$L.json")" = "$(counters "$T/m$L.json")" ] ||
        fail "level $L: stream and decoded mesh counters differ: $(counters "$T/s$L.json" | tr '\n' ' ') / $(counters "$T/m$L.json" | tr '\n' ' ')"
done
# without --level: the finest level
"$REN" "$T/t.wss" --json >"$T/s.json" 2>/dev/null || fail "render stream without --level"
[ "$(counters "$T/s.json")" = "$(counters "$T/s2.json")" ] || fail "default level is not the finest"
# the level 1 triangles are 4x the base's
f0=$(counters "$T/s0.json" | sed -n 's/"F"://p'); f1=$(counters "$T/s1.json" | sed -n 's/"F"://p')
[ "$f1" -eq $((4 * f0)) ] 2>/dev/null || fail "level 1 has $f1 triangles, base $f0"

"$REN" "$T/t.wss" --level 5 --json >/dev/null 2>"$T/err"
[ $? -eq 1 ] || fail "a level beyond the stream's is not exit 1"
[ "$(wc -l <"$T/err")" -eq 1 ] && grep -q "t.wss" "$T/err" || fail "stderr: $(cat "$T/err")"
"$REN" "$T/t0.off" --level 1 --json >/dev/null 2>"$T/err"
[ $? -eq 1 ] || fail "--level on a mesh is not exit 1"
grep -q "t0.off" "$T/err" || fail "stderr does not name the mesh: $(cat "$T/err")"
printf 'not a stream' >"$T/bad.wss"
"$REN" "$T/bad.wss" --json >/dev/null 2>"$T/err"
[ $? -eq 1 ] && [ "$(wc -l <"$T/err")" -eq 1 ] || fail "a damaged stream: $(cat "$T/err")"
[ $fails -eq 0 ] || exit 1
echo "ok"
