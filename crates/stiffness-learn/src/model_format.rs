//! The two encodings of a model file (CBOR and JSON), told apart by content,
//! and the reading of either into a generic tree with errors in words.
//!
//! Both encodings hold the same map of fields. Reading goes in two steps: the
//! bytes become a generic value (CBOR or JSON tree), whose shape (a map with
//! `format` and `version`) is checked first; then the tree becomes a
//! [`Model`](crate::Model). Trailing bytes after the map are rejected in both
//! encodings; a UTF-8 byte order mark is accepted before JSON (and is not
//! CBOR, where no map starts with it).

use std::fmt;
use std::str::FromStr;

use serde::de::DeserializeOwned;

use crate::LearnError;

/// Encoding of a model file: `learn --model-format cbor|json`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ModelFormat {
    /// Binary CBOR (RFC 8949), `model.cbor` (the default).
    #[default]
    Cbor,
    /// JSON text, `model.json`.
    Json,
}

impl ModelFormat {
    /// Both formats, in the order of their names.
    pub const ALL: [ModelFormat; 2] = [ModelFormat::Cbor, ModelFormat::Json];

    /// Name on the command line and in summaries: `cbor` or `json`.
    pub fn name(self) -> &'static str {
        match self {
            ModelFormat::Cbor => "cbor",
            ModelFormat::Json => "json",
        }
    }

    /// The file name `learn` writes: `model.cbor` or `model.json`.
    pub fn file_name(self) -> &'static str {
        match self {
            ModelFormat::Cbor => "model.cbor",
            ModelFormat::Json => "model.json",
        }
    }

    /// The encoding of `bytes`, by content: a CBOR map (first byte of major
    /// type 5, 0xa0 to 0xbf), or `{` after optional whitespace and an
    /// optional UTF-8 byte order mark for JSON; `None` for anything else.
    pub fn sniff(bytes: &[u8]) -> Option<ModelFormat> {
        match bytes.first() {
            Some(0xa0..=0xbf) => return Some(ModelFormat::Cbor),
            None => return None,
            _ => {}
        }
        let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
        match text.iter().find(|b| !b.is_ascii_whitespace()) {
            Some(b'{') => Some(ModelFormat::Json),
            _ => None,
        }
    }
}

impl fmt::Display for ModelFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ModelFormat {
    type Err = LearnError;

    fn from_str(text: &str) -> Result<Self, LearnError> {
        ModelFormat::ALL
            .into_iter()
            .find(|f| f.name() == text)
            .ok_or_else(|| LearnError::InvalidSetting {
                setting: "model-format",
                reason: format!("unknown model format '{text}' (expected cbor or json)"),
            })
    }
}

/// The start of every reading error: the file is not a model at all.
pub(crate) const NOT_A_MODEL: &str = "not a stiffness model file";

fn bad(message: String) -> LearnError {
    LearnError::ModelFile(message)
}

/// A model file's contents as a generic tree, before it becomes a model.
pub(crate) enum Tree {
    Cbor(ciborium::Value),
    Json(serde_json::Value),
}

/// What a CBOR value is, in words.
fn cbor_kind(v: &ciborium::Value) -> &'static str {
    use ciborium::Value as V;
    match v {
        V::Integer(_) => "an integer",
        V::Bytes(_) => "a byte string",
        V::Float(_) => "a number",
        V::Text(_) => "a text string",
        V::Bool(_) => "a boolean",
        V::Null => "null",
        V::Tag(..) => "a tagged value",
        V::Array(_) => "an array",
        V::Map(_) => "a map",
        _ => "an unknown value",
    }
}

/// What a JSON value is, in words.
fn json_kind(v: &serde_json::Value) -> &'static str {
    use serde_json::Value as V;
    match v {
        V::Null => "null",
        V::Bool(_) => "a boolean",
        V::Number(_) => "a number",
        V::String(_) => "a text string",
        V::Array(_) => "an array",
        V::Object(_) => "a map",
    }
}

/// Words for a CBOR decoding error (never a serde debug string).
fn cbor_error(e: &ciborium::de::Error<std::io::Error>) -> String {
    use ciborium::de::Error as E;
    match e {
        E::Io(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            "the file ends early (truncated?)".into()
        }
        E::Io(io) => format!("cannot read the data: {io}"),
        E::Syntax(at) => format!("malformed CBOR at byte {at}"),
        E::Semantic(Some(at), m) => format!("at byte {at}: {m}"),
        E::Semantic(None, m) => m.clone(),
        E::RecursionLimitExceeded => "values nested too deeply".into(),
    }
}

