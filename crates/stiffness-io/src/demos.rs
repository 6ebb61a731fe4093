//! DEMOS.csv, read and written (docs/cli.md, `stiffness learn`): columns `demo`
//! (integer id), `time` (seconds), `marker` (integer, 0 at the base up to
//! M-1 at the tip), `x`, `y`, `z` (metres), rows in any order.
//!
//! Defined behaviour:
//! - M is the largest marker id plus one; every id 0..M-1 must occur; M >= 3.
//! - A (demo, time) sample that misses markers is skipped, with one warning
//!   per demo on standard error that counts them; more than half of a demo's
//!   samples incomplete is an error.
//! - Errors (exit status 2, naming file, line, column, demo or time): a
//!   missing column, a value that is not a finite number, a demo or marker
//!   id that is not an integer (or a negative marker id), the same
//!   (demo, time, marker) twice, fewer than 3 markers, a demo with fewer than
//!   2 complete samples, two consecutive markers of a sample that coincide,
//!   a coordinate beyond [`MAX_COORDINATE`] metres (distances would overflow),
//!   a demo whose times span more than double precision holds, and a marker
//!   far off the arm: two consecutive markers more than [`MAX_GAP_RATIO`]
//!   times farther apart than the median distance of that marker pair over
//!   all samples (an outlier or a unit error; the message names its line).
//! - Warnings are printed only once the whole file has been validated, so for
//!   bad input the `error:` line is the first line on standard error.

use std::io::Read;
use std::path::Path;

use continuum_kinematics::check_markers;
pub use continuum_kinematics::{Demo, Recordings};
pub use nalgebra::Point3;

use crate::Error;
use crate::output::format_csv;
use crate::show::show;
use crate::table::{self, Table};

/// Largest coordinate magnitude accepted, in metres.
pub const MAX_COORDINATE: f64 = 1e6;

/// Largest ratio of a marker pair's distance in one sample to its median
/// distance over all samples (a chord cannot grow four-fold on an arm).
pub const MAX_GAP_RATIO: f64 = 4.0;

/// Largest magnitude at which every integer is exactly an `f64`.
const MAX_EXACT_INT: f64 = 9_007_199_254_740_992.0;

/// One row of DEMOS.csv, ready for sorting.
struct Row {
    demo: i64,
    time: f64,
    marker: usize,
    line: usize,
    point: Point3<f64>,
}

/// The columns of DEMOS.csv, in the order [`to_csv`] writes them.
pub const COLUMNS: [&str; 6] = ["demo", "time", "marker", "x", "y", "z"];

/// Recordings read from DEMOS.csv, validated, with the warnings about the
/// samples that were skipped (without a `warning: ` prefix; a command line
/// prints them once the whole input is validated).
#[derive(Debug, Clone, PartialEq)]
pub struct DemosFile {
    /// The demos, sorted by id, their samples by time.
    pub recordings: Recordings,
    /// One line per demo that had incomplete samples.
    pub warnings: Vec<String>,
}

/// Reads and validates a DEMOS.csv file of at most `max_bytes` bytes (see
/// the module docs); errors are [`Error::Input`] naming the file and line.
pub fn read_path(path: &Path, max_bytes: u64) -> Result<DemosFile, Error> {
    from_table(&table::read_path(path, max_bytes)?)
}

/// Reads and validates DEMOS.csv text from `reader` (at most `max_bytes`
/// bytes); `source` names it in messages.
pub fn read_reader<R: Read>(reader: R, source: &str, max_bytes: u64) -> Result<DemosFile, Error> {
    from_table(&table::read_reader(reader, source, max_bytes)?)
}

/// Validates DEMOS.csv text already in memory; `source` names it in messages.
pub fn parse_bytes(bytes: &[u8], source: &str) -> Result<DemosFile, Error> {
    from_table(&table::parse_table(bytes, source)?)
}

/// The recordings of a parsed numeric table with DEMOS.csv's columns (in any
/// order; other columns are ignored).
pub fn from_table(table: &Table) -> Result<DemosFile, Error> {
    let (recordings, warnings) = parse_demos(table)?;
    Ok(DemosFile {
        recordings,
        warnings,
    })
}

