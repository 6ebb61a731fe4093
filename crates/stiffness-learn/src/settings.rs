//! Settings of the pipeline: [`LearnSettings`], built from one sub-settings
//! struct per stage, checked once into a [`ValidLearnSettings`] (the only
//! type [`learn`](crate::learn) takes).
//!
//! The defaults are the ones that decide the result (docs/stiffness-learn.md
//! explains each one and docs/results.md has the sweeps behind them).

use std::fmt;
use std::ops::Deref;
use std::str::FromStr;

use riccati::double_integrator::{Horizon, Terminal};
use serde::{Deserialize, Serialize};

use crate::LearnError;
use crate::align::AlignSettings;
use crate::components::ComponentRange;

/// Normalised time where the exploration ends, for the contrast figures,
/// when [`LearnSettings::explore_end`] is `None`.
pub const DEFAULT_EXPLORE_END: f64 = 0.45;

/// Largest total degree of the polynomial smoother.
pub const MAX_DEGREE: usize = 15;

/// P-spline smoother: tensor-product cubic B-splines with a second-order
/// difference penalty chosen by GCV per joint variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PSplineSettings {
    /// Segments along t (default 36).
    pub segments_t: usize,
    /// Segments along s (default 9).
    pub segments_s: usize,
}

impl Default for PSplineSettings {
    fn default() -> Self {
        Self {
            segments_t: 36,
            segments_s: 9,
        }
    }
}

/// The paper's least-squares polynomial surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PolynomialSettings {
    /// Total degree (default 7, the paper's; at most [`MAX_DEGREE`]).
    pub degree: usize,
}

impl Default for PolynomialSettings {
    fn default() -> Self {
        Self { degree: 7 }
    }
}

/// Which smoother turns each demo's joint variables into surfaces over (t, s).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum SmootherKind {
    /// P-splines (the default: rebuilt markers land near the recording noise).
    PSpline(PSplineSettings),
    /// The paper's polynomial (smears the exploration into the final phase).
    Polynomial(PolynomialSettings),
}

impl Default for SmootherKind {
    fn default() -> Self {
        Self::PSpline(PSplineSettings::default())
    }
}

impl SmootherKind {
    /// Fewest samples per demo the smoother needs (degree + 2 for the
    /// polynomial, 6 for P-splines).
    pub fn min_samples(self) -> usize {
        match self {
            Self::Polynomial(p) => p.degree + 2,
            Self::PSpline(_) => 6,
        }
    }
}

/// How EM starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GmmInit {
    /// Rows sorted by t in K equal-count bins (deterministic; the default: it
    /// beat k-means clearly, whose contrast depended on the seed).
    #[default]
    Time,
    /// k-means++ seeding from `seed`, then Lloyd's k-means.
    KMeans,
}

/// Stage 3: the Gaussian mixture (EM) on the standardised training rows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GmmSettings {
    /// Components K requested (default 25); the model uses
    /// [`effective_components`](crate::effective_components) of it.
    pub components: usize,
    /// Most EM iterations (default 100).
    pub max_iter: usize,
    /// EM tolerance on the average log-likelihood (default 1e-3).
    pub tol: f64,
    /// Covariance regulariser in standardised units (default 1e-4).
    pub reg: f64,
    /// Seed of the k-means++ starts (default 0).
    pub seed: u64,
    /// How EM starts (default [`GmmInit::Time`]).
    pub init: GmmInit,
    /// EM starts (default [`DEFAULT_N_INIT`]): the first from `init`, the
    /// others k-means++ from `seed + i` ([`restart_seed`](crate::restart_seed));
    /// the highest final average log-likelihood is kept, as scikit-learn's
    /// `n_init`. Absent in older model files, read as 1.
    #[serde(default = "one")]
    pub n_init: usize,
    /// Reflection band at the borders of the (t, s) square (default
    /// [`DEFAULT_BOUNDARY_BAND`]; 0 = none): the training rows within it of
    /// t = 0, t = 1, s = 0 or s = 1 are mirrored across that border before
    /// EM, so the mixture is estimated as well at the borders as inside
    /// (docs/results.md, "Borders"). Absent in older model files, read as 0.
    #[serde(default)]
    pub boundary_band: f64,
    /// Choose K by BIC over this range instead of using `components`
    /// (default `None`; [`ComponentRange::default`] is 5-40).
    #[serde(default)]
    pub auto: Option<ComponentRange>,
}

