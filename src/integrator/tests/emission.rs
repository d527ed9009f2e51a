//! The night sky's own light: glowing slabs against their closed forms, and the background.

use super::*;

/// A plane-parallel slab (planet radius 6.371e9 m) of constant density 0–10 km glowing with a
/// flat continuum of `I` = 100 R/nm zenith intensity (no star above the horizon), with
/// absorption or scattering and `extra` keys.
fn glowing_slab(coefficient: &str, integrator: &str, extra: &str) -> Scene {
    let text = format!(
        r#"
[planet]
radius_m = 6.371e9
[star]
elevation_deg = -60.0
[atmosphere]
top_altitude_m = 10000.0
[[atmosphere.constituent]]
name = "slab"
density = {{ type = "constant", bottom_altitude_m = 0.0, top_altitude_m = 10000.0 }}
{coefficient} = {{ type = "angstrom", coefficient_per_m = 1e-4, reference_nm = 550.0, exponent = 0.0 }}
emission = {{ continuum_rayleigh_per_nm = 100.0 }}
[camera]
altitude_m = 0.001
[render]
integrator = "{integrator}"
max_depth = 256
wavelength_nm = 550.0
{extra}
"#
    );
    Scene::from_str("slab.toml", &text, &[]).unwrap()
}

/// The unattenuated zenith radiance of 100 R/nm at 550 nm (W m⁻² sr⁻¹ nm⁻¹).
fn slab_intensity() -> f64 {
    1e10 * 100.0 * crate::atmosphere::emission::HC_J_NM / 550.0 / (4.0 * std::f64::consts::PI)
}

/// Emission without scattering: a slab of optical depth τ = 1 and constant emission seen from
/// its bottom at zenith cosine μ gives `L = (I/τ)(1 − e^{−τ/μ})`; with an isotropic background
/// `L_b` above it, `+ L_b e^{−τ/μ}`. Single scattering and the path tracer, at μ = 1, 0.5,
/// 0.2 (4σ ≤ 1 % of the value; emission is sampled in proportion to the emitter column, blind to
/// the transmittance, so the grazing lines of a slab that glows where it absorbs need more
/// samples — airglow layers sit above nearly all the extinction).
#[test]
fn a_glowing_absorbing_slab_matches_its_closed_form() {
    let bg = crate::world::Background::from_v_surface_brightness(20.0).radiance(550.0);
    for integrator in ["single", "multiple"] {
        for background in [false, true] {
            let extra = if background {
                "[night]\nbackground = true\nbackground_v_mag_arcsec2 = 20.0"
            } else {
                ""
            };
            let s = glowing_slab("absorption", integrator, extra);
            for mu in [1.0f64, 0.5, 0.2] {
                let el = mu.asin().to_degrees();
                let p = crate::probe::probe(&s, el, 0.0, 550.0, 400_000);
                let tau = 1.0 * (1.0 - 1e-7);
                let mut expected = slab_intensity() / tau * (1.0 - (-tau / mu).exp());
                if background {
                    expected += bg * (-tau / mu).exp();
                }
                assert!(
                    (p.radiance - expected).abs() < 4.0 * p.stderr + 1e-9 * expected
                        && 4.0 * p.stderr < 0.01 * expected,
                    "{integrator}, background {background}, μ = {mu}: {} ± {} vs {expected}",
                    p.radiance,
                    p.stderr
                );
            }
        }
    }
}