/// DEMOS.csv text of recordings: the header [`COLUMNS`], then one row per
/// marker of every sample, numbers in their shortest round-trip form. A
/// non-finite coordinate or time is an [`Error::Other`] and nothing is
/// formatted.
pub fn to_csv(rec: &Recordings) -> Result<String, Error> {
    let header: Vec<String> = COLUMNS.iter().map(|s| (*s).to_string()).collect();
    let mut rows: Vec<[f64; 6]> = Vec::new();
    for d in &rec.demos {
        for (t, m) in d.times.iter().zip(&d.markers) {
            for (k, p) in m.iter().enumerate() {
                rows.push([d.id as f64, *t, k as f64, p.x, p.y, p.z]);
            }
        }
    }
    format_csv("demos.csv", &header, rows.iter().map(|r| r.as_slice()))
}

/// Writes recordings as a DEMOS.csv file, atomically (see [`to_csv`]).
pub fn write_path(path: &Path, rec: &Recordings) -> Result<(), Error> {
    crate::output::write_atomic(path, to_csv(rec)?.as_bytes())
}

/// The work of [`from_table`]: the recordings and the warnings.
fn parse_demos(table: &Table) -> Result<(Recordings, Vec<String>), Error> {
    let src = &table.source;
    let col = |name: &str| table.column_index(name);
    let (cd, ct, cm) = (col("demo")?, col("time")?, col("marker")?);
    let (cx, cy, cz) = (col("x")?, col("y")?, col("z")?);

    let mut rows = Vec::with_capacity(table.rows);
    for (r, &line) in table.iter_rows().zip(&table.lines) {
        let get = |c: usize| r.get(c).copied().unwrap_or(f64::NAN);
        let demo = integer(get(cd)).ok_or_else(|| {
            Error::input(format!(
                "{src}: line {line}, column 'demo': {} is not an integer id",
                show(get(cd))
            ))
        })?;
        let marker = integer(get(cm))
            .and_then(|m| usize::try_from(m).ok())
            .ok_or_else(|| {
                Error::input(format!(
                    "{src}: line {line}, column 'marker': {} is not a non-negative integer id",
                    show(get(cm))
                ))
            })?;
        for (c, name) in [(cx, "x"), (cy, "y"), (cz, "z")] {
            if get(c).abs() > MAX_COORDINATE {
                return Err(Error::input(format!(
                    "{src}: line {line}, column '{name}': {} m is outside the supported range \
                     of +-{} m (positions are in metres)",
                    show(get(c)),
                    show(MAX_COORDINATE)
                )));
            }
        }
        rows.push(Row {
            demo,
            // -0.0 and 0.0 are the same time.
            time: get(ct) + 0.0,
            marker,
            line,
            point: Point3::new(get(cx), get(cy), get(cz)),
        });
    }
    rows.sort_by(|a, b| {
        a.demo
            .cmp(&b.demo)
            .then(a.time.total_cmp(&b.time))
            .then(a.marker.cmp(&b.marker))
    });
    for w in rows.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if a.demo == b.demo && a.time == b.time && a.marker == b.marker {
            let (l1, l2) = (a.line.min(b.line), a.line.max(b.line));
            return Err(Error::input(format!(
                "{src}: lines {l1} and {l2}: demo {}, time {}, marker {} appears twice",
                a.demo,
                show(a.time),
                a.marker
            )));
        }
    }

    // Marker ids: 0..M-1, every one present somewhere, M >= 3.
    let n_markers = rows.iter().map(|r| r.marker).max().map_or(0, |m| m + 1);
    let mut seen = vec![false; n_markers.min(rows.len() + 1)];
    for r in &rows {
        if let Some(s) = seen.get_mut(r.marker) {
            *s = true;
        }
    }
    if let Some(missing) = (0..n_markers).find(|&m| !seen.get(m).copied().unwrap_or(false)) {
        return Err(Error::input(format!(
            "{src}: marker ids must run from 0 (base) to {} (tip) without gaps: marker {missing} never appears",
            n_markers.saturating_sub(1)
        )));
    }
    if n_markers < 3 {
        return Err(Error::input(format!(
            "{src}: {n_markers} marker(s) per sample; at least 3 are needed"
        )));
    }

    // Group by demo, then by time.
    let mut demos = Vec::new();
    let mut warnings = Vec::new();
    let mut i = 0;
    while i < rows.len() {
        let id = rows[i].demo;
        let end = i + rows[i..].partition_point(|r| r.demo == id);
        let (demo, warning) = build_demo(src, id, &rows[i..end], n_markers)?;
        demos.push(demo);
        warnings.extend(warning);
        i = end;
    }
    let rec = Recordings { demos, n_markers };
    check_gaps(src, &rec, &rows)?;
    Ok((rec, warnings))
}

