//! The whole `learn` (stages 1-7, no report) on the planar fixture
//! (fixtures/arm/planar/DEMOS.csv: 6 demos, about 7000 marker rows) with the
//! default settings, on one thread, as `stiffness learn --threads 1
//! --no-report` runs it (docs/performance.md has the budget of each stage).
//!
//! `cargo bench -p stiffness-learn --bench learn`

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use stiffness_learn::{LearnSettings, learn};

fn bench_learn(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/arm/planar/DEMOS.csv");
    let rec = stiffness_io::demos::read_path(&path, u64::MAX)
        .expect("the planar fixture is readable")
        .recordings;
    let settings = LearnSettings::default()
        .check()
        .expect("the default settings are valid");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let mut g = c.benchmark_group("learn");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_secs(1));
    g.bench_function("planar_no_report_1thread", |b| {
        b.iter(|| {
            pool.install(|| learn(black_box(&rec), &settings, &mut |_| {}))
                .expect("learn succeeds on the fixture")
        })
    });
    g.finish();
}

criterion_group!(benches, bench_learn);
criterion_main!(benches);
