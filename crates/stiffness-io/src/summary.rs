//! The summary of a learning run as `stiffness learn` prints it and writes
//! it to summary.json (docs/outputs.md): the statistics the library
//! computes and the settings used. The command line adds its files' keys;
//! the Python package's `Model.summary` is this value as it is.

use serde_json::{Value, json};
use stiffness_learn::{ComponentSelection, Learned, SmootherKind, ValidLearnSettings};

/// The summary of `l` learned with `settings`, with `warnings` (without
/// `warning: `) as the `warnings` key.
pub fn learn_summary(l: &Learned, settings: &ValidLearnSettings, warnings: &[String]) -> Value {
    let s = l.stats();
    let m = &s.reproduction;
    let smoother = match settings.smoother {
        SmootherKind::PSpline(p) => {
            json!({"kind": "pspline", "segments_t": p.segments_t, "segments_s": p.segments_s})
        }
        SmootherKind::Polynomial(p) => json!({"kind": "polynomial", "degree": p.degree}),
    };
    let mut summary = json!({
        "demos": s.demos,
        "markers": s.markers,
        "links": s.links,
        "components": s.components,
        "components_requested": settings.gmm.components,
        "fit_rmse": s.fit_rmse,
        "reproduction_rmse": m.reproduction_rmse,
        "demo_spread_rmse": m.demo_spread_rmse,
        "tip_error_task": m.tip_error_task,
        "tip_spread_task": m.tip_spread_task,
        "tip_error_final": m.tip_error_final,
        "tip_spread_final": m.tip_spread_final,
        "tip_error_end": m.tip_error_end,
        "tip_spread_end": m.tip_spread_end,
        "kp_t_contrast_distal": s.kp_t_contrast_distal,
        "kp_t_contrast_proximal": s.kp_t_contrast_proximal,
        "kp_s_contrast_distal": s.kp_s_contrast_distal,
        "contrast_windows": {"final": "t >= 0.8", "explore": format!("t <= {}", settings.explore_end()), "distal": "s >= 0.5", "proximal": "s < 0.5"},
        "rest_length": s.rest_length,
        "duration_s": s.duration_s,
        "smoother": smoother,
        "horizon": settings.lqr.horizon.name(),
        "terminal": settings.lqr.terminal.name(),
        "r": settings.lqr.r,
        "norm": settings.norm.name(),
        "grid_t": settings.grid.grid_t,
        "gmm_rows": s.gmm_rows,
        "gmm_iterations": s.gmm_iterations,
        "gmm_converged": s.gmm_converged,
        "gmm_avg_log_likelihood": s.gmm_avg_log_likelihood,
        "n_init": settings.gmm.n_init,
        "boundary_band": settings.gmm.boundary_band,
        "em_starts": s.em_starts,
        "base_frame": settings.base_frame.to_string(),
        "stage_seconds": s.stage_seconds,
        "learn_seconds": s.learn_seconds,
        "warnings": warnings,
        "alignment": s.alignment,
    });
    if let (Some(sel), Some(obj)) = (&s.selection, summary.as_object_mut()) {
        obj.insert("selection".into(), selection_json(sel));
    }
    summary
}

/// `{"criterion": "bic", "scores": {"K": bic, ...}, "chosen": K}`.
fn selection_json(sel: &ComponentSelection) -> Value {
    let scores: serde_json::Map<String, Value> = sel
        .scores
        .iter()
        .map(|(k, score)| (k.to_string(), json!(score)))
        .collect();
    json!({"criterion": sel.criterion, "scores": scores, "chosen": sel.chosen})
}
