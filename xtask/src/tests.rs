//! The runner on tiny fake cases whose "binary" is `/bin/sh -c SCRIPT`:
//! it must pass a right answer and catch each kind of wrong one.

use std::path::{Path, PathBuf};
use std::time::Duration;

use serde_json::{Value, json};

use crate::cases::{Options, run_all, run_all_with};

struct Cases(PathBuf);

impl Cases {
    fn new(tag: &str) -> Self {
        let p = std::env::temp_dir().join(format!("xtask-test-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }

    fn add(&self, name: &str, script: &str, expect: Value, files: &[(&str, &str)]) {
        let d = self.0.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(
            d.join("cmd.json"),
            json!({"args": ["-c", script]}).to_string(),
        )
        .unwrap();
        std::fs::write(d.join("expect.json"), expect.to_string()).unwrap();
        for (f, text) in files {
            std::fs::write(d.join(f), text).unwrap();
        }
    }

    fn run(&self) -> Vec<(String, Option<String>)> {
        run_all(Path::new("/bin/sh"), &self.0, "")
            .into_iter()
            .map(|r| (r.name, r.failure))
            .collect()
    }
}

impl Drop for Cases {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn summary_expect(n: i64) -> Value {
    json!({"exit": 0, "summary": {"n": {"eq": n}, "x": {"close": 1.0, "rtol": 1e-6}}})
}

#[test]
fn passes_a_right_answer_and_catches_a_wrong_value() {
    let c = Cases::new("values");
    c.add(
        "a-right",
        r#"echo '{"n": 3, "x": 1.0000001}'"#,
        summary_expect(3),
        &[],
    );
    c.add(
        "b-wrong-eq",
        r#"echo '{"n": 4, "x": 1.0}'"#,
        summary_expect(3),
        &[],
    );
    c.add(
        "c-wrong-close",
        r#"echo '{"n": 3, "x": 1.01}'"#,
        summary_expect(3),
        &[],
    );
    c.add("d-missing", r#"echo '{"x": 1.0}'"#, summary_expect(3), &[]);
    c.add(
        "e-two-objects",
        r#"echo '{"n": 3, "x": 1.0}{}'"#,
        summary_expect(3),
        &[],
    );
    let r = c.run();
    assert_eq!(r[0], ("a-right".into(), None));
    let reason = |i: usize| r[i].1.clone().unwrap_or_default();
    assert!(
        reason(1).contains("summary.n: expected 3, got 4"),
        "{}",
        reason(1)
    );
    assert!(
        reason(2).contains("summary.x") && reason(2).contains("1 of 1"),
        "{}",
        reason(2)
    );
    assert!(reason(3).contains("missing field 'n'"), "{}", reason(3));
    assert!(
        reason(4).contains("not exactly one JSON object"),
        "{}",
        reason(4)
    );
}

#[test]
fn catches_wrong_exit_code_stderr_and_leftover_file() {
    let c = Cases::new("errors");
    let exp = json!({"exit": 2, "stderr_prefix": "error:", "absent": ["P.csv"]});
    c.add(
        "a-right",
        "echo 'error: bad input' >&2; exit 2",
        exp.clone(),
        &[],
    );
    c.add(
        "b-exit-1",
        "echo 'error: bad input' >&2; exit 1",
        exp.clone(),
        &[],
    );
    c.add("c-exit-0", "echo '{}'", exp.clone(), &[]);
    c.add("d-no-prefix", "echo 'oops' >&2; exit 2", exp.clone(), &[]);
    c.add(
        "e-leftover",
        "echo half > P.csv; echo 'error: x' >&2; exit 2",
        exp.clone(),
        &[],
    );
    c.add(
        "f-panic",
        "echo \"thread 'main' panicked at src/x.rs\" >&2; exit 2",
        exp,
        &[],
    );
    let r = c.run();
    assert_eq!(r[0].1, None);
    let reason = |i: usize| r[i].1.clone().unwrap_or_default();
    assert!(
        reason(1).starts_with("exit status 1, expected 2"),
        "{}",
        reason(1)
    );
    assert!(
        reason(2).starts_with("exit status 0, expected 2"),
        "{}",
        reason(2)
    );
    assert!(
        reason(3).contains("does not start with 'error:'"),
        "{}",
        reason(3)
    );
    assert!(
        reason(4).contains("P.csv exists after a failed run"),
        "{}",
        reason(4)
    );
    assert!(reason(5).contains("panic text"), "{}", reason(5));
}

#[test]
fn checks_csv_outputs_and_sees_the_case_inputs() {
    let c = Cases::new("csv");
    let exp = json!({"exit": 0, "outputs": [{"file": "P.csv", "format": "csv",
        "header": ["a", "b"], "values": [[1.0, 2.0], [3.0, 4.0]], "rtol": 1e-9, "atol": 1e-12}]});
    // The case's own input file is copied into the work folder; cmd.json and expect.json are not.
    let copy = "test -f in.csv && test ! -f expect.json && echo '{}' && cp in.csv P.csv";
    c.add(
        "a-right",
        copy,
        exp.clone(),
        &[("in.csv", "a,b\n1,2\n\n3,4\n")],
    );
    c.add(
        "b-value",
        copy,
        exp.clone(),
        &[("in.csv", "a,b\n1,2\n3,4.001\n")],
    );
    c.add(
        "c-header",
        copy,
        exp.clone(),
        &[("in.csv", "a,c\n1,2\n3,4\n")],
    );
    c.add("d-rows", copy, exp.clone(), &[("in.csv", "a,b\n1,2\n")]);
    c.add(
        "e-nan",
        copy,
        exp.clone(),
        &[("in.csv", "a,b\n1,2\n3,NaN\n")],
    );
    c.add("f-not-written", "echo '{}'", exp, &[]);
    let r = c.run();
    assert_eq!(r[0].1, None);
    let reason = |i: usize| r[i].1.clone().unwrap_or_default();
    assert!(
        reason(1).contains("row 3 (query 1) column b"),
        "{}",
        reason(1)
    );
    assert!(reason(2).contains("header a,c"), "{}", reason(2));
    assert!(reason(3).contains("1 rows, expected 2"), "{}", reason(3));
    assert!(reason(4).contains("non-finite"), "{}", reason(4));
    assert!(reason(5).contains("was not written"), "{}", reason(5));
}

#[test]
fn model_output_loglik_is_recomputed() {
    let c = Cases::new("model");
    let model = json!({"format": "gmm", "version": 1, "weights": [1.0], "means": [[0.0]],
                       "covariances": [[[1.0]]]})
    .to_string();
    let ll = -0.5 * (2.0 * std::f64::consts::PI).ln() - 0.25; // rows 0 and 1
    let exp = json!({"exit": 0, "outputs": [{"file": "m.json", "format": "model",
        "components": 1, "dim": 1, "fields": {"weights": {"close": [1.0], "rtol": 0}},
        "loglik": {"data": "X.csv", "summary_field": "ll", "rtol": 1e-12, "atol": 0.0}}]});
    let files = [("X.csv", "x\n0\n1\n"), ("m.json", model.as_str())];
    c.add(
        "a-right",
        &format!("echo '{{\"ll\": {ll}}}'"),
        exp.clone(),
        &files,
    );
    c.add(
        "b-wrong-ll",
        &format!("echo '{{\"ll\": {}}}'", ll + 1e-6),
        exp.clone(),
        &files,
    );
    let two = json!({"format": "gmm", "version": 1, "weights": [0.5, 0.5], "means": [[0.0], [1.0]],
                     "covariances": [[[1.0]], [[1.0]]]})
    .to_string();
    c.add(
        "c-wrong-k",
        &format!("echo '{{\"ll\": {ll}}}'"),
        exp,
        &[("X.csv", "x\n0\n1\n"), ("m.json", two.as_str())],
    );
    let r = c.run();
    assert_eq!(r[0].1, None);
    let reason = |i: usize| r[i].1.clone().unwrap_or_default();
    assert!(reason(1).contains("summary.ll"), "{}", reason(1));
    assert!(
        reason(2).contains("2 components, expected 1"),
        "{}",
        reason(2)
    );
}

#[test]
fn timeout_filter_and_missing_folder() {
    let c = Cases::new("timeout");
    c.add("slow", "sleep 5", json!({"exit": 0}), &[]);
    c.add("other", "echo '{}'", json!({"exit": 0}), &[]);
    let opts = Options {
        timeout: Duration::from_millis(200),
        keep: false,
    };
    let r = run_all_with(Path::new("/bin/sh"), &c.0, "slow", &opts, |_| {});
    assert_eq!(r.len(), 1);
    assert!(
        r[0].failure
            .as_deref()
            .unwrap_or_default()
            .starts_with("timed out")
    );
    let r = run_all(
        Path::new("/bin/sh"),
        Path::new("/nonexistent/xtask-cases"),
        "",
    );
    assert_eq!(r.len(), 1);
    assert!(!r[0].passed());
}
