//! Surface-fit benchmarks (docs/surface-fit.md). Peer: bench/peers/surface_numpy.py.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use faer::Mat;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use surface_fit::{Basis, Lambda, PSplineSmoother, PolynomialSmoother};

/// 1e5 scattered points on [0, 1]^2 with 4 value columns (as the NumPy peer).
fn scattered() -> (Vec<f64>, Vec<f64>, Mat<f64>) {
    let mut rng = StdRng::seed_from_u64(7);
    let n = 100_000;
    let t: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..1.0)).collect();
    let s: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..1.0)).collect();
    let y = Mat::from_fn(n, 4, |r, k| {
        (3.0 * t[r] + k as f64).sin() * (2.0 * s[r] - k as f64).cos()
            + 0.01 * rng.random_range(-1.0..1.0)
    });
    (t, s, y)
}

fn bench(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let (t, s, y) = scattered();
    let mut g = c.benchmark_group("surface");
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    g.bench_function("polynomial_fit_deg7_total_1e5x4", |b| {
        let sm = PolynomialSmoother::new(7, Basis::Total);
        b.iter(|| black_box(sm.fit_surface(&t, &s, y.as_ref()).map(|f| f.rmse_sum())))
    });
    g.bench_function("pspline_fit_20x10_gcv_1e5x4", |b| {
        let sm = PSplineSmoother::new(20, 10);
        b.iter(|| black_box(sm.fit_surface(&t, &s, y.as_ref()).is_ok()))
    });
    g.bench_function("pspline_fit_20x10_fixed_1e5x4", |b| {
        let sm = PSplineSmoother {
            lambda: Lambda::Fixed { t: 1e-3, s: 1e-3 },
            ..PSplineSmoother::new(20, 10)
        };
        b.iter(|| black_box(sm.fit_surface(&t, &s, y.as_ref()).is_ok()))
    });
    // The pipeline's smoothing stage: 10 demos x 400 samples x 50 links, 4
    // joint variables, 35 x 9 segments, GCV per variable.
    let ss: Vec<f64> = (0..50).map(|j| j as f64 / 49.0).collect();
    let demos: Vec<(Vec<f64>, Vec<f64>)> = (0..10)
        .map(|d| {
            let ts: Vec<f64> = (0..400).map(|i| i as f64 / 399.0).collect();
            let mut rng = StdRng::seed_from_u64(d);
            let v = (0..400 * 50 * 4)
                .map(|p| {
                    let (i, j, k) = (p / 200, (p / 4) % 50, p % 4);
                    (6.0 * ts[i] + k as f64).sin() * (1.0 + ss[j] * ss[j])
                        + 0.01 * rng.random_range(-1.0..1.0)
                })
                .collect();
            (ts, v)
        })
        .collect();
    g.bench_function("pspline_grid_10demos_400x50x4_35x9_gcv", |b| {
        let sm = PSplineSmoother::new(35, 9);
        b.iter(|| {
            for (ts, v) in &demos {
                black_box(sm.fit_grid_surface(ts, &ss, v, 4).is_ok());
            }
        })
    });
    g.finish();
}

trait RmseSum {
    fn rmse_sum(&self) -> f64;
}
impl RmseSum for surface_fit::PolynomialSurface {
    fn rmse_sum(&self) -> f64 {
        surface_fit::Surface::rmse(self).iter().sum()
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
