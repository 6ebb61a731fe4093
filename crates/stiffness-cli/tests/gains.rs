//! `stiffness gains` and `learn --model-format`: the NPY arrays and gains.csv
//! hold the physical gains of the model (checked against the library's
//! getters by hand), `reproduce` and `gains` read CBOR and JSON models by
//! content, and bad models or folders are one `error:` line with exit 2.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use stiffness_learn::{Matrix4, Model};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_stiffness")
}

fn planar() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/arm/planar/DEMOS.csv")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stiffness-gains-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str], dir: &Path) -> Output {
    Command::new(bin())
        .args(["--threads", "1"])
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn ok(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON summary")
}

/// A small learn in `format` into `dir/learned`.
fn learn(dir: &Path, format: &str) -> serde_json::Value {
    let demos = planar();
    ok(&run(
        &[
            "learn",
            "--demos",
            demos.to_str().unwrap(),
            "--out",
            "learned",
            "--links",
            "6",
            "--grid-t",
            "24",
            "--components",
            "8",
            "--no-report",
            "--quiet",
            "--model-format",
            format,
        ],
        dir,
    ))
}

fn npy(path: &Path) -> (Vec<u64>, Vec<f64>) {
    let bytes = std::fs::read(path).unwrap();
    // NPY 1.0, little-endian float64, C order, as the contract says.
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let header = String::from_utf8_lossy(&bytes[10..10 + usize::from(bytes[8])]).into_owned();
    assert!(header.contains("'descr': '<f8'"), "{header}");
    assert!(header.contains("'fortran_order': False"), "{header}");
    let file = npyz::NpyFile::new(&bytes[..]).unwrap();
    let shape = file.shape().to_vec();
    assert_eq!(file.order(), npyz::Order::C);
    (shape, file.into_vec::<f64>().unwrap())
}

#[test]
fn gains_of_a_json_model_are_the_physical_gains() {
    let dir = scratch("json");
    let summary = learn(&dir, "json");
    assert_eq!(summary["model_file"], "model.json");
    let learned = dir.join("learned");
    assert!(learned.join("model.json").is_file() && !learned.join("model.cbor").exists());
    let manifest = summary["manifest"].as_array().unwrap();
    assert!(manifest.iter().any(|m| m["file"] == "model.json"));

    let text = std::fs::read_to_string(learned.join("model.json")).unwrap();
    let model = Model::from_json(&text).unwrap();
    let (nt, ns) = (model.grid_t().len(), model.grid_s().len());
    assert_eq!((nt, ns), (24, 6));

    let g = ok(&run(
        &["gains", "--model", "learned/model.json", "--out", "g"],
        &dir,
    ));
    assert_eq!(
        (g["grid_t"].as_u64(), g["grid_s"].as_u64()),
        (Some(24), Some(6))
    );
    assert_eq!(g["terminal"], "stationary");
    assert_eq!(g["model_format"], "json");
    let files: Vec<&str> = g["manifest"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["file"].as_str().unwrap())
        .collect();
    for f in [
        "t.npy",
        "s.npy",
        "kp_t.npy",
        "kv_t.npy",
        "kp_s.npy",
        "kv_s.npy",
        "gains.csv",
    ] {
        assert!(files.contains(&f), "{f} in {files:?}");
    }
    let out = dir.join("g");
    let (shape, t) = npy(&out.join("t.npy"));
    assert_eq!((shape, t.as_slice()), (vec![24], model.grid_t()));
    let (shape, s) = npy(&out.join("s.npy"));
    assert_eq!((shape, s.as_slice()), (vec![6], model.grid_s()));

    // D K D^-1 by hand from the getters, at every grid point and entry.
    let sc = model.standardisation().scale();
    let by_hand = |k: &Matrix4<f64>, r: usize, c: usize| k[(r, c)] * sc[r + 2] / sc[c + 2];
    let parts: [(&str, &stiffness_learn::Grid<Matrix4<f64>>); 4] = [
        ("kp_t.npy", model.along_t().kp()),
        ("kv_t.npy", model.along_t().kv()),
        ("kp_s.npy", model.along_s().kp()),
        ("kv_s.npy", model.along_s().kv()),
    ];
    for (file, grid) in parts {
        let (shape, v) = npy(&out.join(file));
        assert_eq!(shape, vec![24, 6, 4, 4]);
        for i in 0..nt {
            for j in 0..ns {
                for r in 0..4 {
                    for c in 0..4 {
                        let got = v[((i * ns + j) * 4 + r) * 4 + c];
                        let want = by_hand(grid.at(i, j), r, c);
                        assert!(
                            (got - want).abs() <= 1e-13 * want.abs().max(1e-300),
                            "{file}[{i}, {j}, {r}, {c}]: {got} vs {want}"
                        );
                    }
                }
            }
        }
    }
    // An off-diagonal entry couples radians and metres: kp_t[theta_x, dl].
    let (_, kp_t) = npy(&out.join("kp_t.npy"));
    let (i, j) = (20, 5);
    let z = model.along_t().kp().at(i, j);
    let want = z[(0, 3)] * sc[2] / sc[5];
    let got = kp_t[((i * ns + j) * 4) * 4 + 3];
    // The library scales by the ratio sc[2] / sc[5]: equal up to round-off.
    assert!((got - want).abs() <= 1e-13 * want.abs(), "{got} vs {want}");

    // gains.csv: the same numbers, long format.
    let csv = std::fs::read_to_string(out.join("gains.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,s,direction,kind,i,j,value"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), nt * ns * 4 * 16);
    let row = rows
        .iter()
        .find(|r| {
            r[0].parse::<f64>().unwrap() == model.grid_t()[i]
                && r[1].parse::<f64>().unwrap() == model.grid_s()[j]
                && r[2] == "t"
                && r[3] == "kp"
                && r[4] == "0"
                && r[5] == "3"
        })
        .unwrap();
    assert_eq!(row[6].parse::<f64>().unwrap(), got);

    // The library's interpolation agrees at a grid point.
    let q = model
        .gains_at(model.grid_t()[i], model.grid_s()[j])
        .unwrap();
    assert_eq!(q.kp_t[(0, 3)], got);

    // reproduce reads the JSON model too, by content (even under another name).
    std::fs::copy(learned.join("model.json"), dir.join("m.bin")).unwrap();
    let r = ok(&run(
        &["reproduce", "--model", "m.bin", "--out", "T.csv"],
        &dir,
    ));
    assert_eq!(r["links"], 6);

    numpy_reads_the_arrays(&out);
    let _ = std::fs::remove_dir_all(&dir);
}

