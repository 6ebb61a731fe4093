//! Fit Gaussian mixtures with 1 to 5 components to the numeric columns of a
//! CSV file and choose K by BIC.
//!
//! `cargo run -p gmm-em --example gmm_from_csv -- [FILE.csv]`
//!
//! Without an argument it reads `examples/data/three_blobs.csv` (300 points
//! drawn from three 2-D Gaussians) and checks that BIC picks K = 3.

#![allow(clippy::print_stdout, reason = "an example prints its results")]

use std::error::Error;

use faer::Mat;
use gmm_em::{EmConfig, Init, fit};

const SAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/data/three_blobs.csv");

/// Reads a CSV table with a header line into an N x D matrix.
fn read_csv(path: &str) -> Result<(Vec<String>, Mat<f64>), Box<dyn Error>> {
    let mut reader = csv::Reader::from_path(path)?;
    let columns: Vec<String> = reader.headers()?.iter().map(str::to_string).collect();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record?;
        let row = record
            .iter()
            .enumerate()
            .map(|(j, field)| {
                field
                    .trim()
                    .parse::<f64>()
                    .map_err(|e| format!("{path}: row {}, column {}: {e}", i + 1, columns[j]))
            })
            .collect::<Result<Vec<f64>, _>>()?;
        rows.push(row);
    }
    let data = Mat::from_fn(rows.len(), columns.len(), |i, j| rows[i][j]);
    Ok((columns, data))
}

fn main() -> Result<(), Box<dyn Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| SAMPLE.to_string());
    let (columns, data) = read_csv(&path)?;
    println!("{path}: {} rows, columns {columns:?}", data.nrows());

    let mut best: Option<(usize, f64)> = None;
    for k in 1..=5 {
        let cfg = EmConfig {
            components: k,
            init: Init::KMeans,
            n_init: 3,
            seed: 7,
            ..EmConfig::default()
        };
        let res = fit(data.as_ref(), &cfg)?;
        let bic = res.model.bic(data.as_ref())?;
        println!(
            "K = {k}: {:>3} EM iterations, average log-likelihood {:8.4}, BIC {bic:9.2}",
            res.iterations, res.avg_log_likelihood
        );
        if best.is_none_or(|(_, b)| bic < b) {
            best = Some((k, bic));
        }
    }
    let (k, bic) = best.ok_or("no model was fitted")?;
    println!("lowest BIC: K = {k} ({bic:.2})");
    if path == SAMPLE && k != 3 {
        return Err(format!("the sample data has three clusters, BIC chose {k}").into());
    }
    Ok(())
}
