//! `Model::mean_at`: exact at grid points, bilinear between them, and its
//! time derivative the central difference of the grid mean in seconds.
#![allow(clippy::unwrap_used)]

mod common;

#[test]
fn mean_at_matches_the_grid_and_its_differences() {
    let model = common::small_model();
    let (gt, gs) = (model.grid_t(), model.grid_s());
    let nt = gt.len();
    let mean = model.mean();
    for (i, &t) in gt.iter().enumerate() {
        for (j, &s) in gs.iter().enumerate() {
            let m = model.mean_at(t, s).unwrap();
            assert_eq!(
                m.q,
                *mean.get(i, j).unwrap(),
                "mean at grid point ({i}, {j})"
            );
            let (lo, hi) = (i.saturating_sub(1), (i + 1).min(nt - 1));
            let want = (mean.get(hi, j).unwrap() - mean.get(lo, j).unwrap())
                / ((gt[hi] - gt[lo]) * model.duration_s());
            assert!(
                (m.dq_dt - want).norm() <= 1e-12 * (1.0 + want.norm()),
                "rate at ({i}, {j}): {} vs {}",
                m.dq_dt,
                want
            );
        }
    }
    // Half-way between two grid times on a grid column: the average.
    let (t, s) = (0.5 * (gt[3] + gt[4]), gs[2]);
    let m = model.mean_at(t, s).unwrap();
    let avg = (mean.get(3, 2).unwrap() + mean.get(4, 2).unwrap()) / 2.0;
    assert!((m.q - avg).norm() <= 1e-12 * (1.0 + avg.norm()));
    for (t, s) in [
        (-0.1, 0.5),
        (0.5, 1.5),
        (f64::NAN, 0.0),
        (0.0, f64::INFINITY),
    ] {
        let e = model.mean_at(t, s).unwrap_err().to_string();
        assert!(e.contains("must lie in [0, 1]"), "{e}");
    }
}
