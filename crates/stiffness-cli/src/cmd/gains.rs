//! `stiffness gains --model M --out DIR` (docs/cli.md, docs/outputs.md): the
//! full stiffness and damping matrices of both dynamical systems at every
//! grid point, in the physical units of the joint variables, as NPY arrays
//! (`t.npy`, `s.npy`, `kp_t.npy`, `kv_t.npy`, `kp_s.npy`, `kv_s.npy`) and a
//! long CSV table (`gains.csv`), written as one folder with a manifest.
//!
//! Also the reader of learned model files shared with `reproduce`
//! ([`read_model`]): CBOR or JSON, told apart by content.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;
use npyz::WriterBuilder;
use serde_json::json;
use stiffness_learn::{JOINT_NAMES, LearnError, Matrix4, Model, ModelFormat, PhysicalGains};

use crate::CliError;
use crate::outdir::{self, OutDir};
use crate::output::print_summary;

/// Arguments of `stiffness gains`.
#[derive(Debug, Args)]
pub struct GainsArgs {
    /// Learned model (model.cbor or model.json written by learn; the
    /// encoding is read from the content, not the name).
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Output folder (created if missing; written whole or not at all).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Reads and validates a learned model file (CBOR or JSON by content) and
/// says which encoding it was. A missing, malformed or inconsistent file is
/// bad input naming the file: `PATH: not a stiffness model file: ...`.
pub fn read_model(path: &Path) -> Result<(Model, ModelFormat), CliError> {
    crate::memory::check_input_file("--model", path, crate::memory::MODEL_FACTOR)?;
    let bytes = std::fs::read(path)
        .map_err(|e| CliError::input(format!("cannot read {}: {e}", path.display())))?;
    let model = Model::from_bytes(&bytes).map_err(|e| match e {
        LearnError::ModelFile(m) => CliError::input_at(path.display(), m),
        other => CliError::input_at(path.display(), other),
    })?;
    // A model was read, so the content had one of the two encodings.
    Ok((model, ModelFormat::sniff(&bytes).unwrap_or_default()))
}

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

/// The physical gains at every grid point, row-major over (t index, s index).
pub fn grid_gains(model: &Model) -> Result<Vec<PhysicalGains>, CliError> {
    let (nt, ns) = (model.grid_t().len(), model.grid_s().len());
    let mut out = Vec::with_capacity(nt * ns);
    for i in 0..nt {
        for j in 0..ns {
            let g = model.gains_at_grid(i, j).ok_or_else(|| {
                CliError::other(format!("internal error: no gains at grid point ({i}, {j})"))
            })?;
            let finite = PARTS
                .iter()
                .all(|p| (p.get)(&g).iter().all(|v| v.is_finite()));
            if !finite {
                return Err(CliError::other(format!(
                    "internal error: a non-finite gain at grid point ({i}, {j}); nothing was written"
                )));
            }
            out.push(g);
        }
    }
    Ok(out)
}

/// An NPY file (format 1.0) of float64 little-endian values in C order.
pub fn npy_bytes(shape: &[u64], values: &[f64]) -> Result<Vec<u8>, CliError> {
    let fail = |e: std::io::Error| CliError::other(format!("cannot format an NPY array: {e}"));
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

/// `gains.csv`: `t,s,direction,kind,i,j,value`, one row per matrix entry.
fn gains_csv(model: &Model, gains: &[PhysicalGains]) -> String {
    let ns = model.grid_s().len();
    let mut out = String::with_capacity(48 * 64 * gains.len() + 64);
    out.push_str("t,s,direction,kind,i,j,value\n");
    for (k, g) in gains.iter().enumerate() {
        let (t, s) = (model.grid_t()[k / ns], model.grid_s()[k % ns]);
        for part in PARTS {
            let m = (part.get)(g);
            for r in 0..4 {
                for c in 0..4 {
                    let _ = writeln!(
                        out,
                        "{t},{s},{},{},{r},{c},{}",
                        part.direction,
                        part.kind,
                        m[(r, c)]
                    );
                }
            }
        }
    }
    out
}

/// Runs `gains`.
pub fn run(args: &GainsArgs) -> Result<(), CliError> {
    let (model, format) = read_model(&args.model)?;
    let gains = grid_gains(&model)?;
    let (nt, ns) = (model.grid_t().len(), model.grid_s().len());
    let shape = [nt as u64, ns as u64, 4, 4];
    let mut files = vec![
        ("t.npy", npy_bytes(&[nt as u64], model.grid_t())?),
        ("s.npy", npy_bytes(&[ns as u64], model.grid_s())?),
    ];
    for part in PARTS {
        files.push((part.file, npy_bytes(&shape, &part_values(&gains, part))?));
    }
    let csv = gains_csv(&model, &gains);
    let lqr = &model.settings().lqr;
    let mut summary = json!({
        "grid_t": nt,
        "grid_s": ns,
        "terminal": lqr.terminal.name(),
        "horizon": lqr.horizon.name(),
        "links": model.links(),
        "duration_s": model.duration_s(),
        "order": JOINT_NAMES,
        "model_format": format.name(),
    });
    let mut dir = OutDir::begin(&args.out, &outdir::GAINS)?;
    if let Some(w) = dir.foreign_warning() {
        eprintln!("warning: {w}");
    }
    for (name, bytes) in &files {
        dir.write(name, bytes)?;
    }
    dir.write("gains.csv", csv.as_bytes())?;
    dir.commit(&mut summary)?;
    print_summary(&summary)
}
