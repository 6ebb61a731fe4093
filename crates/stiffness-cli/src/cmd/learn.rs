//! `stiffness learn`, `stiffness demo` and `stiffness reproduce` (docs/cli.md).
//!
//! The work is done by `stiffness_learn`; this module parses the options
//! (their defaults are `stiffness_learn::LearnSettings::default()`'s),
//! validates the inputs before any work, turns the learned model into the
//! report (stiffness-io's `report`), writes every file atomically and prints
//! the one JSON summary.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, ValueEnum};
use serde_json::{Value, json};
use stiffness_learn::{
    AlignMethod, AlignSettings, BaseFrame, ComponentRange, GmmSettings, GridSettings, Horizon,
    LearnSettings, LqrSettings, ModelFormat, NormKind, PSplineSettings, PolynomialSettings,
    Recordings, SmootherKind, Terminal, ValidLearnSettings, synthetic,
};

use stiffness_io::drop;
use stiffness_io::naming::Naming;
use stiffness_io::reproduce::{self, System};

use crate::CliError;
use crate::cmd::components::{Components, parse_components};
use crate::cmd::learn_limits;
use crate::cmd::recordings::{MocapOptions, read_source};
use crate::outdir::{self, FolderKind, OutDir};
use crate::output::{format_csv, print_summary, write_atomic};

/// Smoother of the joint-variable surfaces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SmootherArg {
    /// P-splines unless --degree is given, then the polynomial.
    Auto,
    /// Tensor-product P-splines, penalty by GCV per joint variable.
    Pspline,
    /// The paper's least-squares polynomial surface (total degree --degree).
    Polynomial,
}

