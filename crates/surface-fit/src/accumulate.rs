//! One pass over scattered data for the P-spline normal equations: the
//! Gram matrix B^T B, B^T y, the marginal Grams and y^T y, in parallel
//! chunks summed in a fixed order.

use faer::MatRef;

use crate::Domain;
use crate::bspline::MAX_SPLINE_DEGREE;
use crate::pspline::Setup;

/// Sums over the data: Gram matrix G = B^T B (column-major, k x k), B^T y
/// (row-major k x m, centred y), marginal Grams (column-major), y^T y.
pub(crate) struct Sums {
    pub(crate) gram: Vec<f64>,
    pub(crate) bty: Vec<f64>,
    pub(crate) wt: Vec<f64>,
    pub(crate) ws: Vec<f64>,
    pub(crate) yy: Vec<f64>,
}

/// Points per accumulation chunk (chunks run in parallel; their sums are
/// added in chunk order, so results do not depend on the thread count).
pub(crate) const CHUNK: usize = 16_384;
/// Above this many per-cell floats per chunk, scatter directly instead.
const MAX_CELL_FLOATS: usize = 1 << 22;

pub(crate) fn accumulate(
    setup: &Setup,
    domain: &Domain,
    t: &[f64],
    s: &[f64],
    values: MatRef<'_, f64>,
    mean: &[f64],
) -> Sums {
    use rayon::prelude::*;
    let n = t.len();
    let parts: Vec<Sums> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let range = c * CHUNK..((c + 1) * CHUNK).min(n);
            accumulate_chunk(setup, domain, t, s, values, mean, range)
        })
        .collect();
    let mut iter = parts.into_iter();
    let mut total = iter
        .next()
        .unwrap_or_else(|| Sums::zeros(setup, values.ncols()));
    for p in iter {
        for (a, b) in [
            (&mut total.gram, &p.gram),
            (&mut total.bty, &p.bty),
            (&mut total.wt, &p.wt),
            (&mut total.ws, &p.ws),
            (&mut total.yy, &p.yy),
        ] {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
    }
    total
}

impl Sums {
    fn zeros(setup: &Setup, m: usize) -> Self {
        let (kt, ks) = (setup.bt.len(), setup.bs.len());
        let k = kt * ks;
        Self {
            gram: vec![0.0; k * k],
            bty: vec![0.0; k * m],
            wt: vec![0.0; kt * kt],
            ws: vec![0.0; ks * ks],
            yy: vec![0.0; m],
        }
    }
}

/// Sums over rows `range`. Points of one cell (segment pair) share the same
/// non-zero basis functions, so their q x q Gram blocks (q = (p + 1)^2) are
/// summed densely per cell and scattered into G once per cell.
fn accumulate_chunk(
    setup: &Setup,
    domain: &Domain,
    t: &[f64],
    s: &[f64],
    values: MatRef<'_, f64>,
    mean: &[f64],
    range: std::ops::Range<usize>,
) -> Sums {
    const L: usize = MAX_SPLINE_DEGREE + 1;
    let (kt, ks, m) = (setup.bt.len(), setup.bs.len(), values.ncols());
    let k = kt * ks;
    let (pt, ps) = (setup.bt.degree + 1, setup.bs.degree + 1);
    let q = pt * ps;
    let mut out = Sums::zeros(setup, m);
    let cells = setup.bt.segments * setup.bs.segments;
    let per_cell = q * q + q * m;
    let binned = cells.saturating_mul(per_cell) <= MAX_CELL_FLOATS;
    let mut cell_sums = if binned {
        vec![0.0; cells * per_cell]
    } else {
        Vec::new()
    };
    let mut prod = [0.0; L * L];
    let mut yc = vec![0.0; m];
    let mut direct = vec![0.0; if binned { 0 } else { per_cell }];
    for r in range {
        let lt = setup.bt.local(domain.map_t(t[r]).0);
        let ls = setup.bs.local(domain.map_s(s[r]).0);
        for a in 0..pt {
            for b in 0..ps {
                prod[a * ps + b] = lt.value[a] * ls.value[b];
            }
        }
        for (c, y) in yc.iter_mut().enumerate() {
            *y = values[(r, c)] - mean[c];
            out.yy[c] += *y * *y;
        }
        let cell = lt.first * setup.bs.segments + ls.first;
        let acc: &mut [f64] = if binned {
            &mut cell_sums[cell * per_cell..(cell + 1) * per_cell]
        } else {
            direct.fill(0.0);
            &mut direct
        };
        let (gblk, yblk) = acc.split_at_mut(q * q);
        // Lower triangle only (i >= j); scatter_cell mirrors it.
        for (j, col) in gblk.chunks_exact_mut(q).enumerate() {
            let pj = prod[j];
            for (o, &pi) in col[j..].iter_mut().zip(&prod[j..q]) {
                *o += pi * pj;
            }
        }
        for (row, &pi) in yblk.chunks_exact_mut(m).zip(&prod[..q]) {
            for (o, &y) in row.iter_mut().zip(&yc) {
                *o += pi * y;
            }
        }
        for a in 0..pt {
            for a2 in 0..pt {
                out.wt[(lt.first + a) + (lt.first + a2) * kt] += lt.value[a] * lt.value[a2];
            }
        }
        for b in 0..ps {
            for b2 in 0..ps {
                out.ws[(ls.first + b) + (ls.first + b2) * ks] += ls.value[b] * ls.value[b2];
            }
        }
        if !binned {
            scatter_cell(&mut out, &direct, lt.first, ls.first, pt, ps, ks, k, m);
        }
    }
    if binned {
        for (cell, acc) in cell_sums.chunks_exact(per_cell).enumerate() {
            let (ft, fs) = (cell / setup.bs.segments, cell % setup.bs.segments);
            scatter_cell(&mut out, acc, ft, fs, pt, ps, ks, k, m);
        }
    }
    out
}

/// Adds one cell's dense [Gram block | B^T y block] into the global sums.
#[allow(clippy::too_many_arguments)]
fn scatter_cell(
    out: &mut Sums,
    acc: &[f64],
    first_t: usize,
    first_s: usize,
    pt: usize,
    ps: usize,
    ks: usize,
    k: usize,
    m: usize,
) {
    let q = pt * ps;
    let global = |l: usize| (first_t + l / ps) * ks + first_s + l % ps;
    let (gblk, yblk) = acc.split_at(q * q);
    for (j, col) in gblk.chunks_exact(q).enumerate() {
        let gj = global(j);
        for (i, &v) in col.iter().enumerate().skip(j) {
            let gi = global(i);
            out.gram[gi + gj * k] += v;
            if gi != gj {
                out.gram[gj + gi * k] += v;
            }
        }
    }
    for (i, row) in yblk.chunks_exact(m).enumerate() {
        let gi = global(i);
        for (o, &v) in out.bty[gi * m..gi * m + m].iter_mut().zip(row) {
            *o += v;
        }
    }
}
