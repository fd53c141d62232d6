#!/bin/sh
# Command-line contract of wss-encode, wss-decode, wss-info and wss-subdivide:
# exit 2 on bad usage, 1 on a missing or bad input file (one line on stderr
# naming it), 0 on success; decoding agrees with the library's own
# reconstruction; --bytes truncation is not an error. Exits 77 (skipped) at
# the end when everything else passed but the encoder is not available.
# Usage: test_tools.sh WSS-ENCODE WSS-DECODE WSS-INFO WSS-SUBDIVIDE STREAM-HELPER
set -u
ENC=$1 DEC=$2 INFO=$3 SUB=$4 HELPER=$5
T=$(mktemp -d "${TMPDIR:-/tmp}/wss-tools.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT INT TERM
fails=0

fail() {
    echo "FAIL: $*" >&2
    fails=$((fails + 1))
}

# expect CODE CMD...: runs CMD, checks its exit status, keeps stdout/stderr.
expect() {
    want=$1
    shift
    "$@" >"$T/out" 2>"$T/err"
    got=$?
    [ "$got" -eq "$want" ] || fail "$* exited $got, expected $want: $(head -c 300 "$T/err")"
}

# one_line_naming WORD: stderr is a single line that mentions WORD.
one_line_naming() {
    [ "$(wc -l <"$T/err")" -eq 1 ] || fail "stderr is not one line: $(cat "$T/err")"
    grep -q -- "$1" "$T/err" || fail "stderr does not name $1: $(cat "$T/err")"
}

missing="$T/no-such-file.off"
missing_wss="$T/no-such-stream.wss"

for tool in "$ENC" "$DEC" "$INFO" "$SUB"; do
    expect 2 "$tool"
    expect 2 "$tool" --no-such-option x
    expect 0 "$tool" --help
    grep -q "Usage" "$T/out" || fail "$tool --help prints no usage"
done
expect 2 "$ENC" shape:sphere
expect 2 "$ENC" shape:sphere -o "$T/x.wss" --levels 99
expect 2 "$DEC" "$missing_wss"
expect 2 "$DEC" "$missing_wss" -o "$T/x.off" --bytes -3
expect 2 "$SUB" shape:sphere

expect 1 "$ENC" "$missing" -o "$T/x.wss"
one_line_naming "$missing"
expect 1 "$DEC" "$missing_wss" -o "$T/x.off"
one_line_naming "$missing_wss"
expect 1 "$INFO" "$missing_wss"
one_line_naming "$missing_wss"
expect 1 "$SUB" "$missing" -o "$T/x.off"
one_line_naming "$missing"

# Something that is not a stream.
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' >"$T/tri.off"
expect 1 "$DEC" "$T/tri.off" -o "$T/x.off"
one_line_naming "$T/tri.off"
expect 1 "$INFO" "$T/tri.off"
grep -q "tri.off" "$T/err" || fail "wss-info does not name the bad stream"

expect 0 "$SUB" shape:sphere -o "$T/sub.off" --levels 2
[ -s "$T/sub.off" ] || fail "wss-subdivide wrote nothing"

# Decoding a stream made by the library directly (independent of the encoder).
"$HELPER" make sphere 80 3 "$T/lib.wss" 2>"$T/err"
case $? in
0) ;;
77)
    [ $fails -eq 0 ] || exit 1
    echo "no base coder in this build (Draco): the stream checks are skipped"
    exit 77
    ;;
*) fail "stream_helper make: $(cat "$T/err")" ;;
esac
expect 0 "$INFO" "$T/lib.wss"
grep -q "complete" "$T/out" || fail "wss-info does not call the stream complete"
expect 0 "$INFO" "$T/lib.wss" --json
if command -v python3 >/dev/null 2>&1; then
    python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["levels"]==3 and d["status"]=="complete", d' \
        <"$T/out" || fail "wss-info --json is not the expected JSON"
fi
for level in 0 1 3; do
    expect 0 "$DEC" "$T/lib.wss" --level $level --md5 -o "$T/d$level.ply"
    tool_md5=$(cat "$T/out")
    lib_md5=$("$HELPER" md5 "$T/lib.wss" $level 1)
    [ "$tool_md5" = "$lib_md5" ] || fail "level $level: wss-decode md5 $tool_md5, library $lib_md5"
    [ -s "$T/d$level.ply" ] || fail "level $level: no mesh written"
done
expect 0 "$DEC" "$T/lib.wss" --no-details --md5
[ "$(cat "$T/out")" = "$("$HELPER" md5 "$T/lib.wss" 3 0)" ] || fail "--no-details md5 differs"
[ "$(cat "$T/out")" != "$("$HELPER" md5 "$T/lib.wss" 3 1)" ] || fail "details change nothing"
expect 1 "$DEC" "$T/lib.wss" --level 5 --md5

size=$(wc -c <"$T/lib.wss")
expect 0 "$DEC" "$T/lib.wss" --bytes $((size - 10)) --md5
grep -q "truncated" "$T/err" || fail "--bytes: no truncation notice"
[ "$(cat "$T/out")" = "$("$HELPER" md5 "$T/lib.wss" 2 1)" ] || fail "--bytes: not the level-2 decode"
expect 1 "$DEC" "$T/lib.wss" --bytes 20 --md5
one_line_naming "lib.wss"

