//! Run-time choice of the instruction set for the hot loops, and the few
//! vector operations the kernels of this crate (and of the `gmr` crate)
//! are written in.
//!
//! The kernels are generic over [`Simd`]: [`dispatch`] runs them with
//! AVX2 + FMA vectors of four `f64` (x86-64 v3, detected once and cached,
//! through `pulp`) when the CPU has them, and one `f64` at a time with
//! separate multiplies and adds otherwise. No `-C target-cpu` is needed.
//! The choice depends only on the CPU, never on the thread, so results stay
//! the same whatever the number of threads.

/// An instruction set: a vector type of [`Simd::LANES`] `f64` and its
/// operations. Every method is `#[inline(always)]`, so that it is compiled
/// with the features of the caller that [`dispatch`] set up. (Closures are
/// not: a vector operation inside a closure, e.g. in `std::array::from_fn`,
/// becomes a call. Use loops, or [`Simd::splat_array`].)
pub trait Simd: Copy {
    /// [`Simd::LANES`] values.
    type V: Copy;
    /// Values per vector.
    const LANES: usize;
    /// Every lane `x`.
    fn splat(self, x: f64) -> Self::V;
    /// `a + b`.
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a - b`.
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a * b`.
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a / b`.
    fn div(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a * b + c`, with one rounding where the CPU has FMA.
    fn fma(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    /// `if a > b { a } else { b }`, lane by lane (a NaN `a` gives `b`).
    fn max(self, a: Self::V, b: Self::V) -> Self::V;
    /// `if x >= bound { v } else { 0 }`, lane by lane (a NaN `x` gives 0).
    fn keep_from(self, x: Self::V, bound: f64, v: Self::V) -> Self::V;
    /// Whether some lane has `x >= bound` (NaN lanes do not count).
    #[inline(always)]
    fn any_from(self, x: Self::V, bound: f64) -> bool {
        self.max_lane(self.keep_from(x, bound, self.splat(1.0))) > 0.0
    }
    /// `2ⁿ` from `t = n + 1.5·2⁵²` (an integer n in the low bits of t, as
    /// the rounding trick of the fast `exp` leaves it), for -1022 <= n <= 1023.
    fn pow2_from_shifted(self, t: Self::V) -> Self::V;
    /// The sum of the lanes, in a fixed order.
    fn sum(self, v: Self::V) -> f64;
    /// The largest lane (NaN lanes are ignored; −∞ when all are).
    fn max_lane(self, v: Self::V) -> f64;
    /// [`Simd::sum`] of four vectors at once (the same bits).
    #[inline(always)]
    fn sum4(self, v: [Self::V; 4]) -> [f64; 4] {
        [
            self.sum(v[0]),
            self.sum(v[1]),
            self.sum(v[2]),
            self.sum(v[3]),
        ]
    }
    /// `x` (a multiple of [`Simd::LANES`] long) as vectors.
    fn vecs(self, x: &[f64]) -> &[Self::V];
    /// The first `N` values of `x`, each splatted.
    #[inline(always)]
    fn splat_array<const N: usize>(self, x: &[f64]) -> [Self::V; N] {
        let mut out = [self.splat(0.0); N];
        for (o, &v) in out.iter_mut().zip(x) {
            *o = self.splat(v);
        }
        out
    }
    /// `x` (a multiple of [`Simd::LANES`] long) as vectors.
    fn vecs_mut(self, x: &mut [f64]) -> &mut [Self::V];
}

/// Offset of the integer in the low bits of `n + 1.5·2⁵²`.
const SHIFTER_BITS: u64 = 0x4338_0000_0000_0000;

/// One value at a time, multiply and add rounded separately: the portable
/// path (the same bits on every CPU).
#[derive(Debug, Clone, Copy)]
pub struct Scalar;

impl Simd for Scalar {
    type V = f64;
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(self, x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn add(self, a: f64, b: f64) -> f64 {
        a + b
    }
    #[inline(always)]
    fn sub(self, a: f64, b: f64) -> f64 {
        a - b
    }
    #[inline(always)]
    fn mul(self, a: f64, b: f64) -> f64 {
        a * b
    }
    #[inline(always)]
    fn div(self, a: f64, b: f64) -> f64 {
        a / b
    }
    #[inline(always)]
    fn fma(self, a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
    #[inline(always)]
    fn max(self, a: f64, b: f64) -> f64 {
        if a > b { a } else { b }
    }
    #[inline(always)]
    fn keep_from(self, x: f64, bound: f64, v: f64) -> f64 {
        if x >= bound { v } else { 0.0 }
    }
    #[inline(always)]
    fn any_from(self, x: f64, bound: f64) -> bool {
        x >= bound
    }
    #[inline(always)]
    fn pow2_from_shifted(self, t: f64) -> f64 {
        let n = t.to_bits().wrapping_sub(SHIFTER_BITS);
        f64::from_bits(n.wrapping_add(1023) << 52)
    }
    #[inline(always)]
    fn sum(self, v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn max_lane(self, v: f64) -> f64 {
        if v > f64::NEG_INFINITY {
            v
        } else {
            f64::NEG_INFINITY
        }
    }
    #[inline(always)]
    fn vecs(self, x: &[f64]) -> &[f64] {
        x
    }
    #[inline(always)]
    fn vecs_mut(self, x: &mut [f64]) -> &mut [f64] {
        x
    }
}

#[cfg(target_arch = "x86_64")]
mod v3 {
    use pulp::x86::V3;
    use pulp::{Simd as _, f64x4, u64x4};

    use super::{SHIFTER_BITS, Simd};

    impl Simd for V3 {
        type V = f64x4;
        const LANES: usize = 4;
        #[inline(always)]
        fn splat(self, x: f64) -> f64x4 {
            self.splat_f64s(x)
        }
        #[inline(always)]
        fn add(self, a: f64x4, b: f64x4) -> f64x4 {
            self.add_f64s(a, b)
        }
        #[inline(always)]
        fn sub(self, a: f64x4, b: f64x4) -> f64x4 {
            self.sub_f64s(a, b)
        }
        #[inline(always)]
        fn mul(self, a: f64x4, b: f64x4) -> f64x4 {
            self.mul_f64s(a, b)
        }
        #[inline(always)]
        fn div(self, a: f64x4, b: f64x4) -> f64x4 {
            self.div_f64s(a, b)
        }
        #[inline(always)]
        fn fma(self, a: f64x4, b: f64x4, c: f64x4) -> f64x4 {
            self.mul_add_f64s(a, b, c)
        }
        #[inline(always)]
        fn max(self, a: f64x4, b: f64x4) -> f64x4 {
            // Not `max_f64s`, whose NaN rule is the instruction's: spelled out.
            self.select_f64x4(self.cmp_gt_f64x4(a, b), a, b)
        }
        #[inline(always)]
        fn keep_from(self, x: f64x4, bound: f64, v: f64x4) -> f64x4 {
            let zero = self.splat_f64s(0.0);
            self.select_f64x4(self.cmp_ge_f64x4(x, self.splat_f64s(bound)), v, zero)
        }
        #[inline(always)]
        fn any_from(self, x: f64x4, bound: f64) -> bool {
            let ge = self.cmp_ge_f64x4(x, self.splat_f64s(bound));
            self.avx._mm256_movemask_pd(pulp::bytemuck::cast(ge)) != 0
        }
        #[inline(always)]
        fn pow2_from_shifted(self, t: f64x4) -> f64x4 {
            let bits: u64x4 = self.transmute_u64s_f64s(t);
            let n = self.sub_u64s(bits, self.splat_u64s(SHIFTER_BITS));
            let e = self.add_u64s(n, self.splat_u64s(1023));
            self.transmute_f64s_u64s(self.shl_const_u64x4::<52>(e))
        }
        #[inline(always)]
        fn sum(self, v: f64x4) -> f64 {
            (v.0 + v.1) + (v.2 + v.3)
        }
        #[inline(always)]
        fn sum4(self, v: [f64x4; 4]) -> [f64; 4] {
            use core::arch::x86_64::__m256d;
            let m = |x: f64x4| -> __m256d { pulp::bytemuck::cast(x) };
            // [a0+a1, b0+b1, a2+a3, b2+b3] and the same for c, d.
            let ab = self.avx._mm256_hadd_pd(m(v[0]), m(v[1]));
            let cd = self.avx._mm256_hadd_pd(m(v[2]), m(v[3]));
            let lo = self.avx._mm256_permute2f128_pd::<0x20>(ab, cd);
            let hi = self.avx._mm256_permute2f128_pd::<0x31>(ab, cd);
            let t: f64x4 = pulp::bytemuck::cast(self.avx._mm256_add_pd(lo, hi));
            [t.0, t.1, t.2, t.3]
        }
        #[inline(always)]
        fn max_lane(self, v: f64x4) -> f64 {
            let m = |acc: f64, x: f64| if x > acc { x } else { acc };
            m(m(m(m(f64::NEG_INFINITY, v.0), v.1), v.2), v.3)
        }
        #[inline(always)]
        fn vecs(self, x: &[f64]) -> &[f64x4] {
            match pulp::bytemuck::try_cast_slice(x) {
                Ok(v) => v,
                Err(_) => unreachable!("kernel buffers hold whole vectors"),
            }
        }
        #[inline(always)]
        fn vecs_mut(self, x: &mut [f64]) -> &mut [f64x4] {
            match pulp::bytemuck::try_cast_slice_mut(x) {
                Ok(v) => v,
                Err(_) => unreachable!("kernel buffers hold whole vectors"),
            }
        }
    }
}

/// A computation generic over the instruction set, run by [`dispatch`]. Its
/// `run` and everything it calls in the hot loops must be
/// `#[inline(always)]`, so that they are compiled with the chosen features.
pub trait SimdOp {
    /// What the computation returns.
    type Output;
    /// Runs it with the instruction set `s`.
    fn run<S: Simd>(self, s: S) -> Self::Output;
}

#[cfg(target_arch = "x86_64")]
struct WithV3<Op>(pulp::x86::V3, Op);

#[cfg(target_arch = "x86_64")]
impl<Op: SimdOp> pulp::NullaryFnOnce for WithV3<Op> {
    type Output = Op::Output;

    #[inline(always)]
    fn call(self) -> Self::Output {
        self.1.run(self.0)
    }
}

/// Runs `op` with AVX2 + FMA when the CPU has them, portably otherwise.
#[inline]
pub fn dispatch<Op: SimdOp>(op: Op) -> Op::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        return v3.vectorize(WithV3(v3, op));
    }
    op.run(Scalar)
}
