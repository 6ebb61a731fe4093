//! `cargo xtask fuzz [--seconds N] [--target NAME]... [--seed S] [--bin PATH]`:
//! a mutation-based fuzz harness on stable Rust (docs/limits.md, "Fuzzing").
//!
//! Targets:
//!
//! - in-process ([`inprocess::TARGETS`]): `demos-csv`, `table`, `gmm-json`,
//!   `gmm-cbor`, `riccati-problem`, `stiffness-model` — the command line's
//!   parsers called on mutated bytes under `catch_unwind`;
//! - through the release binary ([`commands`]): `cli-options` (absurd and
//!   boundary values of every option of every command), `cli-inputs`
//!   (mutated input files through whole commands) and `cli-model` (mutated
//!   learned models, CBOR and JSON, through `reproduce` and `gains`).
//!
//! The seed corpus comes from `fixtures/` (the sample recordings, the oracle
//! cases' tables, models and problems) plus every file of
//! `fixtures/fuzz-regressions/<target>/`. Everything is deterministic from
//! the seed (printed first; `--seed` replays it): execution `i` of a target
//! draws its mutations from its own generator ([`rng::Rng::for_exec`]).
//! The time budget is split evenly over the selected targets.
//!
//! A failure (see [`inprocess`] and [`commands`] for what counts) is saved
//! under `target/fuzz/<target>/`: the input, the command line, the reason;
//! the run then exits non-zero. Turn a saved input into a regression case by
//! copying it to `fixtures/fuzz-regressions/<target>/` (in-process targets;
//! a test runs them all) or into an oracle case (commands).

pub mod commands;
pub mod inprocess;
pub mod mutate;
pub mod rng;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::tasks::{run_cargo, workspace_root};
use commands::Verdict;
use mutate::Kind;
use rng::Rng;

/// The binary targets of the default set.
pub const COMMAND_TARGETS: [&str; 3] = ["cli-options", "cli-inputs", "cli-model"];

/// Settings of `cargo xtask fuzz`.
#[derive(Debug, Clone)]
pub struct Fuzz {
    /// Total time budget in seconds, split over the targets.
    pub seconds: f64,
    /// Targets to run (all when empty).
    pub targets: Vec<String>,
    /// Seed (random when `None`; printed).
    pub seed: Option<u64>,
    /// The binary (`None`: build and use `target/release/stiffness`).
    pub bin: Option<PathBuf>,
}

impl Default for Fuzz {
    fn default() -> Self {
        Self {
            seconds: 60.0,
            targets: Vec::new(),
            seed: None,
            bin: None,
        }
    }
}

/// What one target did.
#[derive(Debug, Clone, Default)]
pub struct TargetReport {
    /// Target name.
    pub name: String,
    /// Executions.
    pub execs: u64,
    /// Distinct failures (reason, saved reproducer).
    pub failures: Vec<(String, PathBuf)>,
    /// Runs stopped at the time limit (binary targets).
    pub slow: u64,
    /// Seconds spent.
    pub seconds: f64,
}

/// Every target name, in-process first.
pub fn all_targets() -> Vec<&'static str> {
    inprocess::TARGETS
        .iter()
        .map(|t| t.name)
        .chain(COMMAND_TARGETS)
        .collect()
}

