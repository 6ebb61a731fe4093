//! The number of worker threads a front end may ask for (`--threads`, the
//! Python keyword `threads`): 1 to [`THREADS_PER_CORE`] x the available
//! cores, at most [`MAX_THREADS`].
//!
//! ```
//! use stiffness_io::naming::Naming;
//! use stiffness_io::threads::{check_threads, max_threads};
//!
//! assert_eq!(check_threads(1, Naming::Cli), Ok(1));
//! assert!(check_threads(max_threads() + 1, Naming::Cli).is_err());
//! let e = check_threads(0, Naming::Python).unwrap_err();
//! assert!(e.message().starts_with("threads 0 is out of range"));
//! ```

use crate::naming::Naming;
use crate::{Error, Result};

/// Largest thread count as a multiple of the available parallelism.
pub const THREADS_PER_CORE: usize = 8;
/// Largest thread count on any machine.
pub const MAX_THREADS: usize = 1024;

/// The largest thread count on this machine: [`THREADS_PER_CORE`] x the
/// available parallelism, at most [`MAX_THREADS`].
pub fn max_threads() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    cores.saturating_mul(THREADS_PER_CORE).min(MAX_THREADS)
}

/// Checks a thread count: 1 to [`max_threads`], otherwise bad input naming
/// the option as `naming` does.
pub fn check_threads(n: usize, naming: Naming) -> Result<usize> {
    let max = max_threads();
    if (1..=max).contains(&n) {
        Ok(n)
    } else {
        Err(Error::input(format!(
            "{} {n} is out of range: must be an integer from 1 to {max} \
             ({THREADS_PER_CORE} x the {} available cores, at most {MAX_THREADS})",
            naming.option("threads"),
            std::thread::available_parallelism().map_or(1, |c| c.get())
        )))
    }
}
