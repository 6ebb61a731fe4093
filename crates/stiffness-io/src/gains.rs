//! The gains export (docs/outputs.md, `stiffness gains`): the full stiffness
//! and damping matrices of both dynamical systems at every grid point, in the
//! physical units of the joint variables, as NPY arrays (`t.npy`, `s.npy`,
//! `kp_t.npy`, `kv_t.npy`, `kp_s.npy`, `kv_s.npy`) and a long CSV table
//! (`gains.csv`). No writer lets a NaN or an infinity through: each refuses
//! with an [`Error::Other`] naming the file and the place.

use std::fmt::Write as _;

use npyz::WriterBuilder;
use stiffness_learn::{Matrix4, Model, PhysicalGains};

use crate::Error;

/// Which of the four gain matrices.
#[derive(Debug, Clone, Copy)]
struct Part {
    /// File name: `kp_t.npy`, ...
    file: &'static str,
    /// `t` or `s`.
    direction: &'static str,
    /// `kp` or `kv`.
    kind: &'static str,
    get: fn(&PhysicalGains) -> &Matrix4<f64>,
}

const PARTS: [Part; 4] = [
    Part {
        file: "kp_t.npy",
        direction: "t",
        kind: "kp",
        get: |g| &g.kp_t,
    },
    Part {
        file: "kv_t.npy",
        direction: "t",
        kind: "kv",
        get: |g| &g.kv_t,
    },
    Part {
        file: "kp_s.npy",
        direction: "s",
        kind: "kp",
        get: |g| &g.kp_s,
    },
    Part {
        file: "kv_s.npy",
        direction: "s",
        kind: "kv",
        get: |g| &g.kv_s,
    },
];

/// The names of the export's files, in the order [`export`] returns them.
pub const FILES: [&str; 7] = [
    "t.npy",
    "s.npy",
    "kp_t.npy",
    "kv_t.npy",
    "kp_s.npy",
    "kv_s.npy",
    "gains.csv",
];

/// The physical gains at every grid point, row-major over (t index, s index).
pub fn grid_gains(model: &Model) -> Result<Vec<PhysicalGains>, Error> {
    let (nt, ns) = (model.grid_t().len(), model.grid_s().len());
    let mut out = Vec::with_capacity(nt * ns);
    for i in 0..nt {
        for j in 0..ns {
            let g = model.gains_at_grid(i, j).ok_or_else(|| {
                Error::other(format!("internal error: no gains at grid point ({i}, {j})"))
            })?;
            let finite = PARTS
                .iter()
                .all(|p| (p.get)(&g).iter().all(|v| v.is_finite()));
            if !finite {
                return Err(Error::other(format!(
                    "internal error: a non-finite gain at grid point ({i}, {j}); nothing was written"
                )));
            }
            out.push(g);
        }
    }
    Ok(out)
}

/// An NPY file (format 1.0) of float64 little-endian values in C order;
/// `file` names it in the error when a value is NaN or infinite (nothing is
/// formatted then) or the shape does not hold the values.
pub fn npy_bytes(file: &str, shape: &[u64], values: &[f64]) -> Result<Vec<u8>, Error> {
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(Error::other(format!(
            "internal error: {file}: element {i} would be {}; nothing was written",
            values[i]
        )));
    }
    let count = shape.iter().try_fold(1u64, |acc, &d| acc.checked_mul(d));
    if count != Some(values.len() as u64) {
        return Err(Error::other(format!(
            "internal error: {file}: shape {shape:?} for {} values",
            values.len()
        )));
    }
    let fail = |e: std::io::Error| Error::other(format!("cannot format an NPY array: {e}"));
    let dtype = npyz::DType::parse("'<f8'").map_err(|e| fail(std::io::Error::other(e)))?;
    let mut out = Vec::with_capacity(128 + 8 * values.len());
    let mut w = npyz::WriteOptions::<f64>::new()
        .dtype(dtype)
        .shape(shape)
        .writer(&mut out)
        .begin_nd()
        .map_err(fail)?;
    w.extend(values.iter().copied()).map_err(fail)?;
    w.finish().map_err(fail)?;
    Ok(out)
}

/// One part's values in C order over [nt, ns, 4, 4].
fn part_values(gains: &[PhysicalGains], part: Part) -> Vec<f64> {
    let mut v = Vec::with_capacity(16 * gains.len());
    for g in gains {
        let m = (part.get)(g);
        for r in 0..4 {
            for c in 0..4 {
                v.push(m[(r, c)]);
            }
        }
    }
    v
}

