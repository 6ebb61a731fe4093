"""stiffness.riccati against SciPy's solvers."""

import numpy as np
import pytest
import scipy.linalg as sla

import stiffness


def system(rng, n, m):
    a = rng.normal(size=(n, n))
    b = rng.normal(size=(n, m))
    c = rng.normal(size=(n, n))
    q = c @ c.T + 0.1 * np.eye(n)
    e = rng.normal(size=(m, m))
    r = e @ e.T + np.eye(m)
    return a, b, q, r


@pytest.mark.parametrize("n,m", [(1, 1), (2, 1), (4, 2), (8, 3), (12, 4)])
def test_care_matches_scipy(rng, n, m):
    a, b, q, r = system(rng, n, m)
    ours = stiffness.riccati.solve_continuous_are(a, b, q, r)
    ref = sla.solve_continuous_are(a, b, q, r)
    np.testing.assert_allclose(ours, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())
    res = a.T @ ours + ours @ a - ours @ b @ np.linalg.solve(r, b.T @ ours) + q
    assert np.abs(res).max() < 1e-8 * np.abs(ours).max()


@pytest.mark.parametrize("n,m", [(1, 1), (2, 1), (4, 2), (8, 3)])
def test_dare_matches_scipy(rng, n, m):
    a, b, q, r = system(rng, n, m)
    a = a / (np.abs(np.linalg.eigvals(a)).max()) * 1.2  # some unstable modes
    ours = stiffness.riccati.solve_discrete_are(a, b, q, r)
    ref = sla.solve_discrete_are(a, b, q, r)
    np.testing.assert_allclose(ours, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())


def test_scalars_and_double_integrator():
    p = stiffness.riccati.solve_continuous_are(0.0, 1.0, 2.0, 0.5)
    np.testing.assert_allclose(p, sla.solve_continuous_are(0.0, 1.0, 2.0, 0.5))
    a = [[0, 1], [0, 0]]
    b = [[0], [1]]
    np.testing.assert_allclose(
        stiffness.riccati.solve_continuous_are(a, b, np.eye(2), [[1]]),
        sla.solve_continuous_are(np.array(a, float), np.array(b, float), np.eye(2), np.eye(1)),
        rtol=1e-10,
    )


def test_finite_discrete_converges_to_dare(rng):
    a, b, q, r = system(rng, 3, 1)
    a = a / np.abs(np.linalg.eigvals(a)).max() * 0.9
    p, k = stiffness.riccati.finite_discrete(a, b, r, np.stack([q] * 300))
    assert p.shape == (301, 3, 3) and k.shape == (300, 1, 3)
    np.testing.assert_allclose(p[0], sla.solve_discrete_are(a, b, q, r), rtol=1e-8)
    np.testing.assert_array_equal(p[-1], np.zeros((3, 3)))
    # One step by hand: P_t = Q + A'P A - A'P B (R + B'P B)^-1 B'P A.
    pn = p[5]
    step = q + a.T @ pn @ a - a.T @ pn @ b @ np.linalg.solve(r + b.T @ pn @ b, b.T @ pn @ a)
    np.testing.assert_allclose(p[4], step, rtol=1e-10)


def test_finite_continuous_approaches_care():
    a = np.array([[0.0, 1.0], [0.0, 0.0]])
    b = np.array([[0.0], [1.0]])
    q = np.eye(2)
    r = np.eye(1)
    p, k = stiffness.riccati.finite_continuous(a, b, r, np.stack([q] * 200), 0.1)
    assert p.shape == (200, 2, 2) and k.shape == (200, 1, 2)
    np.testing.assert_allclose(p[0], sla.solve_continuous_are(a, b, q, r), rtol=1e-5)


def test_bad_inputs():
    a, b, q, r = np.eye(2), np.ones((2, 1)), np.eye(2), np.eye(1)
    care = stiffness.riccati.solve_continuous_are
    with pytest.raises(ValueError, match="B is 3x1"):
        care(a, np.ones((3, 1)), q, r)
    with pytest.raises(ValueError, match=r"Q\[0\]\[1\] is not a finite"):
        care(a, b, [[1, np.nan], [0, 1]], r)
    with pytest.raises(ValueError, match="Q is not symmetric"):
        care(a, b, [[1, 1], [0, 1]], r)
    with pytest.raises(ValueError, match="R is not positive definite"):
        care(a, b, q, -r)
    with pytest.raises(ValueError, match="not stabilisable"):
        care(np.eye(2), np.array([[1.0], [0.0]]), q, r)
    with pytest.raises(ValueError, match="e \\(a descriptor matrix\\) is not supported"):
        care(a, b, q, r, e=np.eye(2))
    with pytest.raises(ValueError, match="s \\(a cross term\\)"):
        stiffness.riccati.solve_discrete_are(a, b, q, r, s=np.ones((2, 1)))
    with pytest.raises(ValueError, match="matrix"):
        care(np.zeros((2, 2, 2)), b, q, r)
    with pytest.raises(TypeError, match="real numbers"):
        care(a.astype(complex), b, q, r)
    with pytest.raises(ValueError, match="dt"):
        stiffness.riccati.finite_continuous(a, b, r, np.stack([q] * 3), 0.0)
    with pytest.raises(ValueError, match="Q_seq"):
        stiffness.riccati.finite_discrete(a, b, r, q)
