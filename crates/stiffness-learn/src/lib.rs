//! Learning the stiffness of a soft continuum arm from demonstrations.
//!
//! (Crate documentation and example are written with the implementation.)
