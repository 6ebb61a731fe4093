//! `stiffness riccati` (docs/cli.md).
//!
//! P.json is parsed into a `serde_json::Value` and validated by hand, so that
//! every message names the field (and row, column, index) at fault; the solve
//! itself (`riccati` crate) validates the mathematics (shapes, symmetry,
//! definiteness, stabilisability) and names the matrix.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use faer::{Mat, MatRef};
use serde_json::{Map, Value, json};

use crate::output::{check_json_finite, check_out_file, print_summary, write_atomic};
use crate::{CliError, memory};

/// Arguments of `stiffness riccati`.
#[derive(Debug, Args)]
pub struct RiccatiArgs {
    /// Problem file (JSON): kind care|dare|finite-discrete|finite-continuous and its matrices.
    #[arg(long, value_name = "P.json")]
    pub problem: PathBuf,
    /// Solution file (JSON).
    #[arg(long, value_name = "S.json")]
    pub out: PathBuf,
}

/// The four problem kinds and their (required, optional) fields.
const KINDS: [(&str, &[&str], &[&str]); 4] = [
    ("care", &["A", "B", "Q", "R"], &[]),
    ("dare", &["A", "B", "Q", "R"], &[]),
    ("finite-discrete", &["A", "B", "R", "Q_seq"], &["terminal"]),
    (
        "finite-continuous",
        &["A", "B", "R", "Q_seq", "dt"],
        &["terminal"],
    ),
];

/// Runs `riccati`.
pub fn run(args: &RiccatiArgs) -> Result<(), CliError> {
    check_out_file("--out", &args.out)?;
    memory::check_input_file("--problem", &args.problem, memory::JSON_FACTOR)?;
    let place = args.problem.display().to_string();
    let text = std::fs::read_to_string(&args.problem)
        .map_err(|e| CliError::input(format!("cannot read {place}: {e}")))?;
    let value: Value = serde_json::from_str(&text)
        .map_err(|e| CliError::input_at(&place, format!("not valid JSON: {e}")))?;
    let problem = parse_problem(&value).map_err(|m| CliError::input_at(&place, m))?;
    memory::check(
        &format!(
            "{place}: {} states, {} inputs, {} steps",
            problem.a.nrows(),
            problem.b.ncols(),
            problem.q_seq.len()
        ),
        memory::riccati(problem.a.nrows(), problem.b.ncols(), problem.q_seq.len()),
    )?;
    let start = Instant::now();
    let solution = problem.solve().map_err(|e| CliError::input_at(&place, e))?;
    // solve_seconds times the solver only, not the JSON answer built below.
    let seconds = start.elapsed().as_secs_f64();
    let solution = solution.to_json();
    check_json_finite(&args.out.display().to_string(), &solution)?;
    let bytes = serde_json::to_vec(&solution)
        .map_err(|e| CliError::other(format!("cannot format the solution: {e}")))?;
    write_atomic(&args.out, &bytes)?;
    print_summary(&json!({"kind": problem.kind, "solve_seconds": seconds}))
}

/// Validates a parsed problem file (every field, row, column and index named
/// in the message) without solving it; for the fuzz harness and tests.
pub fn validate_problem(v: &Value) -> Result<(), String> {
    parse_problem(v).map(|_| ())
}

fn parse_problem(v: &Value) -> Result<Problem, String> {
    Problem::parse(v)
}

struct Problem {
    kind: &'static str,
    a: Mat<f64>,
    b: Mat<f64>,
    q: Option<Mat<f64>>,
    r: Mat<f64>,
    q_seq: Vec<Mat<f64>>,
    dt: f64,
    terminal: Option<Mat<f64>>,
}

impl Problem {
    fn parse(v: &Value) -> Result<Self, String> {
        let obj = v
            .as_object()
            .ok_or("the problem must be a JSON object with a \"kind\" field")?;
        let kind_str = match obj.get("kind") {
            Some(Value::String(s)) => s.as_str(),
            Some(_) => return Err("field \"kind\" must be a string".into()),
            None => return Err("missing field \"kind\"".into()),
        };
        let Some(&(kind, required, optional)) = KINDS.iter().find(|(k, _, _)| *k == kind_str)
        else {
            return Err(format!(
                "field \"kind\": unknown kind {kind_str:?} (expected care, dare, finite-discrete or finite-continuous)"
            ));
        };
        for name in required {
            if !obj.contains_key(*name) {
                return Err(format!(
                    "missing field \"{name}\" (required for kind {kind})"
                ));
            }
        }
        for key in obj.keys() {
            if key != "kind"
                && !required.contains(&key.as_str())
                && !optional.contains(&key.as_str())
            {
                return Err(format!("unexpected field \"{key}\" for kind {kind}"));
            }
        }
        let a = matrix(obj, "A")?;
        let b = matrix(obj, "B")?;
        let r = matrix(obj, "R")?;
        let q = if required.contains(&"Q") {
            Some(matrix(obj, "Q")?)
        } else {
            None
        };
        let q_seq = if required.contains(&"Q_seq") {
            matrix_seq(obj, "Q_seq")?
        } else {
            Vec::new()
        };
        let dt = if required.contains(&"dt") {
            number(obj, "dt")?
        } else {
            0.0
        };
        if required.contains(&"dt") && dt <= 0.0 {
            return Err(format!("field \"dt\" must be > 0, got {dt}"));
        }
        let terminal = match obj.get("terminal") {
            None | Some(Value::Null) => None,
            Some(_) => Some(matrix(obj, "terminal")?),
        };
        Ok(Self {
            kind,
            a,
            b,
            q,
            r,
            q_seq,
            dt,
            terminal,
        })
    }

