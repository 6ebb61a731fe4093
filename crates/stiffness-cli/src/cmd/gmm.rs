//! `stiffness gmm fit` and `stiffness gmm loglik` (docs/cli.md).

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use gmm_em::{Criterion, EmConfig, GaussianMixture, GmmError, Init, Selection, WarmStart};
use serde_json::json;

use crate::cmd::components::{Components, parse_components};
use crate::cmd::files::{read_gmm, read_table, write_gmm};
use crate::output::{check_out_file, print_summary};
use crate::table::Table;
use crate::{CliError, limits, memory};

/// Arguments of `stiffness gmm fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// Data table; every column is a dimension of the model.
    #[arg(long, value_name = "X.csv")]
    pub data: PathBuf,
    /// Number of components K, or `auto` / `auto:MIN-MAX`: fit every K in
    /// MIN..=MAX (default 5-40, MAX capped at the rows) and keep the lowest BIC.
    /// Range: 1 to 1000 (and at most the rows of X.csv).
    #[arg(long, value_name = "K|auto|auto:MIN-MAX")]
    pub components: String,
    /// Output model (.json or .cbor).
    #[arg(long, value_name = "MODEL")]
    pub out: PathBuf,
    /// kmeans (k-means++ then k-means), time (equal-count bins along the first
    /// column), or a model file to start from.
    #[arg(long, default_value = "kmeans", value_name = "kmeans|time|MODEL_FILE")]
    pub init: String,
    /// Random seed. Range: 0 to 18446744073709551615.
    #[arg(long, default_value_t = 0, value_name = "S")]
    pub seed: u64,
    /// Number of seeded starts; the best final likelihood is kept. Range: 1 to 100.
    #[arg(long, default_value_t = 1, value_name = "M")]
    pub n_init: usize,
    /// Maximum number of EM iterations. Range: 1 to 10000.
    #[arg(long, default_value_t = 100, value_name = "N")]
    pub max_iter: usize,
    /// Stop when the average log-likelihood changes by less than this.
    /// Range: 0 to 1e10.
    #[arg(
        long,
        default_value_t = 1e-3,
        value_name = "T",
        allow_hyphen_values = true
    )]
    pub tol: f64,
    /// Added to every covariance diagonal in each M-step. Range: 0 to 1e100.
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

/// Classifies a `gmm-em` error by cause: the data or the options (exit
/// status 2, naming the data file) or anything else.
fn gmm_error(e: GmmError, data: &str) -> CliError {
    match e {
        GmmError::SingularCovariance { .. }
        | GmmError::InvalidConfig(_)
        | GmmError::InvalidData(_)
        | GmmError::NoComponents
        | GmmError::DimensionMismatch { .. }
        | GmmError::NonFinite { .. } => CliError::input_at(data, e),
        other => CliError::other(other),
    }
}

/// Checks `--components` against the rows of the data: K (or MIN) must not
/// exceed them; MAX is capped there with a warning.
fn fit_components(
    c: Components,
    text: &str,
    rows: usize,
    data: &Path,
) -> Result<Components, CliError> {
    let too_many = |k: usize| {
        CliError::input(format!(
            "--components {text}: {k} exceeds the {rows} rows of {}",
            data.display()
        ))
    };
    match c {
        Components::Fixed(k) if k > rows => Err(too_many(k)),
        Components::Auto { min, .. } if min > rows => Err(too_many(min)),
        Components::Auto { min, max } if max > rows => {
            eprintln!("warning: --components {text}: MAX capped at the {rows} rows");
            Ok(Components::Auto { min, max: rows })
        }
        c => Ok(c),
    }
}

/// Checks the options of `gmm fit` that need no data: the output path and
/// every numeric option's range (docs/limits.md).
fn check_fit_options(args: &FitArgs) -> Result<Components, CliError> {
    check_model_path(&args.out)?;
    check_out_file("--out", &args.out)?;
    let components = parse_components(&args.components, &limits::GMM_COMPONENTS)?;
    limits::SEED.check_int(args.seed)?;
    limits::GMM_N_INIT.check_int(args.n_init)?;
    limits::GMM_MAX_ITER.check_int(args.max_iter)?;
    limits::GMM_TOL.check_real(args.tol)?;
    limits::GMM_REG.check_real(args.reg)?;
    Ok(components)
}

