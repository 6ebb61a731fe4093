//! What a learning run should tell its user even though it succeeded:
//! [`LearnWarning`], one typed value per problem, shown by its `Display`.
//!
//! [`learn`](crate::learn) collects them in
//! [`LearnStats::warnings`](crate::LearnStats::warnings), in the order the
//! stages meet them; the command line prints each as one `warning:` line and
//! lists their texts in summary.json's `warnings`. Serialised (serde), a
//! warning is its text.

use std::fmt;

use nalgebra::{SMatrix, SymmetricEigen};
use serde::{Serialize, Serializer};

use gmm_em::GaussianMixture;

use crate::Model;
use crate::encode::{COLUMNS, Standardisation};

/// Plausible rest lengths of an arm, in metres: outside, the recordings are
/// probably not in metres (millimetres give a rest length 1000 times too
/// large).
pub const REST_LENGTH_RANGE: (f64, f64) = (0.01, 5.0);

/// A GMM component is degenerate when its covariance (standardised units)
/// has an eigenvalue below this many times the regulariser: along that
/// direction the data add less variance than the regulariser itself, so the
/// regulariser alone holds the component up.
pub const DEGENERATE_FACTOR: f64 = 2.0;

/// A problem a run met and got past.
#[derive(Debug, Clone, PartialEq)]
pub enum LearnWarning {
    /// One demonstration only: no variability across demonstrations.
    SingleDemonstration,
    /// The requested K was more than the data allow
    /// ([`effective_components`](crate::effective_components)).
    ComponentsCapped {
        /// K requested.
        requested: usize,
        /// K used.
        used: usize,
        /// Training rows of the GMM.
        rows: usize,
        /// Number of grid times.
        grid_t: usize,
    },
    /// `--components auto:MIN-MAX` asked for more components than the data
    /// allow; the range was capped.
    ComponentRangeCapped {
        /// The range requested (MIN, MAX).
        requested: (usize, usize),
        /// The range fitted.
        used: (usize, usize),
        /// Training rows of the GMM.
        rows: usize,
        /// Number of grid times.
        grid_t: usize,
    },
    /// Something the alignment stage met (e.g. a demonstration without
    /// landmarks, left unaligned), in its own words.
    Alignment(String),
    /// EM stopped at its iteration limit before meeting the tolerance.
    EmNotConverged {
        /// Iterations run (the limit).
        iterations: usize,
        /// Change of the average log-likelihood in the last iteration
        /// (`None` after a single iteration).
        last_change: Option<f64>,
        /// The tolerance it had to fall below.
        tol: f64,
    },
    /// The rest length lies outside [`REST_LENGTH_RANGE`].
    RestLengthOutOfRange {
        /// The rest length used (m).
        rest_length: f64,
        /// Whether it was estimated from the recordings (else given).
        estimated: bool,
    },
    /// GMM components with a near-zero variance along some direction
    /// (never empty).
    DegenerateComponents(Vec<DegenerateComponent>),
    /// Marker 0, taken as the clamped base, moves more than the highest
    /// marker: the markers are probably numbered from the tip.
    BaseMovesMoreThanTip {
        /// RMS distance of marker 0 from its mean position over all samples (m).
        base_rms: f64,
        /// The same for the highest marker (m).
        tip_rms: f64,
        /// The highest marker's id (M - 1).
        tip_marker: usize,
    },
}

/// A GMM component whose covariance is almost singular ([`DEGENERATE_FACTOR`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DegenerateComponent {
    /// Index of the component in the model's mixture.
    pub component: usize,
    /// Its mean t and s (physical: normalised time, arm index).
    pub t: f64,
    /// See `t`.
    pub s: f64,
    /// The smallest eigenvalue of its covariance (standardised units).
    pub variance: f64,
    /// The column ([`COLUMNS`]) that weighs most in that eigenvector.
    pub axis: &'static str,
    /// The EM regulariser (standardised units).
    pub reg: f64,
}

