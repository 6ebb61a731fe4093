//! A 20-link learned model (the `stiffness demo` task, learned with the
//! default settings) on the engine: the undisturbed run of the learned
//! controller over the whole task must not diverge, and the tip must stay
//! near the mean shape's tip. Before the elongations had an axial stiffness
//! this run diverged within the first second; measured now (1 substep):
//! worst tip error 0.062 m, final-phase RMS 0.018 m, for L0 = 0.40 m. The
//! bounds (a quarter and a tenth of L0) check that the arm stays controlled,
//! not the 5 mm tracking target (docs/results.md, "Closed loop").

use arm_sim::{
    ControllerKind, Disturbances, FINAL_PHASE, ModelController, RunSettings, Scenario,
    ScenarioOptions, simulate,
};
use stiffness_learn::{LearnSettings, learn, synthetic};

#[test]
fn a_20_link_learned_model_tracks_its_mean_without_diverging() {
    let demos = synthetic::generate(&synthetic::SyntheticConfig::default()).expect("demos");
    let settings = LearnSettings::default().check().expect("settings");
    let model = learn(&demos.recordings, &settings, &mut |_| {})
        .expect("learns")
        .model()
        .clone();
    assert_eq!(model.links(), 20);
    let scenario = Scenario::from_model(&model, &ScenarioOptions::default()).expect("scenario");
    let controller = ModelController::new(&model, ControllerKind::Learned).expect("controller");
    let run = RunSettings {
        arm: scenario.arm.clone(),
        end_s: scenario.task_s,
        sample_every: 100,
    };
    let trace = simulate(&controller, &run, &Disturbances::default()).expect("runs");
    assert!(trace.diverged.is_none(), "{:?}", trace.diverged);
    let l0 = model.rest_length();
    let err: Vec<(f64, f64)> = trace
        .step_t
        .iter()
        .zip(trace.step_tip.iter().zip(&trace.step_reference_tip))
        .map(|(t, (a, b))| (*t, (a - b).norm()))
        .collect();
    let worst = err.iter().map(|e| e.1).fold(0.0, f64::max);
    let last: Vec<f64> = err
        .iter()
        .filter(|e| e.0 >= FINAL_PHASE * scenario.task_s)
        .map(|e| e.1)
        .collect();
    let rms = (last.iter().map(|e| e * e).sum::<f64>() / last.len() as f64).sqrt();
    assert!(worst < 0.25 * l0, "the tip strayed {worst} m (L0 {l0} m)");
    assert!(rms < 0.1 * l0, "final-phase tip RMS {rms} m (L0 {l0} m)");
}
