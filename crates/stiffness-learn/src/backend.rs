//! The calls into the sibling crates, behind small functions in this crate's
//! own types. (Temporary stand-ins until the siblings land.)

use nalgebra::{DMatrix, Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::{HorizonKind, LearnError, SmootherKind};

/// One link's joint variables: theta_x, theta_y, theta_z (rad), dL (m).
pub(crate) type Joint = [f64; 4];

/// One demonstration: sample times (seconds) and the markers of every sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Demo {
    /// Demo id.
    pub id: i64,
    /// Sample times in seconds, increasing.
    pub times: Vec<f64>,
    /// `markers[sample][marker]`, base first.
    pub markers: Vec<Vec<Point3<f64>>>,
}

/// All demonstrations.
#[derive(Debug, Clone, PartialEq)]
pub struct Recordings {
    /// The demonstrations.
    pub demos: Vec<Demo>,
    /// Markers per sample.
    pub n_markers: usize,
}

/// The chain: links, rest length, base pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ChainSpec {
    pub n_links: usize,
    pub rest_length: f64,
    pub base: Isometry3<f64>,
}

/// Arm index of link `i` of `n`.
pub(crate) fn link_s(i: usize, n: usize) -> f64 {
    (i as f64 + 0.5) / n as f64
}

fn euler_xyz(a: f64, b: f64, c: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), a)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), b)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), c)
}

/// Forward kinematics: the N + 1 link end points, base first.
pub(crate) fn forward(chain: &ChainSpec, joints: &[Joint]) -> Result<Vec<Point3<f64>>, LearnError> {
    if joints.len() != chain.n_links {
        return Err(LearnError::stage("kinematics", "wrong number of links"));
    }
    let l = chain.rest_length / chain.n_links as f64;
    let mut rot = chain.base.rotation.to_rotation_matrix();
    let mut p = Point3::from(chain.base.translation.vector);
    let mut out = Vec::with_capacity(joints.len() + 1);
    out.push(p);
    for j in joints {
        rot *= euler_xyz(j[0], j[1], j[2]);
        p += rot * Vector3::new(l + j[3], 0.0, 0.0);
        out.push(p);
    }
    Ok(out)
}

/// Point at fraction `frac` of the polyline's length.
pub(crate) fn point_at_fraction(points: &[Point3<f64>], frac: f64) -> Point3<f64> {
    let total: f64 = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let target = frac.clamp(0.0, 1.0) * total;
    let mut acc = 0.0;
    for w in points.windows(2) {
        let d = (w[1] - w[0]).norm();
        if acc + d >= target && d > 0.0 {
            let u = (target - acc) / d;
            return w[0] + (w[1] - w[0]) * u;
        }
        acc += d;
    }
    points.last().copied().unwrap_or_else(Point3::origin)
}

/// Rest length: median over samples of the markers' polyline length.
pub(crate) fn estimate_rest_length(rec: &Recordings) -> Result<f64, LearnError> {
    let mut ls: Vec<f64> = rec
        .demos
        .iter()
        .flat_map(|d| d.markers.iter())
        .map(|m| m.windows(2).map(|w| (w[1] - w[0]).norm()).sum())
        .collect();
    if ls.is_empty() {
        return Err(LearnError::InvalidDemos("no samples".into()));
    }
    ls.sort_by(f64::total_cmp);
    Ok(ls[ls.len() / 2])
}

/// Base: mean first marker, x axis along the mean first segment.
pub(crate) fn estimate_base(rec: &Recordings) -> Result<Isometry3<f64>, LearnError> {
    let mut p = Vector3::zeros();
    let mut d = Vector3::zeros();
    let mut n = 0.0;
    for m in rec.demos.iter().flat_map(|d| d.markers.iter()) {
        if m.len() >= 2 {
            p += m[0].coords;
            d += (m[1] - m[0]).normalize();
            n += 1.0;
        }
    }
    if n == 0.0 || d.norm() == 0.0 {
        return Err(LearnError::InvalidDemos("cannot estimate the base".into()));
    }
    let x = d.normalize();
    let rot = UnitQuaternion::rotation_between(&Vector3::x(), &x).unwrap_or_else(UnitQuaternion::identity);
    Ok(Isometry3::from_parts(Translation3::from(p / n), rot))
}