/// Default EM starts of `learn` (docs/results.md, "EM restarts").
pub const DEFAULT_N_INIT: usize = 1;

/// Default reflection band of [`GmmSettings::boundary_band`].
pub const DEFAULT_BOUNDARY_BAND: f64 = 0.0;

/// Most EM starts.
pub const MAX_N_INIT: usize = 100;

fn one() -> usize {
    1
}

impl Default for GmmSettings {
    fn default() -> Self {
        Self {
            components: 25,
            max_iter: 100,
            tol: 1e-3,
            reg: 1e-4,
            seed: 0,
            init: GmmInit::Time,
            n_init: DEFAULT_N_INIT,
            boundary_band: DEFAULT_BOUNDARY_BAND,
            auto: None,
        }
    }
}

/// Stage 5: the minimal-intervention controllers (eq. 5-7), along t and along s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LqrSettings {
    /// Which LQR (default the finite horizon by the discrete recursion).
    #[serde(with = "by_name")]
    pub horizon: Horizon,
    /// Control weight r of R = r I in standardised joint variables, time in
    /// seconds (default 1e-2; with a finite horizon r does not cancel, see the
    /// crate docs).
    pub r: f64,
    /// Terminal cost of a finite horizon, along t and along s (default
    /// [`Terminal::Stationary`]); ignored by [`Horizon::Infinite`].
    #[serde(with = "by_name")]
    pub terminal: Terminal,
}

impl Default for LqrSettings {
    fn default() -> Self {
        Self {
            horizon: Horizon::FiniteDiscrete,
            r: 1e-2,
            terminal: Terminal::Stationary,
        }
    }
}

/// The regular (t, s) grid everything is sampled on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct GridSettings {
    /// Number of t values (default 100).
    pub grid_t: usize,
    /// Number of links (evenly picked) whose grid rows train the GMM (default
    /// 10); GMR and the gains use every link.
    pub train_s: usize,
}

impl Default for GridSettings {
    fn default() -> Self {
        Self {
            grid_t: 100,
            train_s: 10,
        }
    }
}

/// Scalar shown for a 4 x 4 stiffness matrix.
///
/// Names (for [`FromStr`] and [`Display`](fmt::Display)): `spectral`,
/// `trace`, `det`, `max-eig`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum NormKind {
    /// Largest singular value (the default, as docs/cli.md specifies).
    #[default]
    Spectral,
    /// Trace.
    Trace,
    /// Fourth root of the determinant (geometric mean of the eigenvalues).
    DetRoot,
    /// Largest eigenvalue of the symmetric part.
    MaxEig,
}

impl NormKind {
    /// Every scalar, in the order of the names.
    pub const ALL: [NormKind; 4] = [
        NormKind::Spectral,
        NormKind::Trace,
        NormKind::DetRoot,
        NormKind::MaxEig,
    ];

    /// Name used in files and on the command line.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Spectral => "spectral",
            Self::Trace => "trace",
            Self::DetRoot => "det",
            Self::MaxEig => "max-eig",
        }
    }
}

impl fmt::Display for NormKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for NormKind {
    type Err = LearnError;

    fn from_str(text: &str) -> Result<Self, LearnError> {
        NormKind::ALL
            .into_iter()
            .find(|n| n.name() == text)
            .ok_or_else(|| LearnError::InvalidSetting {
                setting: "norm",
                reason: format!("unknown norm '{text}' (expected spectral, trace, det or max-eig)"),
            })
    }
}

