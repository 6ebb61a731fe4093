//! Reading numeric CSV tables (docs/cli.md, Files): a header line of column
//! names, then rows of decimal numbers; empty lines ignored; every error names
//! the file, the line and the column.

use std::path::Path;

use faer::Mat;

use crate::CliError;

/// A numeric table read from CSV, stored row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The file it came from, for error messages.
    pub source: String,
    /// Column names from the header line (trimmed).
    pub header: Vec<String>,
    /// Row-major values, `rows * cols` of them, all finite.
    pub data: Vec<f64>,
    /// Number of data rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// 1-based line number in the file of each data row (for messages).
    pub lines: Vec<usize>,
}

impl Table {
    /// Iterator over the rows.
    pub fn iter_rows(&self) -> impl Iterator<Item = &[f64]> {
        self.data.chunks_exact(self.cols.max(1))
    }

    /// Column `j`, copied.
    pub fn column(&self, j: usize) -> Vec<f64> {
        (0..self.rows)
            .map(|i| self.data[i * self.cols + j])
            .collect()
    }

    /// Index of the column named `name`, or an error naming the file and the
    /// columns it has.
    pub fn column_index(&self, name: &str) -> Result<usize, CliError> {
        self.header.iter().position(|h| h == name).ok_or_else(|| {
            CliError::input(format!(
                "{}: no column named '{name}' (columns: {})",
                self.source,
                self.header.join(", ")
            ))
        })
    }

    /// The whole table as an N x D faer matrix.
    pub fn to_mat(&self) -> Mat<f64> {
        Mat::from_fn(self.rows, self.cols, |i, j| self.data[i * self.cols + j])
    }

    /// Error unless the table has exactly `n` columns.
    pub fn require_columns(&self, n: usize, what: &str) -> Result<(), CliError> {
        if self.cols != n {
            return Err(CliError::input(format!(
                "{}: expected {n} columns ({what}), found {} ({})",
                self.source,
                self.cols,
                self.header.join(", ")
            )));
        }
        Ok(())
    }
}

/// Reads a numeric CSV table. Errors (exit status 2) for: a missing or
/// unreadable file, an empty file, a header without data rows, a row with the
/// wrong number of fields, a field that is not a number, a NaN or infinity.
pub fn read_table(path: &Path) -> Result<Table, CliError> {
    let bytes = std::fs::read(path)
        .map_err(|e| CliError::input(format!("cannot read {}: {e}", path.display())))?;
    parse_table(&bytes, &path.display().to_string())
}

/// Parses CSV text (see [`read_table`]); `source` names it in messages.
pub fn parse_table(bytes: &[u8], source: &str) -> Result<Table, CliError> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(bytes);
    let mut record = csv::ByteRecord::new();
    let mut header: Option<Vec<String>> = None;
    let mut data = Vec::new();
    let mut lines = Vec::new();
    // The csv crate does not count skipped empty lines, so line numbers are
    // derived from byte offsets, counted incrementally.
    let (mut seen_byte, mut seen_line) = (0usize, 1usize);
    loop {
        let more = rdr
            .read_byte_record(&mut record)
            .map_err(|e| CliError::input(format!("{source}: malformed CSV: {e}")))?;
        if !more {
            break;
        }
        let byte = record.position().map_or(seen_byte, |p| p.byte() as usize);
        // The record's position may point at blank lines before it: skip them.
        let mut upto = byte.min(bytes.len()).max(seen_byte);
        while upto < bytes.len() && matches!(bytes[upto], b'\n' | b'\r') {
            upto += 1;
        }
        seen_line += bytes[seen_byte..upto]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        seen_byte = upto;
        let line = seen_line;
        if record.iter().all(|f| f.is_empty()) {
            continue; // an empty line
        }
        let Some(h) = header.as_ref() else {
            let names = record
                .iter()
                .map(|f| String::from_utf8_lossy(f).into_owned())
                .collect::<Vec<_>>();
            header = Some(names);
            continue;
        };
        if record.len() != h.len() {
            return Err(CliError::input(format!(
                "{source}: line {line} has {} fields, the header has {}",
                record.len(),
                h.len()
            )));
        }
        for (j, field) in record.iter().enumerate() {
            let v = parse_number(field).ok_or_else(|| {
                CliError::input(format!(
                    "{source}: line {line}, column '{}': not a number: '{}'",
                    h[j],
                    String::from_utf8_lossy(field)
                ))
            })?;
            if !v.is_finite() {
                return Err(CliError::input(format!(
                    "{source}: line {line}, column '{}': {v} where a finite number is needed",
                    h[j]
                )));
            }
            data.push(v);
        }
        lines.push(line);
    }
    let Some(header) = header else {
        return Err(CliError::input(format!(
            "{source}: empty file (no header line)"
        )));
    };
    if lines.is_empty() {
        return Err(CliError::input(format!(
            "{source}: header line but no data rows"
        )));
    }
    let cols = header.len();
    Ok(Table {
        source: source.to_string(),
        header,
        rows: lines.len(),
        cols,
        data,
        lines,
    })
}

fn parse_number(field: &[u8]) -> Option<f64> {
    std::str::from_utf8(field).ok()?.parse::<f64>().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        match parse_table(text.as_bytes(), "X.csv") {
            Err(CliError::Input(m)) => m,
            other => panic!("expected an input error, got {other:?}"),
        }
    }

    #[test]
    fn reads_numbers_and_skips_empty_lines() {
        let t = parse_table(b"a, b\n1,2\n\n 3.5 ,-4e-3\n", "X.csv").unwrap();
        assert_eq!(t.header, vec!["a", "b"]);
        assert_eq!(t.rows, 2);
        assert_eq!(t.data, vec![1.0, 2.0, 3.5, -4e-3]);
        assert_eq!(t.lines, vec![2, 4]);
        assert_eq!(t.column(1), vec![2.0, -4e-3]);
        assert_eq!(t.to_mat()[(1, 0)], 3.5);
    }

    #[test]
    fn errors_name_the_line_and_column() {
        assert!(err("a,b\n1,2\n3,x\n").contains("line 3, column 'b'"));
        assert!(err("a,b\n1,NaN\n").contains("finite"));
        assert!(err("a,b\n1,inf\n").contains("finite"));
        assert!(err("a,b\n1\n").contains("line 2 has 1 fields"));
        assert!(err("a,b\n").contains("no data rows"));
        assert!(err("").contains("empty file"));
    }
}
