//! `stiffness`: learn, from a few demonstrations, how stiff each part of a soft
//! continuum arm should be at each moment of a task.
//!
//! This binary is the outside face of the workspace (CONTRACT.md): it parses
//! arguments, reads and writes files, prints one JSON summary on standard
//! output, and turns every error into one `error:` line on standard error
//! with exit status 2 (bad usage or input) or 1 (anything else).

mod cmd;
mod error;
mod output;
mod table;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use error::CliError;

/// Command line of `stiffness`.
#[derive(Debug, Parser)]
#[command(name = "stiffness", version, about, long_about = None)]
struct Cli {
    /// Worker threads; 1 means strictly single-threaded. Default: all cores.
    #[arg(long, global = true, value_name = "N")]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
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
    /// Synthesise demonstrations of the reaching task and learn from them.
    Demo(cmd::learn::DemoArgs),
    /// Drive the arm with a learned controller and write its shape over time.
    Reproduce(cmd::learn::ReproduceArgs),
}

#[derive(Debug, Subcommand)]
enum GmmCommand {
    /// Fit a K-component full-covariance mixture to all columns of a table.
    Fit(cmd::gmm::FitArgs),
    /// Average log-likelihood of a table's rows under a model.
    Loglik(cmd::gmm::LoglikArgs),
}

#[derive(Debug, Subcommand)]
enum SurfaceCommand {
    /// Fit polynomial surfaces to value columns over (t, s) and evaluate them.
    Fit(cmd::surface::FitArgs),
}

/// Sizes rayon's global pool for the whole process: the libraries run on the
/// current pool (one thread: strictly on the calling thread).
fn configure_threads(requested: Option<usize>) -> Result<(), CliError> {
    let threads = match requested {
        Some(0) => return Err(CliError::input("--threads must be at least 1")),
        Some(n) => n,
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

fn run(cli: Cli) -> Result<(), CliError> {
    configure_threads(cli.threads)?;
    match cli.command {
        Command::Gmm(GmmCommand::Fit(a)) => cmd::gmm::fit(&a),
        Command::Gmm(GmmCommand::Loglik(a)) => cmd::gmm::loglik(&a),
        Command::Gmr(a) => cmd::gmr::run(&a),
        Command::Riccati(a) => cmd::riccati::run(&a),
        Command::Surface(SurfaceCommand::Fit(a)) => cmd::surface::fit(&a),
        Command::Joints(a) => cmd::joints::run(&a),
        Command::Learn(a) => cmd::learn::learn(&a),
        Command::Demo(a) => cmd::learn::demo(&a),
        Command::Reproduce(a) => cmd::learn::reproduce(&a),
    }
}

fn main() -> ExitCode {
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
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            // clap's messages already start with `error:` for usage errors.
            let _ = e.print();
            return ExitCode::from(code);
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
