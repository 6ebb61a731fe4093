//! Starting points for EM: k-means++ seeding then Lloyd's k-means, or
//! equal-count bins along one column; both end in a mixture built from hard
//! labels (weights = shares, means, biased covariances + reg on the diagonal).

use rand::Rng;
use rand::rngs::StdRng;

use crate::kernel::{BLOCK, Blocked, map_chunks};
use crate::{GaussianMixture, GmmError};

/// Most Lloyd iterations of the k-means initialisation.
pub(crate) const KMEANS_MAX_ITER: usize = 300;
/// Lloyd stops when the squared centre shift falls below this times the mean
/// per-column variance of the data (as scikit-learn's KMeans).
pub(crate) const KMEANS_TOL: f64 = 1e-4;

/// Mixture from hard labels (each row's component), as scikit-learn's
/// initialisation does: n_k = count + 10 ε, weight n_k / Σ n_k, mean and
/// biased covariance of the rows (two passes), plus `reg` on the diagonal.
/// A label with no rows keeps `fallback[k]` as its mean and gets `reg · I`.
pub(crate) fn from_labels(
    data: &Blocked,
    labels: &[usize],
    k: usize,
    reg: f64,
    fallback: &[f64],
) -> Result<GaussianMixture, GmmError> {
    let d = data.d;
    let mut count = vec![0.0f64; k];
    let mut sum = vec![0.0f64; k * d];
    for (r, &l) in labels.iter().enumerate() {
        count[l] += 1.0;
        for j in 0..d {
            sum[l * d + j] += data.get(r, j);
        }
    }
    let nk: Vec<f64> = count.iter().map(|c| c + 10.0 * f64::EPSILON).collect();
    let means: Vec<Vec<f64>> = (0..k)
        .map(|c| {
            (0..d)
                .map(|j| {
                    if count[c] > 0.0 {
                        sum[c * d + j] / nk[c]
                    } else {
                        fallback[c * d + j]
                    }
                })
                .collect()
        })
        .collect();
    let mut cov = vec![0.0f64; k * d * d];
    let mut diff = vec![0.0f64; d];
    for (r, &l) in labels.iter().enumerate() {
        for (j, dj) in diff.iter_mut().enumerate() {
            *dj = data.get(r, j) - means[l][j];
        }
        let cl = &mut cov[l * d * d..(l + 1) * d * d];
        for i in 0..d {
            for j in 0..=i {
                cl[i * d + j] += diff[i] * diff[j];
            }
        }
    }
    let total: f64 = nk.iter().sum();
    let weights = nk.iter().map(|v| v / total).collect();
    let covs = (0..k)
        .map(|c| {
            let cl = &cov[c * d * d..(c + 1) * d * d];
            faer::Mat::from_fn(d, d, |i, j| {
                let (a, b) = if j <= i { (i, j) } else { (j, i) };
                cl[a * d + b] / nk[c] + if i == j { reg } else { 0.0 }
            })
        })
        .collect();
    GaussianMixture::new(weights, means, covs).map_err(|e| match e {
        GmmError::NotPositiveDefinite { component } => GmmError::SingularCovariance {
            component,
            stage: "initialisation".into(),
        },
        other => other,
    })
}

/// Time-based start: rows sorted by `column` (stable, ties in row order), K
/// bins of equal count, the first `N mod K` bins one row longer.
pub(crate) fn time_init(
    data: &Blocked,
    k: usize,
    column: usize,
    reg: f64,
) -> Result<GaussianMixture, GmmError> {
    let n = data.n;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| data.get(a, column).total_cmp(&data.get(b, column)));
    let (base, extra) = (n / k, n % k);
    let mut labels = vec![0usize; n];
    let mut pos = 0;
    for bin in 0..k {
        let len = base + usize::from(bin < extra);
        for &r in &order[pos..pos + len] {
            labels[r] = bin;
        }
        pos += len;
    }
    let fallback = vec![0.0; k * data.d];
    from_labels(data, &labels, k, reg, &fallback)
}

