//! The study commands on a tiny scene: files, CSV columns, summary keys, and MAE falling with spp.

use crate::common::dusk;
use dusk::film::exr_io::read_exr_channels;

#[test]
fn converge_writes_csv_plots_and_summary_and_errors_fall() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("study");
    let o = dusk(&[
        "converge",
        "scenes/fig10.toml",
        "--width",
        "8",
        "--height",
        "6",
        "--max-spp",
        "64",
        "--samplers",
        "nds,shadow-aware,free-flight",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "convergence.csv",
        "convergence.svg",
        "convergence.png",
        "summary.json",
        "reference.exr",
    ] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    let csv = std::fs::read_to_string(out.join("convergence.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("technique,spp,seconds,mae,rmse"));
    let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(String::from).collect()).collect();
    assert_eq!(rows.len(), 3 * 7, "passes 1..64 for three techniques");
    for tech in ["nds", "shadow-aware", "free-flight"] {
        let mine: Vec<&Vec<String>> = rows.iter().filter(|r| r[0] == tech).collect();
        let spp: Vec<u32> = mine.iter().map(|r| r[1].parse().unwrap()).collect();
        assert_eq!(spp, vec![1, 2, 4, 8, 16, 32, 64]);
        let mae: Vec<f64> = mine.iter().map(|r| r[3].parse().unwrap()).collect();
        let secs: Vec<f64> = mine.iter().map(|r| r[2].parse().unwrap()).collect();
        assert!(secs.windows(2).all(|w| w[1] >= w[0]));
        // Over a factor of 64 in samples the error must fall clearly (ideally by 8×).
        assert!(mae[6] < 0.5 * mae[0], "{tech}: MAE {mae:?}");
        assert!(mae[6] < mae[3], "{tech}: MAE {mae:?}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let techs = summary["techniques"].as_array().unwrap();
    assert_eq!(techs.len(), 3);
    for t in techs {
        for k in ["time_to_error_speedup", "cost_per_sample_ratio", "efficiency_ratio"] {
            assert!(t[k].as_f64().unwrap().is_finite(), "{k} in {t}");
        }
    }
    let nds = techs.iter().find(|t| t["technique"] == "nds").unwrap();
    assert!((nds["time_to_error_speedup"].as_f64().unwrap() - 1.0).abs() < 1e-12);

    // A second run reuses the cached reference.
    let o = dusk(&[
        "converge",
        "scenes/fig10.toml",
        "--width",
        "8",
        "--height",
        "6",
        "--max-spp",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let s2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s2["reference_seconds"].as_f64(), Some(0.0));
}

#[test]
fn compare_writes_panels_and_one_exr_per_technique() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp");
    let o = dusk(&[
        "compare",
        "scenes/fig5.toml",
        "--width",
        "12",
        "--height",
        "12",
        "--seconds",
        "0.3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["compare.png", "compare.json", "nds.exr", "shadow-aware.exr"] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    let entries: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    // One entry per technique, in order, each describing the image written under its name:
    // the EXR's per-pixel sample count is the entry's spp, and its errors are positive with
    // RMSE ≥ MAE (a mean of squares bounds the square of the mean).
    let entries = entries.as_array().unwrap();
    let names: Vec<&str> = entries.iter().map(|e| e["technique"].as_str().unwrap()).collect();
    assert_eq!(names, ["nds", "shadow-aware"]);
    for e in entries {
        let spp = e["spp"].as_u64().unwrap();
        assert!(spp >= 1, "{e}");
        let exr = out.join(format!("{}.exr", e["technique"].as_str().unwrap()));
        let n = &read_exr_channels(&exr, &["spp"]).unwrap()[0];
        assert_eq!(n.len(), 144, "{e}");
        assert!(n.iter().all(|&v| v as u64 == spp), "{e}: the EXR's spp {:?}", &n[..3]);
        let (mae, rmse) = (e["mae"].as_f64().unwrap(), e["rmse"].as_f64().unwrap());
        assert!(mae > 0.0 && rmse >= mae && rmse.is_finite(), "{e}");
        assert!(e["seconds"].as_f64().unwrap() > 0.0, "{e}");
    }
    let o = dusk(&["compare", "--samplers", "nds,warp", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("warp"));
}

/// A `--variant` is a technique of its own with its overrides: here the star 30° below the
/// horizon, whose near-black image is far from the reference (MAE 20× the sampler's, asserted 5×; the
/// overrides not reaching the render would give the same MAE); bad variants are refused, naming
/// what is wrong, before anything is written.
#[test]
fn compare_renders_a_variant_with_its_overrides() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp");
    let args = |variant: &str| {
        vec![
            "compare".to_string(),
            "scenes/fig5.toml".into(),
            "--width".into(),
            "12".into(),
            "--height".into(),
            "12".into(),
            "--seconds".into(),
            "0.3".into(),
            "--samplers".into(),
            "shadow-aware".into(),
            "--variant".into(),
            variant.into(),
            "--out".into(),
            out.to_str().unwrap().into(),
        ]
    };
    let run = |variant: &str| dusk(&args(variant).iter().map(String::as_str).collect::<Vec<_>>());
    let o = run("night:star.elevation_deg=-30");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("night.exr").exists() && out.join("shadow-aware.exr").exists());
    let entries: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    let mae = |name: &str| {
        entries
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["technique"] == name)
            .unwrap()["mae"]
            .as_f64()
            .unwrap()
    };
    assert!(mae("night") > 5.0 * mae("shadow-aware"), "{entries}");
    std::fs::remove_dir_all(&out).unwrap();
    for (variant, says) in [
        ("x:star.elevation_deg=200", "star.elevation_deg"),
        ("a b:render.spp=2", "a b"),
        ("shadow-aware:render.spp=2", "taken"),
        ("plain", "NAME:KEY=VALUE"),
    ] {
        let o = run(variant);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{variant}: {err}");
        assert!(err.contains(says), "{variant}: {err}");
        assert!(!out.exists(), "{variant}: output written");
    }
}
