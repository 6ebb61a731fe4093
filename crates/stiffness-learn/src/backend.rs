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

impl MixtureParams {
    /// The validated mixture of these parameters.
    pub(crate) fn to_mixture(&self) -> Result<gmm_em::GaussianMixture, LearnError> {
        let d = self.means.first().map_or(0, Vec::len);
        let covs = self
            .covariances
            .iter()
            .map(|c| {
                if c.len() != d * d {
                    return Err(LearnError::Model("covariance size does not match the dimension".into()));
                }
                Ok(faer::Mat::from_fn(d, d, |i, j| c[i * d + j]))
            })
            .collect::<Result<Vec<_>, _>>()?;
        gmm_em::GaussianMixture::new(self.weights.clone(), self.means.clone(), covs)
            .map_err(|e| LearnError::Model(format!("mixture: {e}")))
    }

    fn from_mixture(m: &gmm_em::GaussianMixture) -> Self {
        let d = m.dim();
        Self {
            weights: m.weights().to_vec(),
            means: m.means().to_vec(),
            covariances: (0..m.n_components())
                .map(|k| {
                    let c = m.covariance(k);
                    (0..d * d).map(|x| c[(x / d, x % d)]).collect()
                })
                .collect(),
        }
    }
}

/// EM (gmm-em) with the deterministic time-based initialisation on column 0,
/// on row-major `n x d` data.
#[allow(clippy::too_many_arguments)]
pub(crate) fn fit_gmm(
    data: &[f64],
    n: usize,
    d: usize,
    k: usize,
    max_iter: usize,
    tol: f64,
    reg: f64,
    seed: u64,
    threads: usize,
) -> Result<GmmFit, LearnError> {
    let x = faer::Mat::from_fn(n, d, |i, j| data[i * d + j]);
    let cfg = gmm_em::EmConfig {
        components: k,
        max_iter,
        tol,
        reg,
        init: gmm_em::Init::Time { column: 0 },
        n_init: 1,
        seed,
        threads,
    };
    let fit = gmm_em::fit(x.as_ref(), &cfg).map_err(|e| LearnError::stage("GMM", e))?;
    Ok(GmmFit {
        model: MixtureParams::from_mixture(&fit.model),
        iterations: fit.iterations,
        converged: fit.converged,
        avg_log_likelihood: fit.avg_log_likelihood,
    })
}

/// Moment-matched GMR (gmr crate) for every query (row-major `n x inputs.len()`):
/// means (`n x O`) and covariances (`n x O x O`), on rayon's current pool.
pub(crate) fn gmr_batch(m: &MixtureParams, inputs: &[usize], queries: &[f64]) -> Result<(Vec<f64>, Vec<f64>), LearnError> {
    let gmm = m.to_mixture()?;
    let cond = gmr::Conditioner::new(&gmm, inputs).map_err(|e| LearnError::stage("GMR", e))?;
    let p = cond.predict_batch(queries, 0).map_err(|e| LearnError::stage("GMR", e))?;
    Ok((p.means, p.covs))
}

/// Minimal-intervention gains (riccati crate) of a 4-D double integrator along
/// a sequence of covariances (row-major 4 x 4): Kp and Kv per step.
pub(crate) fn gains(sigmas: &[[f64; 16]], dt: f64, r: f64, horizon: HorizonKind) -> Result<(Vec<[f64; 16]>, Vec<[f64; 16]>), LearnError> {
    let mats: Vec<faer::Mat<f64>> = sigmas
        .iter()
        .map(|s| faer::Mat::from_fn(4, 4, |i, j| s[i * 4 + j]))
        .collect();
    let h = match horizon {
        HorizonKind::Finite => riccati::double_integrator::Horizon::FiniteDiscrete,
        HorizonKind::Infinite => riccati::double_integrator::Horizon::Infinite,
    };
    let g = riccati::double_integrator::min_intervention_gains(&mats, dt, r, h)
        .map_err(|e| LearnError::stage("gains", e))?;
    let to16 = |m: &faer::Mat<f64>| -> [f64; 16] { std::array::from_fn(|x| m[(x / 4, x % 4)]) };
    Ok((g.kp.iter().map(to16).collect(), g.kv.iter().map(to16).collect()))
}