/// Squared distances of every row (block layout, padded) to `c`.
fn dist2_to(data: &Blocked, c: &[f64], out: &mut [f64]) {
    let d = data.d;
    for (blk, o) in out.chunks_exact_mut(BLOCK).enumerate() {
        let (x, _) = data.block(blk);
        o.fill(0.0);
        for (i, ci) in c.iter().enumerate().take(d) {
            let xi = &x[i * BLOCK..(i + 1) * BLOCK];
            for (ob, xb) in o.iter_mut().zip(xi) {
                let t = xb - ci;
                *ob += t * t;
            }
        }
    }
}

fn row(data: &Blocked, r: usize) -> Vec<f64> {
    (0..data.d).map(|j| data.get(r, j)).collect()
}

/// Index of the first row whose running sum of `w` exceeds `u` (the last
/// real row when round-off leaves none).
fn pick(w: &[f64], n: usize, u: f64) -> usize {
    let mut acc = 0.0;
    for (r, v) in w.iter().take(n).enumerate() {
        acc += v;
        if acc > u {
            return r;
        }
    }
    n - 1
}

/// Greedy k-means++ (as scikit-learn: 2 + ⌊ln K⌋ candidates per centre, the
/// one that lowers the potential most is kept). When every row already
/// coincides with a centre, the next centre is a uniformly random row.
pub(crate) fn kmeans_plus_plus(data: &Blocked, k: usize, rng: &mut StdRng) -> Vec<f64> {
    let (n, d) = (data.n, data.d);
    let padded = data.n_blocks * BLOCK;
    let mut centers = Vec::with_capacity(k * d);
    let first = rng.random_range(0..n);
    centers.extend(row(data, first));
    let mut closest = vec![0.0; padded];
    dist2_to(data, &centers, &mut closest);
    let trials = 2 + (k as f64).ln().floor() as usize;
    let mut cand_d = vec![0.0; padded];
    let mut best_d = vec![0.0; padded];
    for _ in 1..k {
        let pot: f64 = closest[..n].iter().sum();
        let mut best_pot = f64::INFINITY;
        let mut best_row = 0;
        for _ in 0..trials {
            let r = if pot > 0.0 {
                pick(&closest, n, rng.random::<f64>() * pot)
            } else {
                rng.random_range(0..n)
            };
            dist2_to(data, &row(data, r), &mut cand_d);
            let mut p = 0.0;
            for (cd, cl) in cand_d.iter_mut().zip(&closest).take(n) {
                *cd = cd.min(*cl);
                p += *cd;
            }
            if p < best_pot {
                best_pot = p;
                best_row = r;
                std::mem::swap(&mut best_d, &mut cand_d);
            }
        }
        centers.extend(row(data, best_row));
        std::mem::swap(&mut closest, &mut best_d);
    }
    centers
}

struct Assign {
    labels: Vec<usize>,
    dist: Vec<f64>,
    sums: Vec<f64>,
    counts: Vec<f64>,
}

