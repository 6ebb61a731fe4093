//! Fit a Gaussian mixture to noisy samples of y = sin(x), then predict y
//! with Gaussian mixture regression: the mean and the variance at a few x,
//! and the mixture of eq. (1) at one of them.
//!
//! `cargo run -p gmr --example gmr_predict`

#![allow(clippy::print_stdout, reason = "an example prints its results")]

use std::error::Error;
use std::f64::consts::PI;

use faer::Mat;
use gmm_em::{EmConfig, Init, fit};
use gmr::Conditioner;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn main() -> Result<(), Box<dyn Error>> {
    // 600 samples (x, y), x uniform in [0, 2π], noise uniform in ±0.1
    // (standard deviation 0.058).
    let mut rng = StdRng::seed_from_u64(3);
    let n = 600;
    let mut data = Mat::<f64>::zeros(n, 2);
    for i in 0..n {
        let x = rng.random_range(0.0..2.0 * PI);
        data[(i, 0)] = x;
        data[(i, 1)] = x.sin() + rng.random_range(-0.1..0.1);
    }

    // Joint density of (x, y): 8 components started from 8 bins along x.
    let cfg = EmConfig {
        components: 8,
        init: Init::Time { column: 0 },
        ..EmConfig::default()
    };
    let gmm = fit(data.as_ref(), &cfg)?.model;

    // Condition on dimension 0 (x), predict dimension 1 (y).
    let cond = Conditioner::new(&gmm, &[0])?;
    println!("    x   E[y|x]   sin(x)   sd[y|x]");
    for x in [0.5, 0.5 * PI, 2.5, PI, 1.5 * PI, 5.5] {
        let p = cond.predict(&[x])?;
        let (mean, sd) = (p.mean[0], p.cov[0].sqrt());
        println!("{x:5.2} {mean:8.4} {:8.4} {sd:9.4}", x.sin());
        if (mean - x.sin()).abs() > 0.1 || !(0.02..0.2).contains(&sd) {
            return Err(format!("at x = {x}: mean {mean}, sd {sd} are off").into());
        }
    }

    // The full conditional distribution at x = π: a mixture over y whose
    // components with weight > 1% sit near sin(π) = 0.
    let mix = cond.conditional_mixture(&[PI])?;
    for i in 0..mix.n_components() {
        let (w, m) = (mix.weights()[i], mix.mean(i).ok_or("no mean")?[0]);
        if w > 0.01 {
            println!("x = π, component {i}: weight {w:.3}, mean {m:.4}");
        }
    }

    // Many queries at once (on rayon's current pool).
    let xs: Vec<f64> = (0..=100)
        .map(|i| 0.3 + i as f64 * (2.0 * PI - 0.6) / 100.0)
        .collect();
    let batch = cond.predict_batch(&xs)?;
    let worst = xs
        .iter()
        .enumerate()
        .filter_map(|(q, x)| Some((batch.mean(q)?[0] - x.sin()).abs()))
        .fold(0.0, f64::max);
    println!("largest |E[y|x] - sin(x)| over 101 points in [0.3, 2π - 0.3]: {worst:.4}");
    Ok(())
}
