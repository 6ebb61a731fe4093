//! Run-time choice of the instruction set for the hot loops.
//!
//! The kernels are plain Rust over fixed-size lane arrays, written so that
//! the compiler vectorises them; [`dispatch`] compiles and runs them with
//! AVX2 and FMA enabled when the CPU has them (x86-64 v3, detected once and
//! cached), and with the portable baseline otherwise. No `-C target-cpu` is
//! needed. The choice depends only on the CPU, never on the thread, so
//! results stay the same whatever the number of threads.

/// How `a * b + c` is evaluated: fused (one rounding) where the CPU has FMA,
/// a multiply then an add otherwise.
pub(crate) trait Arith {
    /// `a * b + c`.
    fn fma(a: f64, b: f64, c: f64) -> f64;
}

/// One rounding, for CPUs with FMA (only ever run with FMA enabled).
pub(crate) struct Fused;

impl Arith for Fused {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// Two roundings: the portable path.
pub(crate) struct Plain;

impl Arith for Plain {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// A computation generic over the arithmetic, run by [`dispatch`]. Its
/// `run` and everything it calls in the hot loops must be
/// `#[inline(always)]`, so that they are compiled with the chosen features.
pub(crate) trait ArithOp {
    /// What the computation returns.
    type Output;
    /// Runs it with arithmetic `A`.
    fn run<A: Arith>(self) -> Self::Output;
}

#[cfg(target_arch = "x86_64")]
struct WithFma<Op>(Op);

#[cfg(target_arch = "x86_64")]
impl<Op: ArithOp> pulp::NullaryFnOnce for WithFma<Op> {
    type Output = Op::Output;

    #[inline(always)]
    fn call(self) -> Self::Output {
        self.0.run::<Fused>()
    }
}

/// Runs `op` with AVX2 + FMA when the CPU has them, portably otherwise.
#[inline]
pub(crate) fn dispatch<Op: ArithOp>(op: Op) -> Op::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        return v3.vectorize(WithFma(op));
    }
    op.run::<Plain>()
}
