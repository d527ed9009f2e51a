//! Every numeric key of the scene schema rejects NaN and ±inf through the binary: exit status
//! 2, one line on stderr naming the dotted key and the value, nothing on stdout, and (for
//! `render`) no image written.

use crate::common::dusk;
use std::process::Output;

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The preset's optional keys apply only with the preset on.
const FULL: &[&str] = &["atmosphere.preset=\"full\""];
/// Constituent 0 of the built-in scene (fig1) is exponential air with Rayleigh scattering;
/// constituent 1 is the Mie layer: Ångström scattering and absorption, Liu phase function.
const NONE: &[&str] = &[];
const CONSTANT: &[&str] =
    &["atmosphere.constituent.0.density={type=\"constant\",bottom_altitude_m=0.0,top_altitude_m=50000.0}"];
const TENT: &[&str] = &[
    "atmosphere.constituent.0.density={type=\"tent\",bottom_altitude_m=1000.0,peak_altitude_m=2000.0,top_altitude_m=3000.0}",
];
const BOUNDED: &[&str] = &[
    "atmosphere.constituent.0.density={type=\"exponential\",scale_height_m=8500.0,bottom_altitude_m=0.0,top_altitude_m=50000.0}",
];
const OZONE: &[&str] = &["atmosphere.constituent.0.absorption={type=\"ozone\",number_density_m3=5e18}"];
const HG: &[&str] = &["atmosphere.constituent.1.phase={type=\"henyey-greenstein\",g=0.5}"];
const CS: &[&str] = &["atmosphere.constituent.1.phase={type=\"cornette-shanks\",g=0.5}"];

/// (key, the overrides that make the key exist and the scene otherwise valid).
const CASES: &[(&str, &[&str])] = &[
    ("planet.radius_m", NONE),
    ("planet.lowest_elevation_m", NONE),
    ("planet.ground_albedo", NONE),
    ("star.elevation_deg", NONE),
    ("star.azimuth_deg", NONE),
    ("star.angular_radius_deg", NONE),
    ("site.latitude_deg", NONE),
    ("site.longitude_deg", NONE),
    ("site.altitude_m", NONE),
    ("atmosphere.top_altitude_m", NONE),
    ("atmosphere.ozone_du", FULL),
    ("atmosphere.aerosol_optical_depth", FULL),
    ("atmosphere.aerosol_angstrom_exponent", FULL),
    ("atmosphere.aerosol_single_scattering_albedo", FULL),
    ("atmosphere.aerosol_scale_height_m", FULL),
    ("atmosphere.aerosol_g", FULL),
    ("camera.altitude_m", NONE),
    ("camera.width", NONE),
    ("camera.height", NONE),
    ("camera.fov_deg", NONE),
    ("camera.heading_deg", NONE),
    ("camera.pitch_deg", NONE),
    ("render.wavelength_nm", NONE),
    ("render.spp", NONE),
    ("render.seed", NONE),
    ("render.exposure_ev", NONE),
    ("render.max_depth", NONE),
    ("render.experimental.star_directed_fraction", NONE),
    ("render.experimental.star_directed_g", NONE),
    ("render.guide.fraction", NONE),
    ("render.guide.fraction_broad", NONE),
    ("render.guide.distance_fraction", NONE),
    ("atmosphere.constituent.0.density.scale_height_m", NONE),
    ("atmosphere.constituent.0.density.reference_altitude_m", NONE),
    ("atmosphere.constituent.0.density.bottom_altitude_m", NONE),
    ("atmosphere.constituent.0.density.top_altitude_m", NONE),
    ("atmosphere.constituent.0.density.bottom_altitude_m", BOUNDED),
    ("atmosphere.constituent.0.density.top_altitude_m", BOUNDED),
    ("atmosphere.constituent.0.density.bottom_altitude_m", CONSTANT),
    ("atmosphere.constituent.0.density.top_altitude_m", CONSTANT),
    ("atmosphere.constituent.0.density.bottom_altitude_m", TENT),
    ("atmosphere.constituent.0.density.peak_altitude_m", TENT),
    ("atmosphere.constituent.0.density.top_altitude_m", TENT),
    ("atmosphere.constituent.0.scattering.number_density_m3", NONE),
    ("atmosphere.constituent.0.absorption.number_density_m3", OZONE),
    ("atmosphere.constituent.1.scattering.coefficient_per_m", NONE),
    ("atmosphere.constituent.1.scattering.reference_nm", NONE),
    ("atmosphere.constituent.1.scattering.exponent", NONE),
    ("atmosphere.constituent.1.absorption.coefficient_per_m", NONE),
    ("atmosphere.constituent.1.absorption.reference_nm", NONE),
    ("atmosphere.constituent.1.absorption.exponent", NONE),
    ("atmosphere.constituent.1.phase.g", NONE),
    ("atmosphere.constituent.1.phase.g", HG),
    ("atmosphere.constituent.1.phase.g", CS),
];

/// The values every numeric key rejects, with how the message writes them.
const VALUES: [(&str, &str); 3] = [("nan", "NaN"), ("inf", "inf"), ("-inf", "-inf")];

fn probe_args<'a>(setup: &[&'a str], last: Option<&'a str>) -> Vec<&'a str> {
    let mut args = vec!["probe", "--samples", "10"];
    for s in setup.iter().copied().chain(last) {
        args.extend(["--set", s]);
    }
    args
}

