//! `stiffness gmm fit` and `stiffness gmm loglik` (docs/cli.md).

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use gmm_em::{EmConfig, GaussianMixture, GmmError, Init};
use serde_json::json;

use crate::CliError;
use crate::cmd::model_io::{read_gmm, write_gmm};
use crate::output::print_summary;
use crate::table::read_table;

/// Arguments of `stiffness gmm fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// Data table; every column is a dimension of the model.
    #[arg(long, value_name = "X.csv")]
    pub data: PathBuf,
    /// Number of components K.
    #[arg(long, value_name = "K")]
    pub components: usize,
    /// Output model (.json or .cbor).
    #[arg(long, value_name = "MODEL")]
    pub out: PathBuf,
    /// kmeans (k-means++ then k-means), time (equal-count bins along the first
    /// column), or a model file to start from.
    #[arg(long, default_value = "kmeans", value_name = "kmeans|time|MODEL_FILE")]
    pub init: String,
    /// Random seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Number of seeded starts; the best final likelihood is kept.
    #[arg(long, default_value_t = 1, value_name = "M")]
    pub n_init: usize,
    /// Maximum number of EM iterations.
    #[arg(long, default_value_t = 100, value_name = "N")]
    pub max_iter: usize,
    /// Stop when the average log-likelihood changes by less than this.
    #[arg(
        long,
        default_value_t = 1e-3,
        value_name = "T",
        allow_hyphen_values = true
    )]
    pub tol: f64,
    /// Added to every covariance diagonal in each M-step.
    #[arg(
        long,
        default_value_t = 1e-6,
        value_name = "R",
        allow_hyphen_values = true
    )]
    pub reg: f64,
}

/// Arguments of `stiffness gmm loglik`.
#[derive(Debug, Args)]
pub struct LoglikArgs {
    /// Model file (.json or .cbor).
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Data table with one column per model dimension.
    #[arg(long, value_name = "X.csv")]
    pub data: PathBuf,
}

fn check_model_path(path: &Path) -> Result<(), CliError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("json") || e.eq_ignore_ascii_case("cbor") => Ok(()),
        _ => Err(CliError::input(format!(
            "--out {}: a model file must end in .json or .cbor",
            path.display()
        ))),
    }
}

fn gmm_error(e: GmmError) -> CliError {
    match e {
        GmmError::SingularCovariance { .. }
        | GmmError::InvalidConfig(_)
        | GmmError::InvalidData(_)
        | GmmError::NoComponents
        | GmmError::DimensionMismatch { .. }
        | GmmError::NonFinite { .. } => CliError::input(e),
        other => CliError::other(other),
    }
}

/// Checks everything `gmm fit` can check before work, returning the config.
fn fit_config(args: &FitArgs, rows: usize, cols: usize) -> Result<EmConfig, CliError> {
    check_model_path(&args.out)?;
    if args.components == 0 {
        return Err(CliError::input("--components must be at least 1"));
    }
    if args.components > rows {
        return Err(CliError::input(format!(
            "--components {} exceeds the {rows} rows of {}",
            args.components,
            args.data.display()
        )));
    }
    if args.n_init == 0 {
        return Err(CliError::input("--n-init must be at least 1"));
    }
    if args.max_iter == 0 {
        return Err(CliError::input("--max-iter must be at least 1"));
    }
    if !(args.tol.is_finite() && args.tol >= 0.0) {
        return Err(CliError::input(format!(
            "--tol must be finite and >= 0 (got {})",
            args.tol
        )));
    }
    if !(args.reg.is_finite() && args.reg >= 0.0) {
        return Err(CliError::input(format!(
            "--reg must be finite and >= 0 (got {})",
            args.reg
        )));
    }
    let init = match args.init.as_str() {
        "kmeans" => Init::KMeans,
        "time" => Init::Time { column: 0 },
        path => {
            let p = Path::new(path);
            let (m, _) = read_gmm(p)?;
            if m.dim() != cols {
                return Err(CliError::input(format!(
                    "--init {path}: model has {} dimensions, {} has {cols} columns",
                    m.dim(),
                    args.data.display()
                )));
            }
            if m.n_components() != args.components {
                return Err(CliError::input(format!(
                    "--init {path}: model has {} components, --components is {}",
                    m.n_components(),
                    args.components
                )));
            }
            Init::Given(m)
        }
    };
    Ok(EmConfig {
        components: args.components,
        max_iter: args.max_iter,
        tol: args.tol,
        reg: args.reg,
        init,
        n_init: args.n_init,
        seed: args.seed,
    })
}

fn finite(name: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(CliError::other(format!(
            "{name} is {v}: some rows have zero density under every component"
        )))
    }
}

/// Runs `gmm fit`.
pub fn fit(args: &FitArgs) -> Result<(), CliError> {
    let table = read_table(&args.data)?;
    let cfg = fit_config(args, table.rows, table.cols)?;
    let data = table.to_mat();
    let start = Instant::now();
    let res = gmm_em::fit(data.as_ref(), &cfg).map_err(gmm_error)?;
    let fit_seconds = start.elapsed().as_secs_f64();
    let ll = finite("the average log-likelihood", res.avg_log_likelihood)?;
    let bic = gmm_em::bic(ll, table.rows, res.model.n_components(), res.model.dim());
    write_gmm(&args.out, &res.model, Some(&table.header))?;
    print_summary(&json!({
        "components": res.model.n_components(),
        "iterations": res.iterations,
        "converged": res.converged,
        "avg_log_likelihood": ll,
        "bic": bic,
        "fit_seconds": fit_seconds,
    }))
}

fn loglik_of(model: &GaussianMixture, args: &LoglikArgs) -> Result<(usize, f64), CliError> {
    let table = read_table(&args.data)?;
    if table.cols != model.dim() {
        return Err(CliError::input(format!(
            "{}: has {} columns, the model {} has {} dimensions",
            args.data.display(),
            table.cols,
            args.model.display(),
            model.dim()
        )));
    }
    let data = table.to_mat();
    let ll = model.avg_log_likelihood(data.as_ref()).map_err(gmm_error)?;
    Ok((table.rows, finite("the average log-likelihood", ll)?))
}

/// Runs `gmm loglik`.
pub fn loglik(args: &LoglikArgs) -> Result<(), CliError> {
    let (model, _) = read_gmm(&args.model)?;
    let (n, ll) = loglik_of(&model, args)?;
    print_summary(&json!({"n": n, "avg_log_likelihood": ll}))
}