/// The options of the method, shared by `learn` and `demo`.
#[derive(Debug, Clone, Args)]
pub struct MethodOptions {
    /// Number of links N of the chain. Range: 3 to 1000.
    #[arg(long, default_value_t = LearnSettings::default().links, value_name = "N")]
    pub links: usize,
    /// GMM components K (capped by the data: at most one per 60 training rows
    /// and one per two grid times), or `auto` / `auto:MIN-MAX`: fit every K in
    /// MIN..=MAX (default 5-40, MAX capped the same way) and keep the lowest
    /// BIC. Range: 1 to 1000 (MIN at most the training rows).
    #[arg(long, default_value_t = GmmSettings::default().components.to_string(), value_name = "K|auto|auto:MIN-MAX")]
    pub components: String,
    /// Temporal alignment of the demonstrations before the joint variables:
    /// none, dtw (DTW of the tip's approach onto the medoid demo) or
    /// landmarks (warps through the tip's approach start and arrival).
    #[arg(long, default_value_t = AlignSettings::default().method, value_name = "METHOD")]
    pub align: AlignMethod,
    /// Sakoe-Chiba band of --align dtw, a fraction of the length (ignored
    /// otherwise). Range: > 0 and <= 1.
    #[arg(long, default_value_t = AlignSettings::default().band, value_name = "F")]
    pub align_band: f64,
    /// Total degree of the polynomial smoother (selects it with --smoother auto).
    /// Range: 1 to 15, and below --links.
    #[arg(long, value_name = "D")]
    pub degree: Option<usize>,
    /// Surface smoother.
    #[arg(long, value_enum, default_value_t = SmootherArg::Auto)]
    pub smoother: SmootherArg,
    /// P-spline segments along t. Range: 1 to 1000.
    #[arg(long, default_value_t = PSplineSettings::default().segments_t, value_name = "N")]
    pub segments_t: usize,
    /// P-spline segments along s. Range: 1 to 1000.
    #[arg(long, default_value_t = PSplineSettings::default().segments_s, value_name = "N")]
    pub segments_s: usize,
    /// Horizon of the minimal-intervention controller: finite (discrete
    /// recursion, eq. 6), finite-continuous (Riccati ODE) or infinite (eq. 7,
    /// at every grid point).
    #[arg(long, default_value_t = LqrSettings::default().horizon, value_name = "HORIZON")]
    pub horizon: Horizon,
    /// Terminal cost of a finite horizon, along t and along s: stationary (the
    /// algebraic Riccati solution for the last Q: the gains at the end equal
    /// the infinite-horizon ones, the arm stays stiff) or zero (the paper's
    /// example: the gains fall to 0 at the end). Ignored with --horizon infinite.
    #[arg(long, default_value_t = LqrSettings::default().terminal, value_name = "TERMINAL")]
    pub terminal: Terminal,
    /// Control weight r (R = r I in standardised joint variables, time in seconds).
    /// Range: 1e-12 to 1e6.
    #[arg(long, default_value_t = LqrSettings::default().r, value_name = "R")]
    pub r: f64,
    /// Number of t values of the grid. Range: 2 to 100000.
    #[arg(long, default_value_t = GridSettings::default().grid_t, value_name = "N")]
    pub grid_t: usize,
    /// Number of links (evenly picked) whose grid rows train the GMM.
    /// Range: 1 to 1000.
    #[arg(long, default_value_t = GridSettings::default().train_s, value_name = "N")]
    pub train_s: usize,
    /// Scalar shown for the stiffness matrices in stiffness.csv and the report:
    /// spectral, trace, det or max-eig.
    #[arg(long, default_value_t = LearnSettings::default().norm, value_name = "NORM")]
    pub norm: NormKind,
    /// Rest length of the arm in metres (default: estimated from the data).
    /// Range: > 0 and <= 1000, and within a factor 10 of the estimate.
    #[arg(long, value_name = "M")]
    pub rest_length: Option<f64>,
    /// Normalised time where the exploration ends, for the contrast figures
    /// (default: 0.45 for learn, the generator's own value for demo).
    /// Range: > 0 and < 0.8.
    #[arg(long, value_name = "T")]
    pub explore_end: Option<f64>,
    /// Maximum EM iterations. Range: 1 to 10000.
    #[arg(long, default_value_t = GmmSettings::default().max_iter, value_name = "N")]
    pub max_iter: usize,
    /// EM tolerance on the average log-likelihood. Range: 0 to 1e10.
    #[arg(long, default_value_t = GmmSettings::default().tol, value_name = "T")]
    pub tol: f64,
    /// EM covariance regulariser (standardised units). Range: 1e-8 to 1e6.
    #[arg(long, default_value_t = GmmSettings::default().reg, value_name = "R")]
    pub reg: f64,
    /// No progress lines on standard error.
    #[arg(long)]
    pub quiet: bool,
    /// Do not write report.html and its figures.
    #[arg(long)]
    pub no_report: bool,
    /// Encoding of the learned model: cbor (model.cbor) or json (model.json).
    #[arg(long, default_value_t = ModelFormat::default(), value_name = "FORMAT")]
    pub model_format: ModelFormat,
    /// EM starts: the deterministic time-based start, then N - 1 k-means++
    /// starts from --seed + 1, --seed + 2, ...; the highest log-likelihood is
    /// kept (the summary's em_starts lists every start). Range: 1 to 100.
    #[arg(long, default_value_t = GmmSettings::default().n_init, value_name = "N")]
    pub n_init: usize,
    /// Reflection band at the borders of (t, s): training rows within F of
    /// t = 0, t = 1, s = 0 or s = 1 are mirrored across that border before EM
    /// (0 = none). Range: 0 to 0.5.
    #[arg(long, default_value_t = GmmSettings::default().boundary_band, value_name = "F")]
    pub boundary_band: f64,
    /// Base frame of the chain: auto (from the recordings: origin at marker
    /// 0, x along the arm's mean start direction, y along the principal
    /// direction of the markers' motion across it), or OX,OY,OZ,XX,XY,XZ,YX,YY,YZ
    /// (origin in metres, the arm's direction, a y direction).
    #[arg(long, default_value_t = BaseFrame::default(), value_name = "auto|9 NUMBERS")]
    pub base_frame: BaseFrame,
}

/// Arguments of `stiffness learn`.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// Recorded markers: one DEMOS.csv (columns demo, time, marker, x, y,
    /// z), or one or more motion-capture files (C3D, wide CSV), one
    /// demonstration per file (docs/inputs.md).
    #[arg(long, value_name = "FILE", num_args = 1.., required = true)]
    pub demos: Vec<PathBuf>,
    /// Which motion-capture markers, in which unit.
    #[command(flatten)]
    pub mocap: MocapOptions,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Random seed (the default GMM initialisation is deterministic).
    /// Range: 0 to 18446744073709551615.
    #[arg(long, default_value_t = GmmSettings::default().seed, value_name = "S")]
    pub seed: u64,
    /// Markers to leave out, comma-separated ids (e.g. one hidden through a
    /// demo); the others are renumbered in order. Marker 0, the base, stays.
    #[arg(long, default_value = "", value_name = "IDS")]
    pub drop_markers: String,
    /// Demos to leave out, comma-separated ids.
    #[arg(long, default_value = "", value_name = "IDS")]
    pub drop_demos: String,
    /// Options of the method.
    #[command(flatten)]
    pub method: MethodOptions,
}

