#!/usr/bin/env python3
"""Summary of one wss-play CSV: the figures RESULTS.md quotes for a run.

  play-stats.py [--columns] CSV

Within = frames whose total (measured + estimation + control) is at most the
budget + 5%; the prediction error is |predicted - measured| / measured per
frame; noise is the median over frames of the draws' IQR / median. The
default output is one labelled line (with the abrupt change's frames 120-130
and the adapted frames apart); --columns prints the bare numbers "within%
mean_triangles overhead% err_mean% err_p95% err_max% noise%" for tables.
"""
import csv
import sys


def summary(path):
    rows = list(csv.DictReader(open(path)))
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


def main():
    args = sys.argv[1:]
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
