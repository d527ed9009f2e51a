//! Multiple scattering in the plane-parallel limit against DISORT
//! (`tests/data/disort/generate.py`, `reference.csv`).

use dusk::probe::probe;
use dusk::scene::Scene;

/// Top of the slab (m).
const TOP_M: f64 = 10_000.0;
/// Standard error aimed at, relative to the radiance, at full power (the slow tier).
const TARGET_RELATIVE_STDERR: f64 = 1e-3;
/// The same in the fast tier: 4σ is then about 0.8 % of the value.
const FAST_RELATIVE_STDERR: f64 = 2e-3;
/// Samples of the pilot run that sizes each line of sight's run.
const PILOT_SAMPLES: u64 = 16_384;
/// Fewest samples for one line of sight: short runs underestimate the standard error when a
/// rare path carries a large weight.
const MIN_SAMPLES: u64 = 400_000;
/// Most samples for one line of sight (the noisiest needs about 3.5 million).
const MAX_SAMPLES: u64 = 8_000_000;

/// One `[[atmosphere.constituent]]` table from the CSV's columns: phase, HG g, scattering and
/// absorption optical depth at 550 nm, Ångström exponent of both.
fn constituent(f: &[&str], name: &str) -> String {
    let (phase, g) = (f[0], f[1]);
    let tau_s: f64 = f[2].parse().unwrap();
    let tau_a: f64 = f[3].parse().unwrap();
    let exponent: f64 = f[4].parse().unwrap();
    let phase = match phase {
        "henyey-greenstein" => format!("{{ type = \"henyey-greenstein\", g = {g} }}"),
        p => format!("{{ type = \"{p}\" }}"),
    };
    let coefficient = |tau: f64| {
        format!(
            "{{ type = \"angstrom\", coefficient_per_m = {c:e}, reference_nm = 550.0, exponent = {exponent:?} }}",
            c = tau / TOP_M
        )
    };
    format!(
        r#"
[[atmosphere.constituent]]
name = "{name}"
density = {{ type = "constant", bottom_altitude_m = 0.0, top_altitude_m = {TOP_M:?} }}
scattering = {s}
absorption = {a}
phase = {phase}
"#,
        s = coefficient(tau_s),
        a = coefficient(tau_a),
    )
}

/// The slab scene: a 10 km homogeneous layer of one or two constituents on a planet of
/// radius 6.371e9 m (a plane-parallel atmosphere to ~1e-6), lit by a unit-irradiance star.
/// The star, the ground albedo, the camera altitude, the wavelength and the seed come as
/// overrides, so one scene text serves every wavelength and geometry.
fn slab_text(constituents: &[String]) -> String {
    let mut text = format!(
        r#"
[planet]
radius_m = 6.371e9
ground_albedo = 0.0
[star]
elevation_deg = 0.0
irradiance = "unit"
[atmosphere]
top_altitude_m = {TOP_M:?}
[camera]
altitude_m = 1.0
[render]
integrator = "multiple"
max_depth = 200
sampler = "shadow-aware"
wavelength_nm = 550.0
"#
    );
    for c in constituents {
        text.push_str(c);
    }
    text
}

/// The plane-parallel limit (planet radius 6.371e9 m, a 10 km homogeneous slab) against
/// DISORT with 128 streams, converged to ~1e-6 (`tests/data/disort/generate.py` checks
/// against 256 streams). Cases: isotropic and Rayleigh slabs over a black ground, a Rayleigh
/// slab over a Lambertian ground of albedo 0.3, and air (Rayleigh, τ ∝ λ⁻⁴) mixed with an
/// absorbing Henyey-Greenstein aerosol (g = 0.76, τ ∝ λ^−1.3) at 450 and 650 nm over a black
/// and an albedo-0.3 ground; five lines of sight each, from the ground looking up (away from
/// the star's disk, which DISORT leaves out) and from above the slab looking down. Each must
/// agree within 0.1 % plus 4 standard errors, with standard errors of about 0.2 % (a pilot
/// run sizes each line's run). With TARGET_RELATIVE_STDERR = 4e-4 (about 15 minutes on two
/// cores) every line agreed with DISORT within 0.07 %, the deviations' rms 0.96 standard errors.
#[test]
fn plane_parallel_slab_matches_disort() {
    slab_matches_disort(FAST_RELATIVE_STDERR);
}

