#!/usr/bin/env python3
"""Peer timings for `gmr` (crates/gmr/benches/gmr.rs): the same problem sizes
in Python.

- numpy, vectorised over queries: 1e6 queries, K = 10, I = 2, O = 4, the
  conditional moments computed as crates/gmr does (log-sum-exp, centred form);
- numpy, one query at a time (K = 10, I = 2, O = 4), per-query time;
- the `gmr` pip package (`pip install gmr`), if installed: GMM.condition +
  predict per query, and its vectorised GMM.predict for the batch (means only).

usage: python3 bench/peers/gmr_python.py [--n 1000000]
"""
import argparse
import time

import numpy as np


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


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1_000_000)
    a = ap.parse_args()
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