/// Arguments of `stiffness demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Random seed of the synthetic demonstrations. Range: 0 to 18446744073709551615.
    #[arg(long, default_value_t = synthetic::SyntheticConfig::default().seed, value_name = "S")]
    pub seed: u64,
    /// Number of synthetic demonstrations. Range: 1 to 1000.
    #[arg(long = "n-demos", default_value_t = synthetic::SyntheticConfig::default().demos, value_name = "N")]
    pub n_demos: usize,
    /// Markers along the arm, base included. Range: 3 to 100.
    #[arg(long, default_value_t = synthetic::SyntheticConfig::default().markers, value_name = "M")]
    pub markers: usize,
    /// Sampling rate in Hz. Range: 2 to 1000.
    #[arg(long, default_value_t = synthetic::SyntheticConfig::default().rate_hz, value_name = "HZ")]
    pub rate: f64,
    /// Marker noise (standard deviation, metres). Range: 0 to 0.01.
    #[arg(long, default_value_t = synthetic::SyntheticConfig::default().noise_m, value_name = "M")]
    pub noise: f64,
    /// Spread of the phase boundaries across the demonstrations (normalised
    /// time; each demo's exploration and approach ends shift together within
    /// +-F, stratified over the demos; 0 = today's demos). Range: 0 to 0.2.
    #[arg(long, default_value_t = synthetic::SyntheticConfig::default().timing_spread, value_name = "F")]
    pub timing_spread: f64,
    /// Options of the method.
    #[command(flatten)]
    pub method: MethodOptions,
}

/// Which controller `reproduce` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SystemArg {
    /// Time-directed system: the arm driven over time from its initial shape.
    Time,
    /// Arm-index-directed system: at every grid time the static pose integrated from the base.
    ArmIndex,
}

/// Arguments of `stiffness reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Learned model (model.cbor or model.json written by learn; the
    /// encoding is read from the content, not the name).
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Output: one row per (time, marker), columns time, marker, x, y, z.
    #[arg(long, value_name = "TRAJ.csv")]
    pub out: PathBuf,
    /// Offset of the joint variables: `NAME=VALUE[,NAME=VALUE...][@S0:S1][@t=T]`
    /// with NAME in theta_x, theta_y, theta_z (rad), dl (m), optionally only on
    /// the links with S0 <= s <= S1 and added at normalised time T (default 0,
    /// the start; the first grid time >= T), e.g. "theta_y=0.2@0.5:1@t=0.9".
    /// Range and onset apply to `--system time`; `arm-index` refuses them.
    /// Angles within +-pi, dl within +-0.5 times a link's rest length
    /// (docs/limits.md).
    #[arg(long, default_value = "", value_name = "SPEC")]
    pub perturb: String,
    /// Controller to run.
    #[arg(long, value_enum, default_value_t = SystemArg::Time)]
    pub system: SystemArg,
}

impl MethodOptions {
    /// `--components`, parsed and range-checked.
    pub fn components(&self) -> Result<Components, CliError> {
        parse_components(&self.components, &crate::limits::LEARN_COMPONENTS)
    }
}

