#!/usr/bin/env python3
"""Peer timings for `gmr` (crates/gmr/benches/gmr.rs): the same problem sizes
in Python.

- numpy, vectorised over queries: 1e6 queries, K = 10, I = 2, O = 4, the
  conditional moments computed as crates/gmr does (log-sum-exp, centred form);
- numpy, one query at a time (K = 10, I = 2, O = 4), per-query time;
- the `gmr` pip package (`pip install gmr`), if installed: GMM.condition +
  predict per query, and its vectorised GMM.predict for the batch (means only).

usage: python3 bench/peers/gmr_python.py [--n 1000000]
       python3 bench/peers/gmr_python.py --json --model M.json --query Q.csv

With --json (what `cargo xtask bench --compare` runs): the mixture and the
queries are read from the files (those `stiffness gmr` is timed on; inputs 0
and 1) and one JSON line gives the vectorised numpy time per query and the
one-query-at-a-time time, single-threaded.
"""
import argparse
import json
import os
import time

# Single-threaded BLAS, like the Rust side.
for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402


def random_mixture(k, d, rng):
    means = rng.uniform(-3, 3, size=(k, d))
    covs = []
    for _ in range(k):
        b = rng.uniform(-1, 1, size=(d, d))
        covs.append(b @ b.T + 0.2 * np.eye(d))
    return np.full(k, 1.0 / k), means, np.array(covs)


def prepare(w, means, covs, inp):
    d = means.shape[1]
    out = [j for j in range(d) if j not in inp]
    si = covs[:, inp][:, :, inp]
    soi = covs[:, out][:, :, inp]
    so = covs[:, out][:, :, out]
    L = np.linalg.cholesky(si)
    Linv = np.linalg.inv(L)
    gain = soi @ np.linalg.inv(si)  # K x O x I
    shat = so - gain @ np.transpose(soi, (0, 2, 1))
    lognorm = np.log(w) - np.log(np.diagonal(L, axis1=1, axis2=2)).sum(1) - 0.5 * len(inp) * np.log(2 * np.pi)
    return dict(mi=means[:, inp], mo=means[:, out], Linv=Linv, gain=gain, shat=shat, lognorm=lognorm)


def predict_batch(p, x):
    diff = x[:, None, :] - p["mi"][None, :, :]                  # n K I
    z = np.einsum("kab,nkb->nka", p["Linv"], diff)
    lw = p["lognorm"][None, :] - 0.5 * (z * z).sum(-1)          # n K
    lw -= lw.max(1, keepdims=True)
    h = np.exp(lw)
    h /= h.sum(1, keepdims=True)
    mu = p["mo"][None] + np.einsum("koi,nki->nko", p["gain"], diff)  # n K O
    mean = (h[:, :, None] * mu).sum(1)
    dm = mu - mean[:, None, :]
    cov = np.einsum("nk,kab->nab", h, p["shat"]) + np.einsum("nk,nka,nkb->nab", h, dm, dm)
    return mean, cov


def from_files(model, query):
    with open(model) as f:
        m = json.load(f)
    w, means, covs = np.array(m["weights"]), np.array(m["means"]), np.array(m["covariances"])
    x = np.loadtxt(query, delimiter=",", skiprows=1, ndmin=2)
    return w, means, covs, x


def json_main(a):
    w, means, covs, x = from_files(a.model, a.query)
    p = prepare(w, means, covs, [0, 1])
    n = x.shape[0]
    t = time.perf_counter()
    for lo in range(0, n, 100_000):
        predict_batch(p, x[lo:lo + 100_000])
    batch = (time.perf_counter() - t) / n
    m = min(n, 2000)
    t = time.perf_counter()
    for i in range(m):
        predict_batch(p, x[i:i + 1])
    single = (time.perf_counter() - t) / m
    print(json.dumps({"queries": n, "batch_ns_per_query": batch * 1e9,
                      "single_ns_per_query": single * 1e9}))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--model")
    ap.add_argument("--query")
    a = ap.parse_args()
    if a.json:
        json_main(a)
        return
    rng = np.random.default_rng(7)
    w, means, covs = random_mixture(10, 6, rng)
    inp = [0, 1]
    p = prepare(w, means, covs, inp)
    x = rng.uniform(-4, 4, size=(a.n, 2))

    t = time.perf_counter()
    for lo in range(0, a.n, 100_000):  # chunks keep the n x K x O x O temporaries small
        predict_batch(p, x[lo:lo + 100_000])
    dt = time.perf_counter() - t
    print("numpy vectorised, %d queries: %.3f s (%.0f ns/query)" % (a.n, dt, dt / a.n * 1e9))

    m = 2000
    t = time.perf_counter()
    for i in range(m):
        predict_batch(p, x[i:i + 1])
    dt = time.perf_counter() - t
    print("numpy one query at a time: %.1f us/query" % (dt / m * 1e6))

    try:
        from gmr import GMM
    except ImportError:
        print("gmr pip package not installed (pip install gmr): skipped")
        return
    g = GMM(n_components=10, priors=w, means=means, covariances=covs)
    m = 300
    t = time.perf_counter()
    for i in range(m):
        c = g.condition(inp, x[i])
        c.to_mvn()  # moment-matched Gaussian
    dt = time.perf_counter() - t
    print("gmr package condition(...).to_mvn() per query: %.1f us/query" % (dt / m * 1e6))
    n = min(a.n, 200_000)
    t = time.perf_counter()
    g.predict(np.array(inp), x[:n])
    dt = time.perf_counter() - t
    print("gmr package predict (means only), %d queries: %.3f s (%.0f ns/query)" % (n, dt, dt / n * 1e9))


if __name__ == "__main__":
    main()
