//! Three demonstrations of the same reach that start moving at different
//! times, put on one clock twice: by DTW (reference = the medoid, recentred)
//! and by landmarks (start of the approach, settling). Prints, for each demo,
//! when its tip starts to move on its own clock and on each common timeline.
//!
//! `cargo run -p time-align --example align_demos`

#![allow(clippy::print_stdout, reason = "an example prints its results")]

use time_align::{
    AlignError, ApproachSettings, DtwTimeline, Series, approach_start, dtw_timeline,
    landmark_timeline, reach_landmarks,
};

/// A 3-D tip path that rests at the start, moves from `start` to
/// `start + 0.4` (smooth step) and rests at the target; `wobble` adds a small
/// deterministic ripple, as a hand would.
fn reach(start: f64, wobble: f64, n: usize) -> Result<Series, AlignError> {
    let rows: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            let u = ((t - start) / 0.4).clamp(0.0, 1.0);
            let step = u * u * (3.0 - 2.0 * u);
            let ripple = wobble * (40.0 * t).sin();
            [0.3 * step + ripple, 0.1 * step, 0.05 * step - ripple]
        })
        .collect();
    Series::from_rows(&rows)
}

fn main() -> Result<(), AlignError> {
    let starts = [0.15, 0.25, 0.35];
    let demos = starts
        .iter()
        .zip([0.001, -0.0015, 0.002])
        .zip([400, 380, 420])
        .map(|((&s, w), n)| reach(s, w, n))
        .collect::<Result<Vec<_>, _>>()?;

    let settings = ApproachSettings::default();
    let own: Vec<f64> = demos
        .iter()
        .map(|d| approach_start(d, &settings))
        .collect::<Result<_, _>>()?;

    let by_dtw = dtw_timeline(&demos, &DtwTimeline::default())?;
    let landmarks = demos
        .iter()
        .map(|d| reach_landmarks(d, &settings).map(|l| l.to_vec()))
        .collect::<Result<Vec<_>, _>>()?;
    let by_landmarks = landmark_timeline(&landmarks)?;

    println!("DTW reference (medoid): demo {}", by_dtw.reference);
    println!("demo  moves at (own t)  on the DTW timeline  on the landmark timeline");
    for (k, &t) in own.iter().enumerate() {
        println!(
            "{k:>4}  {t:>17.3}  {:>20.3}  {:>25.3}",
            by_dtw.warps[k].eval(t)?,
            by_landmarks[k].eval(t)?
        );
    }
    let spread = |f: &dyn Fn(usize) -> Result<f64, AlignError>| -> Result<f64, AlignError> {
        let v = (0..own.len()).map(f).collect::<Result<Vec<_>, _>>()?;
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        Ok(hi - lo)
    };
    println!(
        "spread of the start of motion: own {:.3}, DTW {:.3}, landmarks {:.3}",
        spread(&|k| Ok(own[k]))?,
        spread(&|k| by_dtw.warps[k].eval(own[k]))?,
        spread(&|k| by_landmarks[k].eval(own[k]))?
    );
    Ok(())
}
