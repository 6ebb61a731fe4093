//! Writing results: atomic file writes, CSV tables, and the JSON summary on
//! stdout, each with a final check that no NaN or infinity is written.

use std::fmt::Write as _;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::Error;
use crate::cleanup::{self, Kind};

/// Writes `bytes` to `path` atomically: first to a temporary file in the same
/// folder (`.NAME.PID.tmp`, removed on failure and on SIGINT/SIGTERM), then
/// renamed over `path`, so that no half-written file is ever left.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let tmp = temp_path(path);
    let mut reg = cleanup::lock();
    let token = reg.register(Kind::TempFile, &tmp);
    let result = (|| -> std::io::Result<()> {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    match result {
        Ok(()) => {
            reg.release(token);
            Ok(())
        }
        Err(e) => {
            reg.remove(token);
            Err(Error::other(format!(
                "cannot write {}: {e}",
                path.display()
            )))
        }
    }
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let tmp_name = format!(".{name}.{}.tmp", std::process::id());
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join(tmp_name),
        _ => PathBuf::from(tmp_name),
    }
}

/// Checks, before any work, that a single output file can be written where
/// `option` asks: its folder exists, and the path is not a folder. Bad usage
/// (exit status 2) otherwise.
pub fn check_out_file(option: &str, path: &Path) -> Result<(), Error> {
    if path.as_os_str().is_empty() {
        return Err(Error::input(format!("{option}: the path is empty")));
    }
    if path.is_dir() {
        return Err(Error::input(format!(
            "{option} {}: is a folder, not a file",
            path.display()
        )));
    }
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() && !p.is_dir() => Err(Error::input(format!(
            "{option} {}: the folder {} does not exist",
            path.display(),
            p.display()
        ))),
        _ => Ok(()),
    }
}

/// Formats a CSV table (header, then rows of numbers in the shortest form that
/// reads back to the same `f64`). A NaN or infinity is never written: it is an
/// internal error naming `place` (the file), the row and the column.
pub fn format_csv<'a, I>(place: &str, header: &[String], rows: I) -> Result<String, Error>
where
    I: IntoIterator<Item = &'a [f64]>,
{
    let mut out = String::with_capacity(1024);
    out.push_str(&header.join(","));
    out.push('\n');
    for (i, row) in rows.into_iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            if !v.is_finite() {
                let column = header
                    .get(j)
                    .map_or_else(|| format!("#{}", j + 1), Clone::clone);
                return Err(Error::other(format!(
                    "internal error: {place}: data row {}, column '{column}' would be {v}; \
                     nothing was written",
                    i + 1
                )));
            }
            if j > 0 {
                out.push(',');
            }
            let _ = write!(out, "{v}");
        }
        out.push('\n');
    }
    Ok(out)
}

/// Writes a CSV table atomically (see [`format_csv`], [`write_atomic`]).
pub fn write_csv<'a, I>(path: &Path, header: &[String], rows: I) -> Result<(), Error>
where
    I: IntoIterator<Item = &'a [f64]>,
{
    let text = format_csv(&path.display().to_string(), header, rows)?;
    write_atomic(path, text.as_bytes())
}

/// Checks that a JSON value holds no `null` and no non-finite number (JSON
/// has no NaN: serialisers write one as `null`). The error is internal and
/// names `place` and the field path, e.g. `summary: field "a"[2]`.
pub fn check_json_finite(place: &str, value: &Value) -> Result<(), Error> {
    fn walk(v: &Value, path: &mut String) -> Option<String> {
        match v {
            Value::Null => Some(path.clone()),
            Value::Number(n) if n.as_f64().is_some_and(|x| !x.is_finite()) => Some(path.clone()),
            Value::Array(a) => a.iter().enumerate().find_map(|(i, x)| {
                let len = path.len();
                let _ = write!(path, "[{i}]");
                let found = walk(x, path);
                path.truncate(len);
                found
            }),
            Value::Object(o) => o.iter().find_map(|(k, x)| {
                let len = path.len();
                let _ = write!(path, "{}\"{k}\"", if len == 0 { "" } else { "." });
                let found = walk(x, path);
                path.truncate(len);
                found
            }),
            _ => None,
        }
    }
    let mut path = String::new();
    match walk(value, &mut path) {
        None => Ok(()),
        Some(at) => Err(Error::other(format!(
            "internal error: {place}: {} is not a finite number (NaN or infinity); \
             nothing was written",
            if at.is_empty() {
                "the value".to_string()
            } else {
                format!("field {at}")
            }
        ))),
    }
}

