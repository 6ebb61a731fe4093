//! The whole method, stage by stage, with timings: [`learn`].

use std::time::Instant;

use nalgebra::Point3;
use serde::Serialize;

use crate::backend::{self, ChainSpec, Recordings};
use crate::encode::{self, COLUMNS};
use crate::gains::{self, contrast, matrix_scalar};
use crate::model::{BasePose, GainField, MODEL_FORMAT, MODEL_VERSION, Model};
use crate::prepare::{self, markers_at};
use crate::reproduce::{self, Perturbation, Trajectory};
use crate::{LearnError, LearnSettings, SmootherKind, regress, smooth};

/// Wall-clock seconds of each stage.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct StageSeconds {
    /// Joint variables from markers.
    pub joints: f64,
    /// Surfaces and fit error.
    pub smoothing: f64,
    /// GMM fit.
    pub gmm: f64,
    /// GMR over the grid.
    pub gmr: f64,
    /// Gains of both systems.
    pub gains: f64,
    /// Reproduction and its error.
    pub reproduction: f64,
}

/// The figures of a learning run (the summary).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LearnStats {
    /// Demonstrations.
    pub demos: usize,
    /// Markers per sample.
    pub markers: usize,
    /// Links of the chain.
    pub links: usize,
    /// GMM components used (the request capped by the data).
    pub components: usize,
    /// Marker error of the smoothed joint surfaces (m).
    pub fit_rmse: f64,
    /// Error of the reproduction from the mean initial shape against the mean demonstration (m).
    pub reproduction_rmse: f64,
    /// Root mean square distance of the demos' markers from their mean (m), for scale.
    pub demo_spread_rmse: f64,
    /// Mean kp_t_norm over (t >= 0.8, s >= 0.5) over its mean over (t <= explore_end, s >= 0.5).
    pub kp_t_contrast_distal: Option<f64>,
    /// The same for s < 0.5.
    pub kp_t_contrast_proximal: Option<f64>,
    /// The distal contrast of kp_s_norm.
    pub kp_s_contrast_distal: Option<f64>,
    /// Estimated (or given) rest length (m).
    pub rest_length: f64,
    /// Mean demonstration duration (s).
    pub duration_s: f64,
    /// EM iterations.
    pub gmm_iterations: usize,
    /// Whether EM met its tolerance.
    pub gmm_converged: bool,
    /// Average log-likelihood of the training rows (standardised columns).
    pub gmm_avg_log_likelihood: f64,
    /// Rows the GMM was trained on.
    pub gmm_rows: usize,
    /// Stage timings.
    pub stage_seconds: StageSeconds,
    /// Total computation time (s).
    pub learn_seconds: f64,
    /// Warnings (e.g. a single demonstration).
    pub warnings: Vec<String>,
}

/// Everything a learning run produces.
#[derive(Debug, Clone)]
pub struct Learned {
    /// The model (what `reproduce` needs).
    pub model: Model,
    /// The figures.
    pub stats: LearnStats,
    /// kp_t_norm over the grid `[i_t * ns + j_s]`.
    pub kp_t_norm: Vec<f64>,
    /// kp_s_norm over the grid.
    pub kp_s_norm: Vec<f64>,
    /// Each demo's smoothed joint variables on the grid, `[(i_t * ns + j_s) * 4 + v]` (rad, m).
    pub demo_surfaces: Vec<Vec<f64>>,
    /// Their t-derivatives (per unit normalised time), same layout.
    pub demo_velocities: Vec<Vec<f64>>,
    /// The reproduction from the mean initial shape.
    pub reproduction: Trajectory,
}

/// Fewest samples per demo the smoother needs.
pub fn min_samples(smoother: SmootherKind) -> usize {
    match smoother {
        SmootherKind::Polynomial { degree } => degree + 2,
        SmootherKind::PSpline { .. } => 6,
    }
}

/// Checks settings and recordings before any work; returns the warnings.
pub fn validate(rec: &Recordings, settings: &LearnSettings) -> Result<Vec<String>, LearnError> {
    settings.validate()?;
    prepare::validate_recordings(rec, min_samples(settings.smoother))
}

fn linspace(n: usize) -> Vec<f64> {
    (0..n).map(|i| i as f64 / (n - 1) as f64).collect()
}

/// Indices of `k` links evenly spread over `n` (all when `k >= n`).
fn pick(n: usize, k: usize) -> Vec<usize> {
    if k >= n {
        return (0..n).collect();
    }
    if k == 1 {
        return vec![n / 2];
    }
    let mut v: Vec<usize> = (0..k)
        .map(|i| (i * (n - 1) + (k - 1) / 2) / (k - 1))
        .collect();
    v.dedup();
    v
}

