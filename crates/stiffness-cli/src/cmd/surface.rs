//! `stiffness surface fit` (docs/cli.md).
//!
//! Evaluation points outside the data's bounding box are extrapolated, with
//! one warning that counts them, up to [`MAX_EXTRAPOLATION`] box widths past
//! each edge; a point farther out is bad input naming its row (a polynomial
//! of degree 7 at t = 1e100 overflows, and nothing that far out is a fit of
//! the data). A value that is not finite anyway is bad input naming the row.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use surface_fit::{Basis, PolynomialSmoother, Surface, SurfaceError};

use crate::cmd::files::read_table;
use crate::output::{check_out_file, print_summary, write_csv};
use crate::table::Table;
use crate::{CliError, limits, memory};

/// How far outside the data's box an evaluation point may lie, in widths of
/// the box (per axis): mapped onto [-1, 1], coordinates up to 1 + 2 x this.
pub const MAX_EXTRAPOLATION: f64 = 1.0;

/// Arguments of `stiffness surface fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// Data table: columns t, s, then one or more value columns.
    #[arg(long, value_name = "D.csv")]
    pub data: PathBuf,
    /// Polynomial degree. Range: 1 to 20.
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
    limits::SURFACE_DEGREE.check_int(args.degree)?;
    check_out_file("--out", &args.out)?;
    let basis: Basis = args.basis.parse().map_err(|_| {
        CliError::input(format!(
            "--basis '{}': must be 'total' or 'tensor'",
            args.basis
        ))
    })?;
    memory::check_input_file("--data", &args.data, memory::CSV_FACTOR)?;
    let data = read_table(&args.data)?;
    let (it, is) = (data.column_index("t")?, data.column_index("s")?);
    let value_cols: Vec<usize> = (0..data.cols).filter(|&j| j != it && j != is).collect();
    if value_cols.is_empty() {
        return Err(CliError::input(format!(
            "{}: no value column besides t and s",
            data.source
        )));
    }
    memory::check_input_file("--eval", &args.eval, memory::CSV_FACTOR)?;
    let eval = read_table(&args.eval)?;
    let (et, es) = (eval.column_index("t")?, eval.column_index("s")?);
    let terms = memory::surface_terms(args.degree, basis == Basis::Tensor);
    memory::check(
        &format!(
            "--degree {} ({terms} terms) with {} rows of {} and {} of {}",
            args.degree, data.rows, data.source, eval.rows, eval.source
        ),
        memory::surface_fit(data.rows, value_cols.len(), eval.rows, terms),
    )?;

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
    if let Some(j) = surface.rmse().iter().position(|r| !r.is_finite()) {
        return Err(CliError::input(format!(
            "{}: column '{}': the values are too large for a least-squares fit in double precision",
            data.source, data.header[value_cols[j]]
        )));
    }
    let m = value_cols.len();
    let mut out = vec![0.0; eval.rows * m];
    let mut outside = 0usize;
    let reach = 1.0 + 2.0 * MAX_EXTRAPOLATION;
    for ((row, chunk), &line) in eval
        .iter_rows()
        .zip(out.chunks_exact_mut(m))
        .zip(&eval.lines)
    {
        let (pt, ps) = (row[et], row[es]);
        if !domain.contains(pt, ps) {
            outside += 1;
            let (u, v) = (domain.map_t(pt).0, domain.map_s(ps).0);
            if !(u.abs() <= reach && v.abs() <= reach) {
                return Err(CliError::input(format!(
                    "{}: line {line}: (t, s) = ({pt}, {ps}) lies more than {MAX_EXTRAPOLATION} \
                     box width(s) outside the data's box t in [{}, {}], s in [{}, {}]: \
                     too far to extrapolate (docs/limits.md)",
                    eval.source, domain.t_min, domain.t_max, domain.s_min, domain.s_max
                )));
            }
        }
        surface
            .eval(pt, ps, chunk)
            .map_err(|e| CliError::other(format!("{}: {e}", eval.source)))?;
        if let Some(j) = chunk.iter().position(|v| !v.is_finite()) {
            return Err(CliError::input(format!(
                "{}: line {line}: the surface of column '{}' is not finite at (t, s) = ({pt}, {ps}): \
                 the data's values are too large for double precision",
                eval.source, data.header[value_cols[j]]
            )));
        }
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
