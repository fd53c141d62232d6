#!/usr/bin/env bash
# Makes sure the real test meshes (data/meshes of Debian's libcgal-demo:
# bunny00, elephant, cow, homer, fandisk, knot1, mushroom, bones, ...) are in
# the cache folder that tools/testdata.h looks in, and prints that folder.
# Idempotent: returns at once when they are there. Exit 1, with one line on
# stderr, when they cannot be fetched (tests that need them then skip).
set -euo pipefail

dest="${WSS_MESH_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/wss/meshes}"
need=(bunny00.off elephant.off cow.off homer.off fandisk.off knot1.off mushroom.off bones.off)

have_all() {
    local f
    for f in "${need[@]}"; do
        [ -s "$dest/$f" ] || return 1
    done
}

die() {
    echo "fetch-meshes: $*" >&2
    exit 1
}

if have_all; then
    echo "$dest"
    exit 0
fi

for tool in apt-get dpkg-deb tar; do
    command -v "$tool" >/dev/null 2>&1 || die "cannot fetch the meshes: '$tool' is missing (Debian's libcgal-demo package is their source)"
done

parent="$(dirname "$dest")"
mkdir -p "$parent" || die "cannot create $parent"
work="$(mktemp -d "$parent/.fetch-meshes.XXXXXX")" || die "cannot create a temporary folder in $parent"
trap 'rm -rf "$work"' EXIT

as_root() {
    if [ "$(id -u)" = 0 ]; then
        "$@"
    elif command -v sudo >/dev/null 2>&1; then
        sudo -n "$@"
    else
        return 1
    fi
}

# apt-get download writes into the current folder.
download() { (cd "$work" && apt-get download -q libcgal-demo >/dev/null 2>&1); }
if ! download; then
    # A stale package list is the usual reason; refresh it once and retry.
    as_root apt-get update -q >/dev/null 2>&1 || true
    download || die "cannot download libcgal-demo with apt-get (no network or no Debian archive?)"
fi

deb="$(ls "$work"/libcgal-demo_*.deb 2>/dev/null | head -n 1)"
[ -n "$deb" ] || die "apt-get download left no libcgal-demo .deb"
dpkg-deb -x "$deb" "$work/root" || die "cannot unpack $deb"
data="$work/root/usr/share/doc/libcgal-dev/data.tar.gz"
[ -f "$data" ] || die "libcgal-demo has no usr/share/doc/libcgal-dev/data.tar.gz"
mkdir -p "$work/data" "$work/meshes"
tar -xzf "$data" -C "$work/data" --wildcards 'data/meshes/*' 2>/dev/null ||
    tar -xzf "$data" -C "$work/data" --wildcards './data/meshes/*' ||
    die "data.tar.gz has no data/meshes"
# flat: the files of data/meshes (and of any subfolder) side by side
find "$work/data" -path '*data/meshes/*' -type f -exec mv -f {} "$work/meshes/" \;

tmpdest="$work/meshes"
for f in "${need[@]}"; do
    [ -s "$tmpdest/$f" ] || die "libcgal-demo's data/meshes lacks $f"
done

# Move into place in one step, so that an interrupted run leaves either the
# old folder or the complete new one. An existing partial folder is replaced.
if [ -e "$dest" ]; then
    old="$work/old"
    mv "$dest" "$old" || die "cannot replace $dest"
fi
mv "$tmpdest" "$dest" || die "cannot move the meshes into $dest"
echo "$dest"
