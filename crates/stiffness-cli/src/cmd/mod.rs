//! One module per command (docs/cli.md), and the shared readers and checks.

pub mod compare;
pub mod components;
pub mod files;
pub mod gains;
pub mod gmm;
pub mod gmr;
pub mod import;
pub mod joints;
pub mod learn;
pub mod learn_limits;
pub mod recordings;
pub mod riccati;
pub mod simulate;
pub mod surface;
