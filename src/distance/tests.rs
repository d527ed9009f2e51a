//! Distance samplers on the Earth-sized default atmosphere: every shadow case is met, each
//! sampler's samples fit its own pdf (chi-square per case), and the pdfs are normalised.

use super::*;
use crate::math::quadrature::integrate;
use crate::sampling::Stream;
use crate::scene::Scene;
use crate::spectral::SampledWavelengths;
use crate::testing::{Chi2, sidak_alpha};

fn scene() -> Scene {
    Scene::load(None, &[])
        .and_then(|s| s.edit(|d| d.star.irradiance = crate::light::Irradiance::Unit))
        .unwrap()
}

/// Rays from 1 m, 10 km and 400 km in many directions, with the shadow case of each.
fn rays_by_case(s: &Scene) -> Vec<(ShadowCase, Ray)> {
    let mut out: Vec<(ShadowCase, Ray)> = Vec::new();
    for alt in [1.0, 10_000.0, 400_000.0] {
        let o = DVec3::new(0.0, 0.0, s.world.atmosphere.planet_radius + alt);
        for el in (-178..=178).map(|e| 0.5 * f64::from(e)) {
            for az in (0..24).map(|i| 15.0 * i as f64) {
                let ray = Ray::new(o, s.view_direction(el, az));
                if let Some(iv) = s.world.interval(&ray) {
                    let lit = shadow::lit_intervals(&ray, iv.t0, iv.t1, s.star().direction(), s.world.shadow_radius());
                    if !out.iter().any(|(c, _)| *c == lit.case) {
                        out.push((lit.case, ray));
                    }
                }
            }
        }
    }
    out
}

#[test]
fn all_five_cases_occur_on_earth_at_dusk() {
    let s = scene();
    let cases = rays_by_case(&s);
    for c in [
        ShadowCase::Unshadowed,
        ShadowCase::FullyShadowed,
        ShadowCase::Inside,
        ShadowCase::CoversStart,
        ShadowCase::CoversEnd,
    ] {
        assert!(
            cases.iter().any(|(k, _)| *k == c),
            "no ray found for {c:?}: {:?}",
            cases.iter().map(|c| c.0).collect::<Vec<_>>()
        );
    }
}

#[test]
fn samplers_fit_their_pdf_in_every_case() {
    let s = scene();
    let atm = &s.world.atmosphere;
    let wl = SampledWavelengths {
        lambda: [450.0, 550.0, 600.0, 700.0],
        pdf: [1.0; 4],
    };
    let k = atm.coefficients(&wl);
    let cases = rays_by_case(&s);
    let alpha = sidak_alpha(0.01, cases.len() * DistanceSamplerKind::ALL.len());
    for (case, ray) in &cases {
        let iv = s.world.interval(ray).unwrap();
        for kind in DistanceSamplerKind::ALL {
            let prep = PreparedDistance::new(kind, atm, &k, ray, iv, s.star().direction(), s.world.shadow_radius());
            if *case == ShadowCase::FullyShadowed && kind.cuts_shadow() {
                assert!(prep.is_empty());
                assert!(prep.sample(atm, &k, ray, 0.5).is_none());
                continue;
            }
            let mut st = Stream::new(kind as u64, *case as u64, 1);
            let p = fit_p_value(&prep, atm, &k, ray, &mut st, &format!("{kind} {case:?}"));
            assert!(p >= alpha, "{kind} in {case:?}: chi-square p = {p:.2e}");
        }
    }
}

/// Draws 40 000 distances from `prep`, checks that each returned pdf is `pdf()`'s at the same
/// distance, and returns the chi-square p-value of the samples against the pdf, binned over
/// the hull of the sampled intervals.
fn fit_p_value(
    prep: &PreparedDistance,
    atm: &Atmosphere,
    k: &Coefficients,
    ray: &Ray,
    st: &mut Stream,
    what: &str,
) -> f64 {
    let trials = 40_000;
    let mut samples = Vec::new();
    for _ in 0..trials {
        if let Some(d) = prep.sample(atm, k, ray, st.uniform()) {
            let p = prep.pdf(atm, k, ray, d.t);
            for j in 0..4 {
                assert!(
                    (d.pdf[j] - p[j]).abs() <= 1e-5 * p[j],
                    "{what}: {} vs {}",
                    d.pdf[j],
                    p[j]
                );
            }
            samples.push([d.t, 0.0]);
        }
    }
    let lo = prep.lit.intervals[0].0;
    let hi = prep.lit.intervals[prep.lit.count - 1].1;
    let chi = Chi2::line([lo, hi], 31);
    chi.p_value_trials(&samples, trials, |t, _| prep.pdf(atm, k, ray, t)[0])
}

