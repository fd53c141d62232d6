#!/usr/bin/env python3
"""Refits the triangle constants of one calibration from its verbose log.

  refit.py LOG BASE.profile OUT.profile TERMS SHAPES

LOG is `wss-calibrate --verbose`'s stderr, BASE the profile that calibration
wrote. For each mode in the log, the triangles' part of every configuration
of the kinds in SHAPES (comma-separated: rect, aniso, mesh, near) is fitted
on the counts in TERMS (comma-separated: setup, drawn, S, Sd, P, for TRF,
TRD, TRS, TRN, TRP), weighted by 1 / time^2 as control/fit.c weighs them and
every coefficient held >= 0 (the best of all subsets, exact for up to five
terms; no outlier rejection, unlike the calibration's own fit). OUT is BASE
with those constants replaced (the others are 0). Prints per mode the
constants in ns and the relative residuals over the fitted configurations,
and over every configuration by kind (mean and rms). So term sets and
shape sets are compared on the same measured configurations, without a
second calibration's noise; control/bench/replay.py then replays OUT on
recorded runs.
"""
import itertools
import math
import re
import sys

LINE = re.compile(r'\s+(?:(\w+)\s+)?F\s+(\d+)\s+Fc\s+(\d+)\s+setup\s+(\d+)\s+raster\s+(\d+)\s+'
                  r'drawn\s+(\d+)\s+S\s+(\d+)\s+Sd\s+(\d+)\s+P\s+(\d+)\s+([\d.]+) ms, '
                  r"triangles' part\s+([-\d.]+)")
COL = {'setup': 2, 'raster': 3, 'drawn': 4, 'S': 5, 'Sd': 6, 'P': 7}
KEY = {'setup': 'trf', 'drawn': 'trd', 'S': 'trs', 'Sd': 'trn', 'P': 'trp'}


def solve(A, b):
    n = len(b)
    M = [row[:] + [b[i]] for i, row in enumerate(A)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(M[r][c]))
        if abs(M[p][c]) < 1e-300:
            return None
        M[c], M[p] = M[p], M[c]
        for r in range(n):
            if r != c:
                f = M[r][c] / M[c][c]
                for k in range(c, n + 1):
                    M[r][k] -= f * M[c][k]
    return [M[i][n] / M[i][i] for i in range(n)]


def wls(X, y, w):
    k = len(X[0])
    sc = [max(abs(r[j]) for r in X) or 1.0 for j in range(k)]
    A = [[sum(w[i] ** 2 * X[i][a] / sc[a] * X[i][b] / sc[b] for i in range(len(y)))
          for b in range(k)] for a in range(k)]
    B = [sum(w[i] ** 2 * X[i][a] / sc[a] * y[i] for i in range(len(y))) for a in range(k)]
    x = solve(A, B)
    return None if x is None else [x[j] / sc[j] for j in range(k)]


def nnls(X, y, w):
    """Weighted least squares with every coefficient >= 0: the best subset."""
    k, best = len(X[0]), None
    for m in range(k, 0, -1):
        for sub in itertools.combinations(range(k), m):
            x = wls([[r[j] for j in sub] for r in X], y, w)
            if x is None or min(x) < 0:
                continue
            full = [0.0] * k
            for j, v in zip(sub, x):
                full[j] = v
            ss = sum((w[i] * (sum(a * b for a, b in zip(X[i], full)) - y[i])) ** 2
                     for i in range(len(y)))
            if best is None or ss < best[0]:
                best = (ss, full)
    return best[1] if best else [0.0] * k


def read_log(path):
    data, mode = {}, None
    for line in open(path):
        m = re.match(r'stage \d+: rectangles, mode (\S+) ', line)
        if m:
            mode = m.group(1)
            data[mode] = []
            continue
        if line.startswith('stage'):
            mode = None
        m = LINE.match(line)
        if m and mode:
            data[mode].append((m.group(1), [float(x) for x in m.groups()[1:]]))
    # logs written before the lines carried their kind: the default list's
    # order (63 square grids, 15 of unequal cells, 9 tori, 9 near the plane)
    for mode, rows in data.items():
        if rows and rows[0][0] is None:
            order = ['rect'] * 63 + ['aniso'] * 15 + ['mesh'] * 9 + ['near'] * 9
            if len(rows) != len(order):
                sys.exit('refit.py: %s: unlabelled lines, %d configurations' % (path, len(rows)))
            data[mode] = [(k, r) for k, (_, r) in zip(order, rows)]
    return data


def rms(v):
    return math.sqrt(sum(x * x for x in v) / len(v)) if v else 0.0


def main():
    if len(sys.argv) == 2 and sys.argv[1] in ('-h', '--help'):
        sys.stdout.write(__doc__)
        return
    if len(sys.argv) != 6:
        sys.stderr.write(__doc__)
        sys.exit(2)
    log, base, out, terms, shapes = sys.argv[1:]
    terms, shapes = terms.split(','), set(shapes.split(','))
    if any(t not in KEY for t in terms) or any(s not in ('rect', 'aniso', 'mesh', 'near')
                                               for s in shapes):
        sys.exit('refit.py: TERMS from setup, drawn, S, Sd, P; SHAPES from rect, aniso, mesh, '
                 'near')
    data = read_log(log)
    if not data:
        sys.exit('refit.py: %s: no triangle stage lines (run wss-calibrate --verbose)' % log)
    vals = {}
    for mode, rows in data.items():
        used = [r for kind, r in rows if kind in shapes]
        if len(used) <= len(terms):
            sys.exit('refit.py: mode %s: %d configurations for %d terms' % (mode, len(used),
                                                                            len(terms)))
        X = [[r[COL[t]] for t in terms] for r in used]
        b = nnls(X, [r[9] for r in used], [1.0 / r[8] for r in used])
        coef = {k: 0.0 for k in KEY.values()}
        for t, c in zip(terms, b):
            coef[KEY[t]] = c

        def resid(r):
            x = sum(r[COL[t]] * coef[KEY[t]] for t in KEY)
            return (x - r[9]) / r[8]
        fitted = [resid(r) for r in used]
        for k, c in coef.items():
            vals['%s.%s' % (k, mode)] = (c, rms(fitted), max(abs(x) for x in fitted), len(used))
        kinds = []
        for kind in ('rect', 'aniso', 'mesh', 'near'):
            e = [resid(r) for kd, r in rows if kd == kind]
            if e:
                kinds.append('%s %+.1f/%.1f%%' % (kind, 100 * sum(e) / len(e), 100 * rms(e)))
        print('%-20s %s  fitted rms %.1f%% max %.1f%%  by kind (mean/rms): %s' % (
            mode, ' '.join('%s %.2f' % (k, c * 1e6) for k, c in coef.items() if c),
            100 * rms(fitted), 100 * max(abs(x) for x in fitted), ', '.join(kinds)))
    lines = []
    for line in open(base).read().split('\n'):
        f = line.split()
        if len(f) == 8 and f[0] in vals:
            c, r, mx, n = vals[f[0]]
            line = '%s %.9g %s %s %.5f %.5f %d %d' % (f[0], c, f[2], f[3], r, mx, n, n)
        lines.append(line)
    open(out, 'w').write('\n'.join(lines))


if __name__ == '__main__':
    main()
