//! docs/outputs.md names every key of a real `learn` summary.json (nested
//! keys included) and every column of its stiffness.csv.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

/// Every object key in `v`, at any depth (inside lists too).
fn keys(v: &Value, out: &mut Vec<String>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                out.push(k.clone());
                keys(x, out);
            }
        }
        Value::Array(items) => items.iter().for_each(|x| keys(x, out)),
        _ => {}
    }
}

/// Whether the page names `key` as code (`key`) or as a JSON key ("key").
fn named(doc: &str, key: &str) -> bool {
    doc.contains(&format!("`{key}`")) || doc.contains(&format!("\"{key}\""))
}

#[test]
fn every_summary_key_and_csv_column_is_documented() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc = std::fs::read_to_string(root.join("docs/outputs.md")).expect("docs/outputs.md");
    let out = std::env::temp_dir().join(format!("stiffness-outputs-doc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = Command::new(env!("CARGO_BIN_EXE_stiffness"))
        .args(["--threads", "1", "learn", "--demos"])
        .arg(root.join("fixtures/arm/planar/DEMOS.csv"))
        .arg("--out")
        .arg(&out)
        .args(["--links", "6", "--grid-t", "30", "--quiet"])
        .output()
        .expect("runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json");
    let summary: Value = serde_json::from_str(&text).expect("JSON");
    let mut all = Vec::new();
    keys(&summary, &mut all);
    assert!(all.len() > 30, "a real summary: {all:?}");
    let missing: Vec<&String> = all.iter().filter(|k| !named(&doc, k)).collect();
    assert!(
        missing.is_empty(),
        "summary keys not in docs/outputs.md: {missing:?}"
    );

    let csv = std::fs::read_to_string(out.join("stiffness.csv")).expect("stiffness.csv");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    assert_eq!(header.len(), 23);
    let missing: Vec<&&str> = header.iter().filter(|c| !named(&doc, c)).collect();
    assert!(
        missing.is_empty(),
        "stiffness.csv columns not in docs/outputs.md: {missing:?}"
    );

    // and every file the folder holds
    for entry in summary["manifest"].as_array().expect("manifest") {
        let file = entry["file"].as_str().expect("name");
        let shown = file
            .strip_prefix("figures/")
            .map_or(file.to_string(), |_| "figures/NAME.svg".into());
        assert!(named(&doc, &shown), "file {file} not in docs/outputs.md");
    }
    let _ = std::fs::remove_dir_all(&out);
}
