//! Multiple scattering: agreement with single scattering at max depth 1, the light MIS at the
//! depth cut, and the ozone-blue twilight zenith (DISORT's plane-parallel check is in
//! `tests/disort.rs`).

use dusk::probe::probe;
use dusk::scene::Scene;

/// Lines of sight: star elevation, camera altitude, view elevation, view azimuth. All lit.
const LINES: [(f64, f64, f64, f64); 8] = [
    (30.0, 1.0, 20.0, 90.0),
    (30.0, 1.0, 10.0, 180.0),
    (-5.711, 1.0, 5.0, 0.0),
    (-5.711, 1.0, 20.0, 90.0),
    (-5.711, 10_000.0, 2.0, 0.0),
    (-5.711, 400_000.0, -19.0, 0.0),
    (-5.711, 400_000.0, -19.5, 90.0),
    (-12.0, 1.0, 5.0, 0.0),
];

/// The multiple-scattering integrator stopped after one event is the single-scattering
/// estimator, sample for sample: the same random numbers give the same bits (a regression
/// check on the path tracer's first segment). Both also match the quadrature reference, to a
/// tolerance (4σ) of at most 3 % of the value.
#[test]
fn depth_one_equals_single_scattering() {
    for (i, &(star, alt, el, az)) in LINES.iter().enumerate() {
        let base = vec![
            format!("star.elevation_deg={star}"),
            format!("camera.altitude_m={alt}"),
            "star.irradiance=unit".to_string(),
            format!("render.seed={i}"),
        ];
        let single = Scene::load(None, &base).unwrap();
        let mut m = base.clone();
        m.extend([
            "render.integrator=multiple".to_string(),
            "render.max_depth=1".to_string(),
        ]);
        let multiple = Scene::load(None, &m).unwrap();
        let a = probe(&single, el, az, 550.0, 200_000);
        let b = probe(&multiple, el, az, 550.0, 200_000);
        assert_eq!(
            (a.radiance.to_bits(), a.stderr.to_bits()),
            (b.radiance.to_bits(), b.stderr.to_bits()),
            "line {i}: single {:.6e} ± {:.1e}, multiple at depth 1 {:.6e} ± {:.1e}",
            a.radiance,
            a.stderr,
            b.radiance,
            b.stderr
        );
        let r = a.reference.unwrap();
        assert!(
            r > 0.0 && 4.0 * b.stderr <= 0.03 * r,
            "line {i}: {r:e} ± {:e}",
            b.stderr
        );
        assert!(
            (b.radiance - r).abs() <= 4.0 * b.stderr + 1e-4 * r,
            "line {i}: {} ± {} vs reference {r}",
            b.radiance,
            b.stderr
        );
    }
}

/// Welch's test of two independent estimates: |a − b| < 4 √(σa² + σb²).
fn welch(a: &dusk::probe::ProbeResult, b: &dusk::probe::ProbeResult) -> f64 {
    (a.radiance - b.radiance) / (a.stderr.powi(2) + b.stderr.powi(2)).sqrt()
}

/// The light MIS (NEE weighted against phase-sampled escapes into the star) is unbiased also
/// when the path is cut at its maximum depth: it agrees with NEE alone (different seeds,
/// Welch's t-test) at max depth 2 and 3, for a star of 10° angular radius seen through
/// forward-peaked scattering, where the escapes carry about a sixth of the light. (Before the
/// escape on the last segment was counted, MIS was 18 % low at depth 2 and 2 % at depth 3.)
#[test]
fn light_mis_agrees_with_nee_alone_at_the_last_depth() {
    for depth in [2, 3] {
        let scene = |mis: bool, seed: u64| {
            Scene::load(
                Some(std::path::Path::new("scenes/fig9.toml")),
                &[
                    "star.angular_radius_deg=10".into(),
                    "star.elevation_deg=30".into(),
                    "star.irradiance=unit".into(),
                    r#"atmosphere.constituent.0.phase={type="henyey-greenstein",g=0.9}"#.into(),
                    "render.sampler=free-flight".into(),
                    format!("render.max_depth={depth}"),
                    format!("render.light_mis={mis}"),
                    format!("render.seed={seed}"),
                ],
            )
            .unwrap()
        };
        let on = probe(&scene(true, 1), 20.0, 10.0, 550.0, 1_000_000);
        let off = probe(&scene(false, 2), 20.0, 10.0, 550.0, 1_000_000);
        let t = welch(&on, &off);
        assert!(
            t.abs() < 4.0 && 4.0 * on.stderr < 0.02 * on.radiance,
            "depth {depth}: light MIS {:.5e} ± {:.1e}, NEE alone {:.5e} ± {:.1e} (t = {t:.1})",
            on.radiance,
            on.stderr,
            off.radiance,
            off.stderr
        );
    }
}

