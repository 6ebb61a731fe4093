//! `stiffness compare RUN_A RUN_B --out DIR` on small models learned from the
//! planar fixture: a run against itself differs nowhere; `--align`, `--components`
//! and `--links` differences show in summary.json and the page (different
//! link counts are resampled onto the denser grid); bad input is one
//! `error:` line naming the file, exit 2, nothing written; every key of
//! summary.json is documented.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use serde_json::Value;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_stiffness")
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stiffness-compare-{name}-{}", std::process::id()));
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

fn ok(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON summary")
}

/// The one `error:` line of a failed run with exit status 2.
fn refused(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(out.stdout.is_empty());
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: "), "{err}");
    err
}

/// Small runs learned once: `a` (--align none), `landmarks`, `k4`
/// (--components 4), `links7` (--links 7), all on 24 grid times.
fn runs() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = scratch("runs");
        let demos = root().join("fixtures/arm/planar/DEMOS.csv");
        let demos = demos.to_str().unwrap();
        for (name, extra) in [
            (
                "a",
                ["--align", "none", "--components", "6", "--links", "5"],
            ),
            (
                "landmarks",
                ["--align", "landmarks", "--components", "6", "--links", "5"],
            ),
            (
                "k4",
                ["--align", "none", "--components", "4", "--links", "5"],
            ),
            (
                "links7",
                ["--align", "none", "--components", "6", "--links", "7"],
            ),
        ] {
            let mut args = vec![
                "learn",
                "--demos",
                demos,
                "--out",
                name,
                "--grid-t",
                "24",
                "--no-report",
                "--quiet",
            ];
            args.extend(extra);
            ok(&run(&args, &dir));
        }
        dir
    })
}

