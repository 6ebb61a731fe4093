//! What several test binaries of this crate share.

use stiffness_learn::{GmmSettings, GridSettings, LearnSettings, Model, learn, synthetic};

/// A small learned model (4 synthetic demos of 5 markers, 6 links, 30 grid
/// times, 6 components): quick to learn in a debug build.
pub fn small_model() -> Model {
    let demos = synthetic::generate(&synthetic::SyntheticConfig {
        demos: 4,
        markers: 5,
        rate_hz: 20.0,
        ..Default::default()
    })
    .expect("the synthetic demos");
    let settings = LearnSettings {
        links: 6,
        grid: GridSettings {
            grid_t: 30,
            ..GridSettings::default()
        },
        gmm: GmmSettings {
            components: 6,
            ..GmmSettings::default()
        },
        ..LearnSettings::default()
    }
    .check()
    .expect("valid settings");
    learn(&demos.recordings, &settings, &mut |_| {})
        .expect("learning the small model")
        .model()
        .clone()
}
