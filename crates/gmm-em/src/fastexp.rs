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

use crate::simd::{Scalar, Simd};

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

/// The argument reduction shared by both evaluation orders: (r, t) with
/// x = n ln 2 + r, |r| <= ln2 / 2, and n in the low bits of t.
#[inline(always)]
fn reduce<S: Simd>(s: S, x: S::V) -> (S::V, S::V) {
    let xc = s.max(x, s.splat(MIN_ARG));
    let t = s.fma(xc, s.splat(LOG2E), s.splat(SHIFTER));
    // -n, exactly (t - SHIFTER is an integer).
    let neg_n = s.sub(s.splat(SHIFTER), t);
    let r = s.fma(neg_n, s.splat(LN2_LO), s.fma(neg_n, s.splat(LN2_HI), xc));
    (r, t)
}

/// exp(x) lane by lane for x <= 0 (values above 0 are not supported), in
/// the arithmetic of `s` (one rounding per multiply-add with FMA). The
/// polynomial by Horner's rule: fewest operations, for loops over many
/// independent values.
#[inline(always)]
pub fn exp_nonpos_simd<S: Simd>(s: S, x: S::V) -> S::V {
    let (r, t) = reduce(s, x);
    let mut p = s.splat(COEFFS[0]);
    for &c in &COEFFS[1..] {
        p = s.fma(p, r, s.splat(c));
    }
    let v = s.mul(p, s.pow2_from_shifted(t));
    s.keep_from(x, MIN_ARG, v)
}

/// Whether [`exp_nonpos_simd`] of `x` has a lane that is not exactly 0
/// (false when every lane is below -708 or NaN): callers skip the work of
/// the all-zero vectors, which changes no bit of their sums.
#[inline(always)]
pub fn exp_nonpos_nonzero<S: Simd>(s: S, x: S::V) -> bool {
    s.any_from(x, MIN_ARG)
}

/// [`exp_nonpos_simd`] with the polynomial by Estrin's scheme: four more
/// operations but a dependency chain of 6 instead of 14, for a few values
/// whose result is awaited (the responsibilities of one GMR query).
#[inline(always)]
pub fn exp_nonpos_short_simd<S: Simd>(s: S, x: S::V) -> S::V {
    let (r, t) = reduce(s, x);
    // The coefficient of r^i (a macro, not a closure: see `Simd`).
    macro_rules! c {
        ($i:literal) => {
            s.splat(COEFFS[13 - $i])
        };
    }
    let r2 = s.mul(r, r);
    let r4 = s.mul(r2, r2);
    let r8 = s.mul(r4, r4);
    // Pairs c_i + c_{i+1} r, then quadruples, eights, and the last six.
    let p01 = s.fma(c!(1), r, c!(0));
    let p23 = s.fma(c!(3), r, c!(2));
    let p45 = s.fma(c!(5), r, c!(4));
    let p67 = s.fma(c!(7), r, c!(6));
    let p89 = s.fma(c!(9), r, c!(8));
    let p1011 = s.fma(c!(11), r, c!(10));
    let p1213 = s.fma(c!(13), r, c!(12));
    let p03 = s.fma(p23, r2, p01);
    let p47 = s.fma(p67, r2, p45);
    let p811 = s.fma(p1011, r2, p89);
    let p07 = s.fma(p47, r4, p03);
    let p813 = s.fma(p1213, r4, p811);
    let p = s.fma(p813, r8, p07);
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
        fn max_lane(self, v: f64) -> f64 {
            Scalar.max_lane(v)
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

    fn worst_short<S: Simd<V = f64>>(s: S) -> f64 {
        let mut worst: f64 = 0.0;
        let mut x = 0.0;
        while x > -707.9 {
            let (a, b) = (exp_nonpos_short_simd(s, x), x.exp());
            worst = worst.max(((a - b) / b).abs());
            x -= 0.000_913_7;
        }
        worst
    }

    #[test]
    fn matches_std_exp() {
        for w in [
            worst(Scalar),
            worst(Fused),
            worst_short(Scalar),
            worst_short(Fused),
        ] {
            assert!(w < 5e-16, "worst relative error {w}");
        }
        assert_eq!(exp_nonpos(0.0), 1.0);
        assert_eq!(exp_nonpos(-800.0), 0.0);
        assert_eq!(exp_nonpos(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp_nonpos(f64::NAN), 0.0);
        assert_eq!(exp_nonpos_simd(Fused, f64::NAN), 0.0);
        assert_eq!(exp_nonpos_simd(Fused, -800.0), 0.0);
        assert_eq!(exp_nonpos_short_simd(Scalar, f64::NAN), 0.0);
        assert_eq!(exp_nonpos_short_simd(Scalar, 0.0), 1.0);
    }
}
