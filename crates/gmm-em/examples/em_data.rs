//! Writes the EM benchmark problem for the command line: N rows of the data
//! of benches/em.rs (D = 6, K clusters) as a table, the start of every timed
//! EM as a model file, and prints the data's checksum (Σx and Σx², so that
//! a peer generating the same recipe can check it has the same data). Used
//! by `cargo xtask bench --compare` to time `stiffness gmm fit`.
//!
//! `cargo run --release -p gmm-em --example em_data -- N K DATA.csv START.json`

#![allow(missing_docs, clippy::unwrap_used, clippy::print_stdout)]

use std::fmt::Write as _;

#[path = "../benches/common/mod.rs"]
mod common;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [n, k, data, start] = &args[..] else {
        panic!("usage: em_data N K DATA.csv START.json");
    };
    let (n, k): (usize, usize) = (n.parse().unwrap(), k.parse().unwrap());
    let d = 6;
    let x = common::data(n, d, k);
    let mut text = String::with_capacity(n * d * 20);
    text.push_str("x0,x1,x2,x3,x4,x5\n");
    let (mut sum, mut sumsq) = (0.0, 0.0);
    for r in 0..n {
        for j in 0..d {
            let v = x[(r, j)];
            sum += v;
            sumsq += v * v;
            let sep = if j + 1 < d { ',' } else { '\n' };
            write!(text, "{v}{sep}").unwrap();
        }
    }
    std::fs::write(data, text).unwrap();
    let m = common::start(d, k);
    let row = |r: &[f64]| {
        let items: Vec<String> = r.iter().map(|v| v.to_string()).collect();
        format!("[{}]", items.join(","))
    };
    let means: Vec<String> = m.means().iter().map(|v| row(v)).collect();
    let covs: Vec<String> = (0..k)
        .map(|c| {
            let s = m.covariance(c);
            let rows: Vec<String> = (0..d)
                .map(|i| row(&(0..d).map(|j| s[(i, j)]).collect::<Vec<_>>()))
                .collect();
            format!("[{}]", rows.join(","))
        })
        .collect();
    let json = format!(
        "{{\"format\":\"gmm\",\"version\":1,\"weights\":{},\"means\":[{}],\"covariances\":[{}]}}\n",
        row(m.weights()),
        means.join(","),
        covs.join(",")
    );
    std::fs::write(start, json).unwrap();
    println!("{{\"n\": {n}, \"sum\": {sum}, \"sumsq\": {sumsq}}}");
}
