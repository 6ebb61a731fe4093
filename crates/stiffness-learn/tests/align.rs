//! The alignment stage and K chosen by BIC, end to end on synthetic demos
//! with a timing spread.
#![allow(clippy::unwrap_used)]

use stiffness_learn::{
    AlignMethod, AlignSettings, ComponentRange, GmmSettings, GridSettings, LearnSettings, Model,
    learn, synthetic,
};

fn spread_demos() -> synthetic::Synthetic {
    synthetic::generate(&synthetic::SyntheticConfig {
        demos: 5,
        markers: 6,
        rate_hz: 25.0,
        timing_spread: 0.15,
        seed: 4,
        ..Default::default()
    })
    .unwrap()
}

fn settings(method: AlignMethod, auto: Option<ComponentRange>) -> LearnSettings {
    LearnSettings {
        links: 8,
        grid: GridSettings {
            grid_t: 40,
            train_s: 8,
        },
        gmm: GmmSettings {
            components: 8,
            auto,
            ..GmmSettings::default()
        },
        align: AlignSettings {
            method,
            ..AlignSettings::default()
        },
        ..LearnSettings::default()
    }
}

#[test]
fn landmarks_pull_the_approach_ends_together_and_the_model_records_the_method() {
    let syn = spread_demos();
    let s = settings(AlignMethod::Landmarks, None).check().unwrap();
    let l = learn(&syn.recordings, &s, &mut |_| {}).unwrap();
    let a = l.alignment();
    assert_eq!(a.method, AlignMethod::Landmarks);
    assert_eq!(a.demos.len(), 5);
    assert!(l.stats().warnings.is_empty(), "{:?}", l.stats().warnings);
    // each demo's true approach end, before and after its warp
    let before = &syn.approach_end;
    let after: Vec<f64> = a
        .demos
        .iter()
        .zip(before)
        .map(|(d, &t)| d.warp.eval(t).unwrap())
        .collect();
    let range = |v: &[f64]| {
        v.iter().copied().fold(f64::MIN, f64::max) - v.iter().copied().fold(f64::MAX, f64::min)
    };
    assert!(
        range(&after) < 0.6 * range(before),
        "{before:?} -> {after:?}"
    );
    for d in &l.stats().alignment.demos {
        assert!(d.quartiles.windows(2).all(|w| w[1] > w[0]));
        assert!(d.quartiles.iter().all(|q| (0.0..=1.0).contains(q)));
    }
    assert!(l.stats().fit_rmse < 0.01, "{}", l.stats().fit_rmse);
    let back = Model::from_cbor(&l.model().to_cbor().unwrap()).unwrap();
    assert_eq!(back.settings().align.method, AlignMethod::Landmarks);
}

#[test]
fn none_is_the_identity_and_dtw_runs() {
    let syn = spread_demos();
    let none = learn(
        &syn.recordings,
        &settings(AlignMethod::None, None).check().unwrap(),
        &mut |_| {},
    )
    .unwrap();
    assert!(
        none.stats()
            .alignment
            .demos
            .iter()
            .all(|d| d.quartiles == [0.25, 0.5, 0.75])
    );
    let dtw = learn(
        &syn.recordings,
        &settings(AlignMethod::Dtw, None).check().unwrap(),
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(dtw.stats().alignment.method, "dtw");
    assert!(dtw.stats().fit_rmse.is_finite());
    assert_ne!(dtw.kp_t_norm(), none.kp_t_norm());
}

#[test]
fn components_auto_trains_the_chosen_k_and_reports_every_score() {
    let syn = spread_demos();
    let range = ComponentRange { min: 2, max: 7 };
    let s = settings(AlignMethod::None, Some(range)).check().unwrap();
    let l = learn(&syn.recordings, &s, &mut |_| {}).unwrap();
    let sel = l.stats().selection.as_ref().unwrap();
    assert_eq!(sel.criterion, "bic");
    let ks: Vec<usize> = sel.scores.iter().map(|p| p.0).collect();
    assert_eq!(ks, (2..=7).collect::<Vec<_>>());
    let best = sel
        .scores
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert_eq!(sel.chosen, best.0);
    assert_eq!(l.stats().components, sel.chosen);
    assert_eq!(l.model().settings().gmm.components, sel.chosen);
    assert_eq!(l.model().settings().gmm.auto, Some(range));
    // a range above what the data allows is capped, with a warning
    let wide = ComponentRange { min: 2, max: 900 };
    let s = settings(AlignMethod::None, Some(wide)).check().unwrap();
    let l = learn(&syn.recordings, &s, &mut |_| {}).unwrap();
    let sel = l.stats().selection.as_ref().unwrap();
    assert_eq!(sel.range.max, 20, "grid_t 40 allows at most 20");
    assert!(
        l.stats()
            .warnings
            .iter()
            .any(|w| w.to_string().contains("auto:2-900")),
        "{:?}",
        l.stats().warnings
    );
}
