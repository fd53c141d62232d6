#!/bin/sh
# wss-render --profile mobile on a small mesh with every shading mode: exit
# 0, a PNG written, JSON naming the profile with pixels drawn and the same V
# and F as the desktop profile; an unknown profile is a usage error (2).
set -u
tool="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat > "$dir/octa.off" <<'MESH'
OFF
6 8 0
1 0 0
-1 0 0
0 1 0
0 -1 0
0 0 1
0 0 -1
3 0 2 4
3 2 1 4
3 1 3 4
3 3 0 4
3 2 0 5
3 1 2 5
3 3 1 5
3 0 3 5
MESH
fail=0
field() { sed -n "s/.*\"$1\": \([0-9.]*\).*/\1/p" "$2"; }
for sh in flat smooth texture; do
    for p in desktop mobile; do
        if ! "$tool" "$dir/octa.off" -o "$dir/$p-$sh.png" --profile $p --shading $sh --json \
            > "$dir/$p-$sh.json"; then
            echo "$p $sh: wss-render failed"; fail=1; continue
        fi
        if [ "$(head -c 4 "$dir/$p-$sh.png" | od -An -c | tr -d ' ')" != "211PNG" ]; then
            echo "$p $sh: no PNG written"; fail=1
        fi
    done
    j="$dir/mobile-$sh.json"
    grep -q '"profile": "mobile"' "$j" || { echo "$sh: profile not reported"; fail=1; }
    P=$(field P "$j")
    [ -n "$P" ] && [ "$P" -gt 1000 ] || { echo "$sh: P = '$P'"; fail=1; }
    for f in V F; do
        [ "$(field $f "$j")" = "$(field $f "$dir/desktop-$sh.json")" ] ||
            { echo "$sh: $f differs between the profiles"; fail=1; }
    done
    echo "$sh: mobile P $P, desktop P $(field P "$dir/desktop-$sh.json")"
done
"$tool" "$dir/octa.off" -o "$dir/x.png" --profile handheld > /dev/null 2>&1
[ $? -eq 2 ] || { echo "an unknown profile is not a usage error"; fail=1; }
exit $fail
