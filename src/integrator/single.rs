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
use crate::atmosphere::{AtmosphereInterval, Columns};
use crate::distance::PreparedDistance;
use crate::math::Ray;
use crate::sampling::Stream;
use crate::scene::Scene;
use crate::spectral::SampledSpectrum;

/// The parts of one segment-NEE sample, per wavelength, for the caller to weight.
#[derive(Clone, Copy, Debug)]
pub struct NeeSample {
    /// `T(l1, t) Σ σ_s,c p_c(ω·d) T_star E` (the integrand over the star's direction density:
    /// the `1/Ω` of the direction pdf and the `E/Ω` of the radiance cancel).
    pub f: SampledSpectrum,
    /// Distance pdf of the NEE sampler at `t` for each wavelength as hero.
    pub p_nee: SampledSpectrum,
    /// `Ω · p_ff(t) · p_phase(ω) · T_star`: the density (times Ω) with which a free-flight
    /// collision followed by phase sampling and an escape would produce the same pair
    /// `(t, ω)`, for each wavelength as hero (the competing strategy of the light MIS).
    pub p_phase_escape: SampledSpectrum,
}

/// One single-scattering estimate of the radiance (W m⁻² sr⁻¹ nm⁻¹) arriving along `-ray.dir`
/// at the ray origin, at the path's wavelengths. Uses three uniform numbers from `stream`.
pub fn single_scattering(scene: &Scene, ray: &Ray, ps: &PathSpectra, stream: &mut Stream) -> SampledSpectrum {
    // Sample the star direction first: the shadow cylinder is fitted about it.
    let omega_u = stream.uniform2();
    let u = stream.uniform();
    let Some(iv) = scene.atmosphere.interval(ray) else {
        return SampledSpectrum::zero();
    };
    let Some(n) = segment_nee(scene, ray, iv, ps, omega_u, u, None) else {
        return SampledSpectrum::zero();
    };
    let l = match scene.mis {
        HeroMis::Balance => n.f / n.p_nee.mean(),
        HeroMis::Hero => n.f / n.p_nee[0],
    };
    debug_assert!(l.is_finite(), "non-finite single-scattering estimate {l:?}");
    l
}

/// Next-event estimation of the star along one segment `iv` of `ray`: star direction from
/// `omega_u`, distance from `u` with the scene's sampler. `whole`, if given, holds the columns
/// of the whole segment (see [`PreparedDistance::with_whole_columns`]).
pub fn segment_nee(
    scene: &Scene,
    ray: &Ray,
    iv: AtmosphereInterval,
    ps: &PathSpectra,
    omega_u: [f64; 2],
    u: f64,
    whole: Option<&Columns>,
) -> Option<NeeSample> {
    let atm = &scene.atmosphere;
    let omega = scene.star.sample_direction(omega_u);
    let prep =
        PreparedDistance::with_whole_columns(scene.sampler, atm, &ps.k, ray, iv, omega, scene.shadow_radius, whole);
    if prep.is_empty() {
        return None;
    }
    let ds = prep.sample(atm, &ps.k, ray, u)?;
    let x = ray.at(ds.t);

    // Trace the star's visibility against the planet, then its transmittance.
    let to_star = Ray::new(x, omega);
    if atm.blocked_by_ground(&to_star) {
        return None;
    }
    let tau_star = atm.optical_depth_to_space(&to_star, &ps.k);

    // Scattering towards the camera: Σ_c σ_s,c ρ_c p_c(ω·d).
    let mu = omega.dot(ray.dir);
    let d = atm.densities(x.length());
    let mut scatter = SampledSpectrum::zero();
    let mut sigma_s = SampledSpectrum::zero();
    for (c, con) in atm.constituents.iter().enumerate() {
        if d[c] > 0.0 {
            scatter += ps.k.sigma_s[c] * (d[c] * con.phase.eval(mu));
            sigma_s += ps.k.sigma_s[c] * d[c];
        }
    }
    let t_star = tau_star.exp_neg();
    let f = ds.tau.exp_neg() * t_star * scatter * ps.irradiance;
    let omega_sr = scene.star.solid_angle();
    let p_phase_escape = SampledSpectrum::from_fn(|k| {
        if sigma_s[k] > 0.0 {
            omega_sr * ds.sigma_t[k] * (-ds.tau[k]).exp() * (scatter[k] / sigma_s[k]) * t_star[k]
        } else {
            0.0
        }
    });
    debug_assert!(
        f.is_finite() && ds.pdf.is_finite(),
        "non-finite NEE sample {f:?} {:?}",
        ds.pdf
    );
    Some(NeeSample {
        f,
        p_nee: ds.pdf,
        p_phase_escape,
    })
}
