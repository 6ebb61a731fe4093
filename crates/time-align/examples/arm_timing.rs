//! Alignment experiments on arm recordings (DEMOS.csv: demo,time,marker,x,y,z),
//! outside the `learn` pipeline.
//!
//! ```text
//! # warp every demo onto a common timeline and write a new DEMOS.csv
//! # (defaults: the recipes of docs/time-align.md; the samples keep their
//! # positions, their times move: --output retime)
//! cargo run --release -p time-align --example arm_timing -- align \
//!     --demos fixtures/arm/warped_small/DEMOS.csv --out /tmp/aligned.csv --method landmarks
//! # recordings with a wider timing spread: move each demo's exploration end
//! cargo run --release -p time-align --example arm_timing -- spread \
//!     --demos fixtures/arm/planar/DEMOS.csv --meta fixtures/arm/planar/meta.json \
//!     --out /tmp/planar_wide.csv --seed 1
//! ```
//!
//! docs/time-align.md describes the experiments and their results.

use std::error::Error;
use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand, ValueEnum};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::Deserialize;
use time_align::{
    ApproachSettings, DtwTimeline, PathSmoothing, ReachFeature, Series, Warp, approach_start,
    distance_to_final, dtw_timeline, landmark_timeline, reach_feature, reach_landmarks,
    settle_time, standardise,
};

type Res<T> = Result<T, Box<dyn Error>>;