fn min_rotation(a: &Vector3<f64>, b: &Vector3<f64>) -> Rotation3<f64> {
    match Rotation3::rotation_between(a, b) {
        Some(r) if r.matrix().iter().all(|v| v.is_finite()) => r,
        _ => Rotation3::identity(),
    }
}

/// Joint variables of one sample and each marker's fraction of the arm's length.
pub(crate) fn extract(chain: &ChainSpec, markers: &[Point3<f64>]) -> Result<(Vec<Joint>, Vec<f64>), LearnError> {
    let n = chain.n_links;
    let mut cum = vec![0.0];
    for w in markers.windows(2) {
        let last = cum.last().copied().unwrap_or(0.0);
        cum.push(last + (w[1] - w[0]).norm());
    }
    let total = cum.last().copied().unwrap_or(0.0);
    if total <= 0.0 {
        return Err(LearnError::InvalidDemos("markers coincide".into()));
    }
    let fracs: Vec<f64> = cum.iter().map(|c| c / total).collect();
    let pts: Vec<Point3<f64>> = (0..=n).map(|i| point_at_fraction(markers, i as f64 / n as f64)).collect();
    let l = chain.rest_length / n as f64;
    let mut rot: Rotation3<f64> = chain.base.rotation.to_rotation_matrix();
    let mut joints = Vec::with_capacity(n);
    for i in 0..n {
        let d = pts[i + 1] - pts[i];
        let len = d.norm();
        let x_prev = rot * Vector3::x();
        let new_rot = min_rotation(&x_prev, &d) * rot;
        let rel: Matrix3<f64> = (rot.inverse() * new_rot).into_inner();
        let b = rel[(0, 2)].clamp(-1.0, 1.0).asin();
        let a = (-rel[(1, 2)]).atan2(rel[(2, 2)]);
        let c = (-rel[(0, 1)]).atan2(rel[(0, 0)]);
        joints.push([a, b, c, len - l]);
        rot = new_rot;
    }
    Ok((joints, fracs))
}

/// A fitted surface evaluated on a grid: values and t-derivatives, `[i_t][j_s][v]`.
pub(crate) struct GridEval {
    pub values: Vec<f64>,
    pub d_dt: Vec<f64>,
}

/// A fitted surface.
pub(crate) trait FittedSurface: Send + Sync {
    fn eval_grid(&self, ts: &[f64], ss: &[f64]) -> GridEval;
}

struct PolySurface {
    deg_t: usize,
    deg_s: usize,
    n_values: usize,
    coef: DMatrix<f64>,
}

fn basis(x: f64, deg: usize) -> (Vec<f64>, Vec<f64>) {
    let u = 2.0 * x - 1.0;
    let mut v = vec![1.0; deg + 1];
    let mut d = vec![0.0; deg + 1];
    for k in 1..=deg {
        v[k] = v[k - 1] * u;
        d[k] = k as f64 * v[k - 1] * 2.0;
    }
    (v, d)
}

impl FittedSurface for PolySurface {
    fn eval_grid(&self, ts: &[f64], ss: &[f64]) -> GridEval {
        let mut values = Vec::with_capacity(ts.len() * ss.len() * self.n_values);
        let mut d_dt = Vec::with_capacity(values.capacity());
        for &t in ts {
            let (bt, dbt) = basis(t, self.deg_t);
            for &s in ss {
                let (bs, _) = basis(s, self.deg_s);
                for v in 0..self.n_values {
                    let mut a = 0.0;
                    let mut b = 0.0;
                    for i in 0..=self.deg_t {
                        for j in 0..=self.deg_s {
                            let c = self.coef[(i * (self.deg_s + 1) + j, v)];
                            a += c * bt[i] * bs[j];
                            b += c * dbt[i] * bs[j];
                        }
                    }
                    values.push(a);
                    d_dt.push(b);
                }
            }
        }
        GridEval { values, d_dt }
    }
}

