//! Reading and writing Gaussian mixture model files (docs/cli.md, Files):
//! JSON when the path ends in `.json`, CBOR when it ends in `.cbor`.

use std::path::Path;

use gmm_em::GaussianMixture;

use crate::CliError;
use crate::output::write_atomic;

/// The two encodings of a model file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Json,
    Cbor,
}

fn encoding(path: &Path) -> Result<Encoding, CliError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("json") => Ok(Encoding::Json),
        Some(e) if e.eq_ignore_ascii_case("cbor") => Ok(Encoding::Cbor),
        _ => Err(CliError::input(format!(
            "{}: a model file must end in .json or .cbor",
            path.display()
        ))),
    }
}

/// Reads and validates a model file; returns the mixture and its column names
/// (when the file has them). A missing file, a malformed file or a model that
/// fails validation is a [`CliError::Input`] naming the file.
pub fn read_gmm(path: &Path) -> Result<(GaussianMixture, Option<Vec<String>>), CliError> {
    let enc = encoding(path)?;
    let bytes = std::fs::read(path)
        .map_err(|e| CliError::input(format!("cannot read {}: {e}", path.display())))?;
    let parsed = match enc {
        Encoding::Json => {
            let text = std::str::from_utf8(&bytes)
                .map_err(|e| CliError::input(format!("{}: not UTF-8 text: {e}", path.display())))?;
            gmm_em::from_json(text)
        }
        Encoding::Cbor => gmm_em::from_cbor(&bytes),
    }
    .map_err(|e| CliError::input(format!("{}: {e}", path.display())))?;
    Ok((parsed.model, parsed.columns))
}

/// Writes a model file atomically (JSON or CBOR by the extension of `path`).
pub fn write_gmm(
    path: &Path,
    model: &GaussianMixture,
    columns: Option<&[String]>,
) -> Result<(), CliError> {
    let enc = encoding(path)?;
    let bytes = match enc {
        Encoding::Json => gmm_em::to_json(model, columns).map(String::into_bytes),
        Encoding::Cbor => gmm_em::to_cbor(model, columns),
    }
    .map_err(|e| CliError::other(format!("cannot encode {}: {e}", path.display())))?;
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
            write_gmm(&p, &m, Some(&cols)).unwrap();
            let (back, c) = read_gmm(&p).unwrap();
            assert_eq!(back.means(), m.means());
            assert_eq!(c, Some(cols.clone()));
        }
        assert!(matches!(
            read_gmm(&dir.join("m.txt")),
            Err(CliError::Input(_))
        ));
        assert!(matches!(
            read_gmm(&dir.join("missing.json")),
            Err(CliError::Input(_))
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
