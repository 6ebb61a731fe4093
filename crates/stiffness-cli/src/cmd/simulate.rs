//! `stiffness simulate --model M --out DIR` (docs/cli.md, docs/closed-loop.md):
//! the learned arm on a physics engine (crate `arm-sim`, on rapier), driven by
//! the learned gains and by three constant-stiffness controllers built from
//! the same model, in a scenario derived from the model: no disturbance, two
//! pushes on the tip, an obstacle on the path. Writes one CSV per controller,
//! the page `closed_loop.html` and summary.json, as one folder with a manifest.

use std::path::PathBuf;
use std::time::Instant;

use arm_sim::{ControllerKind, ControllerResult, Scenario, ScenarioOptions, Trace, run_controller};
use clap::Args;
use serde_json::{Value, json};
use stiffness_report::closed_loop::{ClosedLoopController, ClosedLoopInput, PushMark};
use stiffness_report::{Row, render_closed_loop};

use crate::CliError;
use crate::cmd::gains::read_model;
use crate::limits::{Bounds, Limit};
use crate::outdir::{FolderKind, OutDir, SUMMARY};
use crate::output::{format_csv, print_summary};

/// `simulate`'s folder.
pub const SIMULATE: FolderKind = FolderKind {
    command: "simulate",
    owned: &[
        "sim_learned.csv",
        "sim_soft.csv",
        "sim_stiff.csv",
        "sim_mean.csv",
        "closed_loop.html",
        SUMMARY,
    ],
};

/// `--dt`.
pub const SIM_DT: Limit = Limit {
    option: "--dt",
    bounds: Bounds::closed(1e-5, 0.01),
    why: "engine time step in seconds; above 10 ms contacts and the stiffest gains are poorly resolved",
};
/// `--substeps`.
pub const SIM_SUBSTEPS: Limit = Limit {
    option: "--substeps",
    bounds: Bounds::int(1, 64),
    why: "engine substeps per step",
};
/// `--gravity`.
pub const SIM_GRAVITY: Limit = Limit {
    option: "--gravity",
    bounds: Bounds::closed(0.0, 100.0),
    why: "gravity along the world's -z, m/s^2",
};
/// `--mass-per-metre`.
pub const SIM_MASS: Limit = Limit {
    option: "--mass-per-metre",
    bounds: Bounds::closed(1e-3, 1e3),
    why: "the arm's mass per metre of rest length, kg/m",
};
/// `--push-force`.
pub const SIM_PUSH_FORCE: Limit = Limit {
    option: "--push-force",
    bounds: Bounds::closed(1e-6, 1e4),
    why: "force of each push on the tip, N",
};
/// One entry of `--push-times`, and `--obstacle-time`.
pub const SIM_TIME: Limit = Limit {
    option: "--obstacle-time",
    bounds: Bounds::closed(0.0, 1.0),
    why: "normalised task time (each entry of `--push-times` too)",
};
/// `--sample-every`.
pub const SIM_SAMPLE_EVERY: Limit = Limit {
    option: "--sample-every",
    bounds: Bounds::int(1, 100_000),
    why: "steps between two rows of the CSVs",
};