#[test]
fn pdfs_integrate_to_one_or_to_the_collision_probability() {
    let s = scene();
    let atm = &s.world.atmosphere;
    let wl = SampledWavelengths {
        lambda: [440.0, 520.0, 610.0, 690.0],
        pdf: [1.0; 4],
    };
    let k = atm.coefficients(&wl);
    for (case, ray) in rays_by_case(&s) {
        let iv = s.world.interval(&ray).unwrap();
        for kind in DistanceSamplerKind::ALL {
            let prep = PreparedDistance::new(kind, atm, &k, &ray, iv, s.star().direction(), s.world.shadow_radius());
            for j in 0..4 {
                let total: f64 = prep.lit.intervals[..prep.lit.count]
                    .iter()
                    .map(|&(a, b)| integrate(|t| prep.pdf(atm, &k, &ray, t)[j], a, b, 1e-9, 0.0))
                    .sum();
                let want = match kind {
                    DistanceSamplerKind::FreeFlight => opacity(atm.optical_depth(&ray, iv.t0, iv.t1, &k)[j]),
                    _ if prep.is_empty() => 0.0,
                    _ => 1.0,
                };
                assert!(
                    (total - want).abs() < 1e-5,
                    "{kind} {case:?} λ{j}: ∫pdf = {total}, want {want}"
                );
            }
        }
    }
}

/// The coefficients at 550 nm, and a ray from 1 m looking 2° up towards the star (5.711° below
/// the horizon) that grazes the terminator, with its atmosphere interval and the star direction.
fn terminator_ray(s: &Scene) -> (Coefficients, Ray, AtmosphereInterval, DVec3) {
    let atm = &s.world.atmosphere;
    let k = atm.coefficients(&SampledWavelengths::monochromatic(550.0));
    let o = DVec3::new(0.0, 0.0, atm.planet_radius + 1.0);
    let ray = Ray::new(o, s.view_direction(2.0, 0.0));
    let iv = s.world.interval(&ray).unwrap();
    (k, ray, iv, s.star().direction())
}

/// The product sampler follows the transmittance towards the star: on a ray from the ground
/// at dusk that grazes the terminator (the default scene's star 5.711° below the horizon,
/// looking 2° up towards it), its density relative to the shadow-aware sampler's is at least
/// 10× higher at the far end of the lit interval (star high above the planet's limb) than at
/// its start (star light grazing the ground), where `shadow-aware` is uniform in opacity. With
/// the weights set to 1 it would be the shadow-aware sampler.
#[test]
fn product_sampler_follows_the_star_transmittance() {
    let s = scene();
    let atm = &s.world.atmosphere;
    let (k, ray, iv, star) = terminator_ray(&s);
    let sa = PreparedDistance::new(
        DistanceSamplerKind::ShadowAware,
        atm,
        &k,
        &ray,
        iv,
        star,
        s.world.shadow_radius(),
    );
    let pr = PreparedDistance::new(
        DistanceSamplerKind::ShadowAwareProduct,
        atm,
        &k,
        &ray,
        iv,
        star,
        s.world.shadow_radius(),
    );
    assert_eq!(sa.lit.count, 1, "{:?}", sa.lit);
    let (a, b) = sa.lit.intervals[0];
    let ratio = |t: f64| pr.pdf(atm, &k, &ray, t)[0] / sa.pdf(atm, &k, &ray, t)[0];
    let (near, far) = (ratio(a + 1e-3 * (b - a)), ratio(b - 1e-3 * (b - a)));
    assert!(
        far > 10.0 * near,
        "pdf ratio product/shadow-aware: {near:.3e} at the start, {far:.3e} at the end"
    );
    let t_star = |t: f64| atm.optical_depth_to_space(&Ray::new(ray.at(t), star), &k)[0];
    assert!(
        t_star(a) > t_star(b) + 2.0,
        "the star's optical depth must fall along the ray"
    );
}

