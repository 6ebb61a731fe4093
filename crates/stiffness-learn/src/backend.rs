//! The calls into the sibling crates, behind small functions in this crate's
//! own types: kinematics (continuum-kinematics), smoothing (surface-fit),
//! GMM (gmm-em), GMR (gmr) and the gains (riccati).

use continuum_kinematics::{ArmShape, Chain, JointExtractor, LinkJoint};
use nalgebra::{Isometry3, Point3};
use surface_fit::Smoother;

pub use continuum_kinematics::{Demo, Recordings};

use crate::{HorizonKind, LearnError, SmootherKind};

/// One link's joint variables: theta_x, theta_y, theta_z (rad), dL (m).
pub(crate) type Joint = [f64; 4];

/// The chain: links, rest length, base pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ChainSpec {
    pub n_links: usize,
    pub rest_length: f64,
    pub base: Isometry3<f64>,
}

impl ChainSpec {
    fn chain(&self) -> Result<Chain, LearnError> {
        Chain::new(self.n_links, self.rest_length, self.base)
            .map_err(|e| LearnError::stage("kinematics", e))
    }
}

/// Arm index of link `i` of `n` (continuum-kinematics' convention).
pub(crate) fn link_s(i: usize, n: usize) -> f64 {
    continuum_kinematics::link_s(i, n)
}

/// Forward kinematics of the chain.
pub(crate) fn forward(chain: &ChainSpec, joints: &[Joint]) -> Result<ArmShape, LearnError> {
    let j: Vec<LinkJoint> = joints.iter().map(|&a| LinkJoint::from_array(a)).collect();
    chain
        .chain()?
        .forward(&j)
        .map_err(|e| LearnError::stage("kinematics", e))
}

/// Point at fraction `frac` of the arm's length.
pub(crate) fn point_at_fraction(shape: &ArmShape, frac: f64) -> Point3<f64> {
    shape.point_at_arclength(frac * shape.length())
}

/// Rest length estimated from the recordings.
pub(crate) fn estimate_rest_length(rec: &Recordings) -> Result<f64, LearnError> {
    continuum_kinematics::estimate_rest_length(rec)
        .map_err(|e| LearnError::InvalidDemos(format!("rest length: {e}")))
}

/// Base pose estimated from the recordings.
pub(crate) fn estimate_base(rec: &Recordings) -> Result<Isometry3<f64>, LearnError> {
    continuum_kinematics::estimate_base(rec)
        .map_err(|e| LearnError::InvalidDemos(format!("base: {e}")))
}

/// Joint variables from markers for one chain.
pub(crate) struct Extractor {
    inner: JointExtractor,
    scratch: Vec<Point3<f64>>,
}

impl Extractor {
    pub(crate) fn new(chain: &ChainSpec) -> Result<Self, LearnError> {
        let inner = JointExtractor::new(chain.n_links, chain.rest_length, chain.base)
            .map_err(|e| LearnError::stage("joint variables", e))?;
        Ok(Self {
            inner,
            scratch: Vec::new(),
        })
    }

    /// The joints of one sample and each marker's fraction of the arm's length.
    pub(crate) fn extract(
        &mut self,
        markers: &[Point3<f64>],
    ) -> Result<(Vec<Joint>, Vec<f64>), LearnError> {
        let sj = self
            .inner
            .extract_with(markers, &mut self.scratch)
            .map_err(|e| LearnError::stage("joint variables", e))?;
        let l0 = self.inner.chain().link_rest_length();
        let length: f64 = sj.joints.iter().map(|j| l0 + j.dl).sum();
        let fracs = sj
            .marker_arclengths
            .iter()
            .map(|a| if length > 0.0 { a / length } else { 0.0 })
            .collect();
        Ok((sj.joints.iter().map(LinkJoint::to_array).collect(), fracs))
    }
}

/// A fitted surface evaluated on a grid: values and t-derivatives, `[i_t][j_s][v]`.
pub(crate) struct GridEval {
    pub values: Vec<f64>,
    pub d_dt: Vec<f64>,
}

/// A fitted surface (surface-fit).
pub(crate) struct FittedSurface(Box<dyn surface_fit::Surface>);

impl FittedSurface {
    pub(crate) fn eval_grid(&self, ts: &[f64], ss: &[f64]) -> Result<GridEval, LearnError> {
        let g = self
            .0
            .eval_grid(ts, ss)
            .map_err(|e| LearnError::stage("smoothing", e))?;
        Ok(GridEval {
            values: g.values,
            d_dt: g.d_dt,
        })
    }
}

/// Fits one surface per value column over the grid `ts` x `ss`
/// (`values[i_t][j_s][v]`).
pub(crate) fn fit_surface(
    kind: SmootherKind,
    ts: &[f64],
    ss: &[f64],
    values: &[f64],
    n_values: usize,
) -> Result<FittedSurface, LearnError> {
    let fit = match kind {
        SmootherKind::Polynomial { degree } => {
            surface_fit::PolynomialSmoother::new(degree, surface_fit::Basis::Total)
                .fit_grid(ts, ss, values, n_values)
        }
        SmootherKind::PSpline {
            segments_t,
            segments_s,
        } => surface_fit::PSplineSmoother::new(segments_t, segments_s)
            .fit_grid(ts, ss, values, n_values),
    };
    fit.map(FittedSurface)
        .map_err(|e| LearnError::stage("smoothing", e))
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
                    return Err(LearnError::Model(
                        "covariance size does not match the dimension".into(),
                    ));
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
pub(crate) fn gmr_batch(
    m: &MixtureParams,
    inputs: &[usize],
    queries: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), LearnError> {
    let gmm = m.to_mixture()?;
    let cond = gmr::Conditioner::new(&gmm, inputs).map_err(|e| LearnError::stage("GMR", e))?;
    let p = cond
        .predict_batch(queries)
        .map_err(|e| LearnError::stage("GMR", e))?;
    Ok((p.means, p.covs))
}

/// Kp and Kv matrices (row-major 4 x 4) along a sequence.
pub(crate) type GainSeq = (Vec<[f64; 16]>, Vec<[f64; 16]>);

/// Minimal-intervention gains (riccati crate) of a 4-D double integrator along
/// a sequence of covariances (row-major 4 x 4): Kp and Kv per step.
pub(crate) fn gains(
    sigmas: &[[f64; 16]],
    dt: f64,
    r: f64,
    horizon: HorizonKind,
) -> Result<GainSeq, LearnError> {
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
    Ok((
        g.kp.iter().map(to16).collect(),
        g.kv.iter().map(to16).collect(),
    ))
}
