//! The night sky: airglow and the diffuse background against the published dark sky and the
//! van Rhijn function, moonlight against Krisciunas & Schaefer (1991), more than one light
//! against one, and volume emission against closed forms.
//!
//! Sources (README "The night sky"):
//! - Dark zenith: Benn & Ellison 1998 (ING Technical Note 115, La Palma), "at high elevation,
//!   high galactic latitude and high ecliptic latitude, at sunspot minimum, … V = 21.9"; the ESO
//!   SkyCalc model (Noll et al. 2012) gives 21.83 at the zenith for a mean solar flux (130 sfu).
//! - Van Rhijn 1921: a layer at height h seen at zenith distance z is brighter by
//!   `[1 − (R/(R+h))² sin² z]^(−1/2)` (the ESO sky model's `cvr`, Noll et al. 2012 eq. 23).
//! - Krisciunas & Schaefer 1991, PASP 103, 1033, eqs. 1, 3, 9, 15, 21 (implemented below).

use dusk::photometry::estimate::{Budget, horizontal_illuminance, sky_along};
use dusk::probe::probe;
use dusk::scene::Scene;
use std::path::Path;

fn scene(path: &str, overrides: &[&str]) -> Scene {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scene::load(Some(Path::new(path)), &o).unwrap()
}

/// The V-band extinction coefficient (mag per airmass) of the scene's own atmosphere at the
/// camera: 2.5 log₁₀(e) τ(550 nm) to space at the zenith.
fn k_v(s: &Scene) -> f64 {
    use dusk::math::Ray;
    let k = s
        .world
        .atmosphere
        .coefficients(&dusk::spectral::SampledWavelengths::monochromatic(550.0));
    let tau = s
        .world
        .atmosphere
        .optical_depth_to_space(&Ray::new(s.camera_position(), glam::DVec3::Z), &k)[0];
    2.5 * std::f64::consts::LOG10_E * tau
}

fn van_rhijn(height_m: f64, zenith_distance_deg: f64) -> f64 {
    let q = 6_371_000.0 / (6_371_000.0 + height_m) * zenith_distance_deg.to_radians().sin();
    1.0 / (1.0 - q * q).sqrt()
}

/// A moonless dark site (scenes/night-dark.toml: airglow with the ESO model's line intensities,
/// starlight and zodiacal light at 100 S10 above the atmosphere, the full model at 2400 m):
/// the zenith within 0.3 mag of Benn & Ellison's 21.9 V mag/arcsec², with the Monte Carlo
/// error inside the margin.
#[test]
fn the_dark_zenith_matches_the_published_dark_sky() {
    let s = scene("scenes/night-dark.toml", &[]);
    let z = sky_along(&s, s.view_direction(90.0, 0.0), 1, Budget::fixed(1 << 17));
    let m = z.v_magnitude().unwrap();
    println!("dark zenith V = {:.3} ± {:.3} mag/arcsec²", m.mean, m.stderr);
    assert!((m.mean - 21.9).abs() + 4.0 * m.stderr < 0.3, "{m:?}");
    // Its two parts alone are fainter (each part is really there).
    for part in ["night.airglow=false", "night.background=false"] {
        let s = scene("scenes/night-dark.toml", &[part]);
        let p = sky_along(&s, s.view_direction(90.0, 0.0), 2, Budget::fixed(1 << 15))
            .v_magnitude()
            .unwrap();
        assert!(
            p.mean - m.mean > 0.3 + 4.0 * (p.stderr + m.stderr),
            "{part}: {p:?} vs {m:?}"
        );
    }
}

