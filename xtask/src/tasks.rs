//! `cargo xtask regress | ci`: the commands, run from the workspace root
//! (`cargo xtask bench` is in [`crate::bench`]).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use crate::cases::{Options, run_all_with};

/// The workspace root (the folder above `xtask/`).
pub fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent()
        .map_or_else(|| here.to_path_buf(), Path::to_path_buf)
}

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

/// Runs `cargo ARGS` in the workspace root; error when it fails.
pub fn run_cargo(args: &[&str]) -> Result<(), String> {
    eprintln!("xtask: cargo {}", args.join(" "));
    let status = Command::new(cargo())
        .args(args)
        .current_dir(workspace_root())
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("`cargo {}` failed ({status})", args.join(" ")))
    }
}

/// Settings of `cargo xtask regress`.
#[derive(Debug, Clone, Default)]
pub struct Regress {
    /// Only cases whose name contains this.
    pub filter: String,
    /// The binary to test; `None` builds and uses `target/release/stiffness`.
    pub bin: Option<PathBuf>,
    /// Cases folder; `None` means `fixtures/oracle` of the workspace.
    pub cases: Option<PathBuf>,
    /// Per-case time limit in seconds (default 60).
    pub timeout: Option<f64>,
    /// Keep the work folders.
    pub keep: bool,
}

#[allow(clippy::print_stdout, reason = "the suite's report is its output")]
/// Runs the regression suite, printing `PASS name` / `FAIL name: reason`
/// and `N passed, M failed`. `Ok(true)` when every case passed (and there
/// was at least one).
pub fn regress(r: &Regress) -> Result<bool, String> {
    let root = workspace_root();
    let bin = match &r.bin {
        Some(b) => b.clone(),
        None => {
            run_cargo(&["build", "--release", "-p", "stiffness-cli"])?;
            root.join("target/release/stiffness")
        }
    };
    let bin = if bin.is_relative() && bin.components().count() > 1 {
        std::env::current_dir().map_or(bin.clone(), |d| d.join(&bin))
    } else {
        bin
    };
    let cases = r
        .cases
        .clone()
        .unwrap_or_else(|| root.join("fixtures/oracle"));
    let opts = Options {
        timeout: Duration::from_secs_f64(r.timeout.unwrap_or(60.0).max(0.001)),
        keep: r.keep,
    };
    let results = run_all_with(&bin, &cases, &r.filter, &opts, |c| println!("{}", c.line()));
    let passed = results.iter().filter(|c| c.passed()).count();
    let failed = results.len() - passed;
    println!("{passed} passed, {failed} failed");
    Ok(failed == 0 && passed > 0)
}

/// fmt --check, clippy -D warnings, the workspace tests, then the suite.
pub fn ci() -> Result<bool, String> {
    run_cargo(&["fmt", "--all", "--check"])?;
    run_cargo(&[
        "clippy",
        "--workspace",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ])?;
    run_cargo(&["test", "--workspace"])?;
    regress(&Regress::default())
}