/// Decodes the bytes of a model file (either encoding, told by
/// [`ModelFormat::sniff`]) into a tree whose top level is a map.
pub(crate) fn read_tree(bytes: &[u8]) -> Result<Tree, LearnError> {
    match ModelFormat::sniff(bytes) {
        Some(ModelFormat::Cbor) => {
            let mut rest = bytes;
            let v: ciborium::Value = ciborium::from_reader(&mut rest)
                .map_err(|e| bad(format!("{NOT_A_MODEL}: CBOR: {}", cbor_error(&e))))?;
            if !rest.is_empty() {
                return Err(bad(format!(
                    "{NOT_A_MODEL}: {} byte(s) after the end of the model (at byte {}): not one model",
                    rest.len(),
                    bytes.len() - rest.len()
                )));
            }
            Ok(Tree::Cbor(v))
        }
        Some(ModelFormat::Json) => {
            let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
            let v: serde_json::Value = serde_json::from_slice(text)
                .map_err(|e| bad(format!("{NOT_A_MODEL}: JSON: {e}")))?;
            Ok(Tree::Json(v))
        }
        None if bytes.is_empty() => Err(bad(format!("{NOT_A_MODEL}: the file is empty"))),
        None => {
            // Say what it is when it is some other JSON or CBOR value.
            let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
            if let Ok(v) = serde_json::from_slice::<serde_json::Value>(text) {
                return Err(bad(format!(
                    "{NOT_A_MODEL}: expected a map of fields, found {} (JSON)",
                    json_kind(&v)
                )));
            }
            let mut rest = bytes;
            match ciborium::from_reader::<ciborium::Value, _>(&mut rest) {
                Ok(v) => Err(bad(format!(
                    "{NOT_A_MODEL}: expected a map of fields, found {}",
                    cbor_kind(&v)
                ))),
                Err(_) => Err(bad(format!(
                    "{NOT_A_MODEL}: neither a CBOR map nor a JSON object"
                ))),
            }
        }
    }
}

/// A field of the top-level map: a text value or an unsigned integer.
enum Field<'a> {
    Text(&'a str),
    Unsigned(u64),
    Other(&'static str),
}

impl Tree {
    fn field(&self, name: &str) -> Option<Field<'_>> {
        match self {
            Tree::Cbor(ciborium::Value::Map(entries)) => entries
                .iter()
                .find(|(k, _)| k.as_text() == Some(name))
                .map(|(_, v)| match v {
                    ciborium::Value::Text(t) => Field::Text(t),
                    ciborium::Value::Integer(i) => u64::try_from(*i)
                        .map_or(Field::Other("a negative integer"), Field::Unsigned),
                    other => Field::Other(cbor_kind(other)),
                }),
            Tree::Json(serde_json::Value::Object(map)) => map.get(name).map(|v| match v {
                serde_json::Value::String(t) => Field::Text(t),
                serde_json::Value::Number(n) => n.as_u64().map_or(
                    Field::Other("a number that is not a whole count"),
                    Field::Unsigned,
                ),
                other => Field::Other(json_kind(other)),
            }),
            _ => None,
        }
    }

    /// Checks that the top level is a map with `format` equal to `format` and
    /// a `version` number; returns the version.
    pub(crate) fn header(&self, format: &str) -> Result<u64, LearnError> {
        let kind = match self {
            Tree::Cbor(v) => cbor_kind(v),
            Tree::Json(v) => json_kind(v),
        };
        if kind != "a map" {
            return Err(bad(format!(
                "{NOT_A_MODEL}: expected a map of fields, found {kind}"
            )));
        }
        match self.field("format") {
            Some(Field::Text(f)) if f == format => {}
            Some(Field::Text(f)) => {
                let hint = if f == "gmm" {
                    " (a Gaussian mixture file: give the model.cbor or model.json that learn wrote)"
                } else {
                    ""
                };
                return Err(bad(format!(
                    "{NOT_A_MODEL}: its format is '{f}', expected '{format}'{hint}"
                )));
            }
            Some(Field::Unsigned(_)) => {
                return Err(bad(format!(
                    "{NOT_A_MODEL}: its format is a number, expected the text '{format}'"
                )));
            }
            Some(Field::Other(k)) => {
                return Err(bad(format!(
                    "{NOT_A_MODEL}: its format is {k}, expected the text '{format}'"
                )));
            }
            None => {
                return Err(bad(format!(
                    "{NOT_A_MODEL}: it has no 'format' field (expected '{format}')"
                )));
            }
        }
        match self.field("version") {
            Some(Field::Unsigned(v)) => Ok(v),
            Some(Field::Text(_)) => {
                Err(bad("the model's version is text, expected a number".into()))
            }
            Some(Field::Other(k)) => Err(bad(format!(
                "the model's version is {k}, expected a number"
            ))),
            None => Err(bad("the model has no 'version' field".into())),
        }
    }

    /// The tree as a value of type `T`; errors name what did not fit.
    pub(crate) fn into_value<T: DeserializeOwned>(self) -> Result<T, LearnError> {
        match self {
            Tree::Cbor(v) => v.deserialized().map_err(|e| {
                let ciborium::value::Error::Custom(m) = e;
                bad(format!("malformed contents: {m}"))
            }),
            Tree::Json(v) => {
                serde_json::from_value(v).map_err(|e| bad(format!("malformed contents: {e}")))
            }
        }
    }
}

