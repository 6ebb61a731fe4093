//! `cargo xtask bench [--quick] [-p CRATE]...` runs the criterion benches
//! (their HTML report lands in `target/criterion/report/index.html`).
//!
//! `cargo xtask bench --compare [--quick] [--runs N]` times the hot paths
//! against their Python peers (`bench/peers/`) in one window: every row is
//! measured `N` times (default 3, at least 3), ours then the peer's, A B A B
//! ..., and the table of medians and ratios (the median of the per-run
//! ratios, so that a drift of the machine's speed cancels) is printed and
//! written to `target/bench-compare.json` and `target/bench-compare.md`, the
//! table of docs/performance.md. One thread everywhere: `--threads 1` for the
//! command line, single-threaded BLAS for the peers (environment variables and
//! threadpoolctl). When Python with numpy, scipy and scikit-learn cannot be
//! imported, the peers are skipped with a message and the table has no peer
//! figures. `--quick` (CI smoke use, under two minutes once built, Python
//! not needed) shortens every measurement: fewer EM iterations on both
//! sides and no N = 1e6 row, criterion's `--quick`, 2e4 GMR queries.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, SystemTime};

use serde_json::{Value, json};

use crate::tasks::{run_cargo, workspace_root};

const USAGE: &str = "usage: cargo xtask bench [--quick] [-p CRATE]...
       cargo xtask bench --compare [--quick] [--runs N]";

/// Settings of `cargo xtask bench`.
#[derive(Debug, Clone, Default)]
pub struct BenchOptions {
    /// Shorter measurements.
    pub quick: bool,
    /// Ours against the peers instead of every criterion bench.
    pub compare: bool,
    /// Repetitions of each side with `--compare` (at least 3).
    pub runs: usize,
    /// Crates whose benches to run (all when empty); not with `--compare`.
    pub packages: Vec<String>,
}

impl BenchOptions {
    /// Parses the arguments after `bench`.
    pub fn parse(mut args: impl Iterator<Item = String>) -> Result<Self, String> {
        let mut o = BenchOptions {
            runs: 3,
            ..BenchOptions::default()
        };
        while let Some(a) = args.next() {
            match a.as_str() {
                "--quick" => o.quick = true,
                "--compare" => o.compare = true,
                "--runs" => {
                    let v = args.next().ok_or("--runs needs a value")?;
                    o.runs = v
                        .parse()
                        .map_err(|_| format!("--runs {v}: not a whole number"))?;
                    if o.runs < 3 {
                        return Err(format!("--runs {v}: at least 3 runs of each side"));
                    }
                }
                "-p" | "--package" => o
                    .packages
                    .push(args.next().ok_or(format!("{a} needs a value"))?),
                "-h" | "--help" => return Err(USAGE.to_string()),
                other => return Err(format!("unknown argument {other}\n{USAGE}")),
            }
        }
        if o.compare && !o.packages.is_empty() {
            return Err(format!(
                "--compare runs its own set of benches: no -p\n{USAGE}"
            ));
        }
        Ok(o)
    }
}

/// `cargo xtask bench ...`: parses `args` and runs.
pub fn run(args: impl Iterator<Item = String>) -> Result<bool, String> {
    let o = BenchOptions::parse(args)?;
    if o.compare {
        compare(&o).map(|_| true)
    } else {
        criterion_benches(o.quick, &o.packages).map(|()| true)
    }
}

/// Workspace crates (under `crates/`) whose Cargo.toml declares a `[[bench]]`.
pub fn crates_with_benches() -> Vec<String> {
    let mut out = Vec::new();
    let Ok(rd) = std::fs::read_dir(workspace_root().join("crates")) else {
        return out;
    };
    for e in rd.filter_map(Result::ok) {
        let toml = e.path().join("Cargo.toml");
        if std::fs::read_to_string(&toml).is_ok_and(|t| t.contains("[[bench]]")) {
            out.push(e.file_name().to_string_lossy().into_owned());
        }
    }
    out.sort();
    out
}

/// Criterion's options for a full or a quick measurement.
fn criterion_args(quick: bool) -> Vec<&'static str> {
    if quick {
        vec![
            "--quick",
            "--warm-up-time",
            "0.5",
            "--measurement-time",
            "1",
        ]
    } else {
        vec!["--warm-up-time", "1", "--measurement-time", "3"]
    }
}

