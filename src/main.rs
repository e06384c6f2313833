//! The `illum` command line.
fn main() {}