/// Prints the command's summary: exactly one JSON object on standard output,
/// after checking that it holds only finite numbers.
pub fn print_summary(summary: &Value) -> Result<(), Error> {
    check_json_finite("summary", summary)?;
    let text = serde_json::to_string(summary)
        .map_err(|e| Error::other(format!("cannot format the summary: {e}")))?;
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "{text}").map_err(|e| Error::other(format!("cannot write to stdout: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_numbers_round_trip() {
        let header = vec!["a".to_string(), "b".to_string()];
        let rows: Vec<Vec<f64>> = vec![vec![0.1, 1.0 / 3.0], vec![-2.5e-300, 1e300]];
        let text = format_csv("x.csv", &header, rows.iter().map(|r| r.as_slice())).unwrap();
        let back: Vec<f64> = text
            .lines()
            .skip(1)
            .flat_map(|l| {
                l.split(',')
                    .map(|x| x.parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .collect();
        assert_eq!(back, vec![0.1, 1.0 / 3.0, -2.5e-300, 1e300]);
        assert!(text.starts_with("a,b\n"));
    }

    #[test]
    fn atomic_write_leaves_no_temp_file() {
        let dir = std::env::temp_dir().join(format!("stiffness-out-test-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("x.csv");
        write_atomic(&p, b"hello").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"hello");
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn atomic_write_to_missing_folder_is_an_error() {
        let p = Path::new("/nonexistent-folder-for-stiffness/x.csv");
        assert!(matches!(write_atomic(p, b"x"), Err(Error::Other(_))));
    }

    #[test]
    fn non_finite_numbers_are_never_formatted() {
        let header = vec!["a".to_string(), "b".to_string()];
        let rows: Vec<Vec<f64>> = vec![vec![0.0, 1.0], vec![2.0, f64::NAN]];
        let e = format_csv("V.csv", &header, rows.iter().map(|r| r.as_slice())).unwrap_err();
        let m = e.to_string();
        assert!(matches!(e, Error::Other(_)));
        assert!(
            m.contains("V.csv") && m.contains("row 2") && m.contains("'b'"),
            "{m}"
        );
        let rows: Vec<Vec<f64>> = vec![vec![f64::NEG_INFINITY, 1.0]];
        assert!(format_csv("V.csv", &header, rows.iter().map(|r| r.as_slice())).is_err());
    }

    #[test]
    fn json_nulls_and_non_finite_numbers_are_named() {
        let ok = serde_json::json!({"a": 1.5, "b": [1, 2, {"c": true, "d": "x"}]});
        assert!(check_json_finite("summary", &ok).is_ok());
        let bad = serde_json::json!({"a": 1.5, "b": [1, 2, {"c": f64::NAN}]});
        let m = check_json_finite("summary", &bad).unwrap_err().to_string();
        assert!(m.contains(r#"field "b"[2]."c""#), "{m}");
        assert!(print_summary(&serde_json::json!({"x": f64::INFINITY})).is_err());
    }

    #[test]
    fn output_file_checks_name_the_option() {
        let dir = std::env::temp_dir();
        let m = check_out_file("--out", &dir).unwrap_err().to_string();
        assert!(m.starts_with("--out") && m.contains("folder"), "{m}");
        let m = check_out_file("--out", Path::new("/nonexistent-stiffness-dir/x.csv"))
            .unwrap_err()
            .to_string();
        assert!(m.contains("does not exist"), "{m}");
        assert!(check_out_file("--out", &dir.join("fresh.csv")).is_ok());
        assert!(check_out_file("--out", Path::new("relative.csv")).is_ok());
    }
}
