//! Helpers shared by the end-to-end tests of the `dusk` binary.

pub mod fuzz;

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

/// The names of the entries of `dir` (hidden ones included), sorted.
#[allow(dead_code)]
pub fn files_in(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
