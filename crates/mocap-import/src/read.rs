//! Reading trials from files or bytes, one or several at a time.

use std::io::Read;
use std::path::Path;

use crate::trial::select;
use crate::{Format, ImportError, ImportSettings, Trial};

/// Reads one trial from a file (C3D or wide CSV, told apart by content).
/// Returns the trial and its warnings (without a `warning:` prefix).
pub fn read_trial(
    path: &Path,
    settings: &ImportSettings,
) -> Result<(Trial, Vec<String>), ImportError> {
    let name = path.display().to_string();
    let io = |error| ImportError::Io {
        source_name: name.clone(),
        error,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(settings.max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > settings.max_bytes {
        let size = std::fs::metadata(path)
            .map(|m| m.len())
            .unwrap_or(bytes.len() as u64);
        return Err(ImportError::TooLarge {
            source_name: name,
            bytes: size,
            limit: settings.max_bytes,
        });
    }
    read_trial_bytes(&name, &bytes, settings)
}

/// Reads one trial from bytes; `source_name` names it in messages.
pub fn read_trial_bytes(
    source_name: &str,
    bytes: &[u8],
    settings: &ImportSettings,
) -> Result<(Trial, Vec<String>), ImportError> {
    settings.check()?;
    if bytes.len() as u64 > settings.max_bytes {
        return Err(ImportError::TooLarge {
            source_name: source_name.to_string(),
            bytes: bytes.len() as u64,
            limit: settings.max_bytes,
        });
    }
    let mut warnings = Vec::new();
    let raw = match Format::sniff(bytes) {
        Some(Format::C3d) => crate::c3d::read(source_name, bytes, settings, &mut warnings)?,
        Some(Format::WideCsv) => crate::wide::read(source_name, bytes, settings)?,
        Some(Format::DemosCsv) | None => {
            return Err(ImportError::UnknownFormat {
                source_name: source_name.to_string(),
            });
        }
    };
    let trial = select(source_name, raw, settings, &mut warnings)?;
    Ok((trial, warnings))
}

/// Reads the trials of one task, one per file in the order given. They must
/// hold the same markers (the same labels, in the order kept); frame rates
/// that differ by more than 1 % are accepted with a warning. The
/// "marker order used" warning is given once, for the first file.
pub fn read_trials(
    paths: &[&Path],
    settings: &ImportSettings,
) -> Result<(Vec<Trial>, Vec<String>), ImportError> {
    let mut trials: Vec<Trial> = Vec::with_capacity(paths.len());
    let mut warnings = Vec::new();
    for path in paths {
        let (trial, mut w) = read_trial(path, settings)?;
        if let Some(first) = trials.first() {
            if trial.labels != first.labels {
                return Err(ImportError::DifferentMarkers {
                    source_name: trial.source_name,
                    these: trial.labels.join(","),
                    first_name: first.source_name.clone(),
                    first: first.labels.join(","),
                });
            }
            if settings.markers.is_none() {
                w.retain(|m| !m.contains("no --markers given"));
            }
            if let (Some(a), Some(b)) = (first.frame_rate, trial.frame_rate)
                && (a - b).abs() > 0.01 * a
            {
                w.push(format!(
                    "{}: frame rate {b} Hz differs from {a} Hz of {} by more than 1 % (each trial keeps its own clock)",
                    trial.source_name, first.source_name
                ));
            }
        }
        warnings.append(&mut w);
        trials.push(trial);
    }
    Ok((trials, warnings))
}