/// Where the chain's base frame comes from (docs/continuum-kinematics.md,
/// "Base frame").
///
/// Text form (for [`FromStr`] and [`Display`](fmt::Display)): `auto`, or
/// nine comma-separated numbers `OX,OY,OZ,XX,XY,XZ,YX,YY,YZ`: the origin
/// (metres, in the recordings' frame), the arm's direction at the base (x
/// axis) and a direction whose part normal to it is the y axis.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum BaseFrame {
    /// Wholly from the recordings
    /// ([`continuum_kinematics::estimate_base`]): the origin at marker 0's
    /// mean, x along the mean start tangent, the roll from the principal
    /// direction of the markers' motion across the arm. A rigid motion of
    /// the recordings moves the frame with them.
    #[default]
    Auto,
    /// Given by the user ([`continuum_kinematics::base_from_axes`]).
    Given {
        /// Origin, metres.
        origin: [f64; 3],
        /// The arm's direction at the base (need not be unit).
        x_axis: [f64; 3],
        /// A direction not parallel to `x_axis`; its normal part is y.
        y_axis: [f64; 3],
    },
}

impl BaseFrame {
    /// The frame of a [`BaseFrame::Given`] (`None` for [`BaseFrame::Auto`]).
    ///
    /// # Errors
    /// [`LearnError::InvalidSetting`] (`base-frame`) for non-finite numbers,
    /// a zero x axis or a y direction parallel to it.
    pub fn given(&self) -> Result<Option<nalgebra::Isometry3<f64>>, LearnError> {
        match self {
            Self::Auto => Ok(None),
            Self::Given {
                origin,
                x_axis,
                y_axis,
            } => continuum_kinematics::base_from_axes(
                &nalgebra::Point3::from(*origin),
                &nalgebra::Vector3::from(*x_axis),
                &nalgebra::Vector3::from(*y_axis),
            )
            .map(Some)
            .map_err(|e| LearnError::InvalidSetting {
                setting: "base-frame",
                reason: e.to_string(),
            }),
        }
    }
}

impl fmt::Display for BaseFrame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Auto => f.write_str("auto"),
            Self::Given {
                origin,
                x_axis,
                y_axis,
            } => {
                let v: Vec<String> = origin
                    .iter()
                    .chain(x_axis)
                    .chain(y_axis)
                    .map(f64::to_string)
                    .collect();
                f.write_str(&v.join(","))
            }
        }
    }
}

impl FromStr for BaseFrame {
    type Err = LearnError;

    fn from_str(text: &str) -> Result<Self, LearnError> {
        let bad = |reason: String| LearnError::InvalidSetting {
            setting: "base-frame",
            reason,
        };
        if text.trim() == "auto" {
            return Ok(Self::Auto);
        }
        let v: Vec<f64> = text
            .split(',')
            .map(|x| {
                x.trim().parse::<f64>().map_err(|_| {
                    bad(format!(
                        "'{}' is not a number (expected auto or OX,OY,OZ,XX,XY,XZ,YX,YY,YZ)",
                        x.trim()
                    ))
                })
            })
            .collect::<Result<_, _>>()?;
        if v.len() != 9 {
            return Err(bad(format!(
                "expected auto or 9 numbers OX,OY,OZ,XX,XY,XZ,YX,YY,YZ, got {} in '{text}'",
                v.len()
            )));
        }
        let frame = Self::Given {
            origin: [v[0], v[1], v[2]],
            x_axis: [v[3], v[4], v[5]],
            y_axis: [v[6], v[7], v[8]],
        };
        frame.given()?;
        Ok(frame)
    }
}

