//! `cargo xtask regress [--filter S] [--bin PATH] [--cases DIR] [--timeout S] [--keep]`,
//! `cargo xtask bench [--quick] [-p CRATE]... | --compare [--quick] [--runs N]`,
//! `cargo xtask ci`,
//! `cargo xtask fuzz [--seconds N] [--target NAME]... [--seed S] [--bin PATH]`,
//! `cargo xtask shots DIR [--bin PATH] [--docs]`,
//! `cargo xtask capi --header | --check-header | --prefix DIR [--debug] [--example [--bin PATH]]`,
//! `cargo xtask python [--keep-venv] [--release] [-- PYTEST ARGS]`.

use std::path::PathBuf;
use std::process::ExitCode;

use xtask::tasks::{Regress, ci, regress};

const USAGE: &str =
    "usage: cargo xtask regress [--filter S] [--bin PATH] [--cases DIR] [--timeout S] [--keep]
       cargo xtask bench [--quick] [-p CRATE]...
       cargo xtask bench --compare [--quick] [--runs N]
       cargo xtask ci
       cargo xtask features   (xtask and the Python wheel share the workspace's dependency features)
       cargo xtask fuzz [--seconds N] [--target NAME]... [--seed S] [--bin PATH]
       cargo xtask shots DIR [--bin PATH] [--docs]
       cargo xtask capi --header | --check-header
       cargo xtask capi --prefix DIR [--debug] [--example [--bin PATH]]
       cargo xtask python [--keep-venv] [--release] [-- PYTEST ARGS]";

fn value(args: &mut impl Iterator<Item = String>, flag: &str) -> Result<String, String> {
    args.next().ok_or_else(|| format!("{flag} needs a value"))
}

fn run() -> Result<bool, String> {
    let mut args = std::env::args().skip(1);
    let task = args.next().ok_or_else(|| USAGE.to_string())?;
    match task.as_str() {
        "regress" => {
            let mut r = Regress::default();
            while let Some(a) = args.next() {
                match a.as_str() {
                    "--filter" => r.filter = value(&mut args, &a)?,
                    "--bin" => r.bin = Some(PathBuf::from(value(&mut args, &a)?)),
                    "--cases" => r.cases = Some(PathBuf::from(value(&mut args, &a)?)),
                    "--timeout" => {
                        let v = value(&mut args, &a)?;
                        r.timeout = Some(
                            v.parse()
                                .map_err(|_| format!("--timeout {v}: not a number"))?,
                        );
                    }
                    "--keep" => r.keep = true,
                    other => return Err(format!("unknown argument {other}\n{USAGE}")),
                }
            }
            regress(&r)
        }
        "bench" => xtask::bench::run(args),
        "ci" => ci(),
        "features" => xtask::features::check().map(|()| true),
        "fuzz" => xtask::fuzz::fuzz(&xtask::fuzz::parse_args(args)?),
        "shots" => xtask::shots::run(args),
        "capi" => xtask::capi::run(&xtask::capi::parse_args(args)?),
        "python" => xtask::python::python(&xtask::python::parse_args(args)?),
        "-h" | "--help" | "help" => {
            eprintln!("{USAGE}");
            Ok(true)
        }
        other => Err(format!("unknown task {other}\n{USAGE}")),
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
