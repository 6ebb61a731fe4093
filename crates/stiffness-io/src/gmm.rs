//! Gaussian mixture model files (docs/cli.md, Files), JSON or CBOR, told
//! apart by content: a JSON file starts with `{` (after an optional UTF-8
//! byte order mark and white space), a CBOR file with a map. Content that is
//! neither is read as the file's extension says (`.json`, `.cbor`), so that
//! the message is the parser's; without one of those extensions it is an
//! error. Both are validated on read; trailing bytes after the model are
//! rejected in both; a UTF-8 byte order mark is accepted (and skipped) in
//! JSON, and rejected in CBOR, where it is not valid data (docs/limits.md).
//! Files are written in the encoding their extension names.

use std::path::Path;

use gmm_em::GaussianMixture;

use crate::Error;
use crate::output::write_atomic;

/// The two encodings of a model file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// JSON text.
    Json,
    /// CBOR (RFC 8949).
    Cbor,
}

/// A mixture read from a file, with its column names when the file has them.
#[derive(Debug, Clone)]
pub struct GmmFile {
    /// The validated mixture.
    pub model: GaussianMixture,
    /// The names of its dimensions, when the file has them.
    pub columns: Option<Vec<String>>,
    /// The encoding the content had.
    pub encoding: Encoding,
}

/// The encoding a path's extension names.
pub fn encoding_of_path(path: &Path) -> Result<Encoding, Error> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("json") => Ok(Encoding::Json),
        Some(e) if e.eq_ignore_ascii_case("cbor") => Ok(Encoding::Cbor),
        _ => Err(Error::input(format!(
            "{}: a model file must end in .json or .cbor",
            path.display()
        ))),
    }
}

/// The encoding of model bytes, when the content says: `{` (after a byte
/// order mark and white space) is JSON, a CBOR map header is CBOR.
pub fn sniff(bytes: &[u8]) -> Option<Encoding> {
    let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    match text.iter().find(|b| !b.is_ascii_whitespace()) {
        Some(b'{') => Some(Encoding::Json),
        _ => match bytes.first() {
            Some(0xa0..=0xbf) => Some(Encoding::Cbor),
            _ => None,
        },
    }
}

/// Reads and validates a model file of at most `max_bytes` bytes. A missing,
/// too large or malformed file, or a model that fails validation, is an
/// [`Error::Input`] naming the file.
pub fn read_path(path: &Path, max_bytes: u64) -> Result<GmmFile, Error> {
    if sniff_fails_early(path) {
        encoding_of_path(path)?;
    }
    let bytes = crate::read_file(path, max_bytes)?;
    read_bytes(&bytes, path)
}

/// A path whose extension is neither `.json` nor `.cbor` and that cannot be
/// opened: report the extension (as before content sniffing) rather than
/// the missing file.
fn sniff_fails_early(path: &Path) -> bool {
    encoding_of_path(path).is_err() && std::fs::metadata(path).is_err()
}

/// Parses and validates model bytes, JSON or CBOR by content ([`sniff`]),
/// else by the extension of `path` (which also names the file in messages).
pub fn read_bytes(bytes: &[u8], path: &Path) -> Result<GmmFile, Error> {
    let encoding = match sniff(bytes) {
        Some(e) => e,
        None => encoding_of_path(path)?,
    };
    let parsed = match encoding {
        Encoding::Json => {
            let text = std::str::from_utf8(bytes)
                .map_err(|e| Error::input(format!("{}: not UTF-8 text: {e}", path.display())))?;
            gmm_em::from_json(text)
        }
        Encoding::Cbor => gmm_em::from_cbor(bytes),
    }
    .map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    Ok(GmmFile {
        model: parsed.model,
        columns: parsed.columns,
        encoding,
    })
}

/// Writes a model file atomically (JSON or CBOR by the extension of `path`).
pub fn write_path(
    path: &Path,
    model: &GaussianMixture,
    columns: Option<&[String]>,
) -> Result<(), Error> {
    let enc = encoding_of_path(path)?;
    let bytes = match enc {
        Encoding::Json => gmm_em::to_json(model, columns).map(String::into_bytes),
        Encoding::Cbor => gmm_em::to_cbor(model, columns),
    }
    .map_err(|e| Error::other(format!("cannot encode {}: {e}", path.display())))?;
    write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_then_read_both_encodings() {
        let dir = std::env::temp_dir().join(format!("stiffness-model-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let m = GaussianMixture::new(
            vec![0.5, 0.5],
            vec![vec![0.0], vec![1.5]],
            vec![faer::mat![[1.0]], faer::mat![[0.25]]],
        )
        .unwrap();
        let cols = vec!["x".to_string()];
        for name in ["m.json", "m.cbor"] {
            let p = dir.join(name);
            write_path(&p, &m, Some(&cols)).unwrap();
            let back = read_path(&p, u64::MAX).unwrap();
            assert_eq!(back.model.means(), m.means());
            assert_eq!(back.columns, Some(cols.clone()));
            // told apart by content: the same bytes under another name
            let renamed = dir.join(format!("{name}.model"));
            std::fs::copy(&p, &renamed).unwrap();
            let again = read_path(&renamed, u64::MAX).unwrap();
            assert_eq!(again.model.means(), m.means());
            let size = std::fs::metadata(&p).unwrap().len();
            let e = read_path(&p, size - 1).unwrap_err();
            assert!(e.is_input() && e.to_string().contains("larger than"), "{e}");
        }
        assert_eq!(
            read_path(&dir.join("m.txt"), u64::MAX)
                .unwrap_err()
                .to_string(),
            format!(
                "{}: a model file must end in .json or .cbor",
                dir.join("m.txt").display()
            )
        );
        assert!(matches!(
            read_path(&dir.join("missing.json"), u64::MAX),
            Err(Error::Input(_))
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