/// Nearest centre of every row (ties to the lower index), with per-cluster sums.
fn assign(data: &Blocked, centers: &[f64], k: usize, seq: bool) -> Assign {
    let d = data.d;
    let parts = map_chunks(data, seq, |blocks| {
        let mut labels = Vec::with_capacity(blocks.len() * BLOCK);
        let mut dist = Vec::with_capacity(blocks.len() * BLOCK);
        let mut sums = vec![0.0; k * d];
        let mut counts = vec![0.0; k];
        let mut best = [0.0f64; BLOCK];
        let mut lab = [0usize; BLOCK];
        let mut cur = [0.0f64; BLOCK];
        for blk in blocks {
            let (x, rows) = data.block(blk);
            best.fill(f64::INFINITY);
            for c in 0..k {
                cur.fill(0.0);
                for i in 0..d {
                    let ci = centers[c * d + i];
                    let xi = &x[i * BLOCK..(i + 1) * BLOCK];
                    for (o, xb) in cur.iter_mut().zip(xi) {
                        let t = xb - ci;
                        *o += t * t;
                    }
                }
                for b in 0..BLOCK {
                    if cur[b] < best[b] {
                        best[b] = cur[b];
                        lab[b] = c;
                    }
                }
            }
            for b in 0..rows {
                let l = lab[b];
                counts[l] += 1.0;
                for i in 0..d {
                    sums[l * d + i] += x[i * BLOCK + b];
                }
            }
            labels.extend_from_slice(&lab[..rows]);
            dist.extend_from_slice(&best[..rows]);
        }
        (labels, dist, sums, counts)
    });
    let mut out = Assign {
        labels: Vec::with_capacity(data.n),
        dist: Vec::with_capacity(data.n),
        sums: vec![0.0; k * d],
        counts: vec![0.0; k],
    };
    for (l, dd, s, c) in parts {
        out.labels.extend(l);
        out.dist.extend(dd);
        out.sums.iter_mut().zip(&s).for_each(|(a, b)| *a += b);
        out.counts.iter_mut().zip(&c).for_each(|(a, b)| *a += b);
    }
    out
}

/// Mean of the per-column variances (the scale of the k-means tolerance).
fn mean_variance(data: &Blocked) -> f64 {
    let (n, d) = (data.n, data.d);
    let mut total = 0.0;
    for j in 0..d {
        let mean = (0..n).map(|r| data.get(r, j)).sum::<f64>() / n as f64;
        total += (0..n).map(|r| (data.get(r, j) - mean).powi(2)).sum::<f64>() / n as f64;
    }
    total / d as f64
}

/// Lloyd's k-means from `centers`; an empty cluster moves to the rows farthest
/// from their centres. Returns the final centres and labels.
pub(crate) fn lloyd(
    data: &Blocked,
    mut centers: Vec<f64>,
    k: usize,
    seq: bool,
) -> (Vec<f64>, Vec<usize>) {
    let d = data.d;
    let tol = KMEANS_TOL * mean_variance(data);
    let mut prev: Option<Vec<usize>> = None;
    for _ in 0..KMEANS_MAX_ITER {
        let a = assign(data, &centers, k, seq);
        if prev.as_ref() == Some(&a.labels) {
            return (centers, a.labels);
        }
        let mut new = centers.clone();
        let mut far: Option<Vec<usize>> = None;
        let mut next_far = 0;
        for c in 0..k {
            if a.counts[c] > 0.0 {
                for i in 0..d {
                    new[c * d + i] = a.sums[c * d + i] / a.counts[c];
                }
            } else {
                let order = far.get_or_insert_with(|| {
                    let mut o: Vec<usize> = (0..data.n).collect();
                    o.sort_by(|&x, &y| a.dist[y].total_cmp(&a.dist[x]));
                    o
                });
                let r = order.get(next_far).copied().unwrap_or(0);
                next_far += 1;
                for i in 0..d {
                    new[c * d + i] = data.get(r, i);
                }
            }
        }
        let shift: f64 = new
            .iter()
            .zip(&centers)
            .map(|(a, b)| (a - b) * (a - b))
            .sum();
        centers = new;
        prev = Some(a.labels);
        if shift <= tol {
            break;
        }
    }
    let a = assign(data, &centers, k, seq);
    (centers, a.labels)
}

/// k-means++ seeding, Lloyd iterations, then the mixture of the hard labels.
pub(crate) fn kmeans_init(
    data: &Blocked,
    k: usize,
    reg: f64,
    rng: &mut StdRng,
    seq: bool,
) -> Result<GaussianMixture, GmmError> {
    let seeds = kmeans_plus_plus(data, k, rng);
    let (centers, labels) = lloyd(data, seeds, k, seq);
    from_labels(data, &labels, k, reg, &centers)
}
