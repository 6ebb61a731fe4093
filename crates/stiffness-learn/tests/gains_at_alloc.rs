//! `Model::gains_at` and `Model::mean_at` do not allocate: a 1 kHz controller calls it every
//! tick. This test binary (one test, as dhat's heap testing requires) counts
//! every heap allocation made while the gains are queried at many (t, s) in
//! [0, 1]^2, grid points and the corners included.
#![allow(clippy::unwrap_used)]

mod common;

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

#[test]
fn gains_at_and_mean_at_make_no_allocation() {
    // Learned before the profiler starts: only the queries are counted.
    let model = common::small_model();
    let mut queries: Vec<(f64, f64)> = (0..=40)
        .flat_map(|a| (0..=40).map(move |b| (f64::from(a) / 40.0, f64::from(b) / 40.0)))
        .collect();
    queries.extend(model.grid_t().iter().map(|&t| (t, model.grid_s()[0])));

    let profiler = dhat::Profiler::builder().testing().build();
    let mut sum = 0.0;
    for &(t, s) in &queries {
        let g = model.gains_at(t, s).unwrap();
        sum += g.kp_t[(0, 0)] + g.kv_t[(1, 1)] + g.kp_s[(2, 2)] + g.kv_s[(3, 3)];
        let m = model.mean_at(t, s).unwrap();
        sum += m.q[0] * 0.0 + m.dq_dt[1] * 0.0;
    }
    let during = dhat::HeapStats::get().total_blocks;
    // The counter itself works: one allocation is seen.
    let v = std::hint::black_box(vec![1u8; 64]);
    let after_one = dhat::HeapStats::get().total_blocks;
    drop(v);
    drop(profiler);

    assert!(sum.is_finite() && sum > 0.0, "gains summed to {sum}");
    assert_eq!(
        during,
        0,
        "{during} allocations in {} calls of gains_at and mean_at",
        queries.len()
    );
    assert_eq!(after_one, 1, "the allocation counter missed a Vec");
}