/// Fits one surface per value column over the grid `ts` x `ss`.
pub(crate) fn fit_surface(
    kind: SmootherKind,
    ts: &[f64],
    ss: &[f64],
    values: &[f64],
    n_values: usize,
) -> Result<Box<dyn FittedSurface>, LearnError> {
    let (deg_t, deg_s) = match kind {
        SmootherKind::Polynomial { degree } => (degree, degree.min(ss.len().saturating_sub(1))),
        SmootherKind::PSpline { .. } => (12.min(ts.len() - 1), 5.min(ss.len().saturating_sub(1))),
    };
    let nb = (deg_t + 1) * (deg_s + 1);
    let rows = ts.len() * ss.len();
    let mut a = DMatrix::<f64>::zeros(rows, nb);
    let mut y = DMatrix::<f64>::zeros(rows, n_values);
    for (it, &t) in ts.iter().enumerate() {
        let (bt, _) = basis(t, deg_t);
        for (js, &s) in ss.iter().enumerate() {
            let (bs, _) = basis(s, deg_s);
            let r = it * ss.len() + js;
            for i in 0..=deg_t {
                for j in 0..=deg_s {
                    a[(r, i * (deg_s + 1) + j)] = bt[i] * bs[j];
                }
            }
            for v in 0..n_values {
                y[(r, v)] = values[r * n_values + v];
            }
        }
    }
    let svd = a.svd(true, true);
    let coef = svd
        .solve(&y, 1e-12)
        .map_err(|e| LearnError::stage("smoothing", e))?;
    Ok(Box::new(PolySurface { deg_t, deg_s, n_values, coef }))
}

/// A Gaussian mixture in plain numbers (covariances row-major D x D).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MixtureParams {
    /// Weights (K).
    pub weights: Vec<f64>,
    /// Means (K x D).
    pub means: Vec<Vec<f64>>,
    /// Covariances (K, each D x D row-major).
    pub covariances: Vec<Vec<f64>>,
}

/// Result of EM.
pub(crate) struct GmmFit {
    pub model: MixtureParams,
    pub iterations: usize,
    pub converged: bool,
    pub avg_log_likelihood: f64,
}

fn log_gauss_parts(mean: &[f64], cov: &[f64], d: usize) -> Option<(DMatrix<f64>, f64)> {
    let m = DMatrix::from_row_slice(d, d, cov);
    let ch = m.cholesky()?;
    let l = ch.l();
    let logdet: f64 = 2.0 * (0..d).map(|i| l[(i, i)].ln()).sum::<f64>();
    let _ = mean;
    Some((l, logdet))
}

/// EM with time-based initialisation on column 0 (row-major N x D data).
pub(crate) fn fit_gmm(data: &[f64], n: usize, d: usize, k: usize, max_iter: usize, tol: f64, reg: f64) -> Result<GmmFit, LearnError> {
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| data[a * d].total_cmp(&data[b * d]));
    let mut resp = vec![0.0; n * k];
    let base = n / k;
    let extra = n % k;
    let mut pos = 0;
    for c in 0..k {
        let cnt = base + usize::from(c < extra);
        for &r in &order[pos..pos + cnt] {
            resp[r * k + c] = 1.0;
        }
        pos += cnt;
    }
    let mut model = m_step(data, n, d, k, &resp, reg);
    let mut prev = f64::NEG_INFINITY;
    let mut iterations = 0;
    let mut converged = false;
    let mut ll = prev;
    for _ in 0..max_iter {
        ll = e_step(data, n, d, k, &model, &mut resp)?;
        iterations += 1;
        model = m_step(data, n, d, k, &resp, reg);
        if (ll - prev).abs() < tol {
            converged = true;
            break;
        }
        prev = ll;
    }
    let mut tmp = resp.clone();
    let avg = e_step(data, n, d, k, &model, &mut tmp).unwrap_or(ll);
    Ok(GmmFit { model, iterations, converged, avg_log_likelihood: avg })
}

fn m_step(data: &[f64], n: usize, d: usize, k: usize, resp: &[f64], reg: f64) -> MixtureParams {
    let mut weights = vec![0.0; k];
    let mut means = vec![vec![0.0; d]; k];
    let mut covs = vec![vec![0.0; d * d]; k];
    for c in 0..k {
        let nk: f64 = (0..n).map(|i| resp[i * k + c]).sum::<f64>() + 1e-300;
        weights[c] = nk / n as f64;
        for i in 0..n {
            let h = resp[i * k + c];
            for a in 0..d {
                means[c][a] += h * data[i * d + a] / nk;
            }
        }
        for i in 0..n {
            let h = resp[i * k + c];
            for a in 0..d {
                for b in 0..d {
                    covs[c][a * d + b] += h * (data[i * d + a] - means[c][a]) * (data[i * d + b] - means[c][b]) / nk;
                }
            }
        }
        for a in 0..d {
            covs[c][a * d + a] += reg;
        }
    }
    let s: f64 = weights.iter().sum();
    for w in &mut weights {
        *w /= s;
    }
    MixtureParams { weights, means, covariances: covs }
}

