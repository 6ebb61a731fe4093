//! Uniform B-splines on the normalised interval [-1, 1] and the difference
//! penalty of P-splines (Eilers and Marx).
//!
//! With `n` segments of width h = 2 / n and degree p there are n + p basis
//! functions; in the segment coordinate x = (u + 1) / h the knots are the
//! integers -p, ..., n + p, and the Cox-de Boor recursion simplifies to
//! denominators equal to the recursion level. Outside [-1, 1] the end
//! segments' polynomial pieces are continued.

use faer::Mat;

/// Largest spline degree supported.
pub const MAX_SPLINE_DEGREE: usize = 5;

/// Values (and derivatives) of the p + 1 basis functions that do not vanish
/// at a point, starting at basis index `first`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Local {
    /// Index of the first non-zero basis function.
    pub first: usize,
    /// Their values (entries `0..=p`).
    pub value: [f64; MAX_SPLINE_DEGREE + 1],
    /// Their derivatives with respect to u (entries `0..=p`).
    pub deriv: [f64; MAX_SPLINE_DEGREE + 1],
}

/// A uniform B-spline basis on [-1, 1].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Basis1d {
    /// Number of segments (>= 1).
    pub segments: usize,
    /// Degree p (1..=MAX_SPLINE_DEGREE).
    pub degree: usize,
}

impl Basis1d {
    /// Number of basis functions.
    pub fn len(&self) -> usize {
        self.segments + self.degree
    }

    /// The non-zero basis functions at u, with derivatives d/du.
    #[allow(clippy::needless_range_loop)] // the recursion reads best with indices
    pub fn local(&self, u: f64) -> Local {
        let p = self.degree;
        let n = self.segments as f64;
        let x = (u + 1.0) * 0.5 * n;
        let seg = x.floor().clamp(0.0, n - 1.0);
        let ul = x - seg; // in [0, 1) inside the domain
        let mut nb = [0.0; MAX_SPLINE_DEGREE + 1];
        let mut lower = [0.0; MAX_SPLINE_DEGREE + 1];
        nb[0] = 1.0;
        for j in 1..=p {
            if j == p {
                lower = nb; // degree p - 1 values, for the derivative
            }
            let inv = 1.0 / j as f64;
            let mut saved = 0.0;
            for r in 0..j {
                let right = (r + 1) as f64 - ul;
                let left = ul - 1.0 + (j - r) as f64;
                let temp = nb[r] * inv;
                nb[r] = saved + right * temp;
                saved = left * temp;
            }
            nb[j] = saved;
        }
        let mut deriv = [0.0; MAX_SPLINE_DEGREE + 1];
        if p >= 1 {
            let dx = 0.5 * n; // dx/du
            for (r, d) in deriv.iter_mut().enumerate().take(p + 1) {
                let a = if r >= 1 { lower[r - 1] } else { 0.0 };
                let b = if r < p { lower[r] } else { 0.0 };
                *d = (a - b) * dx;
            }
        }
        Local {
            first: seg as usize,
            value: nb,
            deriv,
        }
    }

    /// Dense design matrix (points x basis functions).
    pub fn design(&self, u: &[f64]) -> Mat<f64> {
        let mut b = Mat::<f64>::zeros(u.len(), self.len());
        for (i, &x) in u.iter().enumerate() {
            let l = self.local(x);
            for r in 0..=self.degree {
                b[(i, l.first + r)] = l.value[r];
            }
        }
        b
    }
}

/// P = D^T D for the order-`d` difference matrix D ((k - d) x k).
pub(crate) fn difference_penalty(k: usize, d: usize) -> Mat<f64> {
    // Row of D: binomial coefficients with alternating signs.
    let mut w = vec![1.0f64];
    for _ in 0..d {
        let mut next = vec![0.0; w.len() + 1];
        for (i, &c) in w.iter().enumerate() {
            next[i + 1] += c;
            next[i] -= c;
        }
        w = next;
    }
    let mut p = Mat::<f64>::zeros(k, k);
    for row in 0..k.saturating_sub(d) {
        for (a, &wa) in w.iter().enumerate() {
            for (b, &wb) in w.iter().enumerate() {
                p[(row + a, row + b)] += wa * wb;
            }
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partition_of_unity_and_derivative_sums_to_zero() {
        for degree in 1..=MAX_SPLINE_DEGREE {
            let b = Basis1d {
                segments: 7,
                degree,
            };
            for i in 0..=50 {
                let u = -1.0 + 2.0 * i as f64 / 50.0;
                let l = b.local(u);
                let sum: f64 = l.value[..=degree].iter().sum();
                let dsum: f64 = l.deriv[..=degree].iter().sum();
                assert!((sum - 1.0).abs() < 1e-13, "degree {degree} u {u}: {sum}");
                assert!(dsum.abs() < 1e-10);
                assert!(l.first + degree < b.len());
                assert!(l.value[..=degree].iter().all(|&v| v >= -1e-15));
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let b = Basis1d {
            segments: 5,
            degree: 3,
        };
        let h = 1e-6;
        for &u in &[-0.93, -0.31, 0.05, 0.77] {
            let (l, lp, lm) = (b.local(u), b.local(u + h), b.local(u - h));
            assert_eq!(lp.first, l.first);
            assert_eq!(lm.first, l.first);
            for r in 0..=3 {
                let fd = (lp.value[r] - lm.value[r]) / (2.0 * h);
                assert!((fd - l.deriv[r]).abs() < 1e-6, "{fd} vs {}", l.deriv[r]);
            }
        }
    }

    #[test]
    fn cubic_matches_closed_form_cardinal_spline() {
        // At a knot the cubic cardinal B-spline values are 1/6, 2/3, 1/6, 0.
        let b = Basis1d {
            segments: 4,
            degree: 3,
        };
        let l = b.local(-0.5); // x = 1: start of segment 1
        assert_eq!(l.first, 1);
        let want = [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0, 0.0];
        for (got, want) in l.value.iter().zip(want) {
            assert!((got - want).abs() < 1e-15);
        }
    }

    #[test]
    fn penalty_annihilates_polynomials_below_its_order() {
        let p = difference_penalty(8, 2);
        let line: Vec<f64> = (0..8).map(|i| 3.0 - 0.5 * i as f64).collect();
        for r in 0..8 {
            let v: f64 = (0..8).map(|c| p[(r, c)] * line[c]).sum();
            assert!(v.abs() < 1e-12);
        }
        assert_eq!(p[(0, 0)], 1.0);
        assert_eq!(p[(3, 3)], 6.0);
    }
}
