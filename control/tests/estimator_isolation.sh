#!/bin/sh
# The estimators never read the counters of the frame they predict: their
# object file (a library of its own) refers to no renderer function at all,
# so it can neither draw nor read counters; the public call takes no
# renderer handle (see wss_estimate in control/wss_control.h).
lib="$1"
nm_tool=$(command -v nm) || { echo "nm not found: skipped"; exit 77; }
undef=$("$nm_tool" -u "$lib") || exit 1
bad=$(printf '%s\n' "$undef" | grep -E 'wss_(render|rd_|rm_)' || true)
if [ -n "$bad" ]; then
    echo "the estimators call the renderer:"
    echo "$bad"
    exit 1
fi
echo "estimate.c references no renderer symbol"
