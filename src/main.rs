//! The `georibbon` command-line tool.
fn main() {}
