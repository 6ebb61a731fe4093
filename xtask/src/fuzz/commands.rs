//! The whole-command targets, through the release binary:
//!
//! - `cli-options`: a small valid run of a command (a template) with one or
//!   two of its options set to an absurd value, a boundary of its documented
//!   range, or a random number;
//! - `cli-inputs`: the same runs with one input file mutated.
//!
//! A run fails on a signal (abort, kill), an exit status other than 0 or 2,
//! panic text, an exit 2 whose first stderr line is not `error:` or that
//! left an output behind, an exit 0 whose summary or output files hold a
//! NaN, an infinity or a `null`, an output folder whose manifest does not
//! match its files, or a temporary file or folder left anywhere. A run that
//! outlives its time limit is stopped with SIGTERM and counted as slow; it
//! fails when it leaves debris or ignores the signal.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use super::mutate::{self, Kind, NUMBERS};
use super::rng::Rng;

/// What a template writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// A file (CSV, JSON or CBOR, by its extension).
    File(&'static str),
    /// An output folder with summary.json and its manifest.
    Folder(&'static str),
}

impl Output {
    fn path(self) -> &'static str {
        match self {
            Self::File(p) | Self::Folder(p) => p,
        }
    }
}

/// A small valid run of one command.
#[derive(Debug, Clone, Copy)]
pub struct Template {
    /// Name (in reports and reproducer folders).
    pub name: &'static str,
    /// The command words (e.g. `["gmm", "fit"]`).
    pub command: &'static [&'static str],
    /// Options and their values, paths relative to the work folder.
    pub args: &'static [&'static str],
    /// Input files (in the base folder) and their kinds.
    pub inputs: &'static [(&'static str, Kind)],
    /// What the run writes.
    pub outputs: &'static [Output],
}

