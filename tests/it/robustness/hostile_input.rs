//! What a hostile-input run of the newer commands found, one test each: huge sample counts,
//! degenerate sweeps, blocked or stale outputs, signals during the write, merges over their
//! own inputs or across builds, and the right words in polar night.

use crate::common::{dusk, endless_render, files_in, kill, stderr};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

/// A cheap sweep of fig8: coarse precision.
const CHEAP: [&str; 7] = [
    "scenes/fig8.toml",
    "--rel-error",
    "0.2",
    "--min-samples",
    "1024",
    "--max-samples",
    "4096",
];

/// A cheap sweep into `out` with `extra` flags (tiny frames unless they say otherwise).
fn twilight(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["twilight", "--out", out.to_str().unwrap()];
    args.extend(CHEAP);
    if !extra.contains(&"--frame-size") {
        args.extend(["--frame-size", "8", "--frame-spp", "1"]);
    }
    args.extend(extra);
    dusk(&args)
}

/// Item 1: the documented maximum of `probe --samples` (2⁴⁰) starts and runs within a 1.5 GB
/// address space (its bookkeeping alone once asked for 6 GB and aborted), until stopped.
#[test]
fn the_largest_probe_sample_count_runs_in_bounded_memory() {
    let bin = env!("CARGO_BIN_EXE_dusk");
    let mut child = Command::new("sh")
        .args([
            "-c",
            &format!("ulimit -v 1500000 && exec {bin} probe --samples 1099511627776 --threads 2"),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(2500));
    let early = child.try_wait().unwrap();
    if early.is_none() {
        kill(&child, "TERM");
    }
    let o = child.wait_with_output().unwrap();
    assert!(early.is_none(), "ended by itself: {:?} {}", o.status, stderr(&o));
    assert_eq!(o.status.code(), Some(143), "{}", stderr(&o));
}

/// Item 2: a step so small that its count overflows is refused, naming `--step` and the range.
#[test]
fn a_vanishing_twilight_step_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tw");
    let o = twilight(&out, &["--step", "1e-300"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("--step 1e-300") && e.contains("at most 2000") && e.contains("--step at least"),
        "{e}"
    );
    assert!(!out.exists());
}

/// Item 3: every output is checked before the sweep: a `twilight.csv` or `frames` that cannot
/// be written is bad input (exit 2) found at once, with nothing written.
#[test]
fn a_sweep_checks_every_output_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    for blocked in ["twilight.csv", "frames/step-000.png"] {
        let out = dir.path().join(blocked.replace(['/', '.'], "_"));
        std::fs::create_dir_all(out.join(blocked)).unwrap();
        let o = twilight(&out, &["--from", "0", "--to", "-1"]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{blocked}: {e}");
        assert!(e.contains(blocked), "{blocked}: {e}");
        assert!(!out.join("summary.json").exists());
    }
    // A file where the frames directory goes.
    let out = dir.path().join("frames_file");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("frames"), "mine").unwrap();
    let o = twilight(&out, &["--from", "0", "--to", "-1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("frames"), "{}", stderr(&o));
    assert_eq!(files_in(&out), ["frames"]);
}

/// Item 4: SIGHUP (a dropped ssh session) and SIGQUIT are handled like SIGTERM: the first stops
/// the render and writes its passes, the second (during that write) removes the temporaries
/// and exits with 128 + the signal; no hidden `.out.exr.<pid>.tmp` is left.
#[test]
fn sighup_and_sigquit_leave_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sky");
    let child = endless_render(512, 256, &out);
    std::thread::sleep(Duration::from_millis(1500));
    kill(&child, "HUP");
    std::thread::sleep(Duration::from_millis(30));
    kill(&child, "QUIT");
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    // 129 if the images were written before SIGQUIT came, else 131.
    assert!(matches!(o.status.code(), Some(129) | Some(131)), "{:?}: {e}", o.status);
    assert!(e.contains("SIGHUP"), "{e}");
    let names = files_in(dir.path());
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
}

/// Item 5: a place without a date would be ignored: refused (clap itself let `--lat` and
/// `--lon` through beside an elevation flag such as `--to`).
#[test]
fn a_place_without_a_date_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tw");
    for extra in [
        &["--lat", "60", "--lon", "10", "--to", "-1"][..],
        &["--lat", "60", "--lon", "10", "--from", "0", "--to", "-1", "--step", "1"][..],
        &["--lat", "60", "--lon", "10"][..],
        &["--lat", "60"][..],
        &["--alt", "100"][..],
    ] {
        let o = twilight(&out, extra);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {e}");
        assert!(e.contains("--date"), "{extra:?}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(!out.exists());
    }
}

/// Item 6: a shorter sweep into the `--out` of a longer one leaves only its own frames (and the
/// user's own files).
#[test]
fn a_shorter_sweep_removes_the_stale_frames() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tw");
    let o = twilight(&out, &["--from", "0", "--to", "-2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("frames/step-002.png").is_file());
    std::fs::write(out.join("frames/notes.txt"), "mine").unwrap();
    let o = twilight(&out, &["--from", "0", "--to", "-1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        files_in(&out.join("frames")),
        [
            "notes.txt",
            "step-000.exr",
            "step-000.png",
            "step-001.exr",
            "step-001.png"
        ]
    );
    // Without frames, the frame outputs of before go too.
    let o = twilight(&out, &["--from", "0", "--to", "-1", "--frame-size", "0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(files_in(&out.join("frames")), ["notes.txt"]);
    for gone in ["strip.png", "contact.png", "animation.png"] {
        assert!(!out.join(gone).exists(), "{gone}");
    }
    assert!(out.join("twilight.csv").is_file() && out.join("summary.json").is_file());
}

/// Renders part `i` of 2 of a tiny fig5 into `dir/name.exr`.
fn part(dir: &Path, name: &str, i: u32) -> PathBuf {
    let p = dir.join(name);
    crate::common::render_fig5(&p, (8, 4), 8, &["--part", &format!("{i}/2")]);
    p.with_extension("exr")
}

/// `dusk merge a b --out out`.
fn merge(a: &Path, b: &Path, out: &Path) -> std::process::Output {
    dusk(&[
        "merge",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

/// Item 7: a merge whose output is one of its parts is refused; the part stays as it was.
#[test]
fn a_merge_never_writes_over_a_part() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (p0, p1) = (part(d, "p0", 0), part(d, "p1", 1));
    let before = std::fs::read(&p0).unwrap();
    for out in [d.join("p0"), d.join("p0.exr"), d.join(".").join("p1")] {
        let o = merge(&p0, &p1, &out);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{}: {e}", out.display());
        assert!(e.contains("over the part"), "{e}");
    }
    assert_eq!(std::fs::read(&p0).unwrap(), before);
    assert!(!d.join("p0.png").exists() && !d.join("p1.png").exists());
}

/// Item 8: in polar night the Sun never climbs to the horizon: the summary says so, not that it
/// never gets that low.
#[test]
fn polar_night_says_the_sun_does_not_get_that_high() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("polar");
    // 80° N at the December solstice: the Sun peaks near −13.4°.
    let o = twilight(
        &out,
        &[
            "--date",
            "2026-12-21",
            "--lat",
            "80",
            "--lon",
            "0",
            "--minutes",
            "120",
            "--frame-size",
            "0",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let g = &summary["ends_geometric"];
    for name in ["sunset", "civil", "nautical"] {
        assert_eq!(g[name], "none (the Sun does not get that high)", "{name}: {g}");
    }
    // It does dip below −18° that evening.
    assert!(
        dusk::astro::parse_utc(g["astronomical"].as_str().unwrap()).is_ok(),
        "{g}"
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("does not get that high") && !text.contains("that low"),
        "{text}"
    );
}

/// Item 9: parts of different builds (same version number) are not merged.
#[test]
fn parts_of_different_builds_do_not_merge() {
    use dusk::film::partial::{read_partial_exr, write_partial_exr};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (p0, p1) = (part(d, "p0", 0), part(d, "p1", 1));
    // p1 as another build of the same version would write it: same samples, another build.
    let other = d.join("other.exr");
    let read = read_partial_exr(&p1).unwrap();
    let mut meta: Vec<(String, String)> = read.metadata.clone();
    meta.retain(|(k, _)| k != "kind" && k != "build");
    meta.push(("build".into(), "0123456789abcdef".into()));
    let meta: Vec<(&str, String)> = meta.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
    let mut film = dusk::film::Film::new(read.width, read.height).with_layers(read.layered);
    film.sums = read.sums.clone();
    film.resolve();
    write_partial_exr(&film, &other, &meta).unwrap();
    let ok = merge(&p0, &p1, &d.join("ok"));
    assert!(ok.status.success(), "{}", stderr(&ok));
    let o = merge(&p0, &other, &d.join("bad"));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("dusk build 0123456789abcdef") && e.contains("other.exr"),
        "{e}"
    );
    assert!(!d.join("bad.exr").exists());
}

/// Item 10: an interrupted render whose images cannot be written (here: its directory was
/// removed meanwhile) still exits 128 + the signal, saying nothing was written.
#[test]
fn an_interrupted_render_that_cannot_be_written_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    let child = endless_render(32, 16, &sub.join("sky"));
    std::thread::sleep(Duration::from_millis(1500));
    std::fs::remove_dir_all(&sub).unwrap();
    kill(&child, "INT");
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{e}");
    assert!(
        e.contains("SIGINT: interrupted after") && e.contains("nothing written"),
        "{e}"
    );
}
