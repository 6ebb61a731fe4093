//! Generalised cross-validation over one penalty weight, in the
//! Demmler-Reinsch form: with the generalised eigenvalues kappa_i of
//! (penalty, Gram) and the data projected on their eigenvectors z_i,
//!
//! * hat trace (effective degrees of freedom) edf(l) = sum 1 / (1 + l kappa_i),
//! * residual RSS(l) = RSS_0 + sum z_i^2 (l kappa_i / (1 + l kappa_i))^2,
//! * GCV(l) = N RSS(l) / (N - edf(l))^2,
//!
//! so every trial l costs O(coefficients). The search: a log-grid over the
//! range where l kappa spans "no smoothing" to "full smoothing", then a
//! golden-section refinement in log l around the best grid point.

/// Grid points per decade of the coarse search.
const PER_DECADE: f64 = 4.0;
/// Golden-section iterations (the bracket shrinks by 0.618 each).
const GOLDEN_ITERS: usize = 40;

/// The penalty weight chosen for one value column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Choice {
    /// Penalty weight.
    pub lambda: f64,
    /// Effective degrees of freedom at it.
    pub edf: f64,
    /// GCV score at it.
    pub score: f64,
}

/// The GCV criterion for one value column.
pub(crate) struct Criterion<'a> {
    /// Generalised eigenvalues (>= 0).
    pub kappa: &'a [f64],
    /// Squared projected data, one per eigenvalue.
    pub z2: &'a [f64],
    /// Residual sum of squares of the unpenalised fit.
    pub rss0: f64,
    /// Number of data points.
    pub n: f64,
}

impl Criterion<'_> {
    /// (GCV score, edf) at weight `lambda`.
    pub fn eval(&self, lambda: f64) -> (f64, f64) {
        let (mut edf, mut rss) = (0.0, self.rss0);
        for (&k, &z2) in self.kappa.iter().zip(self.z2) {
            let lk = lambda * k;
            let h = 1.0 / (1.0 + lk);
            edf += h;
            let shrink = lk * h;
            rss += z2 * shrink * shrink;
        }
        let dof = self.n - edf;
        let score = if dof > 1e-9 * self.n {
            self.n * rss / (dof * dof)
        } else {
            f64::INFINITY
        };
        (score, edf)
    }

    /// The weight minimising GCV.
    pub fn minimise(&self) -> Choice {
        let hi = self.kappa.iter().copied().fold(0.0f64, f64::max);
        let floor = 1e-12 * hi;
        let lo = self
            .kappa
            .iter()
            .copied()
            .filter(|&k| k > floor)
            .fold(f64::INFINITY, f64::min);
        if !(hi > 0.0 && lo.is_finite()) {
            // No penalised direction: every weight gives the same fit.
            let (score, edf) = self.eval(0.0);
            return Choice {
                lambda: 0.0,
                edf,
                score,
            };
        }
        let (a, b) = ((1e-3 / hi).log10(), (1e3 / lo).log10());
        let steps = (((b - a) * PER_DECADE).ceil() as usize).max(2);
        let at = |i: usize| a + (b - a) * i as f64 / steps as f64;
        let mut best = (f64::INFINITY, 0usize);
        for i in 0..=steps {
            let (score, _) = self.eval(10f64.powf(at(i)));
            if score < best.0 {
                best = (score, i);
            }
        }
        let (mut x0, mut x1) = (at(best.1.saturating_sub(1)), at((best.1 + 1).min(steps)));
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let f = |x: f64| self.eval(10f64.powf(x)).0;
        let (mut c, mut d) = (x1 - g * (x1 - x0), x0 + g * (x1 - x0));
        let (mut fc, mut fd) = (f(c), f(d));
        for _ in 0..GOLDEN_ITERS {
            if fc <= fd {
                x1 = d;
                d = c;
                fd = fc;
                c = x1 - g * (x1 - x0);
                fc = f(c);
            } else {
                x0 = c;
                c = d;
                fc = fd;
                d = x0 + g * (x1 - x0);
                fd = f(d);
            }
        }
        let mut x = 0.5 * (x0 + x1);
        let mut fx = f(x);
        let grid_best = at(best.1);
        if best.0 < fx {
            x = grid_best;
            fx = best.0;
        }
        let lambda = 10f64.powf(x);
        let (_, edf) = self.eval(lambda);
        Choice {
            lambda,
            edf,
            score: fx,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edf_runs_from_all_terms_to_the_null_space() {
        let kappa = [0.0, 0.0, 1.0, 10.0, 100.0];
        let z2 = [1.0; 5];
        let c = Criterion {
            kappa: &kappa,
            z2: &z2,
            rss0: 1.0,
            n: 50.0,
        };
        assert!((c.eval(0.0).1 - 5.0).abs() < 1e-12);
        assert!((c.eval(1e12).1 - 2.0).abs() < 1e-9);
    }

    #[test]
    fn picks_a_finite_interior_minimum() {
        // Signal in the low-kappa directions, noise (z^2 ~ sigma^2) elsewhere.
        let kappa: Vec<f64> = (0..40).map(|i| (i as f64).powi(4) * 1e-3).collect();
        let z2: Vec<f64> = (0..40).map(|i| if i < 6 { 100.0 } else { 0.01 }).collect();
        let c = Criterion {
            kappa: &kappa,
            z2: &z2,
            rss0: 0.01 * 400.0,
            n: 440.0,
        };
        let choice = c.minimise();
        assert!(choice.lambda.is_finite() && choice.lambda > 0.0);
        assert!(choice.edf > 2.0 && choice.edf < 39.0, "{choice:?}");
        for l in [choice.lambda * 0.5, choice.lambda * 2.0] {
            assert!(c.eval(l).0 >= choice.score - 1e-12);
        }
    }
}
