//! One module per command of docs/cli.md.

pub mod demos_csv;
pub mod gmm;
pub mod gmr;
pub mod joints;
pub mod learn;
pub mod model_io;
pub mod riccati;
pub mod surface;