/// Arguments of `stiffness simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Learned model (model.cbor or model.json written by learn).
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Output folder (created if missing; written whole or not at all).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Which controllers to run: learned, soft, stiff, mean or all.
    #[arg(long, default_value = "all", value_name = "NAME")]
    pub controller: String,
    /// Engine time step, seconds. Range: 1e-5 to 0.01.
    #[arg(long, default_value_t = 0.001, value_name = "S")]
    pub dt: f64,
    /// Engine substeps per step (the multibody's dynamics are integrated at
    /// dt / substeps; the controller commands once per step). Range: 1 to 64.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub substeps: usize,
    /// Gravity along the world's -z, m/s^2 (0: none). Range: 0 to 100.
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "G",
        allow_negative_numbers = true
    )]
    pub gravity: f64,
    /// Mass of the arm per metre of rest length, kg/m. Range: 0.001 to 1000.
    #[arg(long, default_value_t = 1.0, value_name = "KG_PER_M")]
    pub mass_per_metre: f64,
    /// Force of each push on the tip, N. Default: 10 % of the arm's weight
    /// (0.1 x mass x 9.81). Range: 1e-6 to 1e4.
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub push_force: Option<f64>,
    /// Normalised times of the pushes, comma-separated, increasing, each in
    /// [0, 1]; `none` for no push.
    #[arg(long, default_value = "0.3,0.9", value_name = "T,...")]
    pub push_times: String,
    /// Normalised time at which the obstacle meets the mean tip path;
    /// `none` for no obstacle. Range: 0 to 1.
    #[arg(long, default_value = "0.3", value_name = "T")]
    pub obstacle_time: String,
    /// Steps between two rows of the CSVs. Range: 1 to 100000.
    #[arg(long, default_value_t = 10, value_name = "N")]
    pub sample_every: usize,
}

/// The controllers `--controller` names.
pub fn parse_controllers(s: &str) -> Result<Vec<ControllerKind>, CliError> {
    if s == "all" {
        return Ok(ControllerKind::ALL.to_vec());
    }
    ControllerKind::from_name(s)
        .map(|k| vec![k])
        .ok_or_else(|| {
            CliError::input(format!(
                "--controller {s}: must be one of learned, soft, stiff, mean, all"
            ))
        })
}

fn parse_time(option: &str, s: &str) -> Result<f64, CliError> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| CliError::input(format!("{option} {s}: not a number")))?;
    SIM_TIME.check_real(v).map_err(|_| {
        CliError::input(format!(
            "{option} {s} is out of range: must lie in [0, 1] (normalised task time)"
        ))
    })
}

/// `--push-times`: increasing normalised times, or `none`.
pub fn parse_push_times(s: &str) -> Result<Vec<f64>, CliError> {
    if s.trim() == "none" {
        return Ok(Vec::new());
    }
    let times = s
        .split(',')
        .map(|p| parse_time("--push-times", p))
        .collect::<Result<Vec<_>, _>>()?;
    if times.windows(2).any(|w| w[1] <= w[0]) {
        return Err(CliError::input(format!(
            "--push-times {s}: the times must increase"
        )));
    }
    Ok(times)
}

/// Every option checked, before any work.
pub fn options(args: &SimulateArgs) -> Result<(Vec<ControllerKind>, ScenarioOptions), CliError> {
    let kinds = parse_controllers(&args.controller)?;
    let dt = SIM_DT.check_real(args.dt)?;
    let substeps = SIM_SUBSTEPS.check_int(args.substeps)?;
    let gravity = SIM_GRAVITY.check_real(args.gravity)?;
    let mass_per_metre = SIM_MASS.check_real(args.mass_per_metre)?;
    let push_force_n = args
        .push_force
        .map(|f| SIM_PUSH_FORCE.check_real(f))
        .transpose()?;
    let push_times = parse_push_times(&args.push_times)?;
    let obstacle_time = if args.obstacle_time.trim() == "none" {
        None
    } else {
        Some(parse_time("--obstacle-time", &args.obstacle_time)?)
    };
    let sample_every = SIM_SAMPLE_EVERY.check_int(args.sample_every)?;
    Ok((
        kinds,
        ScenarioOptions {
            mass_per_metre,
            gravity,
            dt,
            substeps,
            push_times,
            push_force_n,
            obstacle_time,
            sample_every,
            ..ScenarioOptions::default()
        },
    ))
}

