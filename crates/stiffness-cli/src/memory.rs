//! The memory limit of this process and each command's memory estimate
//! (docs/limits.md); the estimates and the limit's words are stiffness-io's
//! ([`stiffness_io::memory`], re-exported here), shared with the Python
//! package.
//!
//! Before any work, a command estimates the memory its sizes need (grid,
//! links, samples, components, queries x outputs, ...) with the function of
//! this module named after it, and [`check`] turns an estimate above the
//! limit into bad input (exit status 2) naming the options that set the size,
//! the estimate and the limit. Input files are checked the same way before
//! they are read ([`check_input_file`]).
//!
//! The limit is `--max-memory SIZE` when given, otherwise [`DEFAULT_FRACTION`]
//! of the machine's physical memory (the smaller of `/proc/meminfo`'s
//! MemTotal and a cgroup memory limit), or [`FALLBACK_LIMIT`] when neither can
//! be read.
//!
//! The estimates are upper bounds of the peak resident memory of the largest
//! arrays and of the output text, measured against the release binary's peak
//! RSS (docs/limits.md has the measurements); they are not exact, only good
//! enough that a run the machine cannot hold is refused instead of aborted.
//!
//! ```
//! use stiffness_cli::memory::{format_bytes, parse_size};
//!
//! assert_eq!(parse_size("4G"), Ok(4 << 30));
//! assert_eq!(parse_size("512M"), Ok(512 << 20));
//! assert!(parse_size("12").is_err()); // below 1M
//! assert_eq!(format_bytes(1.5 * (1u64 << 30) as f64), "1.5 GiB");
//! ```

use std::path::Path;
use std::sync::Mutex;

pub use stiffness_io::memory::*;
use stiffness_io::naming::Naming;

use crate::CliError;

static LIMIT: Mutex<Option<Limit>> = Mutex::new(None);

/// Serialises the unit tests that change the process-wide limit.
#[cfg(test)]
pub(crate) static TEST_LOCK: Mutex<()> = Mutex::new(());

/// Sets the limit for this process: `--max-memory` when given, otherwise the
/// machine's default.
pub fn set_limit(option: Option<u64>) -> Result<(), CliError> {
    let limit = match option {
        Some(bytes) => Limit::given(bytes, Naming::Cli)?,
        None => Limit::default_for_machine(),
    };
    *LIMIT.lock().unwrap_or_else(|p| p.into_inner()) = Some(limit);
    Ok(())
}

/// The limit in force (the machine's default when none was set).
pub fn limit() -> Limit {
    let mut guard = LIMIT.lock().unwrap_or_else(|p| p.into_inner());
    *guard.get_or_insert_with(Limit::default_for_machine)
}

/// Refuses a run whose estimated memory `bytes` (plus [`BASE`]) exceeds the
/// limit; `sizes` names the options (and data sizes) that set it, e.g.
/// `"--grid-t 100000 with --links 20 and 3 demos"`.
pub fn check(sizes: &str, bytes: f64) -> Result<(), CliError> {
    Ok(limit().check(sizes, bytes, Naming::Cli)?)
}

/// Refuses to read an input file whose in-memory form would exceed the limit:
/// `factor` bytes of memory per byte of file (a bound for the parser's needs).
/// A file that cannot be inspected is left for the reader to report.
pub fn check_input_file(option: &str, path: &Path, factor: f64) -> Result<(), CliError> {
    Ok(limit().check_input_file(option, path, factor, Naming::Cli)?)
}

/// The largest input file a reader may read with `factor` bytes of memory
/// per byte of file under the limit in force (what [`check_input_file`]
/// allows; the readers of stiffness-io take it).
pub fn input_limit(factor: f64) -> u64 {
    limit().input_limit(factor)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_process_limit_is_the_one_set() {
        let _serial = TEST_LOCK.lock().unwrap_or_else(|p| p.into_inner());
        set_limit(Some(64 << 20)).unwrap();
        let e = check("--links 100000 with 382 samples", 1e12).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(
            e.to_string().ends_with("64.0 MiB set by --max-memory"),
            "{e}"
        );
        assert!(
            set_limit(Some(12))
                .unwrap_err()
                .to_string()
                .starts_with("--max-memory: ")
        );
        set_limit(None).unwrap();
        assert!(limit().bytes >= MIN_LIMIT);
    }
}
