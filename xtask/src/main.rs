//! Project tasks (written by the xtask helper).
fn main() {}
