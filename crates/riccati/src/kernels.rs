//! Small dense kernels for the orders of LQR problems (n of a few to a few
//! dozen): a contiguous column-major matrix, products, LU with partial
//! pivoting and Cholesky factorisations that reuse their buffers, and the
//! element-wise helpers (symmetrisation, norms).
//!
//! Why not faer's own routines here: at n = 8 a faer product costs 50–130 ns of
//! which most is per-call dispatch, and its LU about 1.4 µs. These kernels
//! know the column length at compile time for the common orders (1…16, and
//! 18, 20, 24 for the 2n x 2n pencils; see `by_len!`), so each column update is a few unrolled vector instructions;
//! other orders take the same code with a run-time length. Nothing here
//! allocates after construction. Loops of many small kernels (the doubling)
//! run whole under one dispatch through [`Ctx`] / [`run_at_order`]. On the
//! AVX2 path multiply and add are fused (FMA), on the portable path not: each
//! CPU gives reproducible results, and the two paths agree within round-off
//! (test `dispatch_paths_agree`). The measurements are in docs/performance.md.

use std::sync::LazyLock;

use faer::{Mat, MatMut, MatRef};

/// The widest instruction set of this CPU that the kernels are compiled for
/// (AVX2 with FMA on x86-64 where present, else the portable baseline),
/// detected once.
static ARCH: LazyLock<pulp::Arch> = LazyLock::new(pulp::Arch::new);

