//! End-to-end tests of the `dusk` binary: the render and probe commands, bad input, atomic
//! output, and thread-count independence.

use dusk::film::exr_io::{read_exr_channels, read_exr_metadata};
use std::path::Path;

use crate::common::{dusk, stderr};

fn files_in(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

const TINY: [&str; 6] = ["--width", "16", "--height", "8", "--spp", "4"];

#[test]
fn render_writes_exr_and_png_with_metadata() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sky");
    let mut args = vec!["render", "--out", out.to_str().unwrap()];
    args.extend(TINY);
    let o = dusk(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    // stderr is not a terminal here: the progress bar stays hidden.
    assert!(o.stderr.is_empty(), "unexpected stderr: {}", stderr(&o));
    let summary = String::from_utf8_lossy(&o.stdout);
    assert!(summary.contains("4 spp") && summary.contains("samples/s"), "{summary}");
    let mut files = files_in(dir.path());
    files.sort();
    assert_eq!(files, vec!["sky.exr", "sky.png"]);
    let meta = read_exr_metadata(&dir.path().join("sky.exr")).unwrap();
    let get = |k: &str| meta.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
    assert_eq!(get("dusk.sampler").as_deref(), Some("shadow-aware"));
    assert_eq!(get("dusk.spp").as_deref(), Some("4"));
    assert_eq!(get("dusk.seed").as_deref(), Some("0"));
    assert!(get("dusk.render_seconds").is_some() && get("dusk.scene_toml").unwrap().contains("[atmosphere]"));
}

#[test]
fn images_are_identical_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let mut channels = Vec::new();
    for t in ["1", "2"] {
        let out = dir.path().join(format!("t{t}"));
        let mut args = vec![
            "render",
            "scenes/fig5.toml",
            "--threads",
            t,
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(["--width", "40", "--height", "20", "--spp", "3"]);
        let o = dusk(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        channels.push(read_exr_channels(&dir.path().join(format!("t{t}.exr")), &["R", "G", "B", "stderr.R"]).unwrap());
    }
    let bits = |c: &Vec<Vec<f32>>| c.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&channels[0]), bits(&channels[1]));
    assert!(channels[0][0].iter().any(|&v| v > 0.0));
}

/// Every bad input exits with status 2, names the problem, and writes nothing.
#[test]
fn bad_input_is_reported_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let bad_scene = dir.path().join("bad.toml");
    let text = dusk::scene::DEFAULT_SCENE.replace("[camera]\n", "[camera]\nzoom = 2\n");
    std::fs::write(&bad_scene, text).unwrap();
    let out = dir.path().join("img");
    let out_s = out.to_str().unwrap();
    let bad = bad_scene.to_str().unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (vec!["render", bad], vec!["bad.toml", "unknown field", "zoom"]),
        (
            vec!["render", "--set", "star.elevation_deg=\"low\""],
            vec!["star", "elevation_deg", "invalid type"],
        ),
        (
            vec!["render", "--set", "planet.radius_m=-1"],
            vec!["planet.radius_m", "-1", "between 1000 m and 1e10 m"],
        ),
        (
            vec!["render", "--set", "star.elevation_deg=95"],
            vec!["star.elevation_deg", "95", "between -90 and 90"],
        ),
        (vec!["render", "--spp", "0"], vec!["--spp", "'0'", "from 1 to 16777216"]),
        (
            vec!["render", "--set", "render.spp=0"],
            vec!["render.spp", "0", "1 to 2^24"],
        ),
        (
            vec!["render", "--width", "0"],
            vec!["--width", "'0'", "from 1 to 65536"],
        ),
        (
            vec!["render", "--set", "camera.width=0"],
            vec!["camera.width", "0", "1 to 65536"],
        ),
        (
            vec!["render", "--set", "camera.altitude_m=-5"],
            vec!["camera.altitude_m", "-5", "above the ground"],
        ),
        (
            vec!["render", "--distance", "magic"],
            vec!["magic", "free-flight", "nds", "shadow-aware"],
        ),
        (
            vec!["render", "scenes/no-such-scene.toml"],
            vec!["no-such-scene.toml", "cannot read"],
        ),
        (
            vec!["probe", "--wavelength", "1000"],
            vec!["--wavelength", "1000", "360 and 830"],
        ),
        (vec!["probe", "--bogus"], vec!["--bogus"]),
        (
            vec!["render", "--set", "time.utc=2026-13-01T00:00:00Z"],
            vec![
                "time.utc",
                "\"2026-13-01T00:00:00Z\"",
                "RFC 3339",
                "2026-12-13T15:30:00Z",
            ],
        ),
        (
            vec![
                "render",
                "--set",
                "site.latitude_deg=95",
                "--set",
                "site.longitude_deg=0",
            ],
            vec!["site.latitude_deg", "95", "[-90, 90]"],
        ),
        (
            vec![
                "render",
                "--set",
                "site.latitude_deg=0",
                "--set",
                "site.longitude_deg=-200",
            ],
            vec!["site.longitude_deg", "-200", "[-180, 180]"],
        ),
        (
            vec![
                "render",
                "--set",
                "time.utc=2026-12-13T15:30:00Z",
                "--set",
                "site.latitude_deg=48.2",
                "--set",
                "site.longitude_deg=16.37",
            ],
            vec!["star.elevation_deg", "time.utc", "one or the other"],
        ),
    ];
    for (mut args, wants) in cases {
        let is_render = args[0] == "render";
        if is_render {
            args.extend(["--out", out_s]);
        }
        let o = dusk(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let msg = stderr(&o);
        for w in wants {
            assert!(msg.contains(w), "{args:?}: message {msg:?} lacks {w:?}");
        }
        let files: Vec<String> = files_in(dir.path()).into_iter().filter(|f| f != "bad.toml").collect();
        assert!(files.is_empty(), "{args:?} left {files:?}");
    }
}

