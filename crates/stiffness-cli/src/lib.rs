//! `stiffness`: learn, from a few demonstrations, how stiff each part of a soft
//! continuum arm should be at each moment of a task.
//!
//! This library is the command line of the workspace (docs/cli.md): it parses
//! arguments, checks every option against its documented range and the run's
//! estimated memory against the limit ([`limits`], [`memory`]; docs/limits.md),
//! reads and writes files, prints one JSON summary on standard output, and
//! turns every error into one `error:` line on standard error with exit status
//! 2 (bad usage or input) or 1 (anything else). The `stiffness` binary is a
//! thin shell around [`main_entry`]; the parsers are public so that tests and
//! the fuzz harness (`cargo xtask fuzz`) can call them in-process.
//!
//! The file formats and the output mechanisms are the `stiffness-io` crate's:
//! files are written whole or not at all (single files through a temporary
//! name and a rename, output folders through a temporary folder moved into
//! place with a manifest), and an interrupted run (SIGINT, SIGTERM) removes
//! what it had started.
//!
//! ```
//! use clap::Parser;
//! use stiffness_cli::Cli;
//!
//! let cli = Cli::try_parse_from(["stiffness", "--threads", "1", "gains", "--model", "m.cbor", "--out", "g"]).unwrap();
//! assert_eq!(cli.threads, Some(1));
//! ```

pub mod cmd;
pub mod error;
pub mod limits;
pub mod memory;

// The file formats and output mechanisms live in stiffness-io.
mod output;
use stiffness_io::{cleanup, outdir, table};

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use error::CliError;

/// Command line of `stiffness`.
#[derive(Debug, Parser)]
#[command(name = "stiffness", version, about, long_about = None)]
pub struct Cli {
    /// Worker threads; 1 means strictly single-threaded. Default: all cores.
    /// Range: 1 to 8 x the available parallelism (at most 1024).
    #[arg(long, global = true, value_name = "N")]
    pub threads: Option<usize>,
    /// Memory limit of the run, checked against the run's estimated need
    /// before any work: bytes, or a number with K, M, G or T (binary units),
    /// e.g. 512M, 4G. Default: half of the machine's physical memory.
    /// Range: 1M to 1024T.
    #[arg(long, global = true, value_name = "SIZE", value_parser = memory::parse_size)]
    pub max_memory: Option<u64>,
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands of `stiffness`.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Gaussian mixture models: fit by EM, evaluate the log-likelihood.
    #[command(subcommand)]
    Gmm(GmmCommand),
    /// Gaussian mixture regression: condition a model on some of its dimensions.
    Gmr(cmd::gmr::GmrArgs),
    /// LQR: algebraic (CARE, DARE) and finite-horizon Riccati problems.
    Riccati(cmd::riccati::RiccatiArgs),
    /// Least-squares polynomial surfaces over (t, s).
    #[command(subcommand)]
    Surface(SurfaceCommand),
    /// Joint variables of an N-link chain from recorded marker positions.
    Joints(cmd::joints::JointsArgs),
    /// The whole method: from demonstrations to the learned stiffness maps.
    Learn(cmd::learn::LearnArgs),
    /// Motion-capture trials (C3D, wide CSV) to one DEMOS.csv.
    Import(cmd::import::ImportArgs),
    /// Synthesise demonstrations of the reaching task and learn from them.
    Demo(cmd::learn::DemoArgs),
    /// Drive the arm with a learned controller and write its shape over time.
    Reproduce(cmd::learn::ReproduceArgs),
    /// Export the full stiffness and damping matrices of a learned model in
    /// physical units (NPY arrays and a CSV table).
    Gains(cmd::gains::GainsArgs),
    /// Drive the learned arm on a physics engine with the learned and three
    /// constant-stiffness controllers, under pushes and an obstacle.
    Simulate(cmd::simulate::SimulateArgs),
    /// Two `learn` output folders side by side: a page of their stiffness
    /// maps, curves, summaries and settings, and a summary.json of the
    /// differences.
    Compare(cmd::compare::CompareArgs),
}

/// `stiffness gmm ...`.
#[derive(Debug, Subcommand)]
pub enum GmmCommand {
    /// Fit a K-component full-covariance mixture to all columns of a table.
    Fit(cmd::gmm::FitArgs),
    /// Average log-likelihood of a table's rows under a model.
    Loglik(cmd::gmm::LoglikArgs),
}

/// `stiffness surface ...`.
#[derive(Debug, Subcommand)]
pub enum SurfaceCommand {
    /// Fit polynomial surfaces to value columns over (t, s) and evaluate them.
    Fit(cmd::surface::FitArgs),
}

