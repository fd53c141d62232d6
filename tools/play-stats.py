#!/usr/bin/env python3
"""Summary of one wss-play CSV: the figures RESULTS.md quotes for a run.

  play-stats.py [--columns] CSV
  play-stats.py --worst [PCT] CSV...

Within = frames whose total (measured + estimation + control) is at most the
budget + 5%; the prediction error is |predicted - measured| / measured per
frame; noise is the median over frames of the draws' IQR / median. The
default output is one labelled line (with the abrupt change's frames 120-130
and the adapted frames apart); --columns prints the bare numbers "within%
mean_triangles overhead% err_mean% err_p95% err_max% noise%" for tables.

--worst lists the frames whose |error| is above PCT (default 10) with a
class each, and a count per class over all the CSVs given:
  spread     the frame's own repeat spread (IQR / median of its draws) is at
             least half its error: the draws disagree, the host's jitter;
  one-frame  at least two of its neighbours (3 frames either side) drew the
             same work (set-up triangles, spans and pixels within 10%) and
             its measured time departs from their median by at least half
             its error: the same work took another time for that frame;
  carried    the frame before it missed the other way by at least half this
             error: the residual's persistence carried that frame's
             deviation into this prediction (after a one-frame deviation of
             the host, the frame back to normal is mispredicted);
  estimator  |predicted / exact - 1| is at least half the error: the
             estimated workload, not the constants;
  model      the rest: the constants (and the residual's persistence)
             mispriced a frame whose draws agree.
"""
import csv
import sys


def read_rows(path):
    try:
        with open(path) as f:
            return list(csv.DictReader(f))
    except OSError as e:
        sys.exit("play-stats.py: %s: %s" % (path, e.strerror))


def summary(path):
    rows = read_rows(path)
    if not rows:
        sys.exit("play-stats.py: %s: no frames" % path)
    n = len(rows)
    budget = float(rows[0]["budget_ms"])

    def within(r):
        return float(r["total_ms"]) <= 1.05 * budget

    def err(r):
        return abs(float(r["predicted_ms"]) - float(r["measured_ms"])) / float(r["measured_ms"])

    e = sorted(err(r) for r in rows)
    noise = sorted(float(r["noise"]) for r in rows)
    total = sum(float(r["total_ms"]) for r in rows)
    s = {
        "n": n,
        "budget": budget,
        "within": 100.0 * sum(map(within, rows)) / n,
        "tris": sum(float(r["triangles"]) for r in rows) / n,
        "overhead": 100.0 * sum(float(r["overhead_ms"]) for r in rows) / total,
        "err_mean": 100.0 * sum(e) / n,
        "err_p95": 100.0 * e[int(0.95 * (n - 1))],
        "err_max": 100.0 * e[-1],
        "noise": 100.0 * noise[n // 2],
    }
    change = [r for r in rows if 120 <= int(r["frame"]) <= 130]
    s["change"] = (sum(map(within, change)), len(change))
    adapted = [r for r in rows if "criterion" in r and
               any(c in ("curvature", "silhouette") for c in r["criterion"].split("|"))]
    if adapted:
        s["adapted"] = (len(adapted), 100.0 * sum(map(within, adapted)) / len(adapted),
                        100.0 * sum(map(err, adapted)) / len(adapted))
    return s


def worst(paths, pct):
    counts = {}
    for path in paths:
        rows = read_rows(path)
        n = len(rows)

        def med(v):
            v = sorted(v)
            return v[len(v) // 2]

        for k, r in enumerate(rows):
            p, m, x = float(r["predicted_ms"]), float(r["measured_ms"]), float(r["exact_ms"])
            e = abs(p - m) / m
            q = rows[k - 1] if k > 0 else r
            prev = (float(q["predicted_ms"]) - float(q["measured_ms"])) / float(q["measured_ms"])
            if e <= pct / 100.0:
                continue
            # the neighbours (3 frames either side) drawing the same work: set-up
            # triangles, spans and pixels within 10% (the counts, not a price:
            # the priced cost carries the persistence's factor)
            nb = [q for q in (rows[j] for j in range(max(0, k - 3), min(n, k + 4)) if j != k)
                  if all(abs(float(q[c]) - float(r[c])) <= 0.10 * max(float(r[c]), 1.0)
                         for c in ("triangles", "S", "P"))]
            same = len(nb) >= 2
            mn = med(float(q["measured_ms"]) for q in nb) if same else m
            dev = abs(m / mn - 1) if mn > 0 else 0.0
            est = abs(p / x - 1) if x > 0 else 0.0
            if float(r["noise"]) >= 0.5 * e:
                c = "spread"
            elif same and dev >= 0.5 * e:
                c = "one-frame"
            elif k > 0 and (p - m) * prev < 0 and abs(prev) >= 0.5 * e:
                c = "carried"
            elif est >= 0.5 * e:
                c = "estimator"
            else:
                c = "model"
            counts[c] = counts.get(c, 0) + 1
            print("%s frame %s error %+.1f%% class %s (spread %.1f%%, neighbours %.1f%%, "
                  "estimate %.1f%%; predicted %.3f measured %.3f exact %.3f ms)" %
                  (path, r["frame"], 100 * (p - m) / m, c, 100 * float(r["noise"]), 100 * dev,
                   100 * est, p, m, x))
    print("frames above %g%%: %s" % (pct, ", ".join("%s %d" % kv for kv in sorted(counts.items()))
                                     or "none"))


def main():
    args = sys.argv[1:]
    if args and args[0] in ("-h", "--help"):
        print(__doc__.strip())
        return
    if args and args[0] == "--worst":
        args = args[1:]
        pct = 10.0
        if len(args) > 1:
            try:
                pct = float(args[0])
                args = args[1:]
            except ValueError:
                pass
        if not args:
            print("usage: play-stats.py --worst [PCT] CSV...", file=sys.stderr)
            sys.exit(2)
        worst(args, pct)
        return
    columns = bool(args) and args[0] == "--columns"
    if columns:
        args = args[1:]
    if len(args) != 1:
        sys.exit("usage: play-stats.py [--columns] CSV")
    s = summary(args[0])
    if columns:
        print("%.1f %.0f %.2f %.1f %.1f %.1f %.1f" % (s["within"], s["tris"], s["overhead"],
              s["err_mean"], s["err_p95"], s["err_max"], s["noise"]))
        return
    line = ("budget %.2f within %.1f%% (120-130: %d/%d) tris %.0f overhead %.2f%% "
            "err mean %.1f p95 %.1f max %.1f noise %.1f%% frames %d" %
            (s["budget"], s["within"], s["change"][0], s["change"][1], s["tris"], s["overhead"],
             s["err_mean"], s["err_p95"], s["err_max"], s["noise"], s["n"]))
    if "adapted" in s:
        line += " | adapted frames %d: within %.1f%% err mean %.1f" % s["adapted"]
    print(line)


main()
