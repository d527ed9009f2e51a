//! The deterministic reference against independent brute-force quadratures, thin layers
//! included.

use super::*;

/// Brute force: midpoint rule along the ray with visibility traced per point against the
/// sphere, camera transmittance accumulated from the midpoint densities, and star
/// transmittance by a midpoint sum along the star ray: no Chapman function, no cylinder.
fn brute_force(s: &Scene, ray: &Ray, lambda: f64) -> f64 {
    let atm = &s.world.atmosphere;
    let k = atm.coefficients(&SampledWavelengths::monochromatic(lambda));
    let sig = |x: DVec3| {
        let d = atm.densities(x.length());
        let (mut ss, mut st) = (0.0, 0.0);
        for c in 0..k.count {
            ss += k.sigma_s[c][0]
                * d[c]
                * atm.constituents[c]
                    .phase
                    .eval_at(s.star().direction().dot(ray.dir), lambda);
            st += k.sigma_t[c][0] * d[c];
        }
        (ss, st)
    };
    let iv = s.world.interval(ray).unwrap();
    let n = 6000;
    let h = (iv.t1 - iv.t0) / n as f64;
    let (mut tau, mut total) = (0.0, 0.0);
    for i in 0..n {
        let x = ray.at(iv.t0 + (i as f64 + 0.5) * h);
        let (ss, st) = sig(x);
        let tau_mid = tau + 0.5 * st * h;
        tau += st * h;
        let sray = Ray::new(x, s.star().direction());
        if matches!(intersect_sphere(&sray, atm.planet_radius), Some((g0, _)) if g0 > 0.0) {
            continue;
        }
        let top = intersect_sphere(&sray, atm.top_radius).unwrap().1;
        let m = 3000;
        let hs = top / m as f64;
        let tau_star: f64 = (0..m).map(|j| sig(sray.at((j as f64 + 0.5) * hs)).1 * hs).sum();
        total += ss * (-(tau_mid + tau_star)).exp() * h;
    }
    total
}

#[test]
fn reference_agrees_with_brute_force_quadrature() {
    for &(star_el, alt, el, az) in &[LINES[0], LINES[3], LINES[5], LINES[8], LINES[11]] {
        let s = line_scene(star_el, alt, |_| {});
        let ray = line_ray(&s, el, az);
        for lambda in [440.0, 680.0] {
            let r = reference_single(&s.world, &ray, lambda, DiskRule::Point);
            let b = brute_force(&s, &ray, lambda);
            assert!(
                (r - b).abs() <= 2e-3 * b.abs() + 1e-12,
                "{:?} λ {lambda}: reference {r:.6e}, brute force {b:.6e}",
                (star_el, alt, el, az)
            );
        }
    }
}

#[test]
fn reference_disk_rule_has_converged() {
    // Doubling the disk rule changes the reference by far less than 1e-4.
    for &(star_el, alt, el, az) in &[LINES[3], LINES[8], LINES[12]] {
        let s = line_scene(star_el, alt, |_| {});
        let ray = line_ray(&s, el, az);
        let a = reference_single(&s.world, &ray, 550.0, DiskRule::default());
        let b = reference_single(
            &s.world,
            &ray,
            550.0,
            DiskRule::Disk {
                radial: 8,
                azimuthal: 16,
            },
        );
        assert!((a - b).abs() <= 1e-4 * b.abs() + 1e-300, "{a:e} vs {b:e}");
    }
}

/// Issue 14, item 1: the audit's thin layers in `scenes/fig5.toml` (its only constituent's
/// density replaced by a constant layer), probed as `dusk probe` does (elevation 10°, towards
/// the star, 550 nm): the reference is non-zero and within 4σ of Monte Carlo, with 4σ at most
/// 1 % of it. Before the reference split at layer bounds, the 40–41 km layer gave 0, the
/// 38–41 km layer half its value, and the 20–21 km layer 12 % too little.
#[test]
fn reference_sees_thin_constant_layers() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fig5.toml");
    for (bottom, top, n) in [
        (40_000.0, 41_000.0, 20_000),
        (38_000.0, 41_000.0, 20_000),
        (20_000.0, 21_000.0, 1_000_000),
    ] {
        let layer = format!(
            "atmosphere.constituent.0.density={{type=\"constant\", bottom_altitude_m={bottom:.1}, top_altitude_m={top:.1}}}"
        );
        let s = Scene::load(Some(&path), &[layer]).unwrap();
        let p = crate::probe::probe(&s, 10.0, 0.0, 550.0, n);
        let r = p.reference.unwrap();
        eprintln!(
            "layer {bottom}–{top} m: reference {r:.6e}, Monte Carlo {:.6e} ± {:.1e}",
            p.radiance, p.stderr
        );
        assert!(
            r > 0.0 && (r - p.radiance).abs() <= 4.0 * p.stderr && 4.0 * p.stderr <= 0.01 * r,
            "layer {bottom}–{top} m: reference {r:e}, Monte Carlo {:e} ± {:e}",
            p.radiance,
            p.stderr
        );
    }
}