    fn solve(&self) -> Result<Solution, riccati::RiccatiError> {
        let (a, b, r) = (self.a.as_ref(), self.b.as_ref(), self.r.as_ref());
        let terminal = self.terminal.as_ref().map(|t| t.as_ref());
        let zero = Mat::<f64>::zeros(0, 0);
        let q = self.q.as_ref().unwrap_or(&zero).as_ref();
        Ok(match self.kind {
            "care" | "dare" => Solution::Algebraic(if self.kind == "care" {
                riccati::solve_care(a, b, q, r)?
            } else {
                riccati::solve_dare(a, b, q, r)?
            }),
            _ => Solution::Finite(if self.kind == "finite-discrete" {
                riccati::finite_discrete(a, b, r, &self.q_seq, terminal)?
            } else {
                riccati::finite_continuous(a, b, r, &self.q_seq, self.dt, terminal)?
            }),
        })
    }
}

/// What the solver returned, before it is written as JSON.
enum Solution {
    Algebraic(riccati::AreSolution),
    Finite(riccati::FiniteSolution),
}

impl Solution {
    fn to_json(&self) -> Value {
        match self {
            Self::Algebraic(s) => {
                json!({"P": rows(s.p.as_ref()), "K": rows(s.k.as_ref()), "residual": s.residual})
            }
            Self::Finite(s) => json!({
                "P_seq": s.p_seq().map(rows).collect::<Vec<_>>(),
                "K_seq": s.k_seq().map(rows).collect::<Vec<_>>(),
            }),
        }
    }
}

fn rows(m: MatRef<'_, f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| json!(m[(i, j)])).collect()))
            .collect(),
    )
}

fn number(obj: &Map<String, Value>, name: &str) -> Result<f64, String> {
    match obj.get(name) {
        Some(Value::Number(n)) => n
            .as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("field \"{name}\" is not a finite number")),
        Some(_) => Err(format!("field \"{name}\" must be a number")),
        None => Err(format!("missing field \"{name}\"")),
    }
}

fn matrix(obj: &Map<String, Value>, name: &str) -> Result<Mat<f64>, String> {
    let v = obj
        .get(name)
        .ok_or_else(|| format!("missing field \"{name}\""))?;
    parse_matrix(v, &format!("field \"{name}\""))
}

fn matrix_seq(obj: &Map<String, Value>, name: &str) -> Result<Vec<Mat<f64>>, String> {
    let v = obj
        .get(name)
        .ok_or_else(|| format!("missing field \"{name}\""))?;
    let arr = v
        .as_array()
        .ok_or_else(|| format!("field \"{name}\" must be an array of matrices"))?;
    if arr.is_empty() {
        return Err(format!(
            "field \"{name}\" is empty: at least one matrix is needed"
        ));
    }
    arr.iter()
        .enumerate()
        .map(|(t, m)| parse_matrix(m, &format!("field \"{name}\"[{t}]")))
        .collect()
}

/// A non-empty rectangular array of rows of finite numbers.
fn parse_matrix(v: &Value, what: &str) -> Result<Mat<f64>, String> {
    let rows = v
        .as_array()
        .ok_or_else(|| format!("{what} must be a matrix (an array of rows)"))?;
    if rows.is_empty() {
        return Err(format!("{what} is an empty matrix"));
    }
    let mut data: Vec<Vec<f64>> = Vec::with_capacity(rows.len());
    for (i, row) in rows.iter().enumerate() {
        let cells = row
            .as_array()
            .ok_or_else(|| format!("{what}: row {i} must be an array of numbers"))?;
        if cells.is_empty() {
            return Err(format!("{what}: row {i} is empty"));
        }
        if let Some(first) = data.first()
            && first.len() != cells.len()
        {
            return Err(format!(
                "{what}: row {i} has {} entries but row 0 has {} (not a rectangular matrix)",
                cells.len(),
                first.len()
            ));
        }
        let mut out = Vec::with_capacity(cells.len());
        for (j, c) in cells.iter().enumerate() {
            let x = c
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{what}: entry [{i}][{j}] is not a finite number ({c})"))?;
            out.push(x);
        }
        data.push(out);
    }
    let cols = data.first().map_or(0, Vec::len);
    Ok(Mat::from_fn(data.len(), cols, |i, j| {
        data.get(i)
            .and_then(|r| r.get(j))
            .copied()
            .unwrap_or(f64::NAN)
    }))
}
