//! The path tracer: finite estimates for random geometry, the directly seen star, and the
//! light-selection pmf with several lights.

use super::*;

mod random_geometry {
    use super::*;
    use crate::integrator::volpath::multiple_scattering;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// No NaN or infinity, and no negative radiance, from either integrator with any
        /// sampler, for random cameras (1 m to 3000 km), directions and star elevations, in the
        /// simple and the full atmosphere.
        #[test]
        fn estimates_are_finite_and_nonnegative(
            alt in 1.0f64..3.0e6, el in -90.0f64..90.0, az in 0.0f64..360.0,
            star in -90.0f64..90.0, kind in 0usize..3, full in proptest::bool::ANY, seed in 0u64..1000,
        ) {
            let s = Scene::load(None, &[]).and_then(|s| s.edit(|d| {
                d.camera.altitude_m = alt;
                d.star.elevation_deg = Some(star);
                d.render.distance = crate::distance::DistanceSamplerKind::ALL[kind];
                d.render.max_depth = 8;
                if full {
                    d.atmosphere.preset = Some(crate::scene::Preset::Full);
                    d.atmosphere.top_altitude_m = Some(2_000_000.0);
                }
            })).unwrap();
            let ray = line_ray(&s, el, az);
            for i in 0..8 {
                let mut st = Stream::new(seed, i, 7);
                let ps = PathSpectra::new(&s.world, SampledWavelengths::sample_visible(st.uniform()));
                let a = single_scattering(&s.world, &single_settings(&s), &ray, &ps, &mut st);
                let m = MultipleScattering { sampler: s.integrator.sampler(), mis: HeroMis::Balance, max_depth: 8, light_mis: true, star_directed: None, guide: None };
                let b = multiple_scattering(&s.world, &m, &ray, &ps, &mut st);
                for v in [a, b.total, b.layers.direct, b.layers.single, b.layers.multiple] {
                    prop_assert!(v.is_finite() && v.0.iter().all(|&x| x >= 0.0), "{v:?}");
                }
            }
        }
    }
}

/// A camera ray into the star's disk sees it directly, attenuated by the whole atmosphere:
/// the `direct` layer is `E·exp(−τ)/Ω` with `τ` by adaptive quadrature of the extinction along
/// the ray (independent of the Chapman columns); nothing else goes into it.
#[test]
fn the_directly_seen_star_is_the_direct_layer() {
    use crate::math::quadrature::integrate;
    let s = line_scene(20.0, 1.0, |d| d.render.integrator = IntegratorKind::Multiple);
    let Integrator::Multiple(m) = s.integrator.clone() else {
        unreachable!()
    };
    let ray = Ray::new(s.camera_position(), s.star().direction());
    let ps = PathSpectra::new(&s.world, SampledWavelengths::monochromatic(550.0));
    let atm = &s.world.atmosphere;
    let top = intersect_sphere(&ray, atm.top_radius).unwrap().1;
    let tau = integrate(|t| atm.sigma_at(ray.at(t).length(), &ps.k).1[0], 0.0, top, 1e-10, 0.0);
    let want = (-tau).exp() / s.star().solid_angle();
    for i in 0..50 {
        let l = m.radiance_of(&s.world, &ray, &ps, &mut Stream::new(i, 0, 1));
        assert!(
            (l.layers.direct[0] / want - 1.0).abs() < 1e-6,
            "{:e} vs {want:e}",
            l.layers.direct[0]
        );
        // Scattered light is filed elsewhere; it is tiny next to the disk's radiance.
        assert!(l.layers.single[0] < 1e-3 * want && l.layers.multiple[0] < 1e-3 * want);
    }
    // Looking away from the disk, there is no direct light.
    let away = line_ray(&s, 20.0, 180.0);
    assert_eq!(
        m.radiance_of(&s.world, &away, &ps, &mut Stream::new(0, 0, 1))
            .layers
            .direct[0],
        0.0
    );
}

