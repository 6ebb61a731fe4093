//! The documented range of every numeric setting (docs/limits.md), one
//! constant each, for every caller: the command line binds its options to
//! them (the "Range:" of `--help` is [`Bounds::text`] of the same constant),
//! and a model file's stored settings are held to them when it is read
//! ([`check_settings`]).
//!
//! ```
//! use stiffness_learn::ranges::{self, Bounds};
//!
//! assert_eq!(ranges::LINKS, Bounds::int(3, 1000));
//! assert!(ranges::REG.contains_real(1e-4));
//! assert!(!ranges::REG.contains_real(1e-9));
//! assert_eq!(ranges::EXPLORE_END.text(), "> 0 and < 0.8");
//! ```

use crate::model_format::show;
use crate::{LearnSettings, Recordings, SmootherKind};

/// A valid range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bounds {
    /// Integers `min..=max`.
    Int {
        /// Smallest value.
        min: u64,
        /// Largest value.
        max: u64,
    },
    /// Finite real numbers between `min` and `max`.
    Real {
        /// Lower end.
        min: f64,
        /// Whether `min` itself is excluded.
        min_excluded: bool,
        /// Upper end.
        max: f64,
        /// Whether `max` itself is excluded.
        max_excluded: bool,
    },
}

impl Bounds {
    /// Integers `min..=max`.
    pub const fn int(min: u64, max: u64) -> Self {
        Self::Int { min, max }
    }

    /// Reals in `[min, max]`.
    pub const fn closed(min: f64, max: f64) -> Self {
        Self::Real {
            min,
            min_excluded: false,
            max,
            max_excluded: false,
        }
    }

    /// Reals in `(min, max]`.
    pub const fn above(min: f64, max: f64) -> Self {
        Self::Real {
            min,
            min_excluded: true,
            max,
            max_excluded: false,
        }
    }

    /// Reals in `(min, max)`.
    pub const fn open(min: f64, max: f64) -> Self {
        Self::Real {
            min,
            min_excluded: true,
            max,
            max_excluded: true,
        }
    }

    /// The range as written in `--help` and docs/limits.md: `1 to 1000`,
    /// `0 to 1e10`, `> 0 and <= 1e6`, `> 0 and < 0.8`.
    pub fn text(&self) -> String {
        match *self {
            Self::Int { min, max } => format!("{min} to {max}"),
            Self::Real {
                min,
                min_excluded,
                max,
                max_excluded,
            } => match (min_excluded, max_excluded) {
                (false, false) => format!("{} to {}", num(min), num(max)),
                (true, false) => format!("> {} and <= {}", num(min), num(max)),
                (false, true) => format!(">= {} and < {}", num(min), num(max)),
                (true, true) => format!("> {} and < {}", num(min), num(max)),
            },
        }
    }

    /// Whether the integer `v` lies in the range.
    pub fn contains_int(&self, v: u64) -> bool {
        match *self {
            Self::Int { min, max } => (min..=max).contains(&v),
            Self::Real { .. } => self.contains_real(v as f64),
        }
    }

    /// Whether `v` lies in the range (NaN and infinities never do; an
    /// integer range holds only whole numbers).
    pub fn contains_real(&self, v: f64) -> bool {
        match *self {
            Self::Int { min, max } => {
                v.is_finite() && v.fract() == 0.0 && v >= min as f64 && v <= max as f64
            }
            Self::Real {
                min,
                min_excluded,
                max,
                max_excluded,
            } => {
                v.is_finite()
                    && if min_excluded { v > min } else { v >= min }
                    && if max_excluded { v < max } else { v <= max }
            }
        }
    }
}

/// A number as written in ranges: integers plainly, powers of ten as `1e6`.
fn num(v: f64) -> String {
    let lg = v.abs().log10();
    if v != 0.0 && lg.fract() == 0.0 && lg.abs() >= 4.0 {
        format!("{}1e{}", if v < 0.0 { "-" } else { "" }, lg as i64)
    } else {
        format!("{v}")
    }
}

