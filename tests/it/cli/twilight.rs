//! `dusk twilight` end to end: every file of a sweep, what the table says, the date sweep's
//! twilight ends, and bad input (exit 2, one line, nothing written).

use std::path::Path;

use crate::common::{dusk, stderr};

/// A cheap sweep: fig8's full atmosphere, coarse precision, small frames.
const CHEAP: [&str; 10] = [
    "--rel-error",
    "0.1",
    "--min-samples",
    "4096",
    "--max-samples",
    "32768",
    "--frame-size",
    "24",
    "--frame-spp",
    "2",
];

fn rows(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(dir.join("twilight.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(String::from).collect()).collect();
    (header, rows)
}

fn col(header: &[String], rows: &[Vec<String>], name: &str) -> Vec<f64> {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    rows.iter().map(|r| r[i].parse().unwrap()).collect()
}

#[test]
fn an_elevation_sweep_writes_every_file_and_darkens() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tw");
    let mut args = vec![
        "twilight",
        "scenes/fig8.toml",
        "--from",
        "0",
        "--to",
        "-10",
        "--step",
        "2.5",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(CHEAP);
    let o = dusk(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in dusk::twilight::OUTPUT_FILES {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    for k in 0..5 {
        for ext in ["png", "exr"] {
            assert!(out.join(format!("frames/step-{k:03}.{ext}")).is_file());
        }
    }
    // No temporary left behind.
    assert!(
        std::fs::read_dir(&out)
            .unwrap()
            .all(|e| !e.unwrap().file_name().to_string_lossy().ends_with(".tmp"))
    );
    let (header, rows) = rows(&out);
    assert_eq!(rows.len(), 5);
    assert_eq!(
        col(&header, &rows, "star_elevation_deg"),
        vec![0.0, -2.5, -5.0, -7.5, -10.0]
    );
    // Darker at every step by far more than the errors; the Sun's disk lights the ground only
    // while it is up (at 0° half of it is).
    let (e, se) = (
        col(&header, &rows, "illuminance_lx"),
        col(&header, &rows, "illuminance_stderr_lx"),
    );
    for i in 1..5 {
        assert!(
            e[i - 1] - e[i] > 4.0 * (se[i - 1].powi(2) + se[i].powi(2)).sqrt(),
            "{e:?}"
        );
    }
    let direct = col(&header, &rows, "direct_lx");
    assert!(direct[0] > 0.0 && direct[1..].iter().all(|d| *d == 0.0), "{direct:?}");
    // The zenith's V magnitude grows as its luminance falls (one from the other: −2.5 log₁₀ of a
    // passband mean, within the colour term).
    let (l, v) = (
        col(&header, &rows, "zenith_luminance_cd_m2"),
        col(&header, &rows, "zenith_v_mag_arcsec2"),
    );
    for i in 0..5 {
        let garstang = 12.58 - 2.5 * l[i].log10();
        assert!((v[i] - garstang).abs() < 0.3, "step {i}: V {} vs {garstang}", v[i]);
    }
    // The animation has one frame per step.
    let bytes = std::fs::read(out.join("animation.png")).unwrap();
    let dec = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().unwrap();
    assert_eq!(dec.info().animation_control().unwrap().num_frames, 5);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // 3.4 lx falls between −5° and −7.5°.
    let civil = summary["ends_by_light_level"]["civil"].as_str().unwrap();
    let e: f64 = civil
        .trim_start_matches("star at ")
        .trim_end_matches('°')
        .parse()
        .unwrap();
    assert!((-7.5..-5.0).contains(&e), "{civil}");
}

#[test]
fn a_date_sweep_ends_civil_twilight_when_the_almanac_does() {
    // Oslo, 2026-12-13: the geometric end of civil twilight (Sun's centre at −6°) and dusk's
    // 3.4 lx, the AMS Glossary's clear-sky illuminance at −6°, agree within a few minutes.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("oslo");
    let mut args = vec![
        "twilight",
        "scenes/fig8.toml",
        "--date",
        "2026-12-13",
        "--lat",
        "59.91",
        "--lon",
        "10.75",
        "--minutes",
        "15",
        "--frame-size",
        "0",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(&CHEAP[..6]);
    let o = dusk(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = rows(&out);
    assert_eq!(header[0], "utc");
    assert!(rows.len() > 8, "{}", rows.len());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let t = |v: &serde_json::Value| dusk::astro::parse_utc(v.as_str().unwrap()).unwrap();
    let geometric = t(&summary["ends_geometric"]["civil"]);
    let by_light = t(&summary["ends_by_light_level"]["civil"]);
    let minutes = (by_light - geometric).num_seconds().abs() as f64 / 60.0;
    assert!(minutes < 5.0, "civil end: geometric {geometric}, by light {by_light}");
    // The sweep starts before sunset and its first rows have the Sun up.
    assert!(col(&header, &rows, "star_elevation_deg")[0] > 0.0);
    // No frames were asked for.
    assert!(!out.join("frames").exists() && !out.join("animation.png").exists());
}

#[test]
fn bad_sweeps_exit_2_with_one_line_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let o_s = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--step", "0"], "--step 0"),
        (vec!["--step", "-1"], "--step -1"),
        (vec!["--from", "95"], "--from 95"),
        (vec!["--to", "-100"], "--to -100"),
        (vec!["--from", "90", "--to", "-90", "--step", "0.01"], "at most 2000"),
        (vec!["--date", "2026-02-30", "--lat", "0", "--lon", "0"], "2026-02-30"),
        (vec!["--date", "yesterday", "--lat", "0", "--lon", "0"], "yesterday"),
        (vec!["--date", "2026-12-13", "--lat", "95", "--lon", "0"], "--lat"),
        (vec!["--date", "2026-12-13", "--lat", "0", "--lon", "-200"], "--lon"),
        (vec!["--date", "2026-12-13", "--lat", "0"], "--lon"),
        (
            vec!["--date", "2026-12-13", "--lat", "0", "--lon", "0", "--minutes", "0"],
            "minutes",
        ),
        (vec!["--rel-error", "0"], "relative error"),
        (vec!["--min-samples", "1000", "--max-samples", "10"], "--min-samples"),
        (vec!["--horizon-elevation", "95"], "--horizon-elevation"),
        (vec!["--set", "star.irradiance=\"unit\""], "solar spectrum"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["twilight", "scenes/fig8.toml", "--out", o_s];
        args.extend(&extra);
        let o = dusk(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{extra:?}: {e}");
        assert!(e.contains(needle), "{extra:?}: {e}");
        assert!(!out.exists(), "{extra:?} wrote {}", out.display());
    }
}

#[test]
fn a_sweep_is_the_same_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let mut tables = Vec::new();
    for t in ["1", "2"] {
        let out = dir.path().join(format!("t{t}"));
        let mut args = vec![
            "twilight",
            "scenes/fig8.toml",
            "--from",
            "-4",
            "--to",
            "-8",
            "--step",
            "4",
            "--threads",
            t,
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(CHEAP);
        let o = dusk(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        // Everything but the seconds column.
        let text = std::fs::read_to_string(out.join("twilight.csv")).unwrap();
        let rows: Vec<String> = text
            .lines()
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect();
        // The frame's pixels (the file's bytes may differ: the EXR writer compresses blocks in
        // parallel and stores them in the order they finish).
        let frame = dusk::film::exr_io::read_exr_all_channels(&out.join("frames/step-001.exr")).unwrap();
        tables.push((rows, frame));
    }
    assert_eq!(tables[0].0, tables[1].0);
    assert!(tables[0].1 == tables[1].1, "frame pixels differ");
}

/// With stderr not a terminal (a pipe, a batch log) the sweep reports progress as plain lines:
/// one per step here (`DUSK_PROGRESS_SECONDS=0`), counting up to the whole sweep.
#[test]
fn a_piped_sweep_prints_progress_lines() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tw");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_dusk"))
        .args([
            "twilight",
            "scenes/fig8.toml",
            "--to",
            "-2",
            "--frame-size",
            "0",
            "--out",
        ])
        .arg(&out)
        .args(&CHEAP[..6])
        .env("DUSK_PROGRESS_SECONDS", "0")
        .output()
        .unwrap();
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    let lines: Vec<&str> = e.lines().filter(|l| l.starts_with("twilight: ")).collect();
    assert_eq!(lines.len(), 3, "{e}");
    for (k, l) in lines.iter().enumerate() {
        let percent = [33, 67, 100][k];
        assert!(
            l.starts_with(&format!("twilight: {percent} % ({}/3 steps), star ", k + 1)) && l.ends_with(" s elapsed"),
            "{l}"
        );
    }
    assert!(!e.contains('\r'), "a terminal bar in a pipe: {e:?}");
}
