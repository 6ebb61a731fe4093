//! The limits of `learn`, `demo` and `reproduce` (docs/limits.md): every
//! numeric option's range, and the memory estimate of the run, checked
//! before any work and before any file is written.
//!
//! `learn` calls [`check_learn`] first (options alone), then
//! [`check_learn_data`] once DEMOS.csv is read (the estimate needs the number
//! of demos and samples; the rest length and the P-spline segments are
//! checked against the data); `demo` calls [`check_demo`] (its data is
//! synthetic, so everything is known up front); `reproduce` calls
//! [`check_reproduce`], then [`check_perturbation`] once the model is read.

use stiffness_learn::{AlignMethod, Model, Perturbation, Recordings};

use super::components::Components;
use super::learn::{DemoArgs, LearnArgs, MethodOptions, ReproduceArgs};
use crate::limits::show;
use crate::output::check_out_file;
use crate::{CliError, limits, memory};

/// The longest demo `demo` synthesises (4 s mean, +-0.5 s), for its estimate.
const DEMO_MAX_DURATION_S: f64 = 4.5;

/// Checks the ranges of the method's options (shared by `learn` and `demo`).
pub fn check_method(m: &MethodOptions) -> Result<(), CliError> {
    limits::LEARN_LINKS.check_int(m.links)?;
    m.components()?;
    limits::LEARN_ALIGN_BAND.check_real(m.align_band)?;
    limits::LEARN_N_INIT.check_int(m.n_init)?;
    limits::LEARN_BOUNDARY_BAND.check_real(m.boundary_band)?;
    if let Some(d) = m.degree {
        limits::LEARN_DEGREE.check_int(d)?;
    }
    limits::LEARN_SEGMENTS_T.check_int(m.segments_t)?;
    limits::LEARN_SEGMENTS_S.check_int(m.segments_s)?;
    limits::LEARN_R.check_real(m.r)?;
    limits::LEARN_GRID_T.check_int(m.grid_t)?;
    limits::LEARN_TRAIN_S.check_int(m.train_s)?;
    if let Some(l) = m.rest_length {
        limits::REST_LENGTH.check_real(l)?;
    }
    if let Some(e) = m.explore_end {
        limits::LEARN_EXPLORE_END.check_real(e)?;
    }
    limits::LEARN_MAX_ITER.check_int(m.max_iter)?;
    limits::LEARN_TOL.check_real(m.tol)?;
    limits::LEARN_REG.check_real(m.reg)?;
    if let Some(degree) = polynomial_degree(m)
        && degree >= m.links
    {
        return Err(CliError::input(format!(
            "--degree {degree} (the polynomial smoother) needs at least {} links, --links is {}: \
             along s the surface is fitted through the links' positions",
            degree + 1,
            m.links
        )));
    }
    Ok(())
}

/// The degree of the polynomial smoother, when it is the one chosen (7
/// unless `--degree` says otherwise).
fn polynomial_degree(m: &MethodOptions) -> Option<usize> {
    use super::learn::SmootherArg;
    match (m.smoother, m.degree) {
        (SmootherArg::Polynomial, d) | (SmootherArg::Auto, d @ Some(_)) => Some(d.unwrap_or(7)),
        _ => None,
    }
}

/// Numbers per sample of the smoother's design matrix (see
/// [`memory::LearnSizes::design_per_sample`]).
fn design_per_sample(m: &MethodOptions) -> usize {
    match polynomial_degree(m) {
        Some(d) => m.links.saturating_mul((d + 1) * (d + 2) / 2),
        None => m.segments_t + 3,
    }
}

/// The sizes of a learning run on `demos` demos of `samples` samples in all.
fn learn_sizes(
    m: &MethodOptions,
    demos: usize,
    samples: usize,
    markers: usize,
) -> memory::LearnSizes {
    memory::LearnSizes {
        demos,
        samples,
        markers,
        links: m.links,
        grid_t: m.grid_t,
        train_s: m.train_s,
        components: m.components().map_or(1, Components::max),
        design_per_sample: design_per_sample(m),
        report: !m.no_report,
    }
}

/// `--grid-t G, --links N, --components K (with ...)` for memory messages:
/// the options that set a learning run's size.
fn sizes_text(m: &MethodOptions, data: &str) -> String {
    format!(
        "--grid-t {} with --links {} and --components {} ({data})",
        m.grid_t, m.links, m.components
    )
}