fn e_step(data: &[f64], n: usize, d: usize, k: usize, m: &MixtureParams, resp: &mut [f64]) -> Result<f64, LearnError> {
    let mut parts = Vec::with_capacity(k);
    for c in 0..k {
        let (l, logdet) = log_gauss_parts(&m.means[c], &m.covariances[c], d)
            .ok_or_else(|| LearnError::stage("GMM", format!("covariance {c} not positive definite: {:?} {:?} {:?}", m.weights[c], m.means[c], m.covariances[c])))?;
        parts.push((l, logdet));
    }
    let mut total = 0.0;
    let half = 0.5 * d as f64 * (2.0 * std::f64::consts::PI).ln();
    for i in 0..n {
        let x = nalgebra::DVector::from_row_slice(&data[i * d..(i + 1) * d]);
        let mut lp = vec![0.0; k];
        for c in 0..k {
            let mu = nalgebra::DVector::from_row_slice(&m.means[c]);
            let z = parts[c].0.solve_lower_triangular(&(&x - mu)).unwrap_or_else(|| nalgebra::DVector::zeros(d));
            lp[c] = m.weights[c].max(1e-300).ln() - 0.5 * parts[c].1 - half - 0.5 * z.norm_squared();
        }
        let mx = lp.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let se: f64 = lp.iter().map(|v| (v - mx).exp()).sum();
        let lse = mx + se.ln();
        total += lse;
        for c in 0..k {
            resp[i * k + c] = (lp[c] - lse).exp();
        }
    }
    Ok(total / n as f64)
}

/// Moment-matched GMR for every query (row-major `n x inputs.len()`): means
/// (`n x O`) and covariances (`n x O x O`).
pub(crate) fn gmr_batch(m: &MixtureParams, inputs: &[usize], queries: &[f64]) -> Result<(Vec<f64>, Vec<f64>), LearnError> {
    let d = m.means.first().map_or(0, Vec::len);
    let ni = inputs.len();
    let outs: Vec<usize> = (0..d).filter(|i| !inputs.contains(i)).collect();
    let no = outs.len();
    let k = m.weights.len();
    struct Comp { mu_i: nalgebra::DVector<f64>, mu_o: nalgebra::DVector<f64>, a: DMatrix<f64>, cond: DMatrix<f64>, chol: DMatrix<f64>, lognorm: f64 }
    let mut comps = Vec::with_capacity(k);
    for c in 0..k {
        let s = DMatrix::from_row_slice(d, d, &m.covariances[c]);
        let sii = DMatrix::from_fn(ni, ni, |a, b| s[(inputs[a], inputs[b])]);
        let soi = DMatrix::from_fn(no, ni, |a, b| s[(outs[a], inputs[b])]);
        let soo = DMatrix::from_fn(no, no, |a, b| s[(outs[a], outs[b])]);
        let ch = sii.clone().cholesky().ok_or_else(|| LearnError::stage("GMR", "input covariance not positive definite"))?;
        let a = &soi * ch.inverse();
        let cond = &soo - &a * soi.transpose();
        let l = ch.l();
        let logdet: f64 = 2.0 * (0..ni).map(|i| l[(i, i)].ln()).sum::<f64>();
        comps.push(Comp {
            mu_i: nalgebra::DVector::from_fn(ni, |a, _| m.means[c][inputs[a]]),
            mu_o: nalgebra::DVector::from_fn(no, |a, _| m.means[c][outs[a]]),
            a, cond, chol: l, lognorm: m.weights[c].max(1e-300).ln() - 0.5 * logdet,
        });
    }
    let nq = queries.len() / ni.max(1);
    let mut means = Vec::with_capacity(nq * no);
    let mut covs = Vec::with_capacity(nq * no * no);
    for q in 0..nq {
        let x = nalgebra::DVector::from_row_slice(&queries[q * ni..(q + 1) * ni]);
        let mut lp = vec![0.0; k];
        let mut mus = Vec::with_capacity(k);
        for (c, cp) in comps.iter().enumerate() {
            let dx = &x - &cp.mu_i;
            let z = cp.chol.solve_lower_triangular(&dx).unwrap_or_else(|| nalgebra::DVector::zeros(ni));
            lp[c] = cp.lognorm - 0.5 * z.norm_squared();
            mus.push(&cp.mu_o + &cp.a * dx);
        }
        let mx = lp.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let h: Vec<f64> = lp.iter().map(|v| (v - mx).exp()).collect();
        let hs: f64 = h.iter().sum();
        let mut mean = nalgebra::DVector::zeros(no);
        let mut second = DMatrix::zeros(no, no);
        for c in 0..k {
            let w = h[c] / hs;
            mean += &mus[c] * w;
            second += (&comps[c].cond + &mus[c] * mus[c].transpose()) * w;
        }
        let cov = second - &mean * mean.transpose();
        means.extend(mean.iter());
        for a in 0..no {
            for b in 0..no {
                covs.push(0.5 * (cov[(a, b)] + cov[(b, a)]));
            }
        }
    }
    Ok((means, covs))
}

