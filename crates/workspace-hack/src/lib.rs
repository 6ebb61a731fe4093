//! Build-time only, no code: depending on this crate gives a member built on
//! its own (`cargo run -p xtask`, maturin's build of the Python wheel) the
//! dependency features of the whole workspace, so that `cargo test
//! --workspace` and those builds share their compiled dependencies instead of
//! compiling them again with other features. The list and why it exists are
//! in this crate's Cargo.toml; `cargo xtask ci` checks it is complete.
