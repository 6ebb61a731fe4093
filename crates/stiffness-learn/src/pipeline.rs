//! The whole method, stage by stage, with timings: [`learn`].

use std::time::Instant;

use continuum_kinematics::Chain;
use nalgebra::{Point3, Vector4};
use serde::Serialize;
use ts_grid::Grid;

use crate::align::{self, Alignment};
use crate::components::{self, ComponentSelection};
use crate::error::Stage;
use crate::gains::{self, contrast};
use crate::metrics::{ReproductionMetrics, reproduction_metrics};
use crate::model::{Model, ModelParts};
use crate::prepare;
use crate::reproduce::{self, Perturbation, Trajectory};
use crate::warnings::{self, LearnWarning};
use crate::{
    EmStart, LearnError, Recordings, ValidLearnSettings, encode, kinematics, regress, smooth,
};

/// Wall-clock seconds of each stage.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct StageSeconds {
    /// Temporal alignment (0 without).
    pub alignment: f64,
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
    /// The reproduction from the mean initial shape against the demos' mean
    /// (m): all markers over the whole task, and the tip over the task, the
    /// final phase and at t = 1, each with the demos' own spread for scale.
    /// Serialised as its fields (`reproduction_rmse`, `tip_error_final`, ...).
    #[serde(flatten)]
    pub reproduction: ReproductionMetrics,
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
    /// Every EM start (`n_init` of them; the kept one marked), with its
    /// log-likelihood and the distal contrast its model gives.
    pub em_starts: Vec<EmStart>,
    /// Stage timings.
    pub stage_seconds: StageSeconds,
    /// Total computation time (s).
    pub learn_seconds: f64,
    /// What the run met and got past, in the order the stages met it
    /// (serialised as their texts).
    pub warnings: Vec<LearnWarning>,
    /// Where each demo's own t = 0.25, 0.5, 0.75 landed (stage 0).
    pub alignment: AlignmentStats,
    /// The scores behind K when it was chosen from the data.
    pub selection: Option<ComponentSelection>,
}

/// The summary of stage 0: the method and each demo's quartiles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlignmentStats {
    /// `none`, `dtw` or `landmarks`.
    pub method: &'static str,
    /// One entry per demo, in the order of the recordings.
    pub demos: Vec<DemoQuartiles>,
}

/// Where one demo's own t = 0.25, 0.5, 0.75 landed on the common timeline.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DemoQuartiles {
    /// The demo's id.
    pub demo: i64,
    /// Aligned times of its own quartiles.
    pub quartiles: [f64; 3],
}

impl AlignmentStats {
    fn of(a: &Alignment) -> Self {
        Self {
            method: a.method.name(),
            demos: a
                .demos
                .iter()
                .map(|d| DemoQuartiles {
                    demo: d.demo,
                    quartiles: d.quartiles(),
                })
                .collect(),
        }
    }
}

/// Everything a learning run produces.
#[derive(Debug, Clone)]
pub struct Learned {
    model: Model,
    stats: LearnStats,
    kp_t_norm: Grid<f64>,
    kp_s_norm: Grid<f64>,
    demo_surfaces: Vec<Grid<Vector4<f64>>>,
    demo_velocities: Vec<Grid<Vector4<f64>>>,
    reproduction: Trajectory,
    alignment: Alignment,
}

impl Learned {
    /// The model (what `reproduce` needs).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The model, without the rest.
    pub fn into_model(self) -> Model {
        self.model
    }

    /// The figures of the run.
    pub fn stats(&self) -> &LearnStats {
        &self.stats
    }

    /// The scalar ([`LearnSettings::norm`](crate::LearnSettings::norm)) of the
    /// time-directed stiffness Kp over the grid.
    pub fn kp_t_norm(&self) -> &Grid<f64> {
        &self.kp_t_norm
    }

    /// The same for the arm-index-directed system.
    pub fn kp_s_norm(&self) -> &Grid<f64> {
        &self.kp_s_norm
    }

    /// Each demo's smoothed joint variables on the grid (rad, m).
    pub fn demo_surfaces(&self) -> &[Grid<Vector4<f64>>] {
        &self.demo_surfaces
    }

    /// Their t-derivatives (per unit normalised time).
    pub fn demo_velocities(&self) -> &[Grid<Vector4<f64>>] {
        &self.demo_velocities
    }

    /// The reproduction from the mean initial shape.
    pub fn reproduction(&self) -> &Trajectory {
        &self.reproduction
    }

    /// Stage 0: every demo's warp onto the common timeline.
    pub fn alignment(&self) -> &Alignment {
        &self.alignment
    }
}

