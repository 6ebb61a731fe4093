//! The in-process targets: the parsers of the command line called on mutated
//! bytes, each call under `catch_unwind`. A call fails when it panics, or
//! when it accepts an input that breaks what acceptance promises (a table
//! with a non-finite number, a model that does not survive a write and a
//! read), or when its error message is not in words (a serde `Debug` dump).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::Mutex;

use super::mutate::Kind;

/// An in-process target.
#[derive(Debug, Clone, Copy)]
pub struct Target {
    /// Name for `--target`.
    pub name: &'static str,
    /// Kind of its inputs (for the mutations).
    pub kind: Kind,
    /// File extension of its inputs (for saved reproducers).
    pub ext: &'static str,
    /// The call: `Ok(())` for a run that passed (an input error is a pass),
    /// `Err(why)` for a broken promise.
    pub run: fn(&[u8]) -> Result<(), String>,
}

/// Every in-process target.
pub const TARGETS: &[Target] = &[
    Target {
        name: "demos-csv",
        kind: Kind::Csv,
        ext: "csv",
        run: demos_csv,
    },
    Target {
        name: "table",
        kind: Kind::Csv,
        ext: "csv",
        run: table,
    },
    Target {
        name: "gmm-json",
        kind: Kind::Json,
        ext: "json",
        run: gmm_json,
    },
    Target {
        name: "gmm-cbor",
        kind: Kind::Binary,
        ext: "cbor",
        run: gmm_cbor,
    },
    Target {
        name: "riccati-problem",
        kind: Kind::Json,
        ext: "json",
        run: riccati_problem,
    },
    Target {
        name: "stiffness-model",
        kind: Kind::Binary,
        ext: "cbor",
        run: stiffness_model,
    },
    Target {
        name: "c3d",
        kind: Kind::Binary,
        ext: "c3d",
        run: c3d,
    },
    Target {
        name: "wide-csv",
        kind: Kind::Csv,
        ext: "csv",
        run: wide_csv,
    },
];

/// The target named `name`.
pub fn find(name: &str) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.name == name)
}

/// Text that betrays a `Debug` dump instead of a message in words.
const NOT_WORDS: [&str; 4] = ["Io(Error", "kind: ", "Error {", "Some("];

fn words(msg: &str) -> Result<(), String> {
    if msg.trim().is_empty() {
        return Err("empty error message".into());
    }
    match NOT_WORDS.iter().find(|p| msg.contains(*p)) {
        Some(p) => Err(format!("error message not in words ({p:?}): {msg}")),
        None => Ok(()),
    }
}

fn demos_csv(bytes: &[u8]) -> Result<(), String> {
    let table = match stiffness_io::table::parse_table(bytes, "DEMOS.csv") {
        Ok(t) => t,
        Err(e) => return words(&e.to_string()),
    };
    match stiffness_io::demos::from_table(&table) {
        Ok(stiffness_io::demos::DemosFile {
            recordings: rec, ..
        }) => {
            if rec.n_markers < 3 {
                return Err(format!("accepted {} markers", rec.n_markers));
            }
            for d in &rec.demos {
                if d.times.len() < 2 || d.times.len() != d.markers.len() {
                    return Err(format!(
                        "demo {} accepted with {} samples",
                        d.id,
                        d.times.len()
                    ));
                }
                if d.times
                    .windows(2)
                    .any(|w| w[0].partial_cmp(&w[1]) != Some(std::cmp::Ordering::Less))
                {
                    return Err(format!("demo {}: times not increasing", d.id));
                }
                let finite = d
                    .markers
                    .iter()
                    .flatten()
                    .all(|p| p.coords.iter().all(|v| v.is_finite()));
                if !finite {
                    return Err(format!("demo {}: a non-finite marker accepted", d.id));
                }
            }
            Ok(())
        }
        Err(e) => words(&e.to_string()),
    }
}

/// A motion-capture trial read from bytes (C3D or wide CSV, told apart by
/// content as `learn --demos` does): either a clean error, or a trial whose
/// shape is consistent and whose every point is finite metres.
fn mocap_trial(bytes: &[u8], name: &str) -> Result<(), String> {
    let settings = mocap_import::ImportSettings::default();
    match mocap_import::read_trial_bytes(name, bytes, &settings) {
        Ok((trial, _warnings)) => {
            let (frames, markers) = (trial.n_frames(), trial.labels.len());
            if frames == 0 || markers == 0 {
                return Err(format!("accepted {frames} frames of {markers} markers"));
            }
            if trial.points.len() != frames * markers || trial.times.len() != frames {
                return Err(format!(
                    "inconsistent trial: {} points, {} times for {frames} x {markers}",
                    trial.points.len(),
                    trial.times.len()
                ));
            }
            if !trial.times.iter().all(|t| t.is_finite()) {
                return Err("a non-finite time accepted".into());
            }
            match trial
                .points
                .iter()
                .flatten()
                .flatten()
                .find(|v| !v.is_finite())
            {
                Some(v) => Err(format!("a non-finite coordinate {v} accepted")),
                None => Ok(()),
            }
        }
        Err(e) => words(&e.to_string()),
    }
}

fn c3d(bytes: &[u8]) -> Result<(), String> {
    mocap_trial(bytes, "trial.c3d")
}

fn wide_csv(bytes: &[u8]) -> Result<(), String> {
    mocap_trial(bytes, "trial.csv")
}