/// Emission with conservative scattering: every photon emitted in an isotropically scattering,
/// non-absorbing slab over a black ground leaves it through the top or the bottom, and by
/// symmetry half of each; the downward irradiance at the ground is `2π I` whatever the optical
/// depth (here τ = 1, so most of it has been scattered). Cosine-weighted directions through
/// the path tracer, 4σ ≤ 1.5 %; without the multiple scattering of the emission (depth cut at
/// one event) the same estimate falls short of it.
#[test]
fn a_glowing_scattering_slab_sends_half_its_light_down() {
    let irradiance = |max_depth: u32, n: u64| {
        let s = glowing_slab("scattering", "multiple", "");
        let s = s.edit(|d| d.render.max_depth = max_depth).unwrap();
        let ps = PathSpectra::new(&s.world, crate::spectral::SampledWavelengths::monochromatic(550.0));
        let sums = crate::sampling::estimate::sum_samples(0, n, &|i| {
            let mut st = Stream::new(i, 7, 1);
            let local = crate::sampling::warp::sample_cosine_hemisphere(st.uniform2());
            let ray = Ray::new(s.camera_position(), local);
            // E = ∫ L cos dω = π E_cos[L].
            [std::f64::consts::PI * s.integrator.radiance(&s.world, &ray, &ps, &mut st).total[0]]
        });
        sums.measure(0)
    };
    let expected = 2.0 * std::f64::consts::PI * slab_intensity();
    let e = irradiance(256, 200_000);
    println!("{} ± {} vs {expected}", e.mean, e.stderr);
    assert!(
        (e.mean - expected).abs() < 4.0 * e.stderr && 4.0 * e.stderr < 0.015 * expected,
        "{e:?} vs {expected}"
    );
    // Unscattered (the depth cut at one event): the emission attenuated on its way,
    // `E = 2π (I/τ)(½ − E₃(τ))`, E₃(1) = 0.109692: 0.390308 of the total.
    let unscattered = irradiance(1, 100_000);
    let direct = 0.390_308 * expected;
    assert!(
        (unscattered.mean - direct).abs() < 4.0 * unscattered.stderr && 4.0 * unscattered.stderr < 0.015 * direct,
        "{unscattered:?} vs {direct}"
    );
    // The horizontal illuminance counts the night sky's own light, unscattered (`emitted`) and
    // scattered, once each: K_m ȳ(550) E lux per nm at the slab's one wavelength.
    let lux_per = crate::photometry::KM * crate::spectral::table::cie_xyz(550.0)[1];
    for (depth, want) in [(256, expected), (1, direct)] {
        let s = glowing_slab("scattering", "multiple", "")
            .edit(|d| d.render.max_depth = depth)
            .unwrap();
        let lux = crate::photometry::estimate::horizontal_illuminance(
            &s,
            crate::photometry::estimate::Budget::fixed(if depth == 1 { 50_000 } else { 200_000 }),
        )
        .total();
        let want = lux_per * want;
        assert!(
            (lux.mean - want).abs() < 4.0 * lux.stderr && 4.0 * lux.stderr < 0.02 * want,
            "depth {depth}: {lux:?} vs {want}"
        );
    }
}

/// The background alone through a transparent atmosphere: zero variance, exactly `L_b` at
/// 550 nm for both integrators; and its V surface brightness read back through the photometry
/// (the magnitude-to-radiance conversion against the V passband and zero point): 20.000.
#[test]
fn the_background_alone_is_its_stated_brightness() {
    let text = r#"
[atmosphere]
[[atmosphere.constituent]]
name = "thin"
density = { type = "constant", bottom_altitude_m = 0.0, top_altitude_m = 10000.0 }
absorption = { type = "angstrom", coefficient_per_m = 1e-15, reference_nm = 550.0, exponent = 0.0 }
[night]
background = true
background_v_mag_arcsec2 = 20.0
[render]
integrator = "multiple"
"#;
    let bg = crate::world::Background::from_v_surface_brightness(20.0).radiance(550.0);
    for integrator in [IntegratorKind::Single, IntegratorKind::Multiple] {
        let s = Scene::from_str("bg.toml", text, &[])
            .and_then(|s| s.edit(|d| d.render.integrator = integrator))
            .unwrap();
        for el in [90.0, 30.0, 2.0] {
            let p = crate::probe::probe(&s, el, 0.0, 550.0, 16);
            assert!(
                (p.radiance / bg - 1.0).abs() < 1e-9,
                "{integrator} {el}: {} vs {bg}",
                p.radiance
            );
        }
        let v = crate::photometry::estimate::sky_along(
            &s,
            s.view_direction(90.0, 0.0),
            1,
            crate::photometry::estimate::Budget::fixed(1 << 15),
        )
        .v_magnitude()
        .unwrap();
        assert!((v.mean - 20.0).abs() < 0.005 && v.stderr < 0.002, "{integrator}: {v:?}");
    }
}