fn compare(a: &str, b: &str, out: &Path) -> Value {
    let (a, b) = (runs().join(a), runs().join(b));
    let summary = ok(&run(
        &[
            "compare",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        runs(),
    ));
    let on_disk: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(on_disk, summary, "summary.json is what was printed");
    let html = std::fs::read_to_string(out.join("compare.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && !html.contains("NaN"));
    // Nothing loaded from the network (the SVG namespace is a name, not a load).
    let bare = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    assert!(!bare.contains("<script") && !bare.contains("http://") && !bare.contains("https://"));
    for name in [
        "kp_t_norm_difference",
        "kp_s_norm_difference",
        "proximal_distal",
        "joint_stiffness",
    ] {
        let svg = std::fs::read_to_string(out.join(format!("figures/{name}.svg"))).unwrap();
        assert!(svg.contains("<svg") && !svg.contains("NaN"), "{name}");
        assert!(
            html.contains(&format!("id=\"{name}\"")),
            "{name} on the page"
        );
    }
    summary
}

#[test]
fn a_run_against_itself_differs_nowhere() {
    let out = scratch("self").join("cmp");
    let s = compare("a", "a", &out);
    for map in ["kp_t_norm", "kp_s_norm"] {
        assert_eq!(s[map]["max_abs_difference"], 0.0, "{map}");
        assert_eq!(s[map]["mean_abs_difference"], 0.0, "{map}");
        assert_eq!(s[map]["mean_a"], s[map]["mean_b"]);
    }
    assert_eq!(s["summary_differs"], serde_json::json!([]));
    assert_eq!(s["settings_differ"], serde_json::json!({}));
    assert_eq!(s["grid"]["resampled"], serde_json::json!([]));
    assert_eq!(
        (s["grid"]["nt"].as_u64(), s["grid"]["ns"].as_u64()),
        (Some(24), Some(5))
    );
    let numeric = s["summary"].as_object().unwrap();
    assert!(numeric.len() > 20, "{numeric:?}");
    assert!(numeric.values().all(|v| v["difference"] == 0.0));
    assert!(numeric.contains_key("fit_rmse") && numeric.contains_key("kp_t_contrast_distal"));
    let w = s["warnings"].as_array().unwrap();
    assert!(
        w.iter()
            .any(|w| w.as_str().unwrap().contains("same folder")),
        "{w:?}"
    );
    let html = std::fs::read_to_string(out.join("compare.html")).unwrap();
    assert!(
        html.contains("0 settings and 0 summary values differ"),
        "the page says so"
    );
    assert!(!html.contains("class=\"differs\""));
}

#[test]
fn alignment_and_components_show_as_differences() {
    let s = compare("a", "landmarks", &scratch("align").join("cmp"));
    let settings = s["settings_differ"].as_object().unwrap();
    assert_eq!(
        settings["align.method"],
        serde_json::json!({"a": "none", "b": "landmarks"}),
        "{settings:?}"
    );
    assert_eq!(
        settings.len(),
        1,
        "only the alignment differs: {settings:?}"
    );
    assert!(s["kp_t_norm"]["max_abs_difference"].as_f64().unwrap() > 0.0);
    let differs: Vec<&str> = s["summary_differs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(differs.contains(&"kp_t_contrast_distal"), "{differs:?}");
    assert!(
        !differs.iter().any(|k| k.ends_with("_seconds")),
        "timings are not differences"
    );
    let d = &s["summary"]["fit_rmse"];
    let (a, b) = (d["a"].as_f64().unwrap(), d["b"].as_f64().unwrap());
    assert_eq!(d["difference"].as_f64().unwrap(), b - a);

    let out = scratch("k").join("cmp");
    let s = compare("a", "k4", &out);
    assert_eq!(s["summary"]["components"]["difference"], -2.0);
    assert!(
        s["settings_differ"]["gmm.components"].is_object(),
        "{}",
        s["settings_differ"]
    );
    let html = std::fs::read_to_string(out.join("compare.html")).unwrap();
    assert!(html.contains("<tr class=\"differs\"><td>components</td><td>6</td><td>4</td>"));
}

#[test]
fn different_link_counts_are_resampled_onto_the_denser_grid() {
    let s = compare("a", "links7", &scratch("links").join("cmp"));
    assert_eq!(s["grid"]["ns"], 7);
    assert_eq!(s["grid"]["nt"], 24);
    assert_eq!(s["grid"]["s_from"], "b");
    assert_eq!(s["grid"]["t_from"], "both");
    assert_eq!(s["grid"]["resampled"], serde_json::json!(["a"]));
    let w = s["warnings"].as_array().unwrap();
    assert!(
        w.iter()
            .any(|w| w.as_str().unwrap().contains("resampled bilinearly")),
        "{w:?}"
    );
    assert!(s["kp_t_norm"]["max_abs_difference"].as_f64().unwrap() > 0.0);
    // The other way round: run B is resampled.
    let s = compare("links7", "a", &scratch("links-back").join("cmp"));
    assert_eq!(s["grid"]["resampled"], serde_json::json!(["b"]));
}

#[test]
fn bad_runs_are_one_error_line_and_nothing_is_written() {
    let dir = scratch("bad");
    let a = runs().join("a");
    let copy = |name: &str| {
        let to = dir.join(name);
        std::fs::create_dir_all(&to).unwrap();
        for f in ["summary.json", "model.cbor", "stiffness.csv"] {
            std::fs::copy(a.join(f), to.join(f)).unwrap();
        }
        to
    };
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    let damaged_model = copy("damaged_model");
    let bytes = std::fs::read(damaged_model.join("model.cbor")).unwrap();
    std::fs::write(damaged_model.join("model.cbor"), &bytes[..bytes.len() / 2]).unwrap();
    let bad_json = copy("bad_json");
    std::fs::write(bad_json.join("summary.json"), "{\"demos\": ").unwrap();
    let no_csv = copy("no_csv");
    std::fs::remove_file(no_csv.join("stiffness.csv")).unwrap();
    let edited_csv = copy("edited_csv");
    let text = std::fs::read_to_string(edited_csv.join("stiffness.csv")).unwrap();
    std::fs::write(edited_csv.join("stiffness.csv"), text.replacen(',', ";", 1)).unwrap();
    let a = a.to_str().unwrap().to_string();
    for (b, needle) in [
        ("missing", "missing: no such folder"),
        ("empty", "no summary.json: not a learn output folder"),
        ("damaged_model", "damaged_model/model.cbor"),
        ("bad_json", "bad_json/summary.json: not valid JSON"),
        ("no_csv", "no stiffness.csv"),
        (
            "edited_csv",
            "edited_csv/stiffness.csv: does not match the folder's manifest",
        ),
    ] {
        let err = refused(&run(&["compare", &a, b, "--out", "cmp"], &dir));
        assert!(err.contains(needle), "{b}: {err}");
        assert!(!dir.join("cmp").exists(), "{b}: nothing written");
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
            .collect();
        assert!(leftovers.is_empty(), "{b}: no temporary folder left");
    }
    // The output folder may not be one of the runs (or any learn folder).
    let err = refused(&run(&["compare", &a, &a, "--out", &a], &dir));
    assert!(err.contains("--out") && err.contains("run folder"), "{err}");
    let other = copy("other");
    let err = refused(&run(
        &["compare", &a, &a, "--out", other.to_str().unwrap()],
        &dir,
    ));
    assert!(err.contains("holds a learn run"), "{err}");
    let err = refused(&run(&["compare", &a], &dir));
    assert!(err.contains("RUN_B"), "{err}");
}

/// Every object key in `v`, at any depth, except under the maps whose keys
/// are the runs' own (`summary`, `settings_differ`).
fn keys(v: &Value, out: &mut Vec<String>) {
    if let Value::Object(map) = v {
        for (k, x) in map {
            out.push(k.clone());
            if k != "summary" && k != "settings_differ" {
                keys(x, out);
            }
        }
    } else if let Value::Array(items) = v {
        items.iter().for_each(|x| keys(x, out));
    }
}

#[test]
fn every_summary_key_is_documented() {
    let doc = std::fs::read_to_string(root().join("docs/outputs.md")).unwrap();
    let section = doc
        .split("## `compare")
        .nth(1)
        .expect("docs/outputs.md has a compare section");
    let s = compare("a", "links7", &scratch("doc").join("cmp"));
    let mut all = Vec::new();
    keys(&s, &mut all);
    let missing: Vec<&String> = all
        .iter()
        .filter(|k| !section.contains(&format!("`{k}`")))
        .collect();
    assert!(
        missing.is_empty(),
        "not in docs/outputs.md's compare section: {missing:?}"
    );
    for entry in s["manifest"].as_array().unwrap() {
        let file = entry["file"].as_str().unwrap();
        let shown = file
            .strip_prefix("figures/")
            .map_or(file.to_string(), |f| f.trim_end_matches(".svg").to_string());
        assert!(
            section.contains(&format!("`{shown}`")),
            "{file} not documented"
        );
    }
}

/// Run A with one value of `kp_t_norm` in stiffness.csv raised by `bump`, at
/// grid point (`i`, `j`) (rows are t-major); the manifest entry of the edited
/// file is dropped (an unlisted file is read unchecked). Returns that
/// point's (t, s) and the number of grid points.
fn bumped_copy(to: &Path, (i, j): (usize, usize), bump: f64) -> ((f64, f64), usize) {
    let a = runs().join("a");
    std::fs::create_dir_all(to).unwrap();
    std::fs::copy(a.join("model.cbor"), to.join("model.cbor")).unwrap();
    let mut summary: Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("summary.json")).unwrap()).unwrap();
    summary["manifest"]
        .as_array_mut()
        .unwrap()
        .retain(|e| e["file"] != "stiffness.csv");
    std::fs::write(to.join("summary.json"), summary.to_string()).unwrap();
    let text = std::fs::read_to_string(a.join("stiffness.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (ct, cs, ck) = (col("t"), col("s"), col("kp_t_norm"));
    let first_t = lines[1].split(',').nth(ct).unwrap().to_string();
    let ns = lines[1..]
        .iter()
        .filter(|l| l.split(',').nth(ct) == Some(first_t.as_str()))
        .count();
    let points = lines.len() - 1;
    let row = 1 + i * ns + j;
    let mut cells: Vec<String> = lines[row].split(',').map(str::to_string).collect();
    let at = (cells[ct].parse().unwrap(), cells[cs].parse().unwrap());
    let v: f64 = cells[ck].parse().unwrap();
    cells[ck] = format!("{}", v + bump);
    lines[row] = cells.join(",");
    std::fs::write(to.join("stiffness.csv"), lines.join("\n") + "\n").unwrap();
    (at, points)
}

#[test]
fn one_changed_value_is_found_where_it_was_changed() {
    let dir = scratch("bump");
    let bump = 37.5;
    let ((t, s), points) = bumped_copy(&dir.join("b"), (17, 3), bump);
    let n = points as f64;
    let a = runs().join("a");
    let out = dir.join("cmp");
    let summary = ok(&run(
        &[
            "compare",
            a.to_str().unwrap(),
            "b",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        &dir,
    ));
    let d = &summary["kp_t_norm"];
    let max = d["max_abs_difference"].as_f64().unwrap();
    assert!((max - bump).abs() < 1e-9 * bump, "{d}");
    let mean = d["mean_abs_difference"].as_f64().unwrap();
    assert!((mean - bump / n).abs() < 1e-9 * bump, "{d}");
    assert_eq!(d["max_at"]["t"].as_f64().unwrap(), t);
    assert_eq!(d["max_at"]["s"].as_f64().unwrap(), s);
    let (ma, mb) = (d["mean_a"].as_f64().unwrap(), d["mean_b"].as_f64().unwrap());
    assert!((mb - ma - bump / n).abs() < 1e-9 * bump, "{d}");
    // Only that map changed; the summaries and settings are the same.
    assert_eq!(summary["kp_s_norm"]["max_abs_difference"], 0.0);
    assert_eq!(summary["summary_differs"], serde_json::json!([]));
    assert_eq!(summary["settings_differ"], serde_json::json!({}));
}