fn table(bytes: &[u8]) -> Result<(), String> {
    match stiffness_io::table::parse_table(bytes, "X.csv") {
        Ok(t) => {
            if t.data.len() != t.rows * t.cols || t.lines.len() != t.rows {
                return Err(format!("inconsistent table {} x {}", t.rows, t.cols));
            }
            match t.data.iter().position(|v| !v.is_finite()) {
                Some(i) => Err(format!("non-finite value accepted at index {i}")),
                None => Ok(()),
            }
        }
        Err(e) => words(&e.to_string()),
    }
}

fn gmm_model(bytes: &[u8], name: &str) -> Result<(), String> {
    let path = Path::new(name);
    match stiffness_io::gmm::read_bytes(bytes, path) {
        Ok(stiffness_io::gmm::GmmFile { model, columns, .. }) => {
            // A model that was accepted writes and reads back identically.
            let again = if name.ends_with(".json") {
                gmm_em::to_json(&model, columns.as_deref())
                    .map_err(|e| e.to_string())
                    .and_then(|t| gmm_em::from_json(&t).map_err(|e| e.to_string()))
            } else {
                gmm_em::to_cbor(&model, columns.as_deref())
                    .map_err(|e| e.to_string())
                    .and_then(|b| gmm_em::from_cbor(&b).map_err(|e| e.to_string()))
            }
            .map_err(|e| format!("accepted model does not round-trip: {e}"))?;
            if again.model.means() != model.means() || again.model.weights() != model.weights() {
                return Err("accepted model changes in a round trip".into());
            }
            Ok(())
        }
        Err(e) => words(&e.to_string()),
    }
}

fn gmm_json(bytes: &[u8]) -> Result<(), String> {
    gmm_model(bytes, "model.json")
}

fn gmm_cbor(bytes: &[u8]) -> Result<(), String> {
    gmm_model(bytes, "model.cbor")
}

fn riccati_problem(bytes: &[u8]) -> Result<(), String> {
    let text = String::from_utf8_lossy(bytes);
    match serde_json::from_str::<serde_json::Value>(&text) {
        Ok(v) => match stiffness_cli::cmd::riccati::validate_problem(&v) {
            Ok(()) => Ok(()),
            Err(m) => words(&m),
        },
        Err(e) => words(&e.to_string()),
    }
}

/// The learned model's reader (`Model::from_bytes`, CBOR or JSON by
/// content): its errors must be words, and an accepted model must write and
/// read back identically in both encodings and answer `gains_at`.
fn stiffness_model(bytes: &[u8]) -> Result<(), String> {
    use stiffness_learn::{Model, ModelFormat};
    match Model::from_bytes(bytes) {
        Ok(model) => {
            for format in ModelFormat::ALL {
                let again = model
                    .to_bytes(format)
                    .and_then(|b| Model::from_bytes(&b))
                    .map_err(|e| format!("accepted model does not round-trip as {format}: {e}"))?;
                if again.to_cbor().ok() != model.to_cbor().ok() {
                    return Err(format!("accepted model changes in a {format} round trip"));
                }
            }
            for (t, s) in [(0.0, 0.0), (0.37, 0.61), (1.0, 1.0)] {
                let g = model
                    .gains_at(t, s)
                    .map_err(|e| format!("accepted model has no gains at ({t}, {s}): {e}"))?;
                let finite = [g.kp_t, g.kv_t, g.kp_s, g.kv_s]
                    .iter()
                    .all(|m| m.iter().all(|v| v.is_finite()));
                if !finite {
                    return Err(format!(
                        "accepted model gives non-finite gains at ({t}, {s})"
                    ));
                }
            }
            Ok(())
        }
        Err(e) => words(&e.to_string()),
    }
}

/// The message of the last panic on this process's threads (set by the
/// silent hook installed while fuzzing).
static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);

/// Runs `f` under a silent panic hook; a panic becomes `Err("panic: ...")`.
pub fn call(target: &Target, input: &[u8]) -> Result<(), String> {
    match catch_unwind(AssertUnwindSafe(|| (target.run)(input))) {
        Ok(r) => r,
        Err(_) => {
            let msg = LAST_PANIC
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .take()
                .unwrap_or_else(|| "unknown".into());
            Err(format!("panic: {msg}"))
        }
    }
}

/// Installs the silent panic hook that records the message (for [`call`]).
pub fn silence_panics() {
    std::panic::set_hook(Box::new(|info| {
        let payload = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| (*s).to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        *LAST_PANIC.lock().unwrap_or_else(|p| p.into_inner()) = Some(format!("{payload}{at}"));
    }));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panicking_target_is_reported_with_its_message() {
        fn boom(_: &[u8]) -> Result<(), String> {
            panic!("boom {}", 42)
        }
        let t = Target {
            name: "boom",
            kind: Kind::Binary,
            ext: "bin",
            run: boom,
        };
        silence_panics();
        let r = call(&t, b"");
        let _ = std::panic::take_hook();
        let m = r.unwrap_err();
        assert!(m.starts_with("panic: boom 42"), "{m}");
    }

    #[test]
    fn targets_pass_good_input_and_flag_debug_text() {
        assert!(call(find("table").unwrap(), b"a,b\n1,2\n").is_ok());
        assert!(
            call(find("table").unwrap(), b"a,b\n1,nan\n").is_ok(),
            "an input error is a pass"
        );
        assert!(words("Io(Error { kind: UnexpectedEof })").is_err());
        assert!(words("CBOR: the data ends early").is_ok());
        let json =
            br#"{"format":"gmm","version":1,"weights":[1],"means":[[0]],"covariances":[[[1]]]}"#;
        assert!(call(find("gmm-json").unwrap(), json).is_ok());
        assert!(call(find("gmm-cbor").unwrap(), b"\xa1").is_ok());
    }
}
