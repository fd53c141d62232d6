#!/usr/bin/env python3
"""The best fixed choice in hindsight for a scene, searched by measured runs.

  play-hindsight.py [--start L,L,...] [--all | --ascent] [--legs N] [--json]
                    PLAY SCENE BUDGET_MS TOP OUTDIR [wss-play options...]

The controller's quality target compares its mean rendered triangles with "the
best single level per object that keeps >= 95% of frames within the same
budget" (within = the frame's total, measured + estimation + control, at most
the budget + 5%, as tools/play-stats.py counts it). PLAY is the wss-play
binary, split at spaces (so "taskset -c 1 build/tools/wss-play" pins every run), SCENE
its scene, BUDGET_MS the budget every run gets (--budget-ms), TOP the highest
level tried for every object, OUTDIR where every run's CSV is kept (a run
whose CSV is already there is not run again); the options after OUTDIR go to
every wss-play run (e.g. --clock cpu --repeat 3).

The object count comes from a one-frame probe run (the CSV's "objects"
column, every object of the scene whether drawn or not: figure7's bunny
counts from frame 0 on although it enters the view at frame 104).

--all runs every choice, (TOP + 1)^objects runs; it is the default when that
is at most 25 (figure7: two objects, levels 0-4, 25 runs). Otherwise (house:
15 objects, 4^15 choices; or --ascent) the search is a coordinate ascent over
measured runs: from every object at level 0 (or --start), raise one object by
one level at a time, trying first the object whose raise adds the most
triangles (the most sent now), keep the first raise whose run has >= 95% of
its frames within, and drop an object from the search once its raise fails
(raising others only adds time, so it cannot become feasible again); then
nine exchanges "one object down, another up" of the final choice are tried.
When an exchange beats the climb, the climb starts again from it with every
object active (the time the exchange freed may let a dropped object rise),
up to --legs legs (default 10): on house under load a second and a third leg
found 52,796 triangles where the first stopped at 40,495. The ascent's result is a feasible choice found by measurement, a lower bound
on the true best: the controller's ratio against it is an upper bound. The
base mesh is not always the cheapest level (on house, every object at level 0
took longer than every object at level 1 in the frames made mostly of
pixels), so the ascent may have to start above it (--start).

Output: one line per run ("L,L within W% triangles T"), then "best L,L
triangles T within W%" (or "best none ..." when nothing tried is feasible);
--json prints instead one object {"best": [levels] or null, "triangles",
"within", "runs": [{"levels", "within", "triangles"}...]}.
Exit 0, 1 when a run fails or a CSV cannot be read, 2 on bad usage.
"""
import csv
import itertools
import json
import os
import shlex
import subprocess
import sys

TOOL = "play-hindsight.py"
FEASIBLE = 95.0  # percent of frames within budget + 5%
ALL_LIMIT = 25   # --all by default up to this many choices


def usage(msg):
    print("%s: %s (see --help)" % (TOOL, msg), file=sys.stderr)
    sys.exit(2)


def fail(msg):
    print("%s: %s" % (TOOL, msg), file=sys.stderr)
    sys.exit(1)


def read_csv(path):
    try:
        with open(path) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail("%s: %s" % (path, e.strerror))
    if not rows:
        fail("%s: no frames" % path)
    return rows


def play(cmd):
    try:
        r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    except OSError as e:
        fail("%s: %s" % (cmd[0], e.strerror))
    if r.returncode != 0:
        last = (r.stderr.strip().splitlines() or ["exit %d" % r.returncode])[-1]
        fail("%s failed: %s" % (" ".join(cmd), last))


class Search:
    def __init__(self, player, scene, budget, outdir, extra, quiet):
        self.player, self.scene, self.budget = shlex.split(player), scene, budget
        self.outdir, self.extra, self.quiet = outdir, extra, quiet
        self.runs = []

    def objects(self):
        probe = os.path.join(self.outdir, "probe.csv")
        play(self.player + [self.scene, "--headless", "--frames", "1", "--controller", "fixed",
              "--budget-ms", str(self.budget), "--csv", probe] + self.extra)
        try:
            return int(read_csv(probe)[0]["objects"])
        except (KeyError, ValueError):
            fail("%s: no objects column" % probe)

    def run(self, levels):
        """within %, mean triangles, mean triangles sent per object"""
        name = "fixed-" + "-".join(map(str, levels))
        path = os.path.join(self.outdir, name + ".csv")
        if not os.path.exists(path):
            play(self.player + [self.scene, "--headless", "--controller", "fixed", "--budget-ms",
                  str(self.budget), "--level", ",".join(map(str, levels)), "--csv", path] +
                 self.extra)
        rows = read_csv(path)
        try:
            within = 100.0 * sum(float(x["total_ms"]) <= 1.05 * self.budget
                                 for x in rows) / len(rows)
            tris = sum(float(x["triangles"]) for x in rows) / len(rows)
            sent = [0.0] * len(levels)
            for x in rows:
                for i, s in enumerate(x["sent"].split("|")[:len(levels)]):
                    sent[i] += float(s) if s not in ("-", "") else 0.0
        except (KeyError, ValueError):
            fail("%s: not a wss-play CSV (total_ms, triangles, sent)" % path)
        sent = [s / len(rows) for s in sent]
        self.runs.append({"levels": list(levels), "within": within, "triangles": tris})
        if not self.quiet:
            print("%s within %.1f%% triangles %.0f" % (",".join(map(str, levels)), within, tris),
                  flush=True)
        return within, tris, sent


