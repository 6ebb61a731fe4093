//! Stage 3 with K from the data: every K of a range fitted on the
//! standardised training rows (gmm-em's `select_components`, warm starts
//! from K + 1 down), the lowest BIC wins; the restarts of `n_init` are
//! run for the chosen K only.
//!
//! BIC = -2 N ℓ̄ + p ln N with p = K - 1 + K d + K d (d + 1) / 2 (d = 6), as
//! `gmm fit --components auto` and scikit-learn's `GaussianMixture.bic`.

use serde::{Deserialize, Serialize};

use crate::encode::{self, COLUMNS, EmStart, Encoded, Row};
use crate::error::Stage;
use crate::{GmmSettings, LearnError};

/// K range tried when none is given: 5 to 40 (the same as `gmm fit
/// --components auto`).
pub const DEFAULT_COMPONENT_RANGE: ComponentRange = ComponentRange { min: 5, max: 40 };

/// Numbers of components MIN..=MAX for the choice of K.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ComponentRange {
    /// Fewest components (>= 1).
    pub min: usize,
    /// Most components (>= min).
    pub max: usize,
}

impl Default for ComponentRange {
    fn default() -> Self {
        DEFAULT_COMPONENT_RANGE
    }
}

impl ComponentRange {
    /// Checks 1 <= min <= max.
    pub(crate) fn check(&self) -> Result<(), LearnError> {
        if self.min == 0 || self.min > self.max {
            return Err(LearnError::InvalidSetting {
                setting: "components",
                reason: format!(
                    "auto:{}-{}: MIN must be at least 1 and not exceed MAX",
                    self.min, self.max
                ),
            });
        }
        Ok(())
    }

    /// The range capped by what the data allows: MAX at `cap`
    /// ([`effective_components`](crate::effective_components) of MAX), MIN
    /// at the capped MAX.
    pub(crate) fn capped(&self, cap: usize) -> ComponentRange {
        let max = self.max.min(cap).max(1);
        ComponentRange {
            min: self.min.min(max),
            max,
        }
    }
}

/// The scores behind the choice of K.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComponentSelection {
    /// The criterion (`bic`).
    pub criterion: &'static str,
    /// (K, score) for every K fitted, increasing K.
    pub scores: Vec<(usize, f64)>,
    /// The K with the lowest score.
    pub chosen: usize,
    /// The range fitted (after capping by the data).
    pub range: ComponentRange,
}

/// Standardises the rows and fits every K of `range`, keeping the lowest BIC.
pub(crate) fn encode_selected(
    rows: Vec<Row>,
    range: ComponentRange,
    gmm: &GmmSettings,
) -> Result<(Encoded, ComponentSelection), LearnError> {
    let (std, rows) = encode::prepared(rows, gmm);
    let x = faer::Mat::from_fn(rows.len(), COLUMNS.len(), |i, j| rows[i][j]);
    let sel = gmm_em::Selection {
        range: range.min..=range.max,
        criterion: gmm_em::Criterion::Bic,
        em: encode::em_config(range.max, gmm),
        warm_start: gmm_em::WarmStart::Chain,
    };
    let r = gmm_em::select_components(x.as_ref(), &sel).map_err(|source| LearnError::Gmm {
        stage: Stage::Gmm,
        context: format!(
            "{} rows, components auto:{}-{}",
            rows.len(),
            range.min,
            range.max
        ),
        source,
    })?;
    let selection = ComponentSelection {
        criterion: r.criterion.name(),
        scores: r.scores,
        chosen: r.chosen,
        range,
    };
    let first = (
        EmStart {
            init: "bic",
            seed: None,
            ..EmStart::of(&r.fit)
        },
        r.fit,
    );
    let enc = encode::with_restarts(std, x.as_ref(), r.chosen, gmm, first)?;
    Ok((enc, selection))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows from three well separated blobs along t: BIC must pick 3 of 1-6.
    #[test]
    fn bic_finds_the_number_of_blobs_and_reports_every_score() {
        let mut rows: Vec<Row> = Vec::new();
        let mut state = 7u64;
        let mut noise = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for c in 0..3 {
            for _ in 0..200 {
                let base = 4.0 * c as f64;
                rows.push([
                    base + noise(),
                    base + noise(),
                    noise(),
                    noise(),
                    noise(),
                    noise(),
                ]);
            }
        }
        let range = ComponentRange { min: 1, max: 6 };
        let (enc, sel) = encode_selected(rows, range, &GmmSettings::default()).unwrap();
        assert_eq!(sel.chosen, 3, "{:?}", sel.scores);
        assert_eq!(enc.gmm.n_components(), 3);
        let ks: Vec<usize> = sel.scores.iter().map(|s| s.0).collect();
        assert_eq!(ks, (1..=6).collect::<Vec<_>>());
        let best = sel.scores.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
        assert_eq!(sel.scores[2].1, best);
        // the chosen fit's BIC is the one reported for K = 3
        let bic = gmm_em::bic(enc.avg_log_likelihood, 600, 3, 6);
        assert!((bic - best).abs() <= 1e-9 * best.abs(), "{bic} vs {best}");
    }

    #[test]
    fn ranges_are_checked_and_capped() {
        assert!(ComponentRange { min: 0, max: 3 }.check().is_err());
        assert!(ComponentRange { min: 5, max: 3 }.check().is_err());
        assert!(DEFAULT_COMPONENT_RANGE.check().is_ok());
        assert_eq!(
            DEFAULT_COMPONENT_RANGE.capped(20),
            ComponentRange { min: 5, max: 20 }
        );
        assert_eq!(
            DEFAULT_COMPONENT_RANGE.capped(3),
            ComponentRange { min: 3, max: 3 }
        );
    }
}
