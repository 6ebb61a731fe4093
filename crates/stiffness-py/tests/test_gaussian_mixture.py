"""stiffness.GaussianMixture against scikit-learn's, from the same start."""

import warnings

import numpy as np
import pytest
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import GaussianMixture as SkGaussianMixture

import stiffness


def blobs(rng, n=3000, d=3, k=3, spread=4.0):
    centres = rng.normal(scale=spread, size=(k, d))
    labels = rng.integers(0, k, size=n)
    a = rng.normal(size=(k, d, d)) * 0.4 + np.eye(d)
    return centres[labels] + np.einsum("nij,nj->ni", a[labels], rng.normal(size=(n, d)))


def start(rng, x, k):
    """A deliberately rough start: random rows, the data covariance."""
    means = x[rng.choice(len(x), size=k, replace=False)]
    prec = np.linalg.inv(np.cov(x.T) + 0.1 * np.eye(x.shape[1]))
    return np.full(k, 1.0 / k), means, np.stack([prec] * k)


@pytest.mark.parametrize("d,k,tol,max_iter", [(2, 2, 1e-3, 100), (3, 3, 0.0, 25), (6, 4, 1e-6, 200)])
def test_same_start_same_fit(rng, d, k, tol, max_iter):
    x = blobs(rng, d=d, k=k)
    w0, m0, p0 = start(rng, x, k)
    kw = dict(n_components=k, tol=tol, max_iter=max_iter, reg_covar=1e-6,
              weights_init=w0, means_init=m0, precisions_init=p0)
    ours = stiffness.GaussianMixture(**kw).fit(x)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        ref = SkGaussianMixture(covariance_type="full", **kw).fit(x)
    assert ours.n_iter_ == ref.n_iter_
    assert ours.converged_ == ref.converged_
    assert ours.lower_bound_ == pytest.approx(ref.lower_bound_, abs=1e-10, rel=1e-10)
    np.testing.assert_allclose(ours.weights_, ref.weights_, rtol=0, atol=1e-10)
    np.testing.assert_allclose(ours.means_, ref.means_, rtol=0, atol=1e-10)
    np.testing.assert_allclose(ours.covariances_, ref.covariances_, rtol=0, atol=1e-10)
    np.testing.assert_allclose(ours.precisions_, ref.precisions_, rtol=1e-9, atol=1e-9)
    # The same parameters give the same densities, posteriors and criteria.
    np.testing.assert_allclose(ours.score_samples(x), ref.score_samples(x), rtol=0, atol=1e-9)
    assert ours.score(x) == pytest.approx(ref.score(x), abs=1e-10)
    np.testing.assert_allclose(ours.predict_proba(x), ref.predict_proba(x), rtol=0, atol=1e-9)
    assert (ours.predict(x) == ref.predict(x)).mean() > 0.999
    assert ours.bic(x) == pytest.approx(ref.bic(x), rel=1e-10)
    assert ours.aic(x) == pytest.approx(ref.aic(x), rel=1e-10)


def test_kmeans_start_as_good_as_sklearn(rng):
    x = blobs(rng, n=4000, d=2, k=4, spread=6.0)
    ours = stiffness.GaussianMixture(n_components=4, n_init=3, random_state=1).fit(x)
    ref = SkGaussianMixture(n_components=4, n_init=3, random_state=1).fit(x)
    assert ours.converged_
    assert ours.score(x) > ref.score(x) - 0.02
    assert ours.weights_.sum() == pytest.approx(1.0)


def test_deterministic_and_attributes(rng):
    x = blobs(rng, n=500, d=2, k=2)
    a = stiffness.GaussianMixture(2, random_state=7).fit(x)
    b = stiffness.GaussianMixture(2, random_state=7).fit(x)
    np.testing.assert_array_equal(a.means_, b.means_)
    assert a.means_.shape == (2, 2) and a.covariances_.shape == (2, 2, 2)
    assert a.weights_.dtype == np.float64 and a.n_features_in_ == 2
    assert a.predict(x).dtype == np.int64
    assert a.get_params()["n_components"] == 2
    labels = stiffness.GaussianMixture(2, random_state=7).fit_predict(x)
    np.testing.assert_array_equal(labels, a.predict(x))