/// Links N of the chain: the stiffness contrasts need links on both halves
/// of the arm and the arm-index system three grid points.
pub const LINKS: Bounds = Bounds::int(3, 1000);
/// Components K of the mixture requested.
pub const COMPONENTS: Bounds = Bounds::int(1, 1000);
/// Total degree of the polynomial smoother.
pub const DEGREE: Bounds = Bounds::int(1, crate::settings::MAX_DEGREE as u64);
/// P-spline segments along t.
pub const SEGMENTS_T: Bounds = Bounds::int(1, 1000);
/// P-spline segments along s.
pub const SEGMENTS_S: Bounds = Bounds::int(1, 1000);
/// Control weight r in standardised units.
pub const R: Bounds = Bounds::closed(1e-12, 1e6);
/// Values of t on the grid.
pub const GRID_T: Bounds = Bounds::int(2, 100_000);
/// Links whose grid rows train the mixture.
pub const TRAIN_S: Bounds = Bounds::int(1, 1000);
/// Normalised time where the exploration ends.
pub const EXPLORE_END: Bounds = Bounds::open(0.0, 0.8);
/// Most EM iterations.
pub const MAX_ITER: Bounds = Bounds::int(1, 10_000);
/// EM tolerance.
pub const TOL: Bounds = Bounds::closed(0.0, 1e10);
/// EM regulariser in standardised units (below 1e-8 a collapsing component's
/// covariance is not positive definite in double precision).
pub const REG: Bounds = Bounds::closed(1e-8, 1e6);
/// Sakoe-Chiba band of the DTW alignment, a fraction of the length.
pub const ALIGN_BAND: Bounds = Bounds::above(0.0, 1.0);
/// Rest length of the arm in metres.
pub const REST_LENGTH: Bounds = Bounds::above(0.0, 1000.0);
/// Duration of each demonstration in seconds (the mean is the controller's
/// time scale). Beyond an hour the Riccati stages fail or slow down: at
/// 4.2e5 s the finite-horizon recursion did not converge, and the Riccati
/// ODE's time grows linearly with the duration (25 s at 4.2e4 s).
pub const DURATION_S: Bounds = Bounds::closed(1e-3, 3600.0);

/// A demonstration whose duration is outside [`DURATION_S`].
#[derive(Debug, Clone, PartialEq)]
pub struct DurationOutOfRange {
    /// The demo's id.
    pub demo: i64,
    /// Its duration in seconds (last minus first sample time).
    pub seconds: f64,
}

impl std::fmt::Display for DurationOutOfRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "demo {} lasts {} s; learn accepts demonstrations from {} s (are the times in seconds?)",
            self.demo,
            show(self.seconds),
            DURATION_S.text()
        )
    }
}

/// Holds every demonstration's duration to [`DURATION_S`].
///
/// # Errors
/// The first demo out of range.
pub fn check_durations(rec: &Recordings) -> Result<(), DurationOutOfRange> {
    for d in &rec.demos {
        let (Some(first), Some(last)) = (d.times.first(), d.times.last()) else {
            continue;
        };
        let seconds = last - first;
        if !DURATION_S.contains_real(seconds) {
            return Err(DurationOutOfRange {
                demo: d.id,
                seconds,
            });
        }
    }
    Ok(())
}

/// A setting out of its range: which (its path in a model file,
/// `settings.gmm.components`), its value as written in messages, the range.
#[derive(Debug, Clone, PartialEq)]
pub struct OutOfRange {
    /// The setting's path.
    pub field: &'static str,
    /// Its value, in shortest round-trip form.
    pub value: String,
    /// Its range.
    pub bounds: Bounds,
}

impl std::fmt::Display for OutOfRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kind = match self.bounds {
            Bounds::Int { .. } => "an integer from ",
            Bounds::Real { .. } => "",
        };
        write!(
            f,
            "{} is {}, out of range: must be {kind}{} (see docs/limits.md)",
            self.field,
            self.value,
            self.bounds.text()
        )
    }
}