/// Sizes rayon's global pool for the whole process: the libraries run on the
/// current pool (one thread: strictly on the calling thread).
fn configure_threads(requested: Option<usize>) -> Result<(), CliError> {
    let threads = match requested {
        Some(n) => limits::check_threads(n)?,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .map_err(|e| CliError::other(format!("cannot start {threads} worker threads: {e}")))?;
    // faer is built without its rayon feature: its kernels run sequentially and
    // the crates parallelise over data with rayon themselves.
    faer::set_global_parallelism(faer::Par::Seq);
    Ok(())
}

/// Runs a parsed command line: the global options first (threads, memory
/// limit), then the command.
pub fn run(cli: Cli) -> Result<(), CliError> {
    if let Some(n) = cli.threads {
        limits::check_threads(n)?;
    }
    memory::set_limit(cli.max_memory)?;
    configure_threads(cli.threads)?;
    match cli.command {
        Command::Gmm(GmmCommand::Fit(a)) => cmd::gmm::fit(&a),
        Command::Gmm(GmmCommand::Loglik(a)) => cmd::gmm::loglik(&a),
        Command::Gmr(a) => cmd::gmr::run(&a),
        Command::Riccati(a) => cmd::riccati::run(&a),
        Command::Surface(SurfaceCommand::Fit(a)) => cmd::surface::fit(&a),
        Command::Joints(a) => cmd::joints::run(&a),
        Command::Learn(a) => cmd::learn::learn(&a),
        Command::Import(a) => cmd::import::run(&a),
        Command::Demo(a) => cmd::learn::demo(&a),
        Command::Reproduce(a) => cmd::learn::reproduce(&a),
        Command::Gains(a) => cmd::gains::run(&a),
        Command::Simulate(a) => cmd::simulate::run(&a),
        Command::Compare(a) => cmd::compare::run(&a),
    }
}

/// The whole program: parses the arguments, runs the command, reports the
/// outcome as an exit status (0 success, 2 bad usage or input, 1 otherwise;
/// 130 and 143 after SIGINT and SIGTERM).
pub fn main_entry() -> ExitCode {
    // Never show a panic's backtrace text: report it as one `error:` line.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| (*s).to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        eprintln!(
            "error: internal failure ({msg}); please report this with the command that caused it"
        );
    }));
    cleanup::install_signal_handlers();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            if !e.use_stderr() {
                // --help, --version
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            eprintln!("{}", one_line(&e.to_string()));
            return ExitCode::from(2);
        }
    };
    match std::panic::catch_unwind(|| run(cli)) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
        Err(_) => ExitCode::from(1),
    }
}

/// A clap usage error as one `error:` line: its first line, the indented
/// lines right under it (e.g. the missing arguments' names), then clap's
/// `tip:` lines appended (the usage and "For more information" lines are
/// what `--help` shows).
fn one_line(rendered: &str) -> String {
    let mut lines = rendered.lines().peekable();
    let mut line = lines
        .next()
        .unwrap_or("error: bad arguments")
        .trim_end()
        .to_string();
    while let Some(detail) = lines.next_if(|l| l.starts_with(' ') && !l.trim().is_empty()) {
        line.push(' ');
        line.push_str(detail.trim());
    }
    for tip in lines.filter_map(|l| l.trim().strip_prefix("tip:")) {
        line.push_str("; tip:");
        line.push_str(tip);
    }
    line
}

#[cfg(test)]
mod one_line_tests {
    use super::*;
    use clap::Parser;

    #[test]
    fn usage_errors_are_one_error_line() {
        for args in [
            vec![
                "stiffness",
                "learn",
                "--demos",
                "d.csv",
                "--out",
                "o",
                "--horizon",
                "foo",
            ],
            vec!["stiffness", "learn", "--frob"],
            vec!["stiffness", "gains", "--model", "m.cbor"],
            vec!["stiffness", "nonsense"],
            vec!["stiffness", "compare", "a"],
        ] {
            let e = Cli::try_parse_from(&args).unwrap_err();
            let line = one_line(&e.to_string());
            assert!(line.starts_with("error: "), "{args:?}: {line}");
            assert!(!line.contains('\n'), "{args:?}: {line}");
        }
        let e = Cli::try_parse_from(["stiffness", "learn", "--frob"]).unwrap_err();
        assert!(one_line(&e.to_string()).contains("--frob"));
        let e = Cli::try_parse_from(["stiffness", "compare", "a", "--out", "o"]).unwrap_err();
        let line = one_line(&e.to_string());
        assert!(line.contains("<RUN_B>") && !line.contains('\n'), "{line}");
    }
}
