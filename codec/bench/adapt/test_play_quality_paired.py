#!/usr/bin/env python3
"""play-quality-paired.py on made-up frames: a mode with half uniform's error
on every frame is +3.01 dB at every time, wins every frame and the sign test
rejects a tie; interpolation in time between a mode's budgets; frames equal
to the reference tie at the floor; a mode worse on one frame in ten still
wins the split but not every frame. Deterministic; no timing."""
import math
import os
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
from script_check import check, load  # noqa: E402
import script_check  # noqa: E402

paired = load("play-quality-paired.py", "paired")


check(abs(paired.sign_p(10, 0) - 2 / 1024) < 1e-12, "sign test 10-0")
check(paired.sign_p(5, 5) == 1.0 and paired.sign_p(0, 0) == 1.0, "sign test ties")
check(abs(paired.sign_p(1, 9) - 22 / 1024) < 1e-12, "sign test 1-9")

frames = range(0, 40, 2)
with tempfile.NamedTemporaryFile("w", suffix=".dat", delete=False) as f:
    for r in (1, 2):
        for b, t in ((3, 2.0), (4, 3.0)):
            for fr in frames:
                e = 1e-3 * (1 + fr % 5) / (b - 2)
                f.write("uniform %d %d %d %.3f %.6g\n" % (b, r, fr, t + 0.01 * r, e))
                f.write("curvature %d %d %d %.3f %.6g\n" % (b, r, fr, t + 0.01 * r, e / 2))
                # equal to the reference on the frames of uniform at budget 4 (fr % 5 == 0)
                f.write("silhouette %d %d %d %.3f %.6g\n" %
                        (b, r, fr, t + 0.01 * r, 0.0 if fr % 10 == 0 else (2 * e if fr % 20 == 2 else e / 4)))
    path = f.name
data = paired.load(path)
pts = paired.points(data, "uniform", [1, 2], 1e-6)
check(len(pts) == 2 and abs(pts[0][0] - 2.015) < 1e-9 and abs(pts[1][0] - 3.015) < 1e-9,
      "points: times %s" % [p[0] for p in pts])
mid = paired.at(pts, 2.515)
e0, e1 = 1e-3, 0.5e-3  # frame 0 at budgets 3 and 4
want = 0.5 * (10 * math.log10(1 / e0) + 10 * math.log10(1 / e1))
check(mid is not None and abs(mid[0] - want) < 1e-9, "interpolated frame 0: %s, want %s" % (mid and mid[0], want))
check(paired.at(pts, 1.0) is None and paired.at(pts, 4.0) is None, "outside the range")
cu = paired.at(paired.points(data, "curvature", [1, 2], 1e-6), 2.515)
d = [cu[k] - mid[k] for k in mid]
check(all(abs(x - 10 * math.log10(2)) < 1e-9 for x in d), "half the error: +3.01 dB on every frame")
si = paired.at(paired.points(data, "silhouette", [1, 2], 1e-6), 2.015)
check(abs(si[0] - 60.0) < 1e-9, "an identical frame at the floor: %s" % si[0])
import subprocess
out = subprocess.run([sys.executable, os.path.join(here, "play-quality-paired.py"), "--times", "2.5",
                      path, "uniform", "curvature"], capture_output=True, text=True).stdout
row = [l for l in out.splitlines() if l.startswith("| 2.50 | curvature")]
check(len(row) == 1 and "| +3.01 |" in row[0] and "| 20 / 0 / 0 |" in row[0] and "+3.01 / +3.01" in row[0],
      "the table's row: %r" % out)
os.unlink(path)
# --pool-equal: two runs of a mode with equal errors on every frame take
# their mean time; a run with other errors keeps its own
pe = paired.pool_equal({("uniform", 4.0, 1): (2.0, {0: 1e-3, 2: 2e-3}),
                        ("uniform", 5.0, 1): (3.0, {0: 1e-3, 2: 2e-3}),
                        ("uniform", 3.0, 1): (1.0, {0: 1e-3, 2: 3e-3}),
                        ("curvature", 4.0, 1): (9.0, {0: 1e-3, 2: 2e-3})})
check(pe[("uniform", 4.0, 1)][0] == 2.5 and pe[("uniform", 5.0, 1)][0] == 2.5, "pooled equal runs")
check(pe[("uniform", 3.0, 1)][0] == 1.0 and pe[("curvature", 4.0, 1)][0] == 9.0, "other runs, other modes kept")
if script_check.failures:
    sys.exit(1)
