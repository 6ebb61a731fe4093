//! `cargo xtask python [--keep-venv] [--release] [-- PYTEST ARGS...]`: the
//! Python package `stiffness` (crates/stiffness-py) built as a wheel by
//! maturin, installed into a fresh virtual environment with its test
//! dependencies from PyPI, and its pytest suite run against the command
//! line (in STIFFNESS_BIN: the binary `cargo build -p stiffness-cli` makes,
//! or the one `cargo xtask ci`'s test build made).
//!
//! Everything lives under `target/python/`: the venv, the wheel. The wheel
//! is compiled into the workspace's own target folder with the same
//! profile as the tests (dev by default) and, through
//! crates/workspace-hack, the same dependency features, so the crates below
//! it are reused, not rebuilt. The interpreter is `$PYTHON` or `python3` (>= 3.9).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::tasks::{run_cargo, workspace_root};

/// The packages the suite needs besides the wheel (the build tool first).
pub const TEST_PACKAGES: [&str; 6] = [
    "maturin>=1.9,<2",
    "pytest",
    "numpy",
    "scipy",
    "scikit-learn",
    "gmr",
];

/// Settings of `cargo xtask python`.
#[derive(Debug, Clone, Default)]
pub struct Python {
    /// Reuse `target/python/venv` when it exists (quicker, not fresh).
    pub keep_venv: bool,
    /// Build the wheel with the release profile (for timings) instead of dev.
    pub release: bool,
    /// The command line to test against; `None` builds it
    /// (`cargo build -p stiffness-cli`).
    pub bin: Option<PathBuf>,
    /// Extra arguments for pytest.
    pub pytest_args: Vec<String>,
}

/// Parses the arguments after `cargo xtask python`.
pub fn parse_args(args: impl Iterator<Item = String>) -> Result<Python, String> {
    let mut p = Python::default();
    let mut args = args.peekable();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--keep-venv" => p.keep_venv = true,
            "--release" => p.release = true,
            "--" => p.pytest_args.extend(args.by_ref()),
            other => return Err(format!("cargo xtask python: unknown argument {other}")),
        }
    }
    Ok(p)
}

fn run(cmd: &mut Command, what: &str) -> Result<(), String> {
    eprintln!("xtask: {what}");
    let status = cmd
        .current_dir(workspace_root())
        .status()
        .map_err(|e| format!("cannot run {what}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| workspace_root().join("target"), PathBuf::from)
}

/// The venv's interpreter.
fn venv_python(venv: &Path) -> PathBuf {
    if cfg!(windows) {
        venv.join("Scripts").join("python.exe")
    } else {
        venv.join("bin").join("python")
    }
}

/// Builds, installs and tests the package; `Ok(false)` when pytest fails.
pub fn python(p: &Python) -> Result<bool, String> {
    let interpreter = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let target = target_dir();
    let base = target.join("python");
    let venv = base.join("venv");
    let py = venv_python(&venv);
    if !(p.keep_venv && py.is_file()) {
        if venv.exists() {
            std::fs::remove_dir_all(&venv)
                .map_err(|e| format!("cannot remove {}: {e}", venv.display()))?;
        }
        run(
            Command::new(&interpreter).args(["-m", "venv"]).arg(&venv),
            &format!("{interpreter} -m venv {}", venv.display()),
        )?;
        run(
            Command::new(&py)
                .args([
                    "-m",
                    "pip",
                    "install",
                    "--quiet",
                    "--disable-pip-version-check",
                ])
                .args(TEST_PACKAGES),
            "pip install of the test dependencies",
        )?;
    }
    // The command line, the reference of the model tests.
    let bin = match &p.bin {
        Some(bin) => bin.clone(),
        None => {
            let profile = if p.release { "release" } else { "debug" };
            let mut build = vec!["build", "-p", "stiffness-cli"];
            if p.release {
                build.push("--release");
            }
            run_cargo(&build)?;
            target
                .join(profile)
                .join(format!("stiffness{}", std::env::consts::EXE_SUFFIX))
        }
    };
    let wheels = base.join("wheels");
    if wheels.exists() {
        std::fs::remove_dir_all(&wheels)
            .map_err(|e| format!("cannot remove {}: {e}", wheels.display()))?;
    }
    let maturin = venv
        .join(if cfg!(windows) { "Scripts" } else { "bin" })
        .join("maturin");
    let mut cmd = Command::new(&maturin);
    cmd.args([
        "build",
        "--manifest-path",
        "crates/stiffness-py/Cargo.toml",
        "--out",
    ])
    .arg(&wheels)
    .args(["--interpreter"])
    .arg(&py)
    .args(["--profile", if p.release { "release" } else { "dev" }])
    .env("CARGO_TARGET_DIR", &target);
    run(&mut cmd, "maturin build (the abi3 wheel)")?;
    let wheel = std::fs::read_dir(&wheels)
        .map_err(|e| format!("cannot list {}: {e}", wheels.display()))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .find(|f| f.extension().is_some_and(|x| x == "whl"))
        .ok_or_else(|| format!("maturin wrote no wheel into {}", wheels.display()))?;
    run(
        Command::new(&py)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "--force-reinstall",
                "--no-deps",
            ])
            .arg(&wheel),
        &format!("pip install {}", wheel.display()),
    )?;
    let status = Command::new(&py)
        .args([
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "crates/stiffness-py/tests",
        ])
        .args(&p.pytest_args)
        .env("STIFFNESS_BIN", &bin)
        .current_dir(workspace_root())
        .status()
        .map_err(|e| format!("cannot run pytest: {e}"))?;
    Ok(status.success())
}
