//! End-to-end tests of the pipeline on the synthetic scenario and the planar fixture.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use nalgebra::Point3;
use stiffness_learn::{
    Demo, HorizonKind, LearnSettings, Model, Perturbation, Recordings, SmootherKind, learn,
    reproduce, reproduce_static, synthetic,
};

fn small_settings() -> LearnSettings {
    LearnSettings {
        links: 8,
        grid_t: 50,
        components: 12,
        train_s: 8,
        ..Default::default()
    }
}

/// DEMOS.csv without the CLI: columns demo,time,marker,x,y,z, sorted.
fn read_fixture(path: &Path) -> Recordings {
    let text = std::fs::read_to_string(path).unwrap();
    let mut demos: Vec<Demo> = Vec::new();
    let mut n_markers = 0;
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line.split(',').map(|x| x.trim().parse().unwrap()).collect();
        let (id, time, m) = (v[0] as i64, v[1], v[2] as usize);
        n_markers = n_markers.max(m + 1);
        if demos.last().is_none_or(|d| d.id != id) {
            demos.push(Demo {
                id,
                times: vec![],
                markers: vec![],
            });
        }
        let d = demos.last_mut().unwrap();
        if d.times.last() != Some(&time) {
            d.times.push(time);
            d.markers.push(vec![]);
        }
        d.markers
            .last_mut()
            .unwrap()
            .push(Point3::new(v[3], v[4], v[5]));
    }
    Recordings { demos, n_markers }
}

fn fixture(name: &str) -> Recordings {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/arm")
        .join(name)
        .join("DEMOS.csv");
    read_fixture(&p)
}

#[test]
fn planar_fixture_end_to_end() {
    let rec = fixture("planar");
    let s = LearnSettings {
        explore_end: 0.45,
        ..small_settings()
    };
    let l = learn(&rec, &s, &mut |_| {}).unwrap();
    let st = &l.stats;
    assert_eq!((st.demos, st.markers, st.links), (6, 6, 8));
    assert!(st.fit_rmse < 0.003, "fit_rmse {}", st.fit_rmse);
    assert!(
        st.reproduction_rmse < st.demo_spread_rmse,
        "{} vs {}",
        st.reproduction_rmse,
        st.demo_spread_rmse
    );
    let c = st.kp_t_contrast_distal.unwrap();
    assert!(c > 2.0, "distal contrast {c}");
    assert!(
        l.kp_t_norm
            .iter()
            .chain(&l.kp_s_norm)
            .all(|v| v.is_finite() && *v >= 0.0)
    );
    // the polynomial of the paper smooths far more
    let p = LearnSettings {
        smoother: SmootherKind::Polynomial { degree: 7 },
        ..s
    };
    let lp = learn(&rec, &p, &mut |_| {}).unwrap();
    assert!(
        lp.stats.fit_rmse > 5.0 * st.fit_rmse,
        "{} vs {}",
        lp.stats.fit_rmse,
        st.fit_rmse
    );
}

#[test]
#[ignore = "full-size run; slow in a debug build"]
fn planar_fixture_full_size_meets_the_targets() {
    let rec = fixture("planar");
    let l = learn(&rec, &LearnSettings::default(), &mut |_| {}).unwrap();
    assert!(l.stats.fit_rmse < 0.003);
    assert!(l.stats.kp_t_contrast_distal.unwrap() >= 3.0);
}

#[test]
fn synthetic_scenario_shows_the_papers_contrast() {
    let syn = synthetic::generate(&synthetic::SyntheticConfig {
        demos: 6,
        rate_hz: 25.0,
        ..Default::default()
    })
    .unwrap();
    let s = LearnSettings {
        explore_end: syn.mean_explore_end(),
        links: 20,
        ..Default::default()
    };
    let l = learn(&syn.recordings, &s, &mut |_| {}).unwrap();
    assert!(l.stats.fit_rmse < 0.003, "fit_rmse {}", l.stats.fit_rmse);
    let c = l.stats.kp_t_contrast_distal.unwrap();
    assert!(c > 2.5, "distal contrast {c}");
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
    let bytes = l.model.to_cbor().unwrap();
    let back = Model::from_cbor(&bytes).unwrap();
    assert_eq!(back, l.model);

    let mut newer = l.model.clone();
    newer.version = stiffness_learn::MODEL_VERSION + 1;
    let e = Model::from_cbor(&newer.to_cbor().unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("version") && e.contains("newer"), "{e}");

    let mut other = l.model.clone();
    other.format = "gmm".into();
    let e = Model::from_cbor(&other.to_cbor().unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("format"), "{e}");

    assert!(
        Model::from_cbor(&bytes[..bytes.len() / 2]).is_err(),
        "truncated file"
    );
    assert!(Model::from_cbor(b"not cbor at all").is_err());

    let mut broken = l.model.clone();
    broken.along_t.kp.pop();
    assert!(
        Model::from_cbor(&broken.to_cbor().unwrap()).is_err(),
        "inconsistent sizes"
    );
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
    let m = &l.model;
    let mean = reproduce(m, &Perturbation::default()).unwrap();
    // the unperturbed controller tracks the GMR mean shape
    let ns = m.grid_s.len();
    let (mut sq, mut n, mut worst) = (0.0, 0.0, 0.0_f64);
    for (i, joints) in mean.joints.iter().enumerate() {
        for (j, q) in joints.iter().enumerate() {
            for (v, qv) in q.iter().take(3).enumerate() {
                let e = qv - m.mean[(i * ns + j) * 4 + v];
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
    let spread = l.stats.demo_spread_rmse;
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
    let s = LearnSettings {
        horizon: HorizonKind::Infinite,
        ..small_settings()
    };
    let l = learn(&syn.recordings, &s, &mut |_| {}).unwrap();
    assert_eq!(l.stats.warnings.len(), 1);
    assert!(l.kp_t_norm.iter().all(|v| v.is_finite() && *v > 0.0));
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
        smoother: SmootherKind::Polynomial { degree: 7 },
        ..small_settings()
    };
    let mut short = syn.recordings.clone();
    short.demos[0].times.truncate(6);
    short.demos[0].markers.truncate(6);
    let e = learn(&short, &s, &mut |_| panic!("no stage may start")).unwrap_err();
    assert!(e.to_string().contains("samples"), "{e}");
    let e = learn(
        &syn.recordings,
        &LearnSettings {
            links: 0,
            ..small_settings()
        },
        &mut |_| {},
    )
    .unwrap_err();
    assert!(e.is_input_error());
}
