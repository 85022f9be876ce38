#!/usr/bin/python3
"""xi against L under several readings of the paper's definitions (issue 12, question 1).

For every run file given, every K-th frame from --from on whose polarization exceeds --min-p
(the paper: "snapshots with P > 0.9"), the whole school's C(r) is computed for each reading of
the velocity and of the pairs, and xi = C's first zero crossing (interpolated from (0, 1), as
`shoal analyze` does). L = max |x_i - x_j|. Prints one line per run and per reading (means over
the polarized frames), then the fits xi = a L + b over every polarized frame of every run and
over one point per run (its means), for each reading.

Readings of the velocity v_i (the paper: v_i = dx_i/dt = p_i + U_i, Methods A):
  pU     p_i + U_i, U the dipole flow of the frame (what `shoal analyze` uses)
  p      the heading p_i alone
  disp   the displacement to the next saved frame over its time, (x(t+h) - x(t)) / h
  cdisp  the central difference (x(t+h) - x(t-h)) / 2h
  dispK  the displacement over K saved frames, (x(t+Kh) - x(t)) / Kh, for each K of --lags
Readings of the pairs: i < j (shoal), or i <= j (the self-pairs in the first bin, "C(0) = 1").
Readings of the group (its L, its mean velocity and its pairs):
  school  every fish (what `shoal analyze --no-clusters` fits)
  body    the largest connected set of fish, two fish connected when closer than --cut (default
          2, about five nearest-neighbour distances): the school without the stragglers that
          trail it, which alone can set L = max |x_i - x_j|

Usage: PYTHONPATH=build/python correlation_readings.py [--from 200] [--every 5] [--bin 0.5]
                               [--min-p 0.9] [--csv OUT.csv] RUN.h5 ...
"""
import argparse
import csv
import sys

import numpy as np
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull, cKDTree
from scipy.spatial.distance import pdist

from shoal import io


def flow(x, y, theta, I_f):
    """U_i = sum_j (I_f/pi) e^{i theta_j} / (z_i - z_j)^2 as u - i v (MODEL.md section 2)."""
    if I_f == 0:
        return np.zeros_like(x), np.zeros_like(y)
    z = x + 1j * y
    c = (I_f / np.pi) * np.exp(1j * theta)
    d = z[:, None] - z[None, :]
    np.fill_diagonal(d, 1.0)
    k = c[None, :] / d**2
    np.fill_diagonal(k, 0.0)  # no self term
    w = k.sum(axis=1)
    return w.real, -w.imag


def group_length(x, y):
    pts = np.column_stack([x, y])
    if len(pts) > 3:
        pts = pts[ConvexHull(pts).vertices]
    return pdist(pts).max()


def zero_crossing(r, c):
    r_prev, c_prev = 0.0, 1.0
    for rb, cb in zip(r, c):
        if np.isnan(cb):
            continue
        if cb <= 0:
            return r_prev + (rb - r_prev) * c_prev / (c_prev - cb)
        r_prev, c_prev = rb, cb
    return np.nan


def correlation(dist, x, y, vx, vy, width, self_pairs):
    """C(r) of the fluctuations of (vx, vy) about their mean, bins of `width` from r = 0."""
    dvx, dvy = vx - vx.mean(), vy - vy.mean()
    n = len(x)
    iu = np.triu_indices(n, 1)
    prod = dvx[iu[0]] * dvx[iu[1]] + dvy[iu[0]] * dvy[iu[1]]
    bins = (dist / width).astype(int)
    nb = bins.max() + 1
    s = np.bincount(bins, weights=prod, minlength=nb)
    k = np.bincount(bins, minlength=nb).astype(float)
    c0 = (dvx**2 + dvy**2).sum() / n
    if self_pairs:
        s[0] += (dvx**2 + dvy**2).sum()
        k[0] += n
    with np.errstate(invalid="ignore", divide="ignore"):
        c = s / k / c0
    r = (np.arange(nb) + 0.5) * width
    return r, c


READINGS = ["pU", "p", "disp", "cdisp", "pU+self", "disp+self"]
BODY_READINGS = ["pU", "disp"]


def body(x, y, cut):
    """Indices of the largest set of fish connected by pairs closer than `cut`."""
    tree = cKDTree(np.column_stack([x, y]))
    _, labels = connected_components(tree.sparse_distance_matrix(tree, cut), directed=False)
    return np.nonzero(labels == np.bincount(labels).argmax())[0]


