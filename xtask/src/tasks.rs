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

pub(crate) fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

/// Runs `cargo ARGS` in the workspace root; error when it fails.
pub fn run_cargo(args: &[&str]) -> Result<(), String> {
    run_cargo_with_env(args, &[])
}

/// [`run_cargo`] with extra environment variables.
pub fn run_cargo_with_env(args: &[&str], env: &[(&str, &str)]) -> Result<(), String> {
    eprintln!("xtask: cargo {}", args.join(" "));
    let status = Command::new(cargo())
        .args(args)
        .envs(env.iter().copied())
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

/// The library crates with optional features: each must build without its
/// default features. None of them turns on a feature of another (gmr uses
/// gmm-em, surface-fit uses ts-grid, both without their defaults), so one
/// build of all of them gives each the features it would have alone, with
/// one build of their dependencies instead of one per crate.
/// (stiffness-learn and stiffness-report have no features.)
pub const FEATURED_CRATES: &[&str] = &[
    "gmm-em",
    "gmr",
    "riccati",
    "surface-fit",
    "continuum-kinematics",
    "ts-grid",
    "time-align",
];

/// Seed of the fuzz smoke run of `cargo xtask ci`.
pub const CI_FUZZ_SEED: u64 = 20_261_215;

/// Seconds of the fuzz smoke run of `cargo xtask ci`.
pub const CI_FUZZ_SECONDS: f64 = 60.0;

/// Arguments for the examples that are tools rather than demonstrations
/// (the others run without arguments). `scratch` is a folder they may write to.
fn example_args(name: &str, scratch: &Path) -> Vec<String> {
    let root = workspace_root();
    match name {
        // N, K, iterations: a few milliseconds instead of the timing run's seconds.
        "em_timing" => ["20000", "4", "2"].map(String::from).to_vec(),
        "gmr_timing" => vec!["10000".into()],
        // arm-sim: a 4-link model from the built-in demos, one run, one substep.
        "timing" => ["4", "1", "1"].map(String::from).to_vec(),
        "arm_timing" => vec![
            "align".into(),
            "--demos".into(),
            root.join("fixtures/arm/warped_small/DEMOS.csv")
                .display()
                .to_string(),
            "--out".into(),
            scratch.join("aligned.csv").display().to_string(),
            "--method".into(),
            "landmarks".into(),
        ],
        "em_data" => vec![
            "2000".into(),
            "3".into(),
            scratch.join("em.csv").display().to_string(),
            scratch.join("em-start.json").display().to_string(),
        ],
        "gmr_data" => vec![
            "100".into(),
            scratch.join("gmr.json").display().to_string(),
            scratch.join("gmr-queries.csv").display().to_string(),
        ],
        "svg_to_png" => vec![
            scratch.display().to_string(),
            root.join("docs/figures/planar-stiffness_maps.svg")
                .display()
                .to_string(),
        ],
        _ => Vec::new(),
    }
}

/// Builds every example of every workspace crate (the same build as the
/// tests', so nothing is compiled again) and returns (name, executable).
fn build_examples() -> Result<Vec<(String, PathBuf)>, String> {
    let args = [
        "build",
        "--workspace",
        "--examples",
        "--message-format=json-render-diagnostics",
    ];
    eprintln!("xtask: cargo {}", args.join(" "));
    let out = Command::new(cargo())
        .args(args)
        .current_dir(workspace_root())
        .stderr(std::process::Stdio::inherit())
        .output()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "`cargo {}` failed ({})",
            args.join(" "),
            out.status
        ));
    }
    let mut found = Vec::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Ok(msg) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        let is_example = msg["reason"] == "compiler-artifact"
            && msg["target"]["kind"]
                .as_array()
                .is_some_and(|k| k.iter().any(|v| v == "example"));
        if let (true, Some(name), Some(exe)) = (
            is_example,
            msg["target"]["name"].as_str(),
            msg["executable"].as_str(),
        ) {
            found.push((name.to_string(), PathBuf::from(exe)));
        }
    }
    found.sort();
    if found.is_empty() {
        return Err("no example was built".into());
    }
    Ok(found)
}