/// Thin layers against a brute-force quadrature written independently of the reference's
/// splitting: every place where the integrand may jump or kink is found here by its own
/// formulas (sphere and cylinder crossings by the textbook quadratic, the terminator plane,
/// periapses), the shadow is tested point by point, and each smooth piece gets composite
/// 8-point Gauss-Legendre, graded towards the piece's ends, for the camera column
/// (accumulated), the scattering integral and the star column from every node.
mod thin_layers {
    use super::*;
    use crate::atmosphere::{Atmosphere, Constituent, DensityProfile, SpectralCoefficient};
    use crate::math::quadrature::gauss_legendre;
    use crate::phase::PhaseFunction;
    use proptest::prelude::*;

    const LAMBDA: f64 = 550.0;

    /// Roots `t` of `|o + t d| = r` (textbook form; `c` factored to keep its precision).
    fn sphere_roots(o: DVec3, d: DVec3, r: f64) -> Option<(f64, f64)> {
        let b = o.dot(d);
        let c = (o.length() - r) * (o.length() + r);
        let disc = b * b - c;
        (disc >= 0.0).then(|| (-b - disc.sqrt(), -b + disc.sqrt()))
    }

    /// Roots `t` of `|(o + t d) × w| = r` (the cylinder of radius `r` about `w`).
    fn cylinder_roots(o: DVec3, d: DVec3, w: DVec3, r: f64) -> Option<(f64, f64)> {
        let (ow, dw) = (o.dot(w), d.dot(w));
        let a = 1.0 - dw * dw;
        if a < 1e-20 {
            return None;
        }
        let b = o.dot(d) - ow * dw;
        let c = o.length_squared() - ow * ow - r * r;
        let disc = b * b - a * c;
        (disc >= 0.0).then(|| ((-b - disc.sqrt()) / a, (-b + disc.sqrt()) / a))
    }

    /// `Σ_c σ_t,c ρ_c` and `Σ_c σ_s,c ρ_c p_c(mu)` at `x`.
    fn coefficients_at(atm: &Atmosphere, x: DVec3, mu: f64) -> (f64, f64) {
        let r = x.length();
        if r > atm.top_radius {
            return (0.0, 0.0);
        }
        let (mut st, mut ss) = (0.0, 0.0);
        for c in &atm.constituents {
            let rho = c.profile.density(r - atm.planet_radius);
            let s = c.scattering.map_or(0.0, |k| k.eval(LAMBDA));
            st += rho * (s + c.absorption.map_or(0.0, |k| k.eval(LAMBDA)));
            ss += rho * s * c.phase.eval_at(mu, LAMBDA);
        }
        (st, ss)
    }

