//! `stiffness gmm fit --components auto[:MIN-MAX]`: the selection summary,
//! and bad ranges as one `error:` line, exit status 2, nothing written.

use std::path::{Path, PathBuf};
use std::process::Command;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/bic/blobs/data.csv")
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stiffness-gmm-auto-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temporary folder");
    d
}

fn fit(components: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_stiffness"))
        .args(["gmm", "fit", "--data"])
        .arg(data())
        .args(["--components", components, "--out"])
        .arg(out)
        .args(["--threads", "2", "--n-init", "2"])
        .args(extra)
        .output()
        .expect("the stiffness binary runs")
}

#[test]
fn auto_range_selects_by_bic() {
    let dir = out_dir("ok");
    let model = dir.join("m.json");
    let o = fit("auto:1-5", &model, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let sel = &s["selection"];
    assert_eq!(sel["criterion"], "bic");
    let scores = sel["scores"].as_object().unwrap();
    let mut keys: Vec<usize> = scores.keys().map(|k| k.parse().unwrap()).collect();
    keys.sort_unstable();
    assert_eq!(keys, vec![1, 2, 3, 4, 5]);
    let chosen = sel["chosen"].as_u64().unwrap();
    // The three blobs of the fixture.
    assert_eq!(chosen, 3);
    assert_eq!(s["components"].as_u64().unwrap(), chosen);
    let best = scores
        .iter()
        .min_by(|a, b| a.1.as_f64().unwrap().total_cmp(&b.1.as_f64().unwrap()))
        .unwrap();
    assert_eq!(best.0.parse::<u64>().unwrap(), chosen);
    let bic = s["bic"].as_f64().unwrap();
    let listed = scores[&chosen.to_string()].as_f64().unwrap();
    assert!(
        (bic - listed).abs() <= 1e-9 * bic.abs(),
        "{bic} vs {listed}"
    );
    assert!(model.exists());
    // The written model scores the same BIC through `gmm loglik`.
    let o = Command::new(env!("CARGO_BIN_EXE_stiffness"))
        .args(["gmm", "loglik", "--model"])
        .arg(&model)
        .arg("--data")
        .arg(data())
        .output()
        .unwrap();
    let l: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(l["avg_log_likelihood"], s["avg_log_likelihood"]);
    // A fixed K keeps today's summary (no selection key).
    let o = fit("3", &dir.join("k3.json"), &[]);
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(s.get("selection").is_none() && s["components"] == 3);
}

#[test]
fn bad_ranges_are_input_errors() {
    let dir = out_dir("bad");
    let init = dir.join("init.json");
    assert!(fit("2", &init, &[]).status.success());
    let init_arg = init.to_string_lossy().into_owned();
    let cases: [(&str, &[&str]); 7] = [
        ("auto:40-5", &[]),
        ("auto:0-3", &[]),
        ("auto:abc", &[]),
        ("auto:5", &[]),
        ("auto:400-500", &[]),
        ("autox", &[]),
        ("auto", &["--init", &init_arg]),
    ];
    for (i, (components, extra)) in cases.iter().enumerate() {
        let out = dir.join(format!("bad{i}.json"));
        let o = fit(components, &out, extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{components}: {err}");
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{components}: {err}");
        assert!(
            lines[0].starts_with("error:") && lines[0].contains("--"),
            "{err}"
        );
        assert!(o.stdout.is_empty(), "{components}");
        assert!(!out.exists(), "{components}: {} written", out.display());
    }
}

#[test]
fn max_above_the_rows_is_capped_with_a_warning() {
    let dir = out_dir("cap");
    let text = std::fs::read_to_string(data()).unwrap();
    let small = dir.join("small.csv");
    std::fs::write(
        &small,
        text.lines().take(31).collect::<Vec<_>>().join("\n") + "\n",
    )
    .unwrap();
    for components in ["auto", "auto:5-100"] {
        let out = dir.join("m.json");
        let o = Command::new(env!("CARGO_BIN_EXE_stiffness"))
            .args(["gmm", "fit", "--data"])
            .arg(&small)
            .args(["--components", components, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{components}: {err}");
        assert!(
            err.lines()
                .any(|l| l.starts_with("warning:") && l.contains("30 rows")),
            "{err}"
        );
        let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let scores = s["selection"]["scores"].as_object().unwrap();
        assert_eq!(scores.len(), 26, "K = 5..=30");
        assert!(scores.contains_key("30") && !scores.contains_key("31"));
    }
}