/// The degenerate components of a model's mixture, in component order: those
/// whose covariance has an eigenvalue below [`DEGENERATE_FACTOR`] times the
/// regulariser the model was fitted with.
pub fn degenerate_components(model: &Model) -> Vec<DegenerateComponent> {
    degenerate_in(
        model.gmm(),
        model.standardisation(),
        model.settings().gmm.reg,
    )
}

/// [`degenerate_components`] of a mixture over the standardised [`COLUMNS`].
pub(crate) fn degenerate_in(
    gmm: &GaussianMixture,
    std: &Standardisation,
    reg: f64,
) -> Vec<DegenerateComponent> {
    let (centre, scale) = (std.centre(), std.scale());
    let d = COLUMNS.len();
    if gmm.dim() != d {
        return Vec::new();
    }
    (0..gmm.n_components())
        .filter_map(|k| {
            let c = gmm.covariance(k);
            let m = SMatrix::<f64, 6, 6>::from_fn(|i, j| c[(i, j)]);
            if !m.iter().all(|v| v.is_finite()) {
                return None;
            }
            let eig = SymmetricEigen::new(m);
            let (low, variance) = eig
                .eigenvalues
                .iter()
                .copied()
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(&b.1))?;
            if variance >= DEGENERATE_FACTOR * reg {
                return None;
            }
            let v = eig.eigenvectors.column(low);
            let axis = (0..d).max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))?;
            let mu = gmm.mean(k);
            Some(DegenerateComponent {
                component: k,
                t: mu[0] * scale[0] + centre[0],
                s: mu[1] * scale[1] + centre[1],
                variance,
                axis: COLUMNS[axis],
                reg,
            })
        })
        .collect()
}

impl fmt::Display for LearnWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::SingleDemonstration => f.write_str(
                "a single demonstration: its variability across demonstrations cannot be \
                 learned, the stiffness reflects only the smoothing residual and the mixture's \
                 spread",
            ),
            Self::ComponentsCapped {
                requested,
                used,
                rows,
                grid_t,
            } => write!(
                f,
                "GMM components: {requested} requested, {used} used: the data allow at most \
                 one component per 60 training rows ({rows} rows: {}) and one per two grid \
                 times ({grid_t} times: {})",
                rows / 60,
                grid_t / 2
            ),
            Self::ComponentRangeCapped {
                requested,
                used,
                rows,
                grid_t,
            } => write!(
                f,
                "--components auto:{}-{}: {rows} training rows and {grid_t} grid times allow at \
                 most {} components; fitting {}-{}",
                requested.0, requested.1, used.1, used.0, used.1
            ),
            Self::Alignment(message) => f.write_str(message),
            Self::EmNotConverged {
                iterations,
                last_change,
                tol,
            } => {
                write!(
                    f,
                    "EM stopped at the iteration limit (--max-iter {iterations}) without \
                     converging: "
                )?;
                match last_change {
                    Some(c) => write!(
                        f,
                        "the average log-likelihood changed by {c:.3e} in the last iteration, \
                         the tolerance is {tol:e} (--tol)"
                    ),
                    None => write!(
                        f,
                        "no change measured after one iteration, the tolerance is {tol:e} (--tol)"
                    ),
                }
            }
            Self::RestLengthOutOfRange {
                rest_length,
                estimated,
            } => write!(
                f,
                "rest length {rest_length:.4} m ({}) is outside {}-{} m: are the recordings \
                 in millimetres? DEMOS.csv coordinates are metres",
                if *estimated {
                    "estimated from the recordings"
                } else {
                    "given"
                },
                REST_LENGTH_RANGE.0,
                REST_LENGTH_RANGE.1
            ),
            Self::BaseMovesMoreThanTip {
                base_rms,
                tip_rms,
                tip_marker,
            } => write!(
                f,
                "marker 0 moves more than the highest marker {tip_marker}: {:.1} mm against \
                 {:.1} mm RMS about their mean positions; marker 0 is taken as the clamped \
                 base (DEMOS.csv numbers the markers from 0 at the base to M-1 at the tip): are \
                 the markers numbered from the tip?",
                base_rms * 1e3,
                tip_rms * 1e3
            ),
            Self::DegenerateComponents(list) => {
                const SHOWN: usize = 4;
                let reg = list.first().map_or(0.0, |d| d.reg);
                write!(
                    f,
                    "{} GMM component{} degenerate (a variance below {DEGENERATE_FACTOR} times \
                     the regulariser {reg:e}, standardised units): ",
                    list.len(),
                    if list.len() == 1 { " is" } else { "s are" },
                )?;
                for (n, d) in list.iter().take(SHOWN).enumerate() {
                    write!(
                        f,
                        "{}component {} (mean t = {:.3}, s = {:.3}) along {}: {:.3e}",
                        if n > 0 { "; " } else { "" },
                        d.component,
                        d.t,
                        d.s,
                        d.axis,
                        d.variance
                    )?;
                }
                if list.len() > SHOWN {
                    write!(f, "; and {} more", list.len() - SHOWN)?;
                }
                f.write_str(
                    "; such a component covers rows that do not vary along that direction \
                     (a constant column, or too few distinct rows: fewer --components, a \
                     larger --reg or more --train-s links may help)",
                )
            }
        }
    }
}