/// Runs `cargo bench` for `packages` (or every crate with benches).
pub fn criterion_benches(quick: bool, packages: &[String]) -> Result<(), String> {
    let list = if packages.is_empty() {
        crates_with_benches()
    } else {
        packages.to_vec()
    };
    if list.is_empty() {
        eprintln!("xtask: no crate has benchmarks");
        return Ok(());
    }
    for p in &list {
        let mut args = vec!["bench", "-p", p.as_str(), "--bench", "*"];
        if quick {
            args.push("--");
            args.extend(criterion_args(true));
        }
        run_cargo(&args)?;
    }
    let report = workspace_root().join("target/criterion/report/index.html");
    if report.exists() {
        eprintln!("xtask: criterion report: {}", report.display());
    }
    Ok(())
}

/// What a row's figures are held against.
#[derive(Debug, Clone, Copy)]
enum Target {
    /// peer / ours at least this.
    RatioAtLeast(f64),
    /// ours at most this (in the row's unit).
    AtMost(f64),
}

/// One line of the table.
#[derive(Debug, Clone)]
struct Row {
    key: &'static str,
    work: &'static str,
    unit: &'static str,
    ours: Vec<f64>,
    peer_name: &'static str,
    peer: Vec<f64>,
    target: Target,
    /// One-minute load average when each run of the row started.
    loads: Vec<f64>,
}

impl Row {
    fn new(key: &'static str, work: &'static str, unit: &'static str, target: Target) -> Self {
        Self {
            key,
            work,
            unit,
            ours: Vec::new(),
            peer_name: "",
            peer: Vec::new(),
            target,
            loads: Vec::new(),
        }
    }

    fn with_peer(mut self, name: &'static str) -> Self {
        self.peer_name = name;
        self
    }

    /// Median of the per-run ratios peer / ours (runs paired in order).
    fn ratio(&self) -> Option<f64> {
        let r: Vec<f64> = self
            .ours
            .iter()
            .zip(&self.peer)
            .map(|(o, p)| p / o)
            .collect();
        median(&r)
    }

    fn status(&self) -> &'static str {
        let met = match self.target {
            Target::RatioAtLeast(t) => self.ratio().map(|r| r >= t),
            Target::AtMost(t) => median(&self.ours).map(|m| m <= t),
        };
        match met {
            Some(true) => "met",
            Some(false) => "not met",
            None => "no peer",
        }
    }

    /// The range of the load averages of the runs, "a-b".
    fn load_text(&self) -> String {
        let lo = self.loads.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self.loads.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() && hi.is_finite() {
            format!("{lo:.1}-{hi:.1}")
        } else {
            "?".into()
        }
    }

    /// The commands that measure the row by hand.
    fn reproduce(&self) -> &'static str {
        match self.key {
            "em_1e5" | "em_1e5_cpu" | "em_1e6" | "em_1e6_cpu" => {
                "`stiffness gmm fit --threads 1 --tol 0 --init START --max-iter A`, then B; \
                 `python3 bench/peers/gmm_sklearn.py --json --n N --iters A B`"
            }
            "gmr_single" => {
                "`cargo bench -p gmr --bench gmr -- gmr/predict_into`; `python3 bench/peers/gmr_python.py`"
            }
            "gmr_batch" => {
                "`stiffness gmr --threads 1 ...`; `python3 bench/peers/gmr_python.py --json`"
            }
            "gains_at" => "`cargo bench -p stiffness-learn --bench gains_at`",
            "care_n8" | "dare_n8" | "care_n12" | "dare_n12" | "finite_n8" => {
                "`cargo bench -p riccati --bench riccati`; `python3 bench/peers/riccati_scipy.py`"
            }
            "learn_planar" | "learn_planar_cpu" => {
                "`stiffness learn --demos fixtures/arm/planar/DEMOS.csv --no-report --threads 1`"
            }
            "learn_26k" | "learn_26k_cpu" => {
                "`stiffness demo --rate 100`, then `stiffness learn --demos demos.csv --no-report --threads 1`"
            }
            _ => "",
        }
    }

    fn target_text(&self) -> String {
        match self.target {
            Target::RatioAtLeast(t) => format!(">= {t}x"),
            Target::AtMost(t) => format!("<= {} {}", fmt_num(t), self.unit),
        }
    }
}

/// The median (mean of the middle two for an even count); `None` if empty.
fn median(v: &[f64]) -> Option<f64> {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return None;
    }
    s.sort_by(f64::total_cmp);
    let n = s.len();
    Some(if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    })
}