#[cfg(test)]
thread_local! {
    /// Tests set this to run every kernel on this thread under pulp's
    /// portable scalar path (no FMA), to compare it with the dispatched one.
    pub(crate) static FORCE_PORTABLE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether the kernels compiled for `S` fuse multiply and add: on x86-64
/// pulp's AVX2 level (`V3`, which includes FMA); everywhere else not.
#[inline(always)]
fn fuses<S: pulp::Simd>() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::any::TypeId::of::<S>() == std::any::TypeId::of::<pulp::x86::V3>()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// How a kernel forms `c + a b`: fused (one rounding, an FMA instruction
/// where the instruction set has it) or separately (two roundings). The
/// choice is made once per instruction set, so each CPU gives reproducible
/// results; the two differ by round-off only (see the test
/// `dispatch_paths_agree` in lib's tests).
pub(crate) trait MulAdd: Copy {
    /// `c + a b`.
    fn mul_add(self, a: f64, b: f64, c: f64) -> f64;
}

/// `c + a b` with one rounding.
#[derive(Clone, Copy)]
pub(crate) struct Fused;

impl MulAdd for Fused {
    #[inline(always)]
    fn mul_add(self, a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// `c + a b` with two roundings.
#[derive(Clone, Copy)]
pub(crate) struct Separate;

impl MulAdd for Separate {
    #[inline(always)]
    fn mul_add(self, a: f64, b: f64, c: f64) -> f64 {
        c + a * b
    }
}

/// Defines `$name`, one non-inlined function per [`Len`] that runs the
/// always-inlined `$body` compiled for [`ARCH`]'s instruction set (through
/// pulp's `WithSimd`, whose `with_simd` is inlined into a function with the
/// target features enabled), with that set's [`MulAdd`].
macro_rules! simd_kernel {
    ($(#[$m:meta])* fn $name:ident<$lt:lifetime, L>(len $(, $arg:ident: $ty:ty)*) -> $ret:ty = $body:ident) => {
        $(#[$m])*
        #[inline(never)]
        fn $name<$lt, L: Len>(len: L $(, $arg: $ty)*) -> $ret {
            struct Op<$lt, L> {
                len: L,
                $($arg: $ty,)*
                _life: std::marker::PhantomData<&$lt ()>,
            }
            impl<$lt, L: Len> pulp::WithSimd for Op<$lt, L> {
                type Output = $ret;
                #[inline(always)]
                fn with_simd<S: pulp::Simd>(self, _simd: S) -> $ret {
                    let Self { len, $($arg,)* .. } = self;
                    if fuses::<S>() {
                        $body(len, Fused $(, $arg)*)
                    } else {
                        $body(len, Separate $(, $arg)*)
                    }
                }
            }
            let op = Op { len, $($arg,)* _life: std::marker::PhantomData };
            #[cfg(test)]
            if FORCE_PORTABLE.get() {
                return pulp::Simd::vectorize(pulp::Scalar::new(), op);
            }
            ARCH.dispatch(op)
        }
    };
}

/// A computation that runs whole under one dispatch (see [`run_dispatched`]):
/// `run` must be `#[inline(always)]` so that it is compiled for the
/// dispatched instruction set.
pub(crate) trait FmaOp {
    /// The result.
    type Output;
    /// Runs with the instruction set's [`MulAdd`].
    fn run<F: MulAdd>(self, fma: F) -> Self::Output;
}

/// Runs `op` compiled for [`ARCH`]'s instruction set, with its [`MulAdd`]:
/// one dispatch for a whole loop of small kernels.
pub(crate) fn run_dispatched<O: FmaOp>(op: O) -> O::Output {
    struct Wrap<O>(O);
    impl<O: FmaOp> pulp::WithSimd for Wrap<O> {
        type Output = O::Output;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _simd: S) -> O::Output {
            if fuses::<S>() {
                self.0.run(Fused)
            } else {
                self.0.run(Separate)
            }
        }
    }
    #[cfg(test)]
    if FORCE_PORTABLE.get() {
        return pulp::Simd::vectorize(pulp::Scalar::new(), Wrap(op));
    }
    ARCH.dispatch(Wrap(op))
}

/// The kernels at one order `len` and one instruction set's [`MulAdd`], for
/// loops that run whole under one dispatch ([`run_at_order`]): each call is
/// inlined, with every length known at compile time for the fixed orders.
#[derive(Clone, Copy)]
pub(crate) struct Ctx<L, F> {
    len: L,
    fma: F,
}

impl<L: Len, F: MulAdd> Ctx<L, F> {
    /// [`mm`] (`c` has `len` rows).
    #[inline(always)]
    pub(crate) fn mm(self, c: &mut Dense, a: &Dense, b: &Dense) {
        self.gemm(c, a, b, false, 1.0, false);
    }

    /// `c = a * bᵀ` (`c` has `len` rows).
    #[inline(always)]
    pub(crate) fn mm_nt(self, c: &mut Dense, a: &Dense, b: &Dense) {
        self.gemm(c, a, b, true, 1.0, false);
    }

    /// `c += alpha * a * bᵀ` (`c` has `len` rows).
    #[inline(always)]
    pub(crate) fn mm_nt_add(self, c: &mut Dense, a: &Dense, b: &Dense, alpha: f64) {
        self.gemm(c, a, b, true, alpha, true);
    }

    #[inline(always)]
    fn gemm(
        self,
        c: &mut Dense,
        a: &Dense,
        b: &Dense,
        b_transposed: bool,
        alpha: f64,
        accumulate: bool,
    ) {
        debug_assert_eq!(c.rows, self.len.get());
        let shape = GemmShape {
            inner: a.cols,
            cols: c.cols,
            b_transposed,
            alpha,
            accumulate,
        };
        gemm_kernel(self.len, self.fma, &mut c.data, &a.data, &b.data, shape);
    }

    /// [`Lu::factor`] (`a` is `len x len`).
    #[inline(always)]
    pub(crate) fn lu_factor(self, lu: &mut Lu, a: &Dense) -> Option<f64> {
        if a.rows != lu.n || a.cols != lu.n || lu.n != self.len.get() {
            return None;
        }
        lu.lu.copy_from_slice(&a.data);
        lu_factor(self.len, self.fma, &mut lu.lu, &mut lu.piv, &mut lu.col)
    }

    /// [`Lu::solve_rows_in_place`] (`xt` has `len` rows).
    #[inline(always)]
    pub(crate) fn lu_solve_rows(self, lu: &Lu, xt: &mut Dense) {
        debug_assert_eq!((xt.rows, xt.cols), (self.len.get(), lu.n));
        lu_solve_rows(self.len, self.fma, &lu.lu, &lu.piv, &mut xt.data);
    }
}

/// A computation over [`Ctx`]'s kernels (see [`run_at_order`]); `run` must
/// be `#[inline(always)]`.
pub(crate) trait CtxOp {
    /// The result.
    type Output;
    /// Runs with the kernels of one order and instruction set.
    fn run<L: Len, F: MulAdd>(self, ctx: Ctx<L, F>) -> Self::Output;
}

/// A column length: fixed at compile time ([`Fixed`]) or at run time ([`Dyn`]).
pub(crate) trait Len: Copy {
    /// Whether the length is known at compile time (then whole-column
    /// updates, which unroll fully, beat shorter run-time ones).
    const FIXED: bool;

    /// The length.
    fn get(self) -> usize;

    /// `c += Σ_k alpha b_k a_k` over the consecutive columns `a_k` of `a`
    /// (each of this length) and the scalars `b_k`; `c` has this length.
    fn axpy_columns<'b>(
        self,
        fma: impl MulAdd,
        c: &mut [f64],
        a: &[f64],
        b: impl Iterator<Item = &'b f64>,
        alpha: f64,
    );
}

/// A length known at compile time: loops over it unroll and vectorise fully.
#[derive(Clone, Copy)]
pub(crate) struct Fixed<const N: usize>;

impl<const N: usize> Len for Fixed<N> {
    const FIXED: bool = true;

    #[inline(always)]
    fn get(self) -> usize {
        N
    }

    /// The column is summed in a local array (registers), then added to `c`.
    #[inline(always)]
    fn axpy_columns<'b>(
        self,
        fma: impl MulAdd,
        c: &mut [f64],
        a: &[f64],
        b: impl Iterator<Item = &'b f64>,
        alpha: f64,
    ) {
        let mut acc = [0.0; N];
        let (a_cols, _) = a.as_chunks::<N>();
        for (ak, &bk) in a_cols.iter().zip(b) {
            let f = alpha * bk;
            for (x, y) in acc.iter_mut().zip(ak) {
                *x = fma.mul_add(*y, f, *x);
            }
        }
        for (x, y) in c.iter_mut().zip(acc) {
            *x += y;
        }
    }
}

/// A length known at run time only.
#[derive(Clone, Copy)]
pub(crate) struct Dyn(pub(crate) usize);

impl Len for Dyn {
    const FIXED: bool = false;

    #[inline(always)]
    fn get(self) -> usize {
        self.0
    }

    #[inline(always)]
    fn axpy_columns<'b>(
        self,
        fma: impl MulAdd,
        c: &mut [f64],
        a: &[f64],
        b: impl Iterator<Item = &'b f64>,
        alpha: f64,
    ) {
        if self.0 == 0 {
            return;
        }
        for (ak, &bk) in a.chunks_exact(self.0).zip(b) {
            let f = alpha * bk;
            for (x, y) in c.iter_mut().zip(ak) {
                *x = fma.mul_add(*y, f, *x);
            }
        }
    }
}

/// Runs `$body` with `$l` bound to a [`Len`] equal to `$n`: a [`Fixed`] for
/// 1…16, 18, 20 and 24, a [`Dyn`] otherwise (one monomorphised copy of
/// `$body` per order).
macro_rules! by_len {
    ($n:expr, |$l:ident| $body:expr) => {
        match $n {
            1 => {
                let $l = Fixed::<1>;
                $body
            }
            2 => {
                let $l = Fixed::<2>;
                $body
            }
            3 => {
                let $l = Fixed::<3>;
                $body
            }
            4 => {
                let $l = Fixed::<4>;
                $body
            }
            5 => {
                let $l = Fixed::<5>;
                $body
            }
            6 => {
                let $l = Fixed::<6>;
                $body
            }
            7 => {
                let $l = Fixed::<7>;
                $body
            }
            8 => {
                let $l = Fixed::<8>;
                $body
            }
            9 => {
                let $l = Fixed::<9>;
                $body
            }
            10 => {
                let $l = Fixed::<10>;
                $body
            }
            11 => {
                let $l = Fixed::<11>;
                $body
            }
            12 => {
                let $l = Fixed::<12>;
                $body
            }
            13 => {
                let $l = Fixed::<13>;
                $body
            }
            14 => {
                let $l = Fixed::<14>;
                $body
            }
            15 => {
                let $l = Fixed::<15>;
                $body
            }
            16 => {
                let $l = Fixed::<16>;
                $body
            }
            18 => {
                let $l = Fixed::<18>;
                $body
            }
            20 => {
                let $l = Fixed::<20>;
                $body
            }
            24 => {
                let $l = Fixed::<24>;
                $body
            }
            n => {
                let $l = Dyn(n);
                $body
            }
        }
    };
}

/// Runs `op` once under [`ARCH`]'s dispatch with the kernels of order `n`
/// (a [`Fixed`] length for the orders of `by_len!`).
pub(crate) fn run_at_order<O: CtxOp>(n: usize, op: O) -> O::Output {
    struct AtOrder<L, O>(L, O);
    impl<L: Len, O: CtxOp> FmaOp for AtOrder<L, O> {
        type Output = O::Output;
        #[inline(always)]
        fn run<F: MulAdd>(self, fma: F) -> O::Output {
            self.1.run(Ctx { len: self.0, fma })
        }
    }
    by_len!(n, |l| run_dispatched(AtOrder(l, op)))
}

/// A dense matrix stored column by column in one contiguous buffer: the
/// solvers' working type (faer's `Mat` at the crate's boundary only).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Dense {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl Dense {
    /// A `rows x cols` matrix of zeros.
    pub(crate) fn zeros(rows: usize, cols: usize) -> Self {
        Self {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    /// The `n x n` identity.
    pub(crate) fn identity(n: usize) -> Self {
        let mut m = Self::zeros(n, n);
        m.add_diag(1.0);
        m
    }

    /// A copy of a faer matrix (any strides).
    pub(crate) fn from_ref(m: MatRef<'_, f64>) -> Self {
        let mut d = Self::zeros(m.nrows(), m.ncols());
        d.copy_from_ref(m);
        d
    }

    /// A copy of `m`'s transpose.
    pub(crate) fn transpose_of(m: &Self) -> Self {
        let mut t = Self::zeros(m.cols, m.rows);
        t.set_transpose(m);
        t
    }

    /// Number of rows.
    #[inline]
    pub(crate) fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    #[inline]
    pub(crate) fn cols(&self) -> usize {
        self.cols
    }

    /// Entry `(i, j)`.
    #[inline]
    pub(crate) fn at(&self, i: usize, j: usize) -> f64 {
        self.data[i + j * self.rows]
    }

    /// Mutable entry `(i, j)`.
    #[inline]
    pub(crate) fn at_mut(&mut self, i: usize, j: usize) -> &mut f64 {
        &mut self.data[i + j * self.rows]
    }

    /// A faer view of the matrix (no copy).
    pub(crate) fn as_ref(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.data, self.rows, self.cols)
    }

    /// An owned faer copy.
    pub(crate) fn to_mat(&self) -> Mat<f64> {
        Mat::from_fn(self.rows, self.cols, |i, j| self.at(i, j))
    }

    /// Copies `src` (same shape).
    #[inline]
    pub(crate) fn copy_from(&mut self, src: &Self) {
        debug_assert_eq!((self.rows, self.cols), (src.rows, src.cols));
        self.data.copy_from_slice(&src.data);
    }

    /// Copies a faer matrix of the same shape (any strides).
    pub(crate) fn copy_from_ref(&mut self, m: MatRef<'_, f64>) {
        debug_assert_eq!((self.rows, self.cols), (m.nrows(), m.ncols()));
        let rows = self.rows.max(1);
        for (j, dst) in self.data.chunks_exact_mut(rows).enumerate() {
            let col = m.col(j);
            match col.try_as_col_major() {
                Some(c) => dst.copy_from_slice(c.as_slice()),
                None => {
                    for (i, x) in dst.iter_mut().enumerate() {
                        *x = col[i];
                    }
                }
            }
        }
    }

    /// Writes the matrix into a faer matrix of the same shape (any strides).
    pub(crate) fn write_to(&self, mut dst: MatMut<'_, f64>) {
        debug_assert_eq!((self.rows, self.cols), (dst.nrows(), dst.ncols()));
        let rows = self.rows.max(1);
        for (j, src) in self.data.chunks_exact(rows).enumerate() {
            match dst.as_mut().col_mut(j).try_as_col_major_mut() {
                Some(c) => c.as_slice_mut().copy_from_slice(src),
                None => {
                    for (i, x) in src.iter().enumerate() {
                        dst[(i, j)] = *x;
                    }
                }
            }
        }
    }

    /// Sets `self = srcᵀ` (`self` has `src`'s transposed shape).
    pub(crate) fn set_transpose(&mut self, src: &Self) {
        debug_assert_eq!((self.rows, self.cols), (src.cols, src.rows));
        let rows = self.rows.max(1);
        for (j, dst) in self.data.chunks_exact_mut(rows).enumerate() {
            for (i, x) in dst.iter_mut().enumerate() {
                *x = src.data[j + i * src.rows];
            }
        }
    }

    /// Fills with `v`.
    pub(crate) fn fill(&mut self, v: f64) {
        self.data.fill(v);
    }

    /// Adds `v` to the diagonal.
    pub(crate) fn add_diag(&mut self, v: f64) {
        let n = self.rows.min(self.cols);
        for i in 0..n {
            self.data[i + i * self.rows] += v;
        }
    }

    /// `self *= s`.
    pub(crate) fn scale(&mut self, s: f64) {
        for x in &mut self.data {
            *x *= s;
        }
    }

    /// `self += alpha * other` (same shape).
    #[inline]
    pub(crate) fn add_scaled(&mut self, other: &Self, alpha: f64) {
        debug_assert_eq!((self.rows, self.cols), (other.rows, other.cols));
        for (x, y) in self.data.iter_mut().zip(&other.data) {
            *x += alpha * y;
        }
    }

    /// Replaces a square matrix by its symmetric part `(M + Mᵀ) / 2`.
    pub(crate) fn symmetrize(&mut self) {
        let n = self.rows.min(self.cols);
        let r = self.rows;
        for j in 0..n {
            for i in (j + 1)..n {
                let v = 0.5 * (self.data[i + j * r] + self.data[j + i * r]);
                self.data[i + j * r] = v;
                self.data[j + i * r] = v;
            }
        }
    }

    /// Largest absolute entry: 0 when empty, NaN if any entry is NaN, so
    /// `max_abs().is_finite()` also says whether every entry is finite.
    pub(crate) fn max_abs(&self) -> f64 {
        max_abs_slice(&self.data)
    }

    /// Frobenius norm (scaled when the entries are huge or tiny).
    pub(crate) fn fro(&self) -> f64 {
        let s = self.max_abs();
        if !(s.is_finite() && s > 0.0) {
            return s;
        }
        if (1e-140..=1e140).contains(&s) {
            self.data.iter().map(|x| x * x).sum::<f64>().sqrt()
        } else {
            let inv = 1.0 / s;
            s * self
                .data
                .iter()
                .map(|x| (x * inv) * (x * inv))
                .sum::<f64>()
                .sqrt()
        }
    }

    /// Whether every entry is finite.
    pub(crate) fn all_finite(&self) -> bool {
        self.max_abs().is_finite()
    }
}

/// Largest absolute entry of a slice, NaN if any entry is NaN; four lanes
/// of compare-and-select, which the compiler vectorises.
fn max_abs_slice(data: &[f64]) -> f64 {
    let mut m = [0.0_f64; 4];
    let mut nan = [false; 4];
    let (chunks, rest) = data.as_chunks::<4>();
    for c in chunks {
        for i in 0..4 {
            let v = c[i].abs();
            nan[i] |= v.is_nan();
            m[i] = if v > m[i] { v } else { m[i] };
        }
    }
    let mut r = m[0].max(m[1]).max(m[2].max(m[3]));
    let mut any_nan = nan.iter().any(|b| *b);
    for x in rest {
        any_nan |= x.is_nan();
        r = r.max(x.abs());
    }
    if any_nan { f64::NAN } else { r }
}

/// `c (r x cols) = / += alpha * a (r x inner) * op(b)`, op(b) = `b` or `bᵀ`:
/// each column of `c` is a sum of `inner` scaled columns of `a`. No index in
/// the loops can fail, so the compiler keeps each column of `c` in registers
/// while it accumulates (a bounds check would force it back to memory).
#[inline(always)]
fn gemm_kernel<L: Len>(
    len: L,
    fma: impl MulAdd,
    c: &mut [f64],
    a: &[f64],
    b: &[f64],
    shape: GemmShape,
) {
    let r = len.get();
    let GemmShape {
        inner,
        cols,
        b_transposed,
        alpha,
        accumulate,
    } = shape;
    if r == 0 || cols == 0 {
        return;
    }
    if !accumulate {
        c.fill(0.0);
    }
    if inner == 0 {
        return;
    }
    if b_transposed {
        // b is cols x inner: b[j, k] = b[j + k cols].
        for (j, cj) in c.chunks_exact_mut(r).enumerate() {
            len.axpy_columns(fma, cj, a, b.iter().skip(j).step_by(cols), alpha);
        }
    } else {
        for (cj, bj) in c.chunks_exact_mut(r).zip(b.chunks_exact(inner)) {
            len.axpy_columns(fma, cj, a, bj.iter(), alpha);
        }
    }
}

simd_kernel!(
    /// [`gemm_kernel`] under the detected instruction set.
    fn gemm_at<'a, L>(len, c: &'a mut [f64], a: &'a [f64], b: &'a [f64], shape: GemmShape) -> () = gemm_kernel
);

