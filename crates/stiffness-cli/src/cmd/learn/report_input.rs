//! The adapter between the two libraries: a learning run (`stiffness_learn`)
//! becomes the report's input (`stiffness_report::ReportInput`). Neither
//! library knows the other.

use serde_json::Value;
use stiffness_learn::{AlignMethod, JOINT_NAMES, Learned, Recordings, normalised_times};
use stiffness_report::{
    AlignmentInput, ArmSnapshot, DemoMarkers, DemoTiming, Ellipse2, JointVariable, ReportInput,
    Row, SelectionInput,
};

use crate::CliError;

/// Times at which the report draws the mean arm shape.
const SNAPSHOT_T: [f64; 7] = [0.0, 0.15, 0.3, 0.45, 0.6, 0.8, 1.0];

/// Units of the joint variables, in [`JOINT_NAMES`] order.
const UNITS: [&str; 4] = ["rad", "rad", "rad", "m"];

/// Segments of each warp curve drawn in the report.
const WARP_POINTS: usize = 50;

/// Flattens JSON into labelled rows: nested objects give dotted names, strings
/// are shown as they are, everything else as compact JSON; `null` alone gives
/// no row.
pub(crate) fn rows_of(value: &Value) -> Vec<Row> {
    let mut out = Vec::new();
    flatten("", value, &mut out);
    out
}

fn flatten(prefix: &str, value: &Value, out: &mut Vec<Row>) {
    match value {
        Value::Null if prefix.is_empty() => {}
        Value::Object(map) if !map.is_empty() => {
            for (k, v) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        }
        Value::String(s) => out.push(Row::new(prefix, s)),
        other => out.push(Row::new(prefix, other)),
    }
}

/// Every field of the report's input from a learning run, its recordings and
/// its summary.
pub(crate) fn report_input(
    learned: &Learned,
    rec: &Recordings,
    summary: &Value,
    title: &str,
) -> Result<ReportInput, CliError> {
    let m = learned.model();
    let ns = m.grid_s().len();
    let std = m.joint_std();
    let joints = (0..4)
        .map(|v| JointVariable {
            name: JOINT_NAMES[v].into(),
            unit: UNITS[v].into(),
            mean: m.mean().map(|x| x[v]),
            std: std.map(|x| x[v]),
            demos: learned
                .demo_surfaces()
                .iter()
                .map(|g| g.map(|x| x[v]))
                .collect(),
        })
        .collect();
    // The components projected on (t, s), in physical t and s.
    let (centre, scale) = (m.standardisation().centre(), m.standardisation().scale());
    let gmm = m.gmm();
    let components = (0..gmm.n_components())
        .map(|k| {
            let (mu, c) = (gmm.mean(k), gmm.covariance(k));
            let at = |a: usize, b: usize| c[(a, b)] * scale[a] * scale[b];
            Ellipse2 {
                mean: [mu[0] * scale[0] + centre[0], mu[1] * scale[1] + centre[1]],
                cov: [[at(0, 0), at(0, 1)], [at(1, 0), at(1, 1)]],
                weight: gmm.weights()[k],
            }
        })
        .collect();
    let kp_t = learned.kp_t_norm();
    // The stiffness of the link each point ends (the base point: link 0's).
    let colours = |i: usize, points: usize| -> Vec<f64> {
        (0..points)
            .map(|p| *kp_t.at(i, p.saturating_sub(1).min(ns - 1)))
            .collect()
    };
    let arm_snapshots = SNAPSHOT_T
        .iter()
        .map(|&t| {
            let mean = m.arm_shape(t).map_err(CliError::other)?;
            Ok(ArmSnapshot {
                t: mean.t,
                stiffness: colours(mean.t_index, mean.shape.points.len()),
                points: mean.shape.points,
            })
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    // The reproduction at every grid time (a smooth path, not a polyline
    // through the few snapshot times).
    let reproduction = learned
        .reproduction()
        .points
        .iter()
        .zip(m.grid_t())
        .enumerate()
        .map(|(i, (pts, &t))| ArmSnapshot {
            t,
            points: pts.clone(),
            stiffness: colours(i, pts.len()),
        })
        .collect();
    let demos = rec
        .demos
        .iter()
        .map(|d| DemoMarkers {
            id: d.id,
            t: normalised_times(&d.times),
            markers: d
                .markers
                .iter()
                .map(|s| s.iter().map(|p| [p.x, p.y, p.z]).collect())
                .collect(),
        })
        .collect();
    let settings = serde_json::to_value(m.settings()).map_err(CliError::other)?;
    Ok(ReportInput {
        title: title.into(),
        summary: rows_of(summary),
        settings: rows_of(&settings),
        grid_t: m.grid_t().to_vec(),
        grid_s: m.grid_s().to_vec(),
        duration_s: m.duration_s(),
        demos,
        joints,
        components,
        kp_t_norm: kp_t.clone(),
        kp_s_norm: learned.kp_s_norm().clone(),
        kp_s_unit: "1/(unit arm index)²".into(),
        arm_snapshots,
        reproduction,
        explore_end: Some(m.settings().explore_end()),
        alignment: timing_input(learned, rec),
        selection: learned.stats().selection.as_ref().map(|s| SelectionInput {
            criterion: s.criterion.into(),
            scores: s.scores.clone(),
            chosen: s.chosen,
        }),
    })
}

/// Every demo's warp and its tip's distance to its final position at own
/// and at aligned time; `None` without alignment.
fn timing_input(learned: &Learned, rec: &Recordings) -> Option<AlignmentInput> {
    let a = learned.alignment();
    if a.method == AlignMethod::None {
        return None;
    }
    let demos = rec
        .demos
        .iter()
        .zip(&a.demos)
        .map(|(d, w)| {
            let own_t = normalised_times(&d.times);
            let aligned_t = own_t.iter().map(|&t| w.warp.eval(t).unwrap_or(t)).collect();
            let tip = |k: usize| d.markers[k].last().map_or([0.0; 3], |p| [p.x, p.y, p.z]);
            let end = tip(d.markers.len().saturating_sub(1));
            let tip_distance = (0..d.markers.len())
                .map(|k| {
                    let p = tip(k);
                    (0..3).map(|c| (p[c] - end[c]).powi(2)).sum::<f64>().sqrt()
                })
                .collect();
            let warp = (0..=WARP_POINTS)
                .map(|i| {
                    let t = i as f64 / WARP_POINTS as f64;
                    [t, w.warp.eval(t).unwrap_or(t)]
                })
                .collect();
            DemoTiming {
                id: d.id,
                warp,
                own_t,
                aligned_t,
                tip_distance,
            }
        })
        .collect();
    Some(AlignmentInput {
        method: a.method.name().into(),
        demos,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_becomes_dotted_rows() {
        let v = serde_json::json!({"a": 1, "b": {"c": "x", "d": [1, 2]}, "e": null, "f": {}});
        let rows = rows_of(&v);
        let pairs: Vec<(&str, &str)> = rows
            .iter()
            .map(|r| (r.name.as_str(), r.value.as_str()))
            .collect();
        assert_eq!(
            pairs,
            vec![
                ("a", "1"),
                ("b.c", "x"),
                ("b.d", "[1,2]"),
                ("e", "null"),
                ("f", "{}")
            ]
        );
        assert!(rows_of(&Value::Null).is_empty());
    }
}
