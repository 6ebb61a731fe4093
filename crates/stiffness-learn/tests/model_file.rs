//! The model file in both encodings (read by content, validated field by
//! field, errors in words) and `Model::gains_at` (physical units, bilinear).
#![allow(clippy::unwrap_used)]

use std::sync::OnceLock;

use nalgebra::Matrix4;
use proptest::prelude::*;
use stiffness_learn::{
    GmmSettings, GridSettings, Horizon, LearnSettings, LqrSettings, Model, ModelFormat,
    PhysicalGains, learn, synthetic,
};

mod common;

/// One small learned model, shared by the tests.
fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(common::small_model)
}

fn json_value(m: &Model) -> serde_json::Value {
    serde_json::from_str(&m.to_json().unwrap()).unwrap()
}

fn read_json(v: &serde_json::Value) -> Result<Model, String> {
    Model::from_bytes(v.to_string().as_bytes()).map_err(|e| e.to_string())
}

fn read_cbor(v: &ciborium::Value) -> Result<Model, String> {
    let mut bytes = Vec::new();
    ciborium::into_writer(v, &mut bytes).unwrap();
    Model::from_bytes(&bytes).map_err(|e| e.to_string())
}

fn cbor_value(m: &Model) -> ciborium::Value {
    ciborium::from_reader(m.to_cbor().unwrap().as_slice()).unwrap()
}

/// The entry `key` of a CBOR map.
fn cbor_field<'a>(v: &'a mut ciborium::Value, key: &str) -> &'a mut ciborium::Value {
    let ciborium::Value::Map(entries) = v else {
        panic!("not a map")
    };
    &mut entries
        .iter_mut()
        .find(|(k, _)| k.as_text() == Some(key))
        .unwrap()
        .1
}

#[test]
fn json_and_cbor_hold_the_same_model_bit_for_bit() {
    let m = model();
    let json = m.to_json().unwrap();
    let from_json = Model::from_json(&json).unwrap();
    assert_eq!(from_json.to_cbor().unwrap(), m.to_cbor().unwrap());
    let from_cbor = Model::from_cbor(&m.to_cbor().unwrap()).unwrap();
    assert_eq!(from_cbor.to_json().unwrap(), json);
    // By content: whitespace and a byte order mark before JSON are fine.
    let padded = format!("\u{feff} \n{json}\n");
    assert_eq!(
        Model::from_bytes(padded.as_bytes())
            .unwrap()
            .to_cbor()
            .unwrap(),
        m.to_cbor().unwrap()
    );
    assert_eq!(
        ModelFormat::sniff(&m.to_bytes(ModelFormat::Json).unwrap()),
        Some(ModelFormat::Json)
    );
    // Each reader refuses the other encoding, in words.
    let e = Model::from_cbor(json.as_bytes()).unwrap_err().to_string();
    assert!(e.contains("expected CBOR, found JSON"), "{e}");
}

#[test]
fn trailing_bytes_and_truncation_are_refused_in_both() {
    let m = model();
    let mut cbor = m.to_cbor().unwrap();
    let e = Model::from_bytes(&cbor[..cbor.len() / 2])
        .unwrap_err()
        .to_string();
    assert!(e.contains("the file ends early (truncated?)"), "{e}");
    assert!(!e.contains("Io(") && !e.contains("UnexpectedEof"), "{e}");
    cbor.push(0x00);
    let e = Model::from_bytes(&cbor).unwrap_err().to_string();
    assert!(e.contains("1 byte(s) after the end"), "{e}");
    let json = m.to_json().unwrap();
    let e = Model::from_bytes(&json.as_bytes()[..json.len() / 2])
        .unwrap_err()
        .to_string();
    assert!(e.contains("EOF"), "{e}");
    let e = Model::from_bytes(format!("{json} {{}}").as_bytes())
        .unwrap_err()
        .to_string();
    assert!(e.contains("trailing"), "{e}");
}

