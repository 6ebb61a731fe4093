//! Legendre polynomials P_0..P_n and their derivatives by the three-term
//! recurrence, on the normalised coordinate x in [-1, 1].

/// Largest polynomial degree the crate supports (exported as
/// [`crate::MAX_POLYNOMIAL_DEGREE`]).
pub const MAX_DEGREE: usize = 20;

/// Writes P_0(x)..P_n(x) into `p[..=n]` (n = `p.len() - 1`), by
/// (k + 1) P_{k+1} = (2k + 1) x P_k - k P_{k-1}.
pub(crate) fn values(x: f64, p: &mut [f64]) {
    let Some(n) = p.len().checked_sub(1) else {
        return;
    };
    p[0] = 1.0;
    if n >= 1 {
        p[1] = x;
    }
    for k in 1..n {
        let kf = k as f64;
        p[k + 1] = ((2.0 * kf + 1.0) * x * p[k] - kf * p[k - 1]) / (kf + 1.0);
    }
}

/// Values into `p` and derivatives into `dp` (same length), using
/// P'_{k+1} = P'_{k-1} + (2k + 1) P_k.
pub(crate) fn values_and_derivatives(x: f64, p: &mut [f64], dp: &mut [f64]) {
    values(x, p);
    let n = p.len().min(dp.len());
    if n == 0 {
        return;
    }
    dp[0] = 0.0;
    if n >= 2 {
        dp[1] = 1.0;
    }
    for k in 1..n.saturating_sub(1) {
        dp[k + 1] = dp[k - 1] + (2.0 * k as f64 + 1.0) * p[k];
    }
}

/// Column-wise Legendre values for many points: `out[k]` receives P_k(x_i) for
/// every i (each `out[k]` has `x.len()` entries); used to build designs fast.
pub(crate) fn columns(x: &[f64], n: usize) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = Vec::with_capacity(n + 1);
    out.push(vec![1.0; x.len()]);
    if n >= 1 {
        out.push(x.to_vec());
    }
    for k in 1..n {
        let kf = k as f64;
        let (a, b, c) = ((2.0 * kf + 1.0) / (kf + 1.0), kf / (kf + 1.0), &out);
        let next: Vec<f64> = x
            .iter()
            .zip(c[k].iter().zip(&c[k - 1]))
            .map(|(&xi, (&pk, &pk1))| a * xi * pk - b * pk1)
            .collect();
        out.push(next);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_closed_forms() {
        let mut p = [0.0; 5];
        let mut dp = [0.0; 5];
        for &x in &[-1.0, -0.3, 0.0, 0.7, 1.0] {
            values_and_derivatives(x, &mut p, &mut dp);
            let x2: f64 = x * x;
            assert!((p[2] - 0.5 * (3.0 * x2 - 1.0)).abs() < 1e-15);
            assert!((p[3] - 0.5 * (5.0 * x2 * x - 3.0 * x)).abs() < 1e-15);
            assert!((p[4] - (35.0 * x2 * x2 - 30.0 * x2 + 3.0) / 8.0).abs() < 1e-14);
            assert!((dp[3] - 0.5 * (15.0 * x2 - 3.0)).abs() < 1e-14);
            assert!((dp[4] - (140.0 * x2 * x - 60.0 * x) / 8.0).abs() < 1e-13);
        }
    }

    #[test]
    fn columns_agree_with_pointwise_values() {
        let x = [-0.9, 0.1, 0.55];
        let cols = columns(&x, 7);
        let mut p = [0.0; 8];
        for (i, &xi) in x.iter().enumerate() {
            values(xi, &mut p);
            for k in 0..8 {
                assert!((cols[k][i] - p[k]).abs() < 1e-14);
            }
        }
    }
}
