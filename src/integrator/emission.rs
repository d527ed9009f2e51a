//! The night sky's own light along a segment: emission by the glowing constituents (airglow)
//! and the diffuse background above the atmosphere, used by single scattering and the path
//! tracer alike.

use super::PathSpectra;
use crate::atmosphere::{Atmosphere, AtmosphereInterval, Columns};
use crate::math::Ray;
use crate::spectral::SampledSpectrum;

/// The night sky's light arriving along `-ray.dir` at the start of segment `iv` (whose whole
/// columns are `full`), divided by nothing the path carries: one sample of the emission along
/// the segment — a point drawn in proportion to the glowing constituents' weighted column
/// (uniform in "emitter column", exact for one glowing constituent up to the transmittance) from
/// the uniform number `u` — plus, where the segment leaves the atmosphere, the background's
/// radiance times the segment's transmittance (its expected value over the free flight's
/// escape, so it needs no sample).
pub fn night_light(
    atm: &Atmosphere,
    ps: &PathSpectra,
    ray: &Ray,
    iv: AtmosphereInterval,
    full: &Columns,
    u: f64,
) -> SampledSpectrum {
    let mut c = SampledSpectrum::zero();
    if let Some(bg) = ps.background
        && !iv.hits_ground
    {
        c += Atmosphere::tau_from_columns(full, &ps.k).exp_neg() * bg;
    }
    if let Some(w) = ps.emission_weights {
        let n = ps.k.count;
        let total: f64 = (0..n).map(|i| w[i] * full[i]).sum();
        if total > 0.0 {
            let (r0, mu0) = ray.origin_radius_mu();
            let (ra, mua) = crate::math::ray::radius_mu(r0, mu0, iv.t0);
            if let Some((s, col)) = atm.invert_in_segment(ra, mua, iv.t1 - iv.t0, full, u * total, &w) {
                let d = atm.densities(ray.at(iv.t0 + s).length());
                let pdf: f64 = (0..n).map(|i| w[i] * d[i]).sum::<f64>() / total;
                if pdf > 0.0 {
                    let mut j = SampledSpectrum::zero();
                    for i in 0..n {
                        if d[i] > 0.0 {
                            j += ps.k.emission[i] * d[i];
                        }
                    }
                    c += Atmosphere::tau_from_columns(&col, &ps.k).exp_neg() * j / pdf;
                }
            }
        }
    }
    debug_assert!(c.is_finite(), "non-finite night-sky light {c:?}");
    c
}