/// Bytes of the two stages the estimate of [`memory::learn`] does not
/// cover: the retimed copy of the recordings (`--align` other than none) and
/// the mixtures of every K kept while `--components auto` chooses one.
fn align_and_selection_bytes(m: &MethodOptions, samples: usize, markers: usize) -> f64 {
    const F64: f64 = 8.0;
    let align = match m.align {
        AlignMethod::None => 0.0,
        _ => (samples as f64) * (markers as f64 * 3.0 + 8.0) * F64,
    };
    let selection = match m.components() {
        Ok(Components::Auto { min, max }) => {
            let d = stiffness_learn::COLUMNS.len() as f64;
            (min..=max)
                .map(|k| k as f64 * (1.0 + d + d * d))
                .sum::<f64>()
                * 2.0
                * F64
        }
        _ => 0.0,
    };
    align + selection
}

/// With `--components auto:MIN-MAX`, MIN must not exceed the GMM's
/// training rows (demos x grid-t x the links that train).
fn check_components_rows(m: &MethodOptions, demos: usize) -> Result<(), CliError> {
    if let Components::Auto { min, .. } = m.components()? {
        let rows = demos
            .saturating_mul(m.grid_t)
            .saturating_mul(m.train_s.min(m.links));
        if min > rows {
            return Err(CliError::input(format!(
                "--components {}: MIN = {min} exceeds the {rows} training rows of the mixture \
                 ({demos} demos x --grid-t {} x {} links)",
                m.components,
                m.grid_t,
                m.train_s.min(m.links)
            )));
        }
    }
    Ok(())
}

/// `learn`, before reading anything: option ranges.
pub fn check_learn(args: &LearnArgs) -> Result<(), CliError> {
    limits::SEED.check_int(args.seed)?;
    check_method(&args.method)
}

/// `learn`, once DEMOS.csv is read: the memory estimate, the demos'
/// durations, `--rest-length` against the recorded arm, and the P-spline
/// segments along t against each demo's samples.
pub fn check_learn_data(m: &MethodOptions, rec: &Recordings, src: &str) -> Result<(), CliError> {
    let samples: usize = rec.demos.iter().map(|d| d.times.len()).sum();
    let data = format!("{} demos, {samples} samples of {src}", rec.demos.len());
    check_components_rows(m, rec.demos.len())?;
    memory::check(
        &sizes_text(m, &data),
        memory::learn(&learn_sizes(m, rec.demos.len(), samples, rec.n_markers))
            + align_and_selection_bytes(m, samples, rec.n_markers),
    )?;
    stiffness_learn::ranges::check_durations(rec)
        .map_err(|e| CliError::input(format!("{src}: {e}")))?;
    if let Some(l) = m.rest_length {
        super::joints::check_rest_length(l, rec, src)?;
    }
    Ok(())
}

/// `demo`, before anything is generated or written: option ranges and the
/// memory of the recordings and of the learning run.
pub fn check_demo(args: &DemoArgs) -> Result<(), CliError> {
    limits::SEED.check_int(args.seed)?;
    limits::DEMO_N_DEMOS.check_int(args.n_demos)?;
    limits::DEMO_MARKERS.check_int(args.markers)?;
    limits::DEMO_RATE.check_real(args.rate)?;
    limits::DEMO_NOISE.check_real(args.noise)?;
    limits::DEMO_TIMING_SPREAD.check_real(args.timing_spread)?;
    check_method(&args.method)?;
    check_components_rows(&args.method, args.n_demos)?;
    let per_demo = (DEMO_MAX_DURATION_S * args.rate).round() as usize + 1;
    let samples = per_demo.saturating_mul(args.n_demos);
    let data = format!(
        "--n-demos {} at --rate {} Hz with --markers {}: {samples} samples",
        args.n_demos, args.rate, args.markers
    );
    let bytes = memory::demo_recordings(samples, args.markers)
        + memory::learn(&learn_sizes(
            &args.method,
            args.n_demos,
            samples,
            args.markers,
        ))
        + align_and_selection_bytes(&args.method, samples, args.markers);
    memory::check(&sizes_text(&args.method, &data), bytes)
}

/// `reproduce`, before reading the model: the output path.
pub fn check_reproduce(args: &ReproduceArgs) -> Result<(), CliError> {
    check_out_file("--out", &args.out)?;
    memory::check_input_file("--model", &args.model, memory::MODEL_FACTOR)
}

