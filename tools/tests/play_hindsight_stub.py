#!/usr/bin/env python3
"""A stand-in for wss-play in test_play_hindsight.sh: writes the CSV columns
play-hindsight.py reads (objects, total_ms, triangles, sent) for a fixed
choice, with hand-set costs; the scene argument picks the table.

"two": object 0 at levels 0, 1, 2 costs 1, 2, 6 ms and sends 100, 400, 1600
triangles; object 1 costs 1, 3.6, 5 ms and sends 50, 200, 800. Of the 20
frames, frame 0 costs 1 ms more and frame 1 0.6 ms more, so that at a 10 ms
budget (within: total <= 10.5 ms) the choice (2, 1) (9.6 ms) keeps exactly
19 of 20 frames (95%) within.

"three": costs 1, 6, 8 / 1, 1, 3 / 1, 3, 5 ms, triangles 400, 500, 800 /
200, 600, 1400 / 400, 900, 1800, every frame alike: at a 10 ms budget the
ascent from level 0 climbs to (2, 1, 0), 1,800 triangles, and its exchanges
find (1, 2, 0), 2,300; the second leg's climb from there raises nothing and
its exchanges find (0, 2, 1), 2,700; the third leg climbs to (0, 2, 2),
3,600 (9 ms), the best of all 27 choices, and its exchanges find no more."""
import sys

TABLES = {
    "two": (([1.0, 2.0, 6.0], [1.0, 3.6, 5.0]), ([100, 400, 1600], [50, 200, 800]),
            {0: 1.0, 1: 0.6}),
    "three": (([1.0, 6.0, 8.0], [1.0, 1.0, 3.0], [1.0, 3.0, 5.0]),
              ([400, 500, 800], [200, 600, 1400], [400, 900, 1800]), {}),
}

a = sys.argv[1:]
if not a or a[0] not in TABLES:
    sys.exit(2)
cost, sent_t, extra = TABLES[a[0]]
n = len(cost)
levels, out, frames = [0] * n, None, 20
for k, x in enumerate(a):
    if x == "--level":
        levels = [int(v) for v in a[k + 1].split(",")]
        if len(levels) == 1:
            levels *= n
    elif x == "--csv":
        out = a[k + 1]
    elif x == "--frames":
        frames = int(a[k + 1])
if out is None or len(levels) != n:
    sys.exit(2)
with open(out, "w") as f:
    f.write("frame,objects,total_ms,triangles,sent\n")
    base = sum(cost[i][levels[i]] for i in range(n))
    sent = [sent_t[i][levels[i]] for i in range(n)]
    for k in range(frames):
        f.write("%d,%d,%.3f,%d,%s\n" % (k, n, base + extra.get(k, 0.0), sum(sent),
                                       "|".join(map(str, sent))))
