//! `stiffness-io`: the file formats of the stiffness workspace, for every
//! program that reads or writes them (the `stiffness` command line, the
//! Python and C bindings, benches and examples).
//!
//! - [`table`]: numeric CSV tables (a header of names, rows of finite
//!   numbers; every error names the file, the line and the column).
//! - [`demos`]: DEMOS.csv recordings (`demo, time, marker, x, y, z`), read,
//!   validated and written.
//! - [`gmm`]: Gaussian mixture model files, JSON or CBOR, told apart by
//!   content.
//! - [`model`]: learned stiffness model files (`model.cbor`, `model.json`),
//!   told apart by content, and `stiffness.csv`.
//! - [`gains`]: the gains export, NPY arrays and `gains.csv`.
//! - [`learn_run`]: a `learn` output folder read back (summary, model and
//!   `stiffness.csv`, checked against its manifest and each other).
//! - [`output`]: atomic single files, CSV formatting, the finite-number
//!   guard of JSON values; [`outdir`]: output folders written whole with a
//!   manifest; [`cleanup`]: what an interrupted run removes.
//! - The checks and steps every front end (the command line, the Python
//!   package) applies the same way, with its own option names
//!   ([`naming`]): [`memory`] (the estimates and the memory limit),
//!   [`threads`], [`source`] (DEMOS.csv or motion-capture files), [`mod@drop`]
//!   (rows left out), [`learn_check`] (the recordings against the
//!   settings), [`reproduce`] (the controller driving the arm) and
//!   [`report`] (the HTML report of a learning run).
//!
//! No paper equation is implemented here: the crate moves the numbers of
//! the method (the recordings of section II, the mixture of eq. (1)-(2), the
//! gains of eq. (9)-(12)) between memory and files, exactly (every float is
//! written in its shortest form that reads back to the same `f64`), and no
//! writer lets a NaN or infinity through.
//!
//! Every reader takes the largest input it may read, in bytes (a caller's
//! memory limit divided by what the parser needs per byte), and every
//! function returns [`Error`], which says whether the input is at fault
//! ([`Error::Input`]) or something else ([`Error::Other`]).
//!
//! ```
//! use stiffness_io::{demos, table::parse_table};
//!
//! let t = parse_table(b"t,s\n0,0.5\n1,1\n", "D.csv").unwrap();
//! assert_eq!((t.rows, t.cols), (2, 2));
//! let bad = parse_table(b"t,s\n0,nan\n", "D.csv").unwrap_err();
//! assert!(bad.is_input() && bad.to_string().contains("line 2, column 's'"));
//!
//! let text = "demo,time,marker,x,y,z\n\
//!             1,0,0,0,0,0\n1,0,1,0.1,0,0\n1,0,2,0.2,0,0\n\
//!             1,1,0,0,0,0\n1,1,1,0.1,0.01,0\n1,1,2,0.2,0.03,0\n";
//! let file = demos::read_reader(text.as_bytes(), "DEMOS.csv", 1 << 20).unwrap();
//! assert_eq!(file.recordings.n_markers, 3);
//! assert_eq!(demos::to_csv(&file.recordings).unwrap(), text);
//! ```

pub mod cleanup;
pub mod demos;
pub mod drop;
mod error;
pub mod gains;
pub mod gmm;
pub mod learn_check;
pub mod learn_run;
pub mod memory;
pub mod model;
pub mod naming;
pub mod outdir;
pub mod output;
pub mod report;
pub mod reproduce;
pub mod show;
pub mod source;
pub mod summary;
pub mod table;
pub mod threads;

use std::io::Read;
use std::path::Path;

pub use error::{Error, Result};

/// Reads a whole file of at most `max_bytes` bytes: `cannot read PATH: ...`
/// when it cannot be opened or read, `PATH: N bytes, larger than the input
/// limit of M bytes` when larger (both [`Error::Input`]).
pub fn read_file(path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
    let cannot = |e: std::io::Error| Error::input(format!("cannot read {}: {e}", path.display()));
    let file = std::fs::File::open(path).map_err(cannot)?;
    let mut bytes = Vec::new();
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    too_large(&bytes, &path.display().to_string(), max_bytes)?;
    Ok(bytes)
}

/// Reads everything from `reader`, at most `max_bytes` bytes (see
/// [`read_file`]); `source` names it in messages.
pub fn read_limited<R: Read>(reader: R, source: &str, max_bytes: u64) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    reader
        .take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| Error::input(format!("cannot read {source}: {e}")))?;
    too_large(&bytes, source, max_bytes)?;
    Ok(bytes)
}

fn too_large(bytes: &[u8], source: &str, max_bytes: u64) -> Result<()> {
    if bytes.len() as u64 > max_bytes {
        return Err(Error::input(format!(
            "{source}: more than {max_bytes} bytes, larger than the input limit"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_input_limit_is_held() {
        assert_eq!(read_limited(&b"abc"[..], "x", 3).unwrap(), b"abc");
        let e = read_limited(&b"abcd"[..], "x", 3).unwrap_err();
        assert!(e.is_input() && e.to_string().contains("input limit"), "{e}");
        let e = read_file(Path::new("/nonexistent-stiffness-io/x.csv"), 10).unwrap_err();
        assert!(
            e.is_input() && e.to_string().starts_with("cannot read "),
            "{e}"
        );
    }
}