def search_all(s, n, top):
    best = None
    for levels in itertools.product(range(top + 1), repeat=n):
        w, t, _ = s.run(list(levels))
        if w >= FEASIBLE and (best is None or t > best[0]):
            best = (t, list(levels), w)
    return best


def climb_and_exchange(s, levels, top):
    """One leg: the climb from levels, then the exchanges around its end.
    Returns (best or None, the climb's end and its triangles)."""
    n = len(levels)
    within, tris, sent = s.run(levels)
    if within < FEASIBLE:
        return None, None
    best = (tris, list(levels), within)
    active = set(range(n))
    while active:
        order = sorted((i for i in active if levels[i] < top), key=lambda i: (-sent[i], i))
        if not order:
            break
        for i in order:
            trial = list(levels)
            trial[i] += 1
            w, t, snt = s.run(trial)
            if w >= FEASIBLE:
                levels, sent = trial, snt
                if t > best[0]:
                    best = (t, list(trial), w)
                break
            active.discard(i)
        else:
            break
    climbed = best[0]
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
            w, t, _ = s.run(trial)
            if w >= FEASIBLE and t > best[0]:
                best = (t, list(trial), w)
    return best, climbed


def search_ascent(s, levels, top, legs):
    """Legs of climb and exchanges: while an exchange beats its leg's climb,
    the next leg climbs again from that exchange, every object active again
    (the exchange freed time an object dropped earlier may now use)."""
    best = None
    for _ in range(legs):
        b, climbed = climb_and_exchange(s, levels, top)
        if b is None:
            break
        if best is None or b[0] > best[0]:
            best = b
        if b[0] <= climbed:
            break
        levels = list(b[1])
    return best


def main():
    args = sys.argv[1:]
    start, mode, as_json, legs = None, None, False, 10
    while args and args[0].startswith("-"):
        a = args.pop(0)
        if a in ("-h", "--help"):
            print(__doc__.strip())
            return
        if a == "--start":
            if not args:
                usage("--start needs L,L,...")
            try:
                start = [int(x) for x in args.pop(0).split(",")]
            except ValueError:
                usage("--start must be levels L,L,...")
        elif a in ("--all", "--ascent"):
            mode = a[2:]
        elif a == "--legs":
            try:
                legs = int(args.pop(0)) if args else 0
            except ValueError:
                legs = 0
            if legs < 1:
                usage("--legs needs a count >= 1")
        elif a == "--json":
            as_json = True
        else:
            usage("unknown option %s" % a)
    if len(args) < 5:
        usage("needs PLAY SCENE BUDGET_MS TOP OUTDIR")
    player, scene, budget, top, outdir = args[:5]
    extra = args[5:]
    try:
        budget = float(budget)
        top = int(top)
    except ValueError:
        usage("BUDGET_MS must be a number and TOP a level")
    if not budget > 0 or top < 0:
        usage("BUDGET_MS must be > 0 and TOP >= 0")
    try:
        os.makedirs(outdir, exist_ok=True)
    except OSError as e:
        fail("%s: %s" % (outdir, e.strerror))
    s = Search(player, scene, budget, outdir, extra, as_json)
    n = s.objects()
    if start is not None and (len(start) != n or min(start) < 0 or max(start) > top):
        usage("--start needs %d levels from 0 to %d" % (n, top))
    if mode is None:
        mode = "all" if start is None and (top + 1) ** n <= ALL_LIMIT else "ascent"
    if mode == "all":
        best = search_all(s, n, top)
    else:
        best = search_ascent(s, start if start else [0] * n, top, legs)
    if as_json:
        print(json.dumps({"search": mode, "best": best[1] if best else None,
                          "triangles": best[0] if best else None,
                          "within": best[2] if best else None, "runs": s.runs}))
    elif best:
        print("best %s triangles %.0f within %.1f%%" % (",".join(map(str, best[1])), best[0],
                                                         best[2]))
    else:
        print("best none: no choice tried keeps %.0f%% of its frames within" % FEASIBLE)


main()
