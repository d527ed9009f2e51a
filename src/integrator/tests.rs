//! The single-scattering estimator against the deterministic reference, and the reference
//! against an independent brute-force quadrature.

use super::reference::{DiskRule, reference_single};
use super::single::single_scattering;
use super::*;
use crate::distance::DistanceSamplerKind;
use crate::math::sphere::intersect_sphere;
use crate::math::{DVec3, Ray};
use crate::sampling::Stream;
use crate::scene::Scene;
use crate::world::World;

/// A line of sight: star elevation, camera altitude, view elevation and azimuth (relative to
/// the star). Every line has light: at dusk (5.711° below) and in deep twilight (9° and 12°
/// below) from the ground, 10 km and 400 km, towards, across and away from the star.
pub(crate) const LINES: [(f64, f64, f64, f64); 15] = [
    (30.0, 1.0, 5.0, 0.0),
    (30.0, 1.0, 20.0, 90.0),
    (30.0, 1.0, 10.0, 180.0),
    (-5.711, 1.0, 5.0, 0.0),
    (-5.711, 1.0, 20.0, 90.0),
    (-5.711, 1.0, 10.0, 180.0),
    (-5.711, 10_000.0, 2.0, 0.0),
    (-5.711, 1.0, 80.0, 180.0),
    (-5.711, 400_000.0, -19.0, 0.0),
    (-5.711, 400_000.0, -40.0, 90.0),
    (-9.0, 1.0, 30.0, 0.0),
    (-12.0, 1.0, 5.0, 0.0),
    (-12.0, 1.0, 2.0, 0.0),
    (-12.0, 10_000.0, 5.0, 0.0),
    // From 400 km sideways through the limb: lit, shadow, lit (the "inside" case).
    (-5.711, 400_000.0, -19.5, 90.0),
];

/// The single-scattering settings of a scene.
pub(crate) fn single_settings(s: &Scene) -> SingleScattering {
    match &s.integrator {
        Integrator::Single(x) => *x,
        Integrator::Multiple(m) => SingleScattering {
            sampler: m.sampler,
            mis: m.mis,
        },
    }
}

pub(crate) fn line_scene(star_el: f64, cam_alt: f64, extra: &[&str]) -> Scene {
    let mut o = vec![
        format!("star.elevation_deg={star_el}"),
        format!("camera.altitude_m={cam_alt}"),
        "star.irradiance=unit".to_string(),
    ];
    o.extend(extra.iter().map(|s| s.to_string()));
    Scene::load(None, &o).unwrap()
}

pub(crate) fn line_ray(s: &Scene, el: f64, az: f64) -> Ray {
    Ray::new(s.camera_position(), s.view_direction(el, az))
}

const WL: [f64; 4] = [440.0, 550.0, 610.0, 680.0];

/// Per-wavelength sums `(Σx, Σx²)` of the estimates with sample indices `from..to`. The
/// distance is always drawn with the hero (slot 0), so, as in rendering, where the set of
/// wavelengths is random and each of its members is equally likely to be the hero, the fixed
/// set is rotated cyclically from sample to sample; the balance heuristic is unbiased only over
/// that choice. Chunks of fixed size on rayon, summed in order: deterministic for any thread
/// count.
fn sums(s: &Scene, ray: &Ray, from: usize, to: usize, seed: u64) -> ([f64; 4], [f64; 4]) {
    use rayon::prelude::*;
    const CHUNK: usize = 8192;
    let settings = single_settings(s);
    let parts: Vec<([f64; 4], [f64; 4])> = (from / CHUNK..to.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let (mut m1, mut m2) = ([0.0; 4], [0.0; 4]);
            for i in (c * CHUNK).max(from)..((c + 1) * CHUNK).min(to) {
                let rot = i % 4;
                let lambda = std::array::from_fn(|j| WL[(j + rot) % 4]);
                let ps = PathSpectra::new(&s.world, SampledWavelengths { lambda, pdf: [1.0; 4] });
                let mut st = Stream::new(i as u64, 0, seed);
                let l = single_scattering(&s.world, &settings, ray, &ps, &mut st);
                for j in 0..4 {
                    let x = l[(j + 4 - rot) % 4];
                    m1[j] += x;
                    m2[j] += x * x;
                }
            }
            (m1, m2)
        })
        .collect();
    parts.iter().fold(([0.0; 4], [0.0; 4]), |mut acc, p| {
        for j in 0..4 {
            acc.0[j] += p.0[j];
            acc.1[j] += p.1[j];
        }
        acc
    })
}