/// `gains.csv`: `t,s,direction,kind,i,j,value`, one row per matrix entry of
/// `gains` (row-major over the grid `grid_t` x `grid_s`). A NaN or infinity
/// (in an axis or a gain) is an [`Error::Other`] naming the data row.
pub fn gains_csv(grid_t: &[f64], grid_s: &[f64], gains: &[PhysicalGains]) -> Result<String, Error> {
    let ns = grid_s.len();
    if gains.len() != grid_t.len() * ns {
        return Err(Error::other(format!(
            "internal error: gains.csv: {} grid points for a {} x {ns} grid",
            gains.len(),
            grid_t.len()
        )));
    }
    let mut out = String::with_capacity(48 * 64 * gains.len() + 64);
    out.push_str("t,s,direction,kind,i,j,value\n");
    let mut row = 0usize;
    for (k, g) in gains.iter().enumerate() {
        let (t, s) = (grid_t[k / ns], grid_s[k % ns]);
        for part in PARTS {
            let m = (part.get)(g);
            for r in 0..4 {
                for c in 0..4 {
                    row += 1;
                    let v = m[(r, c)];
                    if let Some((name, bad)) = [("t", t), ("s", s), ("value", v)]
                        .into_iter()
                        .find(|(_, x)| !x.is_finite())
                    {
                        return Err(Error::other(format!(
                            "internal error: gains.csv: data row {row}, column '{name}' would be \
                             {bad}; nothing was written"
                        )));
                    }
                    let _ = writeln!(out, "{t},{s},{},{},{r},{c},{v}", part.direction, part.kind);
                }
            }
        }
    }
    Ok(out)
}

/// The whole export of a model: `(file name, bytes)` for each of [`FILES`],
/// in that order.
pub fn export(model: &Model) -> Result<Vec<(&'static str, Vec<u8>)>, Error> {
    let gains = grid_gains(model)?;
    let (nt, ns) = (model.grid_t().len(), model.grid_s().len());
    let shape = [nt as u64, ns as u64, 4, 4];
    let mut files = vec![
        ("t.npy", npy_bytes("t.npy", &[nt as u64], model.grid_t())?),
        ("s.npy", npy_bytes("s.npy", &[ns as u64], model.grid_s())?),
    ];
    for part in PARTS {
        files.push((
            part.file,
            npy_bytes(part.file, &shape, &part_values(&gains, part))?,
        ));
    }
    let csv = gains_csv(model.grid_t(), model.grid_s(), &gains)?;
    files.push(("gains.csv", csv.into_bytes()));
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_refuses_non_finite_values_naming_the_element() {
        assert!(npy_bytes("t.npy", &[2], &[0.0, 1.0]).is_ok());
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = npy_bytes("t.npy", &[3], &[0.0, 0.5, bad]).unwrap_err();
            assert!(!e.is_input());
            assert!(e.to_string().contains("t.npy: element 2"), "{e}");
        }
        assert!(npy_bytes("t.npy", &[3], &[0.0, 1.0]).is_err());
    }

    #[test]
    fn npy_layout_is_float64_little_endian() {
        let b = npy_bytes("x.npy", &[2], &[1.5, -2.0]).unwrap();
        assert!(b.starts_with(b"\x93NUMPY"));
        let header = String::from_utf8_lossy(&b[..b.len() - 16]);
        assert!(
            header.contains("<f8") && header.contains("(2, )"),
            "{header}"
        );
        assert_eq!(&b[b.len() - 16..b.len() - 8], &1.5f64.to_le_bytes());
    }

    fn unit_gains() -> PhysicalGains {
        PhysicalGains {
            kp_t: Matrix4::identity(),
            kv_t: Matrix4::identity(),
            kp_s: Matrix4::identity(),
            kv_s: Matrix4::identity(),
        }
    }

    #[test]
    fn gains_csv_refuses_infinite_axes_and_gains() {
        let g = vec![unit_gains(); 2];
        let ok = gains_csv(&[0.0, 1.0], &[0.5], &g).unwrap();
        assert_eq!(ok.lines().count(), 1 + 2 * 64);
        assert!(ok.lines().nth(1).unwrap() == "0,0.5,t,kp,0,0,1");
        let e = gains_csv(&[0.0, f64::INFINITY], &[0.5], &g).unwrap_err();
        assert!(
            e.to_string()
                .contains("data row 65, column 't' would be inf"),
            "{e}"
        );
        let mut bad = g.clone();
        bad[0].kv_s[(3, 3)] = f64::NAN;
        let e = gains_csv(&[0.0, 1.0], &[0.5], &bad).unwrap_err();
        assert!(e.to_string().contains("data row 64, column 'value'"), "{e}");
        assert!(gains_csv(&[0.0], &[0.5], &g).is_err());
    }
}
