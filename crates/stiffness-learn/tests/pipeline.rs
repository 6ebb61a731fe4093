//! End-to-end tests of the pipeline on the synthetic scenario and the planar fixture.
#![allow(clippy::unwrap_used)]

#[path = "common/fixture.rs"]
mod fixture;

use fixture::fixture;
use nalgebra::Point3;
use stiffness_learn::{
    GmmSettings, GridSettings, Horizon, LearnSettings, LqrSettings, Model, Perturbation,
    PolynomialSettings, SmootherKind, Terminal, ValidLearnSettings, learn, reproduce,
    reproduce_static, synthetic,
};

fn small() -> LearnSettings {
    LearnSettings {
        links: 8,
        grid: GridSettings {
            grid_t: 50,
            train_s: 8,
        },
        gmm: GmmSettings {
            components: 12,
            ..GmmSettings::default()
        },
        ..LearnSettings::default()
    }
}

fn small_settings() -> ValidLearnSettings {
    small().check().unwrap()
}

#[test]
fn planar_fixture_end_to_end() {
    let rec = fixture("planar");
    let s = LearnSettings {
        explore_end: Some(0.45),
        ..small()
    };
    let l = learn(&rec, &s.clone().check().unwrap(), &mut |_| {}).unwrap();
    let st = l.stats();
    assert_eq!((st.demos, st.markers, st.links), (6, 6, 8));
    assert!(st.fit_rmse < 0.003, "fit_rmse {}", st.fit_rmse);
    assert!(
        st.reproduction.reproduction_rmse < st.reproduction.demo_spread_rmse,
        "{} vs {}",
        st.reproduction.reproduction_rmse,
        st.reproduction.demo_spread_rmse
    );
    let c = st.kp_t_contrast_distal.unwrap();
    assert!(c > 2.0, "distal contrast {c}");
    assert!(
        l.kp_t_norm()
            .iter()
            .chain(l.kp_s_norm())
            .all(|v| v.is_finite() && *v >= 0.0)
    );
    // the polynomial of the paper smooths far more
    let p = LearnSettings {
        smoother: SmootherKind::Polynomial(PolynomialSettings::default()),
        ..s
    };
    let lp = learn(&rec, &p.check().unwrap(), &mut |_| {}).unwrap();
    assert!(
        lp.stats().fit_rmse > 5.0 * st.fit_rmse,
        "{} vs {}",
        lp.stats().fit_rmse,
        st.fit_rmse
    );
}

#[test]
#[ignore = "full-size run; slow in a debug build"]
fn planar_fixture_full_size_meets_the_targets() {
    let rec = fixture("planar");
    let l = learn(
        &rec,
        &LearnSettings::default().check().unwrap(),
        &mut |_| {},
    )
    .unwrap();
    assert!(l.stats().fit_rmse < 0.003);
    assert!(l.stats().kp_t_contrast_distal.unwrap() >= 3.0);
}

#[test]
fn synthetic_scenario_shows_the_papers_contrast() {
    let syn = synthetic::generate(&synthetic::SyntheticConfig {
        demos: 6,
        rate_hz: 25.0,
        ..Default::default()
    })
    .unwrap();
    let s = LearnSettings::default()
        .check()
        .unwrap()
        .with_explore_end(syn.mean_explore_end())
        .unwrap();
    let l = learn(&syn.recordings, &s, &mut |_| {}).unwrap();
    assert!(
        l.stats().fit_rmse < 0.003,
        "fit_rmse {}",
        l.stats().fit_rmse
    );
    let c = l.stats().kp_t_contrast_distal.unwrap();
    assert!(c > 2.5, "distal contrast {c}");
}

/// The model file as a CBOR value, to tamper with.
fn as_value(bytes: &[u8]) -> ciborium::Value {
    ciborium::from_reader(bytes).unwrap()
}

fn to_bytes(v: &ciborium::Value) -> Vec<u8> {
    let mut out = Vec::new();
    ciborium::into_writer(v, &mut out).unwrap();
    out
}

