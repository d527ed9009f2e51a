//! Hostile but realistic input (issue 14's audit), through the binary: every case exits with
//! status 2 and one line on stderr naming the flag or key, the value and what is allowed, prints
//! nothing on stdout and writes nothing; outputs are written as a set; references are checked
//! before any work. Each case here failed before the fix (hung, aborted, exited 0 or 1, wrote
//! files, or printed several lines).

use crate::common::{dusk, files_in, stderr};
use dusk::film::exr_io::{read_exr_channels, read_exr_metadata};
use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};

fn one_line_exit_2(o: &Output, args: &[&str], wants: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{args:?}: not one line: {e:?}");
    assert!(e.starts_with("error: "), "{args:?}: {e:?}");
    // Numbers are written readably (1e308 once printed with 309 digits).
    assert!(e.len() < 400, "{args:?}: {} characters: {e:?}", e.len());
    for w in wants {
        assert!(e.contains(w), "{args:?}: {e:?} lacks {w:?}");
    }
    assert!(
        o.stdout.is_empty(),
        "{args:?}: printed {:?}",
        String::from_utf8_lossy(&o.stdout)
    );
}

/// Flags and values out of range, and scene values that passed validation but broke the
/// render: each one line, exit 2, quickly (several used to run forever or exhaust memory).
#[test]
fn hostile_flags_and_values_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap().to_string();
    let out = format!("{d}/img");
    let conv = format!("{d}/conv");
    let sub = format!("{d}/sub/");
    let s = "scenes/fig5.toml";
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        // 2, 3: sizes and counts.
        (
            vec![
                "render", s, "--width", "65536", "--height", "65536", "--spp", "1", "--out", &out,
            ],
            vec!["camera.width × camera.height", "4294967296", "2^28"],
        ),
        (
            vec!["render", s, "--width", "1000000000", "--height", "1", "--out", &out],
            vec!["--width", "1000000000", "from 1 to 65536"],
        ),
        (
            vec!["converge", s, "--max-spp", "2147483649", "--out", &conv],
            vec!["--max-spp", "2147483649", "from 1 to 16777216"],
        ),
        (
            vec!["probe", s, "--samples", "18446744073709551615"],
            vec!["--samples", "18446744073709551615", "from 2 to 1099511627776"],
        ),
        (
            vec!["compare", s, "--seconds", "inf", "--out", &conv],
            vec!["--seconds", "inf", "1000000"],
        ),
        (
            vec!["probe", s, "--threads", "100000"],
            vec!["--threads", "100000", "from 1 to 1024"],
        ),
        (vec!["probe", "/dev/zero"], vec!["/dev/zero", "larger than 1 MiB"]),
        (
            vec!["render", s, "--set", "render.spp=4294967295", "--out", &out],
            vec!["render.spp", "4294967295", "2^24"],
        ),
        // 4: values that passed validation and gave NaN or overflowed.
        (
            vec![
                "probe",
                s,
                "--set",
                "atmosphere.constituent.0.density.top_altitude_m=1e160",
            ],
            vec!["atmosphere.constituent.0.density.top_altitude_m", "1e160", "±1e9 m"],
        ),
        (
            vec![
                "probe",
                s,
                "--set",
                "atmosphere.constituent.0.density={type=\"tent\",bottom_altitude_m=-1e300,peak_altitude_m=1000.0,top_altitude_m=2000.0}",
            ],
            vec!["bottom_altitude_m", "-1e300", "±1e9 m"],
        ),
        (
            vec!["probe", s, "--set", "planet.radius_m=1e308"],
            vec!["planet.radius_m", "1e308", "between 1000 m and 1e10 m"],
        ),
        (
            vec!["probe", s, "--set", "atmosphere.top_altitude_m=1e12"],
            vec!["atmosphere.top_altitude_m", "1e12", "at most 1e7 m"],
        ),
        (
            vec!["probe", s, "--set", "camera.altitude_m=1e200"],
            vec!["camera.altitude_m", "1e200", "at most 1e9 m"],
        ),
        (
            vec![
                "probe",
                s,
                "--set",
                "atmosphere.constituent.0.scattering.number_density_m3=-1",
            ],
            vec!["number_density_m3", "-1", "≥ 0"],
        ),
        (vec!["probe", s, "--azimuth", "nan"], vec!["--azimuth", "NaN", "finite"]),
        // 7: keys that were silently ignored; the seed range.
        (
            vec![
                "probe",
                s,
                "--set",
                "atmosphere.constituent.0.phase={type=\"rayleigh\",g=0.9}",
            ],
            vec!["rayleigh", "g = 0.9", "takes no parameters"],
        ),
        (
            vec![
                "probe",
                s,
                "--set",
                "atmosphere.constituent.0.phase={type=\"isotropic\",anything=\"goes\"}",
            ],
            vec!["unknown field", "anything"],
        ),
        (
            vec!["probe", s, "--set", "atmosphere.constituent.0.phase={type=\"liu\"}"],
            vec!["liu", "needs the key g"],
        ),
        (
            vec!["probe", s, "--seed", "18446744073709551615"],
            vec!["--seed", "18446744073709551615", "from 0 to 9223372036854775807"],
        ),
        (vec!["probe", s, "--seed", "-1"], vec!["--seed", "'-1'", "from 0 to"]),
        // 9: smaller ones.
        (vec!["probe", s, "--samples", "1"], vec!["--samples", "'1'", "from 2"]),
        (vec!["probe", s, "--no-such-flag"], vec!["--no-such-flag"]),
        (
            vec!["render", s, "--spp", "1", "--out", &sub],
            vec!["--out", "sub/", "directory"],
        ),
    ];
    for (args, wants) in &cases {
        let start = Instant::now();
        let o = dusk(args);
        one_line_exit_2(&o, args, wants);
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "{args:?}: took {:?}",
            start.elapsed()
        );
        assert!(
            files_in(dir.path()).is_empty(),
            "{args:?} wrote {:?}",
            files_in(dir.path())
        );
    }
}

