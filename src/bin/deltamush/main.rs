//! The `deltamush` command-line tool. OWNER: glTF/CLI helper (issue 5).
fn main() {}