/// Mean and standard error per wavelength from sums over `n` samples.
fn mean_and_stderr(m1: [f64; 4], m2: [f64; 4], n: usize) -> ([f64; 4], [f64; 4]) {
    let nf = n as f64;
    let mean: [f64; 4] = std::array::from_fn(|j| m1[j] / nf);
    let se = std::array::from_fn(|j| ((m2[j] - nf * mean[j] * mean[j]).max(0.0) / (nf - 1.0) / nf).sqrt());
    (mean, se)
}

/// Mean and standard error of `n` estimates per wavelength.
fn estimate(s: &Scene, ray: &Ray, n: usize, seed: u64) -> ([f64; 4], [f64; 4]) {
    let (m1, m2) = sums(s, ray, 0, n, seed);
    mean_and_stderr(m1, m2, n)
}

/// Estimates with at least `min_n` samples, doubling (up to `max_n`) until four standard errors
/// are at most `rel` of `reference` at every wavelength. Returns the mean, the standard error
/// and the sample count.
fn estimate_to(
    s: &Scene,
    ray: &Ray,
    seed: u64,
    (min_n, max_n): (usize, usize),
    rel: f64,
    reference: &[f64; 4],
) -> ([f64; 4], [f64; 4], usize) {
    let (mut m1, mut m2) = ([0.0; 4], [0.0; 4]);
    let (mut done, mut n) = (0, min_n);
    loop {
        let (a, b) = sums(s, ray, done, n, seed);
        for j in 0..4 {
            m1[j] += a[j];
            m2[j] += b[j];
        }
        done = n;
        let (mean, se) = mean_and_stderr(m1, m2, n);
        if n >= max_n || (0..4).all(|j| 4.0 * se[j] <= rel * reference[j]) {
            return (mean, se, n);
        }
        n = (2 * n).min(max_n);
    }
}

/// The scene's distance sampler on `iv` of `ray`, prepared for the star's disk centre.
fn centre_sampler(
    s: &Scene,
    ray: &Ray,
    ps: &PathSpectra,
    iv: crate::atmosphere::AtmosphereInterval,
) -> crate::distance::PreparedDistance {
    let atm = &s.world.atmosphere;
    let dir = s.star().direction();
    crate::distance::PreparedDistance::new(
        s.integrator.sampler(),
        atm,
        &ps.k,
        ray,
        iv,
        dir,
        s.world.shadow_radius(),
    )
}

/// Probability that the scene's distance sampler lands in the truly lit part of the ray (star
/// at the disk centre).
fn lit_hit_probability(s: &Scene, ray: &Ray, lambda: f64) -> f64 {
    use crate::distance::shadow::lit_intervals;
    use crate::math::quadrature::integrate;
    let atm = &s.world.atmosphere;
    let ps = PathSpectra::new(&s.world, SampledWavelengths::monochromatic(lambda));
    let Some(iv) = s.world.interval(ray) else {
        return 0.0;
    };
    let prep = centre_sampler(s, ray, &ps, iv);
    let lit = lit_intervals(ray, iv.t0, iv.t1, s.star().direction(), atm.planet_radius);
    lit.intervals[..lit.count]
        .iter()
        .map(|&(a, b)| integrate(|t| prep.pdf(atm, &ps.k, ray, t)[0], a, b, 1e-6, 0.0))
        .sum()
}

