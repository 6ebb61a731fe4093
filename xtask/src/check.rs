//! Comparisons of expect.json specs against produced values (the semantics of
//! `check_contract.py`: `eq`, `type`, `ge`, `le`, `close` with atol trees).

use serde_json::Value;

/// A failed check: the reason, ready to print after `FAIL name: `.
pub type Fail = String;

/// A JSON value as a number (not a bool), like the checker's `is_num`.
pub fn as_num(v: &Value) -> Option<f64> {
    v.as_f64()
}

/// `%.17g`-like text for a number in messages.
pub fn fmt(x: f64) -> String {
    format!("{x:e}")
}

fn short(v: &Value, n: usize) -> String {
    let s = v.to_string();
    s.chars().take(n).collect()
}

/// The atol that applies at position `idx` of a value: walks the tree down
/// while it is an array; a scalar at any depth applies to everything below.
pub fn atol_at(tree: &Value, idx: &[usize]) -> Result<f64, Fail> {
    let mut t = tree;
    for &i in idx {
        match t {
            Value::Array(a) => {
                t = a
                    .get(i)
                    .ok_or_else(|| format!("expect.json: atol tree has no element {i}"))?;
            }
            _ => break,
        }
    }
    match t {
        Value::Array(_) => Err("expect.json: atol tree deeper than the value".into()),
        v => as_num(v).ok_or_else(|| format!("expect.json: atol {} is not a number", short(v, 40))),
    }
}

struct Bad {
    ratio: f64,
    where_: String,
    e: f64,
    g: f64,
    d: f64,
    tol: f64,
}

/// Elementwise `|got - exp| <= atol + rtol*|exp|` over nested arrays; the
/// failure names the worst element and how many are out.
pub fn compare_close(
    label: &str,
    exp: &Value,
    got: &Value,
    rtol: f64,
    atol: &Value,
) -> Result<(), Fail> {
    let mut bad: Vec<Bad> = Vec::new();
    let mut total = 0usize;
    walk(
        label,
        exp,
        got,
        &mut Vec::new(),
        rtol,
        atol,
        &mut bad,
        &mut total,
    )?;
    if bad.is_empty() {
        return Ok(());
    }
    bad.sort_by(|a, b| b.ratio.total_cmp(&a.ratio));
    let n = bad.len();
    let b = &bad[0];
    Err(format!(
        "{}: expected {}, got {}, |diff| {:.3e} > tol {:.3e} (rtol {rtol} + atol); {n} of {total} elements out of tolerance",
        b.where_,
        fmt(b.e),
        fmt(b.g),
        b.d,
        b.tol
    ))
}

#[allow(clippy::too_many_arguments)]
fn walk(
    label: &str,
    e: &Value,
    g: &Value,
    idx: &mut Vec<usize>,
    rtol: f64,
    atol: &Value,
    bad: &mut Vec<Bad>,
    total: &mut usize,
) -> Result<(), Fail> {
    let where_ = || {
        let mut s = label.to_string();
        for i in idx.iter() {
            s.push_str(&format!("[{i}]"));
        }
        s
    };
    if let Value::Array(ea) = e {
        let Value::Array(ga) = g else {
            return Err(format!(
                "{}: expected an array of {}, got {}",
                where_(),
                ea.len(),
                type_name(g)
            ));
        };
        if ga.len() != ea.len() {
            return Err(format!(
                "{}: expected {} elements, got {}",
                where_(),
                ea.len(),
                ga.len()
            ));
        }
        for (i, (ee, gg)) in ea.iter().zip(ga).enumerate() {
            idx.push(i);
            walk(label, ee, gg, idx, rtol, atol, bad, total)?;
            idx.pop();
        }
        return Ok(());
    }
    let ev = as_num(e).ok_or_else(|| format!("expect.json: {} is not a number", where_()))?;
    let Some(gv) = as_num(g) else {
        return Err(format!(
            "{}: expected a number, got {}",
            where_(),
            short(g, 60)
        ));
    };
    if !gv.is_finite() {
        return Err(format!(
            "{}: expected {}, got non-finite {gv}",
            where_(),
            fmt(ev)
        ));
    }
    *total += 1;
    let tol = atol_at(atol, idx)? + rtol * ev.abs();
    let d = (gv - ev).abs();
    if d > tol || d.is_nan() {
        bad.push(Bad {
            ratio: if tol > 0.0 { d / tol } else { f64::INFINITY },
            where_: where_(),
            e: ev,
            g: gv,
            d,
            tol,
        });
    }
    Ok(())
}

/// The checker's name for a JSON value's type.
pub fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "NoneType",
        Value::Bool(_) => "bool",
        Value::Number(n) if n.is_f64() => "float",
        Value::Number(_) => "int",
        Value::String(_) => "str",
        Value::Array(_) => "list",
        Value::Object(_) => "dict",
    }
}

/// Python-style equality: numbers by value (1 == 1.0), bools only with bools.
pub fn py_eq(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => match (x.as_i64(), y.as_i64()) {
            (Some(i), Some(j)) => i == j,
            _ => x.as_f64() == y.as_f64(),
        },
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| py_eq(p, q))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| py_eq(v, w)))
        }
        _ => a == b,
    }
}