/// The settings of the options (unchecked; `LearnSettings::check` follows
/// once); fails only on a bad `--components`.
pub(crate) fn settings_from(m: &MethodOptions, seed: u64) -> Result<LearnSettings, CliError> {
    let (components, auto) = match m.components()? {
        Components::Fixed(k) => (k, None),
        Components::Auto { min, max } => (max, Some(ComponentRange { min, max })),
    };
    let smoother = match (m.smoother, m.degree) {
        (SmootherArg::Polynomial, d) | (SmootherArg::Auto, d @ Some(_)) => {
            SmootherKind::Polynomial(d.map_or_else(PolynomialSettings::default, |degree| {
                PolynomialSettings { degree }
            }))
        }
        _ => SmootherKind::PSpline(PSplineSettings {
            segments_t: m.segments_t,
            segments_s: m.segments_s,
        }),
    };
    Ok(LearnSettings {
        links: m.links,
        smoother,
        gmm: GmmSettings {
            components,
            max_iter: m.max_iter,
            tol: m.tol,
            reg: m.reg,
            seed,
            auto,
            n_init: m.n_init,
            boundary_band: m.boundary_band,
            ..GmmSettings::default()
        },
        lqr: LqrSettings {
            horizon: m.horizon,
            r: m.r,
            terminal: m.terminal,
        },
        grid: GridSettings {
            grid_t: m.grid_t,
            train_s: m.train_s,
        },
        rest_length: m.rest_length,
        norm: m.norm,
        explore_end: m.explore_end,
        align: AlignSettings {
            method: m.align,
            band: m.align_band,
        },
        base_frame: m.base_frame,
    })
}

fn learn_error(e: stiffness_learn::LearnError) -> CliError {
    if e.is_input_error() {
        CliError::input(e)
    } else {
        CliError::other(e)
    }
}

/// Progress on standard error, one stage at a time; silent when asked or when
/// standard error is not a terminal.
struct Progress {
    bar: indicatif::ProgressBar,
}

impl Progress {
    fn new(quiet: bool) -> Self {
        let bar = if quiet || !std::io::stderr().is_terminal() {
            indicatif::ProgressBar::hidden()
        } else {
            let b = indicatif::ProgressBar::new(8);
            if let Ok(style) =
                indicatif::ProgressStyle::with_template("{prefix} [{pos}/{len}] {msg}")
            {
                b.set_style(style);
            }
            b.set_prefix("learn");
            b
        };
        Self { bar }
    }

    /// Runs `f` (which prints) with the bar hidden.
    fn suspend(&self, f: impl FnOnce()) {
        self.bar.suspend(f);
    }