/// Minimal-intervention gains of a 4-D double integrator along a sequence of
/// covariances (row-major 4 x 4): Kp and Kv per step.
pub(crate) fn gains(sigmas: &[[f64; 16]], dt: f64, r: f64, horizon: HorizonKind) -> Result<(Vec<[f64; 16]>, Vec<[f64; 16]>), LearnError> {
    let dd = 4;
    let to16 = |m: &DMatrix<f64>, off: usize| -> [f64; 16] {
        let mut o = [0.0; 16];
        for a in 0..4 {
            for b in 0..4 {
                o[a * 4 + b] = m[(a, b + off)];
            }
        }
        o
    };
    let qinv = |s: &[f64; 16]| -> Result<DMatrix<f64>, LearnError> {
        DMatrix::from_row_slice(4, 4, s)
            .try_inverse()
            .ok_or_else(|| LearnError::stage("gains", "covariance is singular"))
    };
    let mut kp = Vec::with_capacity(sigmas.len());
    let mut kv = Vec::with_capacity(sigmas.len());
    match horizon {
        HorizonKind::Infinite => {
            for s in sigmas {
                let q = qinv(s)? / r;
                let e = nalgebra::SymmetricEigen::new(q);
                let p = &e.eigenvectors * DMatrix::from_diagonal(&e.eigenvalues.map(|v| v.max(0.0).sqrt())) * e.eigenvectors.transpose();
                let e2 = nalgebra::SymmetricEigen::new(&p * 2.0);
                let v = &e2.eigenvectors * DMatrix::from_diagonal(&e2.eigenvalues.map(|v| v.max(0.0).sqrt())) * e2.eigenvectors.transpose();
                kp.push(to16(&p, 0));
                kv.push(to16(&v, 0));
            }
        }
        HorizonKind::Finite => {
            let mut a = DMatrix::<f64>::identity(2 * dd, 2 * dd);
            let mut b = DMatrix::<f64>::zeros(2 * dd, dd);
            for i in 0..dd {
                a[(i, dd + i)] = dt;
                b[(i, i)] = 0.5 * dt * dt;
                b[(dd + i, i)] = dt;
            }
            let rm = DMatrix::<f64>::identity(dd, dd) * r;
            let mut p = DMatrix::<f64>::zeros(2 * dd, 2 * dd);
            let mut ks = Vec::with_capacity(sigmas.len());
            for s in sigmas.iter().rev() {
                let lhs = &rm + b.transpose() * &p * &b;
                let rhs = b.transpose() * &p * &a;
                let k = lhs.lu().solve(&rhs).ok_or_else(|| LearnError::stage("gains", "singular"))?;
                let mut q = DMatrix::<f64>::zeros(2 * dd, 2 * dd);
                q.view_mut((0, 0), (dd, dd)).copy_from(&qinv(s)?);
                p = q + a.transpose() * &p * (&a - &b * &k);
                p = (&p + p.transpose()) * 0.5;
                ks.push(k);
            }
            ks.reverse();
            for k in &ks {
                kp.push(to16(k, 0));
                kv.push(to16(k, dd));
            }
        }
    }
    Ok((kp, kv))
}
