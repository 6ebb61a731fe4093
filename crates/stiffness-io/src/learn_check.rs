//! `learn`'s checks of the recordings against the settings, once they are
//! read and before any work, for every front end that learns (`stiffness
//! learn`, the Python package's `stiffness.learn`): `components
//! auto:MIN-MAX` against the training rows, the memory estimate of the run
//! against the limit, each demo's duration, the rest length against the
//! recorded arm. Messages name the options as the [`Naming`] passed says.

use continuum_kinematics::{Recordings, estimate_rest_length};
use stiffness_learn::{AlignMethod, LearnSettings, SmootherKind};

use crate::memory::{self, Limit};
use crate::naming::Naming;
use crate::show::show;
use crate::{Error, Result};

/// How far the rest length may lie from the recorded arm's length (a
/// factor).
pub const REST_LENGTH_FACTOR: f64 = 10.0;

/// Numbers per sample of the smoother's design matrix (see
/// [`memory::LearnSizes::design_per_sample`]).
fn design_per_sample(s: &LearnSettings) -> usize {
    match s.smoother {
        SmootherKind::Polynomial(p) => {
            let d = p.degree;
            s.links.saturating_mul((d + 1) * (d + 2) / 2)
        }
        SmootherKind::PSpline(p) => p.segments_t + 3,
    }
}

/// The sizes of a learning run with the settings `s` on `demos` demos of
/// `samples` samples in all of `markers` markers; `report`: whether the
/// report is rendered too.
pub fn learn_sizes(
    s: &LearnSettings,
    demos: usize,
    samples: usize,
    markers: usize,
    report: bool,
) -> memory::LearnSizes {
    memory::LearnSizes {
        demos,
        samples,
        markers,
        links: s.links,
        grid_t: s.grid.grid_t,
        train_s: s.grid.train_s,
        components: s.gmm.components,
        design_per_sample: design_per_sample(s),
        report,
    }
}

/// `--grid-t G with --links N and --components K (data)` for memory
/// messages: the options that set a learning run's size, named as `naming`
/// does; `components` as given (`10`, `auto:5-20`).
pub fn sizes_text(s: &LearnSettings, components: &str, data: &str, naming: Naming) -> String {
    format!(
        "{} {} with {} {} and {} {components} ({data})",
        naming.option("grid_t"),
        s.grid.grid_t,
        naming.option("links"),
        s.links,
        naming.option("components"),
    )
}

/// Bytes of the two stages the estimate of [`memory::learn`] does not
/// cover: the retimed copy of the recordings (an alignment other than none)
/// and the mixtures of every K kept while `components auto` chooses one.
pub fn align_and_selection_bytes(s: &LearnSettings, samples: usize, markers: usize) -> f64 {
    const F64: f64 = 8.0;
    let align = match s.align.method {
        AlignMethod::None => 0.0,
        _ => (samples as f64) * (markers as f64 * 3.0 + 8.0) * F64,
    };
    let selection = match s.gmm.auto {
        Some(range) => {
            let d = stiffness_learn::COLUMNS.len() as f64;
            (range.min..=range.max)
                .map(|k| k as f64 * (1.0 + d + d * d))
                .sum::<f64>()
                * 2.0
                * F64
        }
        None => 0.0,
    };
    align + selection
}

/// With `components auto:MIN-MAX`, MIN must not exceed the mixture's
/// training rows (demos x grid_t x the links that train).
pub fn check_components_rows(
    s: &LearnSettings,
    components: &str,
    demos: usize,
    naming: Naming,
) -> Result<()> {
    if let Some(range) = s.gmm.auto {
        let used = s.grid.train_s.min(s.links);
        let rows = demos.saturating_mul(s.grid.grid_t).saturating_mul(used);
        if range.min > rows {
            return Err(Error::input(format!(
                "{} {components}: MIN = {} exceeds the {rows} training rows of the mixture \
                 ({demos} demos x {} {} x {used} links)",
                naming.option("components"),
                range.min,
                naming.option("grid_t"),
                s.grid.grid_t,
            )));
        }
    }
    Ok(())
}

/// Checks a rest length against the recorded arm: within a factor
/// [`REST_LENGTH_FACTOR`] of the median arc length of the samples' marker
/// curves (a value farther off is a unit error, and the elongations `dl`
/// would lose every digit to it). `src` names the recordings.
pub fn check_rest_length(
    rest_length: f64,
    rec: &Recordings,
    src: &str,
    naming: Naming,
) -> Result<()> {
    let recorded = estimate_rest_length(rec).map_err(|e| Error::input_at(src, e))?;
    let ratio = rest_length / recorded;
    if !(ratio.is_finite() && (1.0 / REST_LENGTH_FACTOR..=REST_LENGTH_FACTOR).contains(&ratio)) {
        return Err(Error::input(format!(
            "{} {} is out of range for {src}: the recorded arm is \
             {recorded} m long (median arc length); the rest length must lie within a factor \
             {REST_LENGTH_FACTOR} of it",
            naming.option("rest_length"),
            show(rest_length)
        )));
    }
    Ok(())
}

/// `learn`, once the recordings `rec` (from `src`) are read: `components`
/// (as given) against the training rows, the memory estimate of the run
/// (with the report when `report`) against `limit`, the demos' durations,
/// the rest length against the recorded arm.
pub fn check_learn_data(
    s: &LearnSettings,
    components: &str,
    rec: &Recordings,
    src: &str,
    report: bool,
    limit: &Limit,
    naming: Naming,
) -> Result<()> {
    let samples: usize = rec.demos.iter().map(|d| d.times.len()).sum();
    let data = format!("{} demos, {samples} samples of {src}", rec.demos.len());
    check_components_rows(s, components, rec.demos.len(), naming)?;
    limit.check(
        &sizes_text(s, components, &data, naming),
        memory::learn(&learn_sizes(
            s,
            rec.demos.len(),
            samples,
            rec.n_markers,
            report,
        )) + align_and_selection_bytes(s, samples, rec.n_markers),
        naming,
    )?;
    stiffness_learn::ranges::check_durations(rec)
        .map_err(|e| Error::input(format!("{src}: {e}")))?;
    if let Some(l) = s.rest_length {
        check_rest_length(l, rec, src, naming)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_rows_name_the_options_of_each_front_end() {
        let mut s = LearnSettings::default();
        assert_eq!(
            sizes_text(&s, "10", "3 demos", Naming::Cli),
            format!(
                "--grid-t {} with --links {} and --components 10 (3 demos)",
                s.grid.grid_t, s.links
            )
        );
        assert!(sizes_text(&s, "10", "x", Naming::Python).starts_with("grid_t "));
        s.gmm.auto = Some(stiffness_learn::ComponentRange { min: 50, max: 60 });
        s.grid.grid_t = 2;
        s.grid.train_s = 1;
        let e = check_components_rows(&s, "auto:50-60", 3, Naming::Python).unwrap_err();
        assert_eq!(
            e.message(),
            "components auto:50-60: MIN = 50 exceeds the 6 training rows of the mixture \
             (3 demos x grid_t 2 x 1 links)"
        );
        assert!(check_components_rows(&s, "auto:50-60", 30, Naming::Cli).is_ok());
        assert!(align_and_selection_bytes(&s, 10, 3) > 0.0);
    }
}