/// The templates.
pub const TEMPLATES: &[Template] = &[
    Template {
        name: "gmm-fit",
        command: &["gmm", "fit"],
        args: &["--data", "X.csv", "--components", "3", "--out", "m.json"],
        inputs: &[("X.csv", Kind::Csv)],
        outputs: &[Output::File("m.json")],
    },
    Template {
        name: "gmm-fit-init",
        command: &["gmm", "fit"],
        args: &[
            "--data",
            "Xi.csv",
            "--components",
            "3",
            "--init",
            "init.json",
            "--max-iter",
            "30",
            "--out",
            "m.cbor",
        ],
        inputs: &[("Xi.csv", Kind::Csv), ("init.json", Kind::Json)],
        outputs: &[Output::File("m.cbor")],
    },
    Template {
        name: "gmm-loglik",
        command: &["gmm", "loglik"],
        args: &["--model", "model.json", "--data", "XL.csv"],
        inputs: &[("model.json", Kind::Json), ("XL.csv", Kind::Csv)],
        outputs: &[],
    },
    Template {
        name: "gmm-loglik-cbor",
        command: &["gmm", "loglik"],
        args: &["--model", "model5.cbor", "--data", "X5.csv"],
        inputs: &[("model5.cbor", Kind::Binary), ("X5.csv", Kind::Csv)],
        outputs: &[],
    },
    Template {
        name: "gmr",
        command: &["gmr"],
        args: &[
            "--model", "gmr.json", "--inputs", "0", "--query", "Q.csv", "--out", "P.csv",
        ],
        inputs: &[("gmr.json", Kind::Json), ("Q.csv", Kind::Csv)],
        outputs: &[Output::File("P.csv")],
    },
    Template {
        name: "riccati-care",
        command: &["riccati"],
        args: &["--problem", "care.json", "--out", "S.json"],
        inputs: &[("care.json", Kind::Json)],
        outputs: &[Output::File("S.json")],
    },
    Template {
        name: "riccati-dare",
        command: &["riccati"],
        args: &["--problem", "dare.json", "--out", "S.json"],
        inputs: &[("dare.json", Kind::Json)],
        outputs: &[Output::File("S.json")],
    },
    Template {
        name: "riccati-finite-discrete",
        command: &["riccati"],
        args: &["--problem", "fd.json", "--out", "S.json"],
        inputs: &[("fd.json", Kind::Json)],
        outputs: &[Output::File("S.json")],
    },
    Template {
        name: "riccati-finite-continuous",
        command: &["riccati"],
        args: &["--problem", "fc.json", "--out", "S.json"],
        inputs: &[("fc.json", Kind::Json)],
        outputs: &[Output::File("S.json")],
    },
    Template {
        name: "surface-fit",
        command: &["surface", "fit"],
        args: &[
            "--data", "D.csv", "--degree", "3", "--eval", "E.csv", "--out", "V.csv",
        ],
        inputs: &[("D.csv", Kind::Csv), ("E.csv", Kind::Csv)],
        outputs: &[Output::File("V.csv")],
    },
    Template {
        name: "joints",
        command: &["joints"],
        args: &["--demos", "DEMOS.csv", "--links", "5", "--out", "J.csv"],
        inputs: &[("DEMOS.csv", Kind::Csv)],
        outputs: &[Output::File("J.csv")],
    },
    Template {
        name: "learn",
        command: &["learn"],
        args: &[
            "--demos",
            "DEMOS.csv",
            "--out",
            "out",
            "--links",
            "5",
            "--grid-t",
            "30",
            "--no-report",
            "--quiet",
        ],
        inputs: &[("DEMOS.csv", Kind::Csv)],
        outputs: &[Output::Folder("out")],
    },
    Template {
        name: "learn-report",
        command: &["learn"],
        args: &[
            "--demos",
            "DEMOS.csv",
            "--out",
            "a/b/out",
            "--links",
            "4",
            "--grid-t",
            "12",
            "--quiet",
        ],
        inputs: &[("DEMOS.csv", Kind::Csv)],
        outputs: &[Output::Folder("a/b/out")],
    },
    Template {
        name: "demo",
        command: &["demo"],
        args: &[
            "--out",
            "out",
            "--n-demos",
            "2",
            "--rate",
            "10",
            "--links",
            "4",
            "--grid-t",
            "12",
            "--no-report",
            "--quiet",
        ],
        inputs: &[],
        outputs: &[Output::Folder("out")],
    },
    Template {
        name: "reproduce",
        command: &["reproduce"],
        args: &["--model", "model.cbor", "--out", "traj.csv"],
        inputs: &[("model.cbor", Kind::Binary)],
        outputs: &[Output::File("traj.csv")],
    },
    Template {
        name: "reproduce-json",
        command: &["reproduce"],
        args: &["--model", "learned.json", "--out", "traj.csv"],
        inputs: &[("learned.json", Kind::Json)],
        outputs: &[Output::File("traj.csv")],
    },
    Template {
        name: "gains",
        command: &["gains"],
        args: &["--model", "model.cbor", "--out", "g"],
        inputs: &[("model.cbor", Kind::Binary)],
        outputs: &[Output::Folder("g")],
    },
    Template {
        name: "gains-json",
        command: &["gains"],
        args: &["--model", "learned.json", "--out", "g"],
        inputs: &[("learned.json", Kind::Json)],
        outputs: &[Output::Folder("g")],
    },
];

/// Options given to every run unless fuzzed: one thread (the machine is
/// shared) and a 1 GiB memory limit (a run the estimate admits stays small).
const GLOBALS: [(&str, &str); 2] = [("--threads", "1"), ("--max-memory", "1G")];

/// Options that name files: never fuzzed as options.
const PATH_OPTIONS: [&str; 8] = [
    "data", "out", "model", "query", "problem", "eval", "demos", "help",
];

/// Time limit of one run.
pub const TIMEOUT: Duration = Duration::from_secs(30);

/// The outcome of one run.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Passed.
    Pass,
    /// Stopped at the time limit (cleanly).
    Slow,
    /// Failed, with the reason.
    Fail(String),
}

