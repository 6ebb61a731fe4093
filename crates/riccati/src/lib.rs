#![doc = include_str!("../README.md")]
//!
//! ## API
//!
//! * [`solve_care`], [`solve_dare`]: the stabilising solution of the
//!   algebraic equation as an [`AreSolution`] (P, K, relative residual).
//! * [`finite_discrete`], [`finite_continuous`]: finite-horizon LQR over a
//!   sequence of Q_t from a terminal cost, as a [`FiniteSolution`] (P_t, K_t).
//! * [`double_integrator`]: the system matrices of a d-dimensional double
//!   integrator and [`double_integrator::min_intervention_gains`], the
//!   stiffness and damping gains of eq. (5) from a sequence of covariances.
//! * Every failure is a [`RiccatiError`] naming the matrix, entry or
//!   parameter at fault.

#![deny(missing_docs)]

mod are;
mod diagnose;
pub mod double_integrator;
mod error;
mod finite;
mod finite_fixed;
mod kernels;
mod lyapunov;
mod sda;
mod validate;

pub use are::{AreSolution, REFINE_ABOVE, solve_care, solve_dare};
pub use error::RiccatiError;
pub use finite::{FiniteSolution, ODE_RTOL, finite_continuous, finite_discrete};
