#!/usr/bin/env python3
"""A stand-in for wss-play in test_play_hindsight.sh: writes the CSV columns
play-hindsight.py reads (objects, total_ms, triangles, sent) for a fixed
choice of two objects, with hand-set costs. Object 0 at levels 0, 1, 2 costs
1, 2, 6 ms and sends 100, 400, 1600 triangles; object 1 costs 1, 3.6, 5 ms
and sends 50, 200, 800. Of the 20 frames, frame 0 costs 1 ms more and frame 1
0.6 ms more, so that at a 10 ms budget (within: total <= 10.5 ms) the choice
(2, 1) (9.6 ms) keeps exactly 19 of 20 frames (95%) within."""
import sys

COST = ([1.0, 2.0, 6.0], [1.0, 3.6, 5.0])
SENT = ([100, 400, 1600], [50, 200, 800])
EXTRA = {0: 1.0, 1: 0.6}

a = sys.argv[1:]
levels, out, frames = [0, 0], None, 20
for k, x in enumerate(a):
    if x == "--level":
        levels = [int(v) for v in a[k + 1].split(",")]
        if len(levels) == 1:
            levels *= 2
    elif x == "--csv":
        out = a[k + 1]
    elif x == "--frames":
        frames = int(a[k + 1])
if out is None or len(levels) != 2:
    sys.exit(2)
with open(out, "w") as f:
    f.write("frame,objects,total_ms,triangles,sent\n")
    base = sum(COST[i][levels[i]] for i in range(2))
    sent = [SENT[i][levels[i]] for i in range(2)]
    for k in range(frames):
        f.write("%d,2,%.3f,%d,%d|%d\n" % (k, base + EXTRA.get(k, 0.0), sum(sent), sent[0], sent[1]))
