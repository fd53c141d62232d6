#!/usr/bin/env python3
"""Control accuracy and repeatability of play-quality.sh's runs, from their CSVs.

  play-quality-accuracy.py OUT_DIR

OUT_DIR holds the runs' CSVs, MODE-BUDGET-rROUND.csv (wss-play --csv). Per
mode and budget, pooled over the rounds: the frames, the share within budget
+ 5% (total_ms, overhead included, as wss-play's summary counts it), the
prediction error |predicted - measured| / measured (mean and 95th
percentile), the same for the adapted frames alone (a frame that drew at
least one object with a criterion other than uniform), and whether every
round chose alike: the frames whose meshes (levels, eps_t, criteria,
triangles sent) differ from round 1's, and those whose prediction does,
summed over the other rounds. With the host taken out of the choices (--model calibrated
--no-drift or --scale, --margin, --overhead-ms, --rebuild-ns) both must be 0.
Markdown on stdout.
"""
import csv
import glob
import os
import re
import sys

MESHES = ("level", "eps_t", "criterion", "sent")


def quantile(v, q):
    """Linear interpolation between order statistics (as wss-play's own)."""
    if not v:
        return 0.0
    s = sorted(v)
    pos = q * (len(s) - 1)
    i = int(pos)
    return s[i] + (pos - i) * (s[i + 1] - s[i]) if i + 1 < len(s) else s[-1]


def load(path):
    """The run's frames: ((meshes, prediction), error, within, adapted)."""
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            if r.get("criterion") is None:
                continue  # a row cut short (a run still writing)
            meas, pred = float(r["measured_ms"]), float(r["predicted_ms"])
            err = abs(pred - meas) / meas if meas > 0 else 0.0
            within = float(r["total_ms"]) <= 1.05 * float(r["budget_ms"])
            adapted = any(c not in ("uniform", "-") for c in r["criterion"].split("|"))
            rows.append(((tuple(r[k] for k in MESHES), r["predicted_ms"]), err, within, adapted))
    return rows


def summary(runs):
    """(frames, within %, mean %, p95 %) of every frame and of the adapted."""
    def stats(frames):
        if not frames:
            return None
        e = [x[1] for x in frames]
        return (len(frames), 100.0 * sum(x[2] for x in frames) / len(frames),
                100.0 * sum(e) / len(e), 100.0 * quantile(e, 0.95))
    frames = [x for run in runs for x in run]
    return stats(frames), stats([x for x in frames if x[3]])


def differing(runs, k):
    """Frames whose meshes (k = 0) or prediction (k = 1) differ from the
    first run's, summed over the other runs."""
    first = runs[0]
    n = 0
    for run in runs[1:]:
        n += sum(a[0][k] != b[0][k] for a, b in zip(first, run)) + abs(len(run) - len(first))
    return n


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: play-quality-accuracy.py OUT_DIR")
    runs = {}
    for p in glob.glob(os.path.join(sys.argv[1], "*-r*.csv")):
        m = re.match(r"(.+)-([0-9.]+)-r([0-9]+)\.csv$", os.path.basename(p))
        if m:
            runs.setdefault((m.group(1), float(m.group(2))), {})[int(m.group(3))] = load(p)
    if not runs:
        sys.exit("play-quality-accuracy.py: %s: no MODE-BUDGET-rROUND.csv" % sys.argv[1])
    order = {"uniform": 0, "curvature": 1, "silhouette": 2}
    print("| mode | budget (ms) | rounds | within | error mean / p95 | adapted: n, within, "
          "error mean / p95 | frames drawing other meshes / predicting otherwise than round 1 |")
    print("|---|---|---|---|---|---|---|")
    for key in sorted(runs, key=lambda k: (order.get(k[0], 9), k[0], k[1])):
        rr = [runs[key][r] for r in sorted(runs[key])]
        a, d = summary(rr)
        ad = "—" if d is None else "%d, %.1f%%, %.1f / %.1f%%" % (d[0], d[1], d[2], d[3])
        print("| %s | %g | %d | %.1f%% | %.1f / %.1f%% | %s | %d / %d |" %
              (key[0], key[1], len(rr), a[1], a[2], a[3], ad, differing(rr, 0), differing(rr, 1)))


if __name__ == "__main__":
    main()
