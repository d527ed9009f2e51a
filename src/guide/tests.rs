use super::grid::local_frame;
use super::*;
use crate::math::Ray;
use crate::sampling::Stream;
use crate::scene::Scene;
use crate::scene::{LightSection, SceneFile};
use crate::testing::{Chi2, sidak_alpha};
use std::path::Path;

/// fig8's scene with the star `star_el`° up.
pub(super) fn fig8(star_el: f64) -> Scene {
    fig8_with(|d| d.star.elevation_deg = Some(star_el))
}

/// fig8's scene with `edit` applied.
fn fig8_with(edit: impl FnOnce(&mut SceneFile)) -> Scene {
    Scene::load(Some(Path::new("scenes/fig8.toml")), &[])
        .unwrap()
        .edit(edit)
        .unwrap()
}

/// A small grid for the tests.
pub(super) const SMALL: GuideResolution = GuideResolution {
    altitudes: 10,
    star_angles: 24,
    cosines: 16,
    azimuths: 8,
};

/// Four lanes at 550 nm and their coefficients.
pub(super) fn lanes_550(world: &World) -> Lanes {
    Lanes::at(world, [550.0; 4])
}

/// A point `h` metres above the ground, `ang` radians from the camera towards the star's
/// azimuth (the camera sits at the north pole, the star in the x-z plane).
pub(super) fn point(world: &World, h: f64, ang: f64) -> DVec3 {
    let s = world.lights()[0].direction();
    let east = DVec3::new(s.x, s.y, 0.0).normalize();
    (DVec3::Z * ang.cos() + east * ang.sin()) * (world.ground.surface_radius() + h)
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

/// The ground bounce's sampler against its own density, binned in `(μ, φ)` on the upper
/// hemisphere: on the ground under the camera at −6° (dusk) and at −12° (sky-lit only), and
/// 700 km towards the star at −6°, where the star angle falls between nodes. Every direction is
/// above the horizon, and the same samples must reject the cosine density (the ground's own
/// sampler), which they would match if the guide's light were ignored.
#[test]
fn ground_sampler_passes_chi_square() {
    let places = [(-5.711, 0.0), (-12.0, 0.0), (-5.711, 700e3 / 6.371e6)];
    let alpha = sidak_alpha(0.01, places.len());
    let chi2 = Chi2::new([0.0, 1.0], [-PI, PI], 21, 15);
    for (k, &(star, ang)) in places.iter().enumerate() {
        let scene = fig8(star);
        let world = &scene.world;
        let guide = RadianceGuide::build(world, [550.0; 4], SMALL);
        let x = point(world, 0.0, ang);
        let frame = local_frame(x.normalize(), world.lights()[0].direction());
        let mut st = Stream::new(6, k as u64, 17);
        let samples: Vec<[f64; 2]> = (0..200_000)
            .map(|_| {
                let d = guide.sample_ground(world, x, st.uniform2());
                assert!((d.length() - 1.0).abs() < 1e-12, "{d:?}");
                let l = frame.to_local(d);
                assert!(l.z > 0.0, "a bounce into the ground: {l:?}");
                [l.z.min(1.0), l.y.atan2(l.x)]
            })
            .collect();
        let density = |c: f64, phi: f64| {
            let s = (1.0 - c * c).max(0.0).sqrt();
            guide.pdf_ground(world, x, frame.to_world(DVec3::new(s * phi.cos(), s * phi.sin(), c)))
        };
        let at = format!("ground bounce at {star}°, {ang} rad");
        chi2.assert_fits(&samples, density, alpha, &at);
        assert!(chi2.p_value(&samples, |c, _| c / PI) < 1e-6, "{at}: as good as cosine");
    }
}

/// The guide's radiance lookup (its roulette's estimate of the light ahead) gives back, at a
/// node and towards a cell's centre, the radiance the build computed there: with single
/// scattering alone, `single_scattered` along that ray (to 1e-6; the build takes the cells on
/// the star's side of the azimuth plane, the lookup also their mirror images), at three nodes
/// from 1 km to 60 km. A lookup that mixed up cells, nodes or the normalisation of the cells'
/// probabilities would miss by far more.
#[test]
fn guide_radiance_is_the_tables() {
    let scene = fig8(-5.711);
    let world = &scene.world;
    let guide = RadianceGuide::build_orders(world, [550.0; 4], SMALL, 1);
    let axis = world.lights()[0].direction();
    let ps = lanes_550(world);
    let cells = SMALL.cosines * SMALL.azimuths;
    let mut lit = 0;
    for &(i, j) in &[(3, 12), (5, 20), (8, 3)] {
        let (x, frame) = guide.node_frame(axis, i, j);
        let cases: Vec<(usize, f64, DVec3, f64)> = (0..cells)
            .step_by(5)
            .flat_map(|c| [(c, 1.0), (c, -1.0)])
            .map(|(c, sign)| {
                let dir = frame.to_world(guide.cell_direction(c, sign)).normalize();
                (c, sign, dir, single_scattered(world, &ps, &Ray::new(x, dir), axis))
            })
            .collect();
        // The node's position is exact only to rounding, which blends in its neighbours with
        // weights of order 1e-15: an allowance of 1e-12 of the node's brightest cell.
        let brightest = cases.iter().map(|c| c.3).fold(0.0, f64::max);
        for (c, sign, dir, want) in cases {
            let got = guide.radiance(world, x, dir);
            assert!(
                (got - want).abs() <= 1e-6 * want + 1e-12 * brightest,
                "node ({i}, {j}), cell {c}, side {sign}: lookup {got:e}, table {want:e}"
            );
            lit += usize::from(want > 0.0);
        }
    }
    assert!(lit > 20, "only {lit} lit cells");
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

/// fig8's scene text with the star `star`° up and a second, faint star (`[[light]]`, 10⁻⁶ of
/// the Sun, about the full Moon's irradiance) 2° up on the other side: deep twilight under a
/// rising Moon.
fn two_lights(star: f64) -> Scene {
    fig8_with(|d| {
        d.star.elevation_deg = Some(star);
        d.light = vec![LightSection {
            elevation_deg: Some(2.0),
            azimuth_deg: Some(180.0),
            irradiance_scale: Some(1e-6),
            ..LightSection::default()
        }];
    })
}

/// With two lights the guide weighs each light's table (per unit irradiance) by the light's
/// irradiance: its radiance lookup (the roulette's estimate, and what the NEE's light
/// selection follows) equals the irradiance-weighted sum of two guides built for each light
/// alone, over the irradiances' sum, at points from the ground to 60 km and in directions all
/// round (to 1e-9). The NEE's selection is half the lights' shares of that radiance, half the
/// world's pmf: towards the rising second light at −10°, where the world's pmf (single
/// scattering at the zenith and the direct light) gives the star under 10 %, the star's
/// multiply scattered light is most of the sky and its selection rises above a third.
#[test]
fn two_lights_are_weighed_by_their_irradiance() {
    let two = two_lights(-10.0);
    let world = &two.world;
    let alone = [
        fig8(-10.0),
        fig8_with(|d| {
            d.star.elevation_deg = Some(2.0);
            d.star.azimuth_deg = Some(180.0);
        }),
    ];
    let both = RadianceGuide::build_orders(world, [550.0; 4], SMALL, 1);
    let guides = alone
        .each_ref()
        .map(|s| RadianceGuide::build_orders(&s.world, [550.0; 4], SMALL, 1));
    let e: Vec<f64> = world.lights().iter().map(|l| l.irradiance(550.0)).collect();
    assert!(e[1] / e[0] > 0.5e-6 && e[1] / e[0] < 2e-6, "{e:?}");
    let mut st = Stream::new(9, 0, 1);
    let mut checked = 0;
    for &(h, ang) in &[(1.0, 0.0), (5_000.0, 0.3), (20_000.0, -0.05), (60_000.0, 0.01)] {
        let x = point(world, h, ang);
        for _ in 0..40 {
            let [u0, u1] = st.uniform2();
            let (z, phi) = (1.0 - 2.0 * u0, 2.0 * PI * u1);
            let s = (1.0 - z * z).sqrt();
            let dir = DVec3::new(s * phi.cos(), s * phi.sin(), z);
            let parts = [0, 1].map(|l| guides[l].radiance(&alone[l].world, x, dir));
            let want = (e[0] * parts[0] + e[1] * parts[1]) / (e[0] + e[1]);
            let got = both.radiance(world, x, dir);
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1e-30),
                "at {h} m, {dir:?}: {got:e} against {want:e} ({parts:?})"
            );
            checked += usize::from(parts[0] > 0.0 && parts[1] > 0.0);
            let sel = both.nee_selection(world, x, dir);
            if want > 0.0 {
                let share = e[0] * parts[0] / (e[0] * parts[0] + e[1] * parts[1]);
                let p0 = 0.5 * share + 0.5 * world.light_pmf(0);
                assert!((sel.pmf(0) - p0).abs() < 1e-12 && (sel.pmf(0) + sel.pmf(1) - 1.0).abs() < 1e-12);
            }
        }
    }
    assert!(checked > 40, "only {checked} directions see both lights");
    // From the ground, 30° up towards the second light.
    let x = point(world, 1.0, 0.0);
    let frame = local_frame(x.normalize(), world.lights()[0].direction());
    let dir = frame.to_world(DVec3::new(-30f64.to_radians().cos(), 0.0, 30f64.to_radians().sin()));
    let sel = both.nee_selection(world, x, dir);
    assert!(
        world.light_pmf(0) < 0.1 && sel.pmf(0) > 0.33,
        "world's pmf {}, the guide's {}",
        world.light_pmf(0),
        sel.pmf(0)
    );
}

