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
use stiffness_learn::{Demo, LearnSettings, Point3, Recordings, learn};

/// The rows `demo, time, marker, x, y, z` of a DEMOS.csv file as recordings:
/// one demo per id (in order of appearance), one sample per time, markers in
/// order.
fn read_demos(path: &Path) -> Result<Recordings, Box<dyn std::error::Error>> {
    let mut reader = csv::Reader::from_path(path)?;
    let mut demos: Vec<Demo> = Vec::new();
    let mut n_markers = 0;
    for record in reader.deserialize() {
        let (id, time, marker, x, y, z): (i64, f64, usize, f64, f64, f64) = record?;
        n_markers = n_markers.max(marker + 1);
        if demos.last().is_none_or(|d| d.id != id) {
            demos.push(Demo {
                id,
                times: Vec::new(),
                markers: Vec::new(),
            });
        }
        let Some(d) = demos.last_mut() else { continue };
        if d.times.last() != Some(&time) {
            d.times.push(time);
            d.markers.push(Vec::new());
        }
        if let Some(sample) = d.markers.last_mut() {
            sample.push(Point3::new(x, y, z));
        }
    }
    Ok(Recordings { demos, n_markers })
}

fn bench_learn(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/arm/planar/DEMOS.csv");
    let rec = read_demos(&path).expect("the planar fixture is readable");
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