/// The option names and their candidate values of one command.
fn options_of(command: &[&str]) -> Vec<(String, Vec<String>)> {
    use clap::CommandFactory;
    let root = stiffness_cli::Cli::command();
    let mut cmd = &root;
    for part in command {
        match cmd.find_subcommand(part) {
            Some(c) => cmd = c,
            None => return Vec::new(),
        }
    }
    let full = command.join(" ");
    let limits = stiffness_cli::limits::of(&full);
    let mut out: Vec<(String, Vec<String>)> = Vec::new();
    for arg in cmd.get_arguments().chain(root.get_arguments()) {
        let Some(long) = arg.get_long() else { continue };
        if PATH_OPTIONS.contains(&long) || !arg.get_action().takes_values() {
            continue;
        }
        let option = format!("--{long}");
        if out.iter().any(|(o, _)| *o == option) {
            continue;
        }
        let mut values: Vec<String> = NUMBERS.iter().map(|s| (*s).to_string()).collect();
        values.extend(
            [
                "-1",
                "1",
                "2",
                "3",
                "100000",
                "1000000000",
                "4294967296",
                "18446744073709551615",
                "1e9",
                "1e-300",
            ]
            .iter()
            .map(|s| (*s).to_string()),
        );
        values.extend(
            arg.get_possible_values()
                .iter()
                .map(|v| v.get_name().to_string()),
        );
        if let Some(l) = limits.iter().find(|l| l.option == option) {
            values.extend(boundaries(&l.bounds));
        }
        match long {
            "threads" => values.extend(["0", "16", "17", "1024", "100000"].map(String::from)),
            "max-memory" => values.extend(
                ["1M", "1K", "512M", "1024T", "1025T", "4X", "1.5G", "0"].map(String::from),
            ),
            "inputs" => values
                .extend(["0", "1", "2", "0,1", "0,0", "99", "0,,1", " 1 , 0"].map(String::from)),
            "init" => values
                .extend(["kmeans", "time", "init.json", "missing.json", "X.csv"].map(String::from)),
            "perturb" => values.extend(
                [
                    "dl=-1",
                    "dl=1e6",
                    "dl=0.001",
                    "theta_x=1e308",
                    "theta_y=0.2@0.5:1",
                    "theta_z=3.2",
                    "theta_y=-3.14159",
                    "dl=0.01@1:0",
                    "x=1",
                    "theta_y=nan",
                    "theta_y=0.1@-1e308:1e308",
                ]
                .map(String::from),
            ),
            _ => {}
        }
        out.push((option, values));
    }
    out
}

/// Values at and just past the ends of a documented range.
fn boundaries(b: &stiffness_cli::limits::Bounds) -> Vec<String> {
    use stiffness_cli::limits::Bounds;
    match *b {
        Bounds::Int { min, max } => vec![
            min.to_string(),
            max.to_string(),
            min.saturating_sub(1).to_string(),
            max.saturating_add(1).to_string(),
        ],
        Bounds::Real { min, max, .. } => vec![
            format!("{min:?}"),
            format!("{max:?}"),
            format!("{:?}", min - min.abs().max(1e-300) * 1e-9),
            format!("{:?}", max * (1.0 + 1e-9)),
        ],
    }
}

/// A random number of any size and sign, as text.
fn random_number(rng: &mut Rng) -> String {
    let exp = rng.below(640) as i32 - 320;
    let mantissa = 1.0 + rng.below(1000) as f64 / 1000.0;
    let sign = if rng.chance(0.3) { -1.0 } else { 1.0 };
    if rng.chance(0.5) {
        format!("{}", rng.below(1 << 20))
    } else {
        format!("{:e}", sign * mantissa * 10f64.powi(exp))
    }
}