/// Van Rhijn's brightening. (1) A glowing layer alone (no extinction, no scattering; a thin
/// tent at 90 km with a flat continuum, so that the estimator has no variance at all): the
/// radiance at zenith distances 60°, 70° and 80° over the zenith's equals the van Rhijn function
/// of its peak height within 1 %. (2) The airglow of the dark-site scene, with the full model's
/// extinction and scattering: at 70° within 10 % of van Rhijn (at 92 km, the V-weighted height
/// of its layers) times the direct transmittance `10^(−0.4 k (X − 1))` with the model's own k and
/// the plane-parallel airmass.
#[test]
fn airglow_brightens_towards_the_horizon_as_van_rhijn_predicts() {
    let text = r#"
[atmosphere]
top_altitude_m = 200000.0
[[atmosphere.constituent]]
name = "glow"
density = { type = "tent", bottom_altitude_m = 89000.0, peak_altitude_m = 90000.0, top_altitude_m = 91000.0 }
emission = { continuum_rayleigh_per_nm = 10.0 }
[render]
integrator = "single"
"#;
    for integrator in ["single", "multiple"] {
        let s = Scene::from_str("glow.toml", text, &[format!("render.integrator=\"{integrator}\"")]).unwrap();
        let zenith = probe(&s, 90.0, 0.0, 550.0, 64);
        // 10 R/nm at 550 nm: 10¹⁰ · 10 · hc/λ / 4π W m⁻² sr⁻¹ nm⁻¹.
        let expected = 1e10 * 10.0 * 6.62607015e-34 * 299792458.0 / 550e-9 / (4.0 * std::f64::consts::PI);
        assert!(
            (zenith.radiance / expected - 1.0).abs() < 1e-6,
            "{zenith:?} vs {expected}"
        );
        assert!(zenith.stderr <= 1e-9 * zenith.radiance, "{zenith:?}");
        for z in [60.0, 70.0, 80.0] {
            let r = probe(&s, 90.0 - z, 0.0, 550.0, 64).radiance / zenith.radiance;
            let v = van_rhijn(90_000.0, z);
            println!("z = {z}°: {r:.5} vs van Rhijn {v:.5}");
            assert!((r / v - 1.0).abs() < 0.01, "z = {z}: {r} vs {v}");
        }
    }

    let s = scene("scenes/night-dark.toml", &["night.background=false"]);
    let budget = Budget::fixed(1 << 19);
    let l0 = sky_along(&s, s.view_direction(90.0, 0.0), 3, budget).v_mean();
    let l70 = sky_along(&s, s.view_direction(20.0, 0.0), 4, budget).v_mean();
    let ratio = l70.mean / l0.mean;
    let se = ratio * ((l0.stderr / l0.mean).powi(2) + (l70.stderr / l70.mean).powi(2)).sqrt();
    let k = k_v(&s);
    let x = 1.0 / 20f64.to_radians().sin();
    let predicted = van_rhijn(92_000.0, 70.0) * 10f64.powf(-0.4 * k * (x - 1.0));
    println!("full model: 70°/zenith = {ratio:.4} ± {se:.4}; van Rhijn × extinction (k = {k:.3}) {predicted:.4}");
    assert!(
        (ratio / predicted - 1.0).abs() + 4.0 * se / predicted < 0.10,
        "{ratio} ± {se} vs {predicted}"
    );
}

/// Krisciunas & Schaefer (1991): the Moon's V-band sky brightness in nanolamberts,
/// `B = f(ρ) I* 10^(−0.4 k X(Zm)) [1 − 10^(−0.4 k X(Z))]` with the scattering function
/// `f(ρ) = 10^5.36 (1.06 + cos²ρ) + 10^(6.15 − ρ/40)` (ρ ≥ 10°), the Moon's illuminance
/// `I* = 10^(−0.4 (3.84 + 0.026|α| + 4×10⁻⁹ α⁴))` foot-candles and the airmass
/// `X(Z) = (1 − 0.96 sin² Z)^(−1/2)`, converted to V mag/arcsec² by their eq. 1.
fn krisciunas_schaefer(rho_deg: f64, alpha_deg: f64, moon_zd: f64, sky_zd: f64, k: f64) -> f64 {
    let f = 10f64.powf(5.36) * (1.06 + rho_deg.to_radians().cos().powi(2)) + 10f64.powf(6.15 - rho_deg / 40.0);
    let a = alpha_deg.abs();
    let i_star = 10f64.powf(-0.4 * (3.84 + 0.026 * a + 4e-9 * a.powi(4)));
    let x = |z: f64| (1.0 - 0.96 * z.to_radians().sin().powi(2)).powf(-0.5);
    let b = f * i_star * 10f64.powf(-0.4 * k * x(moon_zd)) * (1.0 - 10f64.powf(-0.4 * k * x(sky_zd)));
    (20.7233 - (b / 34.08).ln()) / 0.92104
}