/// The CSV of one controller: the samples of its three runs, `run` 0
/// (undisturbed), 1 (pushes), 2 (obstacle).
fn controller_csv(result: &ControllerResult, links: usize) -> Result<String, CliError> {
    let mut header: Vec<String> = [
        "run",
        "t",
        "tip_x",
        "tip_y",
        "tip_z",
        "ref_tip_x",
        "ref_tip_y",
        "ref_tip_z",
        "push_force_n",
        "contact_force_n",
    ]
    .iter()
    .map(|s| (*s).to_string())
    .collect();
    for k in 0..=links {
        for c in ["x", "y", "z"] {
            header.push(format!("p{k}_{c}"));
        }
    }
    let runs: Vec<(f64, &Trace)> = [
        Some((0.0, &result.undisturbed)),
        Some((1.0, &result.pushed)),
        result.obstacle.as_ref().map(|o| (2.0, o)),
    ]
    .into_iter()
    .flatten()
    .collect();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (run, trace) in runs {
        for s in &trace.samples {
            let tip = s.points.last().copied().unwrap_or(s.reference_tip);
            let mut row = vec![
                run,
                s.t,
                tip.x,
                tip.y,
                tip.z,
                s.reference_tip.x,
                s.reference_tip.y,
                s.reference_tip.z,
                s.push_n,
                s.contact_n,
            ];
            for p in &s.points {
                row.extend([p.x, p.y, p.z]);
            }
            rows.push(row);
        }
    }
    let name = format!("sim_{}.csv", result.kind.name());
    Ok(format_csv(&name, &header, rows.iter().map(Vec::as_slice))?)
}

/// The page's data of one controller: its runs' samples up to the shortest
/// run (a run that diverged stopped early; the CSV and the summary keep every
/// sample).
fn page_controller(result: &ControllerResult) -> ClosedLoopController {
    let dist = |a: &nalgebra::Point3<f64>, b: &nalgebra::Point3<f64>| (a - b).norm();
    let u = &result.undisturbed;
    let p = &result.pushed;
    let n = [
        Some(u.samples.len()),
        Some(p.samples.len()),
        result.obstacle.as_ref().map(|o| o.samples.len()),
    ]
    .into_iter()
    .flatten()
    .min()
    .unwrap_or(0);
    ClosedLoopController {
        name: result.kind.name().to_string(),
        time_s: u.samples.iter().take(n).map(|s| s.t).collect(),
        tracking_error_m: u
            .samples
            .iter()
            .take(n)
            .map(|s| s.points.last().map_or(0.0, |t| dist(t, &s.reference_tip)))
            .collect(),
        push_deviation_m: p
            .samples
            .iter()
            .zip(&u.samples)
            .take(n)
            .map(|(a, b)| match (a.points.last(), b.points.last()) {
                (Some(x), Some(y)) => dist(x, y),
                _ => 0.0,
            })
            .collect(),
        contact_force_n: result
            .obstacle
            .as_ref()
            .map(|o| o.samples.iter().take(n).map(|s| s.contact_n).collect())
            .unwrap_or_default(),
        final_tip_rms_m: result.final_tip_rms_m,
        push_peak_deviation_m: result.push_peak_deviation_m.clone(),
        contact_peak_force_n: result.contact_peak_force_n,
        peak_actuation: result.peak_actuation,
    }
}

/// Runs `simulate`.
pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let (kinds, opts) = options(args)?;
    let (model, _) = read_model(&args.model)?;
    let scenario = Scenario::from_model(&model, &opts).map_err(|e| match e {
        arm_sim::SimError::BadSetting { .. } => CliError::input(e),
        other => CliError::other(other),
    })?;
    let dir = OutDir::begin(&args.out, &SIMULATE)?;
    if let Some(w) = dir.foreign_warning() {
        eprintln!("warning: {w}");
    }
    let started = Instant::now();
    let mut results = Vec::with_capacity(kinds.len());
    for kind in kinds {
        eprintln!("simulating the {} controller", kind.name());
        results.push(run_controller(&model, kind, &scenario).map_err(CliError::other)?);
    }
    let simulation_seconds = started.elapsed().as_secs_f64();
    finish(dir, &model, &scenario, &opts, &results, simulation_seconds)
}