/// The arguments of a template with `changes` applied (an option's value
/// replaced, or the option added), and the globals.
fn arguments(t: &Template, changes: &[(String, String)]) -> Vec<String> {
    let mut args: Vec<String> = t.command.iter().map(|s| (*s).to_string()).collect();
    let mut rest: Vec<String> = t.args.iter().map(|s| (*s).to_string()).collect();
    for (k, v) in GLOBALS {
        rest.push(k.into());
        rest.push(v.into());
    }
    for (opt, value) in changes {
        match rest.iter().position(|a| a == opt) {
            Some(i) if i + 1 < rest.len() && !rest[i + 1].starts_with("--") => {
                rest[i + 1] = value.clone()
            }
            _ => {
                rest.push(opt.clone());
                rest.push(value.clone());
            }
        }
    }
    // A value starting with '-' is passed as --opt=value so that it is not
    // taken for an option.
    let mut joined = Vec::with_capacity(rest.len());
    let mut i = 0;
    while i < rest.len() {
        let a = &rest[i];
        if a.starts_with("--")
            && i + 1 < rest.len()
            && rest[i + 1].starts_with('-')
            && !rest[i + 1].starts_with("--")
        {
            joined.push(format!("{a}={}", rest[i + 1]));
            i += 2;
        } else {
            joined.push(a.clone());
            i += 1;
        }
    }
    args.extend(joined);
    args
}

/// One planned run: the template, its arguments, and the input files that
/// replace the base ones.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The template.
    pub template: &'static Template,
    /// Arguments after `stiffness`.
    pub args: Vec<String>,
    /// Mutated inputs: (file name, bytes).
    pub files: Vec<(String, Vec<u8>)>,
}

/// A `cli-options` run: one or two options of a random template changed.
pub fn plan_options(rng: &mut Rng, base: &Path) -> Plan {
    let t = loop {
        let t = rng.pick(TEMPLATES);
        if t.inputs.iter().all(|(f, _)| base.join(f).is_file()) {
            break t;
        }
    };
    let options = options_of(t.command);
    let mut changes = Vec::new();
    for _ in 0..(1 + usize::from(rng.chance(0.25))) {
        if options.is_empty() {
            break;
        }
        let (opt, values) = rng.pick(&options);
        let value = if rng.chance(0.15) {
            random_number(rng)
        } else {
            rng.pick(values).clone()
        };
        changes.push((opt.clone(), value));
    }
    Plan {
        template: t,
        args: arguments(t, &changes),
        files: Vec::new(),
    }
}

/// The learned models (CBOR and JSON) read by the `reproduce` and `gains`
/// templates: mutating them is the `cli-model` target.
pub const LEARNED_MODELS: [&str; 2] = ["model.cbor", "learned.json"];

/// A `cli-inputs` run (one input file of a random template mutated), or with
/// `learned_model`, a `cli-model` run (the learned model of `reproduce` or
/// `gains`).
pub fn plan_inputs(rng: &mut Rng, base: &Path, learned_model: bool) -> Plan {
    let t = loop {
        let t = rng.pick(TEMPLATES);
        let reads_model = t.inputs.iter().any(|(f, _)| LEARNED_MODELS.contains(f));
        if !t.inputs.is_empty()
            && reads_model == learned_model
            && t.inputs.iter().all(|(f, _)| base.join(f).is_file())
        {
            break t;
        }
    };
    let (file, kind) = *rng.pick(t.inputs);
    let bytes = std::fs::read(base.join(file)).unwrap_or_default();
    Plan {
        template: t,
        args: arguments(t, &[]),
        files: vec![(file.to_string(), mutate::mutate(&bytes, kind, rng))],
    }
}

/// What a run printed and how it ended.
#[derive(Debug)]
pub struct Ran {
    /// Exit status, `None` when ended by a signal.
    pub code: Option<i32>,
    /// The signal that ended it, if any.
    pub signal: Option<i32>,
    /// Whether it was stopped at the time limit.
    pub timed_out: bool,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

fn signal_of(status: &std::process::ExitStatus) -> Option<i32> {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        status.signal()
    }
    #[cfg(not(unix))]
    {
        let _ = status;
        None
    }
}

