//! Project tasks behind `cargo xtask`: the regression suite over the oracle
//! cases of `fixtures/oracle/` ([`cases`], a Rust port of
//! `check_contract.py`), benchmarks and the comparison with the Python peers
//! ([`bench`](mod@bench)), the CI sequence ([`tasks`]), the fuzz harness ([`fuzz`]),
//! the PNG renderings of every report figure ([`shots`]), the C library's
//! header, installation and C++ example ([`capi`]), the Python package's
//! build and test suite ([`python`]), the check that the separately built
//! members share the workspace's dependency features ([`features`]), and the
//! check that the repository names no document outside it ([`refs`]).
//!
//! ```no_run
//! use std::path::Path;
//! let results = xtask::cases::run_all(
//!     Path::new("target/release/stiffness"),
//!     Path::new("fixtures/oracle"),
//!     "gmr",
//! );
//! for r in &results {
//!     println!("{}", r.line());
//! }
//! ```

pub mod bench;
pub mod capi;
pub mod cases;
pub mod cbor;
pub mod check;
pub mod features;
pub mod fuzz;
pub mod model;
pub mod outputs;
pub mod python;
pub mod refs;
pub mod shots;
pub mod tasks;

#[cfg(test)]
mod tests;