/// Sets the top-level `key` of a CBOR map.
fn with_key(v: &ciborium::Value, key: &str, value: ciborium::Value) -> ciborium::Value {
    let mut v = v.clone();
    if let ciborium::Value::Map(m) = &mut v {
        for (k, x) in m.iter_mut() {
            if k.as_text() == Some(key) {
                *x = value.clone();
            }
        }
    }
    v
}

#[test]
fn model_round_trip_and_version_checks() {
    let syn = synthetic::generate(&synthetic::SyntheticConfig {
        demos: 3,
        rate_hz: 15.0,
        ..Default::default()
    })
    .unwrap();
    let l = learn(&syn.recordings, &small_settings(), &mut |_| {}).unwrap();
    let bytes = l.model().to_cbor().unwrap();
    let back = Model::from_cbor(&bytes).unwrap();
    assert_eq!(back.to_cbor().unwrap(), bytes, "exact round trip");
    assert_eq!(back.settings(), l.model().settings());
    assert_eq!(back.gmm().means(), l.model().gmm().means());

    let v = as_value(&bytes);
    let version = |n: u64| to_bytes(&with_key(&v, "version", n.into()));
    let e = Model::from_cbor(&version(1)).unwrap_err().to_string();
    assert_eq!(
        e,
        "model file: model version 1 was written by an older stiffness; re-run learn"
    );
    let e = Model::from_cbor(&version(u64::from(stiffness_learn::MODEL_VERSION) + 1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("version") && e.contains("newer"), "{e}");
    assert!(Model::from_cbor(&version(0)).is_err());

    let e = Model::from_cbor(&to_bytes(&with_key(&v, "format", "gmm".into())))
        .unwrap_err()
        .to_string();
    assert!(e.contains("format"), "{e}");

    for n in [1, 10, bytes.len() / 2, bytes.len() - 1] {
        let e = Model::from_cbor(&bytes[..n]).unwrap_err().to_string();
        assert!(!e.contains("Semantic") && !e.contains("Io("), "{e}");
    }
    assert!(Model::from_cbor(b"not cbor at all").is_err());

    // Inconsistent contents: a grid of another shape, a bad mixture, bad settings.
    let other_grid = with_key(
        &v,
        "grid_t",
        ciborium::Value::Array(vec![0.0.into(), 1.0.into()]),
    );
    let e = Model::from_cbor(&to_bytes(&other_grid))
        .unwrap_err()
        .to_string();
    assert!(e.contains("grid_t has 2 values"), "{e}");
    let no_gmm = with_key(&v, "gmm", ciborium::Value::Text("none".into()));
    assert!(Model::from_cbor(&to_bytes(&no_gmm)).is_err());
    let mut settings = small();
    settings.links = 0;
    let mut raw = Vec::new();
    ciborium::into_writer(&settings, &mut raw).unwrap();
    let bad_settings = with_key(&v, "settings", as_value(&raw));
    let e = Model::from_cbor(&to_bytes(&bad_settings))
        .unwrap_err()
        .to_string();
    assert!(e.contains("links"), "{e}");
}

#[test]
fn reproduction_from_the_mean_stays_near_the_mean_and_recovers_from_a_push() {
    let syn = synthetic::generate(&synthetic::SyntheticConfig {
        demos: 5,
        rate_hz: 20.0,
        ..Default::default()
    })
    .unwrap();
    let l = learn(&syn.recordings, &small_settings(), &mut |_| {}).unwrap();
    let m = l.model();
    let mean = reproduce(m, &Perturbation::default()).unwrap();
    // the unperturbed controller tracks the GMR mean shape
    let (mut sq, mut n, mut worst) = (0.0, 0.0, 0.0_f64);
    for (i, joints) in mean.joints.iter().enumerate() {
        for (j, q) in joints.iter().enumerate() {
            for (v, qv) in q.iter().take(3).enumerate() {
                let e = qv - m.mean().at(i, j)[v];
                sq += e * e;
                n += 1.0;
                worst = worst.max(e.abs());
            }
        }
    }
    let rms = (sq / n).sqrt();
    assert!(
        rms < 0.02 && worst < 0.15,
        "tracking error rms {rms}, max {worst} rad"
    );
    let pushed = reproduce(m, &"theta_z=0.2".parse().unwrap()).unwrap();
    let tip = |t: &stiffness_learn::Trajectory, i: usize| *t.markers[i].last().unwrap();
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let first = dist(tip(&pushed, 0), tip(&mean, 0));
    let last = dist(tip(&pushed, mean.t.len() - 1), tip(&mean, mean.t.len() - 1));
    assert!(first > 0.05, "the push moves the tip ({first})");
    assert!(
        last < 0.2 * first,
        "the controller pulls it back: {last} vs {first}"
    );
    // the arm-index-directed system rebuilds the mean pose from the base
    let st = reproduce_static(m, &Perturbation::default()).unwrap();
    let d: Vec<f64> = st
        .markers
        .iter()
        .zip(&mean.markers)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(p, q)| dist(*p, *q)))
        .collect();
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    let spread = l.stats().reproduction.demo_spread_rmse;
    assert!(
        rms < 0.5 * spread,
        "static pose error {rms} against the demos' spread {spread}"
    );
}

