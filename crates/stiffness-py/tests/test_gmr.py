"""stiffness.gmr.predict against the gmr package's GMM.predict."""

import numpy as np
import pytest
from gmr import GMM

import stiffness


def random_mixture(rng, k, d):
    a = rng.normal(size=(k, d, d))
    covs = a @ np.transpose(a, (0, 2, 1)) + 0.5 * np.eye(d)
    w = rng.uniform(0.5, 1.5, size=k)
    return w / w.sum(), rng.normal(scale=2.0, size=(k, d)), covs


def reference(w, m, c, inputs, x):
    """gmr's prediction and the covariance of its conditional mixture, moment-matched."""
    g = GMM(n_components=len(w), priors=w, means=m, covariances=c)
    mean = g.predict(np.array(inputs), x)
    covs = []
    for row in x:
        cond = g.condition(np.array(inputs), row)
        mu = cond.priors @ cond.means
        second = np.einsum("k,kij->ij", cond.priors, cond.covariances + np.einsum("ki,kj->kij", cond.means, cond.means))
        covs.append(second - np.outer(mu, mu))
    return mean, np.array(covs)


@pytest.mark.parametrize("k,d,inputs", [(3, 3, [0]), (4, 5, [1, 3]), (2, 4, [2, 0]), (6, 6, [0, 1])])
def test_matches_gmr(rng, k, d, inputs):
    w, m, c = random_mixture(rng, k, d)
    x = rng.normal(scale=2.0, size=(200, len(inputs)))
    ours = stiffness.gmr.predict((_Mix(w, m, c)), x, inputs)
    ours_mean, ours_cov = stiffness.gmr.predict(_Mix(w, m, c), x, inputs, return_cov=True)
    ref_mean, ref_cov = reference(w, m, c, inputs, x)
    np.testing.assert_allclose(ours, ref_mean, rtol=1e-9, atol=1e-10)
    np.testing.assert_array_equal(ours, ours_mean)
    np.testing.assert_allclose(ours_cov, ref_cov, rtol=1e-8, atol=1e-9)


class _Mix:
    """An object with gmr's attribute names."""

    def __init__(self, w, m, c):
        self.priors, self.means, self.covariances = w, m, c


def test_accepts_gmr_and_fitted_models(rng):
    w, m, c = random_mixture(rng, 3, 3)
    g = GMM(n_components=3, priors=w, means=m, covariances=c)
    x = rng.normal(size=(20, 1))
    np.testing.assert_allclose(stiffness.gmr.predict(g, x, [0]), g.predict(np.array([0]), x), rtol=1e-9, atol=1e-10)
    data = g.sample(3000)
    gm = stiffness.GaussianMixture(3, random_state=0).fit(data)
    out = stiffness.gmr.predict(gm, x, [0])
    ref = GMM(3, priors=gm.weights_, means=gm.means_, covariances=gm.covariances_).predict(np.array([0]), x)
    np.testing.assert_allclose(out, ref, rtol=1e-9, atol=1e-10)


def test_bad_inputs(rng):
    w, m, c = random_mixture(rng, 2, 3)
    mix = _Mix(w, m, c)
    x = np.zeros((4, 1))
    with pytest.raises(ValueError, match="in \\[0, 3\\)"):
        stiffness.gmr.predict(mix, x, [3])
    with pytest.raises(ValueError, match="in \\[0, 3\\)"):
        stiffness.gmr.predict(mix, x, [-1])
    with pytest.raises(ValueError, match="repeated|twice"):
        stiffness.gmr.predict(mix, np.zeros((4, 2)), [0, 0])
    with pytest.raises(ValueError, match="2 columns"):
        stiffness.gmr.predict(mix, np.zeros((4, 2)), [0])
    with pytest.raises(ValueError):
        stiffness.gmr.predict(mix, np.zeros((4, 3)), [0, 1, 2])
    with pytest.raises(ValueError, match="finite"):
        stiffness.gmr.predict(mix, np.array([[np.inf]]), [0])
    with pytest.raises(TypeError, match="fitted stiffness.GaussianMixture"):
        stiffness.gmr.predict(object(), x, [0])
    with pytest.raises(AttributeError, match="not fitted"):
        stiffness.gmr.predict(stiffness.GaussianMixture(2), x, [0])
    with pytest.raises(ValueError, match="not positive definite|not symmetric"):
        stiffness.gmr.predict(_Mix(w, m, -c), x, [0])
