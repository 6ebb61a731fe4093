//! Wall time of one closed-loop run (the learned controller, no disturbance,
//! the default scenario's arm and step) on a model file, repeated: median,
//! minimum and maximum of the runs, one thread.
//!
//! `cargo run --release -p arm-sim --example timing -- MODEL [REPEATS] [SUBSTEPS]`
//!
//! MODEL is a model file that `stiffness learn` wrote, or a number of links
//! N: a model learned with N links from the built-in synthetic demonstrations
//! (`stiffness demo`'s task), so that the example runs without any file.
#![allow(clippy::print_stdout)]

use std::time::Instant;

use arm_sim::{
    ControllerKind, Disturbances, ModelController, RunSettings, Scenario, ScenarioOptions, simulate,
};
use stiffness_learn::{LearnSettings, Model, learn, synthetic};

/// The model file at `arg`, or one learned with `arg` links from the
/// built-in synthetic demonstrations.
fn model_of(arg: &str) -> Result<Model, Box<dyn std::error::Error>> {
    if let Ok(links) = arg.parse::<usize>() {
        let demos = synthetic::generate(&synthetic::SyntheticConfig::default())?;
        let settings = LearnSettings {
            links,
            ..LearnSettings::default()
        }
        .check()?;
        return Ok(learn(&demos.recordings, &settings, &mut |_| {})?
            .model()
            .clone());
    }
    Ok(Model::from_bytes(&std::fs::read(arg)?)?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .ok_or("usage: timing MODEL|LINKS [REPEATS] [SUBSTEPS]")?;
    let repeats: usize = args.next().map_or(Ok(5), |s| s.parse())?;
    let substeps: usize = args
        .next()
        .map_or(Ok(ScenarioOptions::default().substeps), |s| s.parse())?;
    let model = model_of(&path)?;
    let options = ScenarioOptions {
        substeps,
        ..ScenarioOptions::default()
    };
    let scenario = Scenario::from_model(&model, &options)?;
    let controller = ModelController::new(&model, ControllerKind::Learned)?;
    let run = RunSettings {
        arm: scenario.arm.clone(),
        end_s: scenario.task_s,
        sample_every: 10,
    };
    let mut times = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats {
        let start = Instant::now();
        let trace = simulate(&controller, &run, &Disturbances::default())?;
        times.push(start.elapsed().as_secs_f64());
        last = Some(std::hint::black_box(trace));
    }
    if let Some(trace) = last {
        let worst = trace
            .step_tip
            .iter()
            .zip(&trace.step_reference_tip)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        match &trace.diverged {
            Some(d) => println!("diverged at t = {:.3} s ({})", d.t_s, d.reason),
            None => println!("ran to the end; worst tip error {worst:.4} m"),
        }
    }
    times.sort_by(f64::total_cmp);
    println!(
        "links {} task {:.3} s dt {} s substeps {} steps {}: median {:.3} s, min {:.3} s, max {:.3} s over {repeats} runs",
        model.links(),
        scenario.task_s,
        run.arm.dt,
        run.arm.substeps,
        (scenario.task_s / run.arm.dt).round(),
        times[times.len() / 2],
        times[0],
        times[times.len() - 1]
    );
    Ok(())
}