/// The per-sample standard deviation of the estimator at one wavelength, with the star
/// direction held at the disk centre, by quadrature: `Var = ∫ g(t)²/p(t) dt − (∫ g dt)²` with
/// `g = T σ_s p T_star V E`. Deterministic, so it sees the rare large samples that a finite
/// Monte Carlo run of NDS or free flight may miss.
fn estimator_std(s: &Scene, ray: &Ray, lambda: f64) -> f64 {
    use crate::distance::shadow::lit_intervals;
    use crate::math::quadrature::integrate;
    let atm = &s.world.atmosphere;
    let ps = PathSpectra::new(&s.world, SampledWavelengths::monochromatic(lambda));
    let iv = s.world.interval(ray).unwrap();
    let omega = s.star().direction();
    let prep = centre_sampler(s, ray, &ps, iv);
    let mu = omega.dot(ray.dir);
    let g = |t: f64| {
        let x = ray.at(t);
        let d = atm.densities(x.length());
        let sc: f64 = (0..ps.k.count)
            .map(|c| ps.k.sigma_s[c][0] * d[c] * atm.constituents[c].phase.eval_at(mu, lambda))
            .sum();
        let sr = Ray::new(x, omega);
        let top = intersect_sphere(&sr, atm.top_radius).unwrap().1;
        let tau = atm.optical_depth(ray, iv.t0, t, &ps.k)[0] + atm.optical_depth(&sr, 0.0, top, &ps.k)[0];
        sc * (-tau).exp() * ps.irradiance[0][0]
    };
    let lit = lit_intervals(ray, iv.t0, iv.t1, omega, atm.planet_radius);
    let (mut m1, mut m2) = (0.0, 0.0);
    for &(a, b) in &lit.intervals[..lit.count] {
        m1 += integrate(g, a, b, 1e-9, 0.0);
        m2 += integrate(|t| g(t).powi(2) / prep.pdf(atm, &ps.k, ray, t)[0], a, b, 1e-9, 0.0);
    }
    (m2 - m1 * m1).max(0.0).sqrt()
}

/// The configurations of the unbiasedness tests: name, overrides, whether it is the paper's
/// technique (held to a tight, asserted tolerance) or a baseline, and the lines it skips.
///
/// The conservative (Everest) cylinder skips line 5 (dusk, from the ground, looking away from
/// the star at 10°): there nearly all of its samples land between its cylinder and the true
/// shadow, where they are dark, and 25.6 million samples leave 4σ at 3.5 % of the value.
const CONFIGS: [(&str, &[&str], bool, &[usize]); 6] = [
    ("free-flight", &["render.distance=free-flight"], false, &[]),
    ("nds", &["render.distance=nds"], false, &[]),
    ("shadow-aware", &["render.distance=shadow-aware"], true, &[]),
    (
        "shadow-aware-product",
        &["render.distance=shadow-aware-product"],
        true,
        &[],
    ),
    (
        "shadow-aware, hero pdf",
        &["render.distance=shadow-aware", "render.experimental.hero_mis=hero"],
        true,
        &[],
    ),
    // The conservative (Everest) cylinder: a larger shadow cylinder than the planet's.
    (
        "shadow-aware, conservative cylinder",
        &["render.distance=shadow-aware", "planet.lowest_elevation_m=-8848"],
        true,
        &[5],
    ),
];

/// Every technique against the quadrature reference on every line of sight at four
/// wavelengths: `|mean − ref| < 4σ`. The shadow-aware configurations take at least `min_n`
/// samples per line, and as many more (doubling) as it takes for 4σ to be at most `rel` of the
/// reference at every wavelength — which is asserted too, so the test can see a bias of that
/// size. The baselines get 60 000 samples (their dusk tails are heavy; they are not the
/// subject here).
fn unbiased_on_all_lines(rel: f64, (min_n, max_n): (usize, usize)) {
    let mut report = Vec::new();
    for (li, &(star_el, alt, el, az)) in LINES.iter().enumerate() {
        let base = line_scene(star_el, alt, &[]);
        let ray = line_ray(&base, el, az);
        let reference = WL.map(|l| reference_single(&base.world, &ray, l, DiskRule::default()));
        assert!(reference.iter().all(|&r| r > 0.0), "line {li}: no light, {reference:?}");
        for (ci, (name, extra, paper, skip)) in CONFIGS.iter().enumerate() {
            if skip.contains(&li) {
                continue;
            }
            let s = line_scene(star_el, alt, extra);
            let seed = (li * 10 + ci) as u64;
            let (mean, se, n) = if *paper {
                estimate_to(&s, &ray, seed, (min_n, max_n), rel, &reference)
            } else {
                let (m, e) = estimate(&s, &ray, 60_000, seed);
                (m, e, 60_000)
            };
            // Where a baseline is expected to reach the lit part of the ray fewer than 300
            // times in n samples (free flight looking away from the star at dusk, NDS in deep
            // twilight), it is in its rare-event regime: its mean is dominated by a few samples
            // and its standard error is unreliable (it may be all zeros, with a zero error);
            // there it is only checked to lie in [0, 2·ref].
            let rare = !paper && n as f64 * lit_hit_probability(&s, &ray, 550.0) < 300.0;
            for j in 0..4 {
                let diff = (mean[j] - reference[j]).abs();
                let slack = if rare { reference[j] } else { 0.0 };
                assert!(
                    diff <= 4.0 * se[j] + 1e-4 * reference[j] + slack,
                    "{name}, line {li} {:?}, λ = {}: mean {:.6e} ± {:.2e} ({n} samples), reference {:.6e}",
                    LINES[li],
                    WL[j],
                    mean[j],
                    se[j],
                    reference[j]
                );
                if *paper {
                    assert!(
                        4.0 * se[j] <= rel * reference[j],
                        "{name}, line {li}: 4σ = {:.2} % of the value after {n} samples; the test has no power",
                        400.0 * se[j] / reference[j]
                    );
                }
            }
            if *paper {
                report.push(format!(
                    "{li}:{ci}:{n}:{:.2}%",
                    400.0 * (0..4).map(|j| se[j] / reference[j]).fold(0.0, f64::max)
                ));
            }
        }
    }
    eprintln!("line:config:samples:max 4σ/ref {report:?}");
}