# A damaged stream: a flipped byte in the middle.
cp "$T/lib.wss" "$T/bad.wss"
mid=$((size / 2))
byte=$(od -An -tu1 -j $mid -N1 "$T/lib.wss" | tr -d ' ')
printf "\\$(printf %03o $((255 - byte)))" | dd of="$T/bad.wss" bs=1 seek=$mid conv=notrunc 2>/dev/null
cmp -s "$T/lib.wss" "$T/bad.wss" && fail "could not damage the stream"
expect 1 "$DEC" "$T/bad.wss" --md5
one_line_naming "bad.wss"
expect 1 "$INFO" "$T/bad.wss"

# The encoder round trip.
"$ENC" shape:sphere -o "$T/enc.wss" --levels 2 >"$T/out" 2>"$T/err"
rc=$?
skip=0
if [ $rc -ne 0 ] && grep -q "not supported" "$T/err"; then
    echo "wss-encode: not supported in this build yet; the encode round trip is skipped"
    skip=1
elif [ $rc -ne 0 ]; then
    fail "wss-encode shape:sphere exited $rc: $(cat "$T/err")"
else
    expect 0 "$INFO" "$T/enc.wss"
    expect 0 "$DEC" "$T/enc.wss" --level 2 --md5 -o "$T/enc.off"
    [ "$(cat "$T/out")" = "$("$HELPER" md5 "$T/enc.wss" 2 1)" ] || fail "encoded stream: md5 differs"
    esize=$(wc -c <"$T/enc.wss")
    expect 0 "$DEC" "$T/enc.wss" --bytes $((esize - 1)) -o "$T/enc1.off"
    grep -q "truncated" "$T/err" || fail "encoded stream --bytes: no truncation notice"
    expect 0 "$ENC" shape:sphere -o "$T/enc2.wss" --levels 2 --json
    if command -v python3 >/dev/null 2>&1; then
        python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["levels"]==2, d' \
            <"$T/out" || fail "wss-encode --json is not the expected JSON"
        enc_md5=$(python3 -c 'import json,sys; print(json.load(sys.stdin)["md5"])' <"$T/out")
        # The embedded stream (the default): the full decode is the encoder's own
        # reconstruction; a prefix decodes with a notice; --json has the fields
        # the benchmarks read.
        expect 0 "$DEC" "$T/enc2.wss" --md5
        [ "$(cat "$T/out")" = "$enc_md5" ] || fail "v1 stream: md5 is not the encoder's"
        expect 0 "$DEC" "$T/enc2.wss" --bytes $((esize / 2)) --json -o "$T/half.off"
        grep -q "truncated" "$T/err" || fail "v1 --bytes: no truncation notice"
        python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["truncated"] is True and d["level"]>=1 and d["bytes_used"]<='"$((esize / 2))"' and d["decode_ms"]>=0, d' \
            <"$T/out" || fail "wss-decode --json on a prefix is not the expected JSON"
        expect 0 "$INFO" "$T/enc2.wss" --json --packets
        python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["version"]==1 and d["packets"]==len(d["packet_table"]) and d["status"]=="complete", d' \
            <"$T/out" || fail "wss-info --json on v1 is not the expected JSON"
        expect 0 "$DEC" "$T/enc2.wss" --regions 0 --layer 3 --json
        expect 2 "$DEC" "$T/enc2.wss" --regions x --md5
        # A region decode writes the faces it reproduces exactly: each of its
        # triangles, by its corners' positions, is one of the full decode's;
        # --all-faces writes every face.
        expect 0 "$ENC" shape:sphere:800 -o "$T/reg.wss" --levels 3 --regions 8
        expect 0 "$DEC" "$T/reg.wss" -o "$T/reg_all.off"
        expect 0 "$DEC" "$T/reg.wss" --regions 0,1 -o "$T/reg_01.off"
        expect 0 "$DEC" "$T/reg.wss" --regions 0,1 --all-faces -o "$T/reg_01a.off"
        python3 - "$T/reg_all.off" "$T/reg_01.off" "$T/reg_01a.off" <<'PY' || fail "region decode: the faces written are not the full decode's"
import sys
def tris(path):
    w = open(path).read().split()
    nv, nf = int(w[1]), int(w[2])
    p = [tuple(w[4 + 3 * i:7 + 3 * i]) for i in range(nv)]
    f = w[4 + 3 * nv:]
    return nv, [tuple(sorted(p[int(x)] for x in f[4 * i + 1:4 * i + 4])) for i in range(nf)]
nv_all, full = tris(sys.argv[1])
nv, part = tris(sys.argv[2])
nv_a, every = tris(sys.argv[3])
fs = set(full)
assert 0 < len(part) < len(full), (len(part), len(full))
assert all(t in fs for t in part), "a written triangle is not in the full decode"
assert len(every) == len(full) and nv_a == nv_all, (len(every), nv_a)
assert len(set(v for t in part for v in t)) == nv, "unused or repeated vertices"
PY
        expect 2 "$ENC" shape:sphere -o "$T/enc3.wss" --order sideways
    fi
fi

if [ $fails -ne 0 ]; then
    echo "$fails tool checks failed" >&2
    exit 1
fi
[ $skip -eq 1 ] && exit 77
echo "all tool checks passed"
exit 0