/// `reproduce`, once the model is read: the perturbation's angles within
/// [`limits::PERTURB_ANGLE`], its `dl` within [`limits::PERTURB_DL_FRACTION`]
/// of the model's link rest length, and the memory of the trajectory.
pub fn check_perturbation(p: &Perturbation, model: &Model) -> Result<(), CliError> {
    for (name, v) in ["theta_x", "theta_y", "theta_z"]
        .iter()
        .zip(&p.offsets[..3])
    {
        if limits::PERTURB_ANGLE.check_real(*v).is_err() {
            return Err(CliError::input(format!(
                "--perturb {name}={} is out of range: must be {} rad",
                show(*v),
                limits::PERTURB_ANGLE.bounds.text()
            )));
        }
    }
    let link = model.rest_length() / model.links().max(1) as f64;
    let dl = p.offsets[3];
    if limits::PERTURB_DL_FRACTION.check_real(dl / link).is_err() {
        return Err(CliError::input(format!(
            "--perturb dl={} is out of range: must be {} times the model's link rest length \
             ({link} m), so that every link keeps a positive length",
            show(dl),
            limits::PERTURB_DL_FRACTION.bounds.text()
        )));
    }
    memory::check(
        &format!(
            "the model's {} grid times with {} markers",
            model.grid_t().len(),
            model.markers()
        ),
        memory::reproduce(model.grid_t().len(), model.markers(), model.links()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    fn parse(args: &[&str]) -> crate::Command {
        let mut all = vec!["stiffness"];
        all.extend_from_slice(args);
        crate::Cli::try_parse_from(all).unwrap().command
    }

    fn demo_error(args: &[&str]) -> String {
        let mut all = vec!["demo", "--out", "unused"];
        all.extend_from_slice(args);
        match parse(&all) {
            crate::Command::Demo(a) => check_demo(&a).unwrap_err().to_string(),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn defaults_pass_and_the_issue_cases_are_refused_naming_the_option() {
        let _serial = crate::memory::TEST_LOCK
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        match parse(&["demo", "--out", "x"]) {
            crate::Command::Demo(a) => check_demo(&a).unwrap(),
            other => panic!("{other:?}"),
        }
        for (args, option) in [
            (&["--rate", "1e9"][..], "--rate"),
            (&["--rate", "1e-300"], "--rate"),
            (&["--n-demos", "100000"], "--n-demos"),
            (&["--markers", "2"], "--markers"),
            (&["--noise", "1e300"], "--noise"),
            (&["--links", "100000"], "--links"),
            (&["--links", "1"], "--links"),
            (&["--grid-t", "100000000"], "--grid-t"),
            (&["--segments-t", "100000"], "--segments-t"),
            (&["--segments-s", "1001"], "--segments-s"),
            (&["--rest-length", "1e300"], "--rest-length"),
            (&["--max-iter", "1000000000"], "--max-iter"),
            (&["--links", "4", "--smoother", "polynomial"], "--degree 7"),
            (&["--links", "5", "--degree", "5"], "--degree 5"),
            (&["--timing-spread", "0.5"], "--timing-spread"),
            (&["--align-band", "0"], "--align-band"),
            (&["--align-band", "1.5"], "--align-band"),
            (&["--components", "auto:8-2"], "--components"),
            (&["--components", "auto:0-2"], "--components"),
            (&["--components", "auto:1-2000"], "--components"),
            (
                &[
                    "--n-demos",
                    "1",
                    "--grid-t",
                    "2",
                    "--train-s",
                    "1",
                    "--components",
                    "auto:5-9",
                ],
                "--components",
            ),
        ] {
            let m = demo_error(args);
            assert!(m.starts_with(option), "{args:?}: {m}");
        }
    }

    #[test]
    fn large_but_valid_sizes_are_refused_by_the_memory_estimate() {
        let _serial = crate::memory::TEST_LOCK
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        crate::memory::set_limit(Some(1 << 30)).unwrap();
        let m = demo_error(&["--grid-t", "100000", "--links", "1000"]);
        assert!(
            m.contains("--grid-t 100000 with --links 1000") && m.contains("needs an estimated"),
            "{m}"
        );
        assert!(m.contains("1.0 GiB set by --max-memory"), "{m}");
        crate::memory::set_limit(None).unwrap();
    }
}