/// Runs the binary in `work`; at the time limit sends SIGTERM (then, after
/// 10 s, SIGKILL).
pub fn execute(bin: &Path, args: &[String], work: &Path, timeout: Duration) -> Result<Ran, String> {
    let mut child = Command::new(bin)
        .args(args)
        .current_dir(work)
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run {}: {e}", bin.display()))?;
    let pipe = |p: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            if let Some(mut p) = p {
                let _ = p.read_to_end(&mut buf);
            }
            String::from_utf8_lossy(&buf).into_owned()
        })
    };
    let out = pipe(
        child
            .stdout
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let err = pipe(
        child
            .stderr
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let start = Instant::now();
    let mut timed_out = false;
    let mut termed_at: Option<Instant> = None;
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break s,
            Ok(None) => {
                if termed_at.is_none() && start.elapsed() > timeout {
                    timed_out = true;
                    let _ = Command::new("kill")
                        .args(["-TERM", &child.id().to_string()])
                        .status();
                    termed_at = Some(Instant::now());
                }
                if termed_at.is_some_and(|t| t.elapsed() > Duration::from_secs(10)) {
                    let _ = child.kill();
                }
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(e) => return Err(format!("cannot wait for the run: {e}")),
        }
    };
    Ok(Ran {
        code: status.code(),
        signal: signal_of(&status),
        timed_out,
        stdout: out.join().unwrap_or_default(),
        stderr: err.join().unwrap_or_default(),
    })
}

/// Every file under `dir`, relative.
fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in rd.filter_map(Result::ok) {
            let p = e.path();
            out.push(
                p.strip_prefix(dir)
                    .map_or_else(|_| p.clone(), Path::to_path_buf),
            );
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                stack.push(p);
            }
        }
    }
    out
}

/// A temporary name of the binary (`.NAME.PID.tmp` files, `.NAME.stiffness-PID.tmp` folders).
fn is_temp(p: &Path) -> bool {
    p.file_name().is_some_and(|n| {
        let n = n.to_string_lossy();
        n.ends_with(".tmp") || n.contains(".stiffness-")
    })
}

/// A JSON value's first `null` or non-finite number, as a path.
fn non_finite_json(v: &Value, path: &str) -> Option<String> {
    match v {
        Value::Null => Some(path.to_string()),
        Value::Number(n) if n.as_f64().is_some_and(|x| !x.is_finite()) => Some(path.to_string()),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, x)| non_finite_json(x, &format!("{path}[{i}]"))),
        Value::Object(o) => o
            .iter()
            .find_map(|(k, x)| non_finite_json(x, &format!("{path}.{k}"))),
        _ => None,
    }
}

fn non_finite_cbor(v: &ciborium::Value) -> bool {
    use ciborium::Value as C;
    match v {
        C::Float(f) => !f.is_finite(),
        C::Array(a) => a.iter().any(non_finite_cbor),
        C::Map(m) => m
            .iter()
            .any(|(k, x)| non_finite_cbor(k) || non_finite_cbor(x)),
        C::Tag(_, x) => non_finite_cbor(x),
        _ => false,
    }
}

/// A text column's value (e.g. gains.csv's `direction` and `kind`): a word
/// of letters, never a spelling of NaN or infinity.
fn is_label(field: &str) -> bool {
    let lower = field.to_ascii_lowercase();
    !field.is_empty()
        && field.chars().all(|c| c.is_ascii_alphabetic() || c == '_')
        && !["nan", "inf", "infinity"].contains(&lower.as_str())
}

/// Checks one file written by a successful run: every number finite (CSV:
/// every field after the header, or a word label; JSON: no `null` either; CBOR: no
/// non-finite float).
fn check_file(path: &Path, label: &str) -> Result<(), String> {
    let name = label;
    if label.ends_with(".csv") {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: {e}"))?;
        for (i, line) in text.lines().enumerate().skip(1) {
            for field in line.split(',') {
                let ok =
                    field.trim().parse::<f64>().is_ok_and(f64::is_finite) || is_label(field.trim());
                if !ok {
                    return Err(format!(
                        "{name}: line {}: non-finite or non-numeric '{field}'",
                        i + 1
                    ));
                }
            }
        }
    } else if label.ends_with(".json") {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: {e}"))?;
        let v: Value = serde_json::from_str(&text).map_err(|e| format!("{name}: not JSON: {e}"))?;
        if let Some(p) = non_finite_json(&v, name) {
            return Err(format!("{p} is null or not finite"));
        }
    } else if label.ends_with(".cbor") {
        let bytes = std::fs::read(path).map_err(|e| format!("{name}: {e}"))?;
        let v: ciborium::Value = ciborium::from_reader(bytes.as_slice())
            .map_err(|e| format!("{name}: not CBOR: {e:?}"))?;
        if non_finite_cbor(&v) {
            return Err(format!("{name}: holds a non-finite number"));
        }
    }
    Ok(())
}

