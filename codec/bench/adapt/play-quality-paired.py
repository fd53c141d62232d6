#!/usr/bin/env python3
"""Paired per-frame differences at equal time from play-quality.sh's frames.

  play-quality-paired.py [--at-budget] [--pool-equal] [--times "2.5 3 ..."] [--floor MSE]
                         FRAMES_DAT [MODE...]

FRAMES_DAT is play-quality-frames.dat (mode budget round frame mean_total_ms
mse). A frame's quality is its PSNR, 10 log10(1 / max(mse, floor)) (floor
1e-6 by default, 60 dB: a frame identical to the reference is not infinitely
good, and two such frames tie). A mode's point at a budget is the per-frame
PSNR of the mean squared error over the rounds, at the rounds' mean time; at
a time T each frame's PSNR is interpolated linearly in time between the two
points of the mode that bracket T (points sorted by time). The difference of
a mode against the first (uniform) is taken frame by frame: its mean, the
spread (standard deviation) and a 95% interval of the mean (normal; the
frames of a path are correlated, so it is optimistic), the frames it wins,
loses and ties (|difference| <= 0.05 dB) and the two-sided sign test's
probability of at least that lopsided a split if neither were better. The
last column is the mean difference computed from each round alone (its own
points and times): the round-to-round noise of the figure. --at-budget pairs
the modes at the same budget and round instead (no interpolation; the times
differ and are shown). --pool-equal gives the runs of a mode that drew the
same frames (equal errors on every kept frame) their mean time (pool_equal).
Markdown on stdout.
"""
import math
import sys


def load(path):
    data = {}  # (mode, budget, round) -> (time, {frame: mse})
    for line in open(path):
        f = line.split()
        if len(f) < 6:
            continue
        key = (f[0], float(f[1]), int(f[2]))
        t, frames = data.setdefault(key, (float(f[4]), {}))
        frames[int(f[3])] = float(f[5])
    return data


def pool_equal(data):
    """--pool-equal: the runs of a mode that drew the same frames (every
    kept frame's error equal, as when the host is taken out of the choices
    and two budgets or rounds choose alike) all take the mean time of those
    runs: the same frames cost the same, and what tells their times apart is
    the machine's noise, which would otherwise reorder a mode's points."""
    groups = {}
    for key, (t, frames) in data.items():
        groups.setdefault((key[0], tuple(sorted(frames.items()))), []).append(key)
    out = {}
    for keys in groups.values():
        t = sum(data[k][0] for k in keys) / len(keys)
        for k in keys:
            out[k] = (t, data[k][1])
    return out


def points(data, mode, rounds, floor):
    """[(time, {frame: dB})] of the mode over the given rounds, sorted by time."""
    budgets = sorted({b for (m, b, r) in data if m == mode and r in rounds})
    pts = []
    for b in budgets:
        runs = [data[(mode, b, r)] for r in rounds if (mode, b, r) in data]
        if not runs:
            continue
        t = sum(x[0] for x in runs) / len(runs)
        frames = set.intersection(*(set(x[1]) for x in runs))
        db = {}
        for fr in frames:
            e = sum(x[1][fr] for x in runs) / len(runs)
            db[fr] = 10 * math.log10(1 / max(e, floor))
        pts.append((t, db))
    pts.sort(key=lambda p: p[0])
    return pts


def at(pts, t):
    """Per-frame dB at time t, or None outside the points' range."""
    if not pts or t < pts[0][0] or t > pts[-1][0]:
        return None
    for (t0, d0), (t1, d1) in zip(pts, pts[1:]):
        if t <= t1:
            w = (t - t0) / (t1 - t0) if t1 > t0 else 0.0
            return {fr: d0[fr] + w * (d1[fr] - d0[fr]) for fr in d0 if fr in d1}
    return dict(pts[-1][1])


def sign_p(wins, losses):
    """Two-sided sign test: P(a split at least this lopsided | p = 1/2)."""
    n = wins + losses
    if n == 0:
        return 1.0
    k = min(wins, losses)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2.0 ** n
    return min(1.0, 2 * tail)


USAGE = ("usage: play-quality-paired.py [--at-budget] [--pool-equal] [--times \"T ...\"] "
         "[--floor MSE] FRAMES_DAT [MODE...]")


