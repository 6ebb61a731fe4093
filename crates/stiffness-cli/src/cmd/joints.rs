//! `stiffness joints` (docs/cli.md): joint variables of an N-link chain from
//! recorded marker positions, sample by sample, with no smoothing across
//! samples.
//!
//! [`continuum_kinematics::extract_recordings`] does the work: the base frame
//! from [`continuum_kinematics::estimate_base`], the rest length from
//! [`continuum_kinematics::estimate_rest_length`] unless `--rest-length`
//! gives it, then every sample's joint variables. `roundtrip_rmse` is the root mean square, over
//! every recorded marker of every sample, of the Euclidean distance between
//! the marker and the point at the same arc length on the chain rebuilt by
//! forward kinematics from the written joint variables.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use continuum_kinematics::{KinematicsError, extract_recordings, link_s};
use rayon::prelude::*;
use serde_json::json;

use super::files::read_demos;
use crate::output::{check_out_file, print_summary, write_csv};
use crate::{CliError, limits, memory};

/// Arguments of `stiffness joints`.
#[derive(Debug, Args)]
pub struct JointsArgs {
    /// Recorded markers: columns demo, time, marker, x, y, z.
    #[arg(long, value_name = "DEMOS.csv")]
    pub demos: PathBuf,
    /// Number of links of the chain. Range: 1 to 1000.
    #[arg(long, value_name = "N")]
    pub links: usize,
    /// Output: one row per (demo, sample, link).
    #[arg(long, value_name = "JOINTS.csv")]
    pub out: PathBuf,
    /// Rest length of the arm in metres (default: estimated from the data,
    /// the median arc length of the samples' marker curves). Range: > 0 and
    /// <= 1000, and within a factor 10 of the estimate.
    #[arg(long, value_name = "METRES", allow_negative_numbers = true)]
    pub rest_length: Option<f64>,
}

/// How far `--rest-length` may lie from the recorded arm's length (a factor).
pub use stiffness_io::learn_check::REST_LENGTH_FACTOR;

/// Output columns of JOINTS.csv.
const COLUMNS: [&str; 9] = [
    "demo", "time", "t", "link", "s", "theta_x", "theta_y", "theta_z", "dl",
];

