//! The documented range of every numeric option (docs/limits.md).
//!
//! Each option's range is one [`Limit`] constant here; the commands check
//! their options with it before any work and before any file is written, and
//! a value outside is bad usage (exit status 2) with one `error:` line naming
//! the option, the value and the range. [`TABLE`] lists every command's
//! limits: the `--help` text of each option states the same range (a test
//! checks it) and so does docs/limits.md.
//!
//! ```
//! use stiffness_cli::limits::{JOINTS_LINKS, Bounds};
//!
//! assert_eq!(JOINTS_LINKS.bounds, Bounds::Int { min: 1, max: 1000 });
//! assert!(JOINTS_LINKS.check_int(20).is_ok());
//! let e = JOINTS_LINKS.check_int(100_000).unwrap_err();
//! assert_eq!(e.exit_code(), 2);
//! assert!(e.to_string().starts_with("--links 100000"));
//! ```

use stiffness_learn::ranges;

use crate::CliError;

/// A valid range: stiffness-learn's, so that a learn setting's range is one
/// constant for the option, its `--help` and the library's checks.
pub use stiffness_learn::ranges::Bounds;

/// A number as written in messages (the shorter of plain and exponent form).
pub use stiffness_io::show::show;

/// The documented range of one option.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// The option, e.g. `--links`.
    pub option: &'static str,
    /// Its valid range.
    pub bounds: Bounds,
    /// Why the range is what it is (docs/limits.md).
    pub why: &'static str,
}

impl Limit {
    fn error(&self, value: impl std::fmt::Display, kind: &str) -> CliError {
        CliError::input(format!(
            "{} {value} is out of range: must be {kind}{} (see docs/limits.md)",
            self.option,
            self.bounds.text()
        ))
    }

    /// Checks an integer option.
    pub fn check_int<T: Copy + TryInto<u64> + std::fmt::Display>(
        &self,
        value: T,
    ) -> Result<T, CliError> {
        match value.try_into() {
            Ok(v) if self.bounds.contains_int(v) => Ok(value),
            _ => Err(self.error(value, "an integer from ")),
        }
    }

    /// Checks a real option (NaN and infinities are always out of range).
    pub fn check_real(&self, value: f64) -> Result<f64, CliError> {
        if self.bounds.contains_real(value) {
            Ok(value)
        } else {
            Err(self.error(show(value), ""))
        }
    }
}

const fn limit(option: &'static str, bounds: Bounds, why: &'static str) -> Limit {
    Limit {
        option,
        bounds,
        why,
    }
}

/// Any 64-bit seed.
pub const SEED: Limit = limit(
    "--seed",
    Bounds::int(0, u64::MAX),
    "any unsigned 64-bit integer",
);

// gmm fit
/// `gmm fit --components`.
pub const GMM_COMPONENTS: Limit = limit(
    "--components",
    Bounds::int(1, 1000),
    "and at most the rows of X.csv; memory grows with K x N",
);
/// `gmm fit --n-init`.
pub const GMM_N_INIT: Limit = limit(
    "--n-init",
    Bounds::int(1, 100),
    "each start is a whole EM run: the time grows with M",
);
/// `gmm fit --max-iter`.
pub const GMM_MAX_ITER: Limit = limit(
    "--max-iter",
    Bounds::int(1, 10_000),
    "bounds the time of a run with --tol 0",
);
/// `gmm fit --tol`.
pub const GMM_TOL: Limit = limit(
    "--tol",
    Bounds::closed(0.0, 1e10),
    "0 runs exactly --max-iter iterations",
);
/// `gmm fit --reg`.
pub const GMM_REG: Limit = limit(
    "--reg",
    Bounds::closed(0.0, 1e100),
    "added to covariance diagonals; larger values overflow the log-density",
);

// surface fit
/// `surface fit --degree`.
pub const SURFACE_DEGREE: Limit = limit(
    "--degree",
    Bounds::int(1, surface_fit::MAX_POLYNOMIAL_DEGREE as u64),
    "the Legendre basis is accurate up to this degree",
);

// joints
/// `joints --links`.
pub const JOINTS_LINKS: Limit = limit(
    "--links",
    Bounds::int(1, 1000),
    "memory grows with links x samples",
);
/// `joints --rest-length` and `learn --rest-length` (also at most 10 times the
/// recorded arm's length and at least a tenth of it).
pub const REST_LENGTH: Limit = limit(
    "--rest-length",
    ranges::REST_LENGTH,
    "metres; also within a factor 10 of the recorded arm's length",
);