/// Holds every numeric setting to its range (the ranges the command line's
/// options have), naming the first one outside by its path in a model file.
///
/// # Errors
/// The first setting out of range.
pub fn check_settings(s: &LearnSettings) -> Result<(), OutOfRange> {
    let int = |field, v: usize, bounds: Bounds| {
        if bounds.contains_int(v as u64) {
            Ok(())
        } else {
            Err(OutOfRange {
                field,
                value: v.to_string(),
                bounds,
            })
        }
    };
    let real = |field, v: f64, bounds: Bounds| {
        if bounds.contains_real(v) {
            Ok(())
        } else {
            Err(OutOfRange {
                field,
                value: show(v),
                bounds,
            })
        }
    };
    int("settings.links", s.links, LINKS)?;
    int("settings.gmm.components", s.gmm.components, COMPONENTS)?;
    int("settings.gmm.max_iter", s.gmm.max_iter, MAX_ITER)?;
    real("settings.gmm.tol", s.gmm.tol, TOL)?;
    real("settings.gmm.reg", s.gmm.reg, REG)?;
    real("settings.lqr.r", s.lqr.r, R)?;
    int("settings.grid.grid_t", s.grid.grid_t, GRID_T)?;
    int("settings.grid.train_s", s.grid.train_s, TRAIN_S)?;
    if let Some(l) = s.rest_length {
        real("settings.rest_length", l, REST_LENGTH)?;
    }
    if let Some(e) = s.explore_end {
        real("settings.explore_end", e, EXPLORE_END)?;
    }
    real("settings.align.band", s.align.band, ALIGN_BAND)?;
    match s.smoother {
        SmootherKind::PSpline(p) => {
            int("settings.smoother.segments_t", p.segments_t, SEGMENTS_T)?;
            int("settings.smoother.segments_s", p.segments_s, SEGMENTS_S)?;
        }
        SmootherKind::Polynomial(p) => int("settings.smoother.degree", p.degree, DEGREE)?,
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn durations_beyond_an_hour_are_refused_naming_the_demo() {
        use continuum_kinematics::Demo;
        let demo = |id, last: f64| Demo {
            id,
            times: vec![0.0, last],
            markers: vec![Vec::new(); 2],
        };
        let rec = |last| Recordings {
            demos: vec![demo(4, 2.0), demo(7, last)],
            n_markers: 0,
        };
        assert!(check_durations(&rec(3600.0)).is_ok());
        assert!(check_durations(&rec(1e-3)).is_ok());
        let e = check_durations(&rec(3600.5)).unwrap_err();
        assert_eq!(e.demo, 7);
        assert_eq!(
            e.to_string(),
            "demo 7 lasts 3600.5 s; learn accepts demonstrations from 0.001 to 3600 s \
             (are the times in seconds?)"
        );
        assert_eq!(check_durations(&rec(5e-4)).unwrap_err().demo, 7);
        assert!(check_durations(&rec(f64::NAN)).is_err());
    }

    use super::*;

    #[test]
    fn the_defaults_are_in_range_and_each_setting_is_held() {
        assert_eq!(check_settings(&LearnSettings::default()), Ok(()));
        let mut s = LearnSettings::default();
        s.gmm.components = 1001;
        let e = check_settings(&s).unwrap_err();
        assert_eq!(
            e.to_string(),
            "settings.gmm.components is 1001, out of range: must be an integer from 1 to 1000 \
             (see docs/limits.md)"
        );
        let mut s = LearnSettings::default();
        s.gmm.tol = 1e11;
        assert_eq!(check_settings(&s).unwrap_err().field, "settings.gmm.tol");
        let mut s = LearnSettings::default();
        s.gmm.reg = 1e-9;
        let e = check_settings(&s).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("settings.gmm.reg is 1e-9, out of range: must be 1e-8 to 1e6"),
            "{e}"
        );
        let mut s = LearnSettings::default();
        s.lqr.r = f64::INFINITY;
        assert_eq!(check_settings(&s).unwrap_err().value, "inf");
    }

    #[test]
    fn ranges_read_as_documented() {
        assert_eq!(TOL.text(), "0 to 1e10");
        assert_eq!(R.text(), "1e-12 to 1e6");
        assert_eq!(REST_LENGTH.text(), "> 0 and <= 1000");
        assert!(GRID_T.contains_real(2.0) && !GRID_T.contains_real(2.5));
    }
}
