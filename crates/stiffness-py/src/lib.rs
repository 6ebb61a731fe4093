//! The Python package `stiffness`, its native part `stiffness._native`:
//! the workspace crates under the names their Python users know.
//!
//! * `GaussianMixture` (gmm-em) with scikit-learn's constructor, methods
//!   and fitted attributes: the mixture density
//!   `P(ξ) = Σ_k π_k N(ξ | μ_k, Σ_k)` and its EM fit (section 2.1 of the
//!   paper), with scikit-learn's iteration semantics, so that from the same
//!   start both give the same parameters.
//! * `gmr.predict` (gmr): Gaussian mixture regression, eq. (1)-(4), the
//!   conditional of the outputs given the inputs moment-matched to one
//!   Gaussian, as the gmr package's `GMM.predict`.
//! * `riccati.solve_continuous_are` / `solve_discrete_are` (riccati) with
//!   SciPy's signatures, and the finite-horizon recursions (eq. 6-7).
//! * `learn` (stiffness-learn, stiffness-io): the command line's `stiffness
//!   learn` from a DEMOS.csv path or its columns, with its settings,
//!   defaults, ranges and words, giving the model it writes.
//! * `Model`, `load_model` (stiffness-learn): the learned gains in physical
//!   units (`Kp = D Kp_z D⁻¹`) at any (t, s), the GMR mean and spread, the
//!   model files of the command line both ways.
//!
//! Conventions: array arguments are float64 C-contiguous or converted once
//! (a real-valued array-like; complex or text is a `TypeError`); bad input
//! is a `ValueError` with the crates' words; a panic is a `RuntimeError`,
//! never a crash; long calls release the GIL, and `GaussianMixture.fit`
//! stops with `KeyboardInterrupt` on Ctrl-C.
//!
//! ```python
//! import numpy as np, stiffness
//! x = np.random.default_rng(0).normal(size=(1000, 3))
//! gm = stiffness.GaussianMixture(n_components=2, random_state=0).fit(x)
//! y = stiffness.gmr.predict(gm, x[:5, :1], inputs=[0])   # shape (5, 2)
//! p = stiffness.riccati.solve_continuous_are(
//!     [[0, 1], [0, 0]], [[0], [1]], np.eye(2), [[1.0]])
//! ```
//!
//! The Python layer (python/stiffness) arranges these into the modules
//! `stiffness`, `stiffness.gmr` and `stiffness.riccati`; docs/python.md of
//! the repository is the guide.

mod convert;
mod gmm;
mod interrupt;
mod learn;
mod lqr;
mod model;
mod regression;

use pyo3::prelude::*;

/// The native module; `import stiffness` is the way in.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<gmm::GaussianMixture>()?;
    m.add_class::<model::Model>()?;
    m.add_function(wrap_pyfunction!(learn::learn, m)?)?;
    m.add_function(wrap_pyfunction!(learn::learn_options, m)?)?;
    m.add_function(wrap_pyfunction!(model::load_model, m)?)?;
    m.add_function(wrap_pyfunction!(model::model_from_bytes, m)?)?;
    m.add_function(wrap_pyfunction!(regression::gmr_predict, m)?)?;
    m.add_function(wrap_pyfunction!(lqr::solve_continuous_are, m)?)?;
    m.add_function(wrap_pyfunction!(lqr::solve_discrete_are, m)?)?;
    m.add_function(wrap_pyfunction!(lqr::finite_discrete, m)?)?;
    m.add_function(wrap_pyfunction!(lqr::finite_continuous, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