/// Checks one rejected run; returns what is wrong with it.
fn rejected(o: &Output, key: &str, shown: &str) -> Result<(), String> {
    let err = text(&o.stderr);
    let mut wrong = Vec::new();
    if o.status.code() != Some(2) {
        wrong.push(format!("exit status {:?}", o.status.code()));
    }
    if !o.stdout.is_empty() {
        wrong.push(format!("stdout {:?}", text(&o.stdout)));
    }
    let line = err.trim_end();
    if line.is_empty() || line.contains('\n') {
        wrong.push("stderr is not one line".into());
    }
    if !line.contains(key) || !line.contains(shown) {
        wrong.push(format!("stderr lacks {key:?} or {shown:?}"));
    }
    if wrong.is_empty() {
        Ok(())
    } else {
        Err(format!("{}; stderr {err:?}", wrong.join(", ")))
    }
}

#[test]
fn every_numeric_key_rejects_nan_and_infinities() {
    // Each setup on its own is a valid scene, so a rejection below is the value's doing.
    let mut setups: Vec<&[&str]> = CASES.iter().map(|(_, s)| *s).collect();
    setups.dedup();
    for setup in setups {
        let o = dusk(&probe_args(setup, None));
        assert!(o.status.success(), "{setup:?}: {}", text(&o.stderr));
    }

    let mut failures = Vec::new();
    for &(key, setup) in CASES {
        for (raw, shown) in VALUES {
            let set = format!("{key}={raw}");
            let o = dusk(&probe_args(setup, Some(&set)));
            if let Err(e) = rejected(&o, key, shown) {
                failures.push(format!("probe {setup:?} --set {set}: {e}"));
            }
        }
    }

    // Render writes no image for a rejected value.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let out_s = out.to_str().unwrap();
    for (key, raw, shown) in [
        ("atmosphere.constituent.1.scattering.exponent", "nan", "NaN"),
        ("atmosphere.constituent.1.scattering.reference_nm", "nan", "NaN"),
        ("atmosphere.constituent.0.density.reference_altitude_m", "nan", "NaN"),
        ("atmosphere.constituent.0.density.bottom_altitude_m", "-inf", "-inf"),
    ] {
        let set = format!("{key}={raw}");
        let o = dusk(&[
            "render", "--width", "8", "--height", "4", "--spp", "1", "--set", &set, "--out", out_s,
        ]);
        let mut result = rejected(&o, key, shown);
        for ext in ["exr", "png"] {
            if dir.path().join(format!("x.{ext}")).exists() {
                result = Err(format!("{} and x.{ext} was written", result.err().unwrap_or_default()));
                let _ = std::fs::remove_file(dir.path().join(format!("x.{ext}")));
            }
        }
        if let Err(e) = result {
            failures.push(format!("render --set {set}: {e}"));
        }
    }

    assert!(
        failures.is_empty(),
        "{} bad values were not rejected as they should be:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Every shipped scene still loads, and the scene as re-serialised into the EXR metadata
/// (`dusk.scene_toml`) loads again to the same scene: unbounded exponential layers are written
/// without bounds, not as the ±inf that the validation now rejects.
#[test]
fn shipped_scenes_load_and_round_trip() {
    let mut paths: Vec<_> = std::fs::read_dir("scenes")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert!(!paths.is_empty());
    for p in paths {
        let s = dusk::scene::Scene::load(Some(&p), &[]).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let text = s.to_toml();
        assert!(
            !text.contains("inf") && !text.contains("nan"),
            "{}: {text}",
            p.display()
        );
        let again = dusk::scene::Scene::from_str("round trip", &text, &[])
            .unwrap_or_else(|e| panic!("{}: {e}\n{text}", p.display()));
        assert_eq!(again.to_toml(), text, "{}", p.display());
    }
}

/// A `--set` number beyond what a 64-bit float holds is reported as out of range (not taken
/// as a string), naming the key.
#[test]
fn set_of_a_number_beyond_f64_is_out_of_range() {
    for key in ["star.elevation_deg", "render.guide.fraction", "x"] {
        let set = format!("{key}=1e400");
        let o = dusk(&probe_args(&[], Some(&set)));
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "--set {set}: {err}");
        assert!(
            err.contains(key) && err.contains("1e400") && err.contains("out of range") && !err.contains("string"),
            "--set {set}: {err}"
        );
    }
}

/// An emission line outside the rendered spectral range is rejected with the field, the value
/// and the allowed range (it would otherwise contribute nothing and null the reference).
#[test]
fn emission_lines_outside_the_spectral_range_are_rejected() {
    for nm in ["2000.0", "300.0"] {
        let set =
            format!("atmosphere.constituent.0.emission={{lines=[{{wavelength_nm={nm},rayleigh=100.0,width_nm=2.0}}]}}");
        let o = dusk(&probe_args(&[], Some(&set)));
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{nm} nm: {err}");
        assert!(
            err.contains("wavelength_nm") && err.contains(nm.trim_end_matches(".0")) && err.contains("[360, 830] nm"),
            "{nm} nm: {err}"
        );
    }
    let ok = "atmosphere.constituent.0.emission={lines=[{wavelength_nm=557.7,rayleigh=100.0,width_nm=2.0}]}";
    let o = dusk(&probe_args(&[], Some(ok)));
    assert!(o.status.success(), "{}", text(&o.stderr));
}