/// Moonlight: the sky's V brightness at the zenith and 30° from the Moon, for Moon altitudes
/// 20°, 40°, 60° and phase angles 0–90°, within 0.5 mag of Krisciunas & Schaefer with the
/// model's own extinction coefficient k (theirs, 0.172, is Mauna Kea's; sea level with the full
/// model's aerosols has about 0.25). Moonlight only (no airglow, the Sun 50° below the opposite
/// horizon). Where a physical model should differ: K&S's f(ρ) is an empirical fit to one site's
/// aerosols, and their single-scattering form has no multiple scattering (which brightens the
/// sky far from the Moon).
#[test]
fn moonlit_sky_matches_krisciunas_and_schaefer() {
    // (Moon altitude, phase angle).
    for (alt, phase) in [(20.0, 0.0), (40.0, 45.0), (60.0, 90.0), (30.0, 20.0), (50.0, 70.0)] {
        let s = scene(
            "scenes/night-moon.toml",
            &[
                "night.airglow=false",
                "night.background=false",
                "star.elevation_deg=-50",
                &format!("light.0.elevation_deg={alt}"),
                &format!("light.0.phase_angle_deg={phase}"),
            ],
        );
        let k = k_v(&s);
        // Views relative to the Sun's azimuth (180° from the Moon's): the zenith, and 30° above
        // the Moon along its vertical.
        let near = if alt + 30.0 < 90.0 { alt + 30.0 } else { alt - 30.0 };
        for (el, rho) in [(90.0, 90.0 - alt), (near, 30.0)] {
            let dir = s.view_direction(el, 180.0);
            let m = sky_along(&s, dir, 5, Budget::fixed(1 << 15)).v_magnitude().unwrap();
            let ks = krisciunas_schaefer(rho, phase, 90.0 - alt, 90.0 - el, k);
            println!(
                "Moon {alt}°, α = {phase}°, view {el}° (ρ = {rho}°): {:.3} ± {:.3} vs K&S {ks:.3} (k = {k:.3})",
                m.mean, m.stderr
            );
            assert!(
                (m.mean - ks).abs() + 4.0 * m.stderr < 0.5,
                "Moon {alt}°, α {phase}°, view {el}°: {m:?} vs {ks}"
            );
        }
    }
}

/// Under a full Moon 60° up the ground receives 0.1–0.3 lx (K&S's full Moon outside the
/// atmosphere, 0.313 lx at normal incidence; measured full-Moon nights reach ~0.2 lx, Krieg 2021).
#[test]
fn full_moon_illuminance_is_a_few_tenths_of_a_lux() {
    let s = scene(
        "scenes/night-moon.toml",
        &[
            "star.elevation_deg=-30",
            "light.0.elevation_deg=60",
            "light.0.phase_angle_deg=0",
        ],
    );
    let e = horizontal_illuminance(&s, Budget::fixed(1 << 15)).total();
    println!("full Moon at 60°: {:.4} ± {:.4} lx", e.mean, e.stderr);
    assert!(e.mean - 4.0 * e.stderr > 0.15 && e.mean + 4.0 * e.stderr < 0.3, "{e:?}");
}