// learn and demo (the method's options)
/// `learn --links`.
pub const LEARN_LINKS: Limit = limit(
    "--links",
    ranges::LINKS,
    "the stiffness contrasts need links on both halves of the arm and the arm-index system three grid points",
);
/// `learn --components`.
pub const LEARN_COMPONENTS: Limit = limit(
    "--components",
    ranges::COMPONENTS,
    "capped by the data as documented in docs/cli.md",
);
/// `learn --degree`.
pub const LEARN_DEGREE: Limit = limit(
    "--degree",
    ranges::DEGREE,
    "degree of the polynomial smoother; also below --links",
);
/// `learn --segments-t`.
pub const LEARN_SEGMENTS_T: Limit = limit(
    "--segments-t",
    ranges::SEGMENTS_T,
    "P-spline segments along t; also fewer than each demo's samples",
);
/// `learn --segments-s`.
pub const LEARN_SEGMENTS_S: Limit = limit(
    "--segments-s",
    ranges::SEGMENTS_S,
    "P-spline segments along s",
);
/// `learn --r`.
pub const LEARN_R: Limit = limit(
    "--r",
    ranges::R,
    "control weight in standardised units; the gains scale as 1/sqrt(r)",
);
/// `learn --grid-t`.
pub const LEARN_GRID_T: Limit = limit(
    "--grid-t",
    ranges::GRID_T,
    "memory grows with grid-t x links",
);
/// `learn --train-s`.
pub const LEARN_TRAIN_S: Limit = limit("--train-s", ranges::TRAIN_S, "at most the links are used");
/// `learn --explore-end`.
pub const LEARN_EXPLORE_END: Limit = limit(
    "--explore-end",
    ranges::EXPLORE_END,
    "must end before the final window t >= 0.8",
);
/// `learn --max-iter`.
pub const LEARN_MAX_ITER: Limit = limit("--max-iter", ranges::MAX_ITER, "EM iterations");
/// `learn --tol`.
pub const LEARN_TOL: Limit = limit("--tol", ranges::TOL, "EM tolerance");
/// `learn --reg`.
pub const LEARN_REG: Limit = limit(
    "--reg",
    ranges::REG,
    "EM regulariser in standardised units; below 1e-8 a collapsing component's covariance is not positive definite in double precision",
);
/// `learn --align-band`.
pub const LEARN_ALIGN_BAND: Limit = limit(
    "--align-band",
    ranges::ALIGN_BAND,
    "Sakoe-Chiba band of --align dtw, a fraction of the length",
);

/// `learn --n-init`.
pub const LEARN_N_INIT: Limit = limit(
    "--n-init",
    Bounds::int(1, 100),
    "each start is a whole EM run plus the GMR and gains of its contrast: the GMM stage's time grows with N",
);
/// `learn --boundary-band`.
pub const LEARN_BOUNDARY_BAND: Limit = limit(
    "--boundary-band",
    Bounds::closed(0.0, 0.5),
    "fraction of t and s mirrored at each border before EM; the EM rows grow by up to 4 F",
);

// demo
/// `demo --n-demos`.
pub const DEMO_N_DEMOS: Limit = limit(
    "--n-demos",
    Bounds::int(1, 1000),
    "the time of the learning run grows with the demos",
);
/// `demo --markers`.
pub const DEMO_MARKERS: Limit = limit(
    "--markers",
    Bounds::int(3, 100),
    "learn needs at least 3 markers",
);
/// `demo --rate`.
pub const DEMO_RATE: Limit = limit(
    "--rate",
    Bounds::closed(2.0, 1000.0),
    "Hz; a demo of 3.5 s needs at least 8 samples, memory grows with the rate",
);
/// `demo --timing-spread`.
pub const DEMO_TIMING_SPREAD: Limit = limit(
    "--timing-spread",
    Bounds::closed(0.0, stiffness_learn::synthetic::MAX_TIMING_SPREAD),
    "normalised time; the phases stay inside the demo (exploration ends 0.22-0.68, approach 0.47-0.93)",
);
/// `demo --noise`.
pub const DEMO_NOISE: Limit = limit(
    "--noise",
    Bounds::closed(0.0, 0.01),
    "metres, on a 0.4 m arm whose markers lie about 6 cm apart",
);

// reproduce
/// `reproduce --perturb` angles (theta_x, theta_y, theta_z).
pub const PERTURB_ANGLE: Limit =
    limit("--perturb theta", stiffness_io::reproduce::ANGLE, "radians");
/// `reproduce --perturb dl`, as a fraction of a link's rest length L0/N.
pub const PERTURB_DL_FRACTION: Limit = limit(
    "--perturb dl",
    stiffness_io::reproduce::DL_FRACTION,
    "times the model's link rest length L0/N, so that every link keeps a positive length",
);

