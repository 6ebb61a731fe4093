//! Checks of the files a case writes: JSON objects, models (validated, with
//! the recomputed log-likelihood) and CSV tables.

use std::path::Path;

use serde_json::Value;

use crate::check::{Fail, as_num, atol_at, check_fields, fmt};
use crate::{cbor, model};

/// Reads a numeric CSV file as the checker does: blank lines skipped, the
/// first line a header (trimmed names), every other row as many numbers.
pub fn read_csv(path: &Path, label: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), Fail> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_path(path)
        .map_err(|e| format!("{label}: cannot read: {e}"))?;
    let mut header: Option<Vec<String>> = None;
    let mut rows = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| format!("{label}: {e}"))?;
        if rec.iter().all(|c| c.trim().is_empty()) {
            continue;
        }
        let line = i + 1;
        match &header {
            None => header = Some(rec.iter().map(|c| c.trim().to_string()).collect()),
            Some(h) => {
                if rec.len() != h.len() {
                    return Err(format!(
                        "{label}: row {line} has {} fields, header has {}",
                        rec.len(),
                        h.len()
                    ));
                }
                let mut vals = Vec::with_capacity(h.len());
                for (c, field) in rec.iter().enumerate() {
                    let v: f64 = field.trim().parse().map_err(|_| {
                        let f: String = field.chars().take(30).collect();
                        format!("{label}: row {line} column {}: not a number: '{f}'", h[c])
                    })?;
                    vals.push(v);
                }
                rows.push(vals);
            }
        }
    }
    let header = header.ok_or_else(|| format!("{label}: empty file"))?;
    Ok((header, rows))
}

fn read_value(path: &Path, as_model: bool) -> Result<Value, String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    if as_model && path.extension().is_some_and(|x| x == "cbor") {
        cbor::decode(&bytes)
    } else {
        serde_json::from_slice(&bytes).map_err(|e| e.to_string())
    }
}

fn get_usize(spec: &Value, key: &str) -> Option<usize> {
    spec.get(key)
        .and_then(Value::as_u64)
        .and_then(|v| usize::try_from(v).ok())
}

/// Checks one entry of expect.json's `outputs` against the case's work folder.
pub fn check_output(work: &Path, spec: &Value, summary: &Value) -> Result<(), Fail> {
    let name = spec
        .get("file")
        .and_then(Value::as_str)
        .ok_or("expect.json: output without a file name")?;
    let path = work.join(name);
    if !path.is_file() {
        return Err(format!("output {name} was not written"));
    }
    match spec.get("format").and_then(Value::as_str) {
        Some(f @ ("json" | "model")) => {
            let obj = read_value(&path, f == "model")
                .map_err(|e| format!("{name}: cannot parse: {e}"))?;
            let m = if f == "model" {
                Some(model::validate(
                    name,
                    &obj,
                    get_usize(spec, "components"),
                    get_usize(spec, "dim"),
                )?)
            } else {
                None
            };
            check_fields(name, spec.get("fields"), &obj)?;
            if let (Some(ll), Some(m)) = (spec.get("loglik").filter(|v| !v.is_null()), m) {
                check_loglik(work, name, ll, &m, summary)?;
            }
            Ok(())
        }
        Some("csv") => check_csv(&path, name, spec),
        other => Err(format!("expect.json: unknown output format {other:?}")),
    }
}

fn check_loglik(
    work: &Path,
    name: &str,
    ll: &Value,
    m: &model::Model,
    summary: &Value,
) -> Result<(), Fail> {
    let data = ll
        .get("data")
        .and_then(Value::as_str)
        .ok_or("expect.json: loglik without data")?;
    let key = ll
        .get("summary_field")
        .and_then(Value::as_str)
        .ok_or("expect.json: loglik without summary_field")?;
    let (_, rows) = read_csv(&work.join(data), data)?;
    let mine = model::avg_loglik(m, &rows)?;
    let said = summary
        .get(key)
        .and_then(as_num)
        .ok_or_else(|| format!("summary.{key} missing or not a number"))?;
    let atol = ll.get("atol").and_then(as_num).unwrap_or(0.0);
    let rtol = ll.get("rtol").and_then(as_num).unwrap_or(0.0);
    let tol = atol + rtol * mine.abs();
    let d = (said - mine).abs();
    if d <= tol {
        Ok(())
    } else {
        Err(format!(
            "summary.{key} = {} but the written model {name} gives {} on {data} (|diff| {d:.3e} > tol {tol:.3e})",
            fmt(said),
            fmt(mine)
        ))
    }
}

fn check_csv(path: &Path, name: &str, spec: &Value) -> Result<(), Fail> {
    let (header, rows) = read_csv(path, name)?;
    let want: Vec<&str> = spec
        .get("header")
        .and_then(Value::as_array)
        .ok_or("expect.json: csv output without header")?
        .iter()
        .map(|h| h.as_str().unwrap_or_default())
        .collect();
    if header != want {
        let got: String = header.join(",").chars().take(200).collect();
        let exp: String = want.join(",").chars().take(200).collect();
        return Err(format!("{name}: header {got}, expected {exp}"));
    }
    let exp = spec
        .get("values")
        .and_then(Value::as_array)
        .ok_or("expect.json: csv output without values")?;
    if rows.len() != exp.len() {
        return Err(format!(
            "{name}: {} rows, expected {}",
            rows.len(),
            exp.len()
        ));
    }
    let rtol = spec.get("rtol").and_then(as_num).unwrap_or(0.0);
    let zero = Value::from(0.0);
    let atol = spec.get("atol").unwrap_or(&zero);
    let cols: Vec<f64> = match spec.get("atol_cols").and_then(Value::as_array) {
        Some(c) if !c.is_empty() => c.iter().map(|v| as_num(v).unwrap_or(0.0)).collect(),
        _ => vec![0.0; header.len()],
    };
    let mut worst: Option<(f64, usize, usize, f64, f64, f64, f64)> = None;
    let mut n_bad = 0usize;
    for (r, (er, gr)) in exp.iter().zip(&rows).enumerate() {
        let er = er
            .as_array()
            .ok_or("expect.json: a csv row is not an array")?;
        for (c, (e, &g)) in er.iter().zip(gr).enumerate() {
            let e = as_num(e).ok_or("expect.json: a csv value is not a number")?;
            if !g.is_finite() {
                return Err(format!(
                    "{name}: row {} column {}: non-finite value {g} (expected {})",
                    r + 2,
                    header[c],
                    fmt(e)
                ));
            }
            let tol =
                atol_at(atol, &[r, c])? + cols.get(c).copied().unwrap_or(0.0) + rtol * e.abs();
            let d = (g - e).abs();
            if d > tol {
                n_bad += 1;
                let ratio = if tol > 0.0 { d / tol } else { f64::INFINITY };
                if worst.is_none_or(|w| ratio > w.0) {
                    worst = Some((ratio, r, c, e, g, d, tol));
                }
            }
        }
    }
    match worst {
        None => Ok(()),
        Some((_, r, c, e, g, d, tol)) => Err(format!(
            "{name}: row {} (query {r}) column {}: expected {}, got {}, |diff| {d:.3e} > tol {tol:.3e}; {n_bad} of {} values out of tolerance",
            r + 2,
            header[c],
            fmt(e),
            fmt(g),
            exp.len() * header.len()
        )),
    }
}