#[test]
fn estimators_are_unbiased_on_all_lines_of_sight() {
    // Looking away from the star at dusk (line 5, 1.7e-9 sr⁻¹ at 550 nm) the lit far end of the
    // ray sees the star through a transmittance that varies by orders of magnitude: at 440 nm it
    // takes about 10 million samples to pin the mean to 1.5 %.
    unbiased_on_all_lines(0.015, (200_000, 25_600_000));
}

/// Mean and standard error of `n` single-scattering estimates at each of [`WL`] alone (all
/// four lanes at one wavelength, where `shadow-aware-product` takes its fine form).
fn estimate_mono(s: &Scene, ray: &Ray, seed: u64, n: usize) -> ([f64; 4], [f64; 4], usize) {
    use rayon::prelude::*;
    let settings = single_settings(s);
    let (mut m1, mut m2) = ([0.0; 4], [0.0; 4]);
    for j in 0..4 {
        let ps = PathSpectra::new(&s.world, SampledWavelengths::monochromatic(WL[j]));
        assert!(ps.wl.is_monochromatic());
        let (a, b) = (0..n)
            .into_par_iter()
            .map(|i| {
                let mut st = Stream::new(i as u64, j as u64, seed);
                let x = single_scattering(&s.world, &settings, ray, &ps, &mut st)[0];
                (x, x * x)
            })
            .reduce(|| (0.0, 0.0), |p, q| (p.0 + q.0, p.1 + q.1));
        (m1[j], m2[j]) = (a, b);
    }
    let (mean, se) = mean_and_stderr(m1, m2, n);
    (mean, se, n)
}

/// `shadow-aware-product` with its scattering albedo and refined pieces on the full model
/// (ozone, forward-peaked aerosols), where the albedo varies along the ray: against the
/// quadrature reference at four wavelengths (each alone) on fig8's bright band (5° up towards
/// the star), 20° across, the zenith, and from 10 km at −12°, `|mean − ref| < 4σ` with 4σ at
/// most 1.5 %.
#[test]
fn fine_product_is_unbiased_on_the_full_model() {
    let lines = [
        (-5.711, 1.0, 5.0, 0.0),
        (-5.711, 1.0, 20.0, 90.0),
        (-5.711, 1.0, 90.0, 0.0),
        (-12.0, 10_000.0, 5.0, 0.0),
    ];
    for (li, &(star_el, alt, el, az)) in lines.iter().enumerate() {
        let s = line_scene(
            star_el,
            alt,
            &["atmosphere.preset=full", "render.distance=shadow-aware-product"],
        );
        let ray = line_ray(&s, el, az);
        let reference = WL.map(|l| reference_single(&s.world, &ray, l, DiskRule::default()));
        let (mean, se, n) = estimate_mono(&s, &ray, 90 + li as u64, 40_000);
        eprintln!(
            "line {li}: 4σ/ref {:?}",
            std::array::from_fn::<f64, 4, _>(|j| 4.0 * se[j] / reference[j])
        );
        for j in 0..4 {
            assert!(
                (mean[j] - reference[j]).abs() <= 4.0 * se[j] + 1e-4 * reference[j]
                    && 4.0 * se[j] <= 0.015 * reference[j],
                "line {li} λ {}: {:.6e} ± {:.2e} ({n} samples) vs {:.6e}",
                WL[j],
                mean[j],
                se[j],
                reference[j]
            );
        }
    }
}