/// The seed corpus of an in-process target (see the module docs).
pub fn corpus(root: &Path, target: &str) -> Vec<Vec<u8>> {
    let oracle = root.join("fixtures/oracle");
    let mut files: Vec<PathBuf> = Vec::new();
    let in_cases = |name: &str| -> Vec<PathBuf> {
        let Ok(rd) = std::fs::read_dir(&oracle) else {
            return Vec::new();
        };
        let mut v: Vec<PathBuf> = rd
            .filter_map(Result::ok)
            .map(|e| e.path().join(name))
            .filter(|p| p.is_file())
            .collect();
        v.sort();
        v
    };
    let mut seeds: Vec<Vec<u8>> = Vec::new();
    match target {
        "demos-csv" => {
            for set in ["planar", "spatial_small", "warped_small"] {
                if let Ok(t) =
                    std::fs::read_to_string(root.join("fixtures/arm").join(set).join("DEMOS.csv"))
                {
                    seeds.push(commands::small_demos(&t, 12).into_bytes());
                }
            }
        }
        "table" => {
            for n in ["X.csv", "Q.csv", "D.csv", "E.csv"] {
                files.extend(in_cases(n));
            }
        }
        "gmm-json" => {
            files.extend(in_cases("model.json"));
            files.extend(in_cases("init.json"));
        }
        "gmm-cbor" => files.extend(in_cases("model.cbor")),
        "c3d" => {
            files.push(root.join("fixtures/c3d/int_scaled.c3d"));
            files.push(root.join("fixtures/c3d/planar/demo1.c3d"));
        }
        "wide-csv" => {
            // The two header forms of the common exports (docs/inputs.md).
            seeds.push(
                b"Frame,Time (s),base:X,base:Y,base:Z,mid:X,mid:Y,mid:Z,tip:X,tip:Y,tip:Z\n\
                  1,0.00,1,2,3,0,0,200,0,0,400\n2,0.01,1,2,3,,,,0,1,400\n\
                  3,0.02,0,0,0,0,1,200,0,2,400\n"
                    .to_vec(),
            );
            seeds.push(
                b"time,a_x,a_y,a_z,b_x,b_y,b_z,c_x,c_y,c_z\n\
                  0,0,0,0.1,0,0,0.2,0,0,0.3\n1,0,0,0.1,0,0,0.2,0,0,0.3\n"
                    .to_vec(),
            );
        }
        "riccati-problem" => files.extend(in_cases("P.json")),
        "stiffness-model" => {
            for name in commands::LEARNED_MODELS {
                let p = root.join("target/fuzz/base").join(name);
                if p.is_file() {
                    files.push(p);
                }
            }
        }
        _ => {}
    }
    for f in files {
        if let Ok(mut b) = std::fs::read(&f) {
            // Large tables: the first 200 lines reach the same code faster.
            if f.extension().is_some_and(|e| e == "csv") {
                let cut = b
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| **c == b'\n')
                    .nth(200)
                    .map_or(b.len(), |(i, _)| i + 1);
                b.truncate(cut);
            }
            seeds.push(b);
        }
    }
    seeds.extend(regressions(root, target).into_iter().map(|(_, b)| b));
    seeds
}

/// The regression inputs of a target: every file of
/// `fixtures/fuzz-regressions/<target>/`, sorted by name.
pub fn regressions(root: &Path, target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = root.join("fixtures/fuzz-regressions").join(target);
    let Ok(rd) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let mut v: Vec<(PathBuf, Vec<u8>)> = rd
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_none_or(|e| e != "md"))
        .filter_map(|p| std::fs::read(&p).ok().map(|b| (p, b)))
        .collect();
    v.sort();
    v
}

fn save(dir: &Path, files: &[(&str, &[u8])]) -> PathBuf {
    let _ = std::fs::create_dir_all(dir);
    for (name, bytes) in files {
        let _ = std::fs::write(dir.join(name), bytes);
    }
    dir.to_path_buf()
}

/// Runs one in-process target for `budget`.
fn run_inprocess(root: &Path, t: &inprocess::Target, seed: u64, budget: Duration) -> TargetReport {
    let mut rep = TargetReport {
        name: t.name.into(),
        ..Default::default()
    };
    let seeds = corpus(root, t.name);
    if seeds.is_empty() {
        eprintln!("fuzz: {}: no seed inputs, skipped", t.name);
        return rep;
    }
    let out = root.join("target/fuzz").join(t.name);
    inprocess::silence_panics();
    let start = Instant::now();
    let mut i: u64 = 0;
    while start.elapsed() < budget {
        let mut rng = Rng::for_exec(seed, t.name, i);
        let input = match seeds.get(i as usize) {
            Some(s) => s.clone(),
            None => {
                let seed_input: &Vec<u8> = rng.pick(seeds.as_slice());
                mutate::mutate(seed_input, t.kind, &mut rng)
            }
        };
        if let Err(why) = inprocess::call(t, &input) {
            let first = why.lines().next().unwrap_or_default().to_string();
            if rep.failures.len() < 20 && !rep.failures.iter().any(|(r, _)| *r == first) {
                let dir = out.join(format!("fail-{i}"));
                let name = format!("input.{}", t.ext);
                let reason = format!("{why}\nseed {seed}, execution {i}\n");
                let saved = save(&dir, &[(&name, &input), ("reason.txt", reason.as_bytes())]);
                eprintln!("fuzz: {}: FAIL {first} (saved {})", t.name, saved.display());
                rep.failures.push((first, saved));
            }
        }
        i += 1;
    }
    let _ = std::panic::take_hook();
    rep.execs = i;
    rep.seconds = start.elapsed().as_secs_f64();
    rep
}