def budget_table(data, modes, rounds, floor):
    """--at-budget: the modes paired at the same budget and round (no
    interpolation; their times differ), every round's frames pooled."""
    base = modes[0]
    print("| budget (ms) | mode | time ms (uniform, mode) | mean difference dB | spread (sd) | "
          "wins / losses / ties | sign test p | per round |")
    print("|---|---|---|---|---|---|---|---|")
    for b in sorted({b for (m, b, r) in data if m == base}):
        for m in modes[1:]:
            d, per, tu, tm = [], [], [], []
            for r in rounds:
                if (base, b, r) not in data or (m, b, r) not in data:
                    continue
                (t0, u), (t1, x) = data[(base, b, r)], data[(m, b, r)]
                dd = [10 * math.log10(max(u[fr], floor) / max(x[fr], floor)) for fr in u if fr in x]
                d += dd
                tu.append(t0), tm.append(t1)
                per.append("%+.2f" % (sum(dd) / len(dd)))
            if not d:
                continue
            n = len(d)
            mean = sum(d) / n
            sd = math.sqrt(sum((v - mean) ** 2 for v in d) / (n - 1)) if n > 1 else 0.0
            wins, losses = sum(v > 0.05 for v in d), sum(v < -0.05 for v in d)
            print("| %g | %s | %.2f, %.2f | %+.2f | %.2f | %d / %d / %d | %.2g | %s |" %
                  (b, m, sum(tu) / len(tu), sum(tm) / len(tm), mean, sd, wins, losses,
                   n - wins - losses, sign_p(wins, losses), " / ".join(per)))


def main():
    args = sys.argv[1:]
    times, floor, at_budget, pool = None, 1e-6, False, False
    while args and args[0].startswith("--"):
        if args[0] == "--at-budget":
            at_budget = True
            args = args[1:]
        elif args[0] == "--pool-equal":
            pool = True
            args = args[1:]
        elif args[0] == "--times" and len(args) > 1:
            times = [float(x) for x in args[1].split()]
            args = args[2:]
        elif args[0] == "--floor" and len(args) > 1:
            floor = float(args[1])
            args = args[2:]
        else:
            sys.exit(USAGE)
    if not args:
        sys.exit(USAGE)
    data = load(args[0])
    if not data:
        sys.exit("play-quality-paired.py: %s: no frames" % args[0])
    if pool:
        data = pool_equal(data)
    modes = args[1:] or ["uniform", "curvature", "silhouette"]
    rounds = sorted({r for (_, _, r) in data})
    if at_budget:
        budget_table(data, modes, rounds, floor)
        return
    base = modes[0]
    pooled = {m: points(data, m, rounds, floor) for m in modes}
    if times is None:
        times = [p[0] for p in pooled[base]]
    print("| time (ms) | mode | mean difference dB | spread (sd) | 95% of the mean | "
          "wins / losses / ties | sign test p | per round |")
    print("|---|---|---|---|---|---|---|---|")
    for t in times:
        ub = at(pooled[base], t)
        for m in modes[1:]:
            mb = at(pooled[m], t)
            if ub is None or mb is None:
                print("| %.2f | %s | – | | | | | |" % (t, m))
                continue
            d = [mb[fr] - ub[fr] for fr in sorted(ub) if fr in mb]
            n = len(d)
            mean = sum(d) / n
            sd = math.sqrt(sum((x - mean) ** 2 for x in d) / (n - 1)) if n > 1 else 0.0
            ci = 1.96 * sd / math.sqrt(n)
            wins = sum(x > 0.05 for x in d)
            losses = sum(x < -0.05 for x in d)
            per = []
            for r in rounds:
                u1, m1 = at(points(data, base, [r], floor), t), at(points(data, m, [r], floor), t)
                if u1 is None or m1 is None:
                    per.append("–")
                else:
                    dd = [m1[fr] - u1[fr] for fr in u1 if fr in m1]
                    per.append("%+.2f" % (sum(dd) / len(dd)))
            print("| %.2f | %s | %+.2f | %.2f | %+.2f..%+.2f | %d / %d / %d | %.2g | %s |" %
                  (t, m, mean, sd, mean - ci, mean + ci, wins, losses, n - wins - losses,
                   sign_p(wins, losses), " / ".join(per)))


if __name__ == "__main__":
    main()