#[derive(Parser)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Align the demos of a DEMOS.csv and write the aligned DEMOS.csv.
    Align(AlignArgs),
    /// Give the demos of a DEMOS.csv a wider timing spread.
    Spread(SpreadArgs),
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum Method {
    None,
    /// Random warps through (0.5, 0.5 + U(-jitter, jitter)): the pipeline's
    /// sensitivity to a tiny change of timing.
    Jitter,
    Landmarks,
    Dtw,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum Feature {
    /// Tip marker position, standardised over all demos.
    Tip,
    /// All markers' positions, standardised over all demos.
    All,
    /// The tip's distance to its final position, d / (d + squash) (metres).
    TipDist,
    /// The largest distance of the tip to its final position from t on
    /// (non-increasing), e / (e + squash).
    Envelope,
    /// The library's `reach_feature` of the tip (squash, time weight and
    /// feature length from the options).
    Reach,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum Output {
    /// Keep the samples, move their times: origin + duration * w(t).
    Retime,
    /// Resample the markers at evenly spaced aligned times.
    Resample,
}

#[derive(clap::Args)]
struct AlignArgs {
    #[arg(long)]
    demos: PathBuf,
    #[arg(long)]
    out: PathBuf,
    #[arg(long, value_enum, default_value = "landmarks")]
    method: Method,
    #[arg(long, value_enum, default_value = "retime")]
    output: Output,
    /// Landmarks, in time order: reach (= approach start and settle within
    /// --near), approach, settle (--settle-tol), settle:TOL, reach:FRACTION
    /// (remaining distance below FRACTION of that at the approach start),
    /// explore_end, approach_end (from --meta).
    #[arg(long, value_delimiter = ',', default_value = "reach")]
    landmarks: Vec<String>,
    /// Settle tolerance (metres) of the tip.
    #[arg(long, default_value_t = 0.015)]
    settle_tol: f64,
    /// Approach search start distance (metres).
    #[arg(long, default_value_t = 0.05)]
    near: f64,
    /// Approach heading cosine.
    #[arg(long, default_value_t = 0.8)]
    cos_min: f64,
    /// Approach heading lag (normalised time).
    #[arg(long, default_value_t = 0.02)]
    lag: f64,
    /// Pre-smoothing of the tip path for the landmarks (normalised time).
    #[arg(long, default_value_t = 0.0)]
    pre_smooth: f64,
    #[arg(long, value_enum, default_value = "reach")]
    feature: Feature,
    #[arg(long, default_value_t = 0.02)]
    squash: f64,
    /// Weight of normalised time appended to the DTW feature.
    #[arg(long, default_value_t = 0.3)]
    time_weight: f64,
    /// Every feature is resampled to this many samples before DTW (0: keep).
    #[arg(long, default_value_t = 200)]
    feature_len: usize,
    #[arg(long, default_value_t = time_align::DEFAULT_BAND)]
    band: f64,
    #[arg(long, default_value_t = 0.08)]
    sigma: f64,
    #[arg(long, default_value_t = 11)]
    knots: usize,
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    recentre: bool,
    /// meta.json whose per_demo phase ends serve as the landmarks
    /// `explore_end` and `approach_end` (true phase boundaries, for comparison).
    #[arg(long)]
    meta: Option<PathBuf>,
    #[arg(long, default_value_t = 0.005)]
    jitter: f64,
    /// After the method, move each demo's aligned t = 0.5 by U(-J, J) (seeded
    /// by --seed; 0 = off): repeats with several seeds average out the
    /// pipeline's sensitivity to tiny changes of timing.
    #[arg(long, default_value_t = 0.0)]
    jitter_after: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(clap::Args)]
struct SpreadArgs {
    #[arg(long)]
    demos: PathBuf,
    /// meta.json with per_demo explore_end_fraction and approach_end_fraction.
    #[arg(long)]
    meta: PathBuf,
    #[arg(long)]
    out: PathBuf,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Range of the new exploration ends.
    #[arg(long, default_value_t = 0.25)]
    lo: f64,
    #[arg(long, default_value_t = 0.62)]
    hi: f64,
}

/// One demo: sample times and, per sample, all markers' x, y, z.
struct Demo {
    id: i64,
    times: Vec<f64>,
    markers: usize,
    /// Row-major: sample, marker, coordinate.
    xyz: Vec<f64>,
}

impl Demo {
    fn series(&self) -> Res<Series> {
        Ok(Series::new(self.xyz.clone(), self.markers * 3)?)
    }

    fn tip(&self) -> Res<Series> {
        let m = self.markers;
        let v = self
            .xyz
            .chunks_exact(m * 3)
            .flat_map(|s| s[(m - 1) * 3..].to_vec())
            .collect();
        Ok(Series::new(v, 3)?)
    }
}

/// DEMOS.csv through stiffness-io's reader (validated, demos sorted by id,
/// samples by time), as one flat series per demo.
fn read_demos(path: &Path) -> Res<Vec<Demo>> {
    let file = stiffness_io::demos::read_path(path, u64::MAX)?;
    let rec = file.recordings;
    Ok(rec
        .demos
        .into_iter()
        .map(|d| Demo {
            id: d.id,
            markers: rec.n_markers,
            xyz: d
                .markers
                .iter()
                .flat_map(|s| s.iter().flat_map(|p| [p.x, p.y, p.z]))
                .collect(),
            times: d.times,
        })
        .collect())
}

/// Writes demos as DEMOS.csv through stiffness-io's writer.
fn write_demos(path: &Path, demos: &[Demo]) -> Res<()> {
    use stiffness_io::demos::{Demo as Recorded, Point3, Recordings};
    let n_markers = demos.first().map_or(0, |d| d.markers);
    let rec = Recordings {
        demos: demos
            .iter()
            .map(|d| Recorded {
                id: d.id,
                times: d.times.clone(),
                markers: d
                    .xyz
                    .chunks_exact(3 * d.markers.max(1))
                    .map(|s| {
                        s.chunks_exact(3)
                            .map(|p| Point3::new(p[0], p[1], p[2]))
                            .collect()
                    })
                    .collect(),
            })
            .collect(),
        n_markers,
    };
    stiffness_io::demos::write_path(path, &rec)?;
    Ok(())
}

/// Applies a warp to one demo (own normalised time -> aligned time).
fn apply(d: &Demo, w: &Warp, output: Output) -> Res<Demo> {
    let (t0, t1) = (d.times[0], d.times[d.times.len() - 1]);
    let dur = t1 - t0;
    match output {
        Output::Retime => {
            let times = d
                .times
                .iter()
                .map(|&t| Ok(t0 + dur * w.eval(((t - t0) / dur).clamp(0.0, 1.0))?))
                .collect::<Res<Vec<f64>>>()?;
            Ok(Demo {
                id: d.id,
                times,
                markers: d.markers,
                xyz: d.xyz.clone(),
            })
        }
        Output::Resample => {
            let n = d.times.len();
            let s = d.series()?.resample(w, n)?;
            let times = (0..n)
                .map(|k| t0 + dur * k as f64 / (n - 1) as f64)
                .collect();
            Ok(Demo {
                id: d.id,
                times,
                markers: d.markers,
                xyz: s.as_slice().to_vec(),
            })
        }
    }
}

fn feature(d: &Demo, a: &AlignArgs) -> Res<Series> {
    if a.feature == Feature::Reach {
        let settings = ReachFeature {
            squash: a.squash,
            time_weight: a.time_weight,
            samples: a.feature_len,
        };
        return Ok(reach_feature(&d.tip()?, &settings)?);
    }
    let s = match a.feature {
        Feature::Tip => d.tip()?,
        Feature::All => d.series()?,
        Feature::TipDist | Feature::Envelope | Feature::Reach => {
            let mut dist = distance_to_final(&d.tip()?)?;
            if a.feature == Feature::Envelope {
                let mut v = dist.as_slice().to_vec();
                for i in (0..v.len().saturating_sub(1)).rev() {
                    v[i] = v[i].max(v[i + 1]);
                }
                dist = Series::new(v, 1)?;
            }
            let v = dist
                .as_slice()
                .iter()
                .map(|&x| {
                    if a.squash > 0.0 {
                        x / (x + a.squash)
                    } else {
                        x
                    }
                })
                .collect();
            Series::new(v, 1)?
        }
    };
    if a.feature_len > 1 {
        Ok(s.resample(&Warp::identity(), a.feature_len)?)
    } else {
        Ok(s)
    }
}

fn with_time(s: &Series, weight: f64) -> Res<Series> {
    if weight == 0.0 {
        return Ok(s.clone());
    }
    let d = s.dim();
    let mut v = Vec::with_capacity(s.len() * (d + 1));
    for i in 0..s.len() {
        v.extend_from_slice(s.row(i));
        v.push(weight * s.time(i));
    }
    Ok(Series::new(v, d + 1)?)
}

fn landmarks_of(d: &Demo, a: &AlignArgs, meta: Option<&Meta>) -> Res<Vec<f64>> {
    let tip = d.tip()?.smoothed(a.pre_smooth)?;
    let truth = meta.and_then(|m| m.per_demo.iter().find(|p| p.demo == d.id));
    let approach = ApproachSettings {
        near: a.near,
        cos_min: a.cos_min,
        lag: a.lag,
    };
    let mut out = Vec::new();
    for name in &a.landmarks {
        if let Some(v) = name.strip_prefix("settle:") {
            out.push(settle_time(&tip, v.parse()?)?);
            continue;
        }
        if let Some(v) = name.strip_prefix("reach:") {
            // remaining distance below this fraction of the distance at the approach start
            let t0 = approach_start(&tip, &approach)?;
            let i0 = (t0 * (tip.len() - 1) as f64).round() as usize;
            let d0 = distance_to_final(&tip)?.row(i0)[0];
            out.push(settle_time(&tip, v.parse::<f64>()? * d0)?);
            continue;
        }
        out.push(match name.as_str() {
            "explore_end" => truth.ok_or("--meta needed")?.explore_end_fraction,
            "approach_end" => truth.ok_or("--meta needed")?.approach_end_fraction,
            "settle" => settle_time(&tip, a.settle_tol)?,
            "approach" => approach_start(&tip, &approach)?,
            "reach" => {
                out.extend(reach_landmarks(&tip, &approach)?);
                continue;
            }
            other => return Err(format!("unknown landmark {other}").into()),
        });
    }
    Ok(out)
}

fn align(a: &AlignArgs) -> Res<()> {
    let demos = read_demos(&a.demos)?;
    let warps: Vec<Warp> = match a.method {
        Method::None => vec![Warp::identity(); demos.len()],
        Method::Jitter => {
            let mut rng = StdRng::seed_from_u64(a.seed);
            demos
                .iter()
                .map(|_| {
                    Warp::through_landmarks(&[0.5], &[0.5 + rng.random_range(-a.jitter..=a.jitter)])
                })
                .collect::<Result<Vec<_>, _>>()?
        }
        Method::Landmarks => {
            let meta: Option<Meta> = match &a.meta {
                Some(p) => Some(serde_json::from_str(&std::fs::read_to_string(p)?)?),
                None => None,
            };
            let lm = demos
                .iter()
                .map(|d| landmarks_of(d, a, meta.as_ref()))
                .collect::<Res<Vec<_>>>()?;
            for (d, l) in demos.iter().zip(&lm) {
                eprintln!("demo {} landmarks {:?}", d.id, l);
            }
            landmark_timeline(&lm)?
        }
        Method::Dtw => {
            let feats = demos
                .iter()
                .map(|d| feature(d, a))
                .collect::<Res<Vec<_>>>()?;
            let feats = if matches!(
                a.feature,
                Feature::TipDist | Feature::Envelope | Feature::Reach
            ) {
                feats
            } else {
                standardise(&feats)?
            };
            let feats = feats
                .iter()
                .map(|f| {
                    if a.feature == Feature::Reach {
                        Ok(f.clone())
                    } else {
                        with_time(f, a.time_weight)
                    }
                })
                .collect::<Res<Vec<_>>>()?;
            let tl = dtw_timeline(
                &feats,
                &DtwTimeline {
                    band: a.band,
                    smoothing: PathSmoothing {
                        sigma: a.sigma,
                        knots: a.knots,
                    },
                    recentre: a.recentre,
                },
            )?;
            eprintln!("reference demo {}", demos[tl.reference].id);
            tl.warps
        }
    };
    let warps = if a.jitter_after > 0.0 {
        let mut rng = StdRng::seed_from_u64(a.seed);
        warps
            .iter()
            .map(|w| {
                let j = Warp::through_landmarks(
                    &[0.5],
                    &[0.5 + rng.random_range(-a.jitter_after..=a.jitter_after)],
                )?;
                w.then(&j, time_align::COMPOSED_KNOTS)
            })
            .collect::<Result<Vec<_>, _>>()?
    } else {
        warps
    };
    let mut out = Vec::new();
    for (d, w) in demos.iter().zip(&warps) {
        let tip = d.tip()?;
        let settle = settle_time(&tip, 0.015)?;
        eprintln!(
            "demo {} quartiles {:?} settle(1.5 cm) {:.3} -> {:.3}",
            d.id,
            w.quartiles().map(|q| (q * 1000.0).round() / 1000.0),
            settle,
            w.eval(settle)?
        );
        out.push(apply(d, w, a.output)?);
    }
    write_demos(&a.out, &out)
}

#[derive(Deserialize)]
struct Meta {
    per_demo: Vec<PerDemo>,
}

#[derive(Deserialize)]
struct PerDemo {
    demo: i64,
    explore_end_fraction: f64,
    approach_end_fraction: f64,
}

/// Piecewise-linear warp through (0, 0), (e, e'), (a, a'), (1, 1): the
/// exploration end e moves to e' drawn by stratified sampling of [lo, hi]
/// (demo k of n in a random stratum pi(k): e' = lo + (hi - lo) (pi(k) + U) / n,
/// so the spread is always wide), the approach
/// keeps its length (a' = e' + a - e, at most 0.95). Resampled at evenly
/// spaced new times.
fn spread(a: &SpreadArgs) -> Res<()> {
    let demos = read_demos(&a.demos)?;
    let meta: Meta = serde_json::from_str(&std::fs::read_to_string(&a.meta)?)?;
    let mut rng = StdRng::seed_from_u64(a.seed);
    let mut out = Vec::new();
    let mut report = Vec::new();
    let mut strata: Vec<usize> = (0..demos.len()).collect();
    for k in (1..strata.len()).rev() {
        strata.swap(k, rng.random_range(0..=k));
    }
    for (d, &stratum) in demos.iter().zip(&strata) {
        let p = meta
            .per_demo
            .iter()
            .find(|p| p.demo == d.id)
            .ok_or(format!("demo {} not in meta", d.id))?;
        let (e, ap) = (p.explore_end_fraction, p.approach_end_fraction);
        let u: f64 = rng.random_range(0.0..1.0);
        let e2 = a.lo + (a.hi - a.lo) * (stratum as f64 + u) / demos.len() as f64;
        let a2 = (e2 + ap - e).min(0.95);
        // Own (old) time -> new time, piecewise linear.
        let xs = [0.0, e, ap, 1.0];
        let ys = [0.0, e2, a2, 1.0];
        let new_of_old = |t: f64| -> f64 {
            let k = (0..3).find(|&k| t <= xs[k + 1]).unwrap_or(2);
            ys[k] + (t - xs[k]) * (ys[k + 1] - ys[k]) / (xs[k + 1] - xs[k])
        };
        let old_of_new = |u: f64| -> f64 {
            let k = (0..3).find(|&k| u <= ys[k + 1]).unwrap_or(2);
            xs[k] + (u - ys[k]) * (xs[k + 1] - xs[k]) / (ys[k + 1] - ys[k])
        };
        debug_assert!((new_of_old(old_of_new(0.5)) - 0.5).abs() < 1e-12);
        let n = d.times.len();
        let s = d.series()?;
        let mut xyz = Vec::with_capacity(d.xyz.len());
        for k in 0..n {
            let u = k as f64 / (n - 1) as f64;
            xyz.extend(s.at(old_of_new(u).clamp(0.0, 1.0))?);
        }
        out.push(Demo {
            id: d.id,
            times: d.times.clone(),
            markers: d.markers,
            xyz,
        });
        report.push(serde_json::json!({"demo": d.id, "explore_end_fraction": e2,
            "approach_end_fraction": a2, "original_explore_end": e, "original_approach_end": ap}));
    }
    write_demos(&a.out, &out)?;
    let meta_out = a.out.with_extension("meta.json");
    std::fs::write(
        &meta_out,
        serde_json::to_string_pretty(&serde_json::json!({ "per_demo": report }))?,
    )?;
    Ok(())
}

fn main() -> Res<()> {
    match Cli::parse().cmd {
        Cmd::Align(a) => align(&a),
        Cmd::Spread(a) => spread(&a),
    }
}
