//! Wide CSV exports: one row per frame, a time column, three columns per
//! marker (`<marker>_x, <marker>_y, <marker>_z` or `<marker>:X, ...`).

use crate::trial::RawTrial;
use crate::{ImportError, ImportSettings, Units};

/// Names a time column may have (compared in lower case, trimmed).
pub const TIME_COLUMNS: [&str; 4] = ["time", "time_s", "time (s)", "t"];

/// The marker label and axis (0, 1, 2) of a column name such as `tip_x`,
/// `tip_X`, `tip:X` or `tip.x`, or `None`.
pub fn axis_of(name: &str) -> Option<(&str, usize)> {
    let name = name.trim();
    // The last two characters, by character (a label may be any UTF-8).
    let cut = name.char_indices().rev().nth(1)?.0;
    if cut == 0 {
        return None;
    }
    let (label, suffix) = name.split_at(cut);
    let mut chars = suffix.chars();
    let sep = chars.next()?;
    let axis = match chars.next()?.to_ascii_lowercase() {
        'x' => 0,
        'y' => 1,
        'z' => 2,
        _ => return None,
    };
    (matches!(sep, '_' | ':' | '.') && !label.trim().is_empty()).then_some((label.trim(), axis))
}

#[cfg(test)]
mod axis_tests {
    use super::axis_of;

    #[test]
    fn axis_names_split_by_character() {
        assert_eq!(axis_of("tip_x"), Some(("tip", 0)));
        assert_eq!(axis_of(" base:Z "), Some(("base", 2)));
        assert_eq!(axis_of("Spitze.y"), Some(("Spitze", 1)));
        assert_eq!(axis_of("\u{e9}\u{e9}_y"), Some(("\u{e9}\u{e9}", 1)));
        // multi-byte characters at the end or alone: no panic, no axis
        for name in [
            "\u{feff}",
            "a\u{feff}",
            "_x",
            "x",
            "",
            "tip_\u{e9}",
            "\u{feff}_x",
        ] {
            let got = axis_of(name);
            assert!(got.is_none() || name == "\u{feff}_x", "{name:?}: {got:?}");
        }
    }
}

/// Reads a wide CSV export in `settings.units` (metres when not given).
pub(crate) fn read(
    source_name: &str,
    bytes: &[u8],
    settings: &ImportSettings,
) -> Result<RawTrial, ImportError> {
    let bad = |m: String| ImportError::malformed(source_name, m);
    let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(false)
        .from_reader(text);
    let header = reader
        .headers()
        .map_err(|e| bad(format!("header row: {e}")))?
        .clone();
    let names: Vec<String> = header.iter().map(|n| n.trim().to_string()).collect();
    let time_col = names
        .iter()
        .position(|n| TIME_COLUMNS.contains(&n.to_ascii_lowercase().as_str()))
        .ok_or_else(|| {
            bad(format!(
                "no time column (one of {}) in the header",
                TIME_COLUMNS.join(", ")
            ))
        })?;
    // Markers in the order of their first column; each needs x, y and z.
    let mut labels: Vec<String> = Vec::new();
    let mut cols: Vec<[Option<usize>; 3]> = Vec::new();
    for (c, name) in names.iter().enumerate() {
        let Some((label, axis)) = axis_of(name) else {
            continue;
        };
        let m = match labels.iter().position(|l| l == label) {
            Some(m) => m,
            None => {
                labels.push(label.to_string());
                cols.push([None; 3]);
                labels.len() - 1
            }
        };
        if cols[m][axis].replace(c).is_some() {
            return Err(bad(format!(
                "header: two columns for marker '{label}', axis {}",
                ["x", "y", "z"][axis]
            )));
        }
    }
    if labels.is_empty() {
        return Err(bad(
            "no <marker>_x/_y/_z or <marker>:X/:Y/:Z columns in the header".into(),
        ));
    }
    let cols: Vec<[usize; 3]> = labels
        .iter()
        .zip(&cols)
        .map(|(label, c)| match c {
            [Some(x), Some(y), Some(z)] => Ok([*x, *y, *z]),
            _ => Err(bad(format!(
                "header: marker '{label}' lacks an x, y or z column"
            ))),
        })
        .collect::<Result<_, _>>()?;
    let units = settings.units.unwrap_or(Units::Metres);
    let mut times = Vec::new();
    let mut points = Vec::new();
    for (row, record) in reader.records().enumerate() {
        let line = row + 2;
        let record = record.map_err(|e| bad(format!("line {line}: {e}")))?;
        let cell = |c: usize| record.get(c).unwrap_or("").trim();
        let number = |c: usize| -> Result<Option<f64>, ImportError> {
            let s = cell(c);
            if s.is_empty() || s.eq_ignore_ascii_case("nan") {
                return Ok(None);
            }
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Some(v)),
                _ => Err(bad(format!(
                    "line {line}, column '{}': '{}' is not a finite number",
                    names[c],
                    shorten(s)
                ))),
            }
        };
        let t =
            number(time_col)?.ok_or_else(|| bad(format!("line {line}: the time cell is empty")))?;
        if let Some(&last) = times.last()
            && t <= last
        {
            return Err(bad(format!(
                "line {line}: time {t} does not come after the previous row's {last}"
            )));
        }
        times.push(t);
        for c in &cols {
            let xyz = [number(c[0])?, number(c[1])?, number(c[2])?];
            points.push(match xyz {
                [Some(x), Some(y), Some(z)] if [x, y, z] != [0.0; 3] => {
                    Some([units.convert(x), units.convert(y), units.convert(z)])
                }
                _ => None,
            });
        }
    }
    if times.is_empty() {
        return Err(bad("no frames after the header".into()));
    }
    Ok(RawTrial {
        labels,
        frame_rate: None,
        times,
        points,
    })
}

/// `s`, cut to 40 characters with an ellipsis, for error messages.
fn shorten(s: &str) -> String {
    if s.chars().count() <= 40 {
        s.to_string()
    } else {
        format!("{}...", s.chars().take(40).collect::<String>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn column_names_of_the_common_exports() {
        assert_eq!(axis_of("tip_x"), Some(("tip", 0)));
        assert_eq!(axis_of("Marker 3:Y"), Some(("Marker 3", 1)));
        assert_eq!(axis_of("base.Z"), Some(("base", 2)));
        assert_eq!(axis_of("time"), None);
        assert_eq!(axis_of("_x"), None);
        assert_eq!(axis_of("Frame"), None);
    }
}
