#!/usr/bin/env python3
"""scikit-learn peer of crates/gmm-em/benches/em.rs.

Same data recipe (crates/gmm-em/benches/common.rs) and start (weights 1/K,
means c_k + 0.5, covariances 2 I), GaussianMixture(covariance_type="full"),
tol=0 and a fixed max_iter, single-threaded (env vars and threadpoolctl).
Per-iteration time = total fit time / iterations, CPU (process_time) and wall.

    python3 bench/peers/gmm_sklearn.py            # N = 1e6, D = 6, K = 10
    python3 bench/peers/gmm_sklearn.py --scaling  # N 1e4..1e6 and K 2..20
    python3 bench/peers/gmm_sklearn.py --json --n 100000 --iters 1 21

With --json (what `cargo xtask bench --compare` runs): one JSON line with the
time per iteration measured as `stiffness gmm fit` is, (t(B) - t(A)) / (B - A)
for fits of A and B iterations from the same start (setup cancels), wall and
CPU, and the data's checksum (sum and sum of squares, to check that both sides
fit the same rows).
"""
import os

for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[v] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
from sklearn.mixture import GaussianMixture  # noqa: E402

try:
    from threadpoolctl import threadpool_limits
except ImportError:  # pragma: no cover
    threadpool_limits = None

M64 = np.uint64(0xFFFFFFFFFFFFFFFF)


def splitmix64(x):
    with np.errstate(over="ignore"):
        z = x + np.uint64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        return z ^ (z >> np.uint64(31))


def uniform(x):
    return (splitmix64(x) >> np.uint64(11)).astype(np.float64) * (1.0 / float(1 << 53))


def center(k, j, kk):
    return 4.0 * np.sin(1.0 + k + 2.0 * j) * (k + 1.0) / kk * 3.0


def data(n, d, kk):
    r = np.arange(n, dtype=np.uint64)
    e = np.empty((n, d))
    for j in range(d):
        base = r * np.uint64(d * 4) + np.uint64(j * 4)
        s = sum(uniform(base + np.uint64(m)) for m in range(4))
        e[:, j] = (s - 2.0) * np.sqrt(3.0)
    k = (np.arange(n) % kk).astype(np.float64)
    x = np.empty((n, d))
    for i in range(d):
        v = center(k, i, kk)
        for j in range(i + 1):
            v = v + e[:, j] / (1.0 + i + j + k)
        x[:, i] = v
    return x


def time_fit(x, kk, iters):
    d = x.shape[1]
    means = np.array([[center(k, j, kk) + 0.5 for j in range(d)] for k in range(kk)])
    prec = np.array([np.eye(d) / 2.0 for _ in range(kk)])
    g = GaussianMixture(
        kk, covariance_type="full", tol=0.0, max_iter=iters, reg_covar=1e-6,
        weights_init=np.full(kk, 1.0 / kk), means_init=means, precisions_init=prec,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t, c = time.perf_counter(), time.process_time()
        g.fit(x)
        dt, dc = time.perf_counter() - t, time.process_time() - c
    return dt / g.n_iter_, dc / g.n_iter_


def fit_seconds(x, kk, iters):
    d = x.shape[1]
    means = np.array([[center(k, j, kk) + 0.5 for j in range(d)] for k in range(kk)])
    prec = np.array([np.eye(d) / 2.0 for _ in range(kk)])
    g = GaussianMixture(
        kk, covariance_type="full", tol=0.0, max_iter=iters, reg_covar=1e-6,
        weights_init=np.full(kk, 1.0 / kk), means_init=means, precisions_init=prec,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t, c = time.perf_counter(), time.process_time()
        g.fit(x)
        dt, dc = time.perf_counter() - t, time.process_time() - c
    assert g.n_iter_ == iters, (g.n_iter_, iters)
    return dt, dc


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scaling", action="store_true")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--k", type=int, default=10)
    ap.add_argument("--iters", type=int, nargs="+", default=[5])
    a = ap.parse_args()
    ctx = threadpool_limits(1) if threadpool_limits else None
    if a.json:
        lo, hi = a.iters if len(a.iters) == 2 else (1, a.iters[0])
        x = data(a.n, 6, a.k)
        w_lo, c_lo = fit_seconds(x, a.k, lo)
        w_hi, c_hi = fit_seconds(x, a.k, hi)
        print(json.dumps({
            "n": a.n, "k": a.k, "iters": [lo, hi],
            "sum": float(x.sum()), "sumsq": float((x * x).sum()),
            "ms_per_iter_wall": (w_hi - w_lo) / (hi - lo) * 1e3,
            "ms_per_iter_cpu": (c_hi - c_lo) / (hi - lo) * 1e3,
            "threadpoolctl": threadpool_limits is not None,
        }))
        return
    a.iters = a.iters[0]
    if a.scaling:
        for n in (10_000, 100_000, 1_000_000):
            w, c = time_fit(data(n, 6, 10), 10, a.iters)
            print(f"sklearn em_scaling/n_k10/{n}: {c * 1e3:.2f} ms/iter CPU, {w * 1e3:.2f} wall")
        x = data(100_000, 6, 20)
        for k in (2, 5, 10, 20):
            w, c = time_fit(x, k, a.iters)
            print(f"sklearn em_scaling/k_n1e5/{k}: {c * 1e3:.2f} ms/iter CPU, {w * 1e3:.2f} wall")
    else:
        x = data(1_000_000, 6, 10)
        w, c = time_fit(x, 10, a.iters)
        print(f"sklearn em n=1000000 d=6 k=10: {c * 1e3:.1f} ms/iter CPU, {w * 1e3:.1f} ms/iter wall")
    del ctx


if __name__ == "__main__":
    main()
