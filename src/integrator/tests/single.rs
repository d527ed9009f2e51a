//! Single scattering against the quadrature reference on every line of sight, and the shadow-aware
//! samplers' gains over NDS.

use super::*;
use crate::distance::DistanceSamplerKind::{FreeFlight, Nds, ShadowAware, ShadowAwareProduct};
use crate::distance::shadow::ShadowCase;
use crate::scene::Preset;
use crate::spectral::SampledWavelengths;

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
type Config = (&'static str, fn(&mut SceneFile), bool, &'static [usize]);
const CONFIGS: [Config; 6] = [
    ("free-flight", |d| d.render.distance = FreeFlight, false, &[]),
    ("nds", |d| d.render.distance = Nds, false, &[]),
    ("shadow-aware", |d| d.render.distance = ShadowAware, true, &[]),
    (
        "shadow-aware-product",
        |d| d.render.distance = ShadowAwareProduct,
        true,
        &[],
    ),
    (
        "shadow-aware, hero pdf",
        |d| {
            d.render.distance = ShadowAware;
            d.render.experimental.hero_mis = HeroMis::Hero;
        },
        true,
        &[],
    ),
    // The conservative (Everest) cylinder: a larger shadow cylinder than the planet's.
    (
        "shadow-aware, conservative cylinder",
        |d| {
            d.render.distance = ShadowAware;
            d.planet.lowest_elevation_m = -8848.0;
        },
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
        let base = line_scene(star_el, alt, |_| {});
        let ray = line_ray(&base, el, az);
        let reference = WL.map(|l| reference_single(&base.world, &ray, l, DiskRule::default()));
        assert!(reference.iter().all(|&r| r > 0.0), "line {li}: no light, {reference:?}");
        for (ci, (name, extra, paper, skip)) in CONFIGS.iter().enumerate() {
            if skip.contains(&li) {
                continue;
            }
            let s = line_scene(star_el, alt, *extra);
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
        let s = line_scene(star_el, alt, |d| {
            d.atmosphere.preset = Some(Preset::Full);
            d.render.distance = ShadowAwareProduct;
        });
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
        let nds = line_scene(star_el, alt, |d| {
            d.render.distance = Nds;
            d.star.angular_radius_deg = 1e-6;
        });
        let sa = line_scene(star_el, alt, |d| {
            d.render.distance = ShadowAware;
            d.star.angular_radius_deg = 1e-6;
        });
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
    let sa = line_scene(star_el, alt, |d| {
        d.render.distance = ShadowAware;
        d.star.angular_radius_deg = 1e-6;
    });
    let ray = line_ray(&sa, el, az);
    let (_, se) = estimate(&sa, &ray, 20_000, 5);
    let mc_std = se[1] * (20_000f64).sqrt();
    let q_std = estimator_std(&sa, &ray, 550.0);
    assert!(
        (mc_std / q_std - 1.0).abs() < 0.1,
        "MC std {mc_std:e} vs quadrature {q_std:e}"
    );
}

/// In daylight the shadow-aware sampler is NDS: on each day line of sight the ray starts inside
/// the shadow cylinder's infinite extension (the camera is within a planet radius of its axis),
/// so it is the terminator plane that leaves the interval unshadowed; the prepared sampler then
/// has the whole interval as its one lit interval, the same pdf as NDS at points along it and
/// the same distances from the same uniform numbers, and the estimates agree to rounding.
#[test]
fn day_lines_see_no_shadow_gain() {
    use crate::distance::shadow::shadow_interval;
    use crate::math::cylinder::{CylinderHit, intersect_cylinder};
    for &(star_el, alt, el, az) in LINES.iter().filter(|l| l.0 > 0.0) {
        let nds = line_scene(star_el, alt, |d| d.render.distance = Nds);
        let sa = line_scene(star_el, alt, |d| d.render.distance = ShadowAware);
        let ray = line_ray(&nds, el, az);
        let axis = sa.star().direction();
        let radius = sa.world.shadow_radius();
        assert_ne!(
            intersect_cylinder(&ray, axis, radius),
            CylinderHit::Miss,
            "line ({el}°, {az}°)"
        );
        let ps = PathSpectra::new(&sa.world, SampledWavelengths::monochromatic(550.0));
        let iv = sa.world.interval(&ray).expect("in the atmosphere");
        assert!(
            shadow_interval(&ray, axis, radius).is_none_or(|(s0, s1)| s1 <= iv.t0 || s0 >= iv.t1),
            "line ({el}°, {az}°) sees a shadow"
        );
        let (p_s, p_n) = (centre_sampler(&sa, &ray, &ps, iv), centre_sampler(&nds, &ray, &ps, iv));
        assert_eq!(p_s.lit.case, ShadowCase::Unshadowed);
        assert_eq!((p_s.lit.count, p_s.lit.intervals[0]), (1, (iv.t0, iv.t1)));
        let atm = &sa.world.atmosphere;
        for j in 1..8 {
            let t = iv.t0 + (iv.t1 - iv.t0) * j as f64 / 8.0;
            let (a, b) = (p_s.pdf(atm, &ps.k, &ray, t)[0], p_n.pdf(atm, &ps.k, &ray, t)[0]);
            assert!(a > 0.0 && (a - b).abs() <= 1e-12 * b, "pdf at {t}: {a} vs {b}");
            let u = j as f64 / 8.0 - 0.01;
            let (a, b) = (p_s.sample(atm, &ps.k, &ray, u), p_n.sample(atm, &ps.k, &ray, u));
            let (a, b) = (a.expect("a distance").t, b.expect("a distance").t);
            assert!((a - b).abs() <= 1e-9 * b, "distance for u = {u}: {a} vs {b}");
        }
        let (m_n, _) = estimate(&nds, &ray, 500, 3);
        let (m_s, _) = estimate(&sa, &ray, 500, 3);
        for j in 0..4 {
            assert!((m_n[j] - m_s[j]).abs() <= 1e-9 * m_n[j], "{} vs {}", m_n[j], m_s[j]);
        }
    }
}

/// Deep twilight, looking down from 10 km away from the star: the whole interval is in the
/// shadow for every direction of the star's disk, so the shadow-aware sampler's preparation is
/// empty (no lit interval: NEE stops before drawing a distance or tracing the star ray), every
/// estimate is exactly 0, and so is the reference. NDS, which ignores the shadow, prepares the
/// whole interval on the same ray.
#[test]
fn fully_shadowed_rays_cost_nothing_and_return_zero() {
    let s = line_scene(-12.0, 10_000.0, |d| d.render.distance = ShadowAware);
    let ray = line_ray(&s, -30.0, 180.0);
    let ps = PathSpectra::new(&s.world, SampledWavelengths::monochromatic(550.0));
    let iv = s.world.interval(&ray).expect("in the atmosphere");
    let prep = centre_sampler(&s, &ray, &ps, iv);
    assert_eq!((prep.lit.case, prep.lit.count), (ShadowCase::FullyShadowed, 0));
    assert!(prep.is_empty());
    let mut st = Stream::new(5, 0, 2);
    for _ in 0..64 {
        let (_, _, omega) = s.world.sample_light(st.uniform2());
        let p = crate::distance::PreparedDistance::new(
            ShadowAware,
            &s.world.atmosphere,
            &ps.k,
            &ray,
            iv,
            omega,
            s.world.shadow_radius(),
        );
        assert!(p.is_empty(), "a lit interval towards {omega:?}");
    }
    let nds = centre_sampler(&s.with_sampler(Nds), &ray, &ps, iv);
    assert_eq!((nds.lit.count, nds.lit.intervals[0]), (1, (iv.t0, iv.t1)));
    let (m, se) = estimate(&s, &ray, 100, 1);
    assert_eq!((m, se), ([0.0; 4], [0.0; 4]));
    assert_eq!(reference_single(&s.world, &ray, 550.0, DiskRule::default()), 0.0);
}