/// Three significant digits.
fn fmt_num(x: f64) -> String {
    let a = x.abs();
    if a >= 100.0 {
        format!("{x:.0}")
    } else if a >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.2}")
    }
}

/// Runs a command, returns its standard output; error with its standard
/// error's end when it fails.
fn output(cmd: &mut Command) -> Result<String, String> {
    let shown = format!("{cmd:?}");
    let out = cmd
        .output()
        .map_err(|e| format!("cannot run {shown}: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let tail: Vec<&str> = err.lines().rev().take(6).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        return Err(format!(
            "{shown} failed ({}):\n{}",
            out.status,
            tail.join("\n")
        ));
    }
    String::from_utf8(out.stdout).map_err(|e| format!("{shown}: output is not UTF-8: {e}"))
}

/// User + system CPU seconds of the finished child processes of this process
/// so far (`/proc/self/stat`, fields cutime and cstime, in 1/100 s); `None`
/// where there is no such file.
fn children_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name, which is in parentheses: state is
    // field 3, cutime and cstime are fields 16 and 17.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i - 3).and_then(|v| v.parse::<f64>().ok());
    Some((ticks(16)? + ticks(17)?) / 100.0)
}

/// [`output`], and the CPU seconds (user + system) the command used.
fn output_cpu(cmd: &mut Command) -> Result<(String, Option<f64>), String> {
    let before = children_cpu_seconds();
    let text = output(cmd)?;
    let cpu = before.zip(children_cpu_seconds()).map(|(a, b)| b - a);
    Ok((text, cpu))
}

/// The last line of `text` that parses as a JSON object.
fn last_json(text: &str, what: &str) -> Result<Value, String> {
    text.lines()
        .rev()
        .find_map(|l| {
            serde_json::from_str::<Value>(l.trim())
                .ok()
                .filter(Value::is_object)
        })
        .ok_or_else(|| format!("{what}: no JSON object in its output:\n{text}"))
}

fn field(v: &Value, key: &str, what: &str) -> Result<f64, String> {
    v.get(key)
        .and_then(Value::as_f64)
        .ok_or_else(|| format!("{what}: no number `{key}` in {v}"))
}

/// The Python interpreter of the peers, if numpy, scipy and scikit-learn
/// import; otherwise why not.
fn python() -> Result<(String, String), String> {
    let py = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let probe = "import numpy, scipy, sklearn; print(numpy.__version__, scipy.__version__, sklearn.__version__)";
    match output(Command::new(&py).args(["-c", probe])) {
        Ok(v) => Ok((py, v.trim().to_string())),
        Err(e) => Err(format!(
            "Python peers skipped: `{py}` cannot import numpy, scipy and scikit-learn \
             (pip install numpy scipy scikit-learn threadpoolctl, or set PYTHON): {e}"
        )),
    }
}

/// A Python peer script with single-threaded BLAS.
fn peer(py: &str, script: &str) -> Command {
    let mut c = Command::new(py);
    c.arg(workspace_root().join("bench/peers").join(script));
    for v in ["OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"] {
        c.env(v, "1");
    }
    c
}

/// Median estimates (in the bench's own unit, ns) of every criterion
/// benchmark written since `since`, by full id ("group/function").
fn criterion_estimates(since: SystemTime) -> Result<BTreeMap<String, f64>, String> {
    let mut out = BTreeMap::new();
    let mut stack = vec![workspace_root().join("target/criterion")];
    while let Some(dir) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in rd.filter_map(Result::ok) {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            if p.file_name().is_none_or(|n| n != "benchmark.json")
                || p.parent()
                    .and_then(Path::file_name)
                    .is_none_or(|n| n != "new")
            {
                continue;
            }
            let est = p.with_file_name("estimates.json");
            let fresh = std::fs::metadata(&est)
                .and_then(|m| m.modified())
                .is_ok_and(|t| t >= since);
            if !fresh {
                continue;
            }
            let read = |f: &Path| -> Result<Value, String> {
                let text =
                    std::fs::read_to_string(f).map_err(|e| format!("{}: {e}", f.display()))?;
                serde_json::from_str(&text).map_err(|e| format!("{}: {e}", f.display()))
            };
            let id = read(&p)?
                .get("full_id")
                .and_then(Value::as_str)
                .map(str::to_string);
            let median = read(&est)?
                .pointer("/median/point_estimate")
                .and_then(Value::as_f64);
            if let (Some(id), Some(m)) = (id, median) {
                out.insert(id, m);
            }
        }
    }
    Ok(out)
}