/// The product sampler's density tracks the integrand `σ_t T T★` along the lit interval of a
/// ray that grazes the terminator (as above): where `T★` is above the floor (1e-3 of its
/// largest), the ratio `T★ · p_shadow-aware / p_product` — constant for an exact product
/// sampler — varies by less than 4× over the interval, while `T★` itself varies by more than
/// 100×. A piecewise-constant weight per piece (the sampler before) let the ratio vary by `T★`'s
/// rise across a piece.
#[test]
fn product_density_tracks_the_star_transmittance() {
    let s = scene();
    let atm = &s.world.atmosphere;
    let (k, ray, iv, star) = terminator_ray(&s);
    let prep = |kind| PreparedDistance::new(kind, atm, &k, &ray, iv, star, s.world.shadow_radius());
    let (sa, pr) = (
        prep(DistanceSamplerKind::ShadowAware),
        prep(DistanceSamplerKind::ShadowAwareProduct),
    );
    let (a, b) = sa.lit.intervals[0];
    let t_star = |t: f64| (-atm.optical_depth_to_space(&Ray::new(ray.at(t), star), &k)[0]).exp();
    let ts: Vec<f64> = (1..400).map(|i| a + (b - a) * i as f64 / 400.0).collect();
    let largest = ts.iter().map(|&t| t_star(t)).fold(0.0, f64::max);
    let (mut lo, mut hi, mut star_lo) = (f64::INFINITY, 0.0f64, f64::INFINITY);
    for &t in &ts {
        let ts_ = t_star(t);
        if ts_ < 1e-3 * largest {
            continue;
        }
        let ratio = ts_ * sa.pdf(atm, &k, &ray, t)[0] / pr.pdf(atm, &k, &ray, t)[0];
        lo = lo.min(ratio);
        hi = hi.max(ratio);
        star_lo = star_lo.min(ts_);
    }
    println!("T★ spread {:.0}×, ratio spread {:.2}×", largest / star_lo, hi / lo);
    assert!(largest / star_lo > 100.0, "T★ varies only {:.1}×", largest / star_lo);
    assert!(
        hi / lo < 4.0,
        "the product density is off the integrand by {:.2}×",
        hi / lo
    );
}

/// The full model (ozone, aerosols) of `scenes/fig8.toml`, star 5.711° below the horizon.
fn full_scene() -> Scene {
    Scene::load(None, &[])
        .and_then(|s| {
            s.edit(|d| {
                d.star.irradiance = crate::light::Irradiance::Unit;
                d.atmosphere.preset = Some(crate::scene::Preset::Full);
            })
        })
        .unwrap()
}

/// The phase function `p_c(ω·d)` per constituent for a ray and the star, at wavelengths `wl`.
fn weights_for(s: &Scene, wl: &SampledWavelengths, ray: &Ray) -> ScatterWeights {
    let mu = s.star().direction().dot(ray.dir);
    let mut w = [SampledSpectrum::zero(); MAX_CONSTITUENTS];
    for (c, con) in s.world.atmosphere.constituents.iter().enumerate() {
        w[c] = con.phase.eval(mu, wl);
    }
    ScatterWeights(w)
}

/// The fine product (scattering albedo, refined pieces) on the full model in every shadow case:
/// its samples fit its pdf (chi-square), the returned pdf is `pdf()`'s, and the pdf integrates
/// to 1 at every wavelength.
#[test]
fn fine_product_fits_its_pdf_and_is_normalised() {
    let s = full_scene();
    let atm = &s.world.atmosphere;
    let wl = SampledWavelengths {
        lambda: [450.0, 550.0, 600.0, 700.0],
        pdf: [1.0; 4],
    };
    let k = atm.coefficients(&wl);
    let cases = rays_by_case(&s);
    let alpha = sidak_alpha(0.01, cases.len());
    let kind = DistanceSamplerKind::ShadowAwareProduct;
    let mut refined = 0;
    for (case, ray) in &cases {
        let iv = s.world.interval(ray).unwrap();
        let w = weights_for(&s, &wl, ray);
        let prep = PreparedDistance::with_whole_columns(
            kind,
            atm,
            &k,
            ray,
            iv,
            s.star().direction(),
            s.world.shadow_radius(),
            None,
            Some(&w),
        );
        if prep.is_empty() {
            assert_eq!(*case, ShadowCase::FullyShadowed);
            continue;
        }
        refined += usize::from(prep.pieces > PRODUCT_BINS);
        let mut st = Stream::new(7, *case as u64, 3);
        let p = fit_p_value(&prep, atm, &k, ray, &mut st, &format!("fine product {case:?}"));
        assert!(p >= alpha, "fine product in {case:?}: chi-square p = {p:.2e}");
        for j in 0..4 {
            let total: f64 = prep.lit.intervals[..prep.lit.count]
                .iter()
                .map(|&(a, b)| integrate(|t| prep.pdf(atm, &k, ray, t)[j], a, b, 1e-9, 0.0))
                .sum();
            assert!((total - 1.0).abs() < 1e-5, "{case:?} λ{j}: ∫pdf = {total}");
        }
    }
    assert!(refined > 0, "no case refined its pieces");
}