/// The outlier check of the module docs: every sample's distance between
/// consecutive markers against the median of that pair over all samples.
fn check_gaps(src: &str, rec: &Recordings, rows: &[Row]) -> Result<(), Error> {
    let pairs = rec.n_markers.saturating_sub(1);
    let mut gaps: Vec<Vec<f64>> = vec![Vec::new(); pairs];
    for d in &rec.demos {
        for m in &d.markers {
            for (j, g) in gaps.iter_mut().enumerate() {
                g.push((m[j + 1] - m[j]).norm());
            }
        }
    }
    let medians: Vec<f64> = gaps
        .iter_mut()
        .map(|g| {
            g.sort_by(f64::total_cmp);
            g.get(g.len() / 2).copied().unwrap_or(0.0)
        })
        .collect();
    let line_of = |demo: i64, time: f64, marker: usize| {
        rows.binary_search_by(|r| {
            r.demo
                .cmp(&demo)
                .then(r.time.total_cmp(&time))
                .then(r.marker.cmp(&marker))
        })
        .ok()
        .map_or(0, |i| rows[i].line)
    };
    for d in &rec.demos {
        for (t, m) in d.times.iter().zip(&d.markers) {
            let bad: Vec<bool> = (0..pairs)
                .map(|j| (m[j + 1] - m[j]).norm() > MAX_GAP_RATIO * medians[j])
                .collect();
            let Some(j) = bad.iter().position(|&b| b) else {
                continue;
            };
            let gap = (m[j + 1] - m[j]).norm();
            // Both pairs around marker j + 1 too far: that marker is off.
            let culprit = if bad.get(j + 1).copied().unwrap_or(false) {
                format!(
                    "marker {} (line {}) lies far off the arm",
                    j + 1,
                    line_of(d.id, *t, j + 1)
                )
            } else {
                format!(
                    "markers {j} and {} (lines {} and {}) are {} m apart",
                    j + 1,
                    line_of(d.id, *t, j),
                    line_of(d.id, *t, j + 1),
                    show(gap)
                )
            };
            return Err(Error::input(format!(
                "{src}: demo {}, time {}: {culprit}, more than {MAX_GAP_RATIO} times the median \
                 distance of that marker pair over all samples ({} m): an outlier or a unit error",
                d.id,
                show(*t),
                show(medians[j])
            )));
        }
    }
    Ok(())
}

