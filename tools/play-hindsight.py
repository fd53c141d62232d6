#!/usr/bin/env python3
"""The best fixed choice in hindsight for a scene, searched by measured runs.

  play-hindsight.py [--start L,L,...] PLAY SCENE BUDGET_MS TOP OUTDIR [wss-play options...]

The controller's quality target compares its mean rendered triangles with "the
best single level per object that keeps >= 95% of frames within the same
budget". With two objects every pair can be run; with fifteen (house: 4^15
choices) the search is a coordinate ascent over measured runs: from every
object at level 0, raise one object by one level at a time, trying first the
object whose raise adds the most triangles (the most sent now), keep the
first raise whose run has >= 95% of its frames within budget + 5%, and drop an
object from the search once its raise fails (raising others only adds time,
so it cannot become feasible again). Then nine exchanges "one object down,
another up" of the final choice are tried. The result is a feasible choice
found by measurement, a lower bound on the true best: the controller's ratio
against it is an upper bound. Every run's CSV is kept in OUTDIR; one line per
run on stdout, the best choice last. --start begins the ascent from another
choice than every object at level 0: the base mesh is not always the cheapest
level (on house, every object at level 0 took longer than every object at
level 1 in the frames made mostly of pixels), so the ascent may have to
start above it.
"""
import csv
import os
import subprocess
import sys


def run(play, scene, budget, levels, outdir, extra, log):
    name = "fixed-" + "-".join(map(str, levels))
    path = os.path.join(outdir, name + ".csv")
    if not os.path.exists(path):
        cmd = [play, scene, "--headless", "--controller", "fixed", "--budget-ms", str(budget),
               "--level", ",".join(map(str, levels)), "--csv", path] + extra
        r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            sys.exit("play-hindsight.py: %s failed: %s" % (" ".join(cmd), r.stderr.strip()))
    rows = list(csv.DictReader(open(path)))
    within = 100.0 * sum(float(x["total_ms"]) <= 1.05 * budget for x in rows) / len(rows)
    tris = sum(float(x["triangles"]) for x in rows) / len(rows)
    sent = [0.0] * len(levels)
    for x in rows:
        for i, s in enumerate(x["sent"].split("|")[:len(levels)]):
            sent[i] += float(s) if s not in ("-", "") else 0.0
    sent = [s / len(rows) for s in sent]
    print("%s within %.1f%% triangles %.0f" % (",".join(map(str, levels)), within, tris), file=log,
          flush=True)
    return within, tris, sent


def main():
    start = None
    if len(sys.argv) > 2 and sys.argv[1] == "--start":
        start = [int(x) for x in sys.argv[2].split(",")]
        del sys.argv[1:3]
    if len(sys.argv) < 6:
        sys.exit("usage: play-hindsight.py [--start L,L,...] PLAY SCENE BUDGET_MS TOP OUTDIR [wss-play options...]")
    play, scene, budget, top, outdir = sys.argv[1:6]
    budget = float(budget)
    top = int(top)
    extra = sys.argv[6:]
    os.makedirs(outdir, exist_ok=True)
    log = sys.stdout
    # the object count from a one-frame run
    probe = os.path.join(outdir, "probe.csv")
    subprocess.run([play, scene, "--headless", "--frames", "1", "--controller", "fixed",
                    "--budget-ms", str(budget), "--csv", probe] + extra,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    n = int(next(csv.DictReader(open(probe)))["objects"])
    levels = start if start else [0] * n
    if len(levels) != n or min(levels) < 0 or max(levels) > top:
        sys.exit("play-hindsight.py: --start needs %d levels from 0 to %d" % (n, top))
    within, tris, sent = run(play, scene, budget, levels, outdir, extra, log)
    if within < 95.0:
        print("best none: the start %s keeps only %.1f%% within" %
              (",".join(map(str, levels)), within))
        return
    best = (tris, list(levels))
    active = set(range(n))
    while active:
        order = sorted((i for i in active if levels[i] < top), key=lambda i: (-sent[i], i))
        if not order:
            break
        for i in order:
            trial = list(levels)
            trial[i] += 1
            w, t, s = run(play, scene, budget, trial, outdir, extra, log)
            if w >= 95.0:
                levels, sent = trial, s
                if t > best[0]:
                    best = (t, list(trial))
                break
            active.discard(i)
        else:
            break
    # exchanges around the final choice: one of the three objects giving up the
    # fewest triangles goes down, one of the three gaining the most goes up
    base = list(levels)
    down = sorted((i for i in range(n) if base[i] > 0), key=lambda i: (sent[i], i))[:3]
    up = sorted((j for j in range(n) if base[j] < top), key=lambda j: (-sent[j], j))[:3]
    for i in down:
        for j in up:
            if i == j:
                continue
            trial = list(base)
            trial[i] -= 1
            trial[j] += 1
            w, t, _ = run(play, scene, budget, trial, outdir, extra, log)
            if w >= 95.0 and t > best[0]:
                best = (t, list(trial))
    print("best %s triangles %.0f" % (",".join(map(str, best[1])), best[0]))


main()
