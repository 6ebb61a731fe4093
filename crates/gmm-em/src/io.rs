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

/// A mixture serialises as the model file schema (`{"format": "gmm",
/// "version": 1, "weights", "means", "covariances"}`, no column names), so a
/// mixture inside another serialised structure keeps gmm-em's own schema.
impl Serialize for GaussianMixture {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        to_raw(self, None)
            .map_err(serde::ser::Error::custom)?
            .serialize(serializer)
    }
}

/// Reading checks the format, the version and every parameter as
/// [`GaussianMixture::new`] does; column names, if present, are dropped.
impl<'de> Deserialize<'de> for GaussianMixture {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let raw = RawModel::deserialize(deserializer)?;
        from_raw(raw)
            .map(|file| file.model)
            .map_err(serde::de::Error::custom)
    }
}

/// Serialises a model (and optional column names, one per dimension) as JSON.
///
/// Numbers are written in the shortest form that reads back to the same `f64`.
pub fn to_json(model: &GaussianMixture, columns: Option<&[String]>) -> Result<String, GmmError> {
    let raw = to_raw(model, columns)?;
    serde_json::to_string_pretty(&raw).map_err(|e| GmmError::Format(format!("JSON: {e}")))
}

/// Reads and validates a JSON model (see [`GaussianMixture::new`] for the checks).
///
/// A leading UTF-8 byte order mark is accepted and skipped; anything but
/// whitespace after the model's closing brace is an error.
pub fn from_json(text: &str) -> Result<ModelFile, GmmError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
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

/// Reads and validates a CBOR model. Truncated or malformed input, and any
/// byte after the model's one top-level value, is an error that says so in
/// words (with the byte offset where known). A byte order mark is not CBOR
/// and is rejected like any other malformed start.
pub fn from_cbor(bytes: &[u8]) -> Result<ModelFile, GmmError> {
    let mut rest = bytes;
    let raw: RawModel = ciborium::from_reader(&mut rest).map_err(cbor_error)?;
    if !rest.is_empty() {
        return Err(GmmError::Format(format!(
            "CBOR: {} byte(s) after the end of the model (at byte {}): not one model",
            rest.len(),
            bytes.len() - rest.len()
        )));
    }
    from_raw(raw)
}

fn cbor_error(e: ciborium::de::Error<std::io::Error>) -> GmmError {
    use ciborium::de::Error;
    GmmError::Format(match e {
        Error::Io(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            "CBOR: the data ends in the middle of the model (truncated file)".into()
        }
        Error::Io(io) => format!("CBOR: cannot read the data: {io}"),
        Error::Syntax(at) => format!("CBOR: malformed data at byte {at}"),
        Error::Semantic(Some(at), m) => format!("CBOR: at byte {at}: {m}"),
        Error::Semantic(None, m) => format!("CBOR: {m}"),
        Error::RecursionLimitExceeded => "CBOR: values nested too deeply".into(),
    })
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
    fn a_mixture_inside_another_structure_keeps_the_schema_and_is_checked() {
        #[derive(Serialize, Deserialize)]
        struct Outer {
            name: String,
            gmm: GaussianMixture,
        }
        let m = sample();
        let text = serde_json::to_string(&Outer {
            name: "x".into(),
            gmm: m.clone(),
        })
        .unwrap();
        assert!(text.contains(r#""gmm":{"format":"gmm","version":1,"weights":[0.25,0.75]"#));
        let back: Outer = serde_json::from_str(&text).unwrap();
        assert!(same(&m, &back.gmm));
        let mut bytes = Vec::new();
        ciborium::into_writer(
            &Outer {
                name: "y".into(),
                gmm: m.clone(),
            },
            &mut bytes,
        )
        .unwrap();
        let back: Outer = ciborium::from_reader(bytes.as_slice()).unwrap();
        assert!(same(&m, &back.gmm));
        let bad = text.replace("[0.25,0.75]", "[0.25,0.7]");
        let e = serde_json::from_str::<Outer>(&bad)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("weights sum"), "{e}");
    }

    #[test]
    fn truncated_cbor_is_an_error_in_words() {
        let bytes = to_cbor(&sample(), None).unwrap();
        for n in 0..bytes.len() {
            let e = from_cbor(&bytes[..n]).unwrap_err().to_string();
            assert!(
                !e.contains("Io(") && !e.contains("kind:"),
                "prefix of {n} bytes: {e}"
            );
        }
        let e = from_cbor(&bytes[..bytes.len() / 2])
            .unwrap_err()
            .to_string();
        assert!(e.contains("truncated"), "{e}");
    }

    #[test]
    fn trailing_bytes_are_rejected_in_both_encodings() {
        let m = sample();
        let mut cbor = to_cbor(&m, None).unwrap();
        assert!(from_cbor(&cbor).is_ok());
        cbor.push(0x00);
        let e = from_cbor(&cbor).unwrap_err().to_string();
        assert!(e.contains("1 byte(s) after the end"), "{e}");
        let json = to_json(&m, None).unwrap();
        assert!(
            from_json(&format!("{json}\n  \n")).is_ok(),
            "trailing whitespace is fine"
        );
        let e = from_json(&format!("{json}x")).unwrap_err().to_string();
        assert!(e.contains("trailing"), "{e}");
        assert!(from_json(&format!("{json}{json}")).is_err());
    }

    #[test]
    fn byte_order_mark_accepted_in_json_rejected_in_cbor() {
        let m = sample();
        let json = to_json(&m, None).unwrap();
        let back = from_json(&format!("\u{feff}{json}")).unwrap();
        assert!(same(&m, &back.model));
        let mut cbor = vec![0xef, 0xbb, 0xbf];
        cbor.extend(to_cbor(&m, None).unwrap());
        let e = from_cbor(&cbor).unwrap_err().to_string();
        assert!(e.starts_with("invalid model file: CBOR:"), "{e}");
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