/// Everything the pipeline needs besides the recordings, unchecked: build it
/// (from [`Default`] and struct update syntax), then [`LearnSettings::check`]
/// it once into the [`ValidLearnSettings`] that [`learn`](crate::learn) takes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnSettings {
    /// Number of links N of the chain (default 20).
    pub links: usize,
    /// Stage 2: the smoother of the joint-variable surfaces.
    pub smoother: SmootherKind,
    /// Stage 3: the mixture.
    pub gmm: GmmSettings,
    /// Stage 5: the controllers.
    pub lqr: LqrSettings,
    /// The grid.
    pub grid: GridSettings,
    /// Rest length of the arm in metres, estimated from the data when `None`.
    pub rest_length: Option<f64>,
    /// Scalar of the stiffness maps (default the spectral norm).
    pub norm: NormKind,
    /// Normalised time where the exploration ends, for the contrast figures
    /// (`None`: [`DEFAULT_EXPLORE_END`]).
    pub explore_end: Option<f64>,
    /// Stage 0: the temporal alignment (default none; absent in older model
    /// files, read as none).
    #[serde(default)]
    pub align: AlignSettings,
    /// The chain's base frame (default from the recordings; absent in older
    /// model files, read as auto).
    #[serde(default)]
    pub base_frame: BaseFrame,
}

impl Default for LearnSettings {
    fn default() -> Self {
        Self {
            links: 20,
            smoother: SmootherKind::default(),
            gmm: GmmSettings::default(),
            lqr: LqrSettings::default(),
            grid: GridSettings::default(),
            rest_length: None,
            norm: NormKind::default(),
            explore_end: None,
            align: AlignSettings::default(),
            base_frame: BaseFrame::default(),
        }
    }
}

impl LearnSettings {
    /// The defaults with `links` links.
    pub fn with_links(links: usize) -> Self {
        Self {
            links,
            ..Self::default()
        }
    }

    /// Checks every setting's range once; the error names the setting and value.
    ///
    /// # Errors
    /// [`LearnError::InvalidSetting`] for the first setting out of range.
    pub fn check(self) -> Result<ValidLearnSettings, LearnError> {
        let bad = |setting: &'static str, reason: String| {
            Err(LearnError::InvalidSetting { setting, reason })
        };
        if self.links == 0 {
            return bad("links", "must be at least 1".into());
        }
        let g = &self.gmm;
        if g.components == 0 {
            return bad("components", "must be at least 1".into());
        }
        if g.max_iter == 0 {
            return bad("max-iter", "must be at least 1".into());
        }
        if g.n_init == 0 || g.n_init > MAX_N_INIT {
            return bad(
                "n-init",
                format!("must lie in 1..={MAX_N_INIT} (got {})", g.n_init),
            );
        }
        if !(g.boundary_band.is_finite() && (0.0..=0.5).contains(&g.boundary_band)) {
            return bad(
                "boundary-band",
                format!("must lie in [0, 0.5] (got {})", g.boundary_band),
            );
        }
        if !(g.tol.is_finite() && g.tol >= 0.0) {
            return bad("tol", format!("must be a number >= 0 (got {})", g.tol));
        }
        if !(g.reg.is_finite() && g.reg > 0.0) {
            return bad("reg", format!("must be a positive number (got {})", g.reg));
        }
        if self.grid.grid_t < 2 {
            return bad(
                "grid-t",
                format!("must be at least 2 (got {})", self.grid.grid_t),
            );
        }
        if self.grid.train_s == 0 {
            return bad("train-s", "must be at least 1".into());
        }
        if !(self.lqr.r.is_finite() && self.lqr.r > 0.0) {
            return bad(
                "r",
                format!("must be a positive number (got {})", self.lqr.r),
            );
        }
        if let Some(l) = self.rest_length
            && !(l.is_finite() && l > 0.0)
        {
            return bad("rest-length", format!("must be positive (got {l})"));
        }
        if let Some(e) = self.explore_end {
            check_explore_end(e)?;
        }
        if let Some(r) = &g.auto {
            r.check()?;
        }
        self.align.check()?;
        self.base_frame.given()?;
        match self.smoother {
            SmootherKind::PSpline(p) => {
                if p.segments_t == 0 || p.segments_s == 0 {
                    return bad("segments", "P-spline segments must be at least 1".into());
                }
            }
            SmootherKind::Polynomial(p) => {
                if p.degree > MAX_DEGREE {
                    return bad(
                        "degree",
                        format!("must be at most {MAX_DEGREE} (got {})", p.degree),
                    );
                }
            }
        }
        Ok(ValidLearnSettings(self))
    }
}

