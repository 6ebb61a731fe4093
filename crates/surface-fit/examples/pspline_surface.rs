//! Fit a P-spline surface to scattered, noisy samples (t, s, value) of a
//! known function, the penalty chosen by generalised cross-validation, then
//! evaluate it and its partial derivatives; the degree-7 polynomial of the
//! paper on the same data for comparison.
//!
//! `cargo run -p surface-fit --example pspline_surface`

#![allow(clippy::print_stdout, reason = "an example prints its results")]

use std::error::Error;
use std::f64::consts::PI;

use faer::Mat;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use surface_fit::{Basis, PSplineSmoother, PolynomialSmoother, Surface};

/// The true surface and its partial derivatives.
fn truth(t: f64, s: f64) -> (f64, f64, f64) {
    let w = 1.0 + s * s;
    let v = (2.0 * PI * t).sin() * w;
    (
        v,
        2.0 * PI * (2.0 * PI * t).cos() * w,
        (2.0 * PI * t).sin() * 2.0 * s,
    )
}

fn main() -> Result<(), Box<dyn Error>> {
    // 2000 points scattered uniformly over [0, 1]^2, noise uniform in ±0.05.
    let mut rng = StdRng::seed_from_u64(11);
    let n = 2000;
    let (mut t, mut s) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut z = Mat::<f64>::zeros(n, 1);
    for i in 0..n {
        let (ti, si) = (rng.random::<f64>(), rng.random::<f64>());
        z[(i, 0)] = truth(ti, si).0 + rng.random_range(-0.05..0.05);
        t.push(ti);
        s.push(si);
    }

    let spline = PSplineSmoother::new(20, 8).fit_surface(&t, &s, z.as_ref())?;
    let pen = spline.penalties()[0];
    println!(
        "P-spline 20 x 8 segments: lambda_t {:.3e}, lambda_s {:.3e}, {:.1} effective degrees of freedom, rmse {:.4} (noise sd {:.4})",
        pen.lambda_t,
        pen.lambda_s,
        pen.edf.unwrap_or(f64::NAN),
        spline.rmse()[0],
        0.1 / 12f64.sqrt()
    );

    println!("    t     s   value   truth    d/dt   truth    d/ds   truth");
    let (mut v, mut dt, mut ds) = ([0.0], [0.0], [0.0]);
    let mut worst: f64 = 0.0;
    for (ti, si) in [(0.1, 0.2), (0.25, 0.5), (0.5, 0.9), (0.8, 0.3), (0.95, 0.7)] {
        spline.eval_with_derivatives(ti, si, &mut v, &mut dt, &mut ds)?;
        let (tv, tdt, tds) = truth(ti, si);
        println!(
            "{ti:5.2} {si:5.2} {:7.4} {tv:7.4} {:7.3} {tdt:7.3} {:7.3} {tds:7.3}",
            v[0], dt[0], ds[0]
        );
        worst = worst.max((v[0] - tv).abs());
    }
    if worst > 0.03 {
        return Err(format!("the P-spline is {worst} off the true surface").into());
    }

    let poly = PolynomialSmoother::new(7, Basis::Total).fit_surface(&t, &s, z.as_ref())?;
    println!(
        "degree-7 polynomial ({} terms): rmse {:.4}",
        poly.terms(),
        poly.rmse()[0]
    );
    Ok(())
}
