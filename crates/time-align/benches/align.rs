//! Alignment benchmarks at the size `learn` sees: 10 demonstrations x 400
//! samples (docs/time-align.md).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use time_align::{
    ApproachSettings, DtwTimeline, PathSmoothing, ReachFeature, Series, Warp, dtw, dtw_timeline,
    landmark_timeline, reach_feature, reach_landmarks,
};

const DEMOS: usize = 10;
const SAMPLES: usize = 400;

/// A tip path: a random wander (a few sines) until `e`, a straight move to
/// the target until `a`, then held there; 1 mm noise.
fn reach(rng: &mut StdRng) -> Series {
    let e = rng.random_range(0.25..0.6);
    let a = e + rng.random_range(0.1..0.2);
    let target = [0.3, 0.12, 0.08];
    let ph: Vec<f64> = (0..6).map(|_| rng.random_range(0.0..6.3)).collect();
    let wander = |t: f64| -> [f64; 3] {
        [
            0.2 + 0.15 * (7.0 * t + ph[0]).sin() + 0.05 * (17.0 * t + ph[1]).sin(),
            0.15 * (5.0 * t + ph[2]).sin() + 0.05 * (13.0 * t + ph[3]).sin(),
            0.1 * (6.0 * t + ph[4]).sin() + 0.03 * (11.0 * t + ph[5]).sin(),
        ]
    };
    let p0 = wander(e);
    let mut v = Vec::with_capacity(SAMPLES * 3);
    for i in 0..SAMPLES {
        let t = i as f64 / (SAMPLES - 1) as f64;
        let p = if t <= e {
            wander(t)
        } else if t <= a {
            let f = (t - e) / (a - e);
            let f = f * f * (3.0 - 2.0 * f);
            [0, 1, 2].map(|c| p0[c] + f * (target[c] - p0[c]))
        } else {
            target
        };
        v.extend(p.iter().map(|x| x + rng.random_range(-0.0017..0.0017)));
    }
    Series::new(v, 3).expect("finite")
}

/// Own times of every sample through the warp (what `learn` does with it).
fn retime(warps: &[Warp]) -> f64 {
    let mut acc = 0.0;
    for w in warps {
        for i in 0..SAMPLES {
            acc += w.eval(i as f64 / (SAMPLES - 1) as f64).unwrap_or(0.0);
        }
    }
    acc
}

fn bench(c: &mut Criterion) {
    let mut rng = StdRng::seed_from_u64(3);
    let tips: Vec<Series> = (0..DEMOS).map(|_| reach(&mut rng)).collect();
    let mut g = c.benchmark_group("align_10x400");
    g.sample_size(20).measurement_time(Duration::from_secs(3));
    g.bench_function("landmarks_reach_pchip_retime", |b| {
        b.iter(|| {
            let lm: Vec<Vec<f64>> = tips
                .iter()
                .map(|t| reach_landmarks(t, &ApproachSettings::default()).map(|l| l.to_vec()))
                .collect::<Result<_, _>>()
                .expect("landmarks");
            let warps = landmark_timeline(&lm).expect("warps");
            black_box(retime(&warps))
        })
    });
    let dtw_settings = DtwTimeline::default();
    g.bench_function("dtw_reach_feature_medoid_recentre_retime", |b| {
        b.iter(|| {
            let feats: Vec<Series> = tips
                .iter()
                .map(|t| reach_feature(t, &ReachFeature::default()))
                .collect::<Result<_, _>>()
                .expect("features");
            let tl = dtw_timeline(&feats, &dtw_settings).expect("timeline");
            black_box(retime(&tl.warps))
        })
    });
    g.bench_function("dtw_tip_400x400x3_band0.1_one_pair", |b| {
        b.iter(|| black_box(dtw(&tips[0], &tips[1], 0.1).map(|a| a.cost)))
    });
    let tip_settings = DtwTimeline {
        band: 0.1,
        smoothing: PathSmoothing::default(),
        recentre: true,
    };
    g.bench_function("dtw_timeline_tip_400x3_band0.1", |b| {
        b.iter(|| black_box(dtw_timeline(&tips, &tip_settings).map(|t| t.reference)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
