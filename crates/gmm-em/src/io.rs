//! The model file schema of docs/cli.md (`{"format":"gmm","version":1,...}`),
//! in JSON and CBOR, on strings and bytes (no file I/O here).

use faer::Mat;
use serde::{Deserialize, Serialize};

use crate::{GaussianMixture, GmmError};

/// The `format` name written into every model file.
pub const FORMAT_NAME: &str = "gmm";
/// The schema version written and accepted.
pub const FORMAT_VERSION: u64 = 1;

/// A model read from a file, with its optional column names.
#[derive(Debug, Clone)]
pub struct ModelFile {
    /// The validated mixture.
    pub model: GaussianMixture,
    /// Column names (one per dimension), when the file has them.
    pub columns: Option<Vec<String>>,
}

#[derive(Debug, Serialize, Deserialize)]
struct RawModel {
    format: String,
    version: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    columns: Option<Vec<String>>,
    weights: Vec<f64>,
    means: Vec<Vec<f64>>,
    covariances: Vec<Vec<Vec<f64>>>,
}

fn to_raw(model: &GaussianMixture, columns: Option<&[String]>) -> Result<RawModel, GmmError> {
    let d = model.dim();
    if let Some(c) = columns
        && c.len() != d
    {
        return Err(GmmError::DimensionMismatch {
            what: "number of column names".into(),
            expected: d,
            got: c.len(),
        });
    }
    let covariances = model
        .covariances()
        .iter()
        .map(|c| {
            (0..d)
                .map(|i| (0..d).map(|j| c[(i, j)]).collect())
                .collect()
        })
        .collect();
    Ok(RawModel {
        format: FORMAT_NAME.into(),
        version: FORMAT_VERSION,
        columns: columns.map(<[String]>::to_vec),
        weights: model.weights().to_vec(),
        means: model.means().to_vec(),
        covariances,
    })
}

fn from_raw(raw: RawModel) -> Result<ModelFile, GmmError> {
    if raw.format != FORMAT_NAME {
        return Err(GmmError::Format(format!(
            "format is \"{}\", expected \"{FORMAT_NAME}\"",
            raw.format
        )));
    }
    if raw.version != FORMAT_VERSION {
        return Err(GmmError::Format(format!(
            "version {} is not supported (this build reads version {FORMAT_VERSION})",
            raw.version
        )));
    }
    let d = raw.means.first().map_or(0, Vec::len);
    let mut covs = Vec::with_capacity(raw.covariances.len());
    for (k, c) in raw.covariances.iter().enumerate() {
        if c.len() != d {
            return Err(GmmError::DimensionMismatch {
                what: format!("rows of covariances[{k}]"),
                expected: d,
                got: c.len(),
            });
        }
        for (i, row) in c.iter().enumerate() {
            if row.len() != d {
                return Err(GmmError::DimensionMismatch {
                    what: format!("length of covariances[{k}][{i}]"),
                    expected: d,
                    got: row.len(),
                });
            }
        }
        covs.push(Mat::from_fn(d, d, |i, j| c[i][j]));
    }
    let model = GaussianMixture::new(raw.weights, raw.means, covs)?;
    if let Some(c) = &raw.columns
        && c.len() != model.dim()
    {
        return Err(GmmError::DimensionMismatch {
            what: "number of column names".into(),
            expected: model.dim(),
            got: c.len(),
        });
    }
    Ok(ModelFile {
        model,
        columns: raw.columns,
    })
}

/// Serialises a model (and optional column names, one per dimension) as JSON.
///
/// Numbers are written in the shortest form that reads back to the same `f64`.
pub fn to_json(model: &GaussianMixture, columns: Option<&[String]>) -> Result<String, GmmError> {
    let raw = to_raw(model, columns)?;
    serde_json::to_string_pretty(&raw).map_err(|e| GmmError::Format(format!("JSON: {e}")))
}

/// Reads and validates a JSON model (see [`GaussianMixture::new`] for the checks).
pub fn from_json(text: &str) -> Result<ModelFile, GmmError> {
    let raw: RawModel =
        serde_json::from_str(text).map_err(|e| GmmError::Format(format!("JSON: {e}")))?;
    from_raw(raw)
}

/// Serialises a model (and optional column names) as CBOR, same schema as JSON.
pub fn to_cbor(model: &GaussianMixture, columns: Option<&[String]>) -> Result<Vec<u8>, GmmError> {
    let raw = to_raw(model, columns)?;
    let mut out = Vec::new();
    ciborium::into_writer(&raw, &mut out).map_err(|e| GmmError::Format(format!("CBOR: {e}")))?;
    Ok(out)
}

/// Reads and validates a CBOR model. Truncated or malformed input is an error.
pub fn from_cbor(bytes: &[u8]) -> Result<ModelFile, GmmError> {
    let raw: RawModel =
        ciborium::from_reader(bytes).map_err(|e| GmmError::Format(format!("CBOR: {e}")))?;
    from_raw(raw)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> GaussianMixture {
        GaussianMixture::new(
            vec![0.25, 0.75],
            vec![vec![0.1, -2.0], vec![1.0 / 3.0, 1e-300]],
            vec![
                faer::mat![[1.0, 0.2], [0.2, 2.0]],
                faer::mat![[1e-8, 0.0], [0.0, 1e8]],
            ],
        )
        .unwrap()
    }

    fn same(a: &GaussianMixture, b: &GaussianMixture) -> bool {
        a.weights() == b.weights()
            && a.means() == b.means()
            && a.covariances()
                .iter()
                .zip(b.covariances())
                .all(|(x, y)| x == y)
    }

    #[test]
    fn json_and_cbor_round_trip_exactly() {
        let m = sample();
        let cols = vec!["t".to_string(), "s".to_string()];
        let j = from_json(&to_json(&m, Some(&cols)).unwrap()).unwrap();
        assert!(same(&m, &j.model));
        assert_eq!(j.columns.as_deref(), Some(cols.as_slice()));
        let c = from_cbor(&to_cbor(&m, None).unwrap()).unwrap();
        assert!(same(&m, &c.model));
        assert!(c.columns.is_none());
    }

    #[test]
    fn truncated_cbor_is_an_error() {
        let bytes = to_cbor(&sample(), None).unwrap();
        for n in 0..bytes.len() {
            assert!(from_cbor(&bytes[..n]).is_err(), "prefix of {n} bytes");
        }
    }

    #[test]
    fn wrong_format_version_and_shapes_are_errors() {
        let ok = r#"{"format":"gmm","version":1,"weights":[1],"means":[[0,0]],"covariances":[[[1,0],[0,1]]]}"#;
        assert!(from_json(ok).is_ok());
        for bad in [
            ok.replace("\"gmm\"", "\"hmm\""),
            ok.replace("\"version\":1", "\"version\":2"),
            ok.replace("[[1,0],[0,1]]", "[[1,0],[0]]"),
            ok.replace("[[1,0],[0,1]]", "[[1,0]]"),
            ok.replace("[[0,0]]", "[[0,0,0]]"),
            ok.replace("[1]", "[0.9]"),
            ok.replace("[[1,0],[0,1]]", "[[1,2],[2,1]]"),
            ok.replace("\"weights\"", "\"columns\":[\"a\"],\"weights\""),
            ok.replace("\"weights\":[1],", ""),
        ] {
            assert!(from_json(&bad).is_err(), "{bad}");
        }
    }
}