def analyse(path, t0, every, width, min_p, cut, lags):
    run = io.read_trajectory(path)
    I_f, I_a, I_n = (float(run.run_parameter(p)) for p in ("I_f", "I_a", "I_n"))
    N, seed = run.N, int(run.run_parameter("seed"))
    t = run.time
    far = max(lags) if lags else 1
    frames = [k for k in np.nonzero(t >= t0 - 1e-9)[0][::every] if 0 < k < len(t) - far]
    rows = []
    for frame, k in zip(run.iter_frames(frames), frames):
        x, y, th = frame.x, frame.y, frame.theta
        px, py = np.cos(th), np.sin(th)
        P = np.hypot(px.sum(), py.sum()) / N
        if P <= min_p:
            continue
        # The frames before and after, and K after (the lags), of a polarized frame.
        near = [k - 1, k + 1] + [k + K for K in lags]
        X, Y, _ = run.read_frames(near)
        X, Y = dict(zip(near, X)), dict(zip(near, Y))
        h = t[k + 1] - t[k]
        xn, yn, xp, yp = X[k + 1], Y[k + 1], X[k - 1], Y[k - 1]
        u, v = flow(x, y, th, I_f)
        dist = pdist(np.column_stack([x, y]))
        L = group_length(x, y)
        vel = {"pU": (px + u, py + v), "p": (px, py),
               "disp": ((xn - x) / h, (yn - y) / h),
               "cdisp": ((xn - xp) / (t[k + 1] - t[k - 1]), (yn - yp) / (t[k + 1] - t[k - 1]))}
        for K in lags:
            hk = t[k + K] - t[k]
            vel[f"disp{K}"] = ((X[k + K] - x) / hk, (Y[k + K] - y) / hk)
        row = {"time": t[k], "P": P, "L": L}
        for name in READINGS + [f"disp{K}" for K in lags]:
            base, self_pairs = (name.split("+")[0], name.endswith("+self"))
            r, c = correlation(dist, x, y, *vel[base], width, self_pairs)
            row["xi_" + name] = zero_crossing(r, c)
            row["c1_" + name] = c[0]
        b = body(x, y, cut)
        xb, yb = x[b], y[b]
        row["body_n"] = len(b)
        row["body_P"] = np.hypot(px[b].sum(), py[b].sum()) / len(b)
        row["body_L"] = group_length(xb, yb)
        dist_b = pdist(np.column_stack([xb, yb]))
        for name in BODY_READINGS + [f"disp{K}" for K in lags]:
            r, c = correlation(dist_b, xb, yb, vel[name][0][b], vel[name][1][b], width, False)
            row["body_xi_" + name] = zero_crossing(r, c)
            row["body_c1_" + name] = c[0]
        rows.append(row)
    return dict(path=path, N=N, I_a=I_a, I_n=I_n, I_f=I_f, seed=seed, rows=rows)


def fit(L, xi):
    L, xi = np.asarray(L), np.asarray(xi)
    ok = np.isfinite(L) & np.isfinite(xi)
    L, xi = L[ok], xi[ok]
    if len(L) < 2:
        return np.nan, np.nan, np.nan, len(L)
    a, b = np.polyfit(L, xi, 1)
    res = xi - (a * L + b)
    r2 = 1 - (res**2).sum() / ((xi - xi.mean())**2).sum()
    return a, b, r2, len(L)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--from", dest="t0", type=float, default=200.0)
    ap.add_argument("--every", type=int, default=5)
    ap.add_argument("--bin", type=float, default=0.5)
    ap.add_argument("--min-p", type=float, default=0.9)
    ap.add_argument("--cut", type=float, default=2.0)
    ap.add_argument("--lags", default="", help="frames K of the dispK readings, e.g. 10,50")
    ap.add_argument("--csv")
    o = ap.parse_args()
    lags = [int(k) for k in o.lags.split(",") if k]
    global READINGS, BODY_READINGS
    results = [analyse(p, o.t0, o.every, o.bin, o.min_p, o.cut, lags) for p in o.runs]
    READINGS = READINGS + [f"disp{K}" for K in lags]
    BODY_READINGS = BODY_READINGS + [f"disp{K}" for K in lags]
    print(f"bin width {o.bin}, frames from t = {o.t0} every {o.every}, P > {o.min_p}")
    print("run N Ia In If seed frames  P  L | " + " ".join(f"xi_{n} c1_{n}" for n in READINGS)
          + " | body: n L " + " ".join(f"xi_{n} c1_{n}" for n in BODY_READINGS))
    for res in results:
        rows = res["rows"]
        if not rows:
            print(res["path"], "no polarized frame")
            continue
        m = lambda key: np.nanmean([r[key] for r in rows])
        vals = " ".join(f"{m('xi_' + n):.2f} {m('c1_' + n):.2f}" for n in READINGS)
        bvals = " ".join(f"{m('body_xi_' + n):.2f} {m('body_c1_' + n):.2f}" for n in BODY_READINGS)
        print(f"{res['path']} {res['N']} {res['I_a']:g} {res['I_n']:g} {res['I_f']:g} "
              f"{res['seed']} {len(rows)} {m('P'):.3f} {m('L'):.1f} | {vals} | "
              f"{m('body_n'):.0f} {m('body_L'):.1f} {bvals}")
    print("\nfits xi = a L + b (a, b, R^2, points): every polarized frame | one point per run")
    for n in READINGS + ["body_" + b for b in BODY_READINGS]:
        lkey = "body_L" if n.startswith("body_") else "L"
        xkey = "body_xi_" + n[5:] if n.startswith("body_") else "xi_" + n
        allL = [r[lkey] for res in results for r in res["rows"]]
        allxi = [r[xkey] for res in results for r in res["rows"]]
        runL = [np.nanmean([r[lkey] for r in res["rows"]]) for res in results if res["rows"]]
        runxi = [np.nanmean([r[xkey] for r in res["rows"]]) for res in results if res["rows"]]
        a1 = fit(allL, allxi)
        a2 = fit(runL, runxi)
        print(f"{n:10s} frames: {a1[0]:.3f} {a1[1]:+.2f} R2 {a1[2]:.2f} ({a1[3]}) | "
              f"runs: {a2[0]:.3f} {a2[1]:+.2f} R2 {a2[2]:.2f} ({a2[3]})")
    if o.csv:
        with open(o.csv, "w", newline="") as fh:
            keys = ["path", "N", "I_a", "I_n", "I_f", "seed"]
            rkeys = list(results[0]["rows"][0].keys()) if results and results[0]["rows"] else []
            w = csv.writer(fh)
            w.writerow(keys + rkeys)
            for res in results:
                for r in res["rows"]:
                    w.writerow([res[k] for k in keys] + [r[k] for k in rkeys])


if __name__ == "__main__":
    sys.exit(main())
