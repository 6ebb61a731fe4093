//! A stiffness-like map over (t, s) on a `Grid<f64>`: for every time, the mean
//! over the distal half of the arm (s >= 0.5) and the arm position where it
//! is largest, and for every arm position, its largest value over time.
//!
//! `cargo run -p ts-grid --example distal_mean`

#![allow(clippy::print_stdout, reason = "an example prints its results")]

use ts_grid::{Grid, GridError};

fn main() -> Result<(), GridError> {
    let (nt, ns) = (6, 5);
    let t = |i: usize| i as f64 / (nt - 1) as f64;
    let s = |j: usize| j as f64 / (ns - 1) as f64;
    // Soft while exploring, stiff towards the tip at the end of the task.
    let k = Grid::from_fn(nt, ns, |i, j| 10.0 + 90.0 * t(i).powi(3) * s(j));

    println!("   t  distal mean  stiffest at s");
    for (i, row) in k.rows().enumerate() {
        let distal: Vec<f64> = row
            .iter()
            .enumerate()
            .filter(|(j, _)| s(*j) >= 0.5)
            .map(|(_, v)| *v)
            .collect();
        let mean = distal.iter().sum::<f64>() / distal.len() as f64;
        let stiffest = row
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |best, (j, &v)| {
                if v > best.1 { (j, v) } else { best }
            })
            .0;
        println!("{:>4.2}  {mean:>11.2}  {:>13.2}", t(i), s(stiffest));
    }

    let peak: Vec<f64> = k
        .cols()
        .map(|col| col.copied().fold(f64::NEG_INFINITY, f64::max))
        .collect();
    println!("largest over time, per s: {peak:.1?}");

    // Built from rows of the wrong lengths: an error that says where.
    match Grid::from_rows(vec![vec![1.0, 2.0], vec![3.0]]) {
        Err(e) => println!("ragged rows rejected: {e}"),
        Ok(_) => println!("ragged rows accepted (unexpected)"),
    }
    Ok(())
}
