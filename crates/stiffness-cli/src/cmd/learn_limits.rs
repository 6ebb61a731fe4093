//! The limits of `learn`, `demo` and `reproduce` (docs/limits.md): every
//! numeric option's range, and the memory estimate of the run, checked
//! before any work and before any file is written.
//!
//! `learn` calls [`check_learn`] first (options alone), then
//! [`check_learn_data`] once DEMOS.csv is read (the estimate needs the number
//! of demos and samples; the rest length and the P-spline segments are
//! checked against the data); `demo` calls [`check_demo`] (its data is
//! synthetic, so everything is known up front); `reproduce` calls
//! [`check_reproduce`], then stiffness-io's `reproduce::check_perturbation` once
//! the model is read.

use stiffness_io::learn_check;
use stiffness_io::naming::Naming;
use stiffness_learn::{LearnSettings, Recordings};

use super::learn::{DemoArgs, LearnArgs, MethodOptions, ReproduceArgs};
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

/// `learn`, before reading anything: option ranges.
pub fn check_learn(args: &LearnArgs) -> Result<(), CliError> {
    limits::SEED.check_int(args.seed)?;
    check_method(&args.method)
}

/// `learn`, once DEMOS.csv is read: `--components auto:MIN-MAX` against
/// the training rows, the memory estimate, the demos' durations and
/// `--rest-length` against the recorded arm (stiffness-io's `learn_check`,
/// shared with the Python package).
pub fn check_learn_data(
    m: &MethodOptions,
    settings: &LearnSettings,
    rec: &Recordings,
    src: &str,
) -> Result<(), CliError> {
    Ok(learn_check::check_learn_data(
        settings,
        &m.components,
        rec,
        src,
        !m.no_report,
        &memory::limit(),
        Naming::Cli,
    )?)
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
    let settings = super::learn::settings_from(&args.method, args.seed)?;
    let components = &args.method.components;
    learn_check::check_components_rows(&settings, components, args.n_demos, Naming::Cli)?;
    let per_demo = (DEMO_MAX_DURATION_S * args.rate).round() as usize + 1;
    let samples = per_demo.saturating_mul(args.n_demos);
    let data = format!(
        "--n-demos {} at --rate {} Hz with --markers {}: {samples} samples",
        args.n_demos, args.rate, args.markers
    );
    let bytes = memory::demo_recordings(samples, args.markers)
        + memory::learn(&learn_check::learn_sizes(
            &settings,
            args.n_demos,
            samples,
            args.markers,
            !args.method.no_report,
        ))
        + learn_check::align_and_selection_bytes(&settings, samples, args.markers);
    memory::check(
        &learn_check::sizes_text(&settings, components, &data, Naming::Cli),
        bytes,
    )
}

/// `reproduce`, before reading the model: the output path.
pub fn check_reproduce(args: &ReproduceArgs) -> Result<(), CliError> {
    check_out_file("--out", &args.out)?;
    memory::check_input_file("--model", &args.model, memory::MODEL_FACTOR)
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
