//! Helpers shared by the end-to-end tests of the `dusk` binary.

use std::process::{Command, Output};

/// Runs the `dusk` binary with `args`.
pub fn dusk(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dusk"))
        .args(args)
        .output()
        .expect("run dusk")
}

/// Its standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
