#!/usr/bin/env python3
"""Replays wss-play runs through the online rendering-time model, offline.

  replay.py [--unscaled TERMS] [--no-scale] [--reference R] [--persist last|confirm|off]
            [--working-set V0,K] [--worst N] PROFILE RUN.csv RUN.rc [...]

For each run (a device profile, wss-play's CSV, and its recount by
bench_recount): every frame's workload from the recount, the online model of
control/model_online.c re-run in its arithmetic (Equation 1 per object, one
factor per constant, recursive least squares forgotten at 0.98 with a ridge
of 0.2 towards the prior, non-negative factors, the residual's persistence
with its outlier rule, five warm-up updates on frame 0) over the run's
measured times, each prediction times the run's own estimate / count ratio
(predicted_ms / exact_ms). So model variants are compared on the same
measured frames. The drift check's scale is read from RUN.log beside the CSV
(wss-play's stderr); --no-scale uses 1; --unscaled tfixed,tmp leaves the
scale off those constants; --reference R divides the logged scale by R (the
drift check's own ratio at calibration, for runs recorded before the profile
stored it: R = the profile's reference, or "profile" to read it from each
PROFILE); --working-set V0,K adds a regressor for the vertex stage's
working set, K x TMP per vertex beyond V0 of an object, with its own online
factor (prior 1); --persist confirm carries a residual into the next prediction only
when the last two frames' residuals have the same sign, by the smaller of
them (the default, last, carries the last one); --persist off carries
nothing. Prints mean / p95 / max |error| and the frames
above 10% per run and pooled; --worst N also each run's N worst frames (frame,
error, measured and replayed ms). It copies the C arithmetic: change both
together.
"""
import csv
import math
import re
import sys

MODES = ['flat', 'smooth', 'tex-persp', 'tex-affine', 'tex-persp-bilinear', 'tex-affine-bilinear']
SHARED = 5  # tfixed tmp tvl tl tvl1
PER = 5     # trf trd trs trn trp
D = SHARED + PER * len(MODES)
WS = None  # --working-set V0,K: (V0, K)


def read_profile(path):
    c = {}
    for line in open(path):
        f = line.split()
        if len(f) >= 2 and not line.startswith('#'):
            try:
                c[f[0]] = float(f[1])
            except ValueError:
                pass
    return c


def read_run(csv_path, rc_path):
    work = {}
    for line in open(rc_path):
        f = line.split()
        objs = []
        for o in f[1:]:
            v = [float(x) for x in o.split(':')]
            objs.append(dict(rej=int(v[0]), mode=int(v[1]), V=v[2], F=v[3], Vc=v[4], Fc=v[5],
                             pcl=v[6], pcu=v[7], S=v[8], P=v[9], L=v[10], psh=v[11], Fd=v[12],
                             Sd=v[13], lf=v[14]))
        work[int(f[0])] = objs
    frames = []
    for r in csv.DictReader(open(csv_path)):
        k = int(r['frame'])
        frames.append(dict(frame=k, objs=work[k], y=float(r['measured_ms']),
                           pred=float(r['predicted_ms']), exact=float(r['exact_ms'])))
    return frames


def regressors(p, objs, scale, unscaled):
    """model_online.c's regressors: each constant's time at the prior."""
    z = [0.0] * (D + (1 if WS else 0))
    z[0] = p['tfixed']
    tvl1 = p.get('tvl1', 0.0)
    for o in objs:
        if o['rej']:
            continue
        z[1] += (o['V'] + o['Vc']) * p['tmp']
        if WS:
            # the vertex stage's working set: a surcharge of K x TMP on every
            # vertex beyond V0 (the transform streams once the mesh leaves the cache)
            z[D] += max(0.0, o['V'] + o['Vc'] - WS[0]) * WS[1] * p['tmp']
        lf = min(1.0, max(0.0, o['lf']))
        lit = (1 - o['pcl']) * o['V']
        gen = (1 - lf) * lit if tvl1 != 0 else lit
        z[2] += gen * p['tvl']
        z[3] += gen * o['L'] * o['psh'] * p['tl']
        if tvl1 != 0:
            z[4] += lf * lit * tvl1
        m = o['mode'] if ('trs.' + MODES[o['mode']]) in p else 1
        b, name = SHARED + PER * m, MODES[m]
        z[b] += (1 - o['pcu']) * (o['F'] + o['Fc']) * p['trf.' + name]
        z[b + 1] += o['Fd'] * p.get('trd.' + name, 0.0)
        z[b + 2] += o['S'] * p['trs.' + name]
        z[b + 3] += o['Sd'] * p.get('trn.' + name, 0.0)
        z[b + 4] += o['P'] * p['trp.' + name]
    return [v * (1.0 if j in unscaled else scale) for j, v in enumerate(z)]