impl LearnWarning {
    /// The base-motion warning of the recordings, if marker 0 moves more
    /// (RMS distance from its mean position over all samples of all demos)
    /// than the highest marker.
    pub(crate) fn base_motion(rec: &crate::Recordings) -> Option<Self> {
        let m = rec.n_markers;
        if m < 2 {
            return None;
        }
        let spread = |k: usize| {
            let pts: Vec<_> = rec.samples().filter_map(|(_, _, ms)| ms.get(k)).collect();
            let n = pts.len().max(1) as f64;
            let mean = pts
                .iter()
                .fold(nalgebra::Vector3::zeros(), |a, p| a + p.coords)
                / n;
            (pts.iter()
                .map(|p| (p.coords - mean).norm_squared())
                .sum::<f64>()
                / n)
                .sqrt()
        };
        let (base_rms, tip_rms) = (spread(0), spread(m - 1));
        (base_rms > tip_rms).then_some(Self::BaseMovesMoreThanTip {
            base_rms,
            tip_rms,
            tip_marker: m - 1,
        })
    }
}

impl Serialize for LearnWarning {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

/// The rest-length warning, if `rest_length` lies outside [`REST_LENGTH_RANGE`].
pub(crate) fn rest_length_warning(rest_length: f64, estimated: bool) -> Option<LearnWarning> {
    let (lo, hi) = REST_LENGTH_RANGE;
    (!(lo..=hi).contains(&rest_length)).then_some(LearnWarning::RestLengthOutOfRange {
        rest_length,
        estimated,
    })
}

/// The warning for a capped K, if `used < requested`.
pub(crate) fn components_warning(
    requested: usize,
    used: usize,
    rows: usize,
    grid_t: usize,
) -> Option<LearnWarning> {
    (used < requested).then_some(LearnWarning::ComponentsCapped {
        requested,
        used,
        rows,
        grid_t,
    })
}

/// The warning for EM that did not converge, from its log-likelihood history.
pub(crate) fn em_warning(
    converged: bool,
    iterations: usize,
    history: &[f64],
    tol: f64,
) -> Option<LearnWarning> {
    if converged {
        return None;
    }
    let last_change = match history {
        [.., a, b] => Some((b - a).abs()),
        _ => None,
    };
    Some(LearnWarning::EmNotConverged {
        iterations,
        last_change,
        tol,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rest_length_outside_the_range_warns_with_the_millimetre_hint() {
        assert_eq!(rest_length_warning(0.4, true), None);
        assert_eq!(rest_length_warning(0.01, true), None);
        assert_eq!(rest_length_warning(5.0, false), None);
        let w = rest_length_warning(398.58, true).expect("warns");
        let text = w.to_string();
        assert!(
            text.contains("398.58") && text.contains("millimetres"),
            "{text}"
        );
        assert!(text.contains("estimated"), "{text}");
        assert!(rest_length_warning(0.005, false).is_some());
    }

    #[test]
    fn capped_components_say_requested_used_and_why() {
        assert_eq!(components_warning(25, 25, 20_000, 100), None);
        let text = components_warning(200, 50, 20_000, 100)
            .expect("warns")
            .to_string();
        assert!(
            text.contains("200 requested, 50 used")
                && text.contains("20000 rows: 333")
                && text.contains("100 times: 50"),
            "{text}"
        );
    }

    #[test]
    fn em_warning_reports_the_last_change_against_the_tolerance() {
        assert_eq!(em_warning(true, 3, &[1.0, 2.0, 2.0001], 1e-3), None);
        let w = em_warning(false, 3, &[1.0, 2.0, 2.5], 1e-3).expect("warns");
        assert_eq!(
            w,
            LearnWarning::EmNotConverged {
                iterations: 3,
                last_change: Some(0.5),
                tol: 1e-3
            }
        );
        let text = w.to_string();
        assert!(
            text.contains("--max-iter 3") && text.contains("5.000e-1"),
            "{text}"
        );
        let one = em_warning(false, 1, &[1.0], 1e-3)
            .expect("warns")
            .to_string();
        assert!(one.contains("one iteration"), "{one}");
    }

    #[test]
    fn a_flat_component_is_degenerate_and_names_its_axis() {
        let rows: Vec<[f64; 6]> = (0..20)
            .map(|i| {
                let x = i as f64;
                [x / 19.0, 0.5 + 0.01 * x, x, -x, 2.0 * x, 0.1 * x]
            })
            .collect();
        let std = Standardisation::from_rows(&rows);
        let reg = 1e-4;
        let round = faer::Mat::<f64>::identity(6, 6);
        // variance 1.5e-4 along theta_y only: below 2 reg = 2e-4
        let flat = faer::Mat::from_fn(6, 6, |i, j| match (i, j) {
            (3, 3) => 1.5e-4,
            (i, j) if i == j => 1.0,
            _ => 0.0,
        });
        let gmm = GaussianMixture::new(
            vec![0.5, 0.5],
            vec![vec![0.0; 6], vec![1.0, -1.0, 0.0, 0.0, 0.0, 0.0]],
            vec![round, flat],
        )
        .expect("valid mixture");
        let found = degenerate_in(&gmm, &std, reg);
        assert_eq!(found.len(), 1, "{found:?}");
        let d = found[0];
        assert_eq!((d.component, d.axis), (1, "theta_y"));
        assert!((d.variance - 1.5e-4).abs() < 1e-12);
        // the mean in physical t, s
        assert!((d.t - (std.centre()[0] + std.scale()[0])).abs() < 1e-12);
        assert!((d.s - (std.centre()[1] - std.scale()[1])).abs() < 1e-12);
        let text = LearnWarning::DegenerateComponents(found).to_string();
        assert!(
            text.starts_with("1 GMM component is degenerate")
                && text.contains("component 1 (mean t = ")
                && text.contains("along theta_y: 1.500e-4"),
            "{text}"
        );
        // a larger regulariser makes the round one degenerate too
        let both = degenerate_in(&gmm, &std, 0.6);
        assert_eq!(both.len(), 2);
        let text = LearnWarning::DegenerateComponents(vec![d; 6]).to_string();
        assert!(
            text.starts_with("6 GMM components are") && text.contains("and 2 more"),
            "{text}"
        );
    }

    #[test]
    fn a_warning_serialises_as_its_text() {
        let w = LearnWarning::SingleDemonstration;
        let json = serde_json::to_string(&vec![w.clone()]).expect("serialises");
        assert_eq!(json, serde_json::to_string(&vec![w.to_string()]).unwrap());
    }
}