/// The scalars of one product (see [`gemm_kernel`]).
#[derive(Clone, Copy)]
struct GemmShape {
    inner: usize,
    cols: usize,
    b_transposed: bool,
    alpha: f64,
    accumulate: bool,
}

fn gemm(c: &mut Dense, a: &Dense, b: &Dense, b_transposed: bool, alpha: f64, accumulate: bool) {
    let (bk, bc) = if b_transposed {
        (b.cols, b.rows)
    } else {
        (b.rows, b.cols)
    };
    debug_assert_eq!(a.cols, bk);
    debug_assert_eq!((c.rows, c.cols), (a.rows, bc));
    let shape = GemmShape {
        inner: a.cols,
        cols: c.cols,
        b_transposed,
        alpha,
        accumulate,
    };
    by_len!(c.rows, |l| gemm_at(l, &mut c.data, &a.data, &b.data, shape));
}

/// `c = a * b`.
#[inline]
pub(crate) fn mm(c: &mut Dense, a: &Dense, b: &Dense) {
    gemm(c, a, b, false, 1.0, false);
}

/// `c += alpha * a * b`.
#[inline]
pub(crate) fn mm_add(c: &mut Dense, a: &Dense, b: &Dense, alpha: f64) {
    gemm(c, a, b, false, alpha, true);
}