/// Runs the criterion benches of `package` matching `filter` and returns
/// their medians (ns) by full id.
fn criterion_run(
    package: &str,
    bench: &str,
    filter: &str,
    quick: bool,
) -> Result<BTreeMap<String, f64>, String> {
    let since = SystemTime::now() - Duration::from_secs(1);
    let mut args = vec!["bench", "-q", "-p", package, "--bench", bench, "--"];
    args.extend(criterion_args(quick));
    args.push(filter);
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    output(
        Command::new(cargo)
            .args(&args)
            .current_dir(workspace_root()),
    )?;
    criterion_estimates(since)
}

fn estimate(m: &BTreeMap<String, f64>, id: &str) -> Result<f64, String> {
    m.get(id)
        .copied()
        .ok_or_else(|| format!("criterion wrote no estimate for `{id}`"))
}

/// Today's date (UTC) as YYYY-MM-DD.
fn today() -> String {
    let days = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() / 86_400) as i64;
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The CPU's model name and the number of processors.
fn cpu() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = info
        .lines()
        .find_map(|l| l.strip_prefix("model name"))
        .and_then(|l| l.split_once(':'))
        .map_or("unknown CPU", |(_, m)| m.trim())
        .to_string();
    let n = std::thread::available_parallelism().map_or(0, usize::from);
    format!("{model}, {n} processors")
}

/// The one-minute load average now (NaN where unknown).
fn load_now() -> f64 {
    loadavg().parse().unwrap_or(f64::NAN)
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into())
}

/// The fixed inputs of the comparison, written once.
struct Inputs {
    dir: PathBuf,
    bin: PathBuf,
    em: Vec<(usize, PathBuf, Value)>,
    start: PathBuf,
    gmr_model: PathBuf,
    gmr_queries: PathBuf,
    gmr_n: usize,
    /// DEMOS.csv of 8 synthetic demos x ~400 samples x 8 markers (26k rows).
    demos_26k: PathBuf,
}

fn prepare(quick: bool) -> Result<Inputs, String> {
    let root = workspace_root();
    run_cargo(&["build", "--release", "-q", "-p", "stiffness-cli"])?;
    run_cargo(&[
        "build",
        "--release",
        "-q",
        "-p",
        "gmm-em",
        "--example",
        "em_data",
    ])?;
    run_cargo(&[
        "build",
        "--release",
        "-q",
        "-p",
        "gmr",
        "--example",
        "gmr_data",
    ])?;
    run_cargo(&["bench", "--no-run", "-q", "-p", "gmr", "--bench", "gmr"])?;
    run_cargo(&[
        "bench", "--no-run", "-q", "-p", "riccati", "--bench", "riccati",
    ])?;
    run_cargo(&[
        "bench",
        "--no-run",
        "-q",
        "-p",
        "stiffness-learn",
        "--bench",
        "gains_at",
    ])?;
    let dir = root.join("target/bench-compare");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let examples = root.join("target/release/examples");
    let start = dir.join("em_start.json");
    let mut em = Vec::new();
    // --quick (CI smoke use) leaves out the 1e6-row set: writing and reading
    // it alone takes longer than the rest of the quick comparison.
    let sizes: &[usize] = if quick {
        &[100_000]
    } else {
        &[100_000, 1_000_000]
    };
    for &n in sizes {
        let csv = dir.join(format!("em_{n}.csv"));
        let text = output(Command::new(examples.join("em_data")).args([
            &n.to_string(),
            "10",
            &csv.to_string_lossy(),
            &start.to_string_lossy(),
        ]))?;
        em.push((n, csv, last_json(&text, "em_data")?));
    }
    let gmr_n = if quick { 20_000 } else { 100_000 };
    let gmr_model = dir.join("gmr_model.json");
    let gmr_queries = dir.join("gmr_queries.csv");
    output(Command::new(examples.join("gmr_data")).args([
        &gmr_n.to_string(),
        &*gmr_model.to_string_lossy(),
        &*gmr_queries.to_string_lossy(),
    ]))?;
    // `stiffness demo --rate 100`: 8 demos of ~400 samples of 8 markers.
    let demo_dir = dir.join("demo26k");
    let _ = std::fs::remove_dir_all(&demo_dir);
    output(Command::new(root.join("target/release/stiffness")).args([
        "demo",
        "--out",
        &demo_dir.to_string_lossy(),
        "--rate",
        "100",
        "--threads",
        "1",
    ]))?;
    Ok(Inputs {
        demos_26k: demo_dir.join("demos.csv"),
        dir,
        bin: root.join("target/release/stiffness"),
        em,
        start,
        gmr_model,
        gmr_queries,
        gmr_n,
    })
}

