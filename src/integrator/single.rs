//! Single scattering with next-event estimation of the star (Breyer & Zirr 2022, Eq. 2).
//!
//! `L(x, d) = ∫_Ω ∫_I T(l1, t) Σ_c σ_s,c(t) p_c(ω·d) T_star(t, ω) V(t, ω) E/Ω dt dω`.
//! One sample: draw the star direction `ω` uniformly in the disk (pdf 1/Ω), then — for that
//! `ω` — the distance `t` with the chosen technique, and return
//! `T σ_s p T_star V E / p(t)`, the `Ω` cancelling. Visibility is traced against the real
//! planet (the cylinder only decides where to sample). With hero wavelengths the distance pdf
//! is the balance-heuristic mean over the four wavelengths, or the hero's alone.
//!
//! Hero-wavelength MIS note: the distance is always drawn with slot 0's extinction. The
//! balance heuristic is unbiased because the wavelength set is random and each member is
//! equally likely to be the hero (CDF-space rotation); for a fixed set, only `HeroMis::Hero`
//! is unbiased per wavelength.

use super::{HeroMis, PathSpectra};
use crate::atmosphere::AtmosphereInterval;
use crate::distance::PreparedDistance;
use crate::math::Ray;
use crate::math::sphere::intersect_sphere;
use crate::sampling::Stream;
use crate::scene::Scene;
use crate::spectral::SampledSpectrum;

/// How a segment's NEE estimate is weighted.
#[derive(Clone, Copy, Debug)]
pub enum NeeWeight {
    /// Single scattering: divide by the scene's hero-MIS distance pdf.
    Single,
    /// Inside a path: divide by the hero pdf and, when `light_mis` is set, weight by the
    /// balance heuristic against phase sampling of the star from a free-flight collision on the
    /// same segment, which the path continues with probability `continue_prob`.
    Path { continue_prob: f64, light_mis: bool },
}

/// One single-scattering estimate of the radiance (W m⁻² sr⁻¹ nm⁻¹) arriving along `-ray.dir`
/// at the ray origin, at the path's wavelengths. Uses three uniform numbers from `stream`.
pub fn single_scattering(scene: &Scene, ray: &Ray, ps: &PathSpectra, stream: &mut Stream) -> SampledSpectrum {
    // Sample the star direction first: the shadow cylinder is fitted about it.
    let omega_u = stream.uniform2();
    let u = stream.uniform();
    match scene.atmosphere.interval(ray) {
        Some(iv) => segment_nee(scene, ray, iv, ps, omega_u, u, NeeWeight::Single),
        None => SampledSpectrum::zero(),
    }
}

/// Next-event estimation of the star along one segment `iv` of `ray`: star direction from
/// `omega_u`, distance from `u` with the scene's sampler.
pub fn segment_nee(
    scene: &Scene,
    ray: &Ray,
    iv: AtmosphereInterval,
    ps: &PathSpectra,
    omega_u: [f64; 2],
    u: f64,
    weight: NeeWeight,
) -> SampledSpectrum {
    let atm = &scene.atmosphere;
    let omega = scene.star.sample_direction(omega_u);
    let prep = PreparedDistance::new(scene.sampler, atm, &ps.k, ray, iv, omega, scene.shadow_radius);
    if prep.is_empty() {
        return SampledSpectrum::zero();
    }
    let Some(ds) = prep.sample(atm, &ps.k, ray, u) else {
        return SampledSpectrum::zero();
    };
    let x = ray.at(ds.t);

    // Trace the star's visibility against the planet, then its transmittance.
    let to_star = Ray::new(x, omega);
    if let Some((g0, _)) = intersect_sphere(&to_star, atm.planet_radius)
        && g0 > 0.0
    {
        return SampledSpectrum::zero();
    }
    let t_top = intersect_sphere(&to_star, atm.top_radius).map_or(0.0, |(_, t1)| t1.max(0.0));
    let tau_star = atm.optical_depth(&to_star, 0.0, t_top, &ps.k);

    // Scattering towards the camera: Σ_c σ_s,c ρ_c p_c(ω·d).
    let mu = omega.dot(ray.dir);
    let d = atm.densities(x.length());
    let mut scatter = SampledSpectrum::zero();
    let mut sigma_s_hero = 0.0;
    for (c, con) in atm.constituents.iter().enumerate() {
        if d[c] > 0.0 {
            scatter += ps.k.sigma_s[c] * (d[c] * con.phase.eval(mu));
            sigma_s_hero += ps.k.sigma_s[c][0] * d[c];
        }
    }
    let f = (ds.tau + tau_star).exp_neg() * scatter * ps.irradiance;
    let l = match weight {
        NeeWeight::Single => match scene.mis {
            HeroMis::Balance => f / ds.pdf.mean(),
            HeroMis::Hero => f / ds.pdf[0],
        },
        NeeWeight::Path {
            continue_prob,
            light_mis,
        } => {
            let w = if light_mis && continue_prob > 0.0 && sigma_s_hero > 0.0 {
                // p_A = p_nee(t|ω) p(ω); p_B = q p_ff(t) p_phase(ω).
                let p_a = ds.pdf[0] / scene.star.solid_angle();
                let p_b = continue_prob * ds.sigma_t[0] * (-ds.tau[0]).exp() * scatter[0] / sigma_s_hero;
                p_a / (p_a + p_b)
            } else {
                1.0
            };
            f * (w / ds.pdf[0])
        }
    };
    debug_assert!(l.is_finite(), "non-finite NEE estimate {l:?}");
    l
}