/// Checks the recordings against the settings before any work (at least one
/// demo, three markers, consistent samples, finite numbers, increasing times,
/// enough samples for the smoother); returns the warnings about the
/// recordings ([`LearnWarning::SingleDemonstration`]). [`learn`] runs it too
/// and starts its own warnings with these; call it first to report problems
/// before preparing anything else.
///
/// # Errors
/// [`LearnError::InvalidDemos`] naming the demo and sample.
pub fn check_recordings(
    rec: &Recordings,
    settings: &ValidLearnSettings,
) -> Result<Vec<LearnWarning>, LearnError> {
    prepare::check_recordings(rec, settings.smoother.min_samples())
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

/// Mean fraction of the arm's length of each marker over every sample.
fn mean_marker_fractions(demos: &[prepare::DemoJoints], n_markers: usize) -> Vec<f64> {
    let mut fr = vec![0.0; n_markers];
    let mut cnt = 0.0_f64;
    for d in demos {
        for f in &d.fracs {
            for (a, b) in fr.iter_mut().zip(f) {
                *a += b;
            }
            cnt += 1.0;
        }
    }
    fr.iter_mut().for_each(|v| *v /= cnt.max(1.0));
    fr
}

/// Learns the stiffness model from the recordings (stages 1-7 of the crate
/// docs). `progress` is called with the name of each stage as it starts.
/// Runs on rayon's current thread pool.
///
/// # Errors
/// Bad recordings ([`LearnError::InvalidDemos`], before any work), or a
/// stage's failure with its cause ([`LearnError::is_input_error`] tells which).
pub fn learn(
    rec: &Recordings,
    settings: &ValidLearnSettings,
    progress: &mut dyn FnMut(&str),
) -> Result<Learned, LearnError> {
    let mut warnings = check_recordings(rec, settings)?;
    let start = Instant::now();
    let mut st = StageSeconds::default();
    let n = settings.links;

    let clock = Instant::now();
    let rest_length = match settings.rest_length {
        Some(l) => l,
        None => kinematics::estimate_rest_length(rec)?,
    };
    st.joints = clock.elapsed().as_secs_f64();
    progress("alignment");
    let clock = Instant::now();
    let aligned = align::align(rec, &settings.align, rest_length)?;
    warnings.extend(aligned.warnings.into_iter().map(LearnWarning::Alignment));
    let alignment = aligned.alignment;
    let rec = &aligned.recordings;
    st.alignment = clock.elapsed().as_secs_f64();

    progress("joint variables");
    let clock = Instant::now();
    warnings.extend(warnings::rest_length_warning(
        rest_length,
        settings.rest_length.is_none(),
    ));
    let base = kinematics::base_pose(rec, &settings.base_frame)?;
    let chain = Chain::new(n, rest_length, base)
        .map_err(kinematics::kin_error(Stage::JointVariables, "the chain"))?;
    let demos = prepare::extract_all(rec, &chain)?;
    st.joints += clock.elapsed().as_secs_f64();

    progress("smoothing");
    let clock = Instant::now();
    let grid_t = linspace(settings.grid.grid_t);
    let grid_s: Vec<f64> = (0..n).map(|i| continuum_kinematics::link_s(i, n)).collect();
    let (nt, ns) = (grid_t.len(), grid_s.len());
    let recorded: Vec<&[Vec<Point3<f64>>]> =
        rec.demos.iter().map(|d| d.markers.as_slice()).collect();
    let job = smooth::SmoothingJob {
        chain: &chain,
        smoother: settings.smoother,
        grid_t: &grid_t,
        grid_s: &grid_s,
    };
    let surfaces = smooth::smooth_all(&job, &demos, &recorded)?;
    let fit_rmse = smooth::fit_rmse(&surfaces);
    st.smoothing = clock.elapsed().as_secs_f64();

    progress("GMM");
    let clock = Instant::now();
    let train = pick(ns, settings.grid.train_s);
    let mut rows: Vec<encode::Row> = Vec::with_capacity(surfaces.len() * nt * train.len());
    for s in &surfaces {
        for (i, &t) in grid_t.iter().enumerate() {
            for &j in &train {
                let v = s.values.at(i, j);
                rows.push([t, grid_s[j], v[0], v[1], v[2], v[3]]);
            }
        }
    }
    let n_rows = rows.len();
    let (enc, selection) = match settings.gmm.auto {
        None => {
            let k = encode::effective_components(settings.gmm.components, n_rows, nt);
            (encode::encode(rows, k, &settings.gmm)?, None)
        }
        Some(range) => {
            let capped = range.capped(encode::effective_components(range.max, n_rows, nt));
            if capped != range {
                warnings.push(LearnWarning::ComponentRangeCapped {
                    requested: (range.min, range.max),
                    used: (capped.min, capped.max),
                    rows: n_rows,
                    grid_t: nt,
                });
            }
            let (enc, sel) = components::encode_selected(rows, capped, &settings.gmm)?;
            (enc, Some(sel))
        }
    };
    let k = enc.gmm.n_components();
    st.gmm = clock.elapsed().as_secs_f64();
    // With --components auto the range warning above says what was capped.
    if settings.gmm.auto.is_none() {
        warnings.extend(warnings::components_warning(
            settings.gmm.components,
            k,
            n_rows,
            nt,
        ));
    }
    warnings.extend(warnings::em_warning(
        enc.converged,
        enc.iterations,
        &enc.history,
        settings.gmm.tol,
    ));
    let degenerate = warnings::degenerate_in(&enc.gmm, &enc.std, settings.gmm.reg);
    if !degenerate.is_empty() {
        warnings.push(LearnWarning::DegenerateComponents(degenerate));
    }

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
    let along_t = gains::along_t(&reg.cov, dt, &settings.lqr)?;
    let along_s = gains::along_s(&reg.cov, ds, &settings.lqr)?;
    st.gains = clock.elapsed().as_secs_f64();
    let ee = settings.explore_end();
    let distal = |kp_t: &Grid<f64>| contrast(kp_t, &grid_t, &grid_s, ee, (0.5, 1.0));
    // The other starts' contrasts (GMR and gains along t of each; counted
    // in the GMM stage's time).
    let clock = Instant::now();
    let mut em_starts = Vec::with_capacity(enc.starts.len());
    for (i, run) in enc.starts.iter().enumerate() {
        let mut start = run.start.clone();
        start.kp_t_contrast_distal = if i == enc.kept {
            distal(&along_t.kp_scalar(settings.norm))
        } else {
            let r = regress::regress(&run.gmm, &enc.std, &grid_t, &grid_s)?;
            distal(&gains::along_t(&r.cov, dt, &settings.lqr)?.kp_scalar(settings.norm))
        };
        em_starts.push(start);
    }
    st.gmm += clock.elapsed().as_secs_f64();

    let (c, sc) = (enc.std.centre(), enc.std.scale());
    let mean_phys = reg
        .mean
        .map(|m| Vector4::from_fn(|v, _| m[v] * sc[v + 2] + c[v + 2]));
    let model = Model::from_parts(ModelParts {
        settings: settings.clone().with_components(k),
        chain,
        markers: rec.n_markers,
        marker_fractions: mean_marker_fractions(&demos, rec.n_markers),
        duration_s,
        demos: rec.demos.len(),
        grid_t: grid_t.clone(),
        grid_s: grid_s.clone(),
        standardisation: enc.std.clone(),
        gmm: enc.gmm,
        mean: mean_phys,
        cov: reg.cov,
        along_t,
        along_s,
    });

    progress("reproduction");
    let clock = Instant::now();
    let reproduction = reproduce::reproduce(&model, &Perturbation::default())?;
    let metrics = reproduction_metrics(rec, &reproduction)?;
    st.reproduction = clock.elapsed().as_secs_f64();

    let norm = settings.norm;
    let kp_t_norm = model.along_t().kp_scalar(norm);
    let kp_s_norm = model.along_s().kp_scalar(norm);
    let stats = LearnStats {
        demos: rec.demos.len(),
        markers: rec.n_markers,
        links: n,
        components: k,
        fit_rmse,
        reproduction: metrics,
        kp_t_contrast_distal: distal(&kp_t_norm),
        kp_t_contrast_proximal: contrast(&kp_t_norm, &grid_t, &grid_s, ee, (0.0, 0.5 - 1e-9)),
        kp_s_contrast_distal: contrast(&kp_s_norm, &grid_t, &grid_s, ee, (0.5, 1.0)),
        rest_length,
        duration_s,
        gmm_iterations: enc.iterations,
        gmm_converged: enc.converged,
        gmm_avg_log_likelihood: enc.avg_log_likelihood,
        gmm_rows: n_rows,
        em_starts,
        stage_seconds: st,
        learn_seconds: start.elapsed().as_secs_f64(),
        warnings,
        alignment: AlignmentStats::of(&alignment),
        selection,
    };
    let (demo_surfaces, demo_velocities) = surfaces.into_iter().map(|s| (s.values, s.d_dt)).unzip();
    Ok(Learned {
        model,
        stats,
        kp_t_norm,
        kp_s_norm,
        demo_surfaces,
        demo_velocities,
        reproduction,
        alignment,
    })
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
