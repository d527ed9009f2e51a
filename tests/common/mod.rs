//! Helpers shared by the end-to-end tests of the `dusk` binary.

use std::process::{Child, Command, Output, Stdio};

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

/// Starts the `dusk` binary with `args`, its output piped.
#[allow(dead_code)]
pub fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_dusk"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start dusk")
}

/// Sends `signal` (a name: `SIGINT`, `HUP`, …) to `child`.
#[allow(dead_code)]
pub fn kill(child: &Child, signal: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("run kill")
        .success();
    assert!(ok, "kill -{signal} failed");
}
