//! The discrete backward recursion of [`crate::finite_discrete`] for orders
//! known at compile time: the common `(n, m)` pairs (the double integrators
//! of dimension 1…4 and 6, n = 2m) run the whole horizon under one run-time
//! dispatch, every matrix an array on the stack and every product fully
//! unrolled. Same operations in the same order as the general step
//! (`finite::DiscreteStep`), so both give the same results.

use faer::{Mat, MatRef};

use crate::kernels::{self, FmaOp, MulAdd, run_dispatched};

/// Column-major `R x C` matrix: `m[j][i]` is entry `(i, j)`.
type Cols<const R: usize, const C: usize> = [[f64; R]; C];

/// `c = a b` (`a` is `R x K`, `b` is `K x C`): each column of `c` a sum of
/// scaled columns of `a`, in the order of the general kernels.
#[inline(always)]
fn mul<const R: usize, const K: usize, const C: usize>(
    fma: impl MulAdd,
    a: &Cols<R, K>,
    b: &Cols<K, C>,
) -> Cols<R, C> {
    let mut c = [[0.0; R]; C];
    for (cj, bj) in c.iter_mut().zip(b) {
        let mut acc = [0.0; R];
        for (ak, &f) in a.iter().zip(bj) {
            for (x, y) in acc.iter_mut().zip(ak) {
                *x = fma.mul_add(*y, f, *x);
            }
        }
        *cj = acc;
    }
    c
}

/// `c + sign * a b` (the general kernels' accumulate form).
#[inline(always)]
fn mul_add_to<const R: usize, const K: usize, const C: usize>(
    fma: impl MulAdd,
    c: &mut Cols<R, C>,
    a: &Cols<R, K>,
    b: &Cols<K, C>,
    sign: f64,
) {
    for (cj, bj) in c.iter_mut().zip(b) {
        let mut acc = [0.0; R];
        for (ak, &bk) in a.iter().zip(bj) {
            let f = sign * bk;
            for (x, y) in acc.iter_mut().zip(ak) {
                *x = fma.mul_add(*y, f, *x);
            }
        }
        for (x, y) in cj.iter_mut().zip(acc) {
            *x += y;
        }
    }
}

/// The problem of one recursion (validated: every shape fits) and the
/// output storage.
pub(crate) struct Recursion<'a> {
    pub(crate) a: MatRef<'a, f64>,
    pub(crate) b: MatRef<'a, f64>,
    pub(crate) r: MatRef<'a, f64>,
    /// P_T, symmetric.
    pub(crate) terminal: MatRef<'a, f64>,
    pub(crate) q: &'a [Mat<f64>],
    /// P_0 … P_T, one after the other.
    pub(crate) p_out: &'a mut [f64],
    /// K_0 … K_{T−1}, one after the other.
    pub(crate) k_out: &'a mut [f64],
}

/// Runs the recursion when `(n, m)` has a fixed-order path: `None` when it
/// has none, `Some(false)` when `R + BᵀPB` lost definiteness.
pub(crate) fn run(n: usize, m: usize, rec: Recursion<'_>) -> Option<bool> {
    Some(match (n, m) {
        (2, 1) => run_dispatched(Fixed::<2, 1>(rec)),
        (4, 2) => run_dispatched(Fixed::<4, 2>(rec)),
        (6, 3) => run_dispatched(Fixed::<6, 3>(rec)),
        (8, 4) => run_dispatched(Fixed::<8, 4>(rec)),
        (12, 6) => run_dispatched(Fixed::<12, 6>(rec)),
        _ => return None,
    })
}

/// The recursion at orders `N`, `M`.
struct Fixed<'a, const N: usize, const M: usize>(Recursion<'a>);

/// Reads an `R x C` faer matrix (any strides; the caller checked the shape).
#[inline(always)]
fn load<const R: usize, const C: usize>(src: MatRef<'_, f64>) -> Cols<R, C> {
    let mut m = [[0.0; R]; C];
    for (j, dst) in m.iter_mut().enumerate() {
        let col = src.col(j);
        match col.try_as_col_major() {
            Some(c) => dst.copy_from_slice(c.as_slice()),
            None => {
                for (i, x) in dst.iter_mut().enumerate() {
                    *x = col[i];
                }
            }
        }
    }
    m
}

/// Writes a column-major `R x C` matrix into a slice of `R C` entries.
#[inline(always)]
fn store<const R: usize, const C: usize>(m: &Cols<R, C>, dst: &mut [f64]) {
    for (d, col) in dst.chunks_exact_mut(R).zip(m) {
        d.copy_from_slice(col);
    }
}

/// `(M + Mᵀ) / 2` in place.
#[inline(always)]
#[expect(
    clippy::needless_range_loop,
    reason = "entries (i, j) and (j, i) of one matrix"
)]
fn symmetrize<const N: usize>(p: &mut Cols<N, N>) {
    for j in 0..N {
        for i in (j + 1)..N {
            let v = 0.5 * (p[j][i] + p[i][j]);
            p[j][i] = v;
            p[i][j] = v;
        }
    }
}

/// `mᵀ`.
#[inline(always)]
fn transpose<const R: usize, const C: usize>(m: &Cols<R, C>) -> Cols<C, R> {
    let mut t = [[0.0; C]; R];
    for (j, col) in m.iter().enumerate() {
        for (i, x) in col.iter().enumerate() {
            t[i][j] = *x;
        }
    }
    t
}

