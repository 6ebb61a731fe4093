//! The number of components from the data: fit every K in a range and keep
//! the one with the lowest information criterion (BIC or AIC).

use std::ops::RangeInclusive;

use faer::MatRef;
use rayon::prelude::*;

use crate::{EmConfig, FitResult, GaussianMixture, GmmError, Init, fit, n_parameters};

/// Which information criterion ranks the fits (lower is better).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Criterion {
    /// Bayesian information criterion, -2 N ℓ̄ + p ln N ([`crate::bic`]).
    #[default]
    Bic,
    /// Akaike information criterion, -2 N ℓ̄ + 2 p ([`aic`]).
    Aic,
}

impl Criterion {
    /// Lower-case name: `bic` or `aic`.
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Bic => "bic",
            Criterion::Aic => "aic",
        }
    }

    /// The criterion of a fit with average log-likelihood `avg_log_likelihood`
    /// over `n` rows, `k` components in `d` dimensions.
    pub fn score(self, avg_log_likelihood: f64, n: usize, k: usize, d: usize) -> f64 {
        match self {
            Criterion::Bic => crate::bic(avg_log_likelihood, n, k, d),
            Criterion::Aic => aic(avg_log_likelihood, n, k, d),
        }
    }
}

/// Akaike information criterion from an average log-likelihood over `n`
/// rows: -2 N ℓ̄ + 2 p with p from [`n_parameters`].
pub fn aic(avg_log_likelihood: f64, n: usize, k: usize, d: usize) -> f64 {
    -2.0 * n as f64 * avg_log_likelihood + 2.0 * n_parameters(k, d) as f64
}

/// How the fits of the K range start (see [`select_components`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WarmStart {
    /// Every K from `em.init`, all K in parallel.
    Cold,
    /// One chain from MAX down: MAX from `em.init`, every smaller K from the
    /// fit of K + 1 with its lightest component removed. Sequential over K
    /// (each EM runs in parallel over the rows).
    #[default]
    Chain,
    /// The range cut from MAX down into chains of this many K (>= 1), each
    /// as [`WarmStart::Chain`], the chains in parallel.
    Chains(usize),
}

/// Settings of [`select_components`].
#[derive(Debug, Clone)]
pub struct Selection {
    /// Numbers of components to try, MIN..=MAX (1 <= MIN <= MAX <= rows).
    pub range: RangeInclusive<usize>,
    /// The criterion that picks K.
    pub criterion: Criterion,
    /// EM settings of every fit (`components` is ignored; `init` must be
    /// [`Init::KMeans`] or [`Init::Time`]: a given model fixes K).
    pub em: EmConfig,
    /// How the fits start.
    pub warm_start: WarmStart,
}

impl Default for Selection {
    /// K from 5 to 40, BIC, the default [`EmConfig`], one warm-start chain.
    fn default() -> Self {
        Self {
            range: 5..=40,
            criterion: Criterion::Bic,
            em: EmConfig::default(),
            warm_start: WarmStart::Chain,
        }
    }
}

/// What [`select_components`] returns.
#[derive(Debug, Clone)]
pub struct SelectionResult {
    /// The criterion used.
    pub criterion: Criterion,
    /// (K, score) for every K of the range, in increasing K.
    pub scores: Vec<(usize, f64)>,
    /// The K with the lowest score (the smallest such K on a tie).
    pub chosen: usize,
    /// The fit at the chosen K.
    pub fit: FitResult,
}

/// The model of `m` without its lightest component (the first one on a
/// tie), weights renormalised: the warm start for one component fewer.
fn without_lightest(m: &GaussianMixture) -> Result<GaussianMixture, GmmError> {
    let w = m.weights();
    let drop = (0..w.len())
        .min_by(|&a, &b| w[a].total_cmp(&w[b]))
        .unwrap_or(0);
    let keep: Vec<usize> = (0..w.len()).filter(|&k| k != drop).collect();
    let total: f64 = keep.iter().map(|&k| w[k]).sum();
    GaussianMixture::new(
        keep.iter().map(|&k| w[k] / total).collect(),
        keep.iter().map(|&k| m.mean(k).to_vec()).collect(),
        keep.iter().map(|&k| m.covariance(k).to_owned()).collect(),
    )
}

fn check(data: MatRef<'_, f64>, sel: &Selection) -> Result<(), GmmError> {
    let (lo, hi) = (*sel.range.start(), *sel.range.end());
    let bad = |m: String| Err(GmmError::InvalidConfig(m));
    if lo > hi {
        return bad(format!(
            "component range {lo}-{hi} is reversed or empty: MIN must not exceed MAX"
        ));
    }
    if lo == 0 {
        return bad(format!("component range {lo}-{hi}: MIN must be at least 1"));
    }
    if lo > data.nrows() {
        return Err(GmmError::InvalidData(format!(
            "component range {lo}-{hi}: MIN = {lo} exceeds the {} rows of the data",
            data.nrows()
        )));
    }
    if hi > data.nrows() {
        return Err(GmmError::InvalidData(format!(
            "component range {lo}-{hi}: MAX = {hi} exceeds the {} rows of the data",
            data.nrows()
        )));
    }
    if sel.warm_start == WarmStart::Chains(0) {
        return bad("warm-start chains need at least one K each".into());
    }
    if matches!(sel.em.init, Init::Given(_)) {
        return bad(
            "a given initial model fixes K: choose K with the k-means or time-based start".into(),
        );
    }
    // The other EM settings and the data values are checked by the first
    // `fit` of every chain, before it does any work.
    Ok(())
}