/// One demo from its rows (sorted by time, then marker).
fn build_demo(
    src: &str,
    id: i64,
    rows: &[Row],
    n_markers: usize,
) -> Result<(Demo, Option<String>), Error> {
    let mut times = Vec::new();
    let mut markers = Vec::new();
    let (mut total, mut incomplete) = (0usize, 0usize);
    let mut example: Option<(f64, usize)> = None;
    // How many samples miss each marker (to name a hidden one).
    let mut missed = vec![0usize; n_markers];
    let mut i = 0;
    while i < rows.len() {
        let t = rows[i].time;
        let end = i + rows[i..].partition_point(|r| r.time == t);
        let sample = &rows[i..end];
        total += 1;
        if sample.len() == n_markers {
            // Sorted by marker without duplicates: ids are exactly 0..M-1.
            let pts: Vec<Point3<f64>> = sample.iter().map(|r| r.point).collect();
            check_markers(&pts).map_err(|e| {
                Error::input(format!(
                    "{src}: demo {id}, time {} (line {}): {e}",
                    show(t),
                    sample[0].line
                ))
            })?;
            times.push(t);
            markers.push(pts);
        } else {
            incomplete += 1;
            let mut present = sample.iter().map(|r| r.marker).peekable();
            for (m, count) in missed.iter_mut().enumerate() {
                if present.next_if_eq(&m).is_some() {
                    continue;
                }
                *count += 1;
            }
            if example.is_none() {
                let miss = (0..n_markers)
                    .find(|m| sample.get(*m).is_none_or(|r| r.marker != *m))
                    .unwrap_or(0);
                example = Some((t, miss));
            }
        }
        i = end;
    }
    if 2 * incomplete > total {
        let worst: Vec<(usize, usize)> = missed
            .iter()
            .copied()
            .enumerate()
            .filter(|&(_, c)| 2 * c > total)
            .collect();
        let named = if worst.is_empty() {
            String::new()
        } else {
            let list = |f: &dyn Fn(&(usize, usize)) -> String| {
                worst.iter().map(f).collect::<Vec<_>>().join(", ")
            };
            format!(
                ": {} missing; --drop-markers {} or --drop-demos {id} goes on without it",
                list(&|(m, c)| format!("marker {m} in {c} samples")),
                list(&|(m, _)| m.to_string()),
            )
        };
        return Err(Error::input(format!(
            "{src}: demo {id}: {incomplete} of {total} samples miss markers (more than half){named}"
        )));
    }
    if markers.len() < 2 {
        return Err(Error::input(format!(
            "{src}: demo {id} has {} complete sample(s); at least 2 are needed",
            markers.len()
        )));
    }
    if let (Some(first), Some(last)) = (times.first(), times.last())
        && !(last - first).is_finite()
    {
        return Err(Error::input(format!(
            "{src}: demo {id}: its times run from {} to {}, a span beyond double precision",
            show(*first),
            show(*last)
        )));
    }
    let warning = example.map(|(t, m)| {
        format!(
            "{src}: demo {id}: skipped {incomplete} of {total} samples that miss markers (first at time {}, marker {m})",
            show(t)
        )
    });
    Ok((Demo { id, times, markers }, warning))
}

