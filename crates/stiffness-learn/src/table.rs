//! The rows of stiffness.csv.

use crate::gains::{matrix_scalar, variability};
use crate::reproduce::JOINT_NAMES;
use crate::{Model, NormKind};

/// The header and rows of stiffness.csv: one row per grid point (t, s) with
/// `t, s, kp_t_norm, kp_s_norm, kv_t_norm, kv_s_norm`, the diagonal of both
/// stiffness matrices per joint variable (`kp_t_theta_x`, ...; a diagonal
/// entry is the same in standardised and physical units), and the GMR mean and
/// standard deviation per joint variable (rad, m), and `variability`: the
/// GMR variability the norm follows ([`variability`](crate::variability),
/// standardised units; for the spectral norm the square root of the
/// smallest eigenvalue of the covariance). Norms use `norm`.
pub fn stiffness_table(model: &Model, norm: NormKind) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut header: Vec<String> = ["t", "s", "kp_t_norm", "kp_s_norm", "kv_t_norm", "kv_s_norm"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for sys in ["kp_t", "kp_s"] {
        header.extend(JOINT_NAMES.iter().map(|n| format!("{sys}_{n}")));
    }
    header.extend(JOINT_NAMES.iter().map(|n| format!("mean_{n}")));
    header.extend(JOINT_NAMES.iter().map(|n| format!("std_{n}")));
    header.push("variability".to_string());
    let (t_sys, s_sys) = (model.along_t(), model.along_s());
    let std = model.joint_std();
    let mut rows = Vec::with_capacity(model.grid_t().len() * model.grid_s().len());
    for (i, &t) in model.grid_t().iter().enumerate() {
        for (j, &s) in model.grid_s().iter().enumerate() {
            let (kp_t, kp_s) = (t_sys.kp().at(i, j), s_sys.kp().at(i, j));
            let mut r = vec![
                t,
                s,
                matrix_scalar(kp_t, norm),
                matrix_scalar(kp_s, norm),
                matrix_scalar(t_sys.kv().at(i, j), norm),
                matrix_scalar(s_sys.kv().at(i, j), norm),
            ];
            r.extend((0..4).map(|v| kp_t[(v, v)]));
            r.extend((0..4).map(|v| kp_s[(v, v)]));
            r.extend(model.mean().at(i, j).iter());
            r.extend(std.at(i, j).iter());
            r.push(variability(model.cov().at(i, j), norm));
            rows.push(r);
        }
    }
    (header, rows)
}