/// The bytes of `value` in `format` (JSON compact, UTF-8, no byte order mark).
pub(crate) fn encode<T: serde::Serialize>(
    value: &T,
    format: ModelFormat,
) -> Result<Vec<u8>, LearnError> {
    match format {
        ModelFormat::Cbor => {
            let mut out = Vec::new();
            ciborium::into_writer(value, &mut out)
                .map_err(|e| bad(format!("cannot encode as CBOR: {e}")))?;
            Ok(out)
        }
        ModelFormat::Json => {
            serde_json::to_vec(value).map_err(|e| bad(format!("cannot encode as JSON: {e}")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sniffs_by_content() {
        assert_eq!(ModelFormat::sniff(&[0xa2, 0x01]), Some(ModelFormat::Cbor));
        assert_eq!(ModelFormat::sniff(&[0xbf]), Some(ModelFormat::Cbor));
        assert_eq!(
            ModelFormat::sniff(b"  \n{\"a\": 1}"),
            Some(ModelFormat::Json)
        );
        assert_eq!(
            ModelFormat::sniff(b"\xef\xbb\xbf{}"),
            Some(ModelFormat::Json)
        );
        assert_eq!(ModelFormat::sniff(b"[1]"), None);
        assert_eq!(ModelFormat::sniff(b""), None);
        assert_eq!(ModelFormat::sniff(&[0x80]), None, "a CBOR array");
    }

    #[test]
    fn names_parse_back() {
        for f in ModelFormat::ALL {
            assert_eq!(f.to_string().parse::<ModelFormat>().unwrap(), f);
        }
        assert_eq!(ModelFormat::Json.file_name(), "model.json");
        assert!("yaml".parse::<ModelFormat>().is_err());
    }

    fn message(bytes: &[u8]) -> String {
        match read_tree(bytes).and_then(|t| t.header("stiffness-model")) {
            Ok(_) => String::new(),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn errors_are_words() {
        // A CBOR text string "hi".
        let m = message(&[0x62, b'h', b'i']);
        assert!(
            m.contains("expected a map of fields, found a text string"),
            "{m}"
        );
        // A truncated CBOR map.
        let mut cbor = Vec::new();
        ciborium::into_writer(&serde_json::json!({"format": "x", "version": 2}), &mut cbor)
            .unwrap();
        let m = message(&cbor[..cbor.len() - 2]);
        assert!(m.contains("the file ends early (truncated?)"), "{m}");
        let m = message(&cbor);
        assert!(m.contains("its format is 'x'"), "{m}");
        cbor.push(0);
        let m = message(&cbor);
        assert!(m.contains("1 byte(s) after the end"), "{m}");
        let m = message(b"{\"format\": \"gmm\", \"version\": 1}");
        assert!(m.contains("a Gaussian mixture file"), "{m}");
        let m = message(b"{\"format\": NaN}");
        assert!(
            m.starts_with("model file: not a stiffness model file: JSON:"),
            "{m}"
        );
        let m = message(b"{\"format\": \"stiffness-model\"}");
        assert!(m.contains("no 'version'"), "{m}");
        let m = message(b"{\"format\": \"stiffness-model\", \"version\": 2} x");
        assert!(m.contains("trailing"), "{m}");
        assert!(message(b"").contains("empty"));
        assert!(message(b"hello").contains("neither a CBOR map nor a JSON object"));
        for m in [message(&[0x62, b'h', b'i']), message(&cbor)] {
            assert!(!m.contains("Semantic") && !m.contains("Io(") && !m.contains("Custom"));
        }
    }
}
