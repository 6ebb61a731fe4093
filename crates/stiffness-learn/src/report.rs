//! What the HTML report is made from ([`stiffness_report::ReportInput`]), and
//! the rows of stiffness.csv.

use stiffness_report::{ArmSnapshot, DemoMarkers, Ellipse2, Grid, JointVariable, ReportInput};

use crate::backend::Recordings;
use crate::gains::matrix_scalar;
use crate::pipeline::Learned;
use crate::prepare::normalised_times;
use crate::reproduce::{JOINT_NAMES, chain_of, shape_points};
use crate::{LearnError, NormKind};

fn grid(nt: usize, ns: usize, values: Vec<f64>) -> Grid {
    Grid { nt, ns, values }
}

/// Times at which the report draws arm shapes.
const SNAPSHOT_T: [f64; 7] = [0.0, 0.15, 0.3, 0.45, 0.6, 0.8, 1.0];

fn nearest(grid_t: &[f64], t: f64) -> usize {
    grid_t
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()))
        .map_or(0, |(i, _)| i)
}

/// Fills every field of the report's input from a learning run.
pub fn report_input(
    learned: &Learned,
    rec: &Recordings,
    summary: serde_json::Value,
    title: &str,
) -> Result<ReportInput, LearnError> {
    let m = &learned.model;
    let (nt, ns) = (m.grid_t.len(), m.grid_s.len());
    let sc = &m.standardisation.scale;
    let units = ["rad", "rad", "rad", "m"];
    let joints = (0..4)
        .map(|v| JointVariable {
            name: JOINT_NAMES[v].into(),
            unit: units[v].into(),
            mean: grid(nt, ns, m.mean.chunks_exact(4).map(|x| x[v]).collect()),
            std: grid(
                nt,
                ns,
                m.cov
                    .chunks_exact(16)
                    .map(|c| c[v * 5].max(0.0).sqrt() * sc[v + 2])
                    .collect(),
            ),
            demos: learned
                .demo_surfaces
                .iter()
                .map(|s| grid(nt, ns, s.chunks_exact(4).map(|x| x[v]).collect()))
                .collect(),
        })
        .collect();
    let components = m
        .gmm
        .weights
        .iter()
        .zip(&m.gmm.means)
        .zip(&m.gmm.covariances)
        .map(|((w, mu), c)| {
            let d = mu.len();
            let at = |a: usize, b: usize| c.get(a * d + b).copied().unwrap_or(0.0) * sc[a] * sc[b];
            Ellipse2 {
                mean: [
                    mu.first().copied().unwrap_or(0.0) * sc[0] + m.standardisation.centre[0],
                    mu.get(1).copied().unwrap_or(0.0) * sc[1] + m.standardisation.centre[1],
                ],
                cov: [[at(0, 0), at(0, 1)], [at(1, 0), at(1, 1)]],
                weight: *w,
            }
        })
        .collect();
    let chain = chain_of(m);
    let mut arm_snapshots = Vec::new();
    let mut reproduction = Vec::new();
    for &t in &SNAPSHOT_T {
        let i = nearest(&m.grid_t, t);
        let joints: Vec<[f64; 4]> = (0..ns)
            .map(|j| {
                let o = (i * ns + j) * 4;
                [m.mean[o], m.mean[o + 1], m.mean[o + 2], m.mean[o + 3]]
            })
            .collect();
        let (pts, _) = shape_points(m, &chain, &joints)?;
        let stiff: Vec<f64> = (0..pts.len())
            .map(|p| learned.kp_t_norm[i * ns + p.saturating_sub(1).min(ns - 1)])
            .collect();
        arm_snapshots.push(ArmSnapshot {
            t: m.grid_t[i],
            points: pts,
            stiffness: stiff,
        });
    }
    // The reproduction is drawn at every grid time (a smooth path, not a polyline
    // through the few snapshot times).
    for (i, pts) in learned.reproduction.points.iter().enumerate() {
        let Some(&t) = m.grid_t.get(i) else { break };
        let stiff: Vec<f64> = (0..pts.len())
            .map(|p| learned.kp_t_norm[i * ns + p.saturating_sub(1).min(ns - 1)])
            .collect();
        reproduction.push(ArmSnapshot {
            t,
            points: pts.clone(),
            stiffness: stiff,
        });
    }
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
    Ok(ReportInput {
        title: title.into(),
        summary,
        settings: serde_json::to_value(&m.settings)
            .map_err(|e| LearnError::Model(e.to_string()))?,
        grid_t: m.grid_t.clone(),
        grid_s: m.grid_s.clone(),
        duration_s: m.duration_s,
        demos,
        joints,
        components,
        kp_t_norm: grid(nt, ns, learned.kp_t_norm.clone()),
        kp_s_norm: grid(nt, ns, learned.kp_s_norm.clone()),
        kp_s_unit: "1/(unit arm index)²".into(),
        arm_snapshots,
        reproduction,
        explore_end: Some(m.settings.explore_end),
    })
}

/// The header and rows of stiffness.csv: one row per grid point (t, s) with
/// `t, s, kp_t_norm, kp_s_norm, kv_t_norm, kv_s_norm`, the diagonal of both
/// stiffness matrices per joint variable (`kp_t_theta_x`, ...; a diagonal
/// entry is the same in standardised and physical units), and the GMR mean and
/// standard deviation per joint variable (rad, m). Norms use `norm`.
pub fn stiffness_table(learned: &Learned, norm: NormKind) -> (Vec<String>, Vec<Vec<f64>>) {
    let m = &learned.model;
    let ns = m.grid_s.len();
    let mut header: Vec<String> = ["t", "s", "kp_t_norm", "kp_s_norm", "kv_t_norm", "kv_s_norm"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for sys in ["kp_t", "kp_s"] {
        header.extend(JOINT_NAMES.iter().map(|n| format!("{sys}_{n}")));
    }
    header.extend(JOINT_NAMES.iter().map(|n| format!("mean_{n}")));
    header.extend(JOINT_NAMES.iter().map(|n| format!("std_{n}")));
    let sc = &m.standardisation.scale;
    let mut rows = Vec::with_capacity(m.grid_len());
    for (i, &t) in m.grid_t.iter().enumerate() {
        for (j, &s) in m.grid_s.iter().enumerate() {
            let g = i * ns + j;
            let mut r = vec![
                t,
                s,
                matrix_scalar(&m.along_t.kp[g], norm),
                matrix_scalar(&m.along_s.kp[g], norm),
                matrix_scalar(&m.along_t.kv[g], norm),
                matrix_scalar(&m.along_s.kv[g], norm),
            ];
            r.extend((0..4).map(|v| m.along_t.kp[g][v * 5]));
            r.extend((0..4).map(|v| m.along_s.kp[g][v * 5]));
            r.extend_from_slice(&m.mean[g * 4..g * 4 + 4]);
            r.extend((0..4).map(|v| m.cov[g * 16 + v * 5].max(0.0).sqrt() * sc[v + 2]));
            rows.push(r);
        }
    }
    (header, rows)
}
