//! C3D trials, read by `c3dio` behind a check of every header field that
//! sizes an allocation.
//!
//! The header (first 512 bytes) gives the parameter section's block
//! (byte 0), the C3D key 0x50 (byte 1), the number of points (word 2), the
//! analog samples per frame (word 3), the first and last frame (words 4, 5)
//! and the data section's block (word 9); the processor type, which fixes
//! the byte order, is byte 3 of the parameter section (84 Intel, 85 DEC,
//! 86 SGI/MIPS). `c3dio` sizes its point grid from these words, so a corrupt
//! header could ask for gigabytes from a small file: [`check_header`]
//! refuses a header whose frames and points do not fit in the bytes after
//! the data block (each stored value takes at least 2 bytes). The parse
//! itself runs under `catch_unwind`: a reader failure on crafted input is an
//! [`ImportError`], never a panic in the caller.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;

use c3dio::C3d;

use crate::trial::RawTrial;
use crate::{ImportError, ImportSettings, Units};

/// The header fields that size the reader's allocations.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    /// Points per frame (header word 2).
    pub points: usize,
    /// Analog samples per frame (header word 3).
    pub analog_per_frame: usize,
    /// First frame, from 1 (word 4).
    pub first_frame: usize,
    /// Last frame (word 5).
    pub last_frame: usize,
    /// 1-based block of the data section (word 9).
    pub data_block: usize,
}

/// Checks the header of `bytes` against the file's length; see the module
/// documentation.
pub fn check_header(source_name: &str, bytes: &[u8]) -> Result<Header, ImportError> {
    let bad = |m: String| ImportError::malformed(source_name, m);
    if bytes.len() < 512 {
        return Err(bad(format!(
            "a C3D file is at least 512 bytes (its header); this one has {} (truncated?)",
            bytes.len()
        )));
    }
    if bytes[1] != 0x50 {
        return Err(bad(
            "not a C3D file (byte 2 of the header is not 0x50)".into()
        ));
    }
    let param_block = usize::from(bytes[0]);
    if param_block < 2 {
        return Err(bad(format!(
            "header: the parameter section starts at block {param_block} (it must be 2 or later)"
        )));
    }
    let param_start = 512 * (param_block - 1);
    let Some(processor) = bytes.get(param_start + 3).copied() else {
        return Err(bad(format!(
            "truncated: the parameter section starts at byte {param_start}, beyond the end of the file ({} bytes)",
            bytes.len()
        )));
    };
    let big_endian = match processor {
        84 | 85 => false,
        86 => true,
        other => {
            return Err(bad(format!(
                "parameter section: unknown processor type {other} (expected 84 Intel, 85 DEC or 86 SGI/MIPS)"
            )));
        }
    };
    let word = |i: usize| {
        let b = [bytes[2 * i], bytes[2 * i + 1]];
        usize::from(if big_endian {
            u16::from_be_bytes(b)
        } else {
            u16::from_le_bytes(b)
        })
    };
    let h = Header {
        points: word(1),
        analog_per_frame: word(2),
        first_frame: word(3),
        last_frame: word(4),
        data_block: word(8),
    };
    if h.last_frame < h.first_frame {
        return Err(bad(format!(
            "header: the last frame ({}) comes before the first ({})",
            h.last_frame, h.first_frame
        )));
    }
    if h.data_block <= param_block {
        return Err(bad(format!(
            "header: the data section (block {}) does not come after the parameter section (block {param_block})",
            h.data_block
        )));
    }
    let frames = h.last_frame - h.first_frame + 1;
    let data_start = 512 * (h.data_block - 1);
    let available = bytes.len().saturating_sub(data_start);
    // 4 values per point (x, y, z, residual/cameras), 2 bytes at least each.
    let needed = frames * (4 * h.points + h.analog_per_frame) * 2;
    if needed > available {
        return Err(bad(format!(
            "truncated or corrupt: the header announces {frames} frames of {} points and {} analog samples, at least {needed} bytes of data, but {available} bytes follow the data section's start",
            h.points, h.analog_per_frame
        )));
    }
    Ok(h)
}