/// Checks one output of a successful run (a folder: its manifest, and every
/// file in it).
fn check_output(work: &Path, out: Output) -> Result<(), String> {
    let path = work.join(out.path());
    if let Output::Folder(name) = out {
        stiffness_io::outdir::verify(&path)?;
        for f in walk(&path) {
            let p = path.join(&f);
            if p.is_file() {
                check_file(&p, &format!("{name}/{}", f.display()))?;
            }
        }
        return Ok(());
    }
    if !path.is_file() {
        return Err(format!("{} was not written", out.path()));
    }
    check_file(&path, out.path())
}

/// Judges a run (see the module docs).
pub fn judge(t: &Template, ran: &Ran, work: &Path) -> Verdict {
    let fail = |m: String| Verdict::Fail(m);
    let first = ran.stderr.lines().next().unwrap_or_default().to_string();
    let leftovers: Vec<String> = walk(work)
        .into_iter()
        .filter(|p| is_temp(p))
        .map(|p| p.display().to_string())
        .collect();
    if !leftovers.is_empty() {
        return fail(format!("left temporary files: {}", leftovers.join(", ")));
    }
    if ran.timed_out {
        return match ran.code {
            Some(143) => Verdict::Slow,
            Some(0) | Some(2) => Verdict::Pass,
            other => fail(format!(
                "did not stop cleanly on SIGTERM at the time limit (exit {other:?}, signal {:?})",
                ran.signal
            )),
        };
    }
    if let Some(sig) = ran.signal {
        return fail(format!("killed by signal {sig} (stderr: {first})"));
    }
    for mark in [
        "panicked at",
        "RUST_BACKTRACE",
        "stack backtrace:",
        "internal failure",
    ] {
        if ran.stderr.contains(mark) || ran.stdout.contains(mark) {
            return fail(format!("panic text '{mark}' (stderr: {first})"));
        }
    }
    match ran.code {
        Some(2) => {
            if !first.starts_with("error:") {
                return fail(format!("exit 2 but the first stderr line is '{first}'"));
            }
            if let Some(o) = t.outputs.iter().find(|o| work.join(o.path()).exists()) {
                return fail(format!("exit 2 but {} was written", o.path()));
            }
            // A folder it created for a nested output must be gone too.
            if let Some(o) = t.outputs.iter().find(|o| o.path().contains('/'))
                && work
                    .join(o.path().split('/').next().unwrap_or_default())
                    .exists()
            {
                return fail(format!("exit 2 but a folder of {} was left", o.path()));
            }
            Verdict::Pass
        }
        Some(0) => {
            let summary: Value = match serde_json::from_str(&ran.stdout) {
                Ok(v) => v,
                Err(e) => return fail(format!("stdout is not one JSON object: {e}")),
            };
            if !summary.is_object() {
                return fail("the summary is not a JSON object".into());
            }
            if let Some(p) = non_finite_json(&summary, "summary") {
                return fail(format!("{p} is null or not finite"));
            }
            for o in t.outputs {
                if let Err(e) = check_output(work, *o) {
                    return fail(e);
                }
            }
            Verdict::Pass
        }
        other => fail(format!("exit status {other:?} (stderr: {first})")),
    }
}