/// With two lights the guide's direction samplers (the medium's and the ground's) draw a light
/// by its share of the table's light at the point, then from its table: each fits its own
/// density (chi-square) at the ground, 10 km and 40 km up (medium) and on the ground under the
/// camera and 500 km towards the star (ground), at −10° under the rising second light; and the
/// same samples reject the mixture by the world's pmf, which gives the twilight star a few per
/// cent although its light is about half of the sky's there.
#[test]
fn two_lights_guide_samplers_pass_chi_square() {
    let two = two_lights(-10.0);
    let world = &two.world;
    let guide = RadianceGuide::build(world, [550.0; 4], SMALL);
    let cases = [
        (Directions::Medium, 1.0, 0.0),
        (Directions::Medium, 10_000.0, 0.0),
        (Directions::Medium, 40_000.0, 0.05),
        (Directions::Ground, 0.0, 0.0),
        (Directions::Ground, 0.0, 500e3 / 6.371e6),
    ];
    let alpha = sidak_alpha(0.01, cases.len());
    for (k, &(which, h, ang)) in cases.iter().enumerate() {
        let x = point(world, h, ang);
        let frame = local_frame(x.normalize(), world.lights()[0].direction());
        let lower = if matches!(which, Directions::Ground) { 0.0 } else { -1.0 };
        let chi2 = Chi2::new([lower, 1.0], [-PI, PI], 21, 15);
        let mut st = Stream::new(10, k as u64, 17);
        let samples: Vec<[f64; 2]> = (0..200_000)
            .map(|_| {
                let d = guide.sample_from(which, world, x, st.uniform2());
                let l = frame.to_local(d);
                [l.z.clamp(lower, 1.0), l.y.atan2(l.x)]
            })
            .collect();
        let at = |c: f64, phi: f64| {
            let s = (1.0 - c * c).max(0.0).sqrt();
            frame.to_world(DVec3::new(s * phi.cos(), s * phi.sin(), c))
        };
        let own = |c: f64, phi: f64| guide.pdf_of(which, world, x, at(c, phi));
        let name = format!("{which:?} at {h} m, {ang} rad");
        chi2.assert_fits(&samples, own, alpha, &name);
        let by_pmf = |c: f64, phi: f64| -> f64 {
            (0..2)
                .map(|li| {
                    let lg = &guide.lights[li];
                    let (cells, (nodes, w, fr)) = guide.distribution(which, lg, x, axis_of(world, li, lg));
                    world.light_pmf(li) * guide.cells_pdf(cells, &nodes, &w, &fr, at(c, phi))
                })
                .sum()
        };
        assert!(
            chi2.p_value(&samples, by_pmf) < 1e-6,
            "{name}: as good as the world's pmf"
        );
    }
}