#[test]
fn unwritable_output_is_reported_before_rendering() {
    let o = dusk(&["render", "--out", "/nonexistent-dir/sky", "--spp", "100000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("cannot write the output /nonexistent-dir/sky.exr"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn probe_prints_json_for_the_default_scene_and_a_file() {
    for args in [
        vec!["probe", "--json", "--samples", "2000", "--elevation", "5"],
        vec![
            "probe",
            "scenes/fig10.toml",
            "--json",
            "--samples",
            "2000",
            "--sampler",
            "nds",
            "--azimuth",
            "-90",
        ],
    ] {
        let o = dusk(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for k in ["radiance", "stderr", "reference", "samples", "seconds", "sampler"] {
            assert!(v.get(k).is_some(), "missing {k} in {v}");
        }
        let (m, se, r) = (
            v["radiance"].as_f64().unwrap(),
            v["stderr"].as_f64().unwrap(),
            v["reference"].as_f64().unwrap(),
        );
        assert!(r > 0.0 && (m - r).abs() < 4.0 * se + 1e-4 * r, "{v}");
        assert_eq!(v["samples"].as_u64(), Some(2000));
    }
    // --distance names the technique; --sampler, its old name, still works with a warning.
    let o = dusk(&["probe", "--json", "--samples", "10", "--distance", "nds"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["sampler"], "nds");
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
    let o = dusk(&["probe", "--json", "--samples", "10", "--sampler", "free-flight"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["sampler"], "free-flight");
    assert_eq!(stderr(&o).trim(), "warning: --sampler is deprecated; use --distance");
    let o = dusk(&["probe", "--sampler", "nds", "--distance", "nds"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// A multiple-scattering render writes the layers `direct.*`, `single.*` and `multiple.*`,
/// accumulated separately and summing to `R G B`; the printed multiply scattered share is that
/// of the scattered light, the directly seen Sun excluded: near 29 % for the full model by day,
/// with a Sun enlarged to 3° so that whole pixels see its disk.
#[test]
fn multiple_scattering_exr_has_per_order_layers() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ms");
    let o = dusk(&[
        "render",
        "scenes/full-day.toml",
        "--set",
        "star.angular_radius_deg=3",
        "--width",
        "32",
        "--height",
        "16",
        "--spp",
        "8",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let names = [
        "R",
        "G",
        "B",
        "direct.R",
        "direct.G",
        "direct.B",
        "single.R",
        "single.G",
        "single.B",
        "multiple.R",
        "multiple.G",
        "multiple.B",
    ];
    let ch = read_exr_channels(&dir.path().join("ms.exr"), &names).unwrap();
    for c in 0..3 {
        for (i, &t) in ch[c].iter().enumerate() {
            let (d, s, m) = (ch[3 + c][i], ch[6 + c][i], ch[9 + c][i]);
            assert!(
                (t - d - s - m).abs() <= 1e-5 * t.abs() + 1e-12,
                "pixel {i} channel {c}: {t} vs {d} + {s} + {m}"
            );
        }
    }
    let lum = |k: usize| -> f64 {
        (0..ch[0].len())
            .map(|i| 0.2126 * ch[k][i] as f64 + 0.7152 * ch[k + 1][i] as f64 + 0.0722 * ch[k + 2][i] as f64)
            .sum()
    };
    let (direct, single, multiple) = (lum(3), lum(6), lum(9));
    // The disk is seen: its light is a good part of the image, filed as direct alone.
    assert!(
        direct > 0.2 * (single + multiple),
        "direct {direct} vs scattered {single} + {multiple}"
    );
    let share = multiple / (single + multiple);
    assert!((0.24..0.34).contains(&share), "multiply scattered share {share}");
    let printed = String::from_utf8_lossy(&o.stdout);
    let want = format!("{:.1} %", 100.0 * share);
    assert!(printed.contains(&want), "printed {printed:?}, the layers give {want}");
    let meta = read_exr_metadata(&dir.path().join("ms.exr")).unwrap();
    assert!(meta.iter().any(|(k, v)| k == "dusk.integrator" && v == "multiple"));
}

/// Multiple-scattering renders and probes are bit-identical for any thread count.
#[test]
fn multiple_scattering_and_probe_are_identical_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let mut channels = Vec::new();
    let mut probes = Vec::new();
    for t in ["1", "2"] {
        let out = dir.path().join(format!("t{t}"));
        let o = dusk(&[
            "render",
            "scenes/fig8.toml",
            "--threads",
            t,
            "--width",
            "24",
            "--height",
            "12",
            "--spp",
            "4",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        channels.push(
            read_exr_channels(
                &dir.path().join(format!("t{t}.exr")),
                &["R", "G", "B", "stderr.G", "single.G", "multiple.G"],
            )
            .unwrap(),
        );
        let p = dusk(&[
            "probe",
            "scenes/fig8.toml",
            "--threads",
            t,
            "--samples",
            "20000",
            "--elevation",
            "30",
            "--json",
        ]);
        assert!(p.status.success(), "{}", stderr(&p));
        let v: serde_json::Value = serde_json::from_slice(&p.stdout).unwrap();
        probes.push((v["radiance"].as_f64().unwrap(), v["stderr"].as_f64().unwrap()));
    }
    let bits = |c: &Vec<Vec<f32>>| c.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&channels[0]), bits(&channels[1]));
    assert!(channels[0][5].iter().any(|&v| v > 0.0));
    assert_eq!(probes[0].0.to_bits(), probes[1].0.to_bits(), "{probes:?}");
    assert_eq!(probes[0].1.to_bits(), probes[1].1.to_bits(), "{probes:?}");
    assert!(probes[0].0 > 0.0);
}

/// Images too large for memory (or for 32-bit pixel indices) are refused before anything is
/// allocated, with the key, the size and what is allowed; a NaN azimuth for probe likewise.
#[test]
fn oversized_images_and_nan_directions_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("big");
    // (width, height, what the message names): the pixel budget, the flag's range, the film's
    // memory budget (2^28 pixels of a multiple-scattering film with its layers and 2^24 spp).
    for (w, h, wants) in [
        (
            "65536",
            "65536",
            ["camera.width × camera.height", "4294967296", "at most 2^28"],
        ),
        ("1000000000", "1", ["--width", "1000000000", "from 1 to 65536"]),
        ("4294967295", "4294967295", ["--width", "4294967295", "from 1 to 65536"]),
        ("16384", "16384", ["camera.width", "GiB", "allowed"]),
    ] {
        let o = dusk(&[
            "render",
            "scenes/fig5.toml",
            "--width",
            w,
            "--height",
            h,
            "--spp",
            "16777216",
            "--integrator",
            "multiple",
            "--out",
            out.to_str().unwrap(),
        ]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{w}x{h}: {e}");
        for want in wants {
            assert!(e.contains(want), "{w}x{h}: {e:?} lacks {want:?}");
        }
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(files_in(dir.path()).is_empty());
    }
    for flag in ["--azimuth", "--elevation"] {
        let o = dusk(&["probe", flag, "nan", "--samples", "10"]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{flag}: {e}");
        assert!(e.contains(flag) && e.contains("NaN"), "{e}");
    }
}

#[test]
fn tonemap_reexposes_an_exr() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sky");
    let o = dusk(&[
        "render",
        "--width",
        "16",
        "--height",
        "8",
        "--spp",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let exr = dir.path().join("sky.exr");
    let dark = dir.path().join("dark.png");
    let o = dusk(&[
        "tonemap",
        exr.to_str().unwrap(),
        "--exposure-ev",
        "-3",
        "--out",
        dark.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let decode = |p: &Path| {
        let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(p).unwrap()));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        (
            (info.width, info.height),
            buf[..info.buffer_size()].iter().map(|&v| v as u64).sum::<u64>(),
        )
    };
    let (size, dark_sum) = decode(&dark);
    let (size0, base_sum) = decode(&dir.path().join("sky.png"));
    assert_eq!(size, (16, 8));
    assert_eq!(size, size0);
    assert!(dark_sum < base_sum, "−3 EV is darker: {dark_sum} vs {base_sum}");
    // A file that is not an EXR: exit 2 with the file named, nothing written.
    let bogus = dir.path().join("bogus.exr");
    std::fs::write(&bogus, "not an image").unwrap();
    let o = dusk(&["tonemap", bogus.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bogus.exr"));
    assert!(!dir.path().join("bogus.png").exists());
}