#[test]
fn every_field_is_validated_after_reading() {
    let m = model();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "zero quaternion",
            Box::new(|v| v["base"]["rotation"] = serde_json::json!([0.0, 0.0, 0.0, 0.0])),
            "not a unit quaternion",
        ),
        (
            "long quaternion",
            Box::new(|v| v["base"]["rotation"] = serde_json::json!([1.0, 0.0, 0.01, 0.0])),
            "not a unit quaternion",
        ),
        (
            "negative rest length",
            Box::new(|v| v["rest_length"] = serde_json::json!(-0.4)),
            "rest_length",
        ),
        (
            "zero scale",
            Box::new(|v| v["standardisation"]["scale"][3] = serde_json::json!(0.0)),
            "standardisation",
        ),
        (
            "grid size",
            Box::new(|v| {
                v["grid_t"].as_array_mut().unwrap().pop();
            }),
            "grid_t",
        ),
        (
            "uneven grid",
            Box::new(|v| v["grid_t"][3] = serde_json::json!(0.5)),
            "grid_t[3]",
        ),
        (
            "covariance not positive definite",
            Box::new(|v| {
                let c = &mut v["cov"]["values"][7];
                for k in [0, 5, 10, 15] {
                    c[k] = serde_json::json!(-1.0);
                }
            }),
            "cov at t index 1, s index 1 is not positive definite",
        ),
        (
            "covariance not symmetric",
            Box::new(|v| v["cov"]["values"][0][1] = serde_json::json!(0.25)),
            "not symmetric",
        ),
        (
            "gains values missing",
            Box::new(|v| {
                v["along_t"]["kp"]["values"].as_array_mut().unwrap().pop();
            }),
            "malformed contents",
        ),
        (
            "gain step",
            Box::new(|v| v["along_s"]["step"] = serde_json::json!(3.0)),
            "along_s step",
        ),
        (
            "links against settings",
            Box::new(|v| v["settings"]["links"] = serde_json::json!(7)),
            "links",
        ),
        (
            "marker fractions",
            Box::new(|v| {
                v["marker_fractions"].as_array_mut().unwrap().pop();
            }),
            "marker fractions",
        ),
        (
            "version",
            Box::new(|v| v["version"] = serde_json::json!(9)),
            "newer than this program reads",
        ),
        (
            "format",
            Box::new(|v| v["format"] = serde_json::json!("gmm")),
            "its format is 'gmm'",
        ),
        (
            "not a map",
            Box::new(|v| *v = serde_json::json!("model")),
            "expected a map of fields, found a text string (JSON)",
        ),
    ];
    let plain = json_value(m);
    assert!(read_json(&plain).is_ok());
    for (what, mutate, expected) in cases {
        let mut v = plain.clone();
        mutate(&mut v);
        let e = read_json(&v).expect_err(what);
        assert!(e.contains(expected), "{what}: {e}");
        for debug in ["Semantic(", "Io(", "Custom(", "Error {"] {
            assert!(!e.contains(debug), "{what}: {e}");
        }
    }
}

#[test]
fn non_finite_numbers_in_cbor_are_refused_by_field() {
    let m = model();
    let mut v = cbor_value(m);
    assert!(read_cbor(&v).is_ok());
    let values = cbor_field(cbor_field(&mut v, "mean"), "values");
    let ciborium::Value::Array(rows) = values else {
        panic!()
    };
    rows[8] = ciborium::Value::Array(vec![ciborium::Value::Float(f64::NAN); 4]);
    let e = read_cbor(&v).unwrap_err();
    assert!(
        e.contains("mean.values[8][0]: NaN where a finite number is needed"),
        "{e}"
    );
    let mut v = cbor_value(m);
    *cbor_field(&mut v, "duration_s") = ciborium::Value::Float(f64::INFINITY);
    let e = read_cbor(&v).unwrap_err();
    assert!(e.contains("duration_s"), "{e}");
    // Beyond the documented range of demonstration durations.
    let mut v = cbor_value(m);
    *cbor_field(&mut v, "duration_s") = ciborium::Value::Float(4.2e5);
    let e = read_cbor(&v).unwrap_err();
    assert!(
        e.contains("duration_s is 420000, out of range: must be 0.001 to 3600 seconds"),
        "{e}"
    );
    // A CBOR text string where the map should be.
    let e = read_cbor(&ciborium::Value::Text("model".into())).unwrap_err();
    assert!(
        e.contains("not a stiffness model file: expected a map of fields, found a text string"),
        "{e}"
    );
}

