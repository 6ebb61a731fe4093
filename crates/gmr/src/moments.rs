//! Moment matching of a Gaussian mixture (the single Gaussian of eq. 4, with
//! the conditional means of eq. 2), in the centred form.

/// Writes into `mean` (length O) and `cov` (O x O row-major) the first two
/// moments of the mixture with weights `h` (K), means `mu` (K x O) and
/// covariances `sig` (K x O x O):
///
/// `mean = Σ h_i μ_i`, `cov = Σ h_i Σ_i + Σ h_i (μ_i − mean)(μ_i − mean)ᵀ`.
///
/// The centred form avoids the cancellation of `Σ h_i μ_i μ_iᵀ − mean meanᵀ`
/// when the means are large compared with the spread (queries far from the
/// data). Components with `h_i = 0` are skipped, so that their (unused)
/// values never enter. `cov` comes out exactly symmetric.
pub(crate) fn moment_match(
    no: usize,
    h: &[f64],
    mu: &[f64],
    sig: &[f64],
    mean: &mut [f64],
    cov: &mut [f64],
) {
    let oo = no * no;
    mean.fill(0.0);
    cov.fill(0.0);
    for (i, &hi) in h.iter().enumerate() {
        if hi == 0.0 {
            continue;
        }
        let m = &mu[i * no..(i + 1) * no];
        for (acc, v) in mean.iter_mut().zip(m) {
            *acc += hi * v;
        }
    }
    for (i, &hi) in h.iter().enumerate() {
        if hi == 0.0 {
            continue;
        }
        let m = &mu[i * no..(i + 1) * no];
        let s = &sig[i * oo..(i + 1) * oo];
        for b in 0..no {
            let db = m[b] - mean[b];
            let hdb = hi * db;
            for e in b..no {
                let de = m[e] - mean[e];
                cov[b * no + e] += hi * s[b * no + e] + hdb * de;
            }
        }
    }
    for b in 0..no {
        for e in 0..b {
            cov[b * no + e] = cov[e * no + b];
        }
    }
}
