//! Single scattering with next-event estimation of the lights (Breyer & Zirr 2022, Eq. 2).
//!
//! `L(x, d) = ∫_Ω ∫_I T(l1, t) Σ_c σ_s,c(t) p_c(ω·d) T_star(t, ω) V(t, ω) E/Ω dt dω`.
//! One sample: pick a light (pmf `P`), draw its direction `ω` uniformly in the disk (pdf 1/Ω),
//! then — for that `ω` — the distance `t` with the chosen technique, and return
//! `T σ_s p T_star V E / (P p(t))`, the `Ω` cancelling. Visibility is traced against the real
//! ground (the cylinder only decides where to sample). With hero wavelengths the distance pdf
//! is the balance-heuristic mean over the four wavelengths, or the hero's alone.
//!
//! Hero-wavelength MIS note: the distance is always drawn with slot 0's extinction. The
//! balance heuristic is unbiased because the wavelength set is random and each member is
//! equally likely to be the hero (CDF-space rotation); for a fixed set, only `HeroMis::Hero`
//! is unbiased per wavelength.

use super::PathSpectra;
use super::SingleScattering;
use super::emission::night_light;
use super::nee::segment_nee;
use crate::math::Ray;
use crate::sampling::Stream;
use crate::spectral::SampledSpectrum;
use crate::world::World;

/// One single-scattering estimate of the radiance (W m⁻² sr⁻¹ nm⁻¹) arriving along `-ray.dir`
/// at the ray origin, at the path's wavelengths. Uses three uniform numbers from `stream` (four
/// with the night sky's own light). The sum of [`single_scattering_parts`].
pub fn single_scattering(
    world: &World,
    settings: &SingleScattering,
    ray: &Ray,
    ps: &PathSpectra,
    stream: &mut Stream,
) -> SampledSpectrum {
    let (l, night) = single_scattering_parts(world, settings, ray, ps, stream);
    l + night
}

/// [`single_scattering`] in two parts: the lights' singly scattered light, and the night sky's
/// own light (emission, the background) seen unscattered along the ray — as the path tracer's
/// first segment counts it.
pub fn single_scattering_parts(
    world: &World,
    settings: &SingleScattering,
    ray: &Ray,
    ps: &PathSpectra,
    stream: &mut Stream,
) -> (SampledSpectrum, SampledSpectrum) {
    // Sample the light direction first: the shadow cylinder is fitted about it.
    let omega_u = stream.uniform2();
    let u = stream.uniform();
    let zero = SampledSpectrum::zero();
    let Some(iv) = world.interval(ray) else {
        // A ray that misses the atmosphere (from orbit) sees the background itself.
        let bg = match ps.background {
            Some(bg) if !world.ground.below(ray.origin.length()) && !world.ground.occluded(ray) => bg,
            _ => zero,
        };
        return (zero, bg);
    };
    let night = if ps.has_night_light() {
        let full = world.atmosphere.columns(ray, iv.t0, iv.t1);
        night_light(&world.atmosphere, ps, ray, iv, &full, stream.uniform())
    } else {
        zero
    };
    // The fine product only where the lanes share one wavelength (a line of sight at one
    // wavelength: probes, photometry): with four wavelengths the lanes' densities differ more
    // than the fine pieces gain, and the image costs twice as much for the same error.
    let fine = ps.wl.is_monochromatic();
    let Some(n) = segment_nee(
        world,
        world.light_selection(),
        settings.sampler,
        ray,
        iv,
        ps,
        omega_u,
        u,
        None,
        fine,
    ) else {
        return (zero, night);
    };
    let l = n.f / settings.mis.combine(n.p_nee);
    debug_assert!(l.is_finite(), "non-finite single-scattering estimate {l:?}");
    (l, night)
}
