//! Solve a continuous algebraic Riccati equation (CARE) and print the LQR
//! gain K: an inverted pendulum on a cart, linearised about the upright
//! position (4 states, 1 input). Then the same for the discretised system
//! (DARE), and the double integrator's gains against their closed form.
//!
//! `cargo run -p riccati --example care_gain`

#![allow(clippy::print_stdout, reason = "an example prints its results")]

use std::error::Error;

use faer::{Mat, mat};
use riccati::{double_integrator, solve_care, solve_dare};

fn print_row(name: &str, m: &Mat<f64>) {
    let row: Vec<String> = (0..m.ncols())
        .map(|j| format!("{:9.4}", m[(0, j)]))
        .collect();
    println!("{name} = [{}]", row.join(" "));
}

fn main() -> Result<(), Box<dyn Error>> {
    // State [x, ẋ, φ, φ̇] (cart position, pendulum angle from upright), input
    // the force on the cart. Cart 1 kg, pendulum 0.1 kg, 0.5 m, g = 9.81.
    let (m_cart, m_pend, l, g) = (1.0, 0.1, 0.5, 9.81);
    let a = mat![
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, -m_pend * g / m_cart, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, (m_cart + m_pend) * g / (m_cart * l), 0.0],
    ];
    let b = mat![[0.0], [1.0 / m_cart], [0.0], [-1.0 / (m_cart * l)]];
    let q = Mat::<f64>::from_fn(4, 4, |i, j| {
        if i == j {
            [1.0, 0.1, 10.0, 0.1][i]
        } else {
            0.0
        }
    });
    let r = mat![[0.1]];

    let care = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())?;
    print_row("CARE gain K", &care.k);
    println!("relative residual {:.1e}", care.residual);

    // u = -K x must stabilise the upright pendulum: every eigenvalue of
    // A - B K in the left half plane (A itself has one at +sqrt(21.6)).
    let closed = &a - &b * &care.k;
    let eig = closed
        .eigenvalues()
        .map_err(|e| format!("eigenvalues of A - B K: {e:?}"))?;
    let slowest = eig.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    println!("largest real part of the closed-loop eigenvalues: {slowest:.4}");
    if slowest >= 0.0 {
        return Err("the CARE gain does not stabilise the pendulum".into());
    }

    // The same problem sampled at 100 Hz (forward Euler, for illustration).
    let dt = 0.01;
    let ad = Mat::<f64>::identity(4, 4) + &a * dt;
    let bd = &b * dt;
    let dare = solve_dare(
        ad.as_ref(),
        bd.as_ref(),
        (&q * dt).as_ref(),
        (&r * dt).as_ref(),
    )?;
    print_row("DARE gain K", &dare.k);

    // Double integrator ẍ = u with Q = diag(q, 0), R = r: K = [√(q/r), √(2√(q/r))].
    let (a2, b2) = double_integrator::continuous(1);
    let (qv, rv) = (4.0, 0.25);
    let q2 = mat![[qv, 0.0], [0.0, 0.0]];
    let k2 = solve_care(a2.as_ref(), b2.as_ref(), q2.as_ref(), mat![[rv]].as_ref())?.k;
    let kp = (qv / rv).sqrt();
    let kv = (2.0 * kp).sqrt();
    print_row("double integrator K", &k2);
    println!("closed form          [{kp:9.4} {kv:9.4}]");
    if (k2[(0, 0)] - kp).abs() > 1e-10 || (k2[(0, 1)] - kv).abs() > 1e-10 {
        return Err("CARE and the closed form disagree".into());
    }
    Ok(())
}
