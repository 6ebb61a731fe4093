//! A branch-free `exp` for arguments <= 0 that vectorises (the E-step's
//! exp(ln p_k - max_k ln p_k), and the same for the responsibilities of
//! Gaussian mixture regression); relative error below 5e-16 against
//! `f64::exp`.
//!
//! x = n ln 2 + r with n = round(x / ln 2) (by the 1.5·2⁵² trick, no
//! `floor` call), |r| <= ln2 / 2, exp(r) by its Taylor polynomial to degree
//! 13 (remainder < 5e-18), scaled by 2ⁿ built in the exponent bits.
//! Arguments below -708 (where 2ⁿ would be subnormal) give 0: a term below
//! e⁻⁷⁰⁸ relative to the largest term changes no sum. NaN gives 0 too (a
//! component whose log density is undefined takes no responsibility).

use crate::kernel::simd::{Scalar, Simd};

const LOG2E: f64 = std::f64::consts::LOG2_E;
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000); // ln 2, upper 32 bits
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76); // ln 2 - LN2_HI
const SHIFTER: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
const MIN_ARG: f64 = -708.0;

/// Taylor coefficients 1/13!, 1/12!, ..., 1/1!, 1/0!.
const COEFFS: [f64; 14] = [
    1.0 / 6_227_020_800.0,
    1.0 / 479_001_600.0,
    1.0 / 39_916_800.0,
    1.0 / 3_628_800.0,
    1.0 / 362_880.0,
    1.0 / 40_320.0,
    1.0 / 5_040.0,
    1.0 / 720.0,
    1.0 / 120.0,
    1.0 / 24.0,
    1.0 / 6.0,
    0.5,
    1.0,
    1.0,
];

/// exp(x) lane by lane for x <= 0 (values above 0 are not supported).
#[inline(always)]
pub(crate) fn exp_nonpos_simd<S: Simd>(s: S, x: S::V) -> S::V {
    let xc = s.max(x, s.splat(MIN_ARG));
    let t = s.fma(xc, s.splat(LOG2E), s.splat(SHIFTER));
    // -n, exactly (t - SHIFTER is an integer).
    let neg_n = s.sub(s.splat(SHIFTER), t);
    let r = s.fma(neg_n, s.splat(LN2_LO), s.fma(neg_n, s.splat(LN2_HI), xc));
    let mut p = s.splat(COEFFS[0]);
    for &c in &COEFFS[1..] {
        p = s.fma(p, r, s.splat(c));
    }
    let v = s.mul(p, s.pow2_from_shifted(t));
    s.keep_from(x, MIN_ARG, v)
}

/// exp(x) for x <= 0, within 5e-16 relative of `f64::exp`; 0 below -708
/// and for NaN. Separate multiplies and adds: the same bits on every CPU.
/// Inlined and branch-free, so that a loop of it vectorises.
///
/// ```
/// use gmm_em::fastexp::exp_nonpos;
/// assert_eq!(exp_nonpos(0.0), 1.0);
/// assert!((exp_nonpos(-1.0) - (-1.0f64).exp()).abs() < 1e-16);
/// assert_eq!(exp_nonpos(-1e3), 0.0);
/// ```
#[inline(always)]
pub fn exp_nonpos(x: f64) -> f64 {
    exp_nonpos_simd(Scalar, x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Like [`Scalar`] but with one rounding per `a * b + c`, as on AVX2 + FMA.
    #[derive(Clone, Copy)]
    struct Fused;

    impl Simd for Fused {
        type V = f64;
        const LANES: usize = 1;
        fn splat(self, x: f64) -> f64 {
            x
        }
        fn add(self, a: f64, b: f64) -> f64 {
            a + b
        }
        fn sub(self, a: f64, b: f64) -> f64 {
            a - b
        }
        fn mul(self, a: f64, b: f64) -> f64 {
            a * b
        }
        fn div(self, a: f64, b: f64) -> f64 {
            a / b
        }
        fn fma(self, a: f64, b: f64, c: f64) -> f64 {
            a.mul_add(b, c)
        }
        fn max(self, a: f64, b: f64) -> f64 {
            Scalar.max(a, b)
        }
        fn keep_from(self, x: f64, bound: f64, v: f64) -> f64 {
            Scalar.keep_from(x, bound, v)
        }
        fn pow2_from_shifted(self, t: f64) -> f64 {
            Scalar.pow2_from_shifted(t)
        }
        fn sum(self, v: f64) -> f64 {
            v
        }
        fn vecs(self, x: &[f64]) -> &[f64] {
            x
        }
        fn vecs_mut(self, x: &mut [f64]) -> &mut [f64] {
            x
        }
    }

    fn worst<S: Simd<V = f64>>(s: S) -> f64 {
        let mut worst: f64 = 0.0;
        let mut x = 0.0;
        while x > -707.9 {
            let (a, b) = (exp_nonpos_simd(s, x), x.exp());
            worst = worst.max(((a - b) / b).abs());
            x -= 0.000_913_7;
        }
        worst
    }

    #[test]
    fn matches_std_exp() {
        for w in [worst(Scalar), worst(Fused)] {
            assert!(w < 5e-16, "worst relative error {w}");
        }
        assert_eq!(exp_nonpos(0.0), 1.0);
        assert_eq!(exp_nonpos(-800.0), 0.0);
        assert_eq!(exp_nonpos(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp_nonpos(f64::NAN), 0.0);
        assert_eq!(exp_nonpos_simd(Fused, f64::NAN), 0.0);
        assert_eq!(exp_nonpos_simd(Fused, -800.0), 0.0);
    }
}