/// `c = a * bᵀ` (tests; the solvers use [`Ctx::mm_nt`], the same kernel).
#[cfg(test)]
pub(crate) fn mm_nt(c: &mut Dense, a: &Dense, b: &Dense) {
    gemm(c, a, b, true, 1.0, false);
}

/// `c += alpha * a * bᵀ` (tests; see [`Ctx::mm_nt_add`]).
#[cfg(test)]
pub(crate) fn mm_nt_add(c: &mut Dense, a: &Dense, b: &Dense, alpha: f64) {
    gemm(c, a, b, true, alpha, true);
}

/// Reusable LU factorisation with partial pivoting of an `n x n` matrix.
pub(crate) struct Lu {
    n: usize,
    lu: Vec<f64>,
    piv: Vec<usize>,
    /// One column of multipliers (zero above the pivot row).
    col: Vec<f64>,
}

impl Lu {
    /// Workspace for `n x n` matrices (any number of right-hand sides).
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            lu: vec![0.0; n * n],
            piv: vec![0; n],
            col: vec![0.0; n],
        }
    }

    /// Factors `a` (`n x n`). Returns the ratio of the smallest to the largest
    /// pivot magnitude (a cheap singularity indicator), or `None` when a pivot
    /// is zero or not finite.
    pub(crate) fn factor(&mut self, a: &Dense) -> Option<f64> {
        if a.rows != self.n || a.cols != self.n {
            return None;
        }
        self.lu.copy_from_slice(&a.data);
        by_len!(self.n, |l| lu_factor_at(
            l,
            &mut self.lu,
            &mut self.piv,
            &mut self.col
        ))
    }

    /// Natural log of |det| of the last factored matrix.
    pub(crate) fn log_abs_det(&self) -> f64 {
        (0..self.n)
            .map(|k| self.lu[k + k * self.n].abs().ln())
            .sum()
    }

    /// `rhs = A⁻¹ rhs` with the last factored `A` (`rhs` has n rows).
    pub(crate) fn solve_in_place(&self, rhs: &mut Dense) {
        debug_assert_eq!(rhs.rows, self.n);
        by_len!(self.n, |l| lu_solve_at(
            l,
            &self.lu,
            &self.piv,
            &mut rhs.data
        ));
    }

    /// `xt = (A⁻¹ X)ᵀ` from `xt = Xᵀ` (`xt` has n columns, one per row of
    /// X): the substitutions run over whole columns of `xt`, so each step is
    /// one vectorised update of all right-hand sides at once (the same
    /// operations in the same order as [`Self::solve_in_place`]).
    pub(crate) fn solve_rows_in_place(&self, xt: &mut Dense) {
        debug_assert_eq!(xt.cols, self.n);
        by_len!(xt.rows, |l| lu_solve_rows_at(
            l,
            &self.lu,
            &self.piv,
            &mut xt.data
        ));
    }

    /// `xt = (A⁻ᵀ X)ᵀ = Xᵀ A⁻¹` from `xt = Xᵀ` (`xt` has n columns): as
    /// [`Self::solve_rows_in_place`], for the transposed system.
    pub(crate) fn solve_transpose_rows_in_place(&self, xt: &mut Dense) {
        debug_assert_eq!(xt.cols, self.n);
        by_len!(xt.rows, |l| lu_solve_transpose_rows_at(
            l,
            &self.lu,
            &self.piv,
            &mut xt.data
        ));
    }

    /// `rhs = A⁻ᵀ rhs` with the last factored `A` (`rhs` has n rows).
    pub(crate) fn solve_transpose_in_place(&self, rhs: &mut Dense) {
        debug_assert_eq!(rhs.rows, self.n);
        by_len!(self.n, |l| lu_solve_transpose_at(
            l,
            &self.lu,
            &self.piv,
            &mut rhs.data
        ));
    }
}