/// D K D^-1 by hand from the model's getters.
fn physical(m: &Model, k: &Matrix4<f64>) -> Matrix4<f64> {
    let sc = m.standardisation().scale();
    let d = Matrix4::from_diagonal(&nalgebra::Vector4::new(sc[2], sc[3], sc[4], sc[5]));
    let d_inv = Matrix4::from_diagonal(&nalgebra::Vector4::new(
        1.0 / sc[2],
        1.0 / sc[3],
        1.0 / sc[4],
        1.0 / sc[5],
    ));
    d * k * d_inv
}

fn close(a: &Matrix4<f64>, b: &Matrix4<f64>, rel: f64) -> bool {
    (a - b).amax() <= rel * a.amax().max(b.amax()).max(1e-300)
}

#[test]
fn physical_gains_are_d_k_d_inverse_of_the_standardised_ones() {
    let m = model();
    for (i, j) in [(0, 0), (12, 3), (29, 5)] {
        let g = m.gains_at_grid(i, j).unwrap();
        let q = m.gains_at(m.grid_t()[i], m.grid_s()[j]).unwrap();
        assert_eq!(g, q, "gains_at on a grid point is the grid value");
        let pairs = [
            (g.kp_t, m.along_t().kp().at(i, j)),
            (g.kv_t, m.along_t().kv().at(i, j)),
            (g.kp_s, m.along_s().kp().at(i, j)),
            (g.kv_s, m.along_s().kv().at(i, j)),
        ];
        for (phys, z) in pairs {
            assert!(close(&phys, &physical(m, z), 1e-14));
            // A diagonal similarity keeps the diagonal.
            for v in 0..4 {
                assert!((phys[(v, v)] - z[(v, v)]).abs() <= 1e-12 * z[(v, v)].abs().max(1.0));
            }
        }
    }
    // One entry by hand: Kp_t[theta_x][dl] = Kp_z[0][3] * scale_theta_x / scale_dl.
    let sc = m.standardisation().scale();
    let z = m.along_t().kp().at(20, 4);
    let g = m.gains_at_grid(20, 4).unwrap();
    let want = z[(0, 3)] * sc[2] / sc[5];
    assert!((g.kp_t[(0, 3)] - want).abs() <= 1e-14 * want.abs().max(1e-300));
    assert!(m.gains_at_grid(30, 0).is_none() && m.gains_at_grid(0, 6).is_none());
}

#[test]
fn infinite_horizon_stiffness_is_symmetric_in_standardised_units() {
    // Infinite horizon: Kp_z = sqrtm(Sigma^-1 / r) is symmetric (a finite
    // horizon's time-varying recursion gives nearly but not exactly
    // symmetric gains). The physical Kp = D Kp_z D^-1 is symmetric up to the
    // similarity: D^-1 Kp D is, and so is D^-2 Kp.
    let demos = synthetic::generate(&synthetic::SyntheticConfig {
        demos: 3,
        markers: 5,
        rate_hz: 20.0,
        ..Default::default()
    })
    .unwrap();
    let settings = LearnSettings {
        links: 5,
        grid: GridSettings {
            grid_t: 20,
            ..GridSettings::default()
        },
        gmm: GmmSettings {
            components: 4,
            ..GmmSettings::default()
        },
        lqr: LqrSettings {
            horizon: Horizon::Infinite,
            ..LqrSettings::default()
        },
        ..LearnSettings::default()
    }
    .check()
    .unwrap();
    let m = learn(&demos.recordings, &settings, &mut |_| {})
        .unwrap()
        .model()
        .clone();
    let sc = m.standardisation().scale();
    let d = Matrix4::from_diagonal(&nalgebra::Vector4::new(sc[2], sc[3], sc[4], sc[5]));
    let d_inv = d.try_inverse().unwrap();
    for i in 0..m.grid_t().len() {
        for j in 0..m.grid_s().len() {
            let g = m.gains_at_grid(i, j).unwrap();
            for k in [g.kp_t, g.kp_s] {
                let back = d_inv * k * d;
                assert!(close(&back, &back.transpose(), 1e-9), "({i}, {j}): {back}");
                let weighted = d_inv * d_inv * k;
                assert!(close(&weighted, &weighted.transpose(), 1e-9));
                assert!(back.cholesky().is_some(), "Kp_z positive definite");
            }
        }
    }
}