/// The same to 0.5 % at 4σ (many minutes on 2 cores): `cargo test --profile ci -- --ignored`.
#[test]
#[ignore]
fn estimators_are_unbiased_on_all_lines_of_sight_to_half_a_percent() {
    unbiased_on_all_lines(0.005, (1_600_000, 204_800_000));
}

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
        let s = line_scene(star_el, alt, &[]);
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
        let s = line_scene(star_el, alt, &[]);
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

/// At dusk, shadow-aware sampling has a much smaller standard error than NDS at equal sample
/// count where the shadow covers much of the ray. Prints the measured ratios of per-sample
/// standard deviations (550 nm, star at the disk centre, by quadrature), and checks one of
/// them against Monte Carlo.
#[test]
fn shadow_aware_beats_nds_at_dusk() {
    let mut ratios = Vec::new();
    for li in 3..LINES.len() {
        let (star_el, alt, el, az) = LINES[li];
        if star_el > 0.0 {
            continue;
        }
        let nds = line_scene(star_el, alt, &["render.distance=nds", "star.angular_radius_deg=1e-6"]);
        let sa = line_scene(
            star_el,
            alt,
            &["render.distance=shadow-aware", "star.angular_radius_deg=1e-6"],
        );
        let ray = line_ray(&nds, el, az);
        let (s_n, s_s) = (estimator_std(&nds, &ray, 550.0), estimator_std(&sa, &ray, 550.0));
        if s_n == 0.0 {
            continue;
        }
        ratios.push((li, s_s / s_n));
    }
    eprintln!("stderr ratio shadow-aware / nds at 550 nm by line of sight: {ratios:?}");
    for (li, r) in &ratios {
        assert!(*r <= 1.0 + 1e-6, "line {li}: shadow-aware noisier than NDS ({r})");
        // Looking across and away from the star from the ground, the camera sits in the shadow.
        if [4, 5].contains(li) {
            assert!(*r < 0.2, "line {li}: ratio {r}");
        }
    }
    // Monte Carlo agrees with the quadrature variance for shadow-aware on line 4.
    let (star_el, alt, el, az) = LINES[4];
    let sa = line_scene(
        star_el,
        alt,
        &["render.distance=shadow-aware", "star.angular_radius_deg=1e-6"],
    );
    let ray = line_ray(&sa, el, az);
    let (_, se) = estimate(&sa, &ray, 20_000, 5);
    let mc_std = se[1] * (20_000f64).sqrt();
    let q_std = estimator_std(&sa, &ray, 550.0);
    assert!(
        (mc_std / q_std - 1.0).abs() < 0.1,
        "MC std {mc_std:e} vs quadrature {q_std:e}"
    );
}

#[test]
fn day_lines_see_no_shadow_gain() {
    // In daylight nothing is shadowed, so shadow-aware and NDS draw the same distances.
    let (star_el, alt, el, az) = LINES[1];
    let nds = line_scene(star_el, alt, &["render.distance=nds"]);
    let sa = line_scene(star_el, alt, &["render.distance=shadow-aware"]);
    let ray = line_ray(&nds, el, az);
    let (m_n, _) = estimate(&nds, &ray, 500, 3);
    let (m_s, _) = estimate(&sa, &ray, 500, 3);
    for j in 0..4 {
        assert!((m_n[j] - m_s[j]).abs() <= 1e-9 * m_n[j], "{} vs {}", m_n[j], m_s[j]);
    }
}

#[test]
fn fully_shadowed_rays_cost_nothing_and_return_zero() {
    // Deep twilight, looking down from 10 km away from the star: all in shadow.
    let s = line_scene(-12.0, 10_000.0, &["render.distance=shadow-aware"]);
    let ray = line_ray(&s, -30.0, 180.0);
    let (m, se) = estimate(&s, &ray, 100, 1);
    assert_eq!((m, se), ([0.0; 4], [0.0; 4]));
    assert_eq!(reference_single(&s.world, &ray, 550.0, DiskRule::default()), 0.0);
    let _ = DistanceSamplerKind::ALL;
}

