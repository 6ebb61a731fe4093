//! Synthetic demonstrations of the paper's reaching task (section 4).
//!
//! A base-clamped arm (rest length 0.4 m, base at the origin pointing along +x)
//! is described by smooth curvature profiles over s that vary smoothly in t.
//! In the exploration phase (the first ~45 % of each demo) every demo adds its
//! own random wander of the curvature, large at the tip; then the shape blends
//! smoothly (approach, to ~70 %) into one target shape whose tip lies in front
//! of the arm, with a few millimetres of per-demo scatter, and stays there.
//! The arm stretches by up to ~1 % in the exploration. The curvature is turned
//! into joint variables of a fine chain (40 links), run through forward
//! kinematics, read at equally spaced material points (the markers) and
//! blurred by Gaussian noise (1 mm). Each demo has its own duration (3.5-4.5 s)
//! and clock origin (0-100 s).

use continuum_kinematics::Chain;
use nalgebra::{Isometry3, Point3, Vector4};
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

use crate::error::Stage;
use crate::kinematics::{self, Joint};
use crate::{Demo, LearnError, Recordings};

/// Settings of the generator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticConfig {
    /// Number of demonstrations (default 8).
    pub demos: usize,
    /// Markers along the arm, base included (default 8).
    pub markers: usize,
    /// Sampling rate in Hz (default 40).
    pub rate_hz: f64,
    /// Mean duration in seconds (default 4; each demo within +-0.5 s).
    pub duration_s: f64,
    /// Marker noise standard deviation in metres (default 1e-3).
    pub noise_m: f64,
    /// Rest length in metres (default 0.4).
    pub rest_length: f64,
    /// Seed of the random numbers.
    pub seed: u64,
    /// Spread of the phase boundaries across demonstrations, in normalised
    /// time (default 0, range 0 to [`MAX_TIMING_SPREAD`]): each demo's
    /// exploration end and approach end move together by a shift in
    /// [-spread, spread], stratified over the demos (demo d of n in a random
    /// stratum π(d): shift = spread (2 (π(d) + U) / n - 1)), so the phases
    /// start at visibly different times. Drawn from a second random stream of
    /// the same seed: 0 gives exactly the demos of before.
    pub timing_spread: f64,
}

/// Largest [`SyntheticConfig::timing_spread`]: the exploration then ends
/// between 0.22 and 0.68 and the approach between 0.47 and 0.93 of a demo.
pub const MAX_TIMING_SPREAD: f64 = 0.2;

/// Per-demo shifts of the phase boundaries (all 0 without a spread).
fn timing_shifts(cfg: &SyntheticConfig) -> Vec<f64> {
    let n = cfg.demos;
    if cfg.timing_spread == 0.0 {
        return vec![0.0; n];
    }
    let mut rng = StdRng::seed_from_u64(cfg.seed ^ 0x7469_6d69_6e67_5f73);
    let mut strata: Vec<usize> = (0..n).collect();
    strata.shuffle(&mut rng);
    strata
        .iter()
        .map(|&k| {
            let u: f64 = rng.random_range(0.0..1.0);
            cfg.timing_spread * (2.0 * (k as f64 + u) / n as f64 - 1.0)
        })
        .collect()
}

impl Default for SyntheticConfig {
    fn default() -> Self {
        Self {
            demos: 8,
            markers: 8,
            rate_hz: 40.0,
            duration_s: 4.0,
            noise_m: 1e-3,
            rest_length: 0.4,
            seed: 0,
            timing_spread: 0.0,
        }
    }
}

/// Generated demonstrations and what is known about them.
#[derive(Debug, Clone, PartialEq)]
pub struct Synthetic {
    /// The recordings (times in seconds, markers in metres).
    pub recordings: Recordings,
    /// Per demo, the normalised time where the exploration ends.
    pub explore_end: Vec<f64>,
    /// Per demo, the normalised time where the arm reaches the target shape.
    pub approach_end: Vec<f64>,
    /// The clean (noise-free) tip position of the target shape.
    pub target_tip: [f64; 3],
}

impl Synthetic {
    /// Mean exploration end over the demos.
    pub fn mean_explore_end(&self) -> f64 {
        self.explore_end.iter().sum::<f64>() / self.explore_end.len().max(1) as f64
    }
}

const GEN_LINKS: usize = 40;

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (x * (6.0 * x - 15.0) + 10.0)
}

/// One demo's random wander: curvature (1/m) about y and z over (s, t).
struct Wander {
    amp: [[f64; 3]; 2],
    freq: [[f64; 3]; 2],
    phase: [[f64; 3]; 2],
}

impl Wander {
    fn new(rng: &mut StdRng) -> Self {
        let mut w = Wander {
            amp: [[0.0; 3]; 2],
            freq: [[0.0; 3]; 2],
            phase: [[0.0; 3]; 2],
        };
        for a in 0..2 {
            for m in 0..3 {
                w.amp[a][m] = rng.random_range(-1.0..1.0)
                    * [7.0, 5.0, 3.5][m]
                    * if a == 0 { 0.6 } else { 1.0 };
                w.freq[a][m] = rng.random_range(0.6..1.6) * (m as f64 + 1.0);
                w.phase[a][m] = rng.random_range(0.0..std::f64::consts::TAU);
            }
        }
        w
    }

