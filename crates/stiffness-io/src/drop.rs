//! `learn --drop-markers IDS` and `--drop-demos IDS` (the Python keywords
//! `drop_markers`, `drop_demos`): rows of DEMOS.csv left out before it is
//! read as recordings, so that a marker hidden through a demo, or a bad
//! demo, need not stop the run. Messages name the options as the
//! [`Naming`] passed says.
//!
//! Dropped markers are removed from every sample and the remaining ones
//! renumbered in order (0.. M-1-k); marker 0, the base, cannot be dropped.
//! An id that does not occur in the file is an error naming it, as is
//! dropping every demo or so many markers that fewer than 3 remain.

use crate::naming::Naming;
use crate::table::Table;
use crate::{Error, Result};

/// Parses a comma-separated list of integer ids (`""` is the empty list);
/// errors name the option `key` (`drop_markers`, `drop_demos`) as `naming`
/// does, and the offending item.
pub fn parse_ids(text: &str, key: &str, naming: Naming) -> Result<Vec<i64>> {
    let text = text.trim();
    if text.is_empty() {
        return Ok(Vec::new());
    }
    let mut ids: Vec<i64> = text
        .split(',')
        .map(|item| {
            item.trim().parse::<i64>().map_err(|_| {
                Error::input(format!(
                    "{}: '{}' is not an integer id (expected a comma-separated list, e.g. 3,5)",
                    naming.option(key),
                    item.trim()
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    ids.sort_unstable();
    ids.dedup();
    Ok(ids)
}

/// The table without the rows of `demos` and of `markers` (the rest
/// renumbered). Unchanged when both lists are empty. Messages name the
/// options as `naming` does.
pub fn drop_rows(table: Table, markers: &[i64], demos: &[i64], naming: Naming) -> Result<Table> {
    if markers.is_empty() && demos.is_empty() {
        return Ok(table);
    }
    let (cd, cm) = (table.column_index("demo")?, table.column_index("marker")?);
    let src = table.source.clone();
    let ids = |c: usize| {
        let mut v: Vec<f64> = table.column(c);
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (all_demos, all_markers) = (ids(cd), ids(cm));
    for (list, all, option, what) in [
        (demos, &all_demos, "drop_demos", "demo"),
        (markers, &all_markers, "drop_markers", "marker"),
    ] {
        if let Some(id) = list.iter().find(|&&id| !all.contains(&(id as f64))) {
            return Err(Error::input(format!(
                "{} {id}: {src} has no {what} {id}",
                naming.option(option)
            )));
        }
    }
    if markers.contains(&0) {
        return Err(Error::input(format!(
            "{} 0: marker 0 is the base of the arm and cannot be dropped ({src})",
            naming.option("drop_markers")
        )));
    }
    if demos.len() >= all_demos.len() {
        return Err(Error::input(format!(
            "{} drops every demo of {src}",
            naming.option("drop_demos")
        )));
    }
    if all_markers.len() - markers.len() < 3 {
        return Err(Error::input(format!(
            "{} leaves {} of the {} markers of {src}; at least 3 are needed",
            naming.option("drop_markers"),
            all_markers.len() - markers.len(),
            all_markers.len()
        )));
    }
    let mut data = Vec::with_capacity(table.data.len());
    let mut lines = Vec::with_capacity(table.rows);
    for (row, &line) in table.iter_rows().zip(&table.lines) {
        let (demo, marker) = (row[cd], row[cm]);
        if demos.iter().any(|&d| d as f64 == demo) || markers.iter().any(|&m| m as f64 == marker) {
            continue;
        }
        let below = markers.iter().filter(|&&m| (m as f64) < marker).count();
        let start = data.len();
        data.extend_from_slice(row);
        data[start + cm] = marker - below as f64;
        lines.push(line);
    }
    Ok(Table {
        rows: lines.len(),
        data,
        lines,
        ..table
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::parse_table;

    fn table() -> Table {
        let mut text = String::from("demo,time,marker,x,y,z\n");
        for d in [1, 2, 3] {
            for m in 0..5 {
                text.push_str(&format!("{d},0,{m},{},0,0\n", 0.1 * m as f64));
            }
        }
        parse_table(text.as_bytes(), "DEMOS.csv").unwrap()
    }

    #[test]
    fn ids_parse_and_bad_ones_are_named() {
        assert_eq!(
            parse_ids("", "drop_demos", Naming::Cli).unwrap(),
            Vec::<i64>::new()
        );
        assert_eq!(
            parse_ids("3, 1,3", "drop_demos", Naming::Cli).unwrap(),
            vec![1, 3]
        );
        let e = parse_ids("1,x", "drop_markers", Naming::Cli)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--drop-markers") && e.contains("'x'"), "{e}");
    }

    #[test]
    fn dropped_rows_go_and_markers_are_renumbered() {
        let t = drop_rows(table(), &[2], &[3], Naming::Cli).unwrap();
        assert_eq!(t.rows, 8);
        let markers = t.column(2);
        assert_eq!(markers, vec![0.0, 1.0, 2.0, 3.0, 0.0, 1.0, 2.0, 3.0]);
        // marker 3 (x = 0.3) is now marker 2
        assert_eq!(t.column(3)[2], 0.30000000000000004);
        assert!(t.column(0).iter().all(|&d| d != 3.0));
        assert_eq!(t.lines[2], 5);
    }

    #[test]
    fn impossible_drops_are_errors() {
        for (m, d, what) in [
            (vec![9], vec![], "no marker 9"),
            (vec![], vec![7], "no demo 7"),
            (vec![0], vec![], "marker 0 is the base"),
            (vec![], vec![1, 2, 3], "every demo"),
            (vec![1, 2, 3], vec![], "at least 3"),
        ] {
            let e = drop_rows(table(), &m, &d, Naming::Python)
                .unwrap_err()
                .to_string();
            assert!(e.contains(what), "{e}");
        }
    }
}