    fn stage(&self, name: &str) {
        self.bar.inc(1);
        self.bar.set_message(name.to_string());
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}

/// The warnings of a run, each printed once as a `warning:` line on standard
/// error when it is added, kept for summary.json's `warnings` and the report.
#[derive(Debug, Default)]
struct Warnings(Vec<String>);

impl Warnings {
    /// Prints and keeps `text`, unless it was added before.
    fn add(&mut self, text: String) {
        if !self.0.contains(&text) {
            eprintln!("warning: {text}");
            self.0.push(text);
        }
    }
}

/// Learns into the folder `out` (written as a unit, see [`outdir`]) and
/// prints the summary; `warnings` (from reading and checking the recordings)
/// are printed first, then the output folder's and the learning run's;
/// `files` are written into the folder too, and `extra` is merged into the
/// summary. Unless `--quiet`, the report's path is the last line on
/// standard error.
fn learn_into(
    rec: &Recordings,
    settings: &ValidLearnSettings,
    out: (&Path, &FolderKind),
    files: Vec<(&str, Vec<u8>)>,
    method: &MethodOptions,
    warnings: Vec<String>,
    extra: Value,
) -> Result<(), CliError> {
    let mut shown = Warnings::default();
    warnings.into_iter().for_each(|w| shown.add(w));
    let mut dir = OutDir::begin(out.0, out.1)?;
    if let Some(w) = dir.foreign_warning() {
        shown.add(w);
    }
    let progress = Progress::new(method.quiet);
    let learned =
        stiffness_learn::learn(rec, settings, &mut |s| progress.stage(s)).map_err(learn_error)?;
    progress.suspend(|| {
        for w in &learned.stats().warnings {
            shown.add(w.to_string());
        }
    });
    progress.stage("writing");
    let mut summary = stiffness_io::summary::learn_summary(&learned, settings, &shown.0);
    if let (Value::Object(s), Value::Object(e)) = (&mut summary, extra) {
        s.extend(e);
    }
    let model_file = method.model_format.file_name();
    let model_bytes = stiffness_io::model::to_bytes(learned.model(), method.model_format)?;
    if let Value::Object(s) = &mut summary {
        s.insert("model_file".into(), json!(model_file));
    }
    let csv = stiffness_io::model::stiffness_csv(learned.model(), settings.norm)?;
    let report = if method.no_report {
        None
    } else {
        let clock = Instant::now();
        let r = stiffness_io::report::render(
            &learned,
            rec,
            &summary,
            stiffness_io::report::LEARN_TITLE,
        )?;
        if let Value::Object(s) = &mut summary {
            s.insert(
                "report_seconds".into(),
                json!(clock.elapsed().as_secs_f64()),
            );
        }
        Some(r)
    };
    drop(progress);
    for (name, bytes) in files {
        dir.write(name, &bytes)?;
    }
    dir.write(model_file, &model_bytes)?;
    dir.write("stiffness.csv", csv.as_bytes())?;
    for (name, bytes) in report.into_iter().flatten() {
        dir.write(&name, &bytes)?;
    }
    dir.commit(&mut summary)?;
    print_summary(&summary)?;
    if !method.quiet && !method.no_report {
        eprintln!("report: {}", out.0.join("report.html").display());
    }
    Ok(())
}

/// Runs `learn`.
pub fn learn(args: &LearnArgs) -> Result<(), CliError> {
    learn_limits::check_learn(args)?;
    let settings = settings_from(&args.method, args.seed)?
        .check()
        .map_err(learn_error)?;
    // Reader warnings wait until the whole input is validated, so that for bad
    // input the `error:` line is the first line on standard error.
    let drop_markers = drop::parse_ids(&args.drop_markers, "drop_markers", Naming::Cli)?;
    let drop_demos = drop::parse_ids(&args.drop_demos, "drop_demos", Naming::Cli)?;
    let source = read_source("--demos", &args.demos, &args.mocap)?;
    let table = drop::drop_rows(source.table, &drop_markers, &drop_demos, Naming::Cli)?;
    let file = stiffness_io::demos::from_table(&table)?;
    let reader_warnings = source.warnings.into_iter().chain(file.warnings);
    let rec = file.recordings;
    learn_limits::check_learn_data(&args.method, &settings, &rec, &table.source)?;
    let checked = stiffness_learn::check_recordings(&rec, &settings).map_err(learn_error)?;
    let warnings = reader_warnings
        .into_iter()
        .chain(checked.iter().map(ToString::to_string))
        .collect();
    let out = (args.out.as_path(), &outdir::LEARN);
    learn_into(
        &rec,
        &settings,
        out,
        Vec::new(),
        &args.method,
        warnings,
        json!({"dropped_markers": drop_markers, "dropped_demos": drop_demos}),
    )
}

/// Runs `demo`.
pub fn demo(args: &DemoArgs) -> Result<(), CliError> {
    learn_limits::check_demo(args)?;
    let settings = settings_from(&args.method, args.seed)?
        .check()
        .map_err(learn_error)?;
    let cfg = synthetic::SyntheticConfig {
        demos: args.n_demos,
        markers: args.markers,
        rate_hz: args.rate,
        noise_m: args.noise,
        seed: args.seed,
        timing_spread: args.timing_spread,
        ..Default::default()
    };
    let clock = Instant::now();
    let syn = synthetic::generate(&cfg).map_err(learn_error)?;
    let synth_seconds = clock.elapsed().as_secs_f64();
    // The generator knows where its exploration ends: use it unless given.
    let settings = match args.method.explore_end {
        Some(_) => settings,
        None => settings
            .with_explore_end(syn.mean_explore_end())
            .map_err(learn_error)?,
    };
    let warnings = stiffness_learn::check_recordings(&syn.recordings, &settings)
        .map_err(learn_error)?
        .iter()
        .map(ToString::to_string)
        .collect();
    let recordings = stiffness_io::demos::to_csv(&syn.recordings)?.into_bytes();
    let extra = json!({
        "synthetic_seconds": synth_seconds,
        "seed": args.seed,
        "explore_end_fraction": syn.mean_explore_end(),
        "demos_csv": args.out.join("demos.csv").display().to_string(),
    });
    let out = (args.out.as_path(), &outdir::DEMO);
    let files = vec![("demos.csv", recordings)];
    learn_into(
        &syn.recordings,
        &settings,
        out,
        files,
        &args.method,
        warnings,
        extra,
    )
}

/// Runs `reproduce`.
pub fn reproduce(args: &ReproduceArgs) -> Result<(), CliError> {
    learn_limits::check_reproduce(args)?;
    let system = match args.system {
        SystemArg::Time => System::Time,
        SystemArg::ArmIndex => System::ArmIndex,
    };
    let perturb = reproduce::parse_perturbation(&args.perturb, system)?;
    let (model, _) = crate::cmd::gains::read_model(&args.model)?;
    reproduce::check_perturbation(&perturb, &model, &crate::memory::limit(), Naming::Cli)?;
    let clock = Instant::now();
    let r = reproduce::run(&model, &perturb, system, &args.model.display().to_string())?;
    let seconds = clock.elapsed().as_secs_f64();
    let header: Vec<String> = ["time", "marker", "x", "y", "z"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let rows = r.rows();
    let place = args.out.display().to_string();
    // The figure beside the CSV (docs/cli.md): drawn before anything is written.
    let figure_path = reproduce::figure_path(&args.out);
    let figure = stiffness_report::render_trajectory(&stiffness_report::TrajectoryInput {
        title: "stiffness reproduce".into(),
        system: system.name().into(),
        perturbation: args.perturb.clone(),
        time_s: r.run.time_s.clone(),
        run: r.run.points.clone(),
        reference: r.mean.points.clone(),
    })
    .map_err(|e| CliError::other(format!("reproduce figure: {e}")))?;
    write_atomic(
        &args.out,
        format_csv(&place, &header, rows.iter().map(|r| r.as_slice()))?.as_bytes(),
    )?;
    write_atomic(&figure_path, figure.as_bytes())?;
    print_summary(&json!({
        "times": r.run.t.len(),
        "markers": model.markers(),
        "links": model.links(),
        "duration_s": model.duration_s(),
        "system": system.name(),
        "figure": figure_path.display().to_string(),
        "rmse_from_unperturbed": r.rmse_from_unperturbed(),
        "final_tip_error": r.final_tip_error(),
        "reproduce_seconds": seconds,
    }))
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(Debug, Parser)]
    struct Method {
        #[command(flatten)]
        m: MethodOptions,
    }

    fn parse(args: &[&str]) -> Result<MethodOptions, clap::Error> {
        Method::try_parse_from(std::iter::once("learn").chain(args.iter().copied())).map(|p| p.m)
    }

    #[test]
    fn option_defaults_are_the_library_defaults() {
        let m = parse(&[]).unwrap();
        assert_eq!(settings_from(&m, 0).unwrap(), LearnSettings::default());
    }

    #[test]
    fn enums_parse_through_the_libraries_names() {
        let m = parse(&[
            "--terminal",
            "zero",
            "--horizon",
            "finite-continuous",
            "--norm",
            "max-eig",
            "--degree",
            "5",
            "--explore-end",
            "0.4",
        ])
        .unwrap();
        let s = settings_from(&m, 3).unwrap();
        assert_eq!(s.lqr.terminal, Terminal::Zero);
        assert_eq!(s.lqr.horizon, Horizon::FiniteContinuous);
        assert_eq!(s.norm, NormKind::MaxEig);
        assert_eq!(
            s.smoother,
            SmootherKind::Polynomial(PolynomialSettings { degree: 5 })
        );
        assert_eq!((s.explore_end, s.gmm.seed), (Some(0.4), 3));
        let m = parse(&["--smoother", "polynomial"]).unwrap();
        assert_eq!(
            settings_from(&m, 0).unwrap().smoother,
            SmootherKind::Polynomial(PolynomialSettings::default())
        );
        let m = parse(&[
            "--align",
            "dtw",
            "--align-band",
            "0.1",
            "--components",
            "auto:3-9",
        ])
        .unwrap();
        let s = settings_from(&m, 0).unwrap();
        assert_eq!(
            s.align,
            AlignSettings {
                method: AlignMethod::Dtw,
                band: 0.1
            }
        );
        assert_eq!(s.gmm.auto, Some(ComponentRange { min: 3, max: 9 }));
        assert_eq!(s.gmm.components, 9);
        let m = parse(&["--components", "auto:9-3"]).unwrap();
        assert!(
            settings_from(&m, 0)
                .unwrap_err()
                .to_string()
                .contains("reversed")
        );
        for bad in [
            ["--align", "warp"],
            ["--terminal", "sometimes"],
            ["--horizon", "forever"],
            ["--norm", "frobenius"],
        ] {
            let e = parse(&bad).unwrap_err().to_string();
            assert!(e.contains("unknown"), "{e}");
        }
    }
}