/// Runs every example once (from the workspace root); error on the first failure.
pub fn run_examples() -> Result<(), String> {
    let scratch = std::env::temp_dir().join(format!("xtask-examples-{}", std::process::id()));
    std::fs::create_dir_all(&scratch)
        .map_err(|e| format!("cannot create {}: {e}", scratch.display()))?;
    let result = build_examples().and_then(|examples| {
        for (name, exe) in &examples {
            let args = example_args(name, &scratch);
            eprintln!("xtask: example {name} {}", args.join(" "));
            let clock = std::time::Instant::now();
            let status = Command::new(exe)
                .args(&args)
                .current_dir(workspace_root())
                .status()
                .map_err(|e| format!("cannot run example {name}: {e}"))?;
            if !status.success() {
                return Err(format!("example {name} failed ({status})"));
            }
            eprintln!(
                "xtask: example {name} ok in {:.2} s",
                clock.elapsed().as_secs_f64()
            );
        }
        Ok(())
    });
    let _ = std::fs::remove_dir_all(&scratch);
    result
}

/// The steps of a run and how long each took; printed as a table at the end.
#[derive(Debug, Default)]
struct Steps {
    done: Vec<(String, Duration)>,
    current: Option<(String, std::time::Instant)>,
    start: Option<std::time::Instant>,
}

impl Steps {
    fn begin(&mut self, name: &str) {
        self.finish();
        let now = std::time::Instant::now();
        let since = self.start.get_or_insert(now).elapsed().as_secs_f64();
        eprintln!("\n=== xtask ci: {name} (at {since:.0} s)");
        self.current = Some((name.to_string(), now));
    }

    fn finish(&mut self) {
        if let Some((name, t)) = self.current.take() {
            self.done.push((name, t.elapsed()));
        }
    }

    /// The table of step times (the step under way, if any, marked failed).
    fn report(&mut self, ok: bool) -> String {
        let failed = self.current.as_ref().map(|(n, _)| n.clone());
        self.finish();
        let mut out = String::from("\n=== xtask ci: step times\n");
        for (name, d) in &self.done {
            let mark = if !ok && failed.as_deref() == Some(name.as_str()) {
                "  (failed)"
            } else {
                ""
            };
            out.push_str(&format!("{:>8.1} s  {name}{mark}\n", d.as_secs_f64()));
        }
        let total: f64 = self.done.iter().map(|(_, d)| d.as_secs_f64()).sum();
        out.push_str(&format!("{total:>8.1} s  total\n"));
        out
    }
}

/// The whole CI, in order, on one build profile (dev) so that nothing is
/// compiled twice: `cargo fmt --check`, the check that no file names a
/// document outside the repository ([`crate::refs`]), clippy with
/// `-D warnings`, `cargo test --workspace` (the README's test command; the
/// oracle suite is part of it), every example, the library crates built with
/// `--no-default-features`, `cargo doc` with `-D warnings`, the regression
/// suite and a [`CI_FUZZ_SECONDS`] fuzz run on the binary the tests built
/// (`target/debug/stiffness`: overflow checks and debug assertions on), and
/// the packaging of every publishable crate ([`package_and_verify`]).
/// Stops at the first failure; prints the time of every step.
pub fn ci() -> Result<bool, String> {
    let mut steps = Steps::default();
    let result = ci_steps(&mut steps);
    eprint!("{}", steps.report(matches!(result, Ok(true))));
    result
}