/// `--threads`: 1 to [`max_threads`] (stiffness-io's `threads`, shared with
/// the Python package).
pub use stiffness_io::threads::{MAX_THREADS, THREADS_PER_CORE, max_threads};

/// Checks `--threads`: 1 to [`max_threads`].
pub fn check_threads(n: usize) -> Result<usize, CliError> {
    Ok(stiffness_io::threads::check_threads(
        n,
        stiffness_io::naming::Naming::Cli,
    )?)
}

/// Every command's numeric options and their ranges (`--threads` and
/// `--max-memory`, global, are described in docs/limits.md).
pub const TABLE: &[(&str, &[Limit])] = &[
    (
        "simulate",
        &[
            crate::cmd::simulate::SIM_DT,
            crate::cmd::simulate::SIM_SUBSTEPS,
            crate::cmd::simulate::SIM_GRAVITY,
            crate::cmd::simulate::SIM_MASS,
            crate::cmd::simulate::SIM_PUSH_FORCE,
            crate::cmd::simulate::SIM_TIME,
            crate::cmd::simulate::SIM_SAMPLE_EVERY,
        ],
    ),
    (
        "gmm fit",
        &[
            GMM_COMPONENTS,
            SEED,
            GMM_N_INIT,
            GMM_MAX_ITER,
            GMM_TOL,
            GMM_REG,
        ],
    ),
    ("surface fit", &[SURFACE_DEGREE]),
    ("joints", &[JOINTS_LINKS, REST_LENGTH]),
    (
        "learn",
        &[
            SEED,
            LEARN_LINKS,
            LEARN_COMPONENTS,
            LEARN_DEGREE,
            LEARN_SEGMENTS_T,
            LEARN_SEGMENTS_S,
            LEARN_R,
            LEARN_GRID_T,
            LEARN_TRAIN_S,
            REST_LENGTH,
            LEARN_EXPLORE_END,
            LEARN_MAX_ITER,
            LEARN_TOL,
            LEARN_REG,
            LEARN_ALIGN_BAND,
            LEARN_N_INIT,
            LEARN_BOUNDARY_BAND,
        ],
    ),
    (
        "demo",
        &[
            SEED,
            DEMO_N_DEMOS,
            DEMO_MARKERS,
            DEMO_RATE,
            DEMO_NOISE,
            DEMO_TIMING_SPREAD,
            LEARN_LINKS,
            LEARN_COMPONENTS,
            LEARN_DEGREE,
            LEARN_SEGMENTS_T,
            LEARN_SEGMENTS_S,
            LEARN_R,
            LEARN_GRID_T,
            LEARN_TRAIN_S,
            REST_LENGTH,
            LEARN_EXPLORE_END,
            LEARN_MAX_ITER,
            LEARN_TOL,
            LEARN_REG,
            LEARN_ALIGN_BAND,
            LEARN_N_INIT,
            LEARN_BOUNDARY_BAND,
        ],
    ),
];

