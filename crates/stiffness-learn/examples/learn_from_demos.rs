//! Learns the stiffness of a continuum arm from recordings given as rows
//! `demo, time, marker, x, y, z` (what a DEMOS.csv file holds; here the rows
//! come from the synthetic reaching task, through stiffness-io's writer and
//! reader) and prints the stiffness contrast between the final phase and the
//! exploration.
//!
//! `cargo run --release -p stiffness-learn --example learn_from_demos`
// An example reports on standard output.
#![allow(clippy::print_stdout)]

use stiffness_learn::{LearnSettings, learn, synthetic, window_mean};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Six synthetic demonstrations of the reaching task, as a DEMOS.csv file
    // would hold them (written and read back by stiffness-io).
    let syn = synthetic::generate(&synthetic::SyntheticConfig {
        demos: 6,
        rate_hz: 25.0,
        ..Default::default()
    })?;
    let text = stiffness_io::demos::to_csv(&syn.recordings)?;
    let recordings = stiffness_io::demos::parse_bytes(text.as_bytes(), "DEMOS.csv")?.recordings;
    let settings = LearnSettings::default().check()?; // 20 links, P-splines, K = 25, ...
    let learned = learn(&recordings, &settings, &mut |stage| {
        eprintln!("{stage} ...")
    })?;

    let stats = learned.stats();
    println!(
        "{} demos, {} markers: fit error {:.1} mm, {} components",
        stats.demos,
        stats.markers,
        stats.fit_rmse * 1e3,
        stats.components
    );
    let m = learned.model();
    let kp = learned.kp_t_norm();
    let mean = |t: (f64, f64), s: (f64, f64)| window_mean(kp, m.grid_t(), m.grid_s(), t, s);
    if let (Some(fin), Some(exp)) = (
        mean((0.8, 1.0), (0.5, 1.0)),
        mean((0.0, settings.explore_end()), (0.5, 1.0)),
    ) {
        println!(
            "distal half: kp_t {fin:.0} 1/s² in the final phase, {exp:.0} 1/s² in the exploration: \
             {:.1} times stiffer",
            fin / exp
        );
    }
    if let Some(c) = stats.kp_t_contrast_proximal {
        println!("proximal half: {c:.1} times stiffer");
    }
    Ok(())
}