#[test]
fn infinite_horizon_and_single_demo_are_defined() {
    let syn = synthetic::generate(&synthetic::SyntheticConfig {
        demos: 1,
        rate_hz: 15.0,
        ..Default::default()
    })
    .unwrap();
    for terminal in [Terminal::Zero, Terminal::Stationary] {
        let s = LearnSettings {
            lqr: LqrSettings {
                horizon: Horizon::Infinite,
                terminal,
                ..LqrSettings::default()
            },
            ..small()
        };
        let l = learn(&syn.recordings, &s.check().unwrap(), &mut |_| {}).unwrap();
        let w = &l.stats().warnings;
        assert_eq!(
            w[0],
            stiffness_learn::LearnWarning::SingleDemonstration,
            "{w:?}"
        );
        assert!(l.kp_t_norm().iter().all(|v| v.is_finite() && *v > 0.0));
    }
}

#[test]
fn bad_input_is_an_error_before_any_work() {
    let syn = synthetic::generate(&synthetic::SyntheticConfig {
        demos: 2,
        rate_hz: 15.0,
        ..Default::default()
    })
    .unwrap();
    let mut rec = syn.recordings.clone();
    rec.demos[1].markers[5].pop();
    let e = learn(&rec, &small_settings(), &mut |_| {
        panic!("no stage may start")
    })
    .unwrap_err();
    assert!(
        e.is_input_error() && e.to_string().contains("demo 2"),
        "{e}"
    );
    let s = LearnSettings {
        smoother: SmootherKind::Polynomial(PolynomialSettings::default()),
        ..small()
    };
    let mut short = syn.recordings.clone();
    short.demos[0].times.truncate(6);
    short.demos[0].markers.truncate(6);
    let e = learn(&short, &s.check().unwrap(), &mut |_| {
        panic!("no stage may start")
    })
    .unwrap_err();
    assert!(e.to_string().contains("samples"), "{e}");
    let e = LearnSettings {
        links: 0,
        ..small()
    }
    .check()
    .unwrap_err();
    assert!(e.is_input_error());
    // Markers that coincide: a kinematics error whose cause is the data.
    let mut flat = syn.recordings.clone();
    for m in flat.demos[1].markers[3].iter_mut() {
        *m = Point3::new(0.1, 0.0, 0.0);
    }
    let e = learn(&flat, &small_settings(), &mut |_| {}).unwrap_err();
    assert!(e.is_input_error(), "{e}");
    assert!(std::error::Error::source(&e).is_some(), "{e}");
}