/// Learns the stiffness model from the recordings (stages 1-7 of the crate
/// docs). `progress` is called with the name of each stage as it starts.
pub fn learn(
    rec: &Recordings,
    settings: &LearnSettings,
    progress: &mut dyn FnMut(&str),
) -> Result<Learned, LearnError> {
    let warnings = validate(rec, settings)?;
    let start = Instant::now();
    let mut st = StageSeconds::default();
    let n = settings.links;

    progress("joint variables");
    let clock = Instant::now();
    let rest_length = match settings.rest_length {
        Some(l) => l,
        None => backend::estimate_rest_length(rec)?,
    };
    let base = backend::estimate_base(rec)?;
    let chain = ChainSpec {
        n_links: n,
        rest_length,
        base,
    };
    let demos = prepare::extract_all(rec, &chain)?;
    st.joints = clock.elapsed().as_secs_f64();

    progress("smoothing");
    let clock = Instant::now();
    let grid_t = linspace(settings.grid_t);
    let grid_s: Vec<f64> = (0..n).map(|i| backend::link_s(i, n)).collect();
    let (nt, ns) = (grid_t.len(), grid_s.len());
    let recorded: Vec<&[Vec<Point3<f64>>]> =
        rec.demos.iter().map(|d| d.markers.as_slice()).collect();
    let surfaces = smooth::smooth_all(
        &demos,
        &recorded,
        &chain,
        settings.smoother,
        &grid_t,
        &grid_s,
    )?;
    let fit_rmse = smooth::fit_rmse(&surfaces);
    st.smoothing = clock.elapsed().as_secs_f64();

    progress("GMM");
    let clock = Instant::now();
    let train = pick(ns, settings.train_s);
    let mut rows = Vec::with_capacity(surfaces.len() * nt * train.len() * COLUMNS.len());
    for s in &surfaces {
        for (i, &t) in grid_t.iter().enumerate() {
            for &j in &train {
                let o = (i * ns + j) * 4;
                rows.push(t);
                rows.push(grid_s[j]);
                rows.extend_from_slice(&s.values[o..o + 4]);
            }
        }
    }
    let n_rows = rows.len() / COLUMNS.len();
    let k = encode::effective_components(settings.components, n_rows, nt);
    let enc = encode::encode(
        rows,
        k,
        settings.max_iter,
        settings.tol,
        settings.reg,
        settings.seed,
    )?;
    st.gmm = clock.elapsed().as_secs_f64();

    progress("GMR");
    let clock = Instant::now();
    let reg = regress::regress(&enc.gmm, &enc.std, &grid_t, &grid_s)?;
    st.gmr = clock.elapsed().as_secs_f64();

    progress("gains");
    let clock = Instant::now();
    let duration_s = demos.iter().map(|d| d.duration).sum::<f64>() / demos.len() as f64;
    let dt = duration_s / (nt - 1) as f64;
    let ds = if ns > 1 {
        (grid_s[ns - 1] - grid_s[0]) / (ns - 1) as f64
    } else {
        1.0
    };
    let gt = gains::along_t(&reg.cov, nt, ns, dt, settings.r, settings.horizon)?;
    let gs = gains::along_s(&reg.cov, nt, ns, ds, settings.r, settings.horizon)?;
    st.gains = clock.elapsed().as_secs_f64();

    let c = &enc.std.centre;
    let sc = &enc.std.scale;
    let mean_phys: Vec<f64> = reg
        .mean
        .chunks_exact(4)
        .flat_map(|m| [0, 1, 2, 3].map(|v| m[v] * sc[v + 2] + c[v + 2]))
        .collect();
    let n_markers = rec.n_markers;
    let mut fr = vec![0.0; n_markers];
    let mut cnt = 0.0_f64;
    for d in &demos {
        for f in &d.fracs {
            for (a, b) in fr.iter_mut().zip(f) {
                *a += b;
            }
            cnt += 1.0;
        }
    }
    fr.iter_mut().for_each(|v| *v /= cnt.max(1.0));
    let q = base.rotation.quaternion();
    let model = Model {
        format: MODEL_FORMAT.into(),
        version: MODEL_VERSION,
        settings: LearnSettings {
            components: k,
            ..settings.clone()
        },
        links: n,
        rest_length,
        base: BasePose {
            translation: [base.translation.x, base.translation.y, base.translation.z],
            rotation: [q.w, q.i, q.j, q.k],
        },
        markers: n_markers,
        marker_fractions: fr,
        duration_s,
        demos: rec.demos.len(),
        grid_t: grid_t.clone(),
        grid_s: grid_s.clone(),
        standardisation: enc.std.clone(),
        gmm: enc.gmm.clone(),
        mean: mean_phys,
        cov: reg.cov,
        along_t: GainField {
            kp: gt.kp,
            kv: gt.kv,
            step: dt,
        },
        along_s: GainField {
            kp: gs.kp,
            kv: gs.kv,
            step: ds,
        },
    };

    progress("reproduction");
    let clock = Instant::now();
    let reproduction = reproduce::reproduce(&model, &Perturbation::default())?;
    let (reproduction_rmse, demo_spread_rmse) = reproduction_error(rec, &demos, &reproduction);
    st.reproduction = clock.elapsed().as_secs_f64();

    let norm = settings.norm;
    let kp_t_norm: Vec<f64> = model
        .along_t
        .kp
        .iter()
        .map(|k| matrix_scalar(k, norm))
        .collect();
    let kp_s_norm: Vec<f64> = model
        .along_s
        .kp
        .iter()
        .map(|k| matrix_scalar(k, norm))
        .collect();
    let ee = settings.explore_end;
    let stats = LearnStats {
        demos: rec.demos.len(),
        markers: n_markers,
        links: n,
        components: k,
        fit_rmse,
        reproduction_rmse,
        demo_spread_rmse,
        kp_t_contrast_distal: contrast(&kp_t_norm, &grid_t, &grid_s, ee, (0.5, 1.0)),
        kp_t_contrast_proximal: contrast(&kp_t_norm, &grid_t, &grid_s, ee, (0.0, 0.5 - 1e-9)),
        kp_s_contrast_distal: contrast(&kp_s_norm, &grid_t, &grid_s, ee, (0.5, 1.0)),
        rest_length,
        duration_s,
        gmm_iterations: enc.iterations,
        gmm_converged: enc.converged,
        gmm_avg_log_likelihood: enc.avg_log_likelihood,
        gmm_rows: n_rows,
        stage_seconds: st,
        learn_seconds: start.elapsed().as_secs_f64(),
        warnings,
    };
    Ok(Learned {
        model,
        stats,
        kp_t_norm,
        kp_s_norm,
        demo_velocities: surfaces.iter().map(|s| s.d_dt.clone()).collect(),
        demo_surfaces: surfaces.into_iter().map(|s| s.values).collect(),
        reproduction,
    })
}