fn ci_steps(steps: &mut Steps) -> Result<bool, String> {
    steps.begin("fmt");
    run_cargo(&["fmt", "--all", "--check"])?;
    steps.begin("references outside the repository");
    crate::refs::check(&workspace_root())?;
    steps.begin("one feature set (crates/workspace-hack)");
    crate::features::check()?;
    steps.begin("C header (cbindgen, include/stiffness.h)");
    crate::capi::check_header()?;
    steps.begin("clippy");
    run_cargo(&[
        "clippy",
        "--workspace",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ])?;
    steps.begin("tests (cargo test --workspace)");
    run_cargo(&["test", "--workspace"])?;
    steps.begin("examples");
    run_examples()?;
    steps.begin("C API: install (the test build's), C++ control loop");
    let prefix = target_dir().join("capi-prefix");
    crate::capi::install_built(&prefix, &target_dir().join("debug").join("deps"))?;
    crate::capi::run_example(
        &prefix,
        &target_dir().join("debug").join(exe_name("stiffness")),
    )?;
    // Type-checked, not built: whether they compile is the question.
    steps.begin("library crates without default features");
    let mut args = vec!["check", "--no-default-features"];
    for krate in FEATURED_CRATES {
        args.extend(["-p", krate]);
    }
    run_cargo(&args)?;
    steps.begin("doc");
    run_cargo_with_env(
        &["doc", "--workspace", "--no-deps"],
        &[("RUSTDOCFLAGS", "-D warnings")],
    )?;
    // The binary `cargo test` built for the oracle suite.
    let bin = target_dir().join("debug").join(exe_name("stiffness"));
    if !bin.is_file() {
        return Err(format!(
            "{} is missing: `cargo test --workspace` builds it",
            bin.display()
        ));
    }
    steps.begin("regress (debug binary)");
    let r = Regress {
        bin: Some(bin.clone()),
        ..Regress::default()
    };
    if !regress(&r)? {
        return Ok(false);
    }
    steps.begin("fuzz smoke run");
    let f = crate::fuzz::Fuzz {
        seconds: CI_FUZZ_SECONDS,
        bin: Some(bin.clone()),
        // A fixed seed, as for the property tests: a red CI must be a real
        // regression, replayable; `cargo xtask fuzz` draws a new seed.
        seed: Some(CI_FUZZ_SEED),
        ..crate::fuzz::Fuzz::default()
    };
    if !crate::fuzz::fuzz(&f)? {
        return Ok(false);
    }
    steps.begin("python package (wheel, fresh venv, pytest)");
    let py = crate::python::Python {
        bin: Some(bin),
        ..crate::python::Python::default()
    };
    if !crate::python::python(&py)? {
        return Ok(false);
    }
    steps.begin("package");
    package_and_verify()?;
    Ok(true)
}

/// `name` with the platform's executable suffix.
fn exe_name(name: &str) -> String {
    format!("{name}{}", std::env::consts::EXE_SUFFIX)
}

/// The target folder cargo uses (`CARGO_TARGET_DIR` or `target/`).
fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| workspace_root().join("target"), PathBuf::from)
}

/// The workspace crates, from `cargo metadata`.
struct Members {
    /// Name and version of every crate that may be published.
    public: Vec<(String, String)>,
    /// Names of the crates with `publish = false`.
    private: Vec<String>,
}

fn workspace_crates() -> Result<Members, String> {
    let out = Command::new(cargo())
        .args(["metadata", "--no-deps", "--format-version", "1"])
        .current_dir(workspace_root())
        .output()
        .map_err(|e| format!("cannot run cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(format!("`cargo metadata` failed ({})", out.status));
    }
    let meta: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("cargo metadata: {e}"))?;
    let (mut public, mut private) = (Vec::new(), Vec::new());
    for p in meta["packages"].as_array().into_iter().flatten() {
        let (Some(name), Some(version)) = (p["name"].as_str(), p["version"].as_str()) else {
            continue;
        };
        // `publish = false` shows as an empty list of registries.
        if p["publish"].as_array().is_some_and(Vec::is_empty) {
            private.push(name.to_string());
        } else {
            public.push((name.to_string(), version.to_string()));
        }
    }
    public.sort();
    private.sort();
    Ok(Members { public, private })
}