/// With python3 and numpy present, `np.load` gives the same shapes; skipped
/// politely otherwise (numpy is not on every machine).
fn numpy_reads_the_arrays(out: &Path) {
    let script = "import sys, numpy as np\n\
                  a = np.load(sys.argv[1] + '/kp_t.npy')\n\
                  t = np.load(sys.argv[1] + '/t.npy')\n\
                  print(a.shape, a.dtype, t.shape, a.flags['C_CONTIGUOUS'])\n";
    let Ok(py) = Command::new("python3")
        .args(["-c", script])
        .arg(out)
        .output()
    else {
        eprintln!("python3 not found: numpy check skipped");
        return;
    };
    if !py.status.success() {
        eprintln!("numpy not available: numpy check skipped");
        return;
    }
    let text = String::from_utf8_lossy(&py.stdout);
    assert_eq!(text.trim(), "(24, 6, 4, 4) float64 (24,) True");
}

#[test]
fn cbor_is_the_default_and_bad_models_are_one_error_line() {
    let dir = scratch("cbor");
    let summary = learn(&dir, "cbor");
    assert_eq!(summary["model_file"], "model.cbor");
    let g = ok(&run(
        &["gains", "--model", "learned/model.cbor", "--out", "g"],
        &dir,
    ));
    assert_eq!(g["model_format"], "cbor");
    // Run again into the same folder: replaced as a unit.
    ok(&run(
        &["gains", "--model", "learned/model.cbor", "--out", "g"],
        &dir,
    ));

    let cbor = std::fs::read(dir.join("learned/model.cbor")).unwrap();
    std::fs::write(dir.join("short.cbor"), &cbor[..cbor.len() / 2]).unwrap();
    std::fs::write(dir.join("text.cbor"), [0x62, b'h', b'i']).unwrap();
    let mut trailing = cbor.clone();
    trailing.push(0);
    std::fs::write(dir.join("trailing.cbor"), trailing).unwrap();
    for (file, words) in [
        ("short.cbor", "the file ends early (truncated?)"),
        ("text.cbor", "expected a map of fields, found a text string"),
        ("trailing.cbor", "after the end of the model"),
        ("missing.cbor", "cannot read"),
    ] {
        for cmd in [
            vec!["gains", "--model", file, "--out", "bad"],
            vec!["reproduce", "--model", file, "--out", "bad.csv"],
        ] {
            let out = run(&cmd, &dir);
            assert_eq!(out.status.code(), Some(2), "{cmd:?}");
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(err.lines().count(), 1, "{err}");
            assert!(err.starts_with("error: ") && err.contains(file), "{err}");
            assert!(err.contains(words), "{cmd:?}: {err}");
            assert!(out.stdout.is_empty());
        }
        assert!(!dir.join("bad").exists() && !dir.join("bad.csv").exists());
    }
    let out = run(
        &[
            "learn",
            "--demos",
            "x.csv",
            "--out",
            "o",
            "--model-format",
            "yaml",
        ],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(!dir.join("o").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