def cholesky_solve(A, b):
    n = len(b)
    L = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            s = A[i][j] - sum(L[i][k] * L[j][k] for k in range(j))
            if i == j:
                if s <= 0:
                    return None
                L[i][i] = math.sqrt(s)
            else:
                L[i][j] = s / L[j][j]
    y = [0.0] * n
    for i in range(n):
        y[i] = (b[i] - sum(L[i][k] * y[k] for k in range(i))) / L[i][i]
    x = [0.0] * n
    for i in reversed(range(n)):
        x[i] = (y[i] - sum(L[k][i] * x[k] for k in range(i + 1, n))) / L[i][i]
    return x


class Online:
    lam, rho = 0.98, 0.2
    confirm = False  # --persist confirm: carry a residual only once two frames agree
    off = False      # --persist off: nothing carried

    def __init__(self):
        self.D = D + (1 if WS else 0)
        self.A = [[0.0] * self.D for _ in range(self.D)]
        self.b = [0.0] * self.D
        self.f = [1.0] * self.D
        self.resid = self.rxy = self.rxx = self.gain = self.last_r = self.prev = 0.0
        self.n = self.clamped = 0
        self.share = [0.0] * 5

    def carried(self):
        if not self.confirm:
            return self.resid
        if self.resid * self.prev <= 0:
            return 0.0
        return math.copysign(min(abs(self.resid), abs(self.prev)), self.resid)

    def persist(self):
        return 1.0 if self.off else math.exp(self.gain * self.carried())

    def constants(self, z):
        return sum(a * b for a, b in zip(z, self.f))

    def predict(self, z):
        return self.constants(z) * self.persist()

    def shares(self, z):
        sh, t = [0.0] * 5, 0.0
        for j in range(self.D):
            c = z[j] * self.f[j]
            if j < SHARED or j >= D:
                g = 0 if j == 0 else 1
            else:
                k = (j - SHARED) % PER
                g = 2 if k < 2 else 3 if k < 4 else 4
            sh[g] += c
            t += c
        return [x / t if t > 0 else 0.0 for x in sh]

    def update(self, z, y, predicted=0.0):
        t = predicted / self.persist() if predicted > 0 else self.constants(z)
        if t > 0:
            r = math.log(y / t)
            cl = 1 if r > 0.5 else -1 if r < -0.5 else 0
            r = max(-0.5, min(0.5, r))
            sh = self.shares(z)
            moved = sum(abs(a - b) for a, b in zip(sh, self.share))
            outlier = self.n >= 1 and ((cl and cl != self.clamped) or
                                       (moved > 0.5 and abs(r - self.last_r) > 0.15))
            self.share, self.clamped, self.last_r = sh, cl, r
            if not outlier:
                if self.n >= 1:
                    self.rxy = self.lam * self.rxy + self.resid * r
                    self.rxx = self.lam * self.rxx + self.resid * self.resid
                self.prev, self.resid = self.resid, r
                self.gain = max(0.0, min(1.0, self.rxy / (self.rxx + 4e-4)))
        w = 1.0 / (y * y)
        D = self.D
        for a in range(D):
            self.b[a] = self.lam * self.b[a] + w * z[a] * y
            for c in range(D):
                self.A[a][c] = self.lam * self.A[a][c] + w * z[a] * z[c]
        self.n += 1
        fixed = [False] * D
        for _ in range(D):
            idx = [j for j in range(D) if not fixed[j] and self.A[j][j] > 0]
            x = cholesky_solve([[self.A[i][j] + (self.rho if i == j else 0) for j in idx]
                                for i in idx], [self.b[i] + self.rho for i in idx])
            if x is None:
                return
            f = [0.0 if fixed[j] else 1.0 for j in range(D)]
            for k, j in enumerate(idx):
                f[j] = x[k]
            neg = [j for j in range(D) if not fixed[j] and f[j] < 0]
            if not neg:
                break
            fixed[min(neg, key=lambda j: f[j])] = True
        self.f = [max(0.0, v) for v in f]