/// The `[profile.*]` sections of the workspace manifest, verbatim.
fn workspace_profiles() -> Result<String, String> {
    let path = workspace_root().join("Cargo.toml");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut out = String::new();
    let mut inside = false;
    for line in text.lines() {
        let trimmed = line.trim_start();
        if trimmed.starts_with('[') {
            inside = trimmed.starts_with("[profile.");
        }
        if inside {
            out.push_str(line);
            out.push('\n');
        }
    }
    Ok(out)
}

/// `cargo package` for every publishable crate, then a `cargo check` of all
/// the packages together, each one compiled from the contents of its
/// `.crate` file, its sibling dependencies resolved to the sibling packages;
/// `target/package/` is removed afterwards.
///
/// `cargo package --workspace` verifies by building every package on its
/// own, in `target/package/`: each of those builds resolves its own
/// features, so faer, nalgebra and their dependencies are compiled once per
/// package (about 9 CPU-minutes on this workspace and a few GB of disk,
/// several times the rest of the packaging). A check of all packages
/// together, with the workspace's profiles and target folder, catches the
/// same faults (a file missing from a package, an `include_str!` reaching
/// outside it, a sibling dependency without a version, a crate that only
/// builds inside the workspace) and reuses the dependencies that clippy
/// already checked: only the packaged crates are compiled. Code generation
/// of the same sources is proven by the test build; the builds without
/// default features check each library crate's own features.
pub fn package_and_verify() -> Result<(), String> {
    let Members {
        public: crates,
        private: excluded,
    } = workspace_crates()?;
    let mut args = vec!["package", "--workspace", "--no-verify"];
    for name in &excluded {
        args.extend(["--exclude", name.as_str()]);
    }
    run_cargo(&args)?;
    let packages = target_dir().join("package");
    let result = check_packages(&packages, &crates);
    if let Err(e) = std::fs::remove_dir_all(&packages) {
        eprintln!("xtask: warning: cannot remove {}: {e}", packages.display());
    }
    result
}

/// Unpacks every `.crate` of `packages` into `packages/verify/` and checks
/// them there as one workspace (see [`package_and_verify`]).
fn check_packages(packages: &Path, crates: &[(String, String)]) -> Result<(), String> {
    let verify = packages.join("verify");
    if verify.exists() {
        std::fs::remove_dir_all(&verify)
            .map_err(|e| format!("cannot clear {}: {e}", verify.display()))?;
    }
    std::fs::create_dir_all(&verify)
        .map_err(|e| format!("cannot create {}: {e}", verify.display()))?;
    let mut members = String::new();
    let mut patches = String::new();
    for (name, version) in crates {
        let file = packages.join(format!("{name}-{version}.crate"));
        let status = Command::new("tar")
            .arg("-xzf")
            .arg(&file)
            .arg("-C")
            .arg(&verify)
            .status()
            .map_err(|e| format!("cannot run tar: {e}"))?;
        if !status.success() {
            return Err(format!("cannot unpack {} ({status})", file.display()));
        }
        members.push_str(&format!("    \"{name}-{version}\",\n"));
        patches.push_str(&format!("{name} = {{ path = \"{name}-{version}\" }}\n"));
    }
    let manifest = format!(
        "# Written by `cargo xtask ci`: the packages of the workspace, checked together.\n\
         [workspace]\nresolver = \"3\"\nmembers = [\n{members}]\n\n\
         [patch.crates-io]\n{patches}\n\
         # The workspace's profiles: the dependencies checked by clippy are reused.\n{}",
        workspace_profiles()?
    );
    std::fs::write(verify.join("Cargo.toml"), manifest)
        .map_err(|e| format!("cannot write the verification workspace: {e}"))?;
    // The workspace's lock file: the packages build against the same versions.
    std::fs::copy(
        workspace_root().join("Cargo.lock"),
        verify.join("Cargo.lock"),
    )
    .map_err(|e| format!("cannot copy Cargo.lock: {e}"))?;
    let manifest_path = verify.join("Cargo.toml").display().to_string();
    let target = target_dir().display().to_string();
    run_cargo(&[
        "check",
        "--workspace",
        "--manifest-path",
        &manifest_path,
        "--target-dir",
        &target,
    ])
}
