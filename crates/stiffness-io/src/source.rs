//! Where `learn` and `import` (and the Python package's `stiffness.learn`)
//! get their demonstrations: one DEMOS.csv, or motion-capture trials (C3D,
//! wide CSV; one demonstration per file) read by `mocap-import`
//! (docs/inputs.md).
//!
//! Motion-capture trials become exactly the table that DEMOS.csv would give:
//! demo `i` is the `i`-th file (from 1), marker `m` the `m`-th label kept
//! (base first), one row per recorded point, a gap left out. `learn` then
//! checks that table as it checks DEMOS.csv, so learning from the files and
//! learning from the DEMOS.csv that `stiffness import` writes for them give
//! the same outputs, byte for byte. An error about such a table names the
//! line of that DEMOS.csv.

use std::path::{Path, PathBuf};

use mocap_import::{Format, ImportSettings, Trial, Units};

use crate::memory::{CSV_FACTOR, Limit};
use crate::naming::Naming;
use crate::table::Table;
use crate::{Error, Result};

/// Which motion-capture markers to keep, in which unit (`--markers`,
/// `--units`; the Python keywords `markers`, `units`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MocapChoice {
    /// Labels of the markers to keep, base first (default: every labelled
    /// marker in the file's order, with a warning that lists it).
    pub markers: Option<Vec<String>>,
    /// Unit of the coordinates (C3D: default its POINT:UNITS; wide CSV:
    /// default m).
    pub units: Option<Units>,
}

impl MocapChoice {
    fn given(&self) -> Option<&'static str> {
        if self.markers.is_some() {
            Some("markers")
        } else if self.units.is_some() {
            Some("units")
        } else {
            None
        }
    }

    fn settings(&self) -> ImportSettings {
        ImportSettings {
            markers: self.markers.clone(),
            units: self.units,
            ..ImportSettings::default()
        }
    }
}

/// The demonstrations as a DEMOS.csv table, the warnings of reading them
/// (printed by the caller once the whole input is validated), and the
/// trials when they came from motion-capture files.
pub struct Source {
    /// Columns demo, time, marker, x, y, z.
    pub table: Table,
    /// Warnings of the motion-capture reader, without `warning: `.
    pub warnings: Vec<String>,
    /// The trials read (empty for a DEMOS.csv).
    pub trials: Vec<Trial>,
}

/// Reads `--demos FILES...`: one DEMOS.csv, or one or more motion-capture
/// files; anything else (two DEMOS.csv files, a mix) is bad input. Each
/// file is checked against `limit` before it is read; `option` names the
/// files in messages as given (`--demos`, `demos`), `naming` the options
/// `markers` and `units`.
pub fn read_source(
    option: &str,
    paths: &[PathBuf],
    mocap: &MocapChoice,
    limit: &Limit,
    naming: Naming,
) -> Result<Source> {
    let [first, ..] = paths else {
        return Err(Error::input(format!("{option}: no file given")));
    };
    for p in paths {
        limit.check_input_file(option, p, CSV_FACTOR, naming)?;
    }
    let formats = paths
        .iter()
        .map(|p| sniff(p).map(|f| (p, f)))
        .collect::<Result<Vec<_>, _>>()?;
    let long: Vec<_> = formats
        .iter()
        .filter(|(_, f)| *f == Format::DemosCsv)
        .collect();
    if let Some((p, _)) = long.first() {
        if paths.len() > 1 {
            return Err(Error::input(format!(
                "{option}: {} is a DEMOS.csv, which holds every demonstration; give it alone, or give only motion-capture files (C3D, wide CSV), one per demonstration",
                p.display()
            )));
        }
        if let Some(key) = mocap.given() {
            return Err(Error::input(format!(
                "{} applies to motion-capture files (C3D, wide CSV); {} is a DEMOS.csv, whose markers are numbered from the base and in metres",
                naming.option(key),
                first.display()
            )));
        }
        return Ok(Source {
            table: crate::table::read_path(first, limit.input_limit(CSV_FACTOR))?,
            warnings: Vec::new(),
            trials: Vec::new(),
        });
    }
    let refs: Vec<&Path> = paths.iter().map(PathBuf::as_path).collect();
    let (trials, warnings) =
        mocap_import::read_trials(&refs, &mocap.settings()).map_err(Error::input)?;
    Ok(Source {
        table: table_of(&trials),
        warnings,
        trials,
    })
}

/// The format of a file by its first bytes; an unknown one is bad input.
fn sniff(path: &Path) -> Result<Format> {
    use std::io::Read;
    let mut head = vec![0u8; 4096];
    let n = std::fs::File::open(path)
        .and_then(|mut f| f.read(&mut head))
        .map_err(|e| Error::input(format!("cannot read {}: {e}", path.display())))?;
    Ok(Format::sniff(&head[..n]).unwrap_or(Format::DemosCsv))
}

/// The DEMOS.csv table of `trials`: demo `i + 1` for trial `i`, one row per
/// recorded point, in frame order, markers base first.
pub fn table_of(trials: &[Trial]) -> Table {
    let header: Vec<String> = ["demo", "time", "marker", "x", "y", "z"]
        .map(String::from)
        .into();
    let mut data = Vec::new();
    for (i, trial) in trials.iter().enumerate() {
        for (f, &t) in trial.times.iter().enumerate() {
            for m in 0..trial.labels.len() {
                if let Some([x, y, z]) = trial.point(f, m) {
                    data.extend([(i + 1) as f64, t, m as f64, x, y, z]);
                }
            }
        }
    }
    let rows = data.len() / 6;
    let source = match trials {
        [one] => one.source_name.clone(),
        [first, .., last] => format!(
            "{} .. {} (as the DEMOS.csv `stiffness import` writes for them)",
            first.source_name, last.source_name
        ),
        [] => String::new(),
    };
    Table {
        source,
        header,
        data,
        rows,
        cols: 6,
        lines: (2..rows + 2).collect(),
    }
}