simd_kernel!(
    fn lu_factor_at<'a, L>(len, lu: &'a mut [f64], piv: &'a mut [usize], col: &'a mut [f64]) -> Option<f64> =
        lu_factor
);
simd_kernel!(
    fn lu_solve_at<'a, L>(len, lu: &'a [f64], piv: &'a [usize], rhs: &'a mut [f64]) -> () = lu_solve
);
simd_kernel!(
    fn lu_solve_transpose_at<'a, L>(len, lu: &'a [f64], piv: &'a [usize], rhs: &'a mut [f64]) -> () =
        lu_solve_transpose
);
simd_kernel!(
    fn lu_solve_rows_at<'a, L>(len, lu: &'a [f64], piv: &'a [usize], xt: &'a mut [f64]) -> () =
        lu_solve_rows
);
simd_kernel!(
    fn lu_solve_transpose_rows_at<'a, L>(len, lu: &'a [f64], piv: &'a [usize], xt: &'a mut [f64]) -> () =
        lu_solve_transpose_rows
);
simd_kernel!(fn chol_factor_at<'a, L>(len, l: &'a mut [f64]) -> bool = chol_factor);
simd_kernel!(
    fn chol_solve_all_at<'a, L>(len, l: &'a [f64], rhs: &'a mut [f64]) -> () = chol_solve_all
);

#[inline(always)]
fn lu_factor<L: Len>(
    len: L,
    fma: impl MulAdd,
    lu: &mut [f64],
    piv: &mut [usize],
    col: &mut [f64],
) -> Option<f64> {
    let n = len.get();
    let (lu, piv, col) = (&mut lu[..n * n], &mut piv[..n], &mut col[..n]);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for k in 0..n {
        let (mut p, mut best) = (k, -1.0);
        for (i, v) in lu[k * n..(k + 1) * n].iter().enumerate().skip(k) {
            if v.abs() > best {
                best = v.abs();
                p = i;
            }
        }
        if !(best.is_finite() && best > 0.0) {
            return None;
        }
        piv[k] = p;
        if p != k {
            for col in lu.chunks_exact_mut(n) {
                col.swap(k, p);
            }
        }
        let (left, right) = lu.split_at_mut((k + 1) * n);
        let lcol = &mut left[k * n..];
        let inv = 1.0 / lcol[k];
        for x in &mut lcol[k + 1..] {
            *x *= inv;
        }
        lo = lo.min(best);
        hi = hi.max(best);
        let lcol = &lcol[k + 1..];
        if L::FIXED {
            // Whole columns against multipliers that are zero in rows <= k
            // (those rows stay exactly as they are: x - 0 f = x).
            let (upper, lower) = col.split_at_mut(k + 1);
            upper.fill(0.0);
            lower.copy_from_slice(lcol);
            for rcol in right.chunks_exact_mut(n) {
                let f = rcol[k];
                axpy(len, fma, rcol, col, -f);
            }
        } else {
            for rcol in right.chunks_exact_mut(n) {
                let f = rcol[k];
                for (x, l) in rcol[k + 1..].iter_mut().zip(lcol) {
                    *x = fma.mul_add(-l, f, *x);
                }
            }
        }
    }
    if n == 0 { Some(1.0) } else { Some(lo / hi) }
}

#[inline(always)]
fn lu_solve<L: Len>(len: L, fma: impl MulAdd, lu: &[f64], piv: &[usize], rhs: &mut [f64]) {
    let n = len.get();
    if n == 0 {
        return;
    }
    let (lu, piv) = (&lu[..n * n], &piv[..n]);
    for x in rhs.chunks_exact_mut(n) {
        for (k, &p) in piv.iter().enumerate().take(n) {
            x.swap(k, p);
        }
        for k in 0..n {
            let xk = x[k];
            let lcol = &lu[k * n + k + 1..(k + 1) * n];
            for (xi, l) in x[k + 1..].iter_mut().zip(lcol) {
                *xi = fma.mul_add(-l, xk, *xi);
            }
        }
        for k in (0..n).rev() {
            x[k] *= 1.0 / lu[k + k * n];
            let xk = x[k];
            let ucol = &lu[k * n..k * n + k];
            for (xi, u) in x[..k].iter_mut().zip(ucol) {
                *xi = fma.mul_add(-u, xk, *xi);
            }
        }
    }
}

