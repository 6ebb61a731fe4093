//! The case runner: every case folder under `fixtures/oracle/` is run through
//! the binary in a private copy and compared with its `expect.json` (a
//! faithful port of `check_contract.py`).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::check::{Fail, check_fields};
use crate::outputs::check_output;

/// Text that must never appear in a run's output.
pub const PANIC_MARKERS: [&str; 3] = ["panicked at", "RUST_BACKTRACE", "stack backtrace:"];

/// Default time limit per case.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(60);

/// The outcome of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    /// The case folder's name.
    pub name: String,
    /// `None` when the case passed, otherwise why it failed.
    pub failure: Option<String>,
    /// Wall-clock seconds of the run (`None` when it did not run).
    pub seconds: Option<f64>,
}

impl CaseResult {
    /// Whether the case passed.
    pub fn passed(&self) -> bool {
        self.failure.is_none()
    }

    /// `PASS name` or `FAIL name: reason`.
    pub fn line(&self) -> String {
        match &self.failure {
            None => format!("PASS {}", self.name),
            Some(r) => format!("FAIL {}: {r}", self.name),
        }
    }
}

/// Options of a run.
#[derive(Debug, Clone)]
pub struct Options {
    /// Time limit per case; the process is killed after it.
    pub timeout: Duration,
    /// Keep each case's work folder (its path goes to standard error).
    pub keep: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            timeout: DEFAULT_TIMEOUT,
            keep: false,
        }
    }
}

/// Names of the case folders (those holding a `cmd.json`) under `cases_dir`
/// whose name contains `filter`, sorted.
pub fn case_names(cases_dir: &Path, filter: &str) -> Result<Vec<String>, String> {
    let rd = std::fs::read_dir(cases_dir)
        .map_err(|e| format!("cannot read the cases folder {}: {e}", cases_dir.display()))?;
    let mut names: Vec<String> = rd
        .filter_map(Result::ok)
        .filter(|e| e.path().join("cmd.json").is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(filter))
        .collect();
    names.sort();
    Ok(names)
}

/// Runs every case of `cases_dir` whose name contains `filter` through
/// `binary`, with the default options. An unreadable `cases_dir` gives one
/// failed result naming it.
pub fn run_all(binary: &Path, cases_dir: &Path, filter: &str) -> Vec<CaseResult> {
    run_all_with(binary, cases_dir, filter, &Options::default(), |_| {})
}

/// [`run_all`] with options, calling `each` with every result as it comes.
pub fn run_all_with(
    binary: &Path,
    cases_dir: &Path,
    filter: &str,
    opts: &Options,
    mut each: impl FnMut(&CaseResult),
) -> Vec<CaseResult> {
    let names = match case_names(cases_dir, filter) {
        Ok(n) => n,
        Err(e) => {
            let r = CaseResult {
                name: cases_dir.display().to_string(),
                failure: Some(e),
                seconds: None,
            };
            each(&r);
            return vec![r];
        }
    };
    names
        .into_iter()
        .map(|name| {
            let dir = cases_dir.join(&name);
            let r = match run_case(binary, &dir, opts) {
                Ok(s) => CaseResult {
                    name,
                    failure: None,
                    seconds: Some(s),
                },
                Err((reason, secs)) => CaseResult {
                    name,
                    failure: Some(reason),
                    seconds: secs,
                },
            };
            each(&r);
            r
        })
        .collect()
}

fn read_json(path: &Path) -> Result<Value, Fail> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("checker error: cannot read {}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("checker error: {}: {e}", path.display()))
}

/// A fresh, empty temporary folder.
fn temp_dir() -> Result<PathBuf, Fail> {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let p = std::env::temp_dir().join(format!("stiffness-case-{}-{n}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&p)
        .map_err(|e| format!("checker error: cannot create {}: {e}", p.display()))?;
    Ok(p)
}

fn copy_case(from: &Path, to: &Path, top: bool) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        let name = entry.file_name();
        if top && (name == "expect.json" || name == "cmd.json") {
            continue;
        }
        let (src, dst) = (entry.path(), to.join(&name));
        if entry.file_type()?.is_dir() {
            copy_case(&src, &dst, false)?;
        } else {
            std::fs::copy(&src, &dst)?;
        }
    }
    Ok(())
}

/// An argument of cmd.json as text (strings as they are, other values as
/// Python's `str` would print the common ones).
fn arg_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Bool(true) => "True".into(),
        Value::Bool(false) => "False".into(),
        Value::Null => "None".into(),
        other => other.to_string(),
    }
}

/// What a run produced.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn run_binary(binary: &Path, args: &[String], cwd: &Path, timeout: Duration) -> Result<Run, Fail> {
    let mut child = Command::new(binary)
        .args(args)
        .current_dir(cwd)
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run {}: {e}", binary.display()))?;
    let reader = |pipe: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            if let Some(mut p) = pipe {
                let _ = p.read_to_end(&mut buf);
            }
            buf
        })
    };
    let out = reader(
        child
            .stdout
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let err = reader(
        child
            .stderr
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let start = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break s,
            Ok(None) if start.elapsed() > timeout => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("timed out after {} s", timeout.as_secs_f64()));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return Err(format!("cannot wait for {}: {e}", binary.display())),
        }
    };
    let text = |h: std::thread::JoinHandle<Vec<u8>>| {
        String::from_utf8_lossy(&h.join().unwrap_or_default()).into_owned()
    };
    Ok(Run {
        code: status.code(),
        stdout: text(out),
        stderr: text(err),
    })
}

