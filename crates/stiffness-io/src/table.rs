//! Reading numeric CSV tables (docs/cli.md, Files): a header line of column
//! names, then rows of decimal numbers; empty lines ignored; `\n` or `\r\n`
//! line ends; a leading UTF-8 byte order mark (as spreadsheets write) is
//! skipped; every error names the file, the line and the column.

use std::io::Read;
use std::path::Path;

use faer::Mat;

use crate::Error;
use crate::show::shorten;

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
    pub fn column_index(&self, name: &str) -> Result<usize, Error> {
        self.header.iter().position(|h| h == name).ok_or_else(|| {
            Error::input(format!(
                "{}: no column named '{name}' (columns: {})",
                self.source,
                shorten(&self.header.join(", "))
            ))
        })
    }

    /// The whole table as an N x D faer matrix.
    pub fn to_mat(&self) -> Mat<f64> {
        Mat::from_fn(self.rows, self.cols, |i, j| self.data[i * self.cols + j])
    }

    /// Error unless the table has exactly `n` columns.
    pub fn require_columns(&self, n: usize, what: &str) -> Result<(), Error> {
        if self.cols != n {
            return Err(Error::input(format!(
                "{}: expected {n} columns ({what}), found {} ({})",
                self.source,
                self.cols,
                shorten(&self.header.join(", "))
            )));
        }
        Ok(())
    }
}

/// Reads a numeric CSV table from a file of at most `max_bytes` bytes.
/// Errors ([`Error::Input`]) for: a missing or unreadable file, a file larger
/// than `max_bytes`, an empty file, a header without data rows, a row with
/// the wrong number of fields, a field that is not a number, a NaN or
/// infinity.
pub fn read_path(path: &Path, max_bytes: u64) -> Result<Table, Error> {
    let bytes = crate::read_file(path, max_bytes)?;
    parse_table(&bytes, &path.display().to_string())
}

/// Reads a numeric CSV table from `reader` (at most `max_bytes` bytes; see
/// [`read_path`]); `source` names it in messages.
pub fn read_reader<R: Read>(reader: R, source: &str, max_bytes: u64) -> Result<Table, Error> {
    let bytes = crate::read_limited(reader, source, max_bytes)?;
    parse_table(&bytes, source)
}

/// Parses CSV text (see [`read_path`]); `source` names it in messages.
pub fn parse_table(bytes: &[u8], source: &str) -> Result<Table, Error> {
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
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
            .map_err(|e| Error::input(format!("{source}: malformed CSV: {e}")))?;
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
            if record.len() <= 1 {
                continue; // an empty line (or one of white space)
            }
            return Err(Error::input(format!(
                "{source}: line {line} has {} fields, all empty (only commas)",
                record.len()
            )));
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
            return Err(Error::input(format!(
                "{source}: line {line} has {} fields, the header has {}",
                record.len(),
                h.len()
            )));
        }
        for (j, field) in record.iter().enumerate() {
            let v = parse_number(field).ok_or_else(|| {
                Error::input(format!(
                    "{source}: line {line}, column '{}': not a number: '{}'",
                    shorten(&h[j]),
                    shorten(&String::from_utf8_lossy(field))
                ))
            })?;
            if !v.is_finite() {
                return Err(Error::input(format!(
                    "{source}: line {line}, column '{}': {v} where a finite number is needed",
                    h[j]
                )));
            }
            data.push(v);
        }
        lines.push(line);
    }
    let Some(header) = header else {
        return Err(Error::input(format!(
            "{source}: empty file (no header line)"
        )));
    };
    if lines.is_empty() {
        return Err(Error::input(format!(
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
            Err(Error::Input(m)) => m,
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
        // only commas: an error naming the line, not an empty line
        let m = err("a,b\n1,2\n,\n3,4\n");
        assert!(m.contains("line 3 has 2 fields, all empty"), "{m}");
        assert!(err(",,,,,\n1,2\n").contains("line 1 has 6 fields, all empty"));
        // a long value is echoed shortened
        let m = err(&format!("a,b\n1,{}\n", "x".repeat(100_000)));
        assert!(m.len() < 200 && m.contains("(100000 characters)"), "{m}");
    }

    #[test]
    fn byte_order_mark_and_crlf_are_accepted() {
        let t = parse_table(b"\xef\xbb\xbft,s\r\n1,2\r\n\r\n3,4\r\n", "X.csv").unwrap();
        assert_eq!(t.header, vec!["t", "s"]);
        assert_eq!(t.data, vec![1.0, 2.0, 3.0, 4.0]);
        assert_eq!(t.lines, vec![2, 4]);
    }
}
