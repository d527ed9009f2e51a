//! Helpers shared by the end-to-end tests of the `dusk` binary.

pub mod fuzz;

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
pub fn files_in(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Starts the `dusk` binary with `args`, its output piped.
pub fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_dusk"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start dusk")
}

/// Sends `signal` (a name: `SIGINT`, `HUP`, …) to `child`.
pub fn kill(child: &Child, signal: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("run kill")
        .success();
    assert!(ok, "kill -{signal} failed");
}

/// Starts a render of fig5 at `width × height` far too long to finish (2²⁴ spp) into `out`:
/// for signals sent while it runs.
pub fn endless_render(width: u32, height: u32, out: &std::path::Path) -> Child {
    let (w, h) = (width.to_string(), height.to_string());
    spawn(&[
        "render",
        "scenes/fig5.toml",
        "--width",
        &w,
        "--height",
        &h,
        "--spp",
        "16777216",
        "--out",
        out.to_str().unwrap(),
    ])
}

/// Renders fig5 at `width × height` with `spp` into `out` (with `extra` flags) and checks that
/// it succeeded.
pub fn render_fig5(out: &std::path::Path, (width, height): (u32, u32), spp: u32, extra: &[&str]) {
    let (w, h, n) = (width.to_string(), height.to_string(), spp.to_string());
    let mut args = vec!["render", "scenes/fig5.toml", "--width", &w, "--height", &h, "--spp", &n];
    args.extend(extra);
    args.extend(["--out", out.to_str().unwrap()]);
    let o = dusk(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