/// Runs one case folder; `Ok(seconds)` when it passes, otherwise the reason
/// (and the seconds when the binary ran).
pub fn run_case(
    binary: &Path,
    case_dir: &Path,
    opts: &Options,
) -> Result<f64, (Fail, Option<f64>)> {
    let no_time = |e: Fail| (e, None);
    let cmd = read_json(&case_dir.join("cmd.json")).map_err(no_time)?;
    let exp = read_json(&case_dir.join("expect.json")).map_err(no_time)?;
    let args: Vec<String> = cmd
        .get("args")
        .and_then(Value::as_array)
        .ok_or_else(|| no_time("checker error: cmd.json has no \"args\" array".into()))?
        .iter()
        .map(arg_text)
        .collect();
    let tmp = temp_dir().map_err(no_time)?;
    let case_name = case_dir
        .file_name()
        .map_or_else(|| "case".into(), |n| n.to_owned());
    let work = tmp.join(case_name);
    let result = (|| {
        copy_case(case_dir, &work, true)
            .map_err(|e| no_time(format!("checker error: cannot copy the case: {e}")))?;
        let t0 = Instant::now();
        let run = run_binary(binary, &args, &work, opts.timeout).map_err(no_time)?;
        let secs = t0.elapsed().as_secs_f64();
        check_run(&run, &exp, &work).map_err(|e| (e, Some(secs)))?;
        Ok(secs)
    })();
    if opts.keep {
        eprintln!("kept {}", tmp.display());
    } else {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    result
}

fn check_run(run: &Run, exp: &Value, work: &Path) -> Result<(), Fail> {
    for mark in PANIC_MARKERS {
        if run.stdout.contains(mark) || run.stderr.contains(mark) {
            let line = run
                .stderr
                .lines()
                .find(|l| l.contains(mark))
                .unwrap_or(mark);
            let line: String = line.trim().chars().take(160).collect();
            return Err(format!("panic text '{mark}' in output: {line}"));
        }
    }
    let want = exp.get("exit").and_then(Value::as_i64).unwrap_or(0);
    let code = run.code.map_or(-1, i64::from);
    let first_err: String = run
        .stderr
        .lines()
        .next()
        .unwrap_or_default()
        .trim()
        .chars()
        .take(160)
        .collect();
    if want != 0 {
        if code != want {
            let what = if first_err.is_empty() {
                "no stderr".to_string()
            } else {
                format!("stderr: {first_err}")
            };
            return Err(format!("exit status {code}, expected {want} ({what})"));
        }
        if let Some(pre) = exp
            .get("stderr_prefix")
            .and_then(Value::as_str)
            .filter(|p| !p.is_empty())
        {
            let first = run.stderr.lines().next().unwrap_or_default();
            if !first.starts_with(pre) {
                let f: String = first.chars().take(120).collect();
                return Err(format!(
                    "first stderr line does not start with '{pre}': '{f}'"
                ));
            }
        }
        let strings = |key: &str| -> Vec<String> {
            exp.get(key)
                .and_then(Value::as_array)
                .into_iter()
                .flatten()
                .filter_map(Value::as_str)
                .map(String::from)
                .collect()
        };
        for want in strings("stderr_contains") {
            if !first_err.contains(&want)
                && !run
                    .stderr
                    .lines()
                    .next()
                    .unwrap_or_default()
                    .contains(&want)
            {
                return Err(format!("first stderr line lacks '{want}': '{first_err}'"));
            }
        }
        for bad in strings("stderr_lacks") {
            if run.stderr.contains(&bad) {
                return Err(format!("stderr contains '{bad}': '{first_err}'"));
            }
        }
        for a in exp
            .get("absent")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            let a = a.as_str().unwrap_or_default();
            if work.join(a).exists() {
                return Err(format!("{a} exists after a failed run"));
            }
        }
        return Ok(());
    }
    if code != 0 {
        return Err(format!(
            "exit status {code}, expected 0 (stderr: {first_err})"
        ));
    }
    let summary: Value = serde_json::from_str(&run.stdout).map_err(|e| {
        let s: String = run.stdout.trim().chars().take(120).collect();
        format!("stdout is not exactly one JSON object ({e}): '{s}'")
    })?;
    if !summary.is_object() {
        return Err(format!(
            "stdout JSON is a {}, not an object",
            crate::check::type_name(&summary)
        ));
    }
    check_fields("summary", exp.get("summary"), &summary)?;
    for spec in exp
        .get("outputs")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
    {
        check_output(work, spec, &summary)?;
    }
    Ok(())
}