    /// Composite `m`-piece 8-point Gauss-Legendre of `f` over each piece between the sorted
    /// `cuts` in `[a, b]`, in the variable `u` of `t = t₀ + (t₁ − t₀)(3u² − 2u³)`, which grades
    /// the sub-pieces quadratically towards both ends of each piece; calls `f(start of the
    /// sub-piece, t, weight)` at every node, in order.
    ///
    /// Where the star ray from a point of the camera ray grazes a sphere (a cylinder crossing,
    /// one of the cuts), the star column has a square-root kink, `√(t − t_c)`: in `t` a uniform
    /// rule converges there as `h^1.5` only (an exponential layer 22.0–26.3 km up, seen 3°
    /// above the horizon with the star 3° down, was 9e-5 off at 512 pieces, 7e-6 at 2048 and
    /// 1.1e-6 at 4096), in `u` the kink is smooth (the same case: 4e-6 at 16 pieces, 2e-8 at
    /// 128).
    fn for_nodes(a: f64, b: f64, cuts: &mut Vec<f64>, m: usize, mut f: impl FnMut(f64, f64, f64)) {
        cuts.retain(|&t| t > a && t < b);
        cuts.push(a);
        cuts.push(b);
        cuts.sort_by(f64::total_cmp);
        let (x, w) = gauss_legendre(8);
        let grade = |u: f64| u * u * (3.0 - 2.0 * u);
        let slope = |u: f64| 6.0 * u * (1.0 - u);
        let h = 1.0 / m as f64;
        for win in cuts.windows(2) {
            let len = win[1] - win[0];
            for k in 0..m {
                let u_lo = k as f64 * h;
                let lo = win[0] + len * grade(u_lo);
                for i in 0..8 {
                    let u = u_lo + 0.5 * h * (x[i] + 1.0);
                    f(lo, win[0] + len * grade(u), 0.5 * h * w[i] * len * slope(u));
                }
            }
        }
    }

    /// `∫ σ_t ds` over `[a, b]` along `o + s d`, smooth there: 8-point Gauss-Legendre.
    fn gl_column(atm: &Atmosphere, o: DVec3, d: DVec3, a: f64, b: f64) -> f64 {
        let (x, w) = gauss_legendre(8);
        (0..8)
            .map(|i| 0.5 * (b - a) * w[i] * coefficients_at(atm, o + d * (a + 0.5 * (b - a) * (x[i] + 1.0)), 0.0).0)
            .sum()
    }

    /// The single-scattering radiance per unit irradiance along `-ray.dir` for the point star
    /// in direction `w`, by brute force; `radii` are the spheres where densities jump or kink
    /// and `m` the number of Gauss-Legendre pieces between cuts.
    pub(super) fn brute_force(atm: &Atmosphere, ground_r: f64, ray: &Ray, w: DVec3, radii: &[f64], m: usize) -> f64 {
        let (o, d) = (ray.origin, ray.dir);
        let Some((_, t_top)) = sphere_roots(o, d, atm.top_radius) else {
            return 0.0;
        };
        let t1 = match sphere_roots(o, d, ground_r) {
            Some((g, _)) if g > 0.0 => g.min(t_top),
            _ => t_top,
        };
        let t0 = sphere_roots(o, d, atm.top_radius).unwrap().0.max(0.0);
        if t1 <= t0 {
            return 0.0;
        }
        // Everywhere the integrand may jump or kink along the camera ray.
        let mut cuts = vec![-o.dot(d), -o.dot(w) / d.dot(w)];
        for &r in radii.iter().chain([ground_r].iter()) {
            for (a, b) in [sphere_roots(o, d, r), cylinder_roots(o, d, w, r)]
                .into_iter()
                .flatten()
            {
                cuts.extend([a, b]);
            }
        }
        let mu = w.dot(d);
        let (mut total, mut piece_start, mut tau_at_piece_start) = (0.0, t0, 0.0);
        for_nodes(t0, t1, &mut cuts, m, |lo, t, wt| {
            // The camera column to the node: the completed sub-pieces, then [lo, t].
            if lo != piece_start {
                tau_at_piece_start += gl_column(atm, o, d, piece_start, lo);
                piece_start = lo;
            }
            let tau_cam = tau_at_piece_start + gl_column(atm, o, d, lo, t);
            let x = o + d * t;
            // In the planet's shadow: behind the terminator plane, inside the cylinder.
            if x.dot(w) < 0.0 && x.cross(w).length() < ground_r {
                return;
            }
            let (_, ss) = coefficients_at(atm, x, mu);
            if ss == 0.0 {
                return;
            }
            let s_top = sphere_roots(x, w, atm.top_radius).map_or(0.0, |r| r.1.max(0.0));
            let mut star_cuts = vec![-x.dot(w)];
            for &r in radii {
                if let Some((a, b)) = sphere_roots(x, w, r) {
                    star_cuts.extend([a, b]);
                }
            }
            let mut tau_star = 0.0;
            for_nodes(0.0, s_top, &mut star_cuts, m / 2, |_, s, ws| {
                tau_star += ws * coefficients_at(atm, x + w * s, 0.0).0;
            });
            total += wt * ss * (-(tau_cam + tau_star)).exp();
        });
        total
    }