/// Runs one binary target for `budget`.
fn run_commands(
    root: &Path,
    name: &str,
    bin: &Path,
    base: &Path,
    seed: u64,
    budget: Duration,
) -> TargetReport {
    let mut rep = TargetReport {
        name: name.into(),
        ..Default::default()
    };
    let out = root.join("target/fuzz").join(name);
    let start = Instant::now();
    let mut i: u64 = 0;
    while start.elapsed() < budget {
        let mut rng = Rng::for_exec(seed, name, i);
        let plan = match name {
            "cli-options" => commands::plan_options(&mut rng, base),
            "cli-model" => commands::plan_inputs(&mut rng, base, true),
            _ => commands::plan_inputs(&mut rng, base, false),
        };
        let work = root
            .join("target/fuzz/work")
            .join(format!("{name}-{}-{i}", std::process::id()));
        let _ = std::fs::remove_dir_all(&work);
        let prepared = std::fs::create_dir_all(&work).is_ok()
            && plan
                .template
                .inputs
                .iter()
                .all(|(f, _)| std::fs::copy(base.join(f), work.join(f)).is_ok())
            && plan
                .files
                .iter()
                .all(|(f, b)| std::fs::write(work.join(f), b).is_ok());
        if !prepared {
            rep.failures.push((
                "harness: cannot prepare the work folder".into(),
                work.clone(),
            ));
            break;
        }
        let remaining = budget.saturating_sub(start.elapsed());
        let timeout = commands::TIMEOUT.min(remaining + Duration::from_secs(5));
        let verdict = match commands::execute(bin, &plan.args, &work, timeout) {
            Ok(ran) => {
                let v = commands::judge(plan.template, &ran, &work);
                if let Verdict::Fail(why) = &v {
                    let first = why.lines().next().unwrap_or_default().to_string();
                    let key = format!("{}: {first}", plan.template.name);
                    if rep.failures.len() < 20 && !rep.failures.iter().any(|(r, _)| *r == key) {
                        let dir = out.join(format!("fail-{i}-{}", plan.template.name));
                        let _ = std::fs::remove_dir_all(&dir);
                        let _ = std::fs::rename(&work, &dir);
                        let cmd = commands::command_line(&plan.args);
                        let reason = format!("{why}\nseed {seed}, execution {i}\n");
                        save(
                            &dir,
                            &[
                                ("cmd.txt", format!("{cmd}\n").as_bytes()),
                                ("reason.txt", reason.as_bytes()),
                                ("stdout.txt", ran.stdout.as_bytes()),
                                ("stderr.txt", ran.stderr.as_bytes()),
                            ],
                        );
                        eprintln!(
                            "fuzz: {name}: FAIL {key}\n      {cmd}\n      (saved {})",
                            dir.display()
                        );
                        rep.failures.push((key, dir));
                    }
                }
                v
            }
            Err(e) => Verdict::Fail(e),
        };
        if verdict == Verdict::Slow {
            rep.slow += 1;
        }
        let _ = std::fs::remove_dir_all(&work);
        i += 1;
    }
    rep.execs = i;
    rep.seconds = start.elapsed().as_secs_f64();
    rep
}