/// `xt` holds `Xᵀ` (p x n, p = `len`): column i is row i of X.
#[inline(always)]
fn lu_solve_rows<L: Len>(len: L, fma: impl MulAdd, lu: &[f64], piv: &[usize], xt: &mut [f64]) {
    let p = len.get();
    let n = piv.len();
    if p == 0 || n == 0 {
        return;
    }
    let lu = &lu[..n * n];
    let xt = &mut xt[..n * p];
    for (k, &pk) in piv.iter().enumerate() {
        if pk != k {
            let (lo, hi) = xt.split_at_mut(pk * p);
            lo[k * p..(k + 1) * p].swap_with_slice(&mut hi[..p]);
        }
    }
    // Forward, unit lower: row_i -= L[i, k] row_k for i > k.
    for k in 0..n {
        let (head, tail) = xt.split_at_mut((k + 1) * p);
        let rk = &head[k * p..];
        let lcol = &lu[k * n + k + 1..(k + 1) * n];
        for (ri, &l) in tail.chunks_exact_mut(p).zip(lcol) {
            axpy(len, fma, ri, rk, -l);
        }
    }
    // Backward, upper: row_k /= U[k, k]; row_i -= U[i, k] row_k for i < k.
    for k in (0..n).rev() {
        let (head, tail) = xt.split_at_mut(k * p);
        let rk = &mut tail[..p];
        let inv = 1.0 / lu[k + k * n];
        for x in rk.iter_mut() {
            *x *= inv;
        }
        let ucol = &lu[k * n..k * n + k];
        for (ri, &u) in head.chunks_exact_mut(p).zip(ucol) {
            axpy(len, fma, ri, rk, -u);
        }
    }
}

/// `xt` holds `Xᵀ` (p x n, p = `len`) and becomes `(A⁻ᵀ X)ᵀ = Xᵀ A⁻¹`:
/// `Aᵀ = Uᵀ Lᵀ P`, each substitution step one update of whole columns of `xt`.
#[inline(always)]
fn lu_solve_transpose_rows<L: Len>(
    len: L,
    fma: impl MulAdd,
    lu: &[f64],
    piv: &[usize],
    xt: &mut [f64],
) {
    let p = len.get();
    let n = piv.len();
    if p == 0 || n == 0 {
        return;
    }
    let lu = &lu[..n * n];
    let xt = &mut xt[..n * p];
    // Forward, Uᵀ lower: row_k /= U[k, k]; row_j -= U[k, j] row_k for j > k.
    for k in 0..n {
        let (head, tail) = xt.split_at_mut((k + 1) * p);
        let rk = &mut head[k * p..];
        let inv = 1.0 / lu[k + k * n];
        for x in rk.iter_mut() {
            *x *= inv;
        }
        let urow = lu[(k + 1) * n..].iter().skip(k).step_by(n);
        for (rj, &u) in tail.chunks_exact_mut(p).zip(urow) {
            axpy(len, fma, rj, rk, -u);
        }
    }
    // Backward, Lᵀ unit upper: row_j -= L[k, j] row_k for j < k.
    for k in (0..n).rev() {
        let (head, tail) = xt.split_at_mut(k * p);
        let rk = &tail[..p];
        let lrow = lu.iter().skip(k).step_by(n);
        for (rj, &l) in head.chunks_exact_mut(p).zip(lrow) {
            axpy(len, fma, rj, rk, -l);
        }
    }
    // Pᵀ: the row interchanges in reverse order.
    for k in (0..n).rev() {
        let pk = piv[k];
        if pk != k {
            let (lo, hi) = xt.split_at_mut(pk * p);
            lo[k * p..(k + 1) * p].swap_with_slice(&mut hi[..p]);
        }
    }
}

/// `y += alpha x` over `len` entries.
#[inline(always)]
fn axpy<L: Len>(len: L, fma: impl MulAdd, y: &mut [f64], x: &[f64], alpha: f64) {
    let n = len.get();
    for (yi, xi) in y[..n].iter_mut().zip(&x[..n]) {
        *yi = fma.mul_add(*xi, alpha, *yi);
    }
}

#[inline(always)]
fn lu_solve_transpose<L: Len>(
    len: L,
    fma: impl MulAdd,
    lu: &[f64],
    piv: &[usize],
    rhs: &mut [f64],
) {
    let n = len.get();
    if n == 0 {
        return;
    }
    let (lu, piv) = (&lu[..n * n], &piv[..n]);
    for x in rhs.chunks_exact_mut(n) {
        // Uᵀ y = b
        for k in 0..n {
            let ucol = &lu[k * n..k * n + k];
            let s = dot(fma, &x[..k], ucol);
            x[k] = (x[k] - s) / lu[k + k * n];
        }
        // Lᵀ z = y
        for k in (0..n).rev() {
            let lcol = &lu[k * n + k + 1..(k + 1) * n];
            let s = dot(fma, &x[k + 1..], lcol);
            x[k] -= s;
        }
        for k in (0..n).rev() {
            x.swap(k, piv[k]);
        }
    }
}

/// `Σ x_i y_i`, summed in order.
#[inline(always)]
fn dot(fma: impl MulAdd, x: &[f64], y: &[f64]) -> f64 {
    x.iter()
        .zip(y)
        .fold(0.0, |s, (xi, yi)| fma.mul_add(*yi, *xi, s))
}

/// Reusable Cholesky factorisation `A = L Lᵀ` of a symmetric positive
/// definite matrix (hand-written, for small orders).
pub(crate) struct Chol {
    n: usize,
    l: Vec<f64>,
    col: Vec<f64>,
}