fn entries(g: &PhysicalGains) -> impl Iterator<Item = f64> + '_ {
    [g.kp_t, g.kv_t, g.kp_s, g.kv_s]
        .into_iter()
        .flat_map(|m| m.iter().copied().collect::<Vec<_>>())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn gains_at_grid_points_are_the_grid_values(i in 0usize..30, j in 0usize..6) {
        let m = model();
        let g = m.gains_at(m.grid_t()[i], m.grid_s()[j]).unwrap();
        prop_assert_eq!(g, m.gains_at_grid(i, j).unwrap());
    }

    #[test]
    fn gains_between_grid_points_lie_within_their_neighbours(t in 0.0f64..=1.0, s in 0.0f64..=1.0) {
        let m = model();
        let g = m.gains_at(t, s).unwrap();
        let (gt, gs) = (m.grid_t(), m.grid_s());
        let i = gt.partition_point(|&x| x <= t).saturating_sub(1).min(gt.len() - 2);
        let j = gs.partition_point(|&x| x <= s).saturating_sub(1).min(gs.len() - 2);
        let corners: Vec<Vec<f64>> = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)]
            .iter()
            .map(|&(a, b)| entries(&m.gains_at_grid(a, b).unwrap()).collect())
            .collect();
        for (k, v) in entries(&g).enumerate() {
            let lo = corners.iter().map(|c| c[k]).fold(f64::INFINITY, f64::min);
            let hi = corners.iter().map(|c| c[k]).fold(f64::NEG_INFINITY, f64::max);
            let slack = 1e-12 * lo.abs().max(hi.abs()).max(1e-300);
            prop_assert!(v >= lo - slack && v <= hi + slack, "entry {}: {} not in [{}, {}]", k, v, lo, hi);
        }
    }

    #[test]
    fn queries_outside_the_unit_square_are_errors(t in prop_oneof![-10.0f64..-1e-12, 1.0f64 + 1e-12..10.0], s in 0.0f64..=1.0) {
        let m = model();
        prop_assert!(m.gains_at(t, s).is_err());
        prop_assert!(m.gains_at(s, t).is_err());
    }
}

#[test]
fn non_finite_queries_are_errors() {
    let m = model();
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = m.gains_at(x, 0.5).unwrap_err().to_string();
        assert!(e.contains("must lie in [0, 1]"), "{e}");
        assert!(m.gains_at(0.5, x).is_err());
    }
}

/// The entry `i` of a CBOR array.
fn cbor_item(v: &mut ciborium::Value, i: usize) -> &mut ciborium::Value {
    let ciborium::Value::Array(items) = v else {
        panic!("not an array")
    };
    &mut items[i]
}

fn cbor_push(v: &mut ciborium::Value, item: ciborium::Value) {
    let ciborium::Value::Array(items) = v else {
        panic!("not an array")
    };
    items.push(item);
}

#[test]
fn infinite_grid_axes_are_refused_by_name() {
    let m = model();
    let last = m.grid_s().len() - 1;
    for (axis, i, x) in [
        ("grid_t", 1, f64::INFINITY),
        ("grid_t", 0, f64::NEG_INFINITY),
        ("grid_s", last, f64::INFINITY),
    ] {
        let mut v = cbor_value(m);
        *cbor_item(cbor_field(&mut v, axis), i) = ciborium::Value::Float(x);
        let e = read_cbor(&v).unwrap_err();
        assert!(e.contains(&format!("{axis}[{i}]")), "{axis}: {e}");
        assert!(e.contains("finite number"), "{axis}: {e}");
    }
    // An axis value a little off the exact i / (n - 1) is refused too.
    let mut v = json_value(m);
    let t1 = v["grid_t"][1].as_f64().unwrap();
    v["grid_t"][1] = serde_json::json!(t1 + 1e-12);
    let e = read_json(&v).unwrap_err();
    assert!(e.contains("grid_t[1] is"), "{e}");
}

