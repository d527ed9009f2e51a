use super::*;
use crate::integrator::reference::{DiskRule, reference_single_spectrum};
use crate::sampling::Stream;
use crate::sampling::testing::{Chi2, sidak_alpha};
use crate::scene::Scene;
use std::path::Path;

fn fig8(star_el: f64) -> Scene {
    Scene::load(
        Some(Path::new("scenes/fig8.toml")),
        &[format!("star.elevation_deg={star_el}")],
    )
    .unwrap()
}

const SMALL: GuideResolution = GuideResolution {
    altitudes: 10,
    star_angles: 24,
    cosines: 16,
    azimuths: 8,
};

/// A point `h` metres above the ground, `ang` radians from the camera towards the star's
/// azimuth (the camera sits at the north pole, the star in the x-z plane).
fn point(world: &World, h: f64, ang: f64) -> DVec3 {
    let s = world.lights()[0].direction();
    let east = DVec3::new(s.x, s.y, 0.0).normalize();
    (DVec3::Z * ang.cos() + east * ang.sin()) * (world.ground.min_radius() + h)
}

/// The guide's sampler against its own density, binned in `(μ, φ)` about the local zenith
/// (`φ` from the star's azimuth): at 3 km and 27 km above the camera at −12° (between
/// altitude nodes, where four nodes blend), and 400 km towards the star at 60 km. The same
/// samples must reject the uniform density on the sphere.
#[test]
fn guide_sampler_passes_chi_square() {
    let scene = fig8(-12.0);
    let world = &scene.world;
    let guide = RadianceGuide::build(world, [550.0; 4], SMALL);
    let places = [(3_000.0, 0.0), (27_000.0, 0.0), (60_000.0, 400e3 / 6.371e6)];
    let alpha = sidak_alpha(0.01, places.len());
    let chi2 = Chi2::new([-1.0, 1.0], [-PI, PI], 31, 15);
    for (k, &(h, ang)) in places.iter().enumerate() {
        let x = point(world, h, ang);
        let frame = local_frame(x.normalize(), world.lights()[0].direction());
        let mut st = Stream::new(5, k as u64, 17);
        let samples: Vec<[f64; 2]> = (0..200_000)
            .map(|_| {
                let d = guide.sample(world, x, st.uniform2());
                assert!((d.length() - 1.0).abs() < 1e-12, "{d:?}");
                let l = frame.to_local(d);
                [l.z.clamp(-1.0, 1.0), l.y.atan2(l.x)]
            })
            .collect();
        let density = |c: f64, phi: f64| {
            let s = (1.0 - c * c).max(0.0).sqrt();
            guide.pdf(world, x, frame.to_world(DVec3::new(s * phi.cos(), s * phi.sin(), c)))
        };
        chi2.assert_fits(&samples, density, alpha, &format!("guide at {h} m, {ang} rad"));
        assert!(chi2.p_value(&samples, |_, _| 1.0 / (4.0 * PI)) < 1e-6);
    }
}

/// The build's quadrature (8-point Gauss-Legendre in opacity per lit interval, point star)
/// against the deterministic single-scattering reference on lines of sight at −6°, lit and
/// partly shadowed: within 30 % (measured −26 % … −4 %; the transmittance towards the star
/// rises steeply inside a lit interval near the terminator, which eight nodes resolve only
/// coarsely — 16 nodes give −4 … +13 % at twice the build time). A guide only shapes the
/// sampling, so its error costs variance, not bias; a wrong formula (phase, transmittance,
/// shadow) would be off by far more.
#[test]
fn guide_quadrature_matches_the_reference() {
    let scene = fig8(-6.0);
    let world = &scene.world;
    let light = world.lights()[0];
    let wl = SampledWavelengths {
        lambda: [550.0; 4],
        pdf: [1.0; 4],
    };
    let ps = Lanes {
        wl,
        k: world.atmosphere.coefficients(&wl),
    };
    let s = light.direction();
    let mut checked = 0;
    for &(h, el, az) in &[
        (1.0, 90.0, 0.0),
        (1.0, 5.0, 0.0),
        (1.0, 2.0, 30.0),
        (1.0, 20.0, 180.0),
        (10_000.0, 0.0, 0.0),
        (30_000.0, -3.0, 20.0),
    ] {
        let x = point(world, h, 0.0);
        let frame = local_frame(x.normalize(), s);
        let (e, a) = (f64::to_radians(el), f64::to_radians(az));
        let dir = frame.to_world(DVec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin()));
        let ray = Ray::new(x, dir);
        let got = single_scattered(world, &ps, &ray, s) / 4.0;
        let want = reference_single_spectrum(world, &light, &ray, &[550.0], DiskRule::Point)[0];
        assert!(want > 0.0, "line ({h} m, {el}°, {az}°) is dark");
        println!(
            "line ({h} m, {el}°, {az}°): guide {got:e}, reference {want:e}, {:+.2} %",
            100.0 * (got / want - 1.0)
        );
        assert!(
            (got - want).abs() <= 0.3 * want,
            "line ({h} m, {el}°, {az}°): guide {got:e}, reference {want:e}"
        );
        checked += 1;
    }
    assert_eq!(checked, 6);
}

/// The table follows the light: at −12° from 3 km, the direction the guide draws most
/// often points towards the star's azimuth, just above the horizon, and a corrupted table
/// (flipped in `μ`) no longer does.
#[test]
fn guide_points_at_the_lit_shell() {
    let scene = fig8(-12.0);
    let world = &scene.world;
    let guide = RadianceGuide::build(world, [550.0; 4], SMALL);
    let x = point(world, 3_000.0, 0.0);
    let frame = local_frame(x.normalize(), world.lights()[0].direction());
    let mean_dir = |g: &RadianceGuide| {
        let mut st = Stream::new(1, 2, 3);
        let mut m = DVec3::ZERO;
        for _ in 0..20_000 {
            m += frame.to_local(g.sample(world, x, st.uniform2()));
        }
        m / 20_000.0
    };
    let m = mean_dir(&guide);
    assert!(m.x > 0.5 && m.z > 0.0 && m.z < 0.3, "mean guided direction {m:?}");
    let f = mean_dir(&guide.corrupted(Corruption::FlipCosine));
    assert!(f.z < 0.0, "flipped guide's mean direction {f:?}");
}