    /// The world of `s` with its atmosphere replaced by `constituents` and the top at 100 km.
    fn world_with(s: &Scene, constituents: Vec<Constituent>) -> World {
        let atm = Atmosphere {
            planet_radius: s.world.atmosphere.planet_radius,
            top_radius: s.world.atmosphere.planet_radius + 100_000.0,
            constituents,
            column_table: Default::default(),
        };
        atm.validate().unwrap();
        World::new(atm, s.world.ground, s.world.lights().to_vec()).unwrap()
    }

    /// A thin layer: kind 0 constant, 1 tent (peak at `shape` of the way up), 2 exponential
    /// (scale height `shape × 20` km, so that both the Chapman columns and their quadrature
    /// fallback above 12.7 km are exercised; reference density at the bottom).
    pub(super) fn layer(kind: usize, bottom: f64, thickness: f64, shape: f64) -> DensityProfile {
        let top = bottom + thickness;
        match kind {
            0 => DensityProfile::Constant {
                bottom_altitude_m: bottom,
                top_altitude_m: top,
            },
            1 => DensityProfile::Tent {
                bottom_altitude_m: bottom,
                peak_altitude_m: bottom + shape * thickness,
                top_altitude_m: top,
            },
            _ => DensityProfile::Exponential {
                scale_height_m: shape * 20_000.0,
                reference_altitude_m: bottom,
                bottom_altitude_m: bottom,
                top_altitude_m: top,
            },
        }
    }

    /// Lines of sight `(camera altitude, view elevation, azimuth from the star)`: from the
    /// ground at several elevations, and through the limb from 400 km.
    const VIEWS: [(f64, f64, f64); 6] = [
        (1.0, 3.0, 0.0),
        (1.0, 10.0, 90.0),
        (1.0, 30.0, 180.0),
        (1.0, 90.0, 0.0),
        (400_000.0, -19.5, 90.0),
        (400_000.0, -19.0, 0.0),
    ];
    const STARS: [f64; 4] = [30.0, 2.0, -3.0, -5.711];

