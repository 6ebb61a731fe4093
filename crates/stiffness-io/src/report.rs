//! The HTML report of a learning run, for every front end that writes it
//! (`stiffness learn` / `stiffness demo`'s report.html, the Python package's
//! `Model.report`): the adapter between the two libraries, a learning run
//! (`stiffness_learn`) becoming the report's input
//! (`stiffness_report::ReportInput`; neither library knows the other), and
//! [`render`], the page and its figures.

use continuum_kinematics::LinkJoint;
use serde_json::Value;
use stiffness_learn::{
    AlignMethod, Learned, Model, Recordings, SmootherKind, ValidLearnSettings, normalised_times,
};
use stiffness_report::{
    AlignmentInput, ArmSnapshot, Component, Controller, DemoMarkers, DemoTiming, Ellipse2,
    JointVariable, ReportInput, Row, SelectionInput, sig4,
};

use crate::{Error, Result};

/// Start of the final phase of the task (as the summary's `tip_error_final`).
const FINAL_PHASE: f64 = 0.8;

/// Times at which the report draws the mean arm shape, one per phase of the task:
/// inside the exploration (ending at `explore_end`), the approach, the final hold
/// and the end of the task.
fn snapshot_times(explore_end: f64) -> [f64; 4] {
    let e = explore_end.clamp(0.0, FINAL_PHASE);
    [0.5 * e, 0.5 * (e + FINAL_PHASE), 0.9, 1.0]
}

