#!/usr/bin/env python3
"""SciPy / NumPy peers of the riccati benchmarks (docs/riccati.md).

Builds exactly the problems of crates/riccati/benches/riccati.rs (same
deterministic recipe, no random numbers) and times
scipy.linalg.solve_continuous_are / solve_discrete_are per call, and a NumPy
loop doing the finite-discrete recursion of docs/cli.md (n = 8, T = 1000).
Prints one JSON object: microseconds per call (best of 5 repeats of autorange;
with --quick, best of 2).

    python3 bench/peers/riccati_scipy.py [--quick]
"""
import json
import os
import sys
import timeit

# Single-threaded BLAS, like the Rust side (and immune to a loaded machine's
# thread oversubscription).
for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402
import scipy.linalg as sl  # noqa: E402


def u(k):
    x = np.abs(np.sin(np.asarray(k, dtype=float) * 12.9898 + 4.1414)) * 43758.5453
    return x - np.floor(x) - 0.5


def dense(n):
    m = n // 2
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = 2.0 * u(i * n + j)
    ib, jb = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    b = 2.0 * u(10_000 + ib * m + jb)
    c = 2.0 * u(20_000 + i * n + j)
    q = c.T @ c / n + 0.1 * np.eye(n)
    return a, b, q, np.eye(m)


def kms(d, rho):
    i, j = np.meshgrid(np.arange(d), np.arange(d), indexing="ij")
    return rho ** np.abs(i - j)


def di_weight(d, rho):
    q = np.zeros((2 * d, 2 * d))
    q[:d, :d] = np.linalg.inv(kms(d, rho))
    return q


def di_continuous(d):
    a = np.zeros((2 * d, 2 * d))
    a[:d, d:] = np.eye(d)
    b = np.zeros((2 * d, d))
    b[d:, :] = np.eye(d)
    return a, b


def di_discrete(d, dt):
    a = np.eye(2 * d)
    a[:d, d:] = dt * np.eye(d)
    b = np.zeros((2 * d, d))
    b[:d, :] = 0.5 * dt * dt * np.eye(d)
    b[d:, :] = dt * np.eye(d)
    return a, b


REPEATS = 2 if "--quick" in sys.argv else 5


def per_call_us(f):
    t = timeit.Timer(f)
    k, _ = t.autorange()
    return min(t.repeat(REPEATS, k)) / k * 1e6


def finite_discrete(a, b, r, qs):
    n = a.shape[0]
    p = np.zeros((n, n))
    ks = []
    for q in reversed(qs):
        btp = b.T @ p
        k = np.linalg.solve(r + btp @ b, btp @ a)
        p = q + a.T @ p @ (a - b @ k)
        p = 0.5 * (p + p.T)
        ks.append(k)
    return ks


def main():
    out = {}
    for d in (4, 6):
        a, b = di_continuous(d)
        q = di_weight(d, 0.5)
        r = 0.01 * np.eye(d)
        out[f"care_di_n{2 * d}"] = per_call_us(lambda: sl.solve_continuous_are(a, b, q, r))
        ad, bd = di_discrete(d, 0.01)
        out[f"dare_di_n{2 * d}"] = per_call_us(lambda: sl.solve_discrete_are(ad, bd, q, r))
    for n in (8, 12, 20):
        a, b, q, r = dense(n)
        out[f"care_dense_n{n}"] = per_call_us(lambda: sl.solve_continuous_are(a, b, q, r))
        ad = a / np.max(np.abs(np.linalg.eigvals(a)))
        out[f"dare_dense_n{n}"] = per_call_us(lambda: sl.solve_discrete_are(ad, b, q, r))
    d = 4
    a, b = di_discrete(d, 0.01)
    r = 0.01 * np.eye(d)
    qs = [di_weight(d, 0.3 + 0.4 * np.sin(t / 100.0)) for t in range(1000)]
    out["discrete_n8_T1000_numpy"] = per_call_us(lambda: finite_discrete(a, b, r, qs))
    print(json.dumps({k: round(v, 2) for k, v in out.items()}))


if __name__ == "__main__":
    main()