/// The limits of `command` (e.g. `"gmm fit"`), empty for a command without
/// numeric options.
pub fn of(command: &str) -> &'static [Limit] {
    TABLE
        .iter()
        .find(|(c, _)| *c == command)
        .map_or(&[], |(_, l)| l)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_read_plainly() {
        assert_eq!(JOINTS_LINKS.bounds.text(), "1 to 1000");
        assert_eq!(GMM_TOL.bounds.text(), "0 to 1e10");
        assert_eq!(LEARN_REG.bounds.text(), "1e-8 to 1e6");
        assert_eq!(REST_LENGTH.bounds.text(), "> 0 and <= 1000");
        assert_eq!(LEARN_EXPLORE_END.bounds.text(), "> 0 and < 0.8");
        assert_eq!(LEARN_R.bounds.text(), "1e-12 to 1e6");
        assert_eq!(DEMO_NOISE.bounds.text(), "0 to 0.01");
    }

    #[test]
    fn values_outside_are_errors_naming_option_value_and_range() {
        assert_eq!(JOINTS_LINKS.check_int(1usize).ok(), Some(1));
        let m = JOINTS_LINKS.check_int(usize::MAX).unwrap_err().to_string();
        assert!(
            m.starts_with("--links 18446744073709551615 is out of range"),
            "{m}"
        );
        assert!(m.contains("1 to 1000"), "{m}");
        assert!(JOINTS_LINKS.check_int(0usize).is_err());
        for bad in [f64::NAN, f64::INFINITY, -1e-300, 1e300, 0.0] {
            assert!(REST_LENGTH.check_real(bad).is_err(), "{bad}");
        }
        assert!(REST_LENGTH.check_real(1000.0).is_ok());
        assert!(LEARN_EXPLORE_END.check_real(0.8).is_err());
        assert!(LEARN_EXPLORE_END.check_real(0.45).is_ok());
        assert!(
            DEMO_RATE
                .check_real(1e9)
                .unwrap_err()
                .to_string()
                .contains("2 to 1000")
        );
        assert!(SEED.check_int(u64::MAX).is_ok());
        let m = REST_LENGTH.check_real(1e308).unwrap_err().to_string();
        assert!(m.starts_with("--rest-length 1e308 is out of range"), "{m}");
        assert_eq!(show(0.25), "0.25");
        assert_eq!(show(4.4e160), "4.4e160");
        assert_eq!(show(1e-300), "1e-300");
    }

    #[test]
    fn threads_are_bounded_by_the_machine() {
        assert!(check_threads(1).is_ok());
        assert!(check_threads(max_threads()).is_ok());
        assert!(check_threads(0).is_err());
        let m = check_threads(100_000).unwrap_err().to_string();
        assert!(m.starts_with("--threads 100000"), "{m}");
        assert!(max_threads() <= MAX_THREADS);
    }

    #[test]
    fn every_option_of_the_table_states_its_range_in_help() {
        use clap::CommandFactory;
        let root = crate::Cli::command();
        for (command, limits) in TABLE {
            let mut cmd = &root;
            for part in command.split(' ') {
                cmd = cmd
                    .find_subcommand(part)
                    .unwrap_or_else(|| panic!("no command {command}"));
            }
            for l in *limits {
                let long = l.option.trim_start_matches("--");
                let arg = cmd
                    .get_arguments()
                    .find(|a| a.get_long() == Some(long))
                    .unwrap_or_else(|| panic!("{command}: no option {}", l.option));
                let help = arg
                    .get_long_help()
                    .or(arg.get_help())
                    .map(|h| h.to_string())
                    .unwrap_or_default();
                let want = format!("Range: {}", l.bounds.text());
                assert!(
                    help.contains(&want),
                    "{command} {}: help '{help}' lacks '{want}'",
                    l.option
                );
            }
        }
    }

    #[test]
    fn every_numeric_option_has_a_documented_range() {
        use clap::CommandFactory;
        // Options whose values are numbers, by command; the test fails when a
        // command gains one that TABLE does not list.
        let root = crate::Cli::command();
        let mut stack: Vec<(String, &clap::Command)> = vec![(String::new(), &root)];
        let mut checked = 0;
        while let Some((name, cmd)) = stack.pop() {
            for sub in cmd.get_subcommands() {
                let full = if name.is_empty() {
                    sub.get_name().to_string()
                } else {
                    format!("{name} {}", sub.get_name())
                };
                stack.push((full, sub));
            }
            for arg in cmd.get_arguments() {
                let Some(long) = arg.get_long() else { continue };
                let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
                let numeric = arg.get_value_names().is_some_and(|v| {
                    v.iter().any(|n| {
                        ["N", "K", "M", "S", "T", "R", "D", "HZ", "METRES"].contains(&n.as_str())
                    })
                });
                if numeric && !["threads", "max-memory"].contains(&long) {
                    assert!(
                        help.contains("Range:")
                            || arg
                                .get_long_help()
                                .is_some_and(|h| h.to_string().contains("Range:")),
                        "{name} --{long}: numeric option without a documented range"
                    );
                    let listed = of(&name).iter().any(|l| l.option == format!("--{long}"));
                    assert!(listed, "{name} --{long}: not in limits::TABLE");
                    checked += 1;
                }
            }
        }
        assert!(checked >= 30, "only {checked} numeric options found");
    }

    #[test]
    fn docs_list_every_range() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/limits.md");
        let doc = std::fs::read_to_string(path).unwrap();
        for (command, limits) in TABLE {
            for l in *limits {
                let cell = format!("| `{}` | {} |", l.option, l.bounds.text());
                let found = doc.lines().any(|line| {
                    line.contains(&cell)
                        && line
                            .trim_start_matches('|')
                            .split('|')
                            .next()
                            .is_some_and(|c| c.split(',').any(|x| x.trim() == *command))
                });
                assert!(found, "docs/limits.md has no row '{command} {cell}'");
            }
        }
        let t = format!(
            "{} x the available parallelism, at most {}",
            THREADS_PER_CORE, MAX_THREADS
        );
        assert!(doc.contains(&t), "docs/limits.md: --threads");
    }
}