/// [`plane_parallel_slab_matches_disort`] with standard errors of about 0.1 %.
#[test]
#[ignore = "slow: DISORT at full power (0.1 % standard errors)"]
fn plane_parallel_slab_matches_disort_at_full_power() {
    slab_matches_disort(TARGET_RELATIVE_STDERR);
}

/// Every line of the DISORT table against dusk, each run sized for a standard error of
/// `target` relative to the radiance.
fn slab_matches_disort(target: f64) {
    let csv = include_str!("../../data/disort/reference.csv");
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|&h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let (c_case, c_wl, c_sza, c_albedo) = (col("case"), col("wavelength_nm"), col("sza_deg"), col("ground_albedo"));
    let (c1, c2) = (col("c1_phase"), col("c2_phase"));
    let (c_camera, c_el, c_az, c_rad) = (
        col("camera"),
        col("view_elevation_deg"),
        col("view_azimuth_deg"),
        col("radiance_per_sr"),
    );
    let mut n = 0_u64;
    let mut worst = (0.0_f64, 0.0_f64, String::new());
    let mut failures = Vec::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), header.len(), "{line}");
        let num = |i: usize| -> f64 { f[i].parse().unwrap_or_else(|_| panic!("{line}: column {i}")) };
        let (wl, sza, albedo, el, az, want) = (num(c_wl), num(c_sza), num(c_albedo), num(c_el), num(c_az), num(c_rad));
        let mut constituents = vec![constituent(&f[c1..c1 + 5], "c1")];
        if f[c2] != "none" {
            constituents.push(constituent(&f[c2..c2 + 5], "c2"));
        }
        let camera = f[c_camera];
        let alt = match camera {
            "ground" => 1.0,
            "top" => 20_000.0,
            other => panic!("{line}: camera {other}"),
        };
        let text = slab_text(&constituents);
        let scene = |seed: u64| {
            let overrides = [
                format!("star.elevation_deg={:?}", 90.0 - sza),
                format!("planet.ground_albedo={albedo:?}"),
                format!("camera.altitude_m={alt:?}"),
                format!("render.wavelength_nm={wl:?}"),
                format!("render.seed={seed}"),
            ];
            Scene::from_str("disort-slab.toml", &text, &overrides).unwrap_or_else(|e| panic!("{line}: {e}"))
        };
        // A pilot run sizes the run for a standard error of `target`; both have seeds of their
        // own (the cases' Monte Carlo errors are independent, and the run's estimate does not
        // depend on the pilot's samples, only its length).
        let pilot = probe(&scene(1000 + n), el, az, wl, PILOT_SAMPLES);
        let ratio = pilot.stderr / (target * pilot.radiance);
        let samples = ((1.2 * ratio * ratio * PILOT_SAMPLES as f64).ceil() as u64)
            .clamp(MIN_SAMPLES, MAX_SAMPLES)
            .next_multiple_of(4096);
        let r = probe(&scene(n + 1), el, az, wl, samples);
        let rel = r.radiance / want - 1.0;
        let ok = (r.radiance - want).abs() <= 1e-3 * want + 4.0 * r.stderr;
        let label = format!("{} {wl} nm albedo {albedo} {camera} el {el} az {az}", f[c_case]);
        eprintln!(
            "{label}: dusk {:.6e} ± {:.1e} ({:.3} %, {samples} samples, {:.1} s), DISORT {want:.6e}, {:+.3} %{}",
            r.radiance,
            r.stderr,
            100.0 * r.stderr / want,
            r.seconds,
            100.0 * rel,
            if ok { "" } else { "  FAIL" },
        );
        if rel.abs() > worst.0.abs() {
            worst = (rel, r.stderr / want, label.clone());
        }
        if !ok {
            failures.push(format!(
                "{label}: dusk {:.6e} ± {:.1e} vs DISORT {want:.6e} ({:+.3} %)",
                r.radiance,
                r.stderr,
                100.0 * rel
            ));
        }
        n += 1;
    }
    eprintln!(
        "largest |dusk / DISORT - 1|: {:+.3} % (σ {:.3} %) at {}",
        100.0 * worst.0,
        100.0 * worst.1,
        worst.2
    );
    assert!(failures.is_empty(), "beyond 0.1 % + 4σ:\n{}", failures.join("\n"));
    assert_eq!(n, 35);
}