/// Runs the harness; `Ok(true)` when no target found anything.
#[allow(clippy::print_stdout, reason = "the harness's report is its output")]
pub fn fuzz(f: &Fuzz) -> Result<bool, String> {
    let root = workspace_root();
    let names: Vec<String> = if f.targets.is_empty() {
        all_targets().iter().map(|s| (*s).to_string()).collect()
    } else {
        f.targets.clone()
    };
    for n in &names {
        if !all_targets().contains(&n.as_str()) {
            return Err(format!(
                "unknown fuzz target {n} (targets: {})",
                all_targets().join(", ")
            ));
        }
    }
    let seed = f.seed.unwrap_or_else(|| {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64)
    });
    println!(
        "fuzz: seed {seed} (replay with --seed {seed}); {} s over {}",
        f.seconds,
        names.join(", ")
    );
    // The binary is needed for the command targets and for the seed of the
    // learned-model target.
    let needs_bin = names
        .iter()
        .any(|n| COMMAND_TARGETS.contains(&n.as_str()) || n == "stiffness-model");
    let base = root.join("target/fuzz/base");
    let mut bin_path = None;
    if needs_bin {
        let bin = match &f.bin {
            // Runs happen in work folders: make a relative path absolute.
            Some(b) => {
                std::fs::canonicalize(b).map_err(|e| format!("--bin {}: {e}", b.display()))?
            }
            None => {
                run_cargo(&["build", "--release", "-p", "stiffness-cli"])?;
                root.join("target/release/stiffness")
            }
        };
        commands::prepare_base(&root, &base, &bin)?;
        bin_path = Some(bin);
    }
    let budget = Duration::from_secs_f64(f.seconds.max(0.0) / names.len().max(1) as f64);
    let mut reports = Vec::new();
    for n in &names {
        let rep = match (inprocess::find(n), &bin_path) {
            (Some(t), _) => run_inprocess(&root, t, seed, budget),
            (None, Some(bin)) => run_commands(&root, n, bin, &base, seed, budget),
            (None, None) => return Err("internal: no binary for the command targets".into()),
        };
        println!(
            "fuzz: {:<16} {:>8} execs in {:>6.1} s, {} failure(s){}",
            rep.name,
            rep.execs,
            rep.seconds,
            rep.failures.len(),
            if rep.slow > 0 {
                format!(", {} stopped at the time limit", rep.slow)
            } else {
                String::new()
            }
        );
        reports.push(rep);
    }
    let failed: usize = reports.iter().map(|r| r.failures.len()).sum();
    let execs: u64 = reports.iter().map(|r| r.execs).sum();
    println!("fuzz: {execs} executions, {failed} failure(s); seed {seed}");
    for r in &reports {
        for (why, at) in &r.failures {
            println!("FAIL {}: {why} ({})", r.name, at.display());
        }
    }
    Ok(failed == 0)
}

/// Parses the arguments of `cargo xtask fuzz`.
pub fn parse_args(mut args: impl Iterator<Item = String>) -> Result<Fuzz, String> {
    let mut f = Fuzz::default();
    while let Some(a) = args.next() {
        let mut value = |flag: &str| args.next().ok_or_else(|| format!("{flag} needs a value"));
        match a.as_str() {
            "--seconds" => {
                let v = value(&a)?;
                f.seconds = v
                    .parse::<f64>()
                    .ok()
                    .filter(|s| s.is_finite() && *s >= 0.0)
                    .ok_or_else(|| format!("--seconds {v}: not a number of seconds"))?;
            }
            "--target" => f.targets.push(value(&a)?),
            "--seed" => {
                let v = value(&a)?;
                f.seed = Some(
                    v.parse()
                        .map_err(|_| format!("--seed {v}: not an integer"))?,
                );
            }
            "--bin" => f.bin = Some(PathBuf::from(value(&a)?)),
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(f)
}

/// Kind of an in-process target's inputs, by name (for tests).
pub fn kind_of(target: &str) -> Option<Kind> {
    inprocess::find(target).map(|t| t.kind)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_regression_input_passes_its_target() {
        let root = workspace_root();
        let mut n = 0;
        for t in inprocess::TARGETS {
            for (path, bytes) in regressions(&root, t.name) {
                n += 1;
                if let Err(why) = inprocess::call(t, &bytes) {
                    panic!("{}: {why}", path.display());
                }
            }
        }
        assert!(
            n > 0,
            "no regression inputs under fixtures/fuzz-regressions"
        );
    }

    #[test]
    fn every_in_process_target_has_seeds_and_survives_a_short_run() {
        let root = workspace_root();
        for t in inprocess::TARGETS
            .iter()
            .filter(|t| t.name != "stiffness-model")
        {
            assert!(!corpus(&root, t.name).is_empty(), "{}: no seeds", t.name);
            let rep = run_inprocess(&root, t, 1, Duration::from_millis(200));
            assert!(rep.execs > 0, "{}", t.name);
            assert!(rep.failures.is_empty(), "{}: {:?}", t.name, rep.failures);
        }
    }

    #[test]
    fn arguments_parse() {
        let f = parse_args(
            ["--seconds", "5", "--target", "table", "--seed", "9"]
                .iter()
                .map(|s| (*s).to_string()),
        )
        .unwrap();
        assert_eq!(
            (f.seconds, f.targets.clone(), f.seed),
            (5.0, vec!["table".to_string()], Some(9))
        );
        assert!(parse_args(["--seconds", "x"].iter().map(|s| (*s).to_string())).is_err());
        assert_eq!(kind_of("gmm-cbor"), Some(Kind::Binary));
    }
}