def replay(p, frames, scale, unscaled):
    zs = [regressors(p, fr['objs'], scale, unscaled) for fr in frames]
    o = Online()
    for _ in range(5):
        o.update(zs[0], frames[0]['y'])
    err = []
    for fr, z in zip(frames, zs):
        t = o.predict(z)
        est = fr['pred'] / fr['exact'] if fr['exact'] > 0 else 1.0
        err.append((t * est - fr['y']) / fr['y'])
        fr['replayed'] = t * est
        o.update(z, fr['y'], t * est)
    return err


def summary(e):
    a = sorted(abs(x) for x in e)
    n = len(a)
    return 'mean %.2f%% p95 %.2f%% max %.1f%% above 10%%: %d of %d' % (
        100 * sum(a) / n, 100 * a[int(0.95 * (n - 1))], 100 * a[-1],
        sum(1 for x in a if x > 0.10), n)


def main():
    args = sys.argv[1:]
    unscaled, noscale, reference, worst_n = set(), False, None, 0
    while args and args[0].startswith('--'):
        if args[0] == '--unscaled' and len(args) > 1:
            names = {'tfixed': 0, 'tmp': 1, 'tvl': 2, 'tl': 3, 'tvl1': 4}
            try:
                unscaled = {names[t] for t in args[1].split(',')}
            except KeyError:
                sys.exit('replay.py: --unscaled takes tfixed, tmp, tvl, tl, tvl1')
            args = args[2:]
        elif args[0] == '--reference' and len(args) > 1:
            reference, args = args[1], args[2:]
        elif args[0] == '--persist' and len(args) > 1 and args[1] in ('last', 'confirm', 'off'):
            Online.confirm, Online.off, args = args[1] == 'confirm', args[1] == 'off', args[2:]
        elif args[0] == '--working-set' and len(args) > 1:
            global WS
            try:
                v0, k = (float(x) for x in args[1].split(','))
            except ValueError:
                sys.exit('replay.py: --working-set takes V0,K')
            WS, args = (v0, k), args[2:]
        elif args[0] == '--worst' and len(args) > 1:
            try:
                worst_n = int(args[1])
            except ValueError:
                sys.exit('replay.py: --worst takes a count')
            args = args[2:]
        elif args[0] == '--no-scale':
            noscale, args = True, args[1:]
        elif args[0] in ('-h', '--help'):
            print(__doc__)
            return
        else:
            sys.exit('replay.py: unknown option %s' % args[0])
    if not args or len(args) % 3:
        sys.stderr.write(__doc__)
        sys.exit(2)
    pooled = []
    for i in range(0, len(args), 3):
        prof, csv_path, rc_path = args[i:i + 3]
        scale = 1.0
        if not noscale:
            log = csv_path[:-4] + '.log'
            m = re.search(r'scaled by ([0-9.]+)', open(log).read())
            if not m:
                sys.exit('replay.py: %s: no drift check line' % log)
            scale = float(m.group(1))
        p = read_profile(prof)
        if reference is not None:
            r = p.get('reference', 1.0) if reference == 'profile' else float(reference)
            scale /= r
        frames = read_run(csv_path, rc_path)
        e = replay(p, frames, scale, unscaled)
        pooled += e
        worst = max(range(len(e)), key=lambda k: abs(e[k]))
        print('%s: %s (worst: %+.1f%%)' % (csv_path, summary(e), 100 * e[worst]))
        for k in sorted(range(len(e)), key=lambda k: -abs(e[k]))[:worst_n]:
            fr = frames[k]
            print('  frame %d: %+.1f%% measured %.4f replayed %.4f ms' % (
                fr['frame'], 100 * e[k], fr['y'], fr['replayed']))
    print('pooled: %s' % summary(pooled))


if __name__ == '__main__':
    main()