/// One chain: K = top (cold) down to bottom (warm starts).
fn run_chain(
    data: MatRef<'_, f64>,
    sel: &Selection,
    top: usize,
    bottom: usize,
) -> Result<Vec<(usize, FitResult)>, GmmError> {
    let mut out: Vec<(usize, FitResult)> = Vec::with_capacity(top - bottom + 1);
    for k in (bottom..=top).rev() {
        let init = match out.last() {
            None => sel.em.init.clone(),
            Some((_, prev)) => Init::Given(without_lightest(&prev.model)?),
        };
        let cfg = EmConfig {
            components: k,
            init,
            ..sel.em.clone()
        };
        let res = fit(data, &cfg)?;
        if !res.avg_log_likelihood.is_finite() {
            return Err(GmmError::NonFinite {
                what: format!("average log-likelihood of the fit with K = {k}"),
                value: res.avg_log_likelihood,
            });
        }
        out.push((k, res));
    }
    Ok(out)
}

/// Fits a mixture for every K in `sel.range` and keeps the one with the
/// lowest criterion (the paper leaves K to the user; this is the usual
/// scikit-learn practice of choosing K by BIC over a range).
///
/// Warm starts ([`WarmStart`], default one chain): K = MAX starts from
/// `sel.em.init`; each smaller K starts from the fit of K + 1 with its
/// lightest component removed, weights renormalised (component
/// annihilation, as in Figueiredo and Jain 2002: the remaining components
/// already cover the data, so EM needs few iterations, and every K gets a
/// start at least as informed as a cold one). It is sound for the k-means
/// and the time-based starts; a given model fixes K and is refused.
/// Chains (and, with [`WarmStart::Cold`], single fits) run in parallel on
/// rayon's current thread pool; their boundaries do not depend on the
/// thread count, and EM is bit-identical on any thread count, so the result
/// is too. docs/gmm-em.md compares the three on the pipeline's rows: several
/// chains make the scores step at chain boundaries.
///
/// Errors, before any fit: MIN > MAX, MIN = 0, MIN or MAX above the number
/// of rows, `Chains(0)`, a given initial model; any invalid EM setting or
/// data value is reported by the first fit, before it does any work.
pub fn select_components(
    data: MatRef<'_, f64>,
    sel: &Selection,
) -> Result<SelectionResult, GmmError> {
    check(data, sel)?;
    let (lo, hi) = (*sel.range.start(), *sel.range.end());
    let length = match sel.warm_start {
        WarmStart::Cold => 1,
        WarmStart::Chain => hi - lo + 1,
        WarmStart::Chains(n) => n,
    };
    let mut chains = Vec::new();
    let mut top = hi;
    loop {
        let bottom = top.saturating_sub(length - 1).max(lo);
        chains.push((top, bottom));
        if bottom == lo {
            break;
        }
        top = bottom - 1;
    }
    let fitted = chains
        .par_iter()
        .map(|&(top, bottom)| run_chain(data, sel, top, bottom))
        .collect::<Result<Vec<_>, GmmError>>()?;
    let (n, d) = (data.nrows(), data.ncols());
    let mut all: Vec<(usize, FitResult)> = fitted.into_iter().flatten().collect();
    all.sort_by_key(|(k, _)| *k);
    let scores: Vec<(usize, f64)> = all
        .iter()
        .map(|(k, r)| (*k, sel.criterion.score(r.avg_log_likelihood, n, *k, d)))
        .collect();
    let best = (0..scores.len())
        .min_by(|&a, &b| scores[a].1.total_cmp(&scores[b].1).then(a.cmp(&b)))
        .ok_or_else(|| GmmError::InvalidConfig("empty component range".into()))?;
    let chosen = scores[best].0;
    let fit = all.swap_remove(best).1;
    Ok(SelectionResult {
        criterion: sel.criterion,
        scores,
        chosen,
        fit,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::{Mat, mat};

    fn three_blobs(n: usize) -> Mat<f64> {
        GaussianMixture::new(
            vec![0.3, 0.3, 0.4],
            vec![vec![-6.0, 0.0], vec![6.0, 0.0], vec![0.0, 7.0]],
            vec![
                mat![[1.0, 0.3], [0.3, 0.8]],
                mat![[0.6, 0.0], [0.0, 1.2]],
                mat![[1.0, -0.2], [-0.2, 0.5]],
            ],
        )
        .unwrap()
        .sample_seeded(n, 11)
    }

    fn sel(range: RangeInclusive<usize>, warm_start: WarmStart) -> Selection {
        Selection {
            range,
            criterion: Criterion::Bic,
            em: EmConfig {
                n_init: 2,
                ..EmConfig::default()
            },
            warm_start,
        }
    }

    #[test]
    fn bic_finds_three_blobs() {
        let x = three_blobs(1500);
        let r = select_components(x.as_ref(), &sel(1..=6, WarmStart::Chain)).unwrap();
        assert_eq!(r.chosen, 3);
        assert_eq!(
            r.scores.iter().map(|s| s.0).collect::<Vec<_>>(),
            vec![1, 2, 3, 4, 5, 6]
        );
        assert_eq!(r.fit.model.n_components(), 3);
        let own = r.fit.model.bic(x.as_ref()).unwrap();
        let listed = r.scores[2].1;
        assert!(
            (own - listed).abs() <= 1e-9 * own.abs(),
            "{own} vs {listed}"
        );
    }

    #[test]
    fn aic_is_bic_with_another_penalty() {
        let (ll, n, k, d) = (-1.7, 500, 4, 3);
        let p = n_parameters(k, d) as f64;
        let diff = crate::bic(ll, n, k, d) - aic(ll, n, k, d);
        assert!((diff - p * ((n as f64).ln() - 2.0)).abs() < 1e-9);
    }

    #[test]
    fn cold_chain_equals_separate_fits() {
        let x = three_blobs(600);
        let r = select_components(x.as_ref(), &sel(2..=4, WarmStart::Cold)).unwrap();
        for &(k, score) in &r.scores {
            let cfg = EmConfig {
                components: k,
                n_init: 2,
                ..EmConfig::default()
            };
            let f = fit(x.as_ref(), &cfg).unwrap();
            assert_eq!(score, crate::bic(f.avg_log_likelihood, 600, k, 2));
        }
    }

    #[test]
    fn same_result_on_any_thread_count() {
        let x = three_blobs(800);
        for mode in [WarmStart::Cold, WarmStart::Chain, WarmStart::Chains(2)] {
            let s = sel(1..=7, mode);
            let run = |threads: usize| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| select_components(x.as_ref(), &s).unwrap())
            };
            let (a, b) = (run(1), run(3));
            assert_eq!(a.scores, b.scores, "{mode:?}");
            assert_eq!(a.chosen, b.chosen);
            assert_eq!(a.fit.model.means(), b.fit.model.means());
        }
    }

    #[test]
    fn chains_share_their_fits() {
        // Chains of 3 over 2..=7 are [5, 7] and [2, 4]: the upper chain's
        // scores equal one chain's from 7 down, as the lower chain's top is cold.
        let x = three_blobs(500);
        let one = select_components(x.as_ref(), &sel(2..=7, WarmStart::Chain)).unwrap();
        let three = select_components(x.as_ref(), &sel(2..=7, WarmStart::Chains(3))).unwrap();
        let cold = select_components(x.as_ref(), &sel(2..=7, WarmStart::Cold)).unwrap();
        assert_eq!(one.scores[3..], three.scores[3..]);
        assert_eq!(three.scores[2], cold.scores[2]);
        assert_eq!(one.scores[5], cold.scores[5]);
    }

    #[test]
    fn bad_ranges_are_errors_before_work() {
        let x = three_blobs(50);
        for ((lo, hi), what) in [
            ((5, 3), "reversed"),
            ((0, 3), "at least 1"),
            ((51, 60), "exceeds"),
        ] {
            let e = select_components(x.as_ref(), &sel(lo..=hi, WarmStart::Chain)).unwrap_err();
            assert!(e.to_string().contains(what), "{e}");
        }
        assert!(select_components(x.as_ref(), &sel(2..=3, WarmStart::Chains(0))).is_err());
        let given = Selection {
            em: EmConfig {
                init: Init::Given(
                    GaussianMixture::new(
                        vec![1.0],
                        vec![vec![0.0, 0.0]],
                        vec![mat![[1.0, 0.0], [0.0, 1.0]]],
                    )
                    .unwrap(),
                ),
                ..EmConfig::default()
            },
            ..sel(1..=2, WarmStart::Chain)
        };
        assert!(select_components(x.as_ref(), &given).is_err());
        let bad_tol = Selection {
            em: EmConfig {
                tol: -1.0,
                ..EmConfig::default()
            },
            ..sel(1..=2, WarmStart::Chain)
        };
        assert!(select_components(x.as_ref(), &bad_tol).is_err());
    }

    #[test]
    fn warm_start_drops_the_lightest_component() {
        let m = GaussianMixture::new(
            vec![0.5, 0.1, 0.4],
            vec![vec![0.0], vec![1.0], vec![2.0]],
            vec![mat![[1.0]], mat![[2.0]], mat![[3.0]]],
        )
        .unwrap();
        let w = without_lightest(&m).unwrap();
        assert_eq!(w.means(), &[vec![0.0], vec![2.0]]);
        assert!((w.weights()[0] - 0.5 / 0.9).abs() < 1e-15);
        assert_eq!(w.covariance(1)[(0, 0)], 3.0);
    }
}
