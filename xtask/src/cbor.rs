//! CBOR model files read into the JSON data model, as the Python checker's
//! minimal decoder does: typed float arrays (RFC 8746 tags 81, 82, 85, 86)
//! become arrays of numbers, other tags are dropped, trailing bytes are an
//! error.

use ciborium::value::Value as Cbor;
use serde_json::{Map, Number, Value};

/// Decodes exactly one CBOR item from `bytes` into a JSON value.
pub fn decode(bytes: &[u8]) -> Result<Value, String> {
    let mut cursor = std::io::Cursor::new(bytes);
    let v: Cbor = ciborium::from_reader(&mut cursor).map_err(|e| format!("bad CBOR: {e}"))?;
    let used = usize::try_from(cursor.position()).unwrap_or(usize::MAX);
    if used != bytes.len() {
        return Err(format!(
            "trailing bytes after CBOR item (item ends at byte {used} of {})",
            bytes.len()
        ));
    }
    to_json(v)
}

fn number(x: f64) -> Value {
    // Non-finite floats have no JSON form; they make every later numeric check fail.
    Number::from_f64(x).map_or(Value::Null, Value::Number)
}

fn to_json(v: Cbor) -> Result<Value, String> {
    Ok(match v {
        Cbor::Integer(i) => {
            let i = i128::from(i);
            if let Ok(s) = i64::try_from(i) {
                Value::from(s)
            } else if let Ok(u) = u64::try_from(i) {
                Value::from(u)
            } else {
                number(i as f64)
            }
        }
        Cbor::Float(x) => number(x),
        Cbor::Bool(b) => Value::Bool(b),
        Cbor::Null => Value::Null,
        Cbor::Text(s) => Value::String(s),
        Cbor::Bytes(_) => Value::Null,
        Cbor::Array(a) => Value::Array(a.into_iter().map(to_json).collect::<Result<_, _>>()?),
        Cbor::Map(m) => {
            let mut out = Map::new();
            for (k, v) in m {
                let key = match to_json(k)? {
                    Value::String(s) => s,
                    other => other.to_string(),
                };
                out.insert(key, to_json(v)?);
            }
            Value::Object(out)
        }
        Cbor::Tag(tag, inner) => match (tag, *inner) {
            (81 | 82 | 85 | 86, Cbor::Bytes(b)) => typed_array(tag, &b)?,
            (_, inner) => to_json(inner)?,
        },
        other => return Err(format!("unsupported CBOR value {other:?}")),
    })
}

fn typed_array(tag: u64, b: &[u8]) -> Result<Value, String> {
    let width = if tag == 81 || tag == 85 { 4 } else { 8 };
    if !b.len().is_multiple_of(width) {
        return Err(format!(
            "typed array (tag {tag}) of {} bytes is not a multiple of {width}",
            b.len()
        ));
    }
    let big = tag < 85;
    let vals = b
        .chunks_exact(width)
        .map(|c| {
            let x = if width == 4 {
                let mut a = [0u8; 4];
                a.copy_from_slice(c);
                f64::from(if big {
                    f32::from_be_bytes(a)
                } else {
                    f32::from_le_bytes(a)
                })
            } else {
                let mut a = [0u8; 8];
                a.copy_from_slice(c);
                if big {
                    f64::from_be_bytes(a)
                } else {
                    f64::from_le_bytes(a)
                }
            };
            number(x)
        })
        .collect();
    Ok(Value::Array(vals))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_a_map_and_rejects_trailing_bytes() {
        let v = serde_json::json!({"format": "gmm", "version": 1, "w": [0.5, 0.25]});
        let mut bytes = Vec::new();
        ciborium::into_writer(&v, &mut bytes).unwrap();
        assert_eq!(decode(&bytes).unwrap(), v);
        bytes.push(0);
        assert!(decode(&bytes).unwrap_err().contains("trailing"));
        assert!(decode(&bytes[..3]).is_err());
    }

    #[test]
    fn typed_float_array() {
        // tag 86 (little-endian f64) around 16 bytes: [1.5, -2.0]
        let mut bytes = vec![0xd8, 86, 0x50];
        bytes.extend_from_slice(&1.5f64.to_le_bytes());
        bytes.extend_from_slice(&(-2.0f64).to_le_bytes());
        assert_eq!(decode(&bytes).unwrap(), serde_json::json!([1.5, -2.0]));
    }
}
