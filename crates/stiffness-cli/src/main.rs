//! The `stiffness` binary: a thin shell around [`stiffness_cli::main_entry`]
//! (see the library's docs and docs/cli.md).

fn main() -> std::process::ExitCode {
    stiffness_cli::main_entry()
}
