#!/bin/sh
# A short libFuzzer run of the stream decoder from a seed corpus of small
# streams written by test_stream_v1. Usage: fuzz_stream.sh FUZZER TEST_STREAM_V1 [SECONDS]
set -eu
fuzzer=$1
writer=$2
seconds=${3:-20}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir "$dir/corpus"
rc=0
"$writer" seeds "$dir/corpus" || rc=$?
[ "$rc" = 77 ] && { echo "no seed streams (no Draco): skipped"; exit 77; }
[ "$rc" = 0 ] || exit "$rc"
cd "$dir"
exec "$fuzzer" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=20 -print_final_stats=1 \
    "$dir/corpus"