/// The Hulburt effect in the Fig. 8 scene: at dusk ozone's Chappuis band darkens the zenith at
/// 600 nm but not at 450 nm, which keeps the twilight zenith blue; without ozone it turns grey.
#[test]
fn ozone_keeps_the_twilight_zenith_blue() {
    let path = std::path::Path::new("scenes/fig8.toml");
    let ratio = |du: f64| {
        let s = Scene::load(
            Some(path),
            &[format!("atmosphere.ozone_du={du}"), "render.seed=3".into()],
        )
        .unwrap();
        let b = probe(&s, 85.0, 90.0, 450.0, 20_000);
        let r = probe(&s, 85.0, 90.0, 600.0, 20_000);
        (b.radiance / r.radiance, b.stderr / b.radiance + r.stderr / r.radiance)
    };
    let (with, e1) = ratio(300.0);
    let (without, e2) = ratio(0.0);
    assert!(
        with > 2.0 * without,
        "450/600 nm zenith ratio: {with:.2} (± {e1:.2} rel) with ozone, {without:.2} (± {e2:.2} rel) without"
    );
    // And the band towards the star near the horizon is warm: red above blue.
    let s = Scene::load(Some(path), &["render.seed=4".into()]).unwrap();
    let (b, r) = (probe(&s, 2.0, 0.0, 450.0, 20_000), probe(&s, 2.0, 0.0, 650.0, 20_000));
    assert!(
        r.radiance > 1.3 * b.radiance,
        "horizon towards the star: 650 nm {:.3e}, 450 nm {:.3e}",
        r.radiance,
        b.radiance
    );
}

/// Lines of sight in the full model (`scenes/fig8.toml`): star elevation, camera altitude,
/// view elevation, view azimuth, paths per estimator, and the largest 4σ of the difference
/// (Welch's denominator) relative to the baseline's value that the test accepts, so that it
/// keeps its power (at most 15 %). From the ground in deep twilight the baseline's heavy tail
/// allows no such check in a test's time (4σ ≈ 30 % at −12° towards the star with 200 000
/// paths; the −18° zenith would need ≳ 10⁹ paths for 5 %): those lines wait for the twilight
/// estimator; from 400 km, where the limb is lit, −12° and −18° are pinned to a few per cent.
const TWILIGHT_LINES: [(f64, f64, f64, f64, u64, f64); 4] = [
    (-5.711, 1.0, 90.0, 0.0, 400_000, 0.15),
    (-5.711, 1.0, 5.0, 0.0, 100_000, 0.08),
    (-12.0, 400_000.0, -19.0, 0.0, 50_000, 0.04),
    (-18.0, 400_000.0, -19.0, 0.0, 50_000, 0.04),
];

/// The star-directed direction mixture (one-sample MIS of the phase function with a lobe about
/// the star) is unbiased: it agrees with the baseline (different seeds, Welch's t-test) on four
/// lines of sight at dusk and in deep twilight, with the default α = 0.3, g = 0.9, and with a
/// wide, frequent lobe (α = 0.6, g = 0.5) towards the star at dusk.
#[test]
fn star_directed_agrees_with_the_baseline() {
    let path = std::path::Path::new("scenes/fig8.toml");
    let scene = |star: f64, alt: f64, seed: usize, extra: &[&str]| {
        let mut o = vec![
            format!("star.elevation_deg={star}"),
            format!("camera.altitude_m={alt}"),
            format!("render.seed={seed}"),
        ];
        o.extend(extra.iter().map(|s| s.to_string()));
        Scene::load(Some(path), &o).unwrap()
    };
    let mut cases: Vec<(usize, &[&str])> = (0..TWILIGHT_LINES.len())
        .map(|i| (i, &["render.ms_estimator=star-directed"][..]))
        .collect();
    cases.push((
        1,
        &[
            "render.ms_estimator=star-directed",
            "render.star_directed_fraction=0.6",
            "render.star_directed_g=0.5",
        ],
    ));
    let mut failures = Vec::new();
    for (k, &(i, extra)) in cases.iter().enumerate() {
        let (star, alt, el, az, n, max_rel4) = TWILIGHT_LINES[i];
        let base = probe(&scene(star, alt, 100 + k, &[]), el, az, 550.0, n);
        let sd = probe(&scene(star, alt, 200 + k, extra), el, az, 550.0, n);
        let t = welch(&sd, &base);
        let msg = format!(
            "star {star}°, camera {alt} m, view ({el}°, {az}°) {extra:?}: star-directed {:.4e} ± {:.1e}, baseline {:.4e} ± {:.1e} (t = {t:.2})",
            sd.radiance, sd.stderr, base.radiance, base.stderr
        );
        let resolution = 4.0 * (sd.stderr.powi(2) + base.stderr.powi(2)).sqrt() / base.radiance;
        println!("{msg}: 4σ of the difference {:.1} % of the value", 100.0 * resolution);
        if t.abs() >= 4.0 || !(base.radiance > 0.0 && resolution <= max_rel4) {
            failures.push(msg);
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
