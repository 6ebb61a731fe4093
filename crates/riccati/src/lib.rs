//! # riccati: LQR gains in Rust, on faer
//!
//! Turns state weights into optimal feedback gains, as the method of PAPER.md
//! section 2.2 needs to turn the covariances retrieved by GMR into full
//! stiffness and damping matrices, and usable on its own by anyone who needs an
//! LQR:
//!
//! * **Eq. (5)**, the acceleration command `u_t = Kp_t (x̂_t − x_t) − Kv_t ẋ_t`:
//!   [`double_integrator::min_intervention_gains`] returns the `Kp_t`, `Kv_t`,
//!   the two blocks of the LQR gain `K_t = [Kp_t, Kv_t]` of a double integrator,
//!   over a finite horizon from a zero or a stationary terminal cost
//!   ([`double_integrator::Terminal`]) or over an infinite one.
//! * **Eq. (6)**, the finite-horizon cost with time-varying `Q_t`:
//!   [`finite_discrete`] (backward Riccati recursion) and [`finite_continuous`]
//!   (Riccati ODE `−Ṗ = AᵀP + PA − PBR⁻¹BᵀP + Q(t)` integrated backwards).
//! * **Eq. (7)**, the infinite-horizon cost at each t: the algebraic Riccati
//!   equations [`solve_care`] (`AᵀP + PA − PBR⁻¹BᵀP + Q = 0`) and [`solve_dare`]
//!   (`P = AᵀPA − AᵀPB(R + BᵀPB)⁻¹BᵀPA + Q`), by structured doubling (after a
//!   Cayley transform for CARE), a residual check and Newton refinement; for
//!   the double integrator with `R = r I` also the closed form
//!   `Kp = sqrtm(Σ⁻¹/r)`, `Kv = sqrtm(2 Kp)`.
//!
//! Every function validates its input and returns a [`RiccatiError`] naming
//! the matrix (and entry) at fault; nothing panics on input.
//!
//! ```
//! use faer::mat;
//! use riccati::{solve_care, double_integrator};
//!
//! // Scalar double integrator, Q = diag(4, 0), R = 1: Kp = 2, Kv = 2.
//! let (a, b) = double_integrator::continuous(1);
//! let q = mat![[4.0, 0.0], [0.0, 0.0]];
//! let r = mat![[1.0]];
//! let sol = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
//! assert!((sol.k[(0, 0)] - 2.0).abs() < 1e-12);
//! assert!((sol.k[(0, 1)] - 2.0).abs() < 1e-12);
//! assert!(sol.residual < 1e-12);
//!
//! use double_integrator::{GainSettings, Horizon, Terminal};
//! let sigma = vec![mat![[0.25]]; 3];
//! let settings = GainSettings { dt: 0.01, r: 1.0, horizon: Horizon::Infinite, terminal: Terminal::Zero };
//! let g = double_integrator::min_intervention_gains(&sigma, &settings).unwrap();
//! assert!((g.kp[0][(0, 0)] - 2.0).abs() < 1e-12);
//! ```

mod are;
mod diagnose;
pub mod double_integrator;
mod error;
mod finite;
mod kernels;
mod lyapunov;
mod sda;
mod validate;

pub use are::{AreSolution, REFINE_ABOVE, solve_care, solve_dare};
pub use error::RiccatiError;
pub use finite::{FiniteSolution, ODE_RTOL, finite_continuous, finite_discrete};