/// `stiffness gmm fit` seconds of `iters` iterations from the fixed start
/// (its fit_seconds), and the CPU seconds of the whole command.
fn fit_seconds(inp: &Inputs, data: &Path, iters: usize) -> Result<(f64, Option<f64>), String> {
    let out = inp.dir.join("em_fit.json");
    let (text, cpu) = output_cpu(Command::new(&inp.bin).args([
        "gmm",
        "fit",
        "--data",
        &data.to_string_lossy(),
        "--components",
        "10",
        "--init",
        &inp.start.to_string_lossy(),
        "--max-iter",
        &iters.to_string(),
        "--tol",
        "0",
        "--out",
        &out.to_string_lossy(),
        "--threads",
        "1",
    ]))?;
    let v = last_json(&text, "stiffness gmm fit")?;
    let got = field(&v, "iterations", "stiffness gmm fit")?;
    if got != iters as f64 {
        return Err(format!(
            "stiffness gmm fit ran {got} iterations, not {iters}"
        ));
    }
    Ok((field(&v, "fit_seconds", "stiffness gmm fit")?, cpu))
}

/// `cargo xtask bench --compare`. Returns the rows written.
fn compare(o: &BenchOptions) -> Result<Vec<Value>, String> {
    let quick = o.quick;
    let py = match python() {
        Ok((py, versions)) => {
            eprintln!("xtask: peers: {py} (numpy, scipy, scikit-learn {versions})");
            Some((py, versions))
        }
        Err(e) => {
            eprintln!("xtask: {e}");
            None
        }
    };
    let inp = prepare(quick)?;
    let load_before = loadavg();
    // Iteration pairs (A, B): per iteration = (t(B) - t(A)) / (B - A).
    let em_iters: [(usize, usize); 2] = if quick {
        [(1, 6), (1, 3)]
    } else {
        [(1, 21), (1, 6)]
    };
    let mut rows = vec![
        Row::new(
            "em_1e5",
            "EM iteration, N = 1e5, D = 6, K = 10 (`gmm fit`)",
            "ms",
            Target::RatioAtLeast(20.0),
        )
        .with_peer("scikit-learn"),
        Row::new(
            "em_1e6",
            "EM iteration, N = 1e6, D = 6, K = 10 (`gmm fit`)",
            "ms",
            Target::RatioAtLeast(20.0),
        )
        .with_peer("scikit-learn"),
        Row::new(
            "em_1e5_cpu",
            "EM iteration, N = 1e5, CPU time (whole `gmm fit` process)",
            "ms",
            Target::RatioAtLeast(20.0),
        )
        .with_peer("scikit-learn"),
        Row::new(
            "em_1e6_cpu",
            "EM iteration, N = 1e6, CPU time (whole `gmm fit` process)",
            "ms",
            Target::RatioAtLeast(20.0),
        )
        .with_peer("scikit-learn"),
        Row::new(
            "gmr_single",
            "GMR one query, K = 10, 2 -> 4 (criterion)",
            "ns",
            Target::AtMost(100.0),
        )
        .with_peer("numpy, one query"),
        Row::new(
            "gmr_batch",
            "GMR batch per query, K = 10, 2 -> 4 (`gmr`)",
            "ns",
            Target::AtMost(150.0),
        )
        .with_peer("numpy, vectorised"),
        Row::new(
            "gains_at",
            "`Model::gains_at`, one query of Kp, Kv of both systems, 100 x 20 grid (criterion)",
            "ns",
            Target::AtMost(1000.0),
        ),
        Row::new(
            "care_n8",
            "CARE, double integrator n = 8",
            "us",
            Target::RatioAtLeast(25.0),
        )
        .with_peer("SciPy"),
        Row::new(
            "dare_n8",
            "DARE, double integrator n = 8",
            "us",
            Target::RatioAtLeast(25.0),
        )
        .with_peer("SciPy"),
        Row::new(
            "care_n12",
            "CARE, double integrator n = 12",
            "us",
            Target::RatioAtLeast(25.0),
        )
        .with_peer("SciPy"),
        Row::new(
            "dare_n12",
            "DARE, double integrator n = 12",
            "us",
            Target::RatioAtLeast(25.0),
        )
        .with_peer("SciPy"),
        Row::new(
            "finite_n8",
            "finite-discrete recursion, n = 8, T = 1000",
            "us",
            Target::RatioAtLeast(20.0),
        )
        .with_peer("NumPy loop"),
        Row::new(
            "learn_planar",
            "`learn` on fixtures/arm/planar, `--no-report` (learn_seconds)",
            "s",
            Target::AtMost(0.12),
        ),
        Row::new(
            "learn_26k",
            "`learn` on 8 demos x ~400 samples x 8 markers (26k rows), `--no-report` (learn_seconds)",
            "s",
            Target::AtMost(0.2),
        ),
        Row::new(
            "learn_planar_cpu",
            "`learn` on fixtures/arm/planar, CPU time of the whole process (reading, writing included)",
            "s",
            Target::AtMost(0.12),
        ),
        Row::new(
            "learn_26k_cpu",
            "`learn` on the 26k rows, CPU time of the whole process (reading, writing included)",
            "s",
            Target::AtMost(0.2),
        ),
    ];
    let idx = |key: &str| rows.iter().position(|r| r.key == key).unwrap_or(0);
    let (e5, e6, gs, gb) = (
        idx("em_1e5"),
        idx("em_1e6"),
        idx("gmr_single"),
        idx("gmr_batch"),
    );
    let (e5c, e6c) = (idx("em_1e5_cpu"), idx("em_1e6_cpu"));
    let ga = idx("gains_at");
    let learn_rows = [
        (
            idx("learn_planar"),
            idx("learn_planar_cpu"),
            workspace_root().join("fixtures/arm/planar/DEMOS.csv"),
        ),
        (
            idx("learn_26k"),
            idx("learn_26k_cpu"),
            inp.demos_26k.clone(),
        ),
    ];
    let riccati_rows = [
        (idx("care_n8"), "are/care_di_n8", "care_di_n8"),
        (idx("dare_n8"), "are/dare_di_n8", "dare_di_n8"),
        (idx("care_n12"), "are/care_di_n12", "care_di_n12"),
        (idx("dare_n12"), "are/dare_di_n12", "dare_di_n12"),
        (
            idx("finite_n8"),
            "finite/discrete_n8_T1000_faer",
            "discrete_n8_T1000_numpy",
        ),
    ];
    let riccati_filter = "^(are/(care|dare)_di_n(8|12)|finite/discrete_n8_T1000_faer)$";
    let mut checked_data = false;
    for run in 0..o.runs {
        eprintln!("xtask: run {} of {} (load {})", run + 1, o.runs, loadavg());
        let load = load_now();
        for r in &mut rows {
            r.loads.push(load);
        }
        // EM, both sizes.
        let slots = [(e5, e5c), (e6, e6c)];
        for ((slot, cpu_slot), (n, csv, sums)) in slots.into_iter().zip(&inp.em) {
            let (a, b) = if *n == 100_000 {
                em_iters[0]
            } else {
                em_iters[1]
            };
            let (ta, ca) = fit_seconds(&inp, csv, a)?;
            let (tb, cb) = fit_seconds(&inp, csv, b)?;
            rows[slot].ours.push((tb - ta) / (b - a) as f64 * 1e3);
            if let (Some(ca), Some(cb)) = (ca, cb) {
                rows[cpu_slot].ours.push((cb - ca) / (b - a) as f64 * 1e3);
            }
            if let Some((py, _)) = &py {
                let text = output(peer(py, "gmm_sklearn.py").args([
                    "--json",
                    "--n",
                    &n.to_string(),
                    "--iters",
                    &a.to_string(),
                    &b.to_string(),
                ]))?;
                let v = last_json(&text, "gmm_sklearn.py")?;
                if !checked_data {
                    for key in ["sum", "sumsq"] {
                        let (x, y) = (
                            field(&v, key, "gmm_sklearn.py")?,
                            field(sums, key, "em_data")?,
                        );
                        if (x - y).abs() > 1e-9 * y.abs().max(1.0) {
                            return Err(format!(
                                "the peer's data differ from ours ({key}: {x} vs {y}): \
                                 bench/peers/gmm_sklearn.py and crates/gmm-em/benches/common must agree"
                            ));
                        }
                    }
                }
                rows[slot]
                    .peer
                    .push(field(&v, "ms_per_iter_wall", "gmm_sklearn.py")?);
                rows[cpu_slot]
                    .peer
                    .push(field(&v, "ms_per_iter_cpu", "gmm_sklearn.py")?);
            }
        }
        checked_data = true;
        // GMR: one query (criterion), a batch through the command line.
        let est = criterion_run("gmr", "gmr", "^gmr/predict_into", quick)?;
        rows[gs]
            .ours
            .push(estimate(&est, "gmr/predict_into K10 I2 O4")?);
        let out = inp.dir.join("gmr_out.csv");
        let text = output(Command::new(&inp.bin).args([
            "gmr",
            "--model",
            &inp.gmr_model.to_string_lossy(),
            "--inputs",
            "0,1",
            "--query",
            &inp.gmr_queries.to_string_lossy(),
            "--out",
            &out.to_string_lossy(),
            "--threads",
            "1",
        ]))?;
        let v = last_json(&text, "stiffness gmr")?;
        rows[gb]
            .ours
            .push(field(&v, "predict_seconds", "stiffness gmr")? / inp.gmr_n as f64 * 1e9);
        if let Some((py, _)) = &py {
            let text = output(peer(py, "gmr_python.py").args([
                "--json",
                "--model",
                &inp.gmr_model.to_string_lossy(),
                "--query",
                &inp.gmr_queries.to_string_lossy(),
            ]))?;
            let v = last_json(&text, "gmr_python.py")?;
            rows[gs]
                .peer
                .push(field(&v, "single_ns_per_query", "gmr_python.py")?);
            rows[gb]
                .peer
                .push(field(&v, "batch_ns_per_query", "gmr_python.py")?);
        }
        // The gains a controller queries every tick.
        let est = criterion_run("stiffness-learn", "gains_at", "^gains_at/", quick)?;
        rows[ga]
            .ours
            .push(estimate(&est, "gains_at/gains_at 100x20")?);
        // Riccati.
        let est = criterion_run("riccati", "riccati", riccati_filter, quick)?;
        let peer_est = match &py {
            Some((py, _)) => {
                let mut c = peer(py, "riccati_scipy.py");
                if quick {
                    c.arg("--quick");
                }
                Some(last_json(&output(&mut c)?, "riccati_scipy.py")?)
            }
            None => None,
        };
        for (r, id, peer_key) in riccati_rows {
            rows[r].ours.push(estimate(&est, id)? / 1e3);
            if let Some(v) = &peer_est {
                rows[r].peer.push(field(v, peer_key, "riccati_scipy.py")?);
            }
        }
        // learn.
        for (wall_slot, cpu_slot, demos) in &learn_rows {
            let out = inp.dir.join(format!("learn_{run}"));
            let _ = std::fs::remove_dir_all(&out);
            let (text, cpu) = output_cpu(Command::new(&inp.bin).args([
                "learn",
                "--demos",
                &demos.to_string_lossy(),
                "--out",
                &out.to_string_lossy(),
                "--no-report",
                "--threads",
                "1",
            ]))?;
            let v = last_json(&text, "stiffness learn")?;
            rows[*wall_slot]
                .ours
                .push(field(&v, "learn_seconds", "stiffness learn")?);
            if let Some(cpu) = cpu {
                rows[*cpu_slot].ours.push(cpu);
            }
            let _ = std::fs::remove_dir_all(&out);
        }
    }
    let load_after = loadavg();

    let date = today();
    let cpu = cpu();
    let peers = py.as_ref().map_or(
        "none (Python with numpy, scipy and scikit-learn not found)".to_string(),
        |(p, v)| format!("{p}: numpy, scipy, scikit-learn {v}"),
    );
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Measured {date} on {cpu} by `cargo xtask bench --compare{}` ({} runs of each side, \
         interleaved; load average {load_before} before, {load_after} after; one thread; peers: {peers}). \
         Ours and peer columns are medians over the runs, the ratio is the median of the \
         per-run ratios peer / ours.\n",
        if quick { " --quick" } else { "" },
        o.runs
    );
    let _ = writeln!(
        md,
        "| work | ours | peer | peer / ours | target | status | load | reproduce |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
    let mut json_rows = Vec::new();
    let skipped: Vec<&str> = rows
        .iter()
        .filter(|r| r.ours.is_empty())
        .map(|r| r.work)
        .collect();
    for r in rows.iter().filter(|r| !r.ours.is_empty()) {
        let ours = median(&r.ours);
        let peer = median(&r.peer);
        let ratio = r.ratio();
        let cell =
            |m: Option<f64>| m.map_or("—".to_string(), |m| format!("{} {}", fmt_num(m), r.unit));
        let peer_cell = match peer {
            Some(p) => format!("{} {} {}", r.peer_name, fmt_num(p), r.unit),
            None => "—".into(),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            r.work,
            cell(ours),
            peer_cell,
            ratio.map_or("—".to_string(), |x| format!("{}x", fmt_num(x))),
            r.target_text(),
            r.status(),
            r.load_text(),
            r.reproduce()
        );
        json_rows.push(json!({
            "key": r.key,
            "work": r.work,
            "unit": r.unit,
            "ours": {"runs": r.ours, "median": ours},
            "peer": if r.peer.is_empty() { Value::Null } else {
                json!({"name": r.peer_name, "runs": r.peer, "median": peer})
            },
            "ratio_peer_over_ours": ratio,
            "target": r.target_text(),
            "status": r.status(),
            "load_average_runs": r.loads,
            "reproduce": r.reproduce(),
        }));
    }
    let em_note = format!(
        "\nEM: `stiffness gmm fit --threads 1 --tol 0` from a fixed start, fit_seconds of {} minus {} \
         iterations (N = 1e5) and {} minus {} (N = 1e6), per iteration; scikit-learn \
         GaussianMixture(covariance_type=\"full\") from the same start on the same data (checked by \
         checksum), timed the same way. GMR batch: `stiffness gmr --threads 1` predict_seconds / {} \
         queries; numpy peer vectorised over the same queries. CARE/DARE/finite: criterion medians \
         vs SciPy / NumPy best-of-repeats per call. learn: no peer. CPU rows: user + system \
         seconds of the finished processes (1/100 s ticks; for EM the difference of the two \
         runs, so reading the data cancels), the peer's process_time the same way; on a loaded \
         machine they show the work done where the wall-clock rows show the share of the \
         processors the run got.\n",
        em_iters[0].1, em_iters[0].0, em_iters[1].1, em_iters[1].0, inp.gmr_n
    );
    md.push_str(&em_note);
    if !skipped.is_empty() {
        let _ = writeln!(md, "\nNot measured with --quick: {}.", skipped.join("; "));
    }
    if py.is_none() {
        let _ = writeln!(
            md,
            "\nNo peer figures: Python with numpy, scipy and scikit-learn was not found, so \
             only the absolute targets were checked."
        );
    }
    let report = json!({
        "date": date,
        "cpu": cpu,
        "quick": quick,
        "runs": o.runs,
        "load_average": {"before": load_before, "after": load_after},
        "peers": peers,
        "rows": json_rows,
    });
    let root = workspace_root();
    let (jp, mp) = (
        root.join("target/bench-compare.json"),
        root.join("target/bench-compare.md"),
    );
    let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    std::fs::write(&jp, text + "\n").map_err(|e| format!("{}: {e}", jp.display()))?;
    std::fs::write(&mp, &md).map_err(|e| format!("{}: {e}", mp.display()))?;
    print_table(&md);
    eprintln!("xtask: wrote {} and {}", jp.display(), mp.display());
    Ok(json_rows)
}

