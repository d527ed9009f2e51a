//! Ctrl-C and `kill`, with real signals sent to the binary: the first SIGINT (SIGTERM) during a
//! render stops it after the passes done, writes their image — bit-identical to a render of
//! that many spp — and exits 130 (143); a signal outside the render's passes, or a second
//! one, exits at once leaving the previous outputs and no temporaries.

use crate::common::{dusk, endless_render, files_in, kill, spawn, stderr};
use dusk::film::exr_io::{read_exr_channels, read_exr_metadata};
use std::path::Path;
use std::time::Duration;

fn meta(path: &Path, key: &str) -> String {
    read_exr_metadata(path)
        .unwrap()
        .into_iter()
        .find(|(k, _)| k == key)
        .unwrap_or_else(|| panic!("{} has no {key}", path.display()))
        .1
}

/// A render far too long to finish (2^24 spp), stopped by `signal` after a second.
fn interrupted_render(dir: &Path, signal: &str, code: i32) -> u32 {
    let out = dir.join(format!("int-{signal}"));
    let child = endless_render(32, 16, &out);
    std::thread::sleep(Duration::from_millis(1500));
    kill(&child, signal);
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{signal}: {e}");
    let exr = out.with_extension("exr");
    let done: u32 = meta(&exr, "dusk.spp").parse().unwrap();
    assert!((1..16777216).contains(&done), "{done}");
    assert!(
        e.contains(&format!("interrupted after {done} of 16777216 spp")) && e.contains("wrote"),
        "{e}"
    );
    assert_eq!(
        meta(&exr, "dusk.interrupted"),
        format!("{signal} after {done} of 16777216 spp")
    );
    done
}

#[test]
fn the_first_signal_keeps_the_passes_done() {
    let dir = tempfile::tempdir().unwrap();
    let done = interrupted_render(dir.path(), "SIGINT", 130);
    // The image of the passes done is the image of a render of that many spp, bit for bit.
    let full = dir.path().join("full");
    let o = dusk(&[
        "render",
        "scenes/fig5.toml",
        "--width",
        "32",
        "--height",
        "16",
        "--spp",
        &done.to_string(),
        "--out",
        full.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let names = ["R", "G", "B", "stderr.R", "stderr.G", "stderr.B", "spp"];
    let a = read_exr_channels(&dir.path().join("int-SIGINT.exr"), &names).unwrap();
    let b = read_exr_channels(&full.with_extension("exr"), &names).unwrap();
    let bits = |c: &Vec<Vec<f32>>| c.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(&a),
        bits(&b),
        "the interrupted image differs from a {done}-spp render"
    );
    assert!(a[0].iter().any(|&v| v > 0.0));
    assert_eq!(
        std::fs::read(dir.path().join("int-SIGINT.png")).unwrap(),
        std::fs::read(full.with_extension("png")).unwrap()
    );

    // SIGTERM likewise, with its own status.
    interrupted_render(dir.path(), "SIGTERM", 143);
    assert!(
        files_in(dir.path()).iter().all(|f| !f.starts_with('.')),
        "{:?}",
        files_in(dir.path())
    );
}

/// A signal while the scene is prepared (a radiance guide is built before the first pass) and
/// two signals in a row both exit at once with 130, leave the previous EXR and PNG as they were
/// (or, if the second signal came after the set was renamed, a complete new pair) and no
/// temporary file.
#[test]
fn a_signal_outside_the_passes_or_a_second_one_stops_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sky");
    let out_s = out.to_str().unwrap();
    let old = |ext: &str| std::fs::read(out.with_extension(ext)).unwrap();
    let tiny = ["--width", "4", "--height", "2", "--spp", "1", "--out", out_s];
    let o = dusk(&[&["render", "scenes/fig5.toml"], &tiny[..]].concat());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (exr0, png0) = (old("exr"), old("png"));

    // During the guide's build (seconds at this resolution).
    let child = spawn(&[
        "render",
        "scenes/twilight-12.toml",
        "--set",
        "render.guide.resolution=[64,96,64,32]",
        "--out",
        out_s,
    ]);
    std::thread::sleep(Duration::from_millis(700));
    kill(&child, "SIGINT");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("SIGINT: stopped; no output written"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        (old("exr"), old("png")),
        (exr0.clone(), png0.clone()),
        "outputs replaced"
    );
    assert_eq!(files_in(dir.path()), ["sky.exr", "sky.png"]);

    // Twice during a render large enough that writing its images takes a while.
    let child = endless_render(512, 256, &out);
    std::thread::sleep(Duration::from_millis(1500));
    kill(&child, "SIGINT");
    std::thread::sleep(Duration::from_millis(30));
    kill(&child, "SIGINT");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert_eq!(files_in(dir.path()), ["sky.exr", "sky.png"], "a temporary was left");
    let (exr1, png1) = (old("exr"), old("png"));
    if exr1 != exr0 {
        // The set was renamed before the second signal: a whole new pair.
        assert_ne!(png1, png0, "a new EXR beside the old PNG");
        let check = dir.path().join("check.png");
        let t = dusk(&["tonemap", &format!("{out_s}.exr"), "--out", check.to_str().unwrap()]);
        assert_eq!(t.status.code(), Some(0), "{}", stderr(&t));
        assert_eq!(std::fs::read(&check).unwrap(), png1, "the PNG is not the EXR's");
    } else {
        assert_eq!(png1, png0, "a new PNG beside the old EXR");
    }
}
