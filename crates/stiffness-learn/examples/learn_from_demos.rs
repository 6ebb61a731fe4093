//! Learns the stiffness of a continuum arm from recordings given as rows
//! `demo, time, marker, x, y, z` (what a DEMOS.csv file holds; here the rows
//! come from the synthetic reaching task) and prints the stiffness contrast
//! between the final phase and the exploration.
//!
//! `cargo run --release -p stiffness-learn --example learn_from_demos`
// An example reports on standard output.
#![allow(clippy::print_stdout)]

use stiffness_learn::{Demo, LearnSettings, Point3, Recordings, learn, synthetic, window_mean};

/// Rows `[demo, time, marker, x, y, z]` into recordings: one demo per id (in
/// order of appearance), one sample per time, markers in order.
fn recordings_from_rows(rows: &[[f64; 6]]) -> Recordings {
    let mut demos: Vec<Demo> = Vec::new();
    let mut n_markers = 0;
    for &[id, time, marker, x, y, z] in rows {
        n_markers = n_markers.max(marker as usize + 1);
        if demos.last().is_none_or(|d| d.id != id as i64) {
            demos.push(Demo {
                id: id as i64,
                times: Vec::new(),
                markers: Vec::new(),
            });
        }
        let Some(d) = demos.last_mut() else { continue };
        if d.times.last() != Some(&time) {
            d.times.push(time);
            d.markers.push(Vec::new());
        }
        if let Some(sample) = d.markers.last_mut() {
            sample.push(Point3::new(x, y, z));
        }
    }
    Recordings { demos, n_markers }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Six synthetic demonstrations of the reaching task, as DEMOS.csv rows.
    let syn = synthetic::generate(&synthetic::SyntheticConfig {
        demos: 6,
        rate_hz: 25.0,
        ..Default::default()
    })?;
    let mut rows = Vec::new();
    for d in &syn.recordings.demos {
        for (t, sample) in d.times.iter().zip(&d.markers) {
            for (m, p) in sample.iter().enumerate() {
                rows.push([d.id as f64, *t, m as f64, p.x, p.y, p.z]);
            }
        }
    }

    let recordings = recordings_from_rows(&rows);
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