/// Shell-quoted command line of a run, for reproducers.
pub fn command_line(args: &[String]) -> String {
    let quote = |a: &String| {
        if !a.is_empty()
            && a.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_./=,:@".contains(c))
        {
            a.clone()
        } else {
            format!("'{}'", a.replace('\'', "'\\''"))
        }
    };
    std::iter::once("stiffness".to_string())
        .chain(args.iter().map(quote))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Fills the base folder with the templates' inputs: tables, models and
/// problems from `fixtures/oracle`, a small DEMOS.csv from
/// `fixtures/arm/spatial_small`, and a learned model made by a small `demo`
/// run of the binary.
pub fn prepare_base(root: &Path, base: &Path, bin: &Path) -> Result<(), String> {
    std::fs::create_dir_all(base).map_err(|e| format!("cannot create {}: {e}", base.display()))?;
    let oracle = root.join("fixtures/oracle");
    let copies = [
        ("gmm-fit-quality-02-kmeans-n600-d2-k3/X.csv", "X.csv"),
        ("gmm-em-from-init-01-n400-d2-k3/X.csv", "Xi.csv"),
        ("gmm-em-from-init-01-n400-d2-k3/init.json", "init.json"),
        ("gmm-loglik-01-d3-k4-outliers/model.json", "model.json"),
        ("gmm-loglik-01-d3-k4-outliers/X.csv", "XL.csv"),
        ("gmm-loglik-03-cbor-d5-k2/model.cbor", "model5.cbor"),
        ("gmm-loglik-03-cbor-d5-k2/X.csv", "X5.csv"),
        ("gmr-01-d3-k3-in0/model.json", "gmr.json"),
        ("gmr-01-d3-k3-in0/Q.csv", "Q.csv"),
        ("riccati-care-01-random-n4-m2/P.json", "care.json"),
        ("riccati-dare-01-random-n5-m1/P.json", "dare.json"),
        (
            "riccati-finite-discrete-01-double-integrator-d2-T80/P.json",
            "fd.json",
        ),
        (
            "riccati-finite-continuous-01-double-integrator-d1-T60/P.json",
            "fc.json",
        ),
        ("surface-fit-01-total-deg3-n400-v1/D.csv", "D.csv"),
        ("surface-fit-01-total-deg3-n400-v1/E.csv", "E.csv"),
    ];
    for (from, to) in copies {
        std::fs::copy(oracle.join(from), base.join(to))
            .map_err(|e| format!("cannot copy {from}: {e}"))?;
    }
    let demos = std::fs::read_to_string(root.join("fixtures/arm/spatial_small/DEMOS.csv"))
        .map_err(|e| format!("cannot read the sample recordings: {e}"))?;
    std::fs::write(base.join("DEMOS.csv"), small_demos(&demos, 40))
        .map_err(|e| format!("cannot write DEMOS.csv: {e}"))?;
    for (format, from, to) in [
        ("cbor", "model.cbor", "model.cbor"),
        ("json", "model.json", "learned.json"),
    ] {
        let model_dir = base.join("demo-model");
        let _ = std::fs::remove_dir_all(&model_dir);
        let args: Vec<String> = [
            "demo",
            "--out",
            "demo-model",
            "--n-demos",
            "2",
            "--rate",
            "10",
            "--links",
            "4",
            "--grid-t",
            "12",
            "--no-report",
            "--quiet",
            "--threads",
            "1",
            "--model-format",
            format,
        ]
        .iter()
        .map(|s| (*s).to_string())
        .collect();
        let ran = execute(bin, &args, base, Duration::from_secs(300))?;
        if ran.code != Some(0) {
            return Err(format!(
                "the model for reproduce could not be made ({}): {}",
                command_line(&args),
                ran.stderr.lines().next().unwrap_or_default()
            ));
        }
        std::fs::copy(model_dir.join(from), base.join(to))
            .map_err(|e| format!("cannot copy the learned model: {e}"))?;
    }
    Ok(())
}

/// The first `samples` samples of every demo of a DEMOS.csv text (rows
/// sorted by demo, time, marker).
pub fn small_demos(text: &str, samples: usize) -> String {
    let mut out = String::new();
    let mut lines = text.lines();
    if let Some(h) = lines.next() {
        out.push_str(h);
        out.push('\n');
    }
    let (mut demo, mut times): (String, Vec<String>) = (String::new(), Vec::new());
    for line in lines {
        let mut f = line.split(',');
        let (d, t) = (f.next().unwrap_or_default(), f.next().unwrap_or_default());
        if d != demo {
            demo = d.to_string();
            times.clear();
        }
        if !times.iter().any(|x| x == t) {
            times.push(t.to_string());
        }
        if times.len() <= samples {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments_replace_or_add_options_and_guard_negative_values() {
        let t = &TEMPLATES[0];
        let a = arguments(
            t,
            &[
                ("--components".into(), "-1".into()),
                ("--seed".into(), "5".into()),
            ],
        );
        let line = a.join(" ");
        assert!(
            line.starts_with("gmm fit --data X.csv --components=-1 --out m.json"),
            "{line}"
        );
        assert!(
            line.ends_with("--threads 1 --max-memory 1G --seed 5"),
            "{line}"
        );
    }

    #[test]
    fn every_template_has_options_to_fuzz() {
        for t in TEMPLATES {
            let o = options_of(t.command);
            assert!(o.iter().any(|(n, _)| n == "--threads"), "{}", t.name);
            assert!(
                !o.iter()
                    .any(|(n, _)| PATH_OPTIONS.contains(&n.trim_start_matches("--")))
            );
        }
        let learn = options_of(&["learn"]);
        let grid = learn.iter().find(|(n, _)| n == "--grid-t").unwrap();
        assert!(
            grid.1.contains(&"100001".to_string()),
            "range boundaries are tried"
        );
    }

    #[test]
    fn small_demos_keeps_the_first_samples_of_each_demo() {
        let text = "demo,time,marker,x,y,z\n1,0,0,0,0,0\n1,0,1,1,0,0\n1,1,0,0,0,0\n1,1,1,1,0,0\n2,5,0,0,0,0\n2,6,0,0,0,0\n";
        assert_eq!(
            small_demos(text, 1),
            "demo,time,marker,x,y,z\n1,0,0,0,0,0\n1,0,1,1,0,0\n2,5,0,0,0,0\n"
        );
    }

    #[test]
    fn judge_catches_each_kind_of_failure() {
        let work = std::env::temp_dir().join(format!("xtask-judge-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&work);
        std::fs::create_dir_all(&work).unwrap();
        let t = &TEMPLATES[10]; // joints, writes J.csv
        let ran = |code: Option<i32>, signal: Option<i32>, out: &str, err: &str| Ran {
            code,
            signal,
            timed_out: false,
            stdout: out.into(),
            stderr: err.into(),
        };
        assert_eq!(
            judge(t, &ran(Some(2), None, "", "error: bad"), &work),
            Verdict::Pass
        );
        assert!(matches!(
            judge(t, &ran(Some(1), None, "", "error: x"), &work),
            Verdict::Fail(_)
        ));
        assert!(matches!(
            judge(
                t,
                &ran(None, Some(6), "", "memory allocation failed"),
                &work
            ),
            Verdict::Fail(_)
        ));
        assert!(matches!(
            judge(t, &ran(Some(2), None, "", "oops"), &work),
            Verdict::Fail(_)
        ));
        std::fs::write(work.join("J.csv"), "a,b\n1,NaN\n").unwrap();
        assert!(
            matches!(judge(t, &ran(Some(0), None, "{\"x\":1}", ""), &work), Verdict::Fail(m) if m.contains("non-finite"))
        );
        assert!(
            matches!(judge(t, &ran(Some(2), None, "", "error: x"), &work), Verdict::Fail(m) if m.contains("written"))
        );
        std::fs::write(work.join("J.csv"), "a,b\n1,2\n").unwrap();
        assert_eq!(
            judge(t, &ran(Some(0), None, "{\"x\":1}", ""), &work),
            Verdict::Pass
        );
        assert!(matches!(
            judge(t, &ran(Some(0), None, "{\"x\":null}", ""), &work),
            Verdict::Fail(_)
        ));
        std::fs::write(work.join(".J.csv.123.tmp"), "x").unwrap();
        assert!(
            matches!(judge(t, &ran(Some(0), None, "{\"x\":1}", ""), &work), Verdict::Fail(m) if m.contains("temporary"))
        );
        std::fs::remove_dir_all(&work).unwrap();
    }
}
