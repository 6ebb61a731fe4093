//! Writes the GMR benchmark problem for the command line: the mixture of
//! benches/gmr.rs as a model file and `n` of its queries as a table (used
//! by `cargo xtask bench --compare` to time `stiffness gmr`).
//!
//! `cargo run --release -p gmr --example gmr_data -- N MODEL.json QUERIES.csv`

#![allow(missing_docs, clippy::unwrap_used, clippy::print_stdout)]

use std::fmt::Write as _;

#[path = "../benches/common/mod.rs"]
mod common;

/// The model file of docs/cli.md, written out by hand (Rust's `{}` prints
/// the shortest decimal that reads back to the same `f64`).
pub fn model_json(m: &gmm_em::GaussianMixture) -> String {
    let list = |v: &mut dyn Iterator<Item = String>| v.collect::<Vec<_>>().join(",");
    let row = |r: &[f64]| format!("[{}]", list(&mut r.iter().map(|v| v.to_string())));
    let d = m.dim();
    let covs = (0..m.n_components()).map(|k| {
        let c = m.covariance(k);
        let rows = (0..d).map(|i| row(&(0..d).map(|j| c[(i, j)]).collect::<Vec<_>>()));
        format!("[{}]", rows.collect::<Vec<_>>().join(","))
    });
    format!(
        "{{\"format\":\"gmm\",\"version\":1,\"weights\":{},\"means\":[{}],\"covariances\":[{}]}}\n",
        row(m.weights()),
        list(&mut m.means().iter().map(|v| row(v))),
        list(&mut covs.into_iter())
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [n, model, queries] = &args[..] else {
        panic!("usage: gmr_data N MODEL.json QUERIES.csv");
    };
    let n: usize = n.parse().unwrap();
    std::fs::write(model, model_json(&common::mixture())).unwrap();
    let mut text = String::from("x0,x1\n");
    for q in common::queries(n).chunks_exact(2) {
        writeln!(text, "{},{}", q[0], q[1]).unwrap();
    }
    std::fs::write(queries, text).unwrap();
    println!("{{\"queries\": {n}}}");
}
