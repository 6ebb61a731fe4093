#!/usr/bin/env python3
"""Peer timing for surface-fit: degree-7 total-basis Legendre least squares of
1e5 scattered points with 4 value columns, by numpy.linalg.lstsq.

Times the same work as the Rust bench `polynomial_fit` (benches/surface.rs):
mapping the data's bounding box to [-1, 1]^2, building the Legendre design
(numpy.polynomial.legendre.legvander2d restricted to i + j <= 7: 36 terms),
solving by lstsq for all 4 columns at once, and the residual RMSE.

usage: python3 bench/peers/surface_numpy.py [--threads N] [--repeat R]
"""
import argparse
import os
import sys
import time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=0, help="BLAS threads (0 = library default)")
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--degree", type=int, default=7)
    a = ap.parse_args()
    if a.threads:
        for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ[v] = str(a.threads)
    import numpy as np
    from numpy.polynomial import legendre as L

    rng = np.random.default_rng(7)
    n, d = a.n, a.degree
    t = rng.uniform(0.0, 1.0, n)
    s = rng.uniform(0.0, 1.0, n)
    y = np.stack([np.sin(3 * t + k) * np.cos(2 * s - k) + 0.01 * rng.standard_normal(n)
                  for k in range(4)], axis=1)
    keep = np.array([i * (d + 1) + j for i in range(d + 1) for j in range(d + 1) if i + j <= d])

    def fit():
        u = 2 * (t - t.min()) / (t.max() - t.min()) - 1
        v = 2 * (s - s.min()) / (s.max() - s.min()) - 1
        A = L.legvander2d(u, v, [d, d])[:, keep]
        c, *_ = np.linalg.lstsq(A, y, rcond=None)
        r = y - A @ c
        return c, np.sqrt((r * r).mean(axis=0))

    def solve_only(A):
        return np.linalg.lstsq(A, y, rcond=None)[0]

    fit()
    times = []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        fit()
        times.append(time.perf_counter() - t0)
    u = 2 * (t - t.min()) / (t.max() - t.min()) - 1
    v = 2 * (s - s.min()) / (s.max() - s.min()) - 1
    A = L.legvander2d(u, v, [d, d])[:, keep]
    st = []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        solve_only(A)
        st.append(time.perf_counter() - t0)
    times.sort()
    st.sort()
    print(f"numpy {np.__version__}, n={n}, degree={d}, terms={len(keep)}, 4 columns, "
          f"threads={a.threads or 'default'}")
    print(f"full fit (design + lstsq + rmse): median {1e3 * times[len(times) // 2]:.2f} ms, "
          f"min {1e3 * times[0]:.2f} ms")
    print(f"lstsq alone:                       median {1e3 * st[len(st) // 2]:.2f} ms, "
          f"min {1e3 * st[0]:.2f} ms")


if __name__ == "__main__":
    sys.exit(main())