/// A world with two identical stars in the same place gives twice the radiance of one: the
/// light-selection pmf enters the NEE estimate (single scattering, against twice the one-star
/// reference) and the light-MIS weights (multiple scattering with a large star, against twice
/// a one-star estimate by Welch's test, different seeds).
#[test]
fn two_identical_stars_give_twice_the_light() {
    let one = line_scene(-5.711, 1.0, |d| d.star.angular_radius_deg = 8.0);
    let star = one.world.lights()[0];
    let two = World::new(one.world.atmosphere.clone(), one.world.ground, vec![star, star]).unwrap();
    let ray = line_ray(&one, 20.0, 10.0);
    let ss = single_settings(&one);
    let n = 400_000;
    let stats = |world: &World, f: &dyn Fn(&World, &PathSpectra, &mut Stream) -> f64, seed: u64| {
        let ps = PathSpectra::new(world, SampledWavelengths::monochromatic(550.0));
        let (mut m1, mut m2) = (0.0, 0.0);
        for i in 0..n {
            let x = f(world, &ps, &mut Stream::new(i, 0, seed));
            m1 += x;
            m2 += x * x;
        }
        let mean = m1 / n as f64;
        (mean, ((m2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt())
    };
    let single = |w: &World, ps: &PathSpectra, st: &mut Stream| single_scattering(w, &ss, &ray, ps, st)[0];
    let reference = reference_single(&one.world, &ray, 550.0, DiskRule::default());
    let (m, se) = stats(&two, &single, 1);
    assert!(
        (m - 2.0 * reference).abs() < 4.0 * se && 4.0 * se < 0.02 * 2.0 * reference,
        "two stars {m:e} ± {se:e}, twice one star's reference {:e}",
        2.0 * reference
    );
    let ms = MultipleScattering {
        sampler: DistanceSamplerKind::ShadowAware,
        mis: HeroMis::Balance,
        max_depth: 3,
        light_mis: true,
        star_directed: None,
        guide: None,
    };
    let multiple = |w: &World, ps: &PathSpectra, st: &mut Stream| ms.radiance_of(w, &ray, ps, st).total[0];
    let (a, sa) = stats(&two, &multiple, 2);
    let (b, sb) = stats(&one.world, &multiple, 3);
    let t = (a - 2.0 * b) / (sa * sa + 4.0 * sb * sb).sqrt();
    assert!(
        t.abs() < 4.0,
        "two stars {a:e} ± {sa:e}, one star {b:e} ± {sb:e} (t = {t:.2})"
    );
}

/// The star-directed mixture with two different stars (its lobe is a mixture over the lights'
/// centres, weighted by the light-selection pmf) agrees with the baseline by Welch's test,
/// different seeds: large disks seen through forward-peaked aerosols at dusk, where the
/// phase-sampled escapes into the disks carry part of the light and the light MIS weighs them
/// with the mixture's density.
#[test]
fn star_directed_with_two_stars_agrees_with_the_baseline() {
    let one = line_scene(-5.711, 1.0, |d| d.star.angular_radius_deg = 8.0);
    let first = one.world.lights()[0];
    let second = crate::light::Light::DistantDisk(crate::light::Star::new(
        25.0,
        120.0,
        6f64.to_radians(),
        first.irradiance_kind(),
    ));
    let two = World::new(one.world.atmosphere.clone(), one.world.ground, vec![first, second]).unwrap();
    let ray = line_ray(&one, 20.0, 10.0);
    let base = MultipleScattering {
        sampler: DistanceSamplerKind::ShadowAware,
        mis: HeroMis::Balance,
        max_depth: 4,
        light_mis: true,
        star_directed: None,
        guide: None,
    };
    let sd = MultipleScattering {
        star_directed: Some(StarLobe { fraction: 0.5, g: 0.9 }),
        guide: None,
        ..base
    };
    let n = 200_000;
    let stats = |m: &MultipleScattering, seed: u64| {
        let ps = PathSpectra::new(&two, SampledWavelengths::monochromatic(550.0));
        let (mut m1, mut m2) = (0.0, 0.0);
        for i in 0..n {
            let x = m.radiance_of(&two, &ray, &ps, &mut Stream::new(i, 0, seed)).total[0];
            m1 += x;
            m2 += x * x;
        }
        let mean = m1 / n as f64;
        (mean, ((m2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt())
    };
    let (a, sa) = stats(&base, 5);
    let (b, sb) = stats(&sd, 6);
    let t = (b - a) / (sa * sa + sb * sb).sqrt();
    assert!(
        t.abs() < 4.0 && 4.0 * (sa * sa + sb * sb).sqrt() < 0.03 * a,
        "star-directed {b:e} ± {sb:e}, baseline {a:e} ± {sa:e} (t = {t:.2})"
    );
}

/// With `α = 0` the star-directed estimator is the baseline, path for path: the same
/// random numbers give the same bits, in the full model, with hero-wavelength spectra (so
/// that the spectral MIS ratios differ), on lines at dusk and in deep twilight.
#[test]
fn star_directed_at_zero_fraction_is_the_baseline() {
    for (star, el, az) in [
        (-5.711, 90.0, 0.0),
        (-5.711, 10.0, 180.0),
        (-12.0, 5.0, 0.0),
        (-18.0, 90.0, 0.0),
    ] {
        let scene = fig8(star);
        let base = MultipleScattering {
            sampler: crate::distance::DistanceSamplerKind::ShadowAware,
            mis: HeroMis::Balance,
            max_depth: 32,
            light_mis: true,
            star_directed: None,
            guide: None,
        };
        let zero = MultipleScattering {
            star_directed: Some(StarLobe { fraction: 0.0, g: 0.9 }),
            ..base.clone()
        };
        let ray = Ray::new(scene.camera_position(), scene.view_direction(el, az));
        let mut nonzero = 0;
        for i in 0..20_000u64 {
            let ps = PathSpectra::new(
                &scene.world,
                SampledWavelengths::sample_visible((i as f64 + 0.5) / 20_000.0),
            );
            let a = base.radiance_of(&scene.world, &ray, &ps, &mut Stream::new(i, 0, 3));
            let b = zero.radiance_of(&scene.world, &ray, &ps, &mut Stream::new(i, 0, 3));
            let bits = |r: &Radiance| {
                [r.total, r.layers.direct, r.layers.single, r.layers.multiple].map(|x| x.0.map(f64::to_bits))
            };
            assert_eq!(bits(&a), bits(&b), "star {star}°, view ({el}°, {az}°), path {i}");
            nonzero += usize::from(a.total[0] > 0.0);
        }
        assert!(nonzero > 100, "star {star}°: only {nonzero} paths carry light");
    }
}
