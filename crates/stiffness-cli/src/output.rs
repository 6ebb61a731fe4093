//! Writing results: atomic file writes, CSV tables, and the JSON summary on stdout.

use std::fmt::Write as _;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::CliError;

/// Writes `bytes` to `path` atomically: first to a temporary file in the same
/// folder, then renamed over `path`, so that no half-written file is ever left.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    let tmp = temp_path(path);
    let result = (|| -> std::io::Result<()> {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(CliError::other(format!(
            "cannot write {}: {e}",
            path.display()
        )));
    }
    Ok(())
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

/// Formats a CSV table (header, then rows of numbers in the shortest form that
/// reads back to the same `f64`).
pub fn format_csv<'a, I>(header: &[String], rows: I) -> String
where
    I: IntoIterator<Item = &'a [f64]>,
{
    let mut out = String::with_capacity(1024);
    out.push_str(&header.join(","));
    out.push('\n');
    for row in rows {
        for (j, v) in row.iter().enumerate() {
            if j > 0 {
                out.push(',');
            }
            let _ = write!(out, "{v}");
        }
        out.push('\n');
    }
    out
}

/// Writes a CSV table atomically (see [`format_csv`], [`write_atomic`]).
pub fn write_csv<'a, I>(path: &Path, header: &[String], rows: I) -> Result<(), CliError>
where
    I: IntoIterator<Item = &'a [f64]>,
{
    write_atomic(path, format_csv(header, rows).as_bytes())
}

/// Prints the command's summary: exactly one JSON object on standard output.
pub fn print_summary(summary: &serde_json::Value) -> Result<(), CliError> {
    let text = serde_json::to_string(summary)
        .map_err(|e| CliError::other(format!("cannot format the summary: {e}")))?;
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "{text}").map_err(|e| CliError::other(format!("cannot write to stdout: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_numbers_round_trip() {
        let header = vec!["a".to_string(), "b".to_string()];
        let rows: Vec<Vec<f64>> = vec![vec![0.1, 1.0 / 3.0], vec![-2.5e-300, 1e300]];
        let text = format_csv(&header, rows.iter().map(|r| r.as_slice()));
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
        assert!(matches!(write_atomic(p, b"x"), Err(CliError::Other(_))));
    }
}