fn check_explore_end(e: f64) -> Result<(), LearnError> {
    if e.is_finite() && e > 0.0 && e < 0.8 {
        Ok(())
    } else {
        Err(LearnError::InvalidSetting {
            setting: "explore-end",
            reason: format!("must lie in (0, 0.8) (got {e})"),
        })
    }
}

/// [`LearnSettings`] whose every value is in range: only
/// [`LearnSettings::check`] (and reading a model) makes one, so the pipeline
/// never checks settings again. Read it through `Deref` (`valid.links`,
/// `valid.gmm.components`, ...).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LearnSettings", into = "LearnSettings")]
pub struct ValidLearnSettings(LearnSettings);

impl ValidLearnSettings {
    /// The exploration end used for the contrasts ([`DEFAULT_EXPLORE_END`]
    /// unless set).
    pub fn explore_end(&self) -> f64 {
        self.0.explore_end.unwrap_or(DEFAULT_EXPLORE_END)
    }

    /// The same settings with the exploration end set, e.g. to a value known
    /// only once the demonstrations exist (the synthetic generator knows its own).
    ///
    /// # Errors
    /// [`LearnError::InvalidSetting`] unless `t` lies in (0, 0.8).
    pub fn with_explore_end(mut self, t: f64) -> Result<Self, LearnError> {
        check_explore_end(t)?;
        self.0.explore_end = Some(t);
        Ok(self)
    }

    /// The same settings with the component count the data allowed
    /// (`1 <= k`, so still valid).
    pub(crate) fn with_components(mut self, k: usize) -> Self {
        self.0.gmm.components = k.max(1);
        self
    }

    /// The settings themselves.
    pub fn into_inner(self) -> LearnSettings {
        self.0
    }
}

impl Deref for ValidLearnSettings {
    type Target = LearnSettings;

    fn deref(&self) -> &LearnSettings {
        &self.0
    }
}

impl TryFrom<LearnSettings> for ValidLearnSettings {
    type Error = LearnError;

    fn try_from(s: LearnSettings) -> Result<Self, LearnError> {
        s.check()
    }
}

impl From<ValidLearnSettings> for LearnSettings {
    fn from(v: ValidLearnSettings) -> Self {
        v.0
    }
}

/// Serde through the names of `Display` and `FromStr` (riccati's enums have
/// no serde of their own).
mod by_name {
    use std::fmt::Display;
    use std::str::FromStr;

    use serde::{Deserialize, Deserializer, Serializer};

    pub(super) fn serialize<T: Display, S: Serializer>(v: &T, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(v)
    }