#[allow(clippy::print_stdout, reason = "the table is the command's output")]
fn print_table(md: &str) {
    println!("{md}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_parse_and_reject() {
        let p = |a: &[&str]| BenchOptions::parse(a.iter().map(|s| s.to_string()));
        let o = p(&["--compare", "--quick", "--runs", "5"]).expect("valid");
        assert!(o.compare && o.quick && o.runs == 5);
        assert_eq!(p(&[]).expect("valid").runs, 3);
        assert!(p(&["--runs", "2"]).is_err());
        assert!(p(&["--runs", "x"]).is_err());
        assert!(p(&["--compare", "-p", "gmr"]).is_err());
        assert!(p(&["--frobnicate"]).is_err());
    }

    #[test]
    fn medians_and_ratios() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&[]), None);
        let mut r = Row::new("k", "w", "ms", Target::RatioAtLeast(20.0));
        r.ours = vec![1.0, 2.0, 4.0];
        r.peer = vec![30.0, 30.0, 30.0];
        // Per-run ratios 30, 15, 7.5: the median is 15, not 30 / 2.
        assert_eq!(r.ratio(), Some(15.0));
        assert_eq!(r.status(), "not met");
        let mut t = Row::new("k", "w", "ns", Target::AtMost(100.0));
        t.ours = vec![90.0, 120.0, 95.0];
        assert_eq!(t.status(), "met");
        assert_eq!(t.target_text(), "<= 100 ns");
    }

    #[test]
    fn civil_date_is_plausible() {
        let d = today();
        assert_eq!(d.len(), 10);
        assert!(d.starts_with("20"), "{d}");
    }
}
