"""Riccati equations with SciPy's signatures, and finite-horizon LQR."""

from ._native import (
    finite_continuous,
    finite_discrete,
    solve_continuous_are,
    solve_discrete_are,
)

__all__ = [
    "solve_continuous_are",
    "solve_discrete_are",
    "finite_discrete",
    "finite_continuous",
]