    /// The reference and the brute force for one case (the proptest's parameters, flat, as
    /// proptest draws them).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn case(
        kind: usize,
        bottom: f64,
        thickness: f64,
        shape: f64,
        tau: f64,
        background: bool,
        view: usize,
        star: usize,
        m: usize,
    ) -> (f64, f64) {
        let (alt, el, az) = VIEWS[view];
        let s = line_scene(STARS[star], alt, |_| {});
        let profile = layer(kind, bottom, thickness, shape);
        // Scattering σ such that the layer's vertical optical depth from its densest point
        // would be about `tau`; a little absorption too.
        let mut constituents = vec![Constituent {
            name: "thin".into(),
            profile,
            scattering: Some(SpectralCoefficient::Angstrom {
                coefficient_per_m: tau / thickness,
                reference_nm: 550.0,
                exponent: 0.0,
            }),
            absorption: Some(SpectralCoefficient::Angstrom {
                coefficient_per_m: 0.1 * tau / thickness,
                reference_nm: 550.0,
                exponent: 0.0,
            }),
            phase: PhaseFunction::HenyeyGreenstein { g: 0.6 },
            emission: None,
        }];
        if background {
            constituents.push(s.world.atmosphere.constituents[0].clone());
        }
        let world = world_with(&s, constituents);
        let ray = line_ray(&s, el, az);
        let w = world.lights()[0].direction();
        let pr = world.atmosphere.planet_radius;
        let mut radii: Vec<f64> = vec![pr + bottom, pr + bottom + thickness];
        if kind == 1 {
            radii.push(pr + bottom + shape * thickness);
        }
        let r = reference_single(&world, &ray, LAMBDA, DiskRule::Point);
        let b = brute_force(
            &world.atmosphere,
            world.ground.exact_shadow_radius(),
            &ray,
            w,
            &radii,
            m,
        );
        (r, b)
    }

    /// Pieces of the brute force (per smooth piece) where the property test below starts.
    const BRUTE_PIECES: usize = 32;

    /// The brute force has converged: doubling its pieces changes it by far less than the
    /// 1e-4 asserted. The last three cases converged slowest under the uniform rule the graded
    /// one replaced (see [`for_nodes`]): an exponential layer 60–65 km up seen from the ground
    /// 3° above the horizon (3.2e-4 off at 32 uniform pieces, 2.3e-7 at 128; graded 8e-10 at
    /// 32), a constant layer 100 m thick 26.1 km up seen 3° up with the star 3° down (0.45 off
    /// at 128 uniform pieces, 4.5e-8 at 4096; graded 1.5e-6 at 32, 5e-9 at 64) and a layer
    /// 22.0–26.3 km up (graded 1.7e-6 at 32, 1.6e-7 at 64).
    #[test]
    fn brute_force_has_converged() {
        let thin = (0, 26_100.0, 100.0, 0.5, 0.5, false, 0, 2);
        for (kind, bottom, thick, shape, tau, bg, view, star) in [
            (0, 30_000.0, 700.0, 0.3, 0.5, true, 0, 3),
            (1, 30_000.0, 700.0, 0.3, 0.5, true, 4, 2),
            (2, 30_000.0, 700.0, 0.3, 0.5, true, 5, 3),
            (0, 30_000.0, 700.0, 0.3, 0.5, true, 1, 1),
            (2, 59_796.755, 4_848.349, 0.6, 0.467, false, 0, 3),
            thin,
            (0, 22_001.0, 4_282.0, 0.5, 0.5, true, 0, 2),
        ] {
            let (_, a) = case(kind, bottom, thick, shape, tau, bg, view, star, BRUTE_PIECES);
            let (_, b) = case(kind, bottom, thick, shape, tau, bg, view, star, 2 * BRUTE_PIECES);
            assert!((a - b).abs() <= 1e-5 * b, "{kind} {view} {star}: {a:e} vs {b:e}");
        }
        // With 4 pieces the thin layer is 5 % off and with 16 still 3e-4, more than the 1e-4
        // asserted, and doubling 16 pieces moves it by far more than the property test's 1e-6:
        // its doubling would not stop at an unconverged brute force.
        let (kind, bottom, thick, shape, tau, bg, view, star) = thin;
        let [a4, a16, a32, b] =
            [4, 16, 32, 2 * BRUTE_PIECES].map(|m| case(kind, bottom, thick, shape, tau, bg, view, star, m).1);
        for (coarse, a) in [(4, a4), (16, a16)] {
            assert!((a - b).abs() > 1e-4 * b, "{coarse} pieces: {a:e} vs {b:e}");
        }
        assert!(
            (a16 - a32).abs() > 1e-5 * a32,
            "16 against 32 pieces: {a16:e} vs {a32:e}"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// The reference matches the brute force to 1e-4 for random thin layers (100 m to
        /// 5 km thick, anywhere up to 100 km), alone or over the Rayleigh background.
        #[test]
        fn reference_matches_brute_force_for_thin_layers(
            kind in 0usize..3, top in 100.0f64..100_000.0, thick in 100.0f64..5000.0,
            shape in 0.05f64..0.95, tau in 0.01f64..1.0, background in proptest::bool::ANY,
            view in 0usize..VIEWS.len(), star in 0usize..STARS.len(),
        ) {
            let thickness = thick.min(top);
            let bottom = top - thickness;
            // The brute force doubled while doubling still moves it by more than 1e-6 (up to
            // 32 × BRUTE_PIECES; graded, the slowest cases known stop at 128, see
            // `brute_force_has_converged`).
            let (r, mut b) = case(kind, bottom, thickness, shape, tau, background, view, star, BRUTE_PIECES);
            let mut pieces = BRUTE_PIECES;
            let converged = loop {
                pieces *= 2;
                let (_, finer) = case(kind, bottom, thickness, shape, tau, background, view, star, pieces);
                let converged = (finer - b).abs() <= 1e-6 * finer.abs();
                b = finer;
                if converged || pieces >= 32 * BRUTE_PIECES {
                    break converged;
                }
            };
            // A brute force still moving at the cap is no reference (none has, with the
            // graded pieces). Fully shadowed cases (about 8 %) are darkness checks: 0 against 0.
            prop_assert!(converged, "the brute force did not converge by {pieces} pieces: {b:e}");
            eprintln!("thin layer {kind} {bottom:.0}+{thickness:.0} m, view {view}, star {star}: relative error {:.2e}", (r - b) / b);
            prop_assert!(
                (r - b).abs() <= 1e-4 * b + 1e-15,
                "reference {r:e}, brute force {b:e} (relative {:e})", (r - b) / b
            );
        }
    }
}