/// Two stars at the same place (`[star]` and a `[[light]]` copy at half its irradiance) give
/// 1.5 times one star's radiance, with multiple scattering at dusk (Welch's test, different
/// seeds, 4σ of the difference at most 2 % of the value), on three lines of sight. The
/// selection pmf is then 0.65 / 0.35, not uniform, and enters every MIS weight. (Two identical
/// stars, the issue's case, are this with scale 1; the pmf is then exactly 1/2.)
#[test]
fn two_identical_stars_are_twice_one() {
    for (i, (el, az)) in [(10.0, 30.0), (45.0, 90.0), (5.0, 180.0)].into_iter().enumerate() {
        let base = [
            "star.elevation_deg=10",
            "star.irradiance=unit",
            "render.integrator=multiple",
        ];
        let one = scene(
            "scenes/fig1.toml",
            &[&base[..], &[&format!("render.seed={}", 2 * i)]].concat(),
        );
        let twin = r#"light=[{elevation_deg=10.0,irradiance="unit",irradiance_scale=0.5}]"#;
        let two = scene(
            "scenes/fig1.toml",
            &[&base[..], &[twin, &format!("render.seed={}", 2 * i + 1)]].concat(),
        );
        assert_eq!(two.world.lights().len(), 2);
        assert!((two.world.light_pmf(0) - (0.9 / 1.5 + 0.05)).abs() < 1e-9);
        let a = probe(&one, el, az, 550.0, 240_000);
        let b = probe(&two, el, az, 550.0, 240_000);
        let d = b.radiance - 1.5 * a.radiance;
        let se = (b.stderr.powi(2) + 2.25 * a.stderr.powi(2)).sqrt();
        println!(
            "view ({el}°, {az}°): two {:.5e} ± {:.1e}, 1.5 × one {:.5e} ± {:.1e}",
            b.radiance,
            b.stderr,
            1.5 * a.radiance,
            1.5 * a.stderr
        );
        assert!(
            d.abs() < 4.0 * se && 4.0 * se < 0.02 * b.radiance,
            "view ({el}, {az}): {d} vs {se}"
        );
    }
}

/// Two lights of different strength and place — the Sun 10° below the horizon and the Moon 2°
/// above the opposite one (scenes/twilight-moonrise.toml; the Moon carries most of the light and
/// the selection pmf), and two stars by day — with single scattering: the
/// estimate with light selection by estimated contribution agrees with the sum of the
/// per-light quadrature references on six lines of sight (4σ ≤ 3 % of the value).
#[test]
fn two_lights_agree_with_the_per_light_reference() {
    let moonrise = scene(
        "scenes/twilight-moonrise.toml",
        &[
            "night.airglow=false",
            "night.background=false",
            "render.integrator=single",
        ],
    );
    let day = scene(
        "scenes/fig1.toml",
        &[
            "star.elevation_deg=20",
            r#"light=[{elevation_deg=50.0,azimuth_deg=120.0,irradiance_scale=0.5}]"#,
        ],
    );
    // Both lights carry a share of the light on these lines (checked through the pmf).
    assert!(moonrise.world.light_pmf(1) > 0.1 && day.world.light_pmf(1) > 0.2);
    for (s, el, az) in [
        (&moonrise, 90.0, 0.0),
        (&moonrise, 5.0, 180.0),
        (&moonrise, 20.0, 90.0),
        (&day, 90.0, 0.0),
        (&day, 30.0, 120.0),
        (&day, 10.0, 270.0),
    ] {
        let p = probe(
            s,
            el,
            az,
            550.0,
            if s.world.lights().len() > 1 && s.source.contains("moonrise") {
                1_000_000
            } else {
                400_000
            },
        );
        let r = p.reference.unwrap();
        println!(
            "{} view ({el}°, {az}°): {:.5e} ± {:.1e}, reference {r:.5e}",
            s.source, p.radiance, p.stderr
        );
        assert!(
            4.0 * p.stderr <= 0.03 * r && (p.radiance - r).abs() < 4.0 * p.stderr,
            "{p:?} vs {r}"
        );
    }
}