/// Checks one spec (`type`, `eq`, `ge`, `le`, `close`, combinable).
pub fn check_spec(label: &str, spec: &Value, got: &Value) -> Result<(), Fail> {
    let Value::Object(spec) = spec else {
        return Err(format!("expect.json: spec of {label} is not an object"));
    };
    if let Some(t) = spec.get("type") {
        let ok = match t.as_str() {
            Some("number") => as_num(got).is_some_and(f64::is_finite),
            Some("int") => match got {
                Value::Number(n) => {
                    n.is_i64() || n.is_u64() || n.as_f64().is_some_and(|x| x.fract() == 0.0)
                }
                _ => false,
            },
            Some("bool") => got.is_boolean(),
            Some("string") => got.is_string(),
            Some("array") => got.is_array(),
            Some("object") => got.is_object(),
            _ => return Err(format!("expect.json: unknown type {t}")),
        };
        if !ok {
            return Err(format!(
                "{label}: expected a {}, got {}",
                t.as_str().unwrap_or_default(),
                short(got, 80)
            ));
        }
    }
    if let Some(e) = spec.get("eq")
        && !py_eq(got, e)
    {
        return Err(format!("{label}: expected {e}, got {}", short(got, 80)));
    }
    for op in ["ge", "le"] {
        if let Some(lim) = spec.get(op) {
            let lim = as_num(lim)
                .ok_or_else(|| format!("expect.json: {op} of {label} is not a number"))?;
            let Some(g) = as_num(got).filter(|g| g.is_finite()) else {
                return Err(format!(
                    "{label}: expected a finite number, got {}",
                    short(got, 80)
                ));
            };
            let ok = if op == "ge" { g >= lim } else { g <= lim };
            if !ok {
                return Err(format!(
                    "{label}: expected {} {}, got {} (short by {:.3e})",
                    if op == "ge" { ">=" } else { "<=" },
                    fmt(lim),
                    fmt(g),
                    (g - lim).abs()
                ));
            }
        }
    }
    if let Some(c) = spec.get("close") {
        let rtol = spec.get("rtol").and_then(as_num).unwrap_or(0.0);
        let zero = Value::from(0.0);
        let atol = spec.get("atol").unwrap_or(&zero);
        compare_close(label, c, got, rtol, atol)?;
    }
    Ok(())
}

/// Checks every `{field: spec}` against the object `obj`.
pub fn check_fields(label: &str, specs: Option<&Value>, obj: &Value) -> Result<(), Fail> {
    let Value::Object(o) = obj else {
        return Err(format!(
            "{label}: expected a JSON object, got {}",
            type_name(obj)
        ));
    };
    let Some(specs) = specs else { return Ok(()) };
    let Value::Object(specs) = specs else {
        return Err(format!("expect.json: fields of {label} is not an object"));
    };
    for (key, spec) in specs {
        let Some(got) = o.get(key) else {
            let mut keys: Vec<&str> = o.keys().map(String::as_str).collect();
            keys.sort_unstable();
            let has: String = keys.join(", ").chars().take(200).collect();
            return Err(format!("{label}: missing field '{key}' (has {has})"));
        };
        check_spec(&format!("{label}.{key}"), spec, got)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn close_with_atol_tree_and_worst_element() {
        let e = json!([[1.0, 2.0], [3.0, 4.0]]);
        let g = json!([[1.0, 2.1], [3.0, 4.5]]);
        assert!(compare_close("x", &e, &g, 0.0, &json!(1.0)).is_ok());
        let err = compare_close("x", &e, &g, 0.0, &json!([0.2, 0.01])).unwrap_err();
        assert!(err.starts_with("x[1][1]"), "{err}");
        assert!(err.contains("1 of 4"), "{err}");
        assert!(compare_close("x", &e, &json!([[1.0, 2.0]]), 0.0, &json!(1.0)).is_err());
        assert!(compare_close("x", &json!(1.0), &json!(1.0), 0.0, &json!([1.0])).is_err());
    }

    #[test]
    fn specs() {
        assert!(check_spec("s", &json!({"eq": 80}), &json!(80.0)).is_ok());
        assert!(check_spec("s", &json!({"eq": 1}), &json!(true)).is_err());
        assert!(check_spec("s", &json!({"type": "int"}), &json!(3.0)).is_ok());
        assert!(check_spec("s", &json!({"type": "int"}), &json!(3.5)).is_err());
        assert!(check_spec("s", &json!({"type": "bool"}), &json!(0)).is_err());
        assert!(check_spec("s", &json!({"type": "number", "ge": 0}), &json!(-1e-9)).is_err());
        assert!(check_spec("s", &json!({"le": 2}), &json!("a")).is_err());
        assert!(check_spec("s", &json!({"close": 1.0, "rtol": 1e-3}), &json!(1.0005)).is_ok());
        assert!(check_spec("s", &json!({"type": "weird"}), &json!(1)).is_err());
    }

    #[test]
    fn missing_field_is_named() {
        let err =
            check_fields("summary", Some(&json!({"n": {"eq": 1}})), &json!({"m": 1})).unwrap_err();
        assert!(err.contains("'n'") && err.contains("has m"), "{err}");
    }
}