/// Power of the fine product: on the full model at dusk (looking 5° up towards the star 5.711°
/// below the horizon, fig8's bright band) the distance part of the single-scattering estimate
/// `Σ σ_s,c p_c ρ_c T T★ / p(t)` has a relative variance (by quadrature) at least 6× below the
/// plain product's and under 0.15; the plain product, whose density is `∝ σ_t T T★`, misses
/// ozone's absorption at 20–35 km (three times the air's scattering at 550 nm) and the
/// aerosols' forward peak low down (measured: 0.54 plain, 0.018 fine).
#[test]
fn fine_product_follows_the_scattering_albedo() {
    let s = full_scene();
    let atm = &s.world.atmosphere;
    let wl = SampledWavelengths::monochromatic(550.0);
    let k = atm.coefficients(&wl);
    let o = DVec3::new(0.0, 0.0, atm.planet_radius + 1.0);
    let ray = Ray::new(o, s.view_direction(5.0, 0.0));
    let iv = s.world.interval(&ray).unwrap();
    let star = s.star().direction();
    let w = weights_for(&s, &wl, &ray);
    let prep = |fine: bool| {
        PreparedDistance::with_whole_columns(
            DistanceSamplerKind::ShadowAwareProduct,
            atm,
            &k,
            &ray,
            iv,
            star,
            s.world.shadow_radius(),
            None,
            fine.then_some(&w),
        )
    };
    let f = |t: f64| {
        let x = ray.at(t);
        let to = Ray::new(x, star);
        if s.world.ground.occluded(&to) {
            return 0.0;
        }
        let d = atm.densities(x.length());
        let sc: f64 = (0..k.count).map(|c| k.sigma_s[c][0] * w.0[c][0] * d[c]).sum();
        sc * (-atm.optical_depth(&ray, iv.t0, t, &k)[0] - atm.optical_depth_to_space(&to, &k)[0]).exp()
    };
    let relvar = |p: &PreparedDistance| {
        let (mut m1, mut m2) = (0.0, 0.0);
        for &(a, b) in &p.lit.intervals[..p.lit.count] {
            // The integrand lives in the first few hundred km of the lit interval.
            let b = b.min(a + 600e3);
            m1 += integrate(f, a, b, 1e-7, 0.0);
            m2 += integrate(|t| f(t).powi(2) / p.pdf(atm, &k, &ray, t)[0], a, b, 1e-7, 0.0);
        }
        m2 / (m1 * m1) - 1.0
    };
    let (plain, fine) = (relvar(&prep(false)), relvar(&prep(true)));
    println!("relative variance of the distance weight: plain {plain:.4}, fine {fine:.4}");
    assert!(fine < 0.15 && fine * 6.0 < plain, "plain {plain:.4}, fine {fine:.4}");
}

/// A draw at the far end of a segment that leaves the atmosphere (the uniform number next to 1,
/// the last piece ending on the top edge) lands where the densities end: the sampler gives no
/// sample there rather than one of zero density (the debug assertion at the source held the
/// latter a defect; the Everest-cylinder test met it at 250 000 paths). Every sample returned
/// for uniform numbers 1 − 2⁻ᵏ, k = 1…53, on rays from the ground and from 10 km up to the top
/// (550 nm) has a positive density, for every sampler; and the samplers that keep their draws
/// inside the segment (all but free flight, which escapes) give a sample for all but a sliver
/// of them (a guard wider than the top edge's rounding, say ξ > 1 − 10⁻⁶, drops most).
#[test]
fn a_draw_on_the_top_edge_gives_no_sample() {
    let s = scene();
    let atm = &s.world.atmosphere;
    let wl = SampledWavelengths::monochromatic(550.0);
    let k = atm.coefficients(&wl);
    let (mut drawn, mut given) = (0, 0);
    for alt in [1.0, 10_000.0] {
        let o = DVec3::new(0.0, 0.0, atm.planet_radius + alt);
        for el in (0..60).map(|e| 0.25 + 1.5 * e as f64) {
            for az in (0..12).map(|a| 30.0 * a as f64) {
                let ray = Ray::new(o, s.view_direction(el, az));
                let iv = s.world.interval(&ray).unwrap();
                for kind in DistanceSamplerKind::ALL {
                    let prep =
                        PreparedDistance::new(kind, atm, &k, &ray, iv, s.star().direction(), s.world.shadow_radius());
                    let inside = kind != DistanceSamplerKind::FreeFlight && !prep.is_empty();
                    for e in 1..=53 {
                        let u = 1.0 - (-(e as f64)).exp2();
                        drawn += usize::from(inside);
                        if let Some(d) = prep.sample(atm, &k, &ray, u) {
                            assert!(
                                d.pdf[0] > 0.0 && d.pdf.is_finite(),
                                "{kind}, {alt} m, ({el}°, {az}°), u = 1 − 2^-{e}: t = {}, r − top = {:.3e}, pdf {:?}",
                                d.t,
                                ray.at(d.t).length() - atm.top_radius,
                                d.pdf
                            );
                            given += usize::from(inside);
                        }
                    }
                }
            }
        }
    }
    println!("{given} of {drawn} draws inside the segments gave a sample");
    assert!(
        drawn > 10_000 && given as f64 >= 0.99 * drawn as f64,
        "{given} of {drawn} draws gave a sample"
    );
}