    /// Curvature about axis `a` (0: y, 1: z) at (s, t).
    fn kappa(&self, a: usize, s: f64, t: f64) -> f64 {
        (0..3)
            .map(|m| {
                let shape = match m {
                    0 => s,
                    1 => (std::f64::consts::PI * s).sin(),
                    _ => s * s,
                };
                self.amp[a][m]
                    * shape
                    * (std::f64::consts::TAU * self.freq[a][m] * t + self.phase[a][m]).sin()
            })
            .sum()
    }
}

/// Target curvature about y and z (1/m) at s: a gentle bend, the tip ends in
/// front of the arm, to the side and a little up.
fn target_kappa(s: f64) -> [f64; 2] {
    [-1.2 + 0.4 * s, 2.6 - 0.8 * s]
}

fn joints_at(kappa: impl Fn(f64) -> [f64; 2], stretch: f64, rest_length: f64) -> Vec<Joint> {
    let l = rest_length / GEN_LINKS as f64;
    (0..GEN_LINKS)
        .map(|i| {
            let s = continuum_kinematics::link_s(i, GEN_LINKS);
            let k = kappa(s);
            Vector4::new(0.0, k[0] * l, k[1] * l, stretch * l)
        })
        .collect()
}

/// Generates the demonstrations; the same seed gives the same numbers.
///
/// # Errors
/// [`LearnError::InvalidSetting`] for a configuration out of range.
pub fn generate(cfg: &SyntheticConfig) -> Result<Synthetic, LearnError> {
    let bad = |m: &str| {
        Err(LearnError::InvalidSetting {
            setting: "synthetic",
            reason: m.to_string(),
        })
    };
    if cfg.demos == 0 {
        return bad("synthetic: at least one demo");
    }
    if cfg.markers < 2 {
        return bad("synthetic: at least 2 markers");
    }
    if !(cfg.rate_hz.is_finite()
        && cfg.rate_hz > 0.0
        && cfg.duration_s.is_finite()
        && cfg.duration_s > 1.0)
    {
        return bad("synthetic: rate must be positive and duration above 1 s");
    }
    if !(cfg.noise_m.is_finite()
        && cfg.noise_m >= 0.0
        && cfg.rest_length.is_finite()
        && cfg.rest_length > 0.0)
    {
        return bad("synthetic: noise must be >= 0 and the rest length positive");
    }
    if !(cfg.timing_spread.is_finite() && (0.0..=MAX_TIMING_SPREAD).contains(&cfg.timing_spread)) {
        return Err(LearnError::InvalidSetting {
            setting: "timing-spread",
            reason: format!(
                "must lie in [0, {MAX_TIMING_SPREAD}] (got {})",
                cfg.timing_spread
            ),
        });
    }
    let shifts = timing_shifts(cfg);
    let mut rng = StdRng::seed_from_u64(cfg.seed);
    let noise = Normal::new(0.0, cfg.noise_m).map_err(|e| LearnError::InvalidSetting {
        setting: "noise",
        reason: e.to_string(),
    })?;
    let chain = Chain::new(GEN_LINKS, cfg.rest_length, Isometry3::identity())
        .map_err(kinematics::kin_error(Stage::Synthetic, "the chain"))?;
    let target_pts = kinematics::forward(
        &chain,
        &joints_at(target_kappa, 0.005, cfg.rest_length),
        Stage::Synthetic,
        || "the target shape".into(),
    )?;
    let tip = kinematics::point_at_fraction(&target_pts, 1.0);
    let mut demos = Vec::with_capacity(cfg.demos);
    let mut explore_end = Vec::with_capacity(cfg.demos);
    let mut approach_end = Vec::with_capacity(cfg.demos);
    for (d, &shift) in shifts.iter().enumerate().take(cfg.demos) {
        let duration = cfg.duration_s + rng.random_range(-0.5..0.5);
        let origin = rng.random_range(0.0..100.0);
        let e_end = 0.45 + rng.random_range(-0.03..0.03) + shift;
        let a_end = 0.70 + rng.random_range(-0.03..0.03) + shift;
        let wander = Wander::new(&mut rng);
        let jitter = [
            rng.random_range(-0.015..0.015),
            rng.random_range(-0.015..0.015),
        ];
        let start = [rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2)];
        let stretch_amp = rng.random_range(-0.01..0.01);
        let t_lead = rng.random_range(0.02..0.05);
        let samples = (duration * cfg.rate_hz).round() as usize + 1;
        let mut times = Vec::with_capacity(samples);
        let mut markers = Vec::with_capacity(samples);
        for k in 0..samples {
            let t = k as f64 / (samples - 1) as f64;
            // exploration weight: rises from the start, falls over the approach
            let rise = smoothstep((t + t_lead) / 0.12);
            let blend = smoothstep((t - e_end) / (a_end - e_end));
            let kappa = |s: f64| {
                let tk = target_kappa(s);
                let mut out = [0.0; 2];
                for a in 0..2 {
                    let explore = start[a] * s + rise * wander.kappa(a, s, t);
                    out[a] = (1.0 - blend) * explore + blend * (tk[a] + jitter[a] * s);
                }
                out
            };
            let stretch = (1.0 - blend) * stretch_amp * rise + blend * 0.005;
            let pts = kinematics::forward(
                &chain,
                &joints_at(kappa, stretch, cfg.rest_length),
                Stage::Synthetic,
                || format!("demo {}, sample {k}", d + 1),
            )?;
            let mk: Vec<Point3<f64>> = (0..cfg.markers)
                .map(|m| {
                    let p =
                        kinematics::point_at_fraction(&pts, m as f64 / (cfg.markers - 1) as f64);
                    Point3::new(
                        p.x + noise.sample(&mut rng),
                        p.y + noise.sample(&mut rng),
                        p.z + noise.sample(&mut rng),
                    )
                })
                .collect();
            times.push(origin + k as f64 / cfg.rate_hz);
            markers.push(mk);
        }
        demos.push(Demo {
            id: d as i64 + 1,
            times,
            markers,
        });
        explore_end.push(e_end);
        approach_end.push(a_end);
    }
    Ok(Synthetic {
        recordings: Recordings {
            demos,
            n_markers: cfg.markers,
        },
        explore_end,
        approach_end,
        target_tip: [tip.x, tip.y, tip.z],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_demos_other_seed_other_demos() {
        let cfg = SyntheticConfig {
            demos: 3,
            seed: 7,
            ..Default::default()
        };
        let a = generate(&cfg).unwrap();
        let b = generate(&cfg).unwrap();
        assert_eq!(a, b);
        let c = generate(&SyntheticConfig { seed: 8, ..cfg }).unwrap();
        assert_ne!(a.recordings, c.recordings);
    }

    #[test]
    fn timing_spread_moves_the_phases_and_zero_changes_nothing() {
        let cfg = SyntheticConfig {
            demos: 6,
            seed: 3,
            ..Default::default()
        };
        let base = generate(&cfg).unwrap();
        let zero = generate(&SyntheticConfig {
            timing_spread: 0.0,
            ..cfg
        })
        .unwrap();
        assert_eq!(base, zero);
        let spread = generate(&SyntheticConfig {
            timing_spread: 0.15,
            ..cfg
        })
        .unwrap();
        let range = |v: &[f64]| {
            v.iter().copied().fold(f64::MIN, f64::max) - v.iter().copied().fold(f64::MAX, f64::min)
        };
        assert!(range(&base.explore_end) <= 0.06);
        // stratified over 6 demos: at least 4/6 of the 0.3 wide interval
        assert!(range(&spread.explore_end) > 0.2, "{:?}", spread.explore_end);
        for (e, a) in spread.explore_end.iter().zip(&spread.approach_end) {
            assert!((0.2..0.7).contains(e) && (0.45..0.95).contains(a) && a > e);
        }
        assert_eq!(
            spread,
            generate(&SyntheticConfig {
                timing_spread: 0.15,
                ..cfg
            })
            .unwrap(),
            "reproducible by the seed"
        );
        for bad in [-0.1, 0.25, f64::NAN] {
            let e = generate(&SyntheticConfig {
                timing_spread: bad,
                ..cfg
            })
            .unwrap_err();
            assert!(e.to_string().contains("timing-spread"), "{e}");
        }
    }

    #[test]
    fn tip_explores_then_reaches_the_target() {
        let s = generate(&SyntheticConfig {
            noise_m: 0.0,
            ..Default::default()
        })
        .unwrap();
        let tip_at = |d: &Demo, t: f64| {
            let k = ((d.times.len() - 1) as f64 * t).round() as usize;
            d.markers[k].last().copied().unwrap()
        };
        let spread = |t: f64| {
            let pts: Vec<Point3<f64>> = s.recordings.demos.iter().map(|d| tip_at(d, t)).collect();
            let m = pts.iter().map(|p| p.coords).sum::<nalgebra::Vector3<f64>>() / pts.len() as f64;
            (pts.iter()
                .map(|p| (p.coords - m).norm_squared())
                .sum::<f64>()
                / pts.len() as f64)
                .sqrt()
        };
        assert!(spread(0.3) > 0.04, "exploration spread {}", spread(0.3));
        assert!(spread(0.9) < 0.01, "final spread {}", spread(0.9));
        let tip = Point3::from(s.target_tip);
        for d in &s.recordings.demos {
            assert!((tip_at(d, 1.0) - tip).norm() < 0.02);
        }
        assert!(tip.x > 0.2, "target in front of the arm");
        for d in &s.recordings.demos {
            let dur = d.times.last().unwrap() - d.times[0];
            assert!((3.4..4.6).contains(&dur));
            assert!(
                d.markers[0][0].coords.norm() < 1e-12,
                "base clamped at the origin"
            );
        }
    }
}