def test_sample(rng):
    x = blobs(rng, n=2000, d=2, k=2, spread=10.0)
    g = stiffness.GaussianMixture(2, random_state=0).fit(x)
    xs, ys = g.sample(5000)
    assert xs.shape == (5000, 2) and ys.shape == (5000,)
    for c in range(2):
        np.testing.assert_allclose(xs[ys == c].mean(axis=0), g.means_[c], atol=0.15)
    xs2, _ = g.sample(5000)
    assert not np.array_equal(xs, xs2)  # one stream, continued


def test_conversion_of_inputs():
    x = np.arange(40, dtype=np.int32).reshape(20, 2) % 7
    g = stiffness.GaussianMixture(1).fit(x)  # integers converted, not refused
    np.testing.assert_allclose(g.means_[0], x.mean(axis=0))
    fortran = np.asfortranarray(np.random.default_rng(1).normal(size=(50, 3)))
    a = stiffness.GaussianMixture(1).fit(fortran).means_
    b = stiffness.GaussianMixture(1).fit(np.ascontiguousarray(fortran)).means_
    np.testing.assert_array_equal(a, b)
    g.score_samples(x.tolist())  # nested lists


BAD_CONSTRUCT = [
    (dict(n_components=0), ValueError, "n_components"),
    (dict(covariance_type="diag"), ValueError, "covariance_type"),
    (dict(tol=-1.0), ValueError, "tol"),
    (dict(tol=float("nan")), ValueError, "tol"),
    (dict(reg_covar=-1e-3), ValueError, "reg_covar"),
    (dict(max_iter=0), ValueError, "max_iter"),
    (dict(n_init=0), ValueError, "n_init"),
    (dict(init_params="random"), ValueError, "init_params"),
    (dict(means_init=[[0.0]]), ValueError, "weights_init"),
    (dict(n_components=-1), ValueError, "n_components"),
    (dict(random_state=-3), ValueError, "random_state"),
    (dict(random_state="seed"), TypeError, "random_state|int"),
]


@pytest.mark.parametrize("kw,exc,word", BAD_CONSTRUCT)
def test_bad_constructor_arguments(kw, exc, word):
    with pytest.raises(exc, match=word):
        stiffness.GaussianMixture(**kw)


def test_bad_fit_and_predict_inputs():
    x = np.random.default_rng(0).normal(size=(30, 2))
    g = stiffness.GaussianMixture(2)
    with pytest.raises(AttributeError, match="not fitted"):
        g.means_
    with pytest.raises(AttributeError, match="not fitted"):
        g.predict(x)
    bad = x.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match=r"X\[3, 1\] is not a finite"):
        g.fit(bad)
    with pytest.raises(ValueError, match="2-D"):
        g.fit(x[:, 0])
    with pytest.raises(ValueError, match="at least one row"):
        g.fit(np.zeros((0, 2)))
    with pytest.raises(TypeError, match="real numbers"):
        g.fit(x.astype(complex))
    with pytest.raises(TypeError, match="real numbers"):
        g.fit([["a", "b"], ["c", "d"]])
    with pytest.raises(ValueError, match="exceeds the 1 rows"):
        g.fit(x[:1])
    g.fit(x)
    with pytest.raises(ValueError, match="3 features"):
        g.predict(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="n_samples"):
        g.sample(0)
    w = np.array([0.5, 0.5])
    m = np.zeros((2, 2))
    p = np.stack([np.eye(2)] * 2)
    with pytest.raises(ValueError, match="weights_init has shape"):
        stiffness.GaussianMixture(2, weights_init=w[:1], means_init=m, precisions_init=p).fit(x)
    with pytest.raises(ValueError, match="means_init has shape"):
        stiffness.GaussianMixture(2, weights_init=w, means_init=m[:, :1], precisions_init=p).fit(x)
    with pytest.raises(ValueError, match="precisions_init\\[1\\] is not symmetric positive definite"):
        stiffness.GaussianMixture(2, weights_init=w, means_init=m,
                                  precisions_init=np.stack([np.eye(2), -np.eye(2)])).fit(x)
    with pytest.raises(ValueError, match="weights"):
        stiffness.GaussianMixture(2, weights_init=[0.9, 0.9], means_init=m, precisions_init=p).fit(x)
    with pytest.raises(ValueError, match="collapsed"):
        stiffness.GaussianMixture(2, reg_covar=0.0).fit(np.ones((10, 2)))
