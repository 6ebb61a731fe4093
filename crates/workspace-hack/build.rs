//! Empty: it exists so that Cargo resolves the `[build-dependencies]` of
//! this crate (the host-side feature set, see Cargo.toml).

fn main() {}
