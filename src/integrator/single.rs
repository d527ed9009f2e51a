//! Single scattering with next-event estimation of the star (Breyer & Zirr 2022, Eq. 2).
//!
//! `L(x, d) = ∫_Ω ∫_I T(l1, t) Σ_c σ_s,c(t) p_c(ω·d) T_star(t, ω) V(t, ω) E/Ω dt dω`.
//! One sample: draw the star direction `ω` uniformly in the disk (pdf 1/Ω), then — for that
//! `ω` — the distance `t` with the chosen technique, and return
//! `T σ_s p T_star V E / p(t)`, the `Ω` cancelling. Visibility is traced against the real
//! planet (the cylinder only decides where to sample). With hero wavelengths the distance pdf
//! is the balance-heuristic mean over the four wavelengths, or the hero's alone.

use super::{HeroMis, PathSpectra};
use crate::distance::PreparedDistance;
use crate::math::Ray;
use crate::math::sphere::intersect_sphere;
use crate::sampling::Stream;
use crate::scene::Scene;
use crate::spectral::SampledSpectrum;

/// One single-scattering estimate of the radiance (W m⁻² sr⁻¹ nm⁻¹) arriving along `-ray.dir`
/// at the ray origin, at the path's wavelengths. Uses three uniform numbers from `stream`.
pub fn single_scattering(scene: &Scene, ray: &Ray, ps: &PathSpectra, stream: &mut Stream) -> SampledSpectrum {
    let atm = &scene.atmosphere;
    // Sample the star direction first: the shadow cylinder is fitted about it.
    let omega = scene.star.sample_direction(stream.uniform2());
    let u = stream.uniform();
    let Some(iv) = atm.interval(ray) else {
        return SampledSpectrum::zero();
    };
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
    for (c, con) in atm.constituents.iter().enumerate() {
        if d[c] > 0.0 {
            scatter += ps.k.sigma_s[c] * (d[c] * con.phase.eval(mu));
        }
    }
    let f = (ds.tau + tau_star).exp_neg() * scatter * ps.irradiance;
    let denom = match scene.mis {
        HeroMis::Balance => ds.pdf.mean(),
        HeroMis::Hero => ds.pdf[0],
    };
    let l = f / denom;
    debug_assert!(l.is_finite(), "non-finite single-scattering estimate {l:?}");
    l
}
