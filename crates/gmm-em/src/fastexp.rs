//! A branch-free `exp` for arguments <= 0 that the compiler can vectorise
//! (the E-step's exp(ln p_k - max_k ln p_k)); relative error below 5e-16
//! against `f64::exp`.
//!
//! x = n ln 2 + r with n = round(x / ln 2) (by the 1.5·2⁵² trick, no
//! `floor` call), |r| <= ln2 / 2, exp(r) by its Taylor polynomial to degree
//! 13 (remainder < 5e-18), scaled by 2ⁿ built in the exponent bits.
//! Arguments below -708 (where 2ⁿ would be subnormal) give 0: a term below
//! e⁻⁷⁰⁸ relative to the largest term changes no sum. NaN gives 0 too (a
//! component whose log density is undefined takes no responsibility).

use crate::kernel::simd::{Arith, Plain};

const LOG2E: f64 = std::f64::consts::LOG2_E;
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000); // ln 2, upper 32 bits
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76); // ln 2 - LN2_HI
const SHIFTER: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
const MIN_ARG: f64 = -708.0;

/// exp(x) for x <= 0 (values above 0 are not supported), with `a * b + c`
/// evaluated as `A` says.
#[inline(always)]
pub(crate) fn exp_nonpos_with<A: Arith>(x: f64) -> f64 {
    let xc = if x < MIN_ARG { MIN_ARG } else { x };
    let t = A::fma(xc, LOG2E, SHIFTER);
    let n = t - SHIFTER;
    let r = A::fma(-n, LN2_LO, A::fma(-n, LN2_HI, xc));
    let mut p = 1.0 / 6_227_020_800.0; // 1/13!
    p = A::fma(p, r, 1.0 / 479_001_600.0);
    p = A::fma(p, r, 1.0 / 39_916_800.0);
    p = A::fma(p, r, 1.0 / 3_628_800.0);
    p = A::fma(p, r, 1.0 / 362_880.0);
    p = A::fma(p, r, 1.0 / 40_320.0);
    p = A::fma(p, r, 1.0 / 5_040.0);
    p = A::fma(p, r, 1.0 / 720.0);
    p = A::fma(p, r, 1.0 / 120.0);
    p = A::fma(p, r, 1.0 / 24.0);
    p = A::fma(p, r, 1.0 / 6.0);
    p = A::fma(p, r, 0.5);
    p = A::fma(p, r, 1.0);
    p = A::fma(p, r, 1.0);
    // The low bits of t hold n (as a two's-complement integer offset).
    let ni = (t.to_bits() as i64).wrapping_sub(SHIFTER.to_bits() as i64);
    let scale = f64::from_bits((ni.wrapping_add(1023) as u64) << 52);
    let v = p * scale;
    if x >= MIN_ARG { v } else { 0.0 }
}

/// exp(x) for x <= 0 with separate multiplies and adds: the same bits on
/// every CPU.
#[inline(always)]
pub(crate) fn exp_nonpos(x: f64) -> f64 {
    exp_nonpos_with::<Plain>(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::simd::Fused;

    fn worst<A: Arith>() -> f64 {
        let mut worst: f64 = 0.0;
        let mut x = 0.0;
        while x > -707.9 {
            let (a, b) = (exp_nonpos_with::<A>(x), x.exp());
            worst = worst.max(((a - b) / b).abs());
            x -= 0.000_913_7;
        }
        worst
    }

    #[test]
    fn matches_std_exp() {
        for w in [worst::<Plain>(), worst::<Fused>()] {
            assert!(w < 5e-16, "worst relative error {w}");
        }
        assert_eq!(exp_nonpos(0.0), 1.0);
        assert_eq!(exp_nonpos(-800.0), 0.0);
        assert_eq!(exp_nonpos(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp_nonpos(f64::NAN), 0.0);
        assert_eq!(exp_nonpos_with::<Fused>(f64::NAN), 0.0);
    }
}
