//! `stiffness gmr` (docs/cli.md): Gaussian mixture regression of a model's
//! output dimensions on its input dimensions, one moment-matched Gaussian per
//! query row.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use gmr::{Conditioner, GmrError};
use serde_json::json;

use crate::cmd::files::read_table;
use crate::output::{check_out_file, print_summary, write_csv};
use crate::{CliError, memory};

/// Arguments of `stiffness gmr`.
#[derive(Debug, Args)]
pub struct GmrArgs {
    /// Model file (.json or .cbor).
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Zero-based input dimensions, comma separated (e.g. 0,1).
    #[arg(long, value_name = "I")]
    pub inputs: String,
    /// Query table, one column per input in the order of --inputs.
    #[arg(long, value_name = "Q.csv")]
    pub query: PathBuf,
    /// Output table: means then row-major covariances.
    #[arg(long, value_name = "P.csv")]
    pub out: PathBuf,
}

/// Runs `gmr`: validates every input (model, `--inputs`, query table) before
/// any work, predicts all queries, writes P.csv atomically and prints
/// `{"queries": n, "predict_seconds": x}`.
pub fn run(args: &GmrArgs) -> Result<(), CliError> {
    check_out_file("--out", &args.out)?;
    let (gmm, _columns) = crate::cmd::files::read_gmm(&args.model)?;
    let inputs = parse_inputs(&args.inputs, gmm.dim())?;
    let cond = Conditioner::new(&gmm, &inputs).map_err(|e| match e {
        GmrError::InputBlockNotPositiveDefinite { .. } => {
            CliError::input_at(args.model.display(), e)
        }
        other => CliError::input_at("--inputs", other),
    })?;
    memory::check_input_file("--query", &args.query, memory::CSV_FACTOR)?;
    let table = read_table(&args.query)?;
    table.require_columns(cond.n_inputs(), "one per input dimension of --inputs")?;
    memory::check(
        &format!(
            "{} queries of {} with {} output dimensions",
            table.rows,
            table.source,
            cond.n_outputs()
        ),
        memory::gmr(
            table.rows,
            cond.n_inputs(),
            cond.n_outputs(),
            gmm.n_components(),
        ),
    )?;

    // The output buffers are allocated and written once before the clock
    // starts: `predict_seconds` times the predictions, not the first touch
    // of fresh memory.
    let (n, no) = (table.rows, cond.n_outputs());
    let (mut means, mut covs) = (Vec::new(), Vec::new());
    means.resize(n * no, 0.0);
    covs.resize(n * no * no, 0.0);
    let start = Instant::now();
    cond.predict_batch_into(&table.data, &mut means, &mut covs)
        .map_err(|e| query_error(&table.source, &table.lines, e))?;
    let seconds = start.elapsed().as_secs_f64();

    let header = output_header(no);
    let row_len = header.len();
    let mut rows = Vec::with_capacity(n * row_len);
    for (m, c) in means.chunks_exact(no).zip(covs.chunks_exact(no * no)) {
        rows.extend_from_slice(m);
        rows.extend_from_slice(c);
    }
    write_csv(&args.out, &header, rows.chunks_exact(row_len))?;
    print_summary(&json!({"queries": n, "predict_seconds": seconds}))
}

/// Parses `--inputs` ("0,3"): comma-separated non-negative integers, each
/// below `dim`, none repeated. Spaces around items are allowed.
fn parse_inputs(text: &str, dim: usize) -> Result<Vec<usize>, CliError> {
    if text.trim().is_empty() {
        return Err(CliError::input(
            "--inputs is empty: give zero-based model dimensions, e.g. --inputs 0,1",
        ));
    }
    let mut out: Vec<usize> = Vec::new();
    for (pos, item) in text.split(',').enumerate() {
        let item = item.trim();
        let v: usize = item.parse().map_err(|_| {
            CliError::input(format!(
                "--inputs item {} ('{item}') is not a non-negative integer (the model has {dim} dimensions, 0..={})",
                pos + 1,
                dim.saturating_sub(1)
            ))
        })?;
        if v >= dim {
            return Err(CliError::input(format!(
                "--inputs: dimension {v} is out of range: the model has {dim} dimensions (0..={})",
                dim.saturating_sub(1)
            )));
        }
        if out.contains(&v) {
            return Err(CliError::input(format!(
                "--inputs: dimension {v} is listed twice"
            )));
        }
        out.push(v);
    }
    if out.len() == dim {
        return Err(CliError::input(format!(
            "--inputs lists all {dim} dimensions of the model: no output dimension is left"
        )));
    }
    Ok(out)
}

/// `mean_0..mean_{O-1}, cov_0_0, cov_0_1, ..., cov_{O-1}_{O-1}`.
fn output_header(no: usize) -> Vec<String> {
    let mut h: Vec<String> = (0..no).map(|b| format!("mean_{b}")).collect();
    for b in 0..no {
        for e in 0..no {
            h.push(format!("cov_{b}_{e}"));
        }
    }
    h
}

fn query_error(source: &str, lines: &[usize], e: GmrError) -> CliError {
    match e {
        GmrError::NotRepresentable { query } | GmrError::NonFiniteQuery { query, .. } => {
            let line = lines.get(query).copied().unwrap_or(query + 2);
            CliError::input(format!("{source}: line {line}: {e}"))
        }
        other => CliError::other(other),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_parse_in_order() {
        assert_eq!(parse_inputs("3, 0", 5).unwrap(), vec![3, 0]);
    }

    #[test]
    fn inputs_errors_name_the_problem() {
        let msg = |t: &str| match parse_inputs(t, 3) {
            Err(CliError::Input(m)) => m,
            other => panic!("expected an input error, got {other:?}"),
        };
        assert!(msg("").contains("empty"));
        assert!(msg("0,x").contains("'x'"));
        assert!(msg("0,-1").contains("'-1'"));
        assert!(msg("0,,1").contains("item 2"));
        assert!(msg("1,1").contains("twice"));
        let m = msg("0,3");
        assert!(m.contains('3') && m.contains("3 dimensions"), "{m}");
        assert!(msg("0,1,2").contains("no output"));
    }

    #[test]
    fn header_lists_means_then_row_major_covariance() {
        assert_eq!(
            output_header(2),
            vec![
                "mean_0", "mean_1", "cov_0_0", "cov_0_1", "cov_1_0", "cov_1_1"
            ]
        );
    }
}