/// Serialises the silenced-panic window (the panic hook is process-wide).
static QUIET: Mutex<()> = Mutex::new(());

/// Runs `f` with panics caught and their default message suppressed.
fn quietly<T>(f: impl FnOnce() -> T) -> Option<T> {
    let _guard = QUIET.lock().unwrap_or_else(|e| e.into_inner());
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let result = catch_unwind(AssertUnwindSafe(f));
    std::panic::set_hook(previous);
    result.ok()
}

/// Reads a C3D file's points (every labelled point; selection is the
/// caller's) in metres.
pub(crate) fn read(
    source_name: &str,
    bytes: &[u8],
    settings: &ImportSettings,
    warnings: &mut Vec<String>,
) -> Result<RawTrial, ImportError> {
    check_header(source_name, bytes)?;
    // The reader's error is large; keep only its words.
    let parsed =
        quietly(|| C3d::from_bytes(bytes).map_err(|e| format!("{e:?}"))).ok_or_else(|| {
            ImportError::malformed(
                source_name,
                "corrupt C3D file (the reader could not make sense of it)",
            )
        })?;
    let c3d = parsed
        .map_err(|e| ImportError::malformed(source_name, format!("corrupt C3D file: {e}")))?;
    let points = &c3d.points;
    let (frames, columns) = points.size();
    if columns == 0 || frames == 0 {
        return Err(ImportError::malformed(
            source_name,
            format!("the file holds no 3-D points ({frames} frames of {columns} points)"),
        ));
    }
    let rate = f64::from(points.frame_rate);
    if !(rate.is_finite() && rate > 0.0) {
        return Err(ImportError::malformed(
            source_name,
            format!("the point frame rate is {rate} Hz (it must be a positive number)"),
        ));
    }
    let file_units: String = points.units.iter().collect();
    let units = match (Units::from_c3d(&file_units), settings.units) {
        (Some(file), Some(given)) if file != given => {
            warnings.push(format!(
                "{source_name}: POINT:UNITS says '{file}', --units {given} is used instead"
            ));
            given
        }
        (_, Some(given)) => given,
        (Some(file), None) => file,
        (None, None) => {
            return Err(ImportError::malformed(
                source_name,
                format!(
                    "POINT:UNITS is '{}', not mm, cm or m (pass --units to say what it is)",
                    file_units.trim_matches(|c: char| c.is_whitespace() || c == '\0')
                ),
            ));
        }
    };
    // Labelled points only: a label left blank, or Vicon's "*12" for an
    // unlabelled trajectory, is not a marker of the arm.
    let labelled: Vec<(usize, String)> = (0..columns)
        .filter_map(|c| {
            let label = points.labels.get(c)?.trim().to_string();
            (!label.is_empty() && !label.starts_with('*')).then_some((c, label))
        })
        .collect();
    if labelled.is_empty() {
        return Err(ImportError::malformed(
            source_name,
            "none of the file's points has a label",
        ));
    }
    let first = f64::from(points.first_frame.max(1)) - 1.0;
    let times = (0..frames).map(|i| (first + i as f64) / rate).collect();
    let mut out = Vec::with_capacity(frames * labelled.len());
    for f in 0..frames {
        for (c, label) in &labelled {
            let p = &points[(f, *c)];
            let gap = p.residual < 0.0
                || p.point == [0.0, 0.0, 0.0]
                || p.point.iter().any(|v| v.is_nan());
            if gap {
                out.push(None);
                continue;
            }
            let xyz = p.point.map(|v| units.convert(f64::from(v)));
            if xyz.iter().any(|v| !v.is_finite()) {
                return Err(ImportError::malformed(
                    source_name,
                    format!(
                        "frame {}, marker '{label}': a coordinate is not a finite number",
                        f + 1
                    ),
                ));
            }
            out.push(Some(xyz));
        }
    }
    Ok(RawTrial {
        labels: labelled.into_iter().map(|(_, l)| l).collect(),
        frame_rate: Some(rate),
        times,
        points: out,
    })
}