/// A 4×2 render into `dir/name` (EXR and PNG).
fn tiny_render(dir: &Path, name: &str, seed: &str) {
    crate::common::render_fig5(&dir.join(name), (4, 2), 2, &["--seed", seed]);
}

/// 5, 6: an output that cannot be written as a whole is refused before rendering and replaces
/// nothing; `tonemap` never writes over its input; bad references are refused (exit 2) before
/// the output directory is created or anything is computed — the right pixel count in the wrong
/// shape included.
#[test]
fn outputs_and_references_are_checked_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    tiny_render(dir.path(), "out", "1");
    let old_exr = std::fs::read(p("out.exr")).unwrap();
    let before = files_in(dir.path());

    // The PNG's name is a directory: refused at once (this used to render, replace out.exr,
    // and fail on the PNG with exit 1).
    std::fs::create_dir(p("clash.png")).unwrap();
    std::fs::copy(p("out.exr"), p("clash.exr")).unwrap();
    let start = Instant::now();
    let args = ["render", "scenes/fig5.toml", "--spp", "100000", "--out", &p("clash")];
    let o = dusk(&args);
    one_line_exit_2(&o, &args, &["clash.png", "directory"]);
    assert!(start.elapsed() < Duration::from_secs(20), "rendered first");
    assert_eq!(
        std::fs::read(p("clash.exr")).unwrap(),
        old_exr,
        "clash.exr was replaced"
    );
    // An EXR name that is a directory, likewise.
    std::fs::create_dir(p("dirout.exr")).unwrap();
    let args = ["render", "scenes/fig5.toml", "--spp", "100000", "--out", &p("dirout")];
    one_line_exit_2(&dusk(&args), &args, &["dirout.exr", "directory"]);

    // tonemap: not over its input, not under an EXR name.
    for target in [p("out.exr"), p("other.exr")] {
        let args = ["tonemap", &p("out.exr"), "--out", &target];
        one_line_exit_2(&dusk(&args), &args, &["--out", "tonemap writes a PNG"]);
    }
    assert_eq!(
        std::fs::read(p("out.exr")).unwrap(),
        old_exr,
        "tonemap overwrote its input"
    );

    // References: wrong shape (8x1 for a 4x2 scene), corrupt, a PNG, an EXR without R, G, B
    // (a partial), a directory. The study directory must not be created.
    tiny_render(dir.path(), "wide", "1");
    let o = dusk(&[
        "render",
        "scenes/fig5.toml",
        "--width",
        "8",
        "--height",
        "1",
        "--spp",
        "1",
        "--out",
        &p("shape"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::write(p("corrupt.exr"), b"v/1\x01 not an exr at all").unwrap();
    let o = dusk(&[
        "render",
        "scenes/fig5.toml",
        "--width",
        "4",
        "--height",
        "2",
        "--spp",
        "2",
        "--part",
        "0/2",
        "--out",
        &p("part"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::create_dir(p("refdir")).unwrap();
    let references: [(String, &[&str]); 5] = [
        (p("shape.exr"), &["shape.exr", "8x1", "4x2"]),
        (p("corrupt.exr"), &["corrupt.exr"]),
        (p("out.png"), &["out.png"]),
        (p("part.exr"), &["part.exr", "R"]),
        (p("refdir"), &["refdir", "directory"]),
    ];
    for command in ["converge", "compare"] {
        for (reference, wants) in &references {
            let study = p(&format!("{command}-study"));
            let args = [
                command,
                "scenes/fig5.toml",
                "--width",
                "4",
                "--height",
                "2",
                "--reference",
                reference,
                "--out",
                &study,
            ];
            let o = dusk(&args);
            one_line_exit_2(&o, &args, wants);
            assert!(!Path::new(&study).exists(), "{args:?} created the output directory");
        }
        // An output directory that cannot be created: refused before the reference is computed.
        let args = [command, "scenes/fig5.toml", "--out", &format!("{}/sub", p("out.exr"))];
        let start = Instant::now();
        one_line_exit_2(&dusk(&args), &args, &["--out", "cannot create"]);
        assert!(start.elapsed() < Duration::from_secs(10), "computed first");
    }
    let mut after = files_in(dir.path());
    after.retain(|f| !before.contains(f));
    for f in &after {
        assert!(!f.starts_with('.'), "a temporary was left: {f}");
    }
}

/// `probe` renders at the scene's `render.wavelength_nm` when `--wavelength` is not given
/// (it used to probe 550 nm whatever the scene said); the flag still wins.
#[test]
fn probe_uses_the_scene_wavelength() {
    let probe = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["probe", "scenes/fig5.toml", "--samples", "2000", "--json"];
        args.extend_from_slice(extra);
        let o = dusk(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let scene = probe(&["--set", "render.wavelength_nm=450"]);
    let flag = probe(&["--wavelength", "450"]);
    let both = probe(&["--set", "render.wavelength_nm=450", "--wavelength", "600"]);
    assert_eq!(scene["wavelength_nm"], 450.0);
    assert_eq!(scene["radiance"], flag["radiance"], "same wavelength, same seed");
    assert_eq!(scene["reference"], flag["reference"]);
    assert_eq!(both["wavelength_nm"], 600.0);
    // 450 nm is not 550 nm: Rayleigh scattering differs by (550/450)^4 ≈ 2.2.
    let plain = probe(&[]);
    let ratio = scene["reference"].as_f64().unwrap() / plain["reference"].as_f64().unwrap();
    assert!((ratio - 1.0).abs() > 0.2, "{ratio}");
}

/// A planet small against its scale height (Mars: R/H ≈ 300) takes the slow numerical path
/// for optical depth; the user is told, on stderr, once per constituent; Earth is not warned.
#[test]
fn small_planets_are_warned_about() {
    let mars = dusk(&[
        "probe",
        "scenes/fig5.toml",
        "--samples",
        "100",
        "--set",
        "planet.radius_m=3389500",
        "--set",
        "atmosphere.constituent.0.density.scale_height_m=11100.0",
    ]);
    let e = stderr(&mars);
    assert_eq!(mars.status.code(), Some(0), "{e}");
    assert!(
        e.starts_with("warning: ") && e.contains("constituent 0") && e.contains("305") && e.contains("Chapman"),
        "{e}"
    );
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    let earth = dusk(&["probe", "scenes/fig5.toml", "--samples", "100"]);
    assert!(stderr(&earth).is_empty(), "{}", stderr(&earth));
}

/// Two renders to one `--out` at once end with one render's EXR *and* PNG, never a mix: the PNG
/// equals `tonemap` of the EXR beside it (2 of 56 trials mixed them before).
#[test]
fn concurrent_renders_to_one_output_never_mix() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sky");
    let out_s = out.to_str().unwrap().to_string();
    for trial in 0..6 {
        let children: Vec<_> = ["1", "2"]
            .iter()
            .map(|seed| {
                std::process::Command::new(env!("CARGO_BIN_EXE_dusk"))
                    .args([
                        "render",
                        "scenes/fig5.toml",
                        "--width",
                        "64",
                        "--height",
                        "32",
                        "--spp",
                        "8",
                        "--seed",
                        seed,
                        "--threads",
                        "1",
                        "--out",
                        &out_s,
                    ])
                    .stdout(std::process::Stdio::piped())
                    .stderr(std::process::Stdio::piped())
                    .spawn()
                    .unwrap()
            })
            .collect();
        for c in children {
            let c = c.wait_with_output().unwrap();
            assert_eq!(c.status.code(), Some(0), "{}", stderr(&c));
        }
        let exr = dir.path().join("sky.exr");
        let seed = read_exr_metadata(&exr)
            .unwrap()
            .into_iter()
            .find(|(k, _)| k == "dusk.seed")
            .unwrap()
            .1;
        let check = dir.path().join("check.png");
        let o = dusk(&["tonemap", exr.to_str().unwrap(), "--out", check.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_eq!(
            std::fs::read(&check).unwrap(),
            std::fs::read(dir.path().join("sky.png")).unwrap(),
            "trial {trial}: sky.png is not the PNG of sky.exr (seed {seed})"
        );
        assert!(read_exr_channels(&exr, &["R"]).is_ok());
        assert_eq!(
            files_in(dir.path()),
            ["check.png", "sky.exr", "sky.png"],
            "trial {trial}"
        );
        std::fs::remove_file(&check).unwrap();
    }
}
