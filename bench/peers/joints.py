#!/usr/bin/env python3
"""Synthetic recordings for `stiffness joints` and a NumPy/SciPy peer of it.

    python3 bench/peers/joints.py make OUT.csv [--demos 10 --samples 400 --markers 10 --seed 0]
    python3 bench/peers/joints.py peer DEMOS.csv --links 50 [--compare JOINTS.csv]

`make` writes DEMOS.csv: a 0.4 m arm clamped at the origin along +x, bending
in 3-D with curvatures that vary smoothly along the arm and in time, stretching
by up to ~2 %, markers at equally spaced material points, 1 mm Gaussian noise.

`peer` does what `stiffness joints` does, with scipy's CubicSpline in chord
length (not-a-knot for the estimates; for the extraction clamped at the base
along the estimated base direction, natural at the tip), arc length by dense sampling, parallel-transport frames and
intrinsic x-y-z Euler angles, and prints its wall time; `--compare` reports
the largest differences from the Rust output (an independent check).
"""
import argparse
import sys
import time

import numpy as np
from scipy.interpolate import CubicSpline


def rot_between_x(v):
    """Least-angle rotation taking e_x to unit v (Rodrigues)."""
    c = v[0]
    k = np.array([0.0, -v[2], v[1]])
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + K + K @ K / (1.0 + c)


def euler_xyz(R):
    b = np.arctan2(R[0, 2], np.hypot(R[0, 0], R[0, 1]))
    a = np.arctan2(-R[1, 2], R[2, 2])
    c = np.arctan2(-R[0, 1], R[0, 0])
    return a, b, c


def make(args):
    rng = np.random.default_rng(args.seed)
    fine = 200
    L0 = 0.4
    rows = []
    for d in range(1, args.demos + 1):
        ph = rng.uniform(0, 2 * np.pi, 6)
        for k in range(args.samples):
            t = k / (args.samples - 1)
            s = (np.arange(fine) + 0.5) / fine
            ky = 1.5 * np.sin(2 * np.pi * t + ph[0]) * (1 - s) + 0.8 * np.sin(3 * t + ph[1]) * s
            kz = 2.5 * np.sin(2 * np.pi * t + ph[2]) + 1.0 * np.cos(4 * t + ph[3]) * s
            stretch = 1.0 + 0.01 * np.sin(2 * np.pi * t + ph[4]) + 0.01 * s * np.sin(ph[5])
            h = L0 / fine * stretch
            R = np.eye(3)
            p = np.zeros(3)
            pts = [p.copy()]
            for i in range(fine):
                a = np.array([0.0, ky[i] * h[i], kz[i] * h[i]])
                th = np.linalg.norm(a)
                if th > 0:
                    ax = a / th
                    K = np.array([[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]])
                    R = R @ (np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K)
                p = p + R[:, 0] * h[i]
                pts.append(p.copy())
            pts = np.array(pts)
            idx = np.round(np.linspace(0, fine, args.markers)).astype(int)
            mk = pts[idx] + rng.normal(0, 0.001, (args.markers, 3))
            time_s = 10.0 * d + k / 100.0
            for j in range(args.markers):
                rows.append(f"{d},{time_s:.6f},{j},{mk[j,0]:.6f},{mk[j,1]:.6f},{mk[j,2]:.6f}")
    with open(args.out, "w") as f:
        f.write("demo,time,marker,x,y,z\n")
        f.write("\n".join(rows))
        f.write("\n")


def peer(args):
    data = np.loadtxt(args.demos, delimiter=",", skiprows=1)
    n = args.links
    start = time.perf_counter()
    demos = np.unique(data[:, 0])
    samples = []
    for d in demos:
        dd = data[data[:, 0] == d]
        for t in np.unique(dd[:, 1]):
            s = dd[dd[:, 1] == t]
            s = s[np.argsort(s[:, 2])]
            samples.append((d, t, s[:, 3:6]))
    base = np.mean([m[0] for _, _, m in samples], axis=0)
    lengths, tangents, curves = [], [], []
    for _, _, m in samples:
        m = m.copy()
        m[0] = base
        u = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(m, axis=0), axis=1))])
        cs = CubicSpline(u, m, bc_type="not-a-knot")
        uu = np.linspace(0, u[-1], 2001)
        seg = np.linalg.norm(np.diff(cs(uu), axis=0), axis=1)
        lengths.append(seg.sum())
        d0 = cs(0.0, 1)
        tangents.append(d0 / np.linalg.norm(d0))
    L0 = float(np.median(lengths))
    bdir = np.mean(tangents, axis=0)
    bdir /= np.linalg.norm(bdir)
    Rb = rot_between_x(bdir)
    out = []
    for d, t, m in samples:
        m = m.copy()
        m[0] = base
        u = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(m, axis=0), axis=1))])
        # Clamped base (the curve leaves the base along the base x axis) and
        # natural tip (zero curvature), the defaults of `stiffness joints`.
        cs = CubicSpline(u, m, bc_type=((1, bdir), (2, np.zeros(3))))
        uu = np.linspace(0, u[-1], 20 * n * len(m) + 1)
        pp = cs(uu)
        sa = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(pp, axis=0), axis=1))])
        target = np.linspace(0, sa[-1], n + 1)
        ut = np.interp(target, sa, uu)
        r = cs(ut)
        R = Rb.copy()
        for k in range(n):
            v = r[k + 1] - r[k]
            length = np.linalg.norm(v)
            rel = rot_between_x(R.T @ v / length)
            a, b, c = euler_xyz(rel)
            R = R @ rel
            out.append((d, t, k, a, b, c, length - L0 / n))
    secs = time.perf_counter() - start
    print(f'{{"peer": "numpy+scipy", "samples": {len(samples)}, "links": {n}, '
          f'"rest_length": {L0}, "joints_seconds": {secs}}}')
    if args.compare:
        ours = np.loadtxt(args.compare, delimiter=",", skiprows=1)
        theirs = np.array(out)
        if ours.shape[0] != theirs.shape[0]:
            sys.exit(f"row count differs: {ours.shape[0]} vs {theirs.shape[0]}")
        diff = np.abs(ours[:, [5, 6, 7, 8]] - theirs[:, [3, 4, 5, 6]])
        print("max |difference| theta_x, theta_y, theta_z (rad), dl (m):", diff.max(axis=0))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("make")
    m.add_argument("out")
    m.add_argument("--demos", type=int, default=10)
    m.add_argument("--samples", type=int, default=400)
    m.add_argument("--markers", type=int, default=10)
    m.add_argument("--seed", type=int, default=0)
    p = sub.add_parser("peer")
    p.add_argument("demos")
    p.add_argument("--links", type=int, default=50)
    p.add_argument("--compare")
    args = ap.parse_args()
    make(args) if args.cmd == "make" else peer(args)


if __name__ == "__main__":
    main()