#[test]
fn fixed_length_arrays_refuse_extra_elements_in_both_encodings() {
    let m = model();
    type Edit = fn(&mut ciborium::Value);
    let cases: [(&str, Edit, &str); 4] = [
        (
            "5-element rotation ending in NaN",
            |v| {
                cbor_push(
                    cbor_field(cbor_field(v, "base"), "rotation"),
                    ciborium::Value::Float(f64::NAN),
                )
            },
            "base.rotation",
        ),
        (
            "4-element translation",
            |v| {
                cbor_push(
                    cbor_field(cbor_field(v, "base"), "translation"),
                    ciborium::Value::Float(0.0),
                )
            },
            "base.translation",
        ),
        (
            "4 x 4 matrix with 17 entries",
            |v| {
                cbor_push(
                    cbor_item(cbor_field(cbor_field(v, "cov"), "values"), 0),
                    ciborium::Value::Float(0.0),
                )
            },
            "cov.values[0]",
        ),
        (
            "a 4-vector followed by a map",
            |v| {
                cbor_push(
                    cbor_item(cbor_field(cbor_field(v, "mean"), "values"), 0),
                    ciborium::Value::Map(vec![]),
                )
            },
            "mean.values[0]",
        ),
    ];
    for (what, edit, field) in cases {
        let mut v = cbor_value(m);
        edit(&mut v);
        let e = read_cbor(&v).expect_err(what);
        assert!(e.contains(field), "{what}: {e}");
        // The same content as JSON is refused at the same field (where JSON
        // can hold it: it has no NaN).
        if let Ok(json) = serde_json::to_value(&v) {
            let ej = read_json(&json).expect_err(what);
            assert!(ej.contains(field), "{what} (JSON): {ej}");
        }
    }
}

#[test]
fn integers_in_float_fields_read_the_same_in_both_encodings() {
    let m = model();
    let mut v = cbor_value(m);
    *cbor_field(&mut v, "rest_length") = ciborium::Value::Integer(2.into());
    let from_cbor = read_cbor(&v).unwrap();
    let mut j = json_value(m);
    j["rest_length"] = serde_json::json!(2);
    let from_json = read_json(&j).unwrap();
    assert_eq!(from_cbor.to_cbor().unwrap(), from_json.to_cbor().unwrap());
    let back: serde_json::Value = serde_json::from_str(&from_cbor.to_json().unwrap()).unwrap();
    assert_eq!(back["rest_length"].as_f64(), Some(2.0));
}

#[test]
fn duplicate_keys_are_refused_in_both_encodings() {
    let m = model();
    let json = m.to_json().unwrap();
    let dup = json.replacen('{', "{\"links\":6,", 1);
    let e = Model::from_bytes(dup.as_bytes()).unwrap_err().to_string();
    assert!(e.contains("links: the key appears twice"), "{e}");
    let mut v = cbor_value(m);
    let ciborium::Value::Map(entries) = &mut v else {
        panic!()
    };
    entries.push((
        ciborium::Value::Text("links".into()),
        ciborium::Value::Integer(6.into()),
    ));
    let e = read_cbor(&v).unwrap_err();
    assert!(e.contains("links: the key appears twice"), "{e}");
    // nested
    let mut j = json_value(m);
    let text = j.to_string();
    let nested = text.replacen("\"components\":", "\"components\":6,\"components\":", 1);
    let e = Model::from_bytes(nested.as_bytes())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("settings.gmm.components: the key appears twice"),
        "{e}"
    );
    j["links"] = serde_json::json!(6);
}

#[test]
fn stored_settings_are_held_to_the_option_ranges() {
    let m = model();
    for (path, value, field) in [
        (
            ("gmm", "components"),
            serde_json::json!(1001),
            "settings.gmm.components is 1001",
        ),
        (
            ("gmm", "tol"),
            serde_json::json!(1e11),
            "settings.gmm.tol is 1e11",
        ),
        (
            ("gmm", "reg"),
            serde_json::json!(1e-9),
            "settings.gmm.reg is 1e-9",
        ),
    ] {
        let mut j = json_value(m);
        j["settings"][path.0][path.1] = value;
        let e = read_json(&j).unwrap_err();
        assert!(e.contains(field) && e.contains("out of range"), "{e}");
        let cbor: ciborium::Value = ciborium::Value::serialized(&j).unwrap();
        let e = read_cbor(&cbor).unwrap_err();
        assert!(e.contains(field), "{e}");
    }
}