impl Chol {
    /// Workspace for `n x n` matrices.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            l: vec![0.0; n * n],
            col: vec![0.0; n],
        }
    }

    /// Factors `a` (reads its lower triangle). `false` when `a` is not
    /// numerically positive definite (or not `n x n`).
    pub(crate) fn factor(&mut self, a: MatRef<'_, f64>) -> bool {
        self.factor_shifted(a, 0.0)
    }

    /// Factors `a + shift I`.
    pub(crate) fn factor_shifted(&mut self, a: MatRef<'_, f64>, shift: f64) -> bool {
        let n = self.n;
        if a.nrows() != n || a.ncols() != n {
            return false;
        }
        for j in 0..n {
            let dst = &mut self.l[j * n + j..(j + 1) * n];
            match a.col(j).try_as_col_major() {
                Some(c) => dst.copy_from_slice(&c.as_slice()[j..]),
                None => {
                    for (i, x) in dst.iter_mut().enumerate() {
                        *x = a[(j + i, j)];
                    }
                }
            }
            self.l[j + j * n] += shift;
        }
        by_len!(n, |len| chol_factor_at(len, &mut self.l))
    }

    /// `rhs = A⁻¹ rhs` with the last factored `A` (any strides).
    pub(crate) fn solve_in_place(&mut self, mut rhs: MatMut<'_, f64>) {
        let n = self.n;
        for c in 0..rhs.ncols() {
            if let Some(x) = rhs.as_mut().col_mut(c).try_as_col_major_mut() {
                by_len!(n, |len| chol_solve_all_at(len, &self.l, x.as_slice_mut()));
            } else {
                for (i, xi) in self.col.iter_mut().enumerate() {
                    *xi = rhs[(i, c)];
                }
                by_len!(n, |len| chol_solve_all_at(len, &self.l, &mut self.col));
                for (i, xi) in self.col.iter().enumerate() {
                    rhs[(i, c)] = *xi;
                }
            }
        }
    }

    /// `rhs = A⁻¹ rhs` for a [`Dense`] right-hand side.
    pub(crate) fn solve_dense(&self, rhs: &mut Dense) {
        debug_assert_eq!(rhs.rows, self.n);
        let n = self.n;
        if n == 0 {
            return;
        }
        by_len!(n, |len| chol_solve_all_at(len, &self.l, &mut rhs.data));
    }
}

#[inline(always)]
pub(crate) fn chol_factor<L: Len>(len: L, fma: impl MulAdd, l: &mut [f64]) -> bool {
    let n = len.get();
    let l = &mut l[..n * n];
    // Left-looking, column by column.
    for j in 0..n {
        let (done, rest) = l.split_at_mut(j * n);
        let lj = &mut rest[..n];
        for kcol in done.chunks_exact(n) {
            let f = kcol[j];
            if f != 0.0 {
                for (x, y) in lj[j..].iter_mut().zip(&kcol[j..]) {
                    *x = fma.mul_add(-y, f, *x);
                }
            }
        }
        let d = lj[j];
        if !(d.is_finite() && d > 0.0) {
            return false;
        }
        let inv = 1.0 / d.sqrt();
        for x in &mut lj[j..] {
            *x *= inv;
        }
    }
    true
}

/// [`chol_solve`] on each column of `rhs` (n rows).
#[inline(always)]
fn chol_solve_all<L: Len>(len: L, fma: impl MulAdd, l: &[f64], rhs: &mut [f64]) {
    let n = len.get();
    if n == 0 {
        return;
    }
    for x in rhs.chunks_exact_mut(n) {
        chol_solve(len, fma, l, x);
    }
}

#[inline(always)]
pub(crate) fn chol_solve<L: Len>(len: L, fma: impl MulAdd, l: &[f64], x: &mut [f64]) {
    let n = len.get();
    let (l, x) = (&l[..n * n], &mut x[..n]);
    for k in 0..n {
        x[k] /= l[k + k * n];
        let xk = x[k];
        for (xi, lik) in x[k + 1..].iter_mut().zip(&l[k * n + k + 1..(k + 1) * n]) {
            *xi = fma.mul_add(-lik, xk, *xi);
        }
    }
    for k in (0..n).rev() {
        let lcol = &l[k * n + k + 1..(k + 1) * n];
        let s = dot(fma, &x[k + 1..], lcol);
        x[k] = (x[k] - s) / l[k + k * n];
    }
}

