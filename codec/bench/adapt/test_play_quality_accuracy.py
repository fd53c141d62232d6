#!/usr/bin/env python3
"""play-quality-accuracy.py on made-up CSVs: within budget + 5% counted on the
total, the prediction error's mean and 95th percentile, the adapted frames
apart (any object not uniform), and the frames whose choice differs from
round 1's. Deterministic; no timing."""
import io
import os
import sys
import tempfile
from contextlib import redirect_stdout

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
from script_check import check, load  # noqa: E402
import script_check  # noqa: E402

acc = load("play-quality-accuracy.py", "acc")


HEAD = "frame,predicted_ms,measured_ms,total_ms,budget_ms,level,eps_t,criterion,sent,kept\n"


def write(path, rows):
    with open(path, "w") as f:
        f.write(HEAD)
        for i, (pred, meas, total, crit, eps) in enumerate(rows):
            f.write("%d,%.4f,%.4f,%.4f,4.000,2|1,%s,%s,100|50,0\n" % (i, pred, meas, total, eps, crit))


d = tempfile.mkdtemp()
# 20 frames: the first 10 uniform with error 10%, the last 10 adapted with
# error 0%; frames 0 and 10 over budget + 5% (4.3 > 4.2)
rows = []
for i in range(20):
    adapted = i >= 10
    meas = 2.0
    pred = meas if adapted else 2.2
    total = 4.3 if i in (0, 10) else 3.0
    rows.append((pred, meas, total, "curvature|uniform" if adapted else "uniform|uniform",
                 "0.5|1" if adapted else "1|1"))
write(os.path.join(d, "curvature-4-r1.csv"), rows)
# round 2: the same choices but other times, and frame 3 chose otherwise
rows2 = [(p, m * 1.1, t, c, e) for (p, m, t, c, e) in rows]
rows2[3] = (rows2[3][0], rows2[3][1], rows2[3][2], rows2[3][3], "0.75|1")
write(os.path.join(d, "curvature-4-r2.csv"), rows2)

r1 = acc.load(os.path.join(d, "curvature-4-r1.csv"))
a, ad = acc.summary([r1])
check(a[0] == 20 and abs(a[1] - 90.0) < 1e-9, "within: %s" % (a,))
check(abs(a[2] - 5.0) < 1e-6, "mean error 5%%: %s" % a[2])
check(abs(a[3] - 10.0) < 1e-6, "p95 error 10%%: %s" % a[3])
check(ad[0] == 10 and abs(ad[1] - 90.0) < 1e-9 and ad[2] == 0 and ad[3] == 0, "adapted: %s" % (ad,))
r2 = acc.load(os.path.join(d, "curvature-4-r2.csv"))
check(acc.differing([r1, r1], 0) == 0 and acc.differing([r1, r1], 1) == 0, "identical rounds")
check(acc.differing([r1, r2], 0) == 1, "one frame drew other meshes: %d" % acc.differing([r1, r2], 0))
check(acc.differing([r1, r2], 1) == 0, "the predictions alike: %d" % acc.differing([r1, r2], 1))
r3 = [((m, "%.4f" % (float(p) + 0.01)), e, w, a) for ((m, p), e, w, a) in r1]
check(acc.differing([r1, r3], 0) == 0 and acc.differing([r1, r3], 1) == 20, "other predictions")
check(abs(acc.quantile([1, 2, 3, 4, 5], 0.5) - 3) < 1e-12 and abs(acc.quantile([0, 10], 0.95) - 9.5) < 1e-12,
      "quantile")
sys.argv = ["play-quality-accuracy.py", d]
out = io.StringIO()
with redirect_stdout(out):
    acc.main()
check("| curvature | 4 | 2 |" in out.getvalue() and out.getvalue().rstrip().endswith("| 1 / 0 |"),
      "table row: %s" % out.getvalue())
sys.exit(1 if script_check.failures else 0)
