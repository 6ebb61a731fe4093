//! `stiffness_gains_at`, `stiffness_mean_at` and `stiffness_model_facts`
//! allocate nothing on success: a 1 kHz controller calls them every tick.
//! One test, as dhat's heap testing requires; the counter is shown to see
//! the allocation of an error message.
#![allow(clippy::unwrap_used)]

mod common;

use common::Handle;
use stiffness_capi::*;

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

#[test]
fn queries_make_no_allocation() {
    let h = Handle::small();
    let queries: Vec<(f64, f64)> = (0..=30)
        .flat_map(|a| (0..=30).map(move |b| (f64::from(a) / 30.0, f64::from(b) / 30.0)))
        .collect();
    let mut g = StiffnessGains::default();
    let mut m = StiffnessMean::default();
    let mut f = std::mem::MaybeUninit::<StiffnessFacts>::uninit();

    let profiler = dhat::Profiler::builder().testing().build();
    let mut sum = 0.0;
    for &(t, s) in &queries {
        // SAFETY: a live handle and writable structs.
        unsafe {
            assert_eq!(stiffness_gains_at(h.0, t, s, &mut g), StiffnessStatus::Ok);
            assert_eq!(stiffness_mean_at(h.0, t, s, &mut m), StiffnessStatus::Ok);
            assert_eq!(
                stiffness_model_facts(h.0, f.as_mut_ptr()),
                StiffnessStatus::Ok
            );
        }
        sum += g.kp_t[5] + g.kv_s[0] + m.q[1];
    }
    let during = dhat::HeapStats::get().total_blocks;
    // SAFETY: as above; out of range, so the message is allocated.
    let st = unsafe { stiffness_gains_at(h.0, 2.0, 0.5, &mut g) };
    let after_error = dhat::HeapStats::get().total_blocks;
    drop(profiler);

    assert!(sum.is_finite());
    assert_eq!(st, StiffnessStatus::OutOfRange);
    assert_eq!(
        during,
        0,
        "{during} allocations in {} queries",
        queries.len()
    );
    assert!(after_error > 0, "the counter missed the error message");
}