/// Text with every number in it (a whitespace-separated token that parses as a
/// decimal with a fraction) cut to 4 significant digits.
fn round_numbers_in(text: &str) -> String {
    text.split(' ')
        .map(|tok| match tok.parse::<f64>() {
            Ok(v) if tok.contains('.') => sig4(v),
            _ => tok.to_string(),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Units of the joint variables, in [`stiffness_learn::JOINT_NAMES`] order.
const UNITS: [&str; 4] = ["rad", "rad", "rad", "m"];
/// How the figures name the joint variables (the files' columns keep the
/// lower-case `dl` of [`stiffness_learn::JOINT_NAMES`]; figures and captions
/// write dL).
const LABELS: [&str; 4] = ["theta_x", "theta_y", "theta_z", "dL"];

/// Segments of each warp curve drawn in the report.
const WARP_POINTS: usize = 50;

/// Flattens JSON into labelled rows: nested objects give dotted names, strings
/// are shown as they are, everything else as compact JSON; `null` alone gives
/// no row.
fn rows_of(value: &Value) -> Vec<Row> {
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
        Value::String(s) => out.push(Row::new(prefix, round_numbers_in(s))),
        Value::Number(n) => out.push(Row::new(
            prefix,
            n.as_i64()
                .map(|i| i.to_string())
                .or_else(|| n.as_u64().map(|u| u.to_string()))
                .unwrap_or_else(|| n.as_f64().map_or_else(|| n.to_string(), sig4)),
        )),
        Value::Array(items) if items.iter().all(Value::is_number) => {
            let v: Vec<String> = items
                .iter()
                .map(|x| x.as_f64().map_or_else(|| x.to_string(), sig4))
                .collect();
            out.push(Row::new(prefix, format!("[{}]", v.join(", "))));
        }
        other => out.push(Row::new(prefix, other)),
    }
}

/// The settings of a run as the command line's options (`--horizon finite`,
/// `--smoother pspline`, ...), values with 4 significant digits.
fn settings_rows(s: &ValidLearnSettings) -> Vec<Row> {
    let mut rows = vec![
        Row::new("--links", s.links),
        Row::new("--components", s.gmm.components),
    ];
    match s.smoother {
        SmootherKind::PSpline(p) => rows.extend([
            Row::new("--smoother", "pspline"),
            Row::new("--segments-t", p.segments_t),
            Row::new("--segments-s", p.segments_s),
        ]),
        SmootherKind::Polynomial(p) => rows.extend([
            Row::new("--smoother", "polynomial"),
            Row::new("--degree", p.degree),
        ]),
    }
    rows.extend([
        Row::new("--horizon", s.lqr.horizon),
        Row::new("--terminal", s.lqr.terminal),
        Row::new("--r", sig4(s.lqr.r)),
        Row::new("--grid-t", s.grid.grid_t),
        Row::new("--train-s", s.grid.train_s),
        Row::new("--norm", s.norm),
        Row::new(
            "--rest-length",
            s.rest_length
                .map_or_else(|| "estimated from the data".to_string(), sig4),
        ),
        Row::new("--explore-end", sig4(s.explore_end())),
        Row::new("--max-iter", s.gmm.max_iter),
        Row::new("--tol", sig4(s.gmm.tol)),
        Row::new("--reg", sig4(s.gmm.reg)),
        Row::new("--seed", s.gmm.seed),
    ]);
    rows
}

/// The GMM's components in physical units, in all six dimensions (t, s, joint
/// variables).
fn components_of(m: &Model) -> Vec<Component> {
    let (centre, scale) = (m.standardisation().centre(), m.standardisation().scale());
    let gmm = m.gmm();
    let d = centre.len();
    (0..gmm.n_components())
        .map(|k| {
            let (mu, c) = (gmm.mean(k), gmm.covariance(k));
            Component {
                weight: gmm.weights()[k],
                mean: (0..d).map(|a| mu[a] * scale[a] + centre[a]).collect(),
                cov: (0..d * d)
                    .map(|i| {
                        let (a, b) = (i / d, i % d);
                        c[(a, b)] * scale[a] * scale[b]
                    })
                    .collect(),
            }
        })
        .collect()
}

/// The mean arm shape at the grid time nearest `t`, with the frames at its
/// points (base and link ends) and the stiffness colours of `colours`.
fn mean_snapshot(
    m: &Model,
    t: f64,
    colours: &dyn Fn(usize, usize) -> Vec<f64>,
) -> Result<ArmSnapshot> {
    let mean = m.arm_shape(t).map_err(Error::other)?;
    let joints: Vec<LinkJoint> = mean
        .joints
        .iter()
        .map(|j| LinkJoint::from_array([j[0], j[1], j[2], j[3]]))
        .collect();
    let frames = m
        .chain()
        .and_then(|c| c.forward(&joints))
        .map(|shape| {
            shape
                .frames()
                .iter()
                .map(|f| {
                    let r = f.rotation.to_rotation_matrix();
                    let r = r.matrix();
                    [0, 1, 2].map(|i| [0, 1, 2].map(|j| r[(i, j)]))
                })
                .collect()
        })
        .unwrap_or_default();
    Ok(ArmSnapshot {
        t: mean.t,
        stiffness: colours(mean.t_index, mean.shape.points.len()),
        frames,
        points: mean.shape.points,
    })
}

/// Every field of the report's input from a learning run, its recordings and
/// its summary.
pub fn report_input(
    learned: &Learned,
    rec: &Recordings,
    summary: &Value,
    title: &str,
) -> Result<ReportInput> {
    let m = learned.model();
    let ns = m.grid_s().len();
    let std = m.joint_std();
    let joints = (0..4)
        .map(|v| JointVariable {
            name: LABELS[v].into(),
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
    let arm_snapshots = snapshot_times(m.settings().explore_end())
        .iter()
        .map(|&t| mean_snapshot(m, t, &colours))
        .collect::<Result<Vec<_>>>()?;
    // The GMR mean path: the mean shape at every grid time (no frames needed).
    let mean_path = m
        .grid_t()
        .iter()
        .map(|&t| {
            let mean = m.arm_shape(t).map_err(Error::other)?;
            Ok(ArmSnapshot {
                t: mean.t,
                points: mean.shape.points,
                stiffness: Vec::new(),
                frames: Vec::new(),
            })
        })
        .collect::<Result<Vec<_>>>()?;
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
            frames: Vec::new(),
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
    let settings = m.settings();
    let diag = |kp: &stiffness_learn::Grid<stiffness_learn::Matrix4<f64>>| -> Vec<_> {
        (0..4).map(|v| kp.map(|k| k[(v, v)])).collect()
    };
    let warnings = summary
        .get("warnings")
        .and_then(Value::as_array)
        .map(|w| {
            w.iter()
                .map(|x| x.as_str().map_or_else(|| x.to_string(), str::to_string))
                .collect()
        })
        .unwrap_or_default();
    Ok(ReportInput {
        title: title.into(),
        summary: rows_of(summary),
        settings: settings_rows(settings),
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
        explore_end: Some(settings.explore_end()),
        warnings,
        variability: Some(
            m.cov()
                .map(|c| stiffness_learn::variability(c, settings.norm)),
        ),
        gmm: components_of(m),
        kp_t_diag: diag(m.along_t().kp()),
        kp_s_diag: diag(m.along_s().kp()),
        mean_path,
        controller: Controller {
            horizon: settings.lqr.horizon.to_string(),
            terminal: settings.lqr.terminal.to_string(),
        },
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

/// The title of the report `stiffness learn` writes.
pub const LEARN_TITLE: &str = "Learned stiffness of the arm";

/// The report's files of a learning run, its recordings and its summary:
/// `report.html` first (self-contained, every figure inline), then each
/// figure as `figures/<name>.svg`.
pub fn render(
    learned: &Learned,
    rec: &Recordings,
    summary: &Value,
    title: &str,
) -> Result<Vec<(String, Vec<u8>)>> {
    let input = report_input(learned, rec, summary, title)?;
    let report =
        stiffness_report::render(&input).map_err(|e| Error::other(format!("report: {e}")))?;
    let mut files = vec![("report.html".to_string(), report.html.into_bytes())];
    files.extend(report.files);
    Ok(files)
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
                ("b.d", "[1, 2]"),
                ("e", "null"),
                ("f", "{}")
            ]
        );
        assert!(rows_of(&Value::Null).is_empty());
    }

    #[test]
    fn numbers_get_four_significant_digits() {
        assert_eq!(sig4(0.44546377083935695), "0.4455");
        assert_eq!(sig4(4.003125), "4.003");
        assert_eq!(sig4(25.0), "25");
        assert_eq!(sig4(0.0019395829144385362), "0.00194");
        assert_eq!(sig4(1.5e-7), "1.500e-7");
        assert_eq!(round_numbers_in("t <= 0.44546377083935695"), "t <= 0.4455");
        let rows = rows_of(&serde_json::json!({"x": 0.01627755404526021, "q": [0.25, 0.123456]}));
        assert_eq!(rows[0].value, "[0.25, 0.1235]");
        assert_eq!(rows[1].value, "0.01628");
    }

    #[test]
    fn settings_use_the_option_names() {
        let s = stiffness_learn::LearnSettings::default()
            .check()
            .expect("defaults are valid");
        let rows = settings_rows(&s);
        let get = |n: &str| rows.iter().find(|r| r.name == n).map(|r| r.value.clone());
        assert_eq!(get("--horizon").as_deref(), Some("finite"));
        assert_eq!(get("--smoother").as_deref(), Some("pspline"));
        assert_eq!(get("--terminal").as_deref(), Some("stationary"));
        assert!(rows.iter().all(|r| r.name.starts_with("--")));
    }
}
