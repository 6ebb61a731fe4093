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

use serde::de::{self, DeserializeOwned, DeserializeSeed, Deserializer, Visitor};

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

/// A number as written in messages: the shorter of its plain and exponent
/// forms, both of which read back to the same `f64` (`0.5`, `1e308` rather
/// than three hundred digits).
pub fn show(v: f64) -> String {
    let plain = format!("{v}");
    let exp = format!("{v:e}");
    if plain.len() > exp.len() + 4 {
        exp
    } else {
        plain
    }
}

/// Most characters of user text echoed in a message.
pub const MAX_ECHO: usize = 60;

/// User text as echoed in a message: whole when at most [`MAX_ECHO`]
/// characters, else its start and how long it is
/// (`1111...1111 (100000 characters)`), so that one bad value cannot make
/// an error line of any length.
pub fn shorten(text: &str) -> String {
    let n = text.chars().count();
    if n <= MAX_ECHO {
        return text.to_string();
    }
    let head: String = text.chars().take(MAX_ECHO).collect();
    format!("{head}... ({n} characters)")
}

/// The start of every reading error: the file is not a model at all.
pub(crate) const NOT_A_MODEL: &str = "not a stiffness model file";

fn bad(message: String) -> LearnError {
    LearnError::ModelFile(message)
}

/// A model file's contents as a generic tree, before it becomes a model:
/// the same tree for both encodings ([`Checked`] builds it), so that both
/// are read by one set of rules.
pub(crate) struct Tree(serde_json::Value);

/// Where a value sits in the tree, for messages: `grid_t[1]`,
/// `settings.gmm.components`. Built on the stack while decoding, written out
/// only for an error.
#[derive(Clone, Copy)]
enum Place<'a> {
    Root,
    Key(&'a Place<'a>, &'a str),
    Index(&'a Place<'a>, usize),
}

impl fmt::Display for Place<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Root => f.write_str("the top level"),
            Place::Key(Place::Root, k) => f.write_str(k),
            Place::Key(p, k) => write!(f, "{p}.{k}"),
            Place::Index(p, i) => write!(f, "{p}[{i}]"),
        }
    }
}

/// Decodes any value of either encoding into the tree, refusing what no
/// model holds, with the place named: a key that appears twice in a map, a
/// number that is NaN or infinite, an integer beyond 64 bits, a map key
/// that is not text, a byte string. Integers stay integers (a float field
/// accepts them as exact values, in both encodings alike).
struct Checked<'a>(Place<'a>);

/// The whole tree of a file ([`Checked`] from the top level).
struct Root(serde_json::Value);

impl<'de> de::Deserialize<'de> for Root {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Checked(Place::Root).deserialize(d).map(Root)
    }
}

impl<'de> DeserializeSeed<'de> for Checked<'_> {
    type Value = serde_json::Value;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Checked<'_> {
    type Value = serde_json::Value;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a value of a model file at {}", self.0)
    }

    fn visit_bool<E: de::Error>(self, v: bool) -> Result<Self::Value, E> {
        Ok(v.into())
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
        Ok(v.into())
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
        Ok(v.into())
    }

    fn visit_i128<E: de::Error>(self, v: i128) -> Result<Self::Value, E> {
        match (i64::try_from(v), u64::try_from(v)) {
            (Ok(i), _) => Ok(i.into()),
            (_, Ok(u)) => Ok(u.into()),
            _ => Err(E::custom(format!(
                "{}: the integer {v} is beyond 64 bits",
                self.0
            ))),
        }
    }

    fn visit_u128<E: de::Error>(self, v: u128) -> Result<Self::Value, E> {
        match u64::try_from(v) {
            Ok(u) => Ok(u.into()),
            Err(_) => Err(E::custom(format!(
                "{}: the integer {v} is beyond 64 bits",
                self.0
            ))),
        }
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
        serde_json::Number::from_f64(v)
            .map(serde_json::Value::Number)
            .ok_or_else(|| E::custom(format!("{}: {v} where a finite number is needed", self.0)))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
        Ok(v.into())
    }

    fn visit_string<E: de::Error>(self, v: String) -> Result<Self::Value, E> {
        Ok(v.into())
    }

    fn visit_bytes<E: de::Error>(self, _: &[u8]) -> Result<Self::Value, E> {
        Err(E::custom(format!(
            "{}: a byte string, which no model field holds",
            self.0
        )))
    }

    fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
        Ok(serde_json::Value::Null)
    }

    fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
        Ok(serde_json::Value::Null)
    }

    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }

    fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        // Not trusting the size hint: a crafted length must not allocate.
        let mut out = Vec::new();
        while let Some(v) = seq.next_element_seed(Checked(Place::Index(&self.0, out.len())))? {
            out.push(v);
        }
        Ok(serde_json::Value::Array(out))
    }

    fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut out = serde_json::Map::new();
        while let Some(key) = map.next_key::<String>()? {
            let value = map.next_value_seed(Checked(Place::Key(&self.0, &key)))?;
            if out.contains_key(&key) {
                return Err(de::Error::custom(format!(
                    "{}: the key appears twice",
                    Place::Key(&self.0, &key)
                )));
            }
            out.insert(key, value);
        }
        Ok(serde_json::Value::Object(out))
    }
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
            let Root(v) = ciborium::from_reader(&mut rest)
                .map_err(|e| bad(format!("{NOT_A_MODEL}: CBOR: {}", cbor_error(&e))))?;
            if !rest.is_empty() {
                return Err(bad(format!(
                    "{NOT_A_MODEL}: {} byte(s) after the end of the model (at byte {}): not one model",
                    rest.len(),
                    bytes.len() - rest.len()
                )));
            }
            Ok(Tree(v))
        }
        Some(ModelFormat::Json) => {
            let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
            let Root(v) = serde_json::from_slice(text)
                .map_err(|e| bad(format!("{NOT_A_MODEL}: JSON: {e}")))?;
            Ok(Tree(v))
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
        match &self.0 {
            serde_json::Value::Object(map) => map.get(name).map(|v| match v {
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
        let kind = json_kind(&self.0);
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

    /// The tree as a value of type `T`: exact lengths (a fixed-size array
    /// refuses extra elements), integers accepted in float fields; errors
    /// name the field that did not fit.
    pub(crate) fn into_value<T: DeserializeOwned>(self) -> Result<T, LearnError> {
        serde_path_to_error::deserialize(self.0).map_err(|e| {
            let place = e.path().to_string();
            let inner = e.into_inner();
            if place.is_empty() || place == "." {
                bad(format!("malformed contents: {inner}"))
            } else {
                bad(format!("malformed contents: {place}: {inner}"))
            }
        })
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
