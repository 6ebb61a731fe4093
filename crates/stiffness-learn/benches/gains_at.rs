//! Speed of `Model::gains_at`: one query of the physical Kp, Kv of both
//! systems at a (t, s) off the grid, on a model of the default size (100 grid
//! times x 20 links), the call a 1 kHz controller makes every tick (target:
//! at most 1 µs).
//!
//! Run: `cargo bench -p stiffness-learn --bench gains_at`.
#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use stiffness_learn::{GmmSettings, LearnSettings, learn, synthetic};

fn bench(c: &mut Criterion) {
    let demos = synthetic::generate(&synthetic::SyntheticConfig {
        demos: 4,
        rate_hz: 20.0,
        ..Default::default()
    })
    .unwrap();
    let settings = LearnSettings {
        gmm: GmmSettings {
            components: 10,
            ..GmmSettings::default()
        },
        ..LearnSettings::default()
    }
    .check()
    .unwrap();
    let model = learn(&demos.recordings, &settings, &mut |_| {})
        .unwrap()
        .model()
        .clone();
    // Queries spread over the square, never on a grid point.
    let queries: Vec<(f64, f64)> = (0..1024)
        .map(|k| {
            let x = k as f64 / 1024.0;
            ((x * 0.999_7 + 0.000_1) % 1.0, (x * 7.3 + 0.000_3) % 1.0)
        })
        .collect();
    let mut g = c.benchmark_group("gains_at");
    g.sample_size(30).measurement_time(Duration::from_secs(3));
    let mut i = 0usize;
    g.bench_function("gains_at 100x20", |b| {
        b.iter(|| {
            i = (i + 1) % queries.len();
            let (t, s) = queries[i];
            black_box(model.gains_at(black_box(t), black_box(s)).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
