//! `stiffness joints` (CONTRACT.md): joint variables of an N-link chain from
//! recorded marker positions, sample by sample, with no smoothing across
//! samples.
//!
//! The base frame comes from [`continuum_kinematics::estimate_base`] and the
//! rest length from [`continuum_kinematics::estimate_rest_length`] unless
//! `--rest-length` gives it. `roundtrip_rmse` is the root mean square, over
//! every recorded marker of every sample, of the Euclidean distance between
//! the marker and the point at the same arc length on the chain rebuilt by
//! forward kinematics from the written joint variables.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use continuum_kinematics::{
    JointExtractor, SampleJoints, estimate_base, estimate_rest_length, link_s,
};
use rayon::prelude::*;
use serde_json::json;

use super::demos_csv::read_demos;
use crate::output::{print_summary, write_csv};
use crate::{CliError, Context};

/// Arguments of `stiffness joints`.
#[derive(Debug, Args)]
pub struct JointsArgs {
    /// Recorded markers: columns demo, time, marker, x, y, z.
    #[arg(long, value_name = "DEMOS.csv")]
    pub demos: PathBuf,
    /// Number of links of the chain.
    #[arg(long, value_name = "N")]
    pub links: usize,
    /// Output: one row per (demo, sample, link).
    #[arg(long, value_name = "JOINTS.csv")]
    pub out: PathBuf,
    /// Rest length of the arm in metres (default: estimated from the data,
    /// the median arc length of the samples' marker curves).
    #[arg(long, value_name = "METRES")]
    pub rest_length: Option<f64>,
}

/// Output columns of JOINTS.csv.
const COLUMNS: [&str; 9] = [
    "demo", "time", "t", "link", "s", "theta_x", "theta_y", "theta_z", "dl",
];

/// Runs `joints`.
pub fn run(args: &JointsArgs, _ctx: &Context) -> Result<(), CliError> {
    if args.links == 0 {
        return Err(CliError::input("--links must be at least 1"));
    }
    if let Some(l) = args.rest_length
        && !(l.is_finite() && l > 0.0)
    {
        return Err(CliError::input(format!(
            "--rest-length must be a positive number of metres, got {l}"
        )));
    }
    let rec = read_demos(&args.demos)?;
    let src = args.demos.display().to_string();
    let n = args.links;

    let start = Instant::now();
    let base = estimate_base(&rec).map_err(|e| CliError::input_at(&src, e))?;
    let rest_length = match args.rest_length {
        Some(l) => l,
        None => estimate_rest_length(&rec).map_err(|e| CliError::input_at(&src, e))?,
    };
    let extractor = JointExtractor::new(n, rest_length, base).map_err(CliError::input)?;
    let samples: Vec<_> = rec
        .demos
        .iter()
        .flat_map(|d| {
            d.markers
                .iter()
                .zip(&d.times)
                .map(move |(m, t)| (d.id, *t, m))
        })
        .collect();
    let results: Vec<Result<(SampleJoints, f64), CliError>> = samples
        .par_iter()
        .map_init(Vec::new, |scratch, (demo, time, markers)| {
            let at = |e| CliError::input(format!("{src}: demo {demo}, time {time}: {e}"));
            let sj = extractor.extract_with(markers, scratch).map_err(at)?;
            let shape = extractor.chain().forward(&sj.joints).map_err(at)?;
            let sse: f64 = markers
                .iter()
                .zip(&sj.marker_arclengths)
                .map(|(m, s)| (shape.point_at_arclength(*s) - m).norm_squared())
                .sum();
            Ok((sj, sse))
        })
        .collect();
    let mut joints = Vec::with_capacity(results.len());
    let mut sse = 0.0;
    for r in results {
        let (sj, e) = r?;
        sse += e;
        joints.push(sj);
    }
    let n_points = (samples.len() * rec.n_markers).max(1);
    let roundtrip_rmse = (sse / n_points as f64).sqrt();
    let seconds = start.elapsed().as_secs_f64();

    let mut rows: Vec<[f64; 9]> = Vec::with_capacity(samples.len() * n);
    let mut it = joints.iter();
    for d in &rec.demos {
        let (t0, t1) = (
            d.times.first().copied().unwrap_or(0.0),
            d.times.last().copied().unwrap_or(1.0),
        );
        let span = if t1 > t0 { t1 - t0 } else { 1.0 };
        for &time in &d.times {
            let Some(sj) = it.next() else { break };
            let t = (time - t0) / span;
            for (k, j) in sj.joints.iter().enumerate() {
                rows.push([
                    d.id as f64,
                    time,
                    t,
                    k as f64,
                    link_s(k, n),
                    j.theta_x,
                    j.theta_y,
                    j.theta_z,
                    j.dl,
                ]);
            }
        }
    }
    let header: Vec<String> = COLUMNS.iter().map(|c| (*c).to_string()).collect();
    write_csv(&args.out, &header, rows.iter().map(|r| r.as_slice()))?;
    print_summary(&json!({
        "demos": rec.demos.len(),
        "samples": samples.len(),
        "markers": rec.n_markers,
        "links": n,
        "rest_length": rest_length,
        "roundtrip_rmse": roundtrip_rmse,
        "joints_seconds": seconds,
    }))
}