impl<const N: usize, const M: usize> FmaOp for Fixed<'_, N, M> {
    type Output = bool;

    #[inline(always)]
    fn run<F: MulAdd>(self, fma: F) -> bool {
        let Recursion {
            a,
            b,
            r,
            terminal,
            q,
            p_out,
            k_out,
        } = self.0;
        let a: Cols<N, N> = load(a);
        let at = transpose(&a);
        let b: Cols<N, M> = load(b);
        let bt = transpose(&b);
        let r: Cols<M, M> = load(r);
        let mut p_next: Cols<N, N> = load(terminal);
        let (p_steps, p_last) = p_out.split_at_mut(q.len() * N * N);
        store(&p_next, p_last);
        let p_steps = p_steps.chunks_exact_mut(N * N);
        let k_steps = k_out.chunks_exact_mut(M * N);
        for ((qt, p_dst), k_dst) in q.iter().zip(p_steps).zip(k_steps).rev() {
            // K = (R + BᵀP'B)⁻¹ BᵀP'A
            let btp: Cols<M, N> = mul(fma, &bt, &p_next);
            let mut s = r;
            mul_add_to(fma, &mut s, &btp, &b, 1.0);
            let mut k: Cols<M, N> = mul(fma, &btp, &a);
            if !kernels::chol_factor(kernels::Fixed::<M>, fma, s.as_flattened_mut()) {
                return false;
            }
            for col in &mut k {
                kernels::chol_solve(kernels::Fixed::<M>, fma, s.as_flattened(), col);
            }
            // P = Q + AᵀP'(A − BK), symmetrised
            let mut acl = a;
            mul_add_to(fma, &mut acl, &b, &k, -1.0);
            let pacl: Cols<N, N> = mul(fma, &p_next, &acl);
            let mut p: Cols<N, N> = load(qt.as_ref());
            mul_add_to(fma, &mut p, &at, &pacl, 1.0);
            symmetrize(&mut p);
            store(&p, p_dst);
            store(&k, k_dst);
            p_next = p;
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::finite::DiscreteStep;

    /// The fixed-order path against the general step, on a dense system
    /// (A, B, Q_t all full) and a nonzero terminal cost.
    #[test]
    fn matches_the_general_step() {
        for (n, m) in [(2usize, 1usize), (4, 2), (6, 3), (8, 4), (12, 6)] {
            let a = Mat::<f64>::from_fn(n, n, |i, j| {
                0.9 * f64::from(u8::from(i == j)) + 0.05 * ((i * 5 + j * 3) % 7) as f64 - 0.1
            });
            let b = Mat::<f64>::from_fn(n, m, |i, j| 0.1 * ((i + 2 * j) % 5) as f64 - 0.15);
            let r = Mat::<f64>::from_fn(m, m, |i, j| if i == j { 0.5 } else { 0.1 });
            let base = Mat::<f64>::from_fn(n, n, |i, j| ((i * 3 + j * 2) % 5) as f64 * 0.1);
            let terminal = base.transpose() * &base;
            let q: Vec<Mat<f64>> = (0..50)
                .map(|t| {
                    let c = &base * (1.0 + 0.01 * t as f64);
                    c.transpose() * &c + Mat::<f64>::identity(n, n)
                })
                .collect();
            let mut p_out = vec![0.0; (q.len() + 1) * n * n];
            let mut k_out = vec![0.0; q.len() * m * n];
            let ok = run(
                n,
                m,
                Recursion {
                    a: a.as_ref(),
                    b: b.as_ref(),
                    r: r.as_ref(),
                    terminal: terminal.as_ref(),
                    q: &q,
                    p_out: &mut p_out,
                    k_out: &mut k_out,
                },
            );
            assert_eq!(ok, Some(true));
            let mut ws = DiscreteStep::new(a.as_ref(), b.as_ref(), r.as_ref());
            let mut p_next = terminal.clone();
            let (mut p, mut k) = (Mat::<f64>::zeros(n, n), Mat::<f64>::zeros(m, n));
            for (t, qt) in q.iter().enumerate().rev() {
                ws.step(qt.as_ref(), p_next.as_ref(), p.as_mut(), k.as_mut())
                    .unwrap();
                let pf = MatRef::from_column_major_slice(&p_out[t * n * n..(t + 1) * n * n], n, n);
                let kf = MatRef::from_column_major_slice(&k_out[t * m * n..(t + 1) * m * n], m, n);
                assert_eq!(pf, p.as_ref(), "P_{t} at n = {n}");
                assert_eq!(kf, k.as_ref(), "K_{t} at n = {n}");
                p_next.copy_from(&p);
            }
        }
        assert_eq!(
            run(
                3,
                2,
                Recursion {
                    a: Mat::<f64>::zeros(3, 3).as_ref(),
                    b: Mat::<f64>::zeros(3, 2).as_ref(),
                    r: Mat::<f64>::identity(2, 2).as_ref(),
                    terminal: Mat::<f64>::zeros(3, 3).as_ref(),
                    q: &[],
                    p_out: &mut [],
                    k_out: &mut [],
                }
            ),
            None
        );
    }
}
