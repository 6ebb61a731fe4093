//! `stiffness surface fit` (docs/cli.md).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use surface_fit::{Basis, PolynomialSmoother, Surface, SurfaceError};

use crate::CliError;
use crate::output::{print_summary, write_csv};
use crate::table::{Table, read_table};

/// Largest degree the command accepts.
const MAX_DEGREE: usize = surface_fit::MAX_POLYNOMIAL_DEGREE;

/// Arguments of `stiffness surface fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// Data table: columns t, s, then one or more value columns.
    #[arg(long, value_name = "D.csv")]
    pub data: PathBuf,
    /// Polynomial degree (1..=20).
    #[arg(long, value_name = "DEGREE")]
    pub degree: usize,
    /// total: i + j <= degree; tensor: i, j <= degree.
    #[arg(long, default_value = "total", value_name = "total|tensor")]
    pub basis: String,
    /// Evaluation points: columns t, s.
    #[arg(long, value_name = "E.csv")]
    pub eval: PathBuf,
    /// Output: the fitted surfaces at the evaluation points.
    #[arg(long, value_name = "V.csv")]
    pub out: PathBuf,
}

/// Runs `surface fit`: validates everything, fits, evaluates, writes V.csv,
/// prints `{"terms", "rmse", "fit_seconds"}`. Evaluation points outside the
/// data's bounding box are extrapolated, with one warning on stderr that
/// counts them.
pub fn fit(args: &FitArgs) -> Result<(), CliError> {
    if args.degree == 0 || args.degree > MAX_DEGREE {
        return Err(CliError::input(format!(
            "--degree {}: must be between 1 and {MAX_DEGREE}",
            args.degree
        )));
    }
    let basis: Basis = args.basis.parse().map_err(|_| {
        CliError::input(format!(
            "--basis '{}': must be 'total' or 'tensor'",
            args.basis
        ))
    })?;
    let data = read_table(&args.data)?;
    let (it, is) = (data.column_index("t")?, data.column_index("s")?);
    let value_cols: Vec<usize> = (0..data.cols).filter(|&j| j != it && j != is).collect();
    if value_cols.is_empty() {
        return Err(CliError::input(format!(
            "{}: no value column besides t and s",
            data.source
        )));
    }
    let eval = read_table(&args.eval)?;
    let (et, es) = (eval.column_index("t")?, eval.column_index("s")?);

    let t = data.column(it);
    let s = data.column(is);
    let values = faer::Mat::from_fn(data.rows, value_cols.len(), |i, k| {
        data.data[i * data.cols + value_cols[k]]
    });
    let smoother = PolynomialSmoother::new(args.degree, basis);
    let start = Instant::now();
    let surface = smoother
        .fit_surface(&t, &s, values.as_ref())
        .map_err(|e| fit_error(&data, e))?;
    let fit_seconds = start.elapsed().as_secs_f64();

    let domain = surface.domain();
    let m = value_cols.len();
    let mut out = vec![0.0; eval.rows * m];
    let mut outside = 0usize;
    for (row, chunk) in eval.iter_rows().zip(out.chunks_exact_mut(m)) {
        let (pt, ps) = (row[et], row[es]);
        if !domain.contains(pt, ps) {
            outside += 1;
        }
        surface
            .eval(pt, ps, chunk)
            .map_err(|e| CliError::other(format!("{}: {e}", eval.source)))?;
    }
    if outside > 0 {
        eprintln!(
            "warning: {outside} of {} evaluation point(s) in {} lie outside the data's box \
             t in [{}, {}], s in [{}, {}]; the polynomial is extrapolated there",
            eval.rows, eval.source, domain.t_min, domain.t_max, domain.s_min, domain.s_max
        );
    }
    let header: Vec<String> = value_cols.iter().map(|&j| data.header[j].clone()).collect();
    write_csv(&args.out, &header, out.chunks_exact(m))?;
    print_summary(&serde_json::json!({
        "terms": surface.terms(),
        "rmse": surface.rmse(),
        "fit_seconds": fit_seconds,
    }))
}

/// Maps a fitting error to the command's error, naming the data file.
fn fit_error(data: &Table, e: SurfaceError) -> CliError {
    match e {
        SurfaceError::Numerical(_) => CliError::other(format!("{}: {e}", data.source)),
        SurfaceError::NonFinite { ref what, row, .. } => {
            let line = data.lines.get(row).copied().unwrap_or(0);
            CliError::input(format!("{}: line {line}, {what}: {e}", data.source))
        }
        _ => CliError::input(format!("{}: {e}", data.source)),
    }
}