/// Runs `joints`.
pub fn run(args: &JointsArgs) -> Result<(), CliError> {
    limits::JOINTS_LINKS.check_int(args.links)?;
    if let Some(l) = args.rest_length {
        limits::REST_LENGTH.check_real(l)?;
    }
    check_out_file("--out", &args.out)?;
    memory::check_input_file("--demos", &args.demos, memory::CSV_FACTOR)?;
    let rec = read_demos(&args.demos)?;
    let src = args.demos.display().to_string();
    let n = args.links;
    let samples: usize = rec.demos.iter().map(|d| d.times.len()).sum();
    memory::check(
        &format!("--links {n} with {samples} samples of {src}"),
        memory::joints(samples, rec.n_markers, n),
    )?;
    if let Some(l) = args.rest_length {
        stiffness_io::learn_check::check_rest_length(
            l,
            &rec,
            &src,
            stiffness_io::naming::Naming::Cli,
        )?;
    }
    let start = Instant::now();
    let ext = extract_recordings(&rec, n, args.rest_length).map_err(|e| match e {
        KinematicsError::InSample {
            demo,
            sample,
            source,
        } => {
            let time = rec
                .demos
                .iter()
                .find(|d| d.id == demo)
                .and_then(|d| d.times.get(sample))
                .copied()
                .unwrap_or(f64::NAN);
            CliError::input(format!("{src}: demo {demo}, time {time}: {source}"))
        }
        other => CliError::input_at(&src, other),
    })?;
    let chain = &ext.chain;
    let pairs: Vec<_> = rec
        .demos
        .iter()
        .zip(&ext.samples)
        .flat_map(|(d, s)| d.markers.iter().zip(s))
        .collect();
    let sse = pairs
        .par_iter()
        .map(|(markers, sj)| -> Result<f64, CliError> {
            let shape = chain.forward(&sj.joints).map_err(CliError::other)?;
            Ok(markers
                .iter()
                .zip(&sj.marker_arclengths)
                .map(|(m, s)| (shape.point_at_arclength(*s) - m).norm_squared())
                .sum())
        })
        .try_reduce(|| 0.0, |a, b| Ok(a + b))?;
    let n_samples = pairs.len();
    let n_points = (n_samples * rec.n_markers).max(1);
    let roundtrip_rmse = (sse / n_points as f64).sqrt();
    let seconds = start.elapsed().as_secs_f64();

    let mut rows: Vec<[f64; 9]> = Vec::with_capacity(n_samples * n);
    for (d, demo_joints) in rec.demos.iter().zip(&ext.samples) {
        let (t0, t1) = (
            d.times.first().copied().unwrap_or(0.0),
            d.times.last().copied().unwrap_or(1.0),
        );
        let span = if t1 > t0 { t1 - t0 } else { 1.0 };
        for (&time, sj) in d.times.iter().zip(demo_joints) {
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
        "samples": n_samples,
        "markers": rec.n_markers,
        "links": n,
        "rest_length": chain.rest_length(),
        "roundtrip_rmse": roundtrip_rmse,
        "joints_seconds": seconds,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("stiffness-joints-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn args(d: &std::path::Path, demos: &str, links: usize) -> JointsArgs {
        std::fs::write(d.join("DEMOS.csv"), demos).unwrap();
        JointsArgs {
            demos: d.join("DEMOS.csv"),
            links,
            out: d.join("JOINTS.csv"),
            rest_length: None,
        }
    }

    #[test]
    fn writes_one_row_per_demo_sample_and_link() {
        let d = dir("ok");
        let text = "demo,time,marker,x,y,z\n\
                    5,2.0,0,0,0,0\n5,2.0,1,0.1,0.01,0\n5,2.0,2,0.2,0.03,0\n5,2.0,3,0.3,0.06,0.01\n\
                    5,1.0,3,0.3,0,0\n5,1.0,2,0.2,0,0\n5,1.0,1,0.1,0,0\n5,1.0,0,0,0,0\n\
                    5,1.5,0,0,0,0\n5,1.5,1,0.1,0.005,0\n5,1.5,2,0.2,0.015,0\n5,1.5,3,0.3,0.03,0\n";
        let a = args(&d, text, 4);
        run(&a).unwrap();
        let out = std::fs::read_to_string(&a.out).unwrap();
        let mut lines = out.lines();
        assert_eq!(
            lines.next(),
            Some("demo,time,t,link,s,theta_x,theta_y,theta_z,dl")
        );
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 3 * 4);
        assert_eq!(rows[0][..5], [5.0, 1.0, 0.0, 0.0, 0.0]);
        assert_eq!(rows[4][..3], [5.0, 1.5, 0.5]);
        assert_eq!(rows[11][..5], [5.0, 2.0, 1.0, 3.0, 1.0]);
        // Gentle bends: small, finite joint variables; s runs 0, 1/3, 2/3, 1.
        for r in &rows {
            assert!(
                r[5..].iter().all(|v| v.is_finite() && v.abs() < 0.5),
                "{r:?}"
            );
        }
        assert_eq!(rows[1][4], 1.0 / 3.0);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn bad_input_is_an_input_error_and_writes_nothing() {
        let d = dir("bad");
        let ok = "demo,time,marker,x,y,z\n1,0,0,0,0,0\n1,0,1,0.1,0,0\n1,0,2,0.2,0,0\n\
                  1,1,0,0,0,0\n1,1,1,0.1,0,0\n1,1,2,0.2,0.01,0\n";
        let a = args(&d, ok, 0);
        assert!(matches!(run(&a), Err(CliError::Input(m)) if m.contains("--links")));
        let same = "demo,time,marker,x,y,z\n1,0,0,0,0,0\n1,0,1,0.1,0,0\n1,0,2,0.1,0,0\n\
                    1,1,0,0,0,0\n1,1,1,0.1,0,0\n1,1,2,0.2,0.01,0\n";
        let a = args(&d, same, 3);
        assert!(matches!(run(&a), Err(CliError::Input(m)) if m.contains("coincide")));
        let mut a = args(&d, ok, 3);
        a.rest_length = Some(f64::NAN);
        assert!(matches!(run(&a), Err(CliError::Input(_))));
        assert!(!a.out.exists());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
