#!/usr/bin/env bash
# The project's own set-up, build and test driver (the README's Quick start).
#   bash tools/dev.sh demo    install what is missing, build, run the demo
#   bash tools/dev.sh test    install what is missing, fetch the test meshes,
#                             build and run the whole suite in every configuration
#   bash tools/dev.sh deps    only install the Debian packages
# Idempotent: packages already present are not touched, build folders are
# reused, so a second run costs little more than the tests themselves.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

# Debian 12 packages the build, the tests and the demo need.
packages=(
    meson ninja-build pkg-config gcc g++ clang
    libosd-dev libopenmesh-dev libdraco-dev draco libembree-dev
    libsdl2-dev libpng-dev libosmesa6-dev libmd-dev
    python3 gnuplot-nox time
)

say() { printf '%s\n' "== $*" >&2; }
die() { printf 'dev.sh: %s\n' "$*" >&2; exit 1; }

as_root() {
    if [ "$(id -u)" = 0 ]; then
        "$@"
    elif command -v sudo >/dev/null 2>&1; then
        sudo "$@"
    else
        die "need root (or sudo) to run: $*"
    fi
}

deps() {
    local missing=() p
    for p in "${packages[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    say "installing ${missing[*]}"
    as_root apt-get update -q >/dev/null
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
        "${missing[@]}" >/dev/null || die "apt-get install failed for: ${missing[*]}"
}

meshes() {
    if dir="$(bash tools/fetch-meshes.sh)"; then
        say "test meshes in $dir"
    else
        say "test meshes unavailable: the tests that need them will skip"
    fi
}

# configure NAME [meson options...]: a build folder under build/, configured once.
configure() {
    local name="$1"
    shift
    local dir="build/$name"
    mkdir -p build # a fresh clone has none, and the logs go beside the build folders
    if [ ! -f "$dir/build.ninja" ]; then
        say "configuring $dir ($*)"
        meson setup "$dir" "$@" >"build/$name.setup.log" 2>&1 ||
            { cat "build/$name.setup.log" >&2; die "meson setup failed for $dir"; }
    fi
    say "building $dir"
    ninja -C "$dir" >"build/$name.build.log" 2>&1 ||
        { tail -n 60 "build/$name.build.log" >&2; die "build failed in $dir"; }
}

passed=0
failed=0
# run_suite NAME: the default suites (unit, conformance) of one build folder.
run_suite() {
    local dir="build/$1" log="build/$1.test.log" rc=0
    say "testing $dir"
    meson test -C "$dir" --no-rebuild --print-errorlogs --num-processes 2 \
        --suite unit --suite conformance >"$log" 2>&1 || rc=$?
    grep -E "^ *[0-9]+/[0-9]+ " "$log" | sed "s|^|  [$1] |" >&2 || true
    local ok fail
    ok=$(sed -n 's/^Ok: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)
    fail=$(sed -n 's/^Fail: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)
    passed=$((passed + ${ok:-0}))
    failed=$((failed + ${fail:-0}))
    if [ "$rc" != 0 ]; then
        failed=$((failed + (${fail:-0} == 0 ? 1 : 0)))
        tail -n 80 "$log" >&2
    fi
}

demo() {
    deps
    configure release --buildtype=release -Doptimization=3
    meshes
    mkdir -p out/demo
    local in="shape:torus:2000" have_meshes=0
    if mesh="$(bash tools/fetch-meshes.sh 2>/dev/null)/bunny00.off" && [ -s "$mesh" ]; then
        in="$mesh"
        have_meshes=1
    fi
    local bin=build/release/tools
    say "demo: encoding $in (base mesh + 4 levels of Loop wavelet details)"
    "$bin/wss-encode" "$in" -o out/demo/demo.wss --levels 4
    say "demo: decoding level 4 (bit-exact; its md5 follows)"
    "$bin/wss-decode" out/demo/demo.wss -o out/demo/level4.ply --level 4 --md5
    # the player: the scene's meshes are encoded on first use (and cached), the
    # device profile is calibrated on first use (and cached), then every frame's
    # levels are chosen before drawing so that it fits half the top level's cost
    local scene=figure7
    [ "$have_meshes" = 1 ] || scene=out/demo/demo.wss
    say "demo: playing $scene headless, predictive controller, budget = half the top-level cost measured at start-up"
    "$bin/wss-play" "$scene" --headless --budget-fraction 0.5 --repeat 5 \
        --csv out/demo/predictive.csv --png-dir out/demo/frames
    local budget
    budget="$(awk -F, 'NR == 2 { print $6 }' out/demo/predictive.csv)"
    say "demo: the same budget ($budget ms) with the reactive baseline"
    "$bin/wss-play" "$scene" --headless --budget-ms "$budget" --repeat 5 --controller reactive \
        --csv out/demo/reactive.csv
    if command -v gnuplot >/dev/null; then
        bash tools/play-charts.sh -o out/demo out/demo/predictive.csv out/demo/reactive.csv >/dev/null
        say "demo: charts out/demo/predictive-time.png, reactive-time.png, controllers.png"
    fi
    say "demo: wrote out/demo/demo.wss, level4.ply, predictive.csv, reactive.csv, frames/"
}

test_all() {
    deps
    meshes
    mkdir -p build
    configure gcc-debug --buildtype=debug
    run_suite gcc-debug
    configure gcc-release --buildtype=release -Doptimization=3
    run_suite gcc-release
    CC=clang CXX=clang++ configure clang-debug --buildtype=debug
    run_suite clang-debug
    CC=clang CXX=clang++ configure clang-release --buildtype=release -Doptimization=3
    run_suite clang-release
    configure sanitize --buildtype=debug -Db_sanitize=address,undefined -Db_lundef=false
    # The sanitizers look for memory and undefined-behaviour errors: the tests
    # that decimate or remesh whole real meshes leave out the largest one there
    # (tools/testdata.h, wss_testdata_left_out); the four builds above run all.
    WSS_TEST_QUICK=1 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
        run_suite sanitize
    echo "tests: $passed passed, $failed failed"
    [ "$failed" = 0 ]
}

case "${1:-}" in
demo) demo ;;
test) test_all ;;
deps) deps ;;
*)
    echo "usage: bash tools/dev.sh demo|test|deps" >&2
    exit 2
    ;;
esac