mod random_geometry {
    use super::super::multiple::multiple_scattering;
    use super::*;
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
            let sampler = crate::distance::DistanceSamplerKind::ALL[kind].name();
            let mut o = vec![
                format!("camera.altitude_m={alt}"),
                format!("star.elevation_deg={star}"),
                format!("render.distance={sampler}"),
                "render.max_depth=8".to_string(),
            ];
            if full {
                o.push("atmosphere.preset=full".into());
                o.push("atmosphere.top_altitude_m=2000000".into());
            }
            let s = Scene::load(None, &o).unwrap();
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
    let s = line_scene(20.0, 1.0, &["render.integrator=multiple"]);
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
    let one = line_scene(-5.711, 1.0, &["star.angular_radius_deg=8"]);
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
    let one = line_scene(-5.711, 1.0, &["star.angular_radius_deg=8"]);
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
        let s = line_scene(STARS[star], alt, &[]);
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
        let s = s.with_changes(&[], &[format!("render.max_depth={max_depth}")]).unwrap();
        let ps = PathSpectra::new(&s.world, crate::spectral::SampledWavelengths::monochromatic(550.0));
        let sums = crate::sampling::estimate::sum_samples(0, n, &|i| {
            let mut st = Stream::new(i, 7, 1);
            let local = super::multiple::cosine_hemisphere(st.uniform2());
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
            .with_changes(&[], &[format!("render.max_depth={depth}")])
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
    for integrator in ["single", "multiple"] {
        let s = Scene::from_str("bg.toml", text, &[format!("render.integrator=\"{integrator}\"")]).unwrap();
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

/// `auto`'s measure of the planet's shadow, the lit share of the zenith column's scattering,
/// against its closed form for one exponential constituent (scale height `H`, top `T`): the
/// zenith line from the ground leaves the shadow cylinder of radius `R` (the planet's radius)
/// at `h_s = R / cos δ − R` for a star `δ` below the horizon, so from a camera 1 m up the share
/// is `(e^{−h_s/H} − e^{−T/H}) / (e^{−1 m/H} − e^{−T/H})` (to 1e-6), 1 for a star above the
/// horizon — also under a declared lowest terrain of −8848 m (the Everest cylinder, which bounds
/// the samplers' shadow and casts none: taking it for the shadow gives 1 for 0.886 at 1° down); a wrong
/// cylinder, column or constituent weighting misses by far more.
#[test]
fn lit_share_of_the_zenith_matches_its_closed_form() {
    let (h, top) = (8000.0, 100_000.0);
    for (depression, lowest) in [-10.0, 1.0, 2.0, 3.5, 5.711]
        .into_iter()
        .flat_map(|d| [(d, 0.0), (d, -8848.0)])
    {
        let s = Scene::from_str(
            "one.toml",
            &format!(
                "[planet]\nlowest_elevation_m = {lowest}\n\
                 [star]\nelevation_deg = {}\n[atmosphere]\ntop_altitude_m = {top}\n\
                 [[atmosphere.constituent]]\nname = \"air\"\n\
                 density = {{ type = \"exponential\", scale_height_m = {h} }}\n\
                 scattering = {{ type = \"rayleigh\" }}\nphase = {{ type = \"rayleigh\" }}\n\
                 [camera]\naltitude_m = 1.0\n",
                -depression
            ),
            &[],
        )
        .unwrap();
        let world = &s.world;
        let got = lit_share_of_zenith(world, s.camera.position, world.lights()[0].direction());
        let r = world.atmosphere.planet_radius;
        let want = if depression <= 0.0 {
            1.0
        } else {
            // The shadow's edge and the camera as altitudes above the ground (radius `R`).
            let hs = r / f64::to_radians(depression).cos() - r;
            ((-hs / h).exp() - (-top / h).exp()) / ((-1.0 / h).exp() - (-top / h).exp())
        };
        assert!(
            (got - want).abs() <= 1e-6 * want,
            "{depression}°, lowest terrain {lowest} m: {got} against {want}"
        );
    }
}
