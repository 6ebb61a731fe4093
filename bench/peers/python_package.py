#!/usr/bin/env python3
"""The Python package `stiffness` against its peers, from Python, in one run.

    python bench/peers/python_package.py [--model out/model.cbor] [--runs 5] [--json]

Rows (each measured --runs times, ours then the peer's, A B A B, medians and
the median of the per-run ratios):

* gmm_fit_per_iter: GaussianMixture.fit, N = 1e5, D = 6, K = 10, one thread
  (RAYON_NUM_THREADS=1 and single-threaded BLAS, set here before any import),
  the same start for both (bench/peers/gmm_sklearn.py's data and start), time
  per iteration = (t(B) - t(A)) / (B - A) so that setup cancels;
* gains_at: Model.gains_at(t, s) per call (needs --model);
* gains_1e5: Model.gains over 1e5 points (needs --model).

Needs the wheel installed (`cargo xtask python --release --keep-venv` builds
and installs one into target/python/venv) and scikit-learn.
"""
import os

for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "RAYON_NUM_THREADS"):
    os.environ[v] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
from sklearn.mixture import GaussianMixture as SkGaussianMixture  # noqa: E402

import stiffness  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gmm_sklearn import center, data  # noqa: E402


def start(kk, d):
    means = np.array([[center(k, j, kk) + 0.5 for j in range(d)] for k in range(kk)])
    prec = np.array([np.eye(d) / 2.0 for _ in range(kk)])
    return dict(weights_init=np.full(kk, 1.0 / kk), means_init=means, precisions_init=prec)


def fit_seconds(cls, x, kk, iters):
    g = cls(kk, tol=0.0, max_iter=iters, reg_covar=1e-6, **start(kk, x.shape[1]))
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        g.fit(x)
    return time.perf_counter() - t0


def per_iter(cls, x, kk, a, b):
    return (fit_seconds(cls, x, kk, b) - fit_seconds(cls, x, kk, a)) / (b - a)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rows = {}
    x = data(100_000, 6, 10)
    ours, peer = [], []
    for _ in range(args.runs):
        ours.append(per_iter(stiffness.GaussianMixture, x, 10, 1, 11))
        peer.append(per_iter(SkGaussianMixture, x, 10, 1, 6))
    ratios = [p / o for o, p in zip(ours, peer)]
    rows["gmm_fit_per_iter"] = dict(ours_s=statistics.median(ours), sklearn_s=statistics.median(peer),
                                    ratio=statistics.median(ratios), target=">= 20")
    if args.model:
        m = stiffness.load_model(args.model)
        calls = 200_000
        per_call = []
        for _ in range(args.runs):
            t0 = time.perf_counter()
            for _ in range(calls):
                m.gains_at(0.37, 0.81)
            per_call.append((time.perf_counter() - t0) / calls)
        rows["gains_at"] = dict(ours_s=statistics.median(per_call), target="<= 1.5e-6")
        rng = np.random.default_rng(0)
        t, s = rng.uniform(size=100_000), rng.uniform(size=100_000)
        batch = []
        for _ in range(args.runs):
            t0 = time.perf_counter()
            m.gains(t, s)
            batch.append(time.perf_counter() - t0)
        rows["gains_1e5"] = dict(ours_s=statistics.median(batch), target="<= 0.020")
    if args.json:
        print(json.dumps(rows))
    else:
        for k, v in rows.items():
            print(k, v)


if __name__ == "__main__":
    main()