/// RMS distance of the reproduced markers from the demos' mean markers at the
/// same normalised times, and the demos' own RMS spread about that mean.
fn reproduction_error(
    rec: &Recordings,
    demos: &[prepare::DemoJoints],
    traj: &Trajectory,
) -> (f64, f64) {
    let mut sq = 0.0;
    let mut spread = 0.0;
    let mut n = 0usize;
    let mut ns = 0usize;
    for (i, &t) in traj.t.iter().enumerate() {
        let each: Vec<Vec<Point3<f64>>> = rec
            .demos
            .iter()
            .zip(demos)
            .map(|(d, dj)| markers_at(&dj.t, &d.markers, t))
            .collect();
        let m = rec.n_markers;
        for mk in 0..m {
            let mean = each
                .iter()
                .map(|e| e[mk].coords)
                .sum::<nalgebra::Vector3<f64>>()
                / each.len() as f64;
            if let Some(p) = traj.markers.get(i).and_then(|v| v.get(mk)) {
                sq += (nalgebra::Vector3::new(p[0], p[1], p[2]) - mean).norm_squared();
                n += 1;
            }
            for e in &each {
                spread += (e[mk].coords - mean).norm_squared();
                ns += 1;
            }
        }
    }
    (
        (sq / n.max(1) as f64).sqrt(),
        (spread / ns.max(1) as f64).sqrt(),
    )
}

#[cfg(test)]
mod tests {
    use super::pick;

    #[test]
    fn picks_spread_over_links() {
        assert_eq!(pick(5, 10), vec![0, 1, 2, 3, 4]);
        assert_eq!(pick(50, 3), vec![0, 25, 49]);
        assert_eq!(pick(7, 1), vec![3]);
        let p = pick(50, 20);
        assert_eq!(p.len(), 20);
        assert_eq!((p[0], p[19]), (0, 49));
    }
}