/// Replaces a square faer matrix by its symmetric part `(M + Mᵀ) / 2`.
pub(crate) fn symmetrize(mut m: MatMut<'_, f64>) {
    let n = m.nrows().min(m.ncols());
    for j in 0..n {
        for i in (j + 1)..n {
            let v = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
}

/// Largest absolute entry of a faer matrix (0 when empty, NaN if any is NaN).
pub(crate) fn max_abs(m: MatRef<'_, f64>) -> f64 {
    if let Some(c) = m.try_as_col_major() {
        return (0..m.ncols())
            .map(|j| max_abs_slice(c.col(j).as_slice()))
            .fold(0.0, |acc, v| {
                if v.is_nan() || acc.is_nan() {
                    f64::NAN
                } else {
                    acc.max(v)
                }
            });
    }
    let mut r = 0.0_f64;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let v = m[(i, j)].abs();
            if v.is_nan() {
                return f64::NAN;
            }
            r = r.max(v);
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    fn dense(m: &Mat<f64>) -> Dense {
        Dense::from_ref(m.as_ref())
    }

    #[test]
    fn products_match_faer_at_fixed_and_runtime_orders() {
        for (r, k, c) in [(3, 5, 2), (8, 8, 8), (12, 6, 12), (17, 9, 4), (20, 20, 20)] {
            let a = Mat::<f64>::from_fn(r, k, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
            let b = Mat::<f64>::from_fn(k, c, |i, j| ((i * 5 + j * 2) % 7) as f64 * 0.5 - 1.0);
            let bt = b.transpose().to_owned();
            let want = &a * &b;
            let mut got = Dense::zeros(r, c);
            mm(&mut got, &dense(&a), &dense(&b));
            assert!((got.to_mat() - &want).norm_max() < 1e-12);
            mm_nt(&mut got, &dense(&a), &dense(&bt));
            assert!((got.to_mat() - &want).norm_max() < 1e-12);
            mm_add(&mut got, &dense(&a), &dense(&b), -2.0);
            assert!((got.to_mat() + &want).norm_max() < 1e-12);
            mm_nt_add(&mut got, &dense(&a), &dense(&bt), 1.0);
            assert!(got.to_mat().norm_max() < 1e-12);
        }
    }

    #[test]
    fn lu_solves_and_detects_singular() {
        for n in [3usize, 8, 12, 19, 24] {
            let a = Mat::<f64>::from_fn(n, n, |i, j| {
                if i == j {
                    4.0 + i as f64
                } else {
                    ((i * 3 + j * 5) % 7) as f64 - 3.0
                }
            });
            let mut lu = Lu::new(n);
            assert!(lu.factor(&dense(&a)).is_some());
            let b = Mat::<f64>::from_fn(n, 2, |i, j| i as f64 - j as f64 * 2.0);
            let mut x = dense(&b);
            lu.solve_in_place(&mut x);
            assert!((&a * x.to_mat() - &b).norm_max() < 1e-12);
            let mut xt = Dense::transpose_of(&dense(&b));
            lu.solve_rows_in_place(&mut xt);
            assert_eq!(Dense::transpose_of(&xt), x);
            let mut y = dense(&b);
            lu.solve_transpose_in_place(&mut y);
            assert!((a.transpose() * y.to_mat() - &b).norm_max() < 1e-12);
            let mut yt = Dense::transpose_of(&dense(&b));
            lu.solve_transpose_rows_in_place(&mut yt);
            assert!((Dense::transpose_of(&yt).to_mat() - y.to_mat()).norm_max() < 1e-12);
            let det = a.determinant().abs().ln();
            assert!((lu.log_abs_det() - det).abs() < 1e-10);
        }
        let s = mat![[1.0, 2.0], [2.0, 4.0]];
        let mut lu2 = Lu::new(2);
        assert!(lu2.factor(&dense(&s)).is_none());
    }

    #[test]
    fn chol_solves_and_rejects_indefinite() {
        let a = mat![[4.0, 1.0], [1.0, 3.0]];
        let mut c = Chol::new(2);
        assert!(c.factor(a.as_ref()));
        let b = mat![[1.0], [2.0]];
        let mut x = b.clone();
        c.solve_in_place(x.as_mut());
        assert!((&a * &x - &b).norm_max() < 1e-14);
        let mut xd = dense(&b);
        c.solve_dense(&mut xd);
        assert!((xd.to_mat() - &x).norm_max() < 1e-15);
        // A non-contiguous right-hand side (a transposed view).
        let mut bt = b.transpose().to_owned();
        c.solve_in_place(bt.as_mut().transpose_mut());
        assert!((bt.transpose() - &x).norm_max() < 1e-15);
        let bad = mat![[1.0, 2.0], [2.0, 1.0]];
        assert!(!c.factor(bad.as_ref()));
        assert!(c.factor_shifted(mat![[0.0, 0.0], [0.0, 1.0]].as_ref(), 1e-10));
    }

    /// Runs `f` with every kernel on the portable path (separate multiply and
    /// add), then on the dispatched one (fused where the CPU has FMA).
    fn on_both_paths<T>(f: impl Fn() -> T) -> (T, T) {
        FORCE_PORTABLE.set(true);
        let portable = f();
        FORCE_PORTABLE.set(false);
        (portable, f())
    }

    fn rel_diff(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
        (a - b).norm_max() / a.norm_max().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn dispatch_paths_agree() {
        use crate::double_integrator::{continuous, discrete};
        for d in [2usize, 4, 6] {
            let q = Mat::<f64>::from_fn(2 * d, 2 * d, |i, j| {
                if i == j {
                    2.0 + i as f64 * 0.1
                } else if i < d && j < d {
                    0.3
                } else {
                    0.0
                }
            });
            let r = Mat::<f64>::identity(d, d) * 0.01;
            let (a, b) = continuous(d);
            let (c0, c1) = on_both_paths(|| {
                crate::solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap()
            });
            assert!(
                rel_diff(c0.p.as_ref(), c1.p.as_ref()) < 1e-12,
                "CARE d = {d}"
            );
            assert!(
                rel_diff(c0.k.as_ref(), c1.k.as_ref()) < 1e-12,
                "CARE d = {d}"
            );
            let (ad, bd) = discrete(d, 0.01).unwrap();
            let (d0, d1) = on_both_paths(|| {
                crate::solve_dare(ad.as_ref(), bd.as_ref(), q.as_ref(), r.as_ref()).unwrap()
            });
            assert!(
                rel_diff(d0.p.as_ref(), d1.p.as_ref()) < 1e-12,
                "DARE d = {d}"
            );
            assert!(
                rel_diff(d0.k.as_ref(), d1.k.as_ref()) < 1e-12,
                "DARE d = {d}"
            );
            let qs: Vec<Mat<f64>> = (0..300)
                .map(|t| &q * (1.0 + (t as f64 * 0.1).sin() * 0.5))
                .collect();
            let (f0, f1) = on_both_paths(|| {
                crate::finite_discrete(ad.as_ref(), bd.as_ref(), r.as_ref(), &qs, None).unwrap()
            });
            for (p0, p1) in f0.p_seq().zip(f1.p_seq()) {
                assert!(rel_diff(p0, p1) < 1e-12, "finite d = {d}");
            }
            for (k0, k1) in f0.k_seq().zip(f1.k_seq()) {
                assert!(rel_diff(k0, k1) < 1e-12, "finite d = {d}");
            }
        }
    }

    #[test]
    fn dense_helpers() {
        let m = mat![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        let d = dense(&m);
        assert_eq!(d.to_mat(), m);
        let t = Dense::transpose_of(&d);
        assert_eq!(t.to_mat(), m.transpose().to_owned());
        assert!((d.fro() - m.norm_l2()).abs() < 1e-14);
        let big = Dense::from_ref((&m * 1e200).as_ref());
        assert!((big.fro() / 1e200 - m.norm_l2()).abs() < 1e-13);
        let mut nan = d.clone();
        *nan.at_mut(1, 2) = f64::NAN;
        assert!(nan.max_abs().is_nan() && !nan.all_finite());
        let mut out = Mat::<f64>::zeros(3, 2);
        t.write_to(out.as_mut());
        assert_eq!(out, m.transpose().to_owned());
        let mut s = Dense::from_ref(mat![[1.0, 2.0], [4.0, 1.0]].as_ref());
        s.symmetrize();
        assert_eq!(s.at(0, 1), 3.0);
        assert_eq!(s.at(1, 0), 3.0);
    }
}