fn finish(
    mut dir: OutDir,
    model: &stiffness_learn::Model,
    scenario: &Scenario,
    opts: &ScenarioOptions,
    results: &[ControllerResult],
    simulation_seconds: f64,
) -> Result<(), CliError> {
    let task = scenario.task_s;
    let pushes: Vec<Value> = scenario
        .pushes
        .iter()
        .map(|p| {
            json!({
                "t": p.start_s / task,
                "start_s": p.start_s,
                "force_n": p.force.norm(),
                "duration_s": p.duration_s,
                "direction": [p.force.x / p.force.norm(), p.force.y / p.force.norm(), p.force.z / p.force.norm()],
            })
        })
        .collect();
    let mut controllers = serde_json::Map::new();
    let mut warnings = Vec::new();
    for r in results {
        let diverged: Vec<Value> = r
            .divergences()
            .iter()
            .map(|(run, d)| json!({"run": run, "t_s": d.t_s, "reason": d.reason}))
            .collect();
        for (run, d) in r.divergences() {
            warnings.push(format!(
                "the {} controller's {run} run diverged at t = {:.3} s and stopped there ({}); its measures cover the {:.3} s before",
                r.kind.name(),
                d.t_s,
                d.reason,
                d.t_s
            ));
        }
        controllers.insert(
            r.kind.name().to_string(),
            json!({
                "final_tip_rms_m": r.final_tip_rms_m,
                "push_peak_deviation_m": r.push_peak_deviation_m,
                "contact_peak_force_n": r.contact_peak_force_n,
                "peak_actuation": r.peak_actuation,
                // A number, or "none" (a JSON null reads as a NaN in this
                // project's outputs, so it is never written).
                "diverged_at_s": r.diverged_at_s().map_or_else(|| json!("none"), |t| json!(t)),
                "diverged": diverged,
            }),
        );
    }
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let obstacle = scenario.obstacle.map_or(Value::Null, |o| {
        json!({
            "t": opts.obstacle_time,
            "centre": [o.centre.x, o.centre.y, o.centre.z],
            "radius_m": o.radius,
            "depth_m": opts.obstacle_depth_fraction * model.rest_length(),
        })
    });
    let mut summary = json!({
        "controllers": controllers,
        "pushes": pushes,
        "simulation_seconds": simulation_seconds,
        "engine": "rapier3d-f64",
        "links": model.links(),
        "task_s": task,
        "end_s": scenario.end_s,
        "dt_s": scenario.arm.dt,
        "substeps": scenario.arm.substeps,
        "gravity": opts.gravity,
        "mass_kg": scenario.arm.total_mass(),
        "radius_m": scenario.arm.radius,
        "peak_actuation_unit": "rad/s^2",
        "warnings": warnings,
    });
    if obstacle.is_null() {
        summary["obstacle"] = json!("none");
    } else {
        summary["obstacle"] = obstacle;
    }
    for r in results {
        let csv = controller_csv(r, model.links())?;
        dir.write(&format!("sim_{}.csv", r.kind.name()), csv.as_bytes())?;
    }
    let input = ClosedLoopInput {
        title: "Closed loop: the learned gains on a simulated arm".into(),
        task_s: task,
        pushes: scenario
            .pushes
            .iter()
            .map(|p| PushMark {
                start_s: p.start_s,
                duration_s: p.duration_s,
                force_n: p.force.norm(),
            })
            .collect(),
        controllers: results.iter().map(page_controller).collect(),
        summary: summary_rows(&summary),
    };
    let html = render_closed_loop(&input).map_err(CliError::other)?;
    dir.write("closed_loop.html", html.as_bytes())?;
    dir.commit(&mut summary)?;
    print_summary(&summary)
}

/// The summary as rows of the page's table.
fn summary_rows(summary: &Value) -> Vec<Row> {
    let mut rows = Vec::new();
    fn walk(prefix: &str, v: &Value, rows: &mut Vec<Row>) {
        match v {
            Value::Object(m) => {
                for (k, x) in m {
                    let name = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&name, x, rows);
                }
            }
            other => rows.push(Row::new(prefix, other.to_string())),
        }
    }
    walk("", summary, &mut rows);
    rows
}
