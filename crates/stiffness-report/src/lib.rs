//! A self-contained HTML report of a learned stiffness model.
//!
//! (Crate documentation and example are written with the implementation.)

mod input;

pub use input::{ArmSnapshot, DemoMarkers, Ellipse2, Grid, JointVariable, ReportInput};
