//! One trial: chosen markers, a time per frame, positions in metres with gaps.

use crate::{ImportError, Units};

/// How to read trials. One settings struct for every format.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportSettings {
    /// The markers to keep, base to tip, by label (`--markers L1,L2,...`).
    /// `None`: every labelled point, in the file's order (with a warning
    /// that names the order used).
    pub markers: Option<Vec<String>>,
    /// The length unit of the values (`--units`). For C3D files `None`
    /// means the file's own `POINT:UNITS`; a given unit that differs from
    /// it wins, with a warning. For wide CSV `None` means metres.
    pub units: Option<Units>,
    /// The largest file accepted, in bytes (the caller's input-size limit).
    pub max_bytes: u64,
}

impl Default for ImportSettings {
    fn default() -> ImportSettings {
        ImportSettings {
            markers: None,
            units: None,
            max_bytes: 1 << 30,
        }
    }
}

impl ImportSettings {
    /// Refuses an empty, blank or repeated label in [`Self::markers`].
    pub fn check(&self) -> Result<(), ImportError> {
        if let Some(list) = &self.markers {
            if list.is_empty() {
                return Err(ImportError::Settings(
                    "--markers: the list is empty (give the labels base first, comma-separated)"
                        .into(),
                ));
            }
            for (i, label) in list.iter().enumerate() {
                if label.trim().is_empty() {
                    return Err(ImportError::Settings(format!(
                        "--markers: label {} is empty",
                        i + 1
                    )));
                }
                if list[..i].contains(label) {
                    return Err(ImportError::Settings(format!(
                        "--markers: '{label}' is listed twice"
                    )));
                }
            }
        }
        Ok(())
    }
}

/// A trial: `labels.len()` markers over `times.len()` frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// Where it came from (the path as given), for messages.
    pub source_name: String,
    /// The markers kept, in order (base first).
    pub labels: Vec<String>,
    /// The frame rate in Hz, where the file states one (C3D).
    pub frame_rate: Option<f64>,
    /// Seconds, one per frame, increasing.
    pub times: Vec<f64>,
    /// Positions in metres, frame-major: frame `f`, marker `m` at
    /// `points[f * labels.len() + m]`; `None` for a gap.
    pub points: Vec<Option<[f64; 3]>>,
}

impl Trial {
    /// Number of frames.
    pub fn n_frames(&self) -> usize {
        self.times.len()
    }

    /// Position of marker `marker` in frame `frame` (metres), `None` for a
    /// gap or an index out of range.
    pub fn point(&self, frame: usize, marker: usize) -> Option<[f64; 3]> {
        if marker >= self.labels.len() {
            return None;
        }
        self.points
            .get(frame * self.labels.len() + marker)
            .copied()
            .flatten()
    }

    /// Number of missing (marker, frame) values.
    pub fn n_gaps(&self) -> usize {
        self.points.iter().filter(|p| p.is_none()).count()
    }
}

/// A trial as read, before selection: every labelled column of the file.
pub(crate) struct RawTrial {
    pub labels: Vec<String>,
    pub frame_rate: Option<f64>,
    pub times: Vec<f64>,
    /// Frame-major over `labels`, in metres.
    pub points: Vec<Option<[f64; 3]>>,
}

/// Keeps the markers of `settings` in their order (or all, with a warning).
pub(crate) fn select(
    source_name: &str,
    raw: RawTrial,
    settings: &ImportSettings,
    warnings: &mut Vec<String>,
) -> Result<Trial, ImportError> {
    let columns: Vec<usize> = match &settings.markers {
        Some(list) => list
            .iter()
            .map(|label| {
                raw.labels.iter().position(|l| l == label).ok_or_else(|| {
                    ImportError::NoSuchMarker {
                        source_name: source_name.to_string(),
                        label: label.clone(),
                        available: raw.labels.join(", "),
                    }
                })
            })
            .collect::<Result<_, _>>()?,
        None => {
            warnings.push(format!(
                "{source_name}: no --markers given; using all {} labelled markers in the file's order, base first: {} (pass --markers to choose and order them)",
                raw.labels.len(),
                raw.labels.join(",")
            ));
            (0..raw.labels.len()).collect()
        }
    };
    let width = raw.labels.len();
    let mut points = Vec::with_capacity(raw.times.len() * columns.len());
    for frame in 0..raw.times.len() {
        for &c in &columns {
            points.push(raw.points[frame * width + c]);
        }
    }
    Ok(Trial {
        source_name: source_name.to_string(),
        labels: columns.iter().map(|&c| raw.labels[c].clone()).collect(),
        frame_rate: raw.frame_rate,
        times: raw.times,
        points,
    })
}