    pub(super) fn deserialize<'de, T, D>(d: D) -> Result<T, D::Error>
    where
        T: FromStr,
        T::Err: Display,
        D: Deserializer<'de>,
    {
        let text = String::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_each_range_is_checked() {
        let ok = LearnSettings::default().check().unwrap();
        assert_eq!(ok.links, 20);
        assert_eq!(ok.explore_end(), DEFAULT_EXPLORE_END);
        let d = LearnSettings::default;
        let cases: Vec<(LearnSettings, &str)> = vec![
            (LearnSettings { links: 0, ..d() }, "links"),
            (
                LearnSettings {
                    gmm: GmmSettings {
                        components: 0,
                        ..GmmSettings::default()
                    },
                    ..d()
                },
                "components",
            ),
            (
                LearnSettings {
                    gmm: GmmSettings {
                        reg: 0.0,
                        ..GmmSettings::default()
                    },
                    ..d()
                },
                "reg",
            ),
            (
                LearnSettings {
                    gmm: GmmSettings {
                        tol: f64::NAN,
                        ..GmmSettings::default()
                    },
                    ..d()
                },
                "tol",
            ),
            (
                LearnSettings {
                    lqr: LqrSettings {
                        r: -1.0,
                        ..LqrSettings::default()
                    },
                    ..d()
                },
                "r",
            ),
            (
                LearnSettings {
                    grid: GridSettings {
                        grid_t: 1,
                        train_s: 10,
                    },
                    ..d()
                },
                "grid-t",
            ),
            (
                LearnSettings {
                    explore_end: Some(0.9),
                    ..d()
                },
                "explore-end",
            ),
            (
                LearnSettings {
                    rest_length: Some(0.0),
                    ..d()
                },
                "rest-length",
            ),
            (
                LearnSettings {
                    smoother: SmootherKind::Polynomial(PolynomialSettings { degree: 16 }),
                    ..d()
                },
                "degree",
            ),
            (
                LearnSettings {
                    smoother: SmootherKind::PSpline(PSplineSettings {
                        segments_t: 0,
                        segments_s: 9,
                    }),
                    ..d()
                },
                "segments",
            ),
            (
                LearnSettings {
                    align: AlignSettings {
                        band: 0.0,
                        ..AlignSettings::default()
                    },
                    ..d()
                },
                "align-band",
            ),
            (
                LearnSettings {
                    gmm: GmmSettings {
                        auto: Some(ComponentRange { min: 9, max: 3 }),
                        ..GmmSettings::default()
                    },
                    ..d()
                },
                "components",
            ),
        ];
        for (s, name) in cases {
            match s.check() {
                Err(LearnError::InvalidSetting { setting, .. }) => assert_eq!(setting, name),
                other => panic!("{name}: {other:?}"),
            }
        }
    }

    #[test]
    fn explore_end_set_late_is_checked() {
        let v = LearnSettings::default().check().unwrap();
        assert_eq!(v.clone().with_explore_end(0.3).unwrap().explore_end(), 0.3);
        assert!(v.with_explore_end(0.0).is_err());
    }

    #[test]
    fn serialised_settings_are_checked_on_read() {
        let v = LearnSettings::default().check().unwrap();
        let text = serde_json::to_string(&v).unwrap();
        assert!(text.contains(r#""horizon":"finite""#), "{text}");
        assert!(text.contains(r#""kind":"pspline""#), "{text}");
        let back: ValidLearnSettings = serde_json::from_str(&text).unwrap();
        assert_eq!(back, v);
        assert!(
            text.contains(r#""align":{"method":"none","band":0.2}"#),
            "{text}"
        );
        // a model file written before the alignment existed reads as none
        let old = text.replace(r#","align":{"method":"none","band":0.2}"#, "");
        assert_ne!(old, text);
        assert_eq!(serde_json::from_str::<ValidLearnSettings>(&old).unwrap(), v);
        let bad = text.replace(r#""links":20"#, r#""links":0"#);
        assert!(serde_json::from_str::<ValidLearnSettings>(&bad).is_err());
        let bad = text.replace(r#""horizon":"finite""#, r#""horizon":"forever""#);
        let e = serde_json::from_str::<ValidLearnSettings>(&bad).unwrap_err();
        assert!(e.to_string().contains("unknown horizon 'forever'"), "{e}");
    }

    #[test]
    fn norm_names_round_trip() {
        for n in NormKind::ALL {
            assert_eq!(n.to_string().parse::<NormKind>().unwrap(), n);
        }
        assert!("frobenius".parse::<NormKind>().is_err());
    }
}