/// `v` as an integer id, if it is one (exactly representable).
fn integer(v: f64) -> Option<i64> {
    if v.is_finite() && v.fract() == 0.0 && v.abs() <= MAX_EXACT_INT {
        Some(v as i64)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<(Recordings, Vec<String>), Error> {
        parse_bytes(text.as_bytes(), "DEMOS.csv").map(|d| (d.recordings, d.warnings))
    }

    fn err(text: &str) -> String {
        match parse(text) {
            Err(Error::Input(m)) => m,
            other => panic!("expected an input error, got {other:?}"),
        }
    }

    /// A straight arm along x, markers 0.1 apart, with an optional bend `b`.
    fn rows(demo: i64, time: f64, m: usize, b: f64) -> String {
        (0..m)
            .map(|j| {
                format!(
                    "{demo},{time},{j},{},{},0\n",
                    0.1 * j as f64,
                    b * (j * j) as f64
                )
            })
            .collect()
    }

    #[test]
    fn reads_unordered_rows_into_sorted_demos() {
        let mut text = String::from("x,marker,time,demo,y,z\n");
        let mut lines: Vec<String> = Vec::new();
        for (d, t) in [(2, 1.0), (1, 0.5), (2, 0.0), (1, 0.0)] {
            for l in rows(d, t, 4, 0.01 * t).lines() {
                let f: Vec<&str> = l.split(',').collect();
                lines.push(format!(
                    "{},{},{},{},{},{}",
                    f[3], f[2], f[1], f[0], f[4], f[5]
                ));
            }
        }
        lines.reverse();
        text.push_str(&lines.join("\n"));
        let (rec, warnings) = parse(&text).unwrap();
        assert!(warnings.is_empty());
        assert_eq!(rec.n_markers, 4);
        assert_eq!(
            rec.demos.iter().map(|d| d.id).collect::<Vec<_>>(),
            vec![1, 2]
        );
        assert_eq!(rec.demos[0].times, vec![0.0, 0.5]);
        assert_eq!(
            rec.demos[1].markers[1][3],
            Point3::new(0.30000000000000004, 0.09, 0.0)
        );
    }

    #[test]
    fn a_hidden_marker_is_named_in_the_error() {
        let mut text = String::from("demo,time,marker,x,y,z\n");
        for t in 0..5 {
            text.push_str(&rows(7, t as f64, 4, 0.0));
        }
        for t in 0..6 {
            text.push_str(&format!(
                "8,{t},0,0,0,0\n8,{t},1,0.1,0,0\n8,{t},3,0.3,0,0\n"
            ));
        }
        let e = err(&text);
        assert!(
            e.contains("demo 8: 6 of 6 samples miss markers")
                && e.contains("marker 2 in 6 samples missing")
                && e.contains("--drop-markers 2 or --drop-demos 8"),
            "{e}"
        );
    }

    #[test]
    fn incomplete_samples_are_skipped_with_a_warning() {
        let mut text = String::from("demo,time,marker,x,y,z\n");
        for t in 0..5 {
            text.push_str(&rows(7, t as f64, 4, 0.0));
        }
        text.push_str("7,9,0,0,0,0\n7,9,1,0.1,0,0\n7,9,3,0.3,0,0\n");
        let (rec, warnings) = parse(&text).unwrap();
        assert_eq!(rec.demos[0].markers.len(), 5);
        assert_eq!(warnings.len(), 1);
        assert!(
            warnings[0].contains("skipped 1 of 6") && warnings[0].contains("marker 2"),
            "{}",
            warnings[0]
        );
    }

    #[test]
    fn mostly_incomplete_demo_is_an_error() {
        let mut text = String::from("demo,time,marker,x,y,z\n");
        text.push_str(&rows(1, 0.0, 4, 0.0));
        text.push_str(&rows(1, 1.0, 4, 0.0));
        text.push_str(&rows(1, 2.0, 3, 0.0));
        text.push_str(&rows(1, 3.0, 3, 0.0));
        text.push_str(&rows(1, 4.0, 3, 0.0));
        assert!(err(&text).contains("demo 1: 3 of 5 samples miss markers"));
    }

    #[test]
    fn bad_input_gives_clear_errors() {
        let h = "demo,time,marker,x,y,z\n";
        let ok2 = format!("{}{}", rows(1, 0.0, 3, 0.0), rows(1, 1.0, 3, 0.0));
        assert!(parse(&format!("{h}{ok2}")).is_ok());
        assert!(err("demo,time,x,y,z\n1,0,0,0,0\n").contains("no column named 'marker'"));
        assert!(err(&format!("{h}{ok2}1.5,0,0,0,0,0\n")).contains("line 8, column 'demo'"));
        assert!(err(&format!("{h}{ok2}1,3,0.5,0,0,0\n")).contains("column 'marker'"));
        assert!(err(&format!("{h}{ok2}1,3,-1,0,0,0\n")).contains("column 'marker'"));
        let dup = err(&format!("{h}{ok2}1,1,2,0,0,0\n"));
        assert!(
            dup.contains("lines 7 and 8") && dup.contains("appears twice"),
            "{dup}"
        );
        assert!(
            err(&format!(
                "{h}{}{}",
                rows(1, 0.0, 2, 0.0),
                rows(1, 1.0, 2, 0.0)
            ))
            .contains("at least 3")
        );
        assert!(
            err(&format!("{h}{}", rows(1, 0.0, 3, 0.0))).contains("demo 1 has 1 complete sample")
        );
        let gap = format!("{h}1,0,0,0,0,0\n1,0,1,1,0,0\n1,0,3,2,0,0\n");
        assert!(err(&gap).contains("marker 2 never appears"));
        let same = format!("{ok2}1,2,0,0,0,0\n1,2,1,0.1,0,0\n1,2,2,0.1,0,0\n");
        let msg = err(&format!("{h}{same}"));
        assert!(
            msg.contains("demo 1, time 2") && msg.contains("markers 1 and 2 coincide"),
            "{msg}"
        );
        assert!(err(&format!("{h}1,0,0,nan,0,0\n")).contains("finite"));
    }

    #[test]
    fn huge_marker_id_does_not_allocate() {
        let h = "demo,time,marker,x,y,z\n";
        let text = format!("{h}{}1,0,1e15,0,0,0\n", rows(1, 0.0, 3, 0.0));
        assert!(err(&text).contains("never appears"));
    }

    #[test]
    fn coordinates_beyond_the_range_name_the_line() {
        let h = "demo,time,marker,x,y,z\n";
        let ok2 = format!("{}{}", rows(1, 0.0, 3, 0.0), rows(1, 1.0, 3, 0.0));
        let m = err(&format!(
            "{h}{ok2}1,2,0,0,0,0\n1,2,1,1e300,0,0\n1,2,2,2e300,0,0\n"
        ));
        assert!(
            m.contains("line 9, column 'x'") && m.contains("supported range"),
            "{m}"
        );
    }

    #[test]
    fn a_marker_far_off_the_arm_names_its_line() {
        let h = "demo,time,marker,x,y,z\n";
        let mut text = String::from(h);
        for t in 0..6 {
            text.push_str(&rows(1, t as f64, 4, 0.001 * t as f64));
        }
        assert!(parse(&text).is_ok());
        // marker 2 of the sample at time 3 (line 2 + 3 * 4 + 2 = 16) at x = 1000
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        lines[15] = "1,3,2,1000,0,0".into();
        let m = err(&lines.join("\n"));
        assert!(
            m.contains("demo 1, time 3: marker 2 (line 16) lies far off"),
            "{m}"
        );
        // the tip marker: only one pair is off, both lines are named
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        lines[16] = "1,3,3,1000,0,0".into();
        let m = err(&lines.join("\n"));
        assert!(m.contains("markers 2 and 3 (lines 16 and 17)"), "{m}");
    }

    #[test]
    fn time_spans_beyond_double_precision_are_errors() {
        let h = "demo,time,marker,x,y,z\n";
        let text = format!("{h}{}{}", rows(1, -1e308, 3, 0.0), rows(1, 1e308, 3, 0.0));
        assert!(err(&text).contains("beyond double precision"));
        let scaled = format!("{h}{}{}", rows(1, 1e160, 3, 0.0), rows(1, 2e160, 3, 0.0));
        assert!(parse(&scaled).is_ok());
    }

    #[test]
    fn written_recordings_read_back_identically() {
        let mut text = String::from("demo,time,marker,x,y,z\n");
        for d in [3, 1] {
            for t in 0..4 {
                text.push_str(&rows(d, 0.1 * t as f64, 5, 1e-3 * t as f64));
            }
        }
        let (rec, _) = parse(&text).unwrap();
        let written = to_csv(&rec).unwrap();
        assert!(written.starts_with("demo,time,marker,x,y,z\n1,0,0,0,0,0\n"));
        let (back, _) = parse(&written).unwrap();
        assert_eq!(back, rec);
        assert_eq!(to_csv(&back).unwrap(), written);
        let mut bad = rec.clone();
        bad.demos[0].markers[1][2].y = f64::NAN;
        let e = to_csv(&bad).unwrap_err();
        assert!(!e.is_input() && e.to_string().contains("column 'y'"), "{e}");
    }

    proptest::proptest! {
        #[test]
        fn any_valid_recordings_round_trip(
            noise in proptest::collection::vec(-0.02f64..0.02, 2 * 3 * 4 * 3),
            dt in 1e-4f64..10.0,
        ) {
            let mut text = String::from("demo,time,marker,x,y,z\n");
            let mut k = 0;
            for d in 0..2 {
                for t in 0..3 {
                    for j in 0..4 {
                        let p = [0.1 * j as f64 + noise[k], noise[k + 1], noise[k + 2]];
                        k += 3;
                        text.push_str(&format!("{d},{},{j},{},{},{}\n", dt * t as f64, p[0], p[1], p[2]));
                    }
                }
            }
            let (rec, _) = parse(&text).unwrap();
            let (back, _) = parse(&to_csv(&rec).unwrap()).unwrap();
            proptest::prop_assert_eq!(back, rec);
        }
    }
}