/// Checks what `gmm fit` can check once the data is read (after
/// [`check_fit_options`]), returning the config (its `components` is MIN for
/// `auto`) and the components to fit.
fn fit_config(
    args: &FitArgs,
    components: Components,
    rows: usize,
    cols: usize,
) -> Result<(EmConfig, Components), CliError> {
    let components = fit_components(components, &args.components, rows, &args.data)?;
    let k = match components {
        Components::Fixed(k) => k,
        Components::Auto { min, .. } => min,
    };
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
            if let Components::Auto { .. } = components {
                return Err(CliError::input(format!(
                    "--init {path}: a given model fixes K, so --components {} cannot choose it",
                    args.components
                )));
            }
            if m.n_components() != k {
                return Err(CliError::input(format!(
                    "--init {path}: model has {} components, --components is {k}",
                    m.n_components(),
                )));
            }
            Init::Given(m)
        }
    };
    memory::check(
        &format!(
            "--components {} with {rows} rows of {cols} columns",
            args.components
        ),
        memory::gmm_fit(rows, cols, components.max()),
    )?;
    let cfg = EmConfig {
        components: k,
        max_iter: args.max_iter,
        tol: args.tol,
        reg: args.reg,
        init,
        n_init: args.n_init,
        seed: args.seed,
    };
    Ok((cfg, components))
}

/// The average log-likelihood when it is finite; otherwise the error names
/// the first row of `table` that has zero density under every component of
/// `model` (a row too far from the model for `f64`): bad input.
fn finite_loglik(
    ll: f64,
    model: &GaussianMixture,
    table: &Table,
    model_name: &str,
) -> Result<f64, CliError> {
    if ll.is_finite() {
        return Ok(ll);
    }
    let data = table.to_mat();
    let row = model
        .log_density_batch(data.as_ref())
        .ok()
        .and_then(|d| d.iter().position(|v| !v.is_finite()));
    Err(match row {
        Some(i) => CliError::input(format!(
            "{}: line {}: the row has zero density under every component of {model_name} \
             (it lies too far from all of them for double precision)",
            table.source,
            table.lines.get(i).copied().unwrap_or(i + 2)
        )),
        None => CliError::other(format!(
            "the average log-likelihood of {} is {ll}",
            table.source
        )),
    })
}

/// Runs `gmm fit`.
pub fn fit(args: &FitArgs) -> Result<(), CliError> {
    let components = check_fit_options(args)?;
    memory::check_input_file("--data", &args.data, memory::CSV_FACTOR)?;
    let table = read_table(&args.data)?;
    let (cfg, components) = fit_config(args, components, table.rows, table.cols)?;
    let data = table.to_mat();
    let gmm_err = |e| gmm_error(e, &table.source);
    let start = Instant::now();
    let (res, selection) = match components {
        Components::Fixed(_) => (gmm_em::fit(data.as_ref(), &cfg).map_err(gmm_err)?, None),
        Components::Auto { min, max } => {
            let sel = Selection {
                range: min..=max,
                criterion: Criterion::Bic,
                em: cfg,
                warm_start: WarmStart::Chain,
            };
            let r = gmm_em::select_components(data.as_ref(), &sel).map_err(gmm_err)?;
            (r.fit, Some((r.criterion, r.scores, r.chosen)))
        }
    };
    let fit_seconds = start.elapsed().as_secs_f64();
    let ll = finite_loglik(
        res.avg_log_likelihood,
        &res.model,
        &table,
        "the fitted model",
    )?;
    let bic = gmm_em::bic(ll, table.rows, res.model.n_components(), res.model.dim());
    let selection = match selection {
        None => None,
        Some((criterion, scores, chosen)) => {
            let mut map = serde_json::Map::new();
            for (k, score) in scores {
                if !score.is_finite() {
                    return Err(CliError::other(format!(
                        "the BIC score of K = {k} is {score}"
                    )));
                }
                map.insert(k.to_string(), json!(score));
            }
            Some(json!({"criterion": criterion.name(), "scores": map, "chosen": chosen}))
        }
    };
    write_gmm(&args.out, &res.model, Some(&table.header))?;
    let mut summary = json!({
        "components": res.model.n_components(),
        "iterations": res.iterations,
        "converged": res.converged,
        "avg_log_likelihood": ll,
        "bic": bic,
        "fit_seconds": fit_seconds,
    });
    if let (Some(sel), Some(obj)) = (selection, summary.as_object_mut()) {
        obj.insert("selection".into(), sel);
    }
    print_summary(&summary)
}

fn loglik_of(model: &GaussianMixture, args: &LoglikArgs) -> Result<(usize, f64), CliError> {
    memory::check_input_file("--data", &args.data, memory::CSV_FACTOR)?;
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
    memory::check(
        &format!(
            "{} rows of {} with {} components",
            table.rows,
            table.source,
            model.n_components()
        ),
        memory::gmm_loglik(table.rows, table.cols, model.n_components()),
    )?;
    let data = table.to_mat();
    let ll = model
        .avg_log_likelihood(data.as_ref())
        .map_err(|e| gmm_error(e, &table.source))?;
    let name = args.model.display().to_string();
    Ok((table.rows, finite_loglik(ll, model, &table, &name)?))
}

/// Runs `gmm loglik`.
pub fn loglik(args: &LoglikArgs) -> Result<(), CliError> {
    let (model, _) = read_gmm(&args.model)?;
    let (n, ll) = loglik_of(&model, args)?;
    print_summary(&json!({"n": n, "avg_log_likelihood": ll}))
}
