//! Next-event estimation of a light along one segment of a ray, shared by single scattering
//! and the path tracer: pick a light (pmf `P`), draw its direction `ω` uniformly in the disk
//! (pdf 1/Ω), then — for that `ω` — the distance `t` with the chosen technique; the caller
//! weights the returned parts (Breyer & Zirr 2022, Eq. 2).

use super::PathSpectra;
use crate::atmosphere::{AtmosphereInterval, Columns, MAX_CONSTITUENTS};
use crate::distance::{DistanceSamplerKind, PreparedDistance, ScatterWeights};
use crate::math::{DVec3, Ray};
use crate::spectral::SampledSpectrum;
use crate::world::World;

/// The parts of one segment-NEE sample, per wavelength, for the caller to weight.
#[derive(Clone, Copy, Debug)]
pub struct NeeSample {
    /// `T(l1, t) Σ σ_s,c p_c(ω·d) T_star E` (the integrand over the light's direction density:
    /// the `1/Ω` of the direction pdf and the `E/Ω` of the radiance cancel).
    pub f: SampledSpectrum,
    /// Light-selection pmf times the distance pdf of the NEE sampler at `t`, for each
    /// wavelength as hero.
    pub p_nee: SampledSpectrum,
    /// The collision's position and the light direction drawn.
    pub x: DVec3,
    pub omega: DVec3,
    /// The mixture's phase density `Σ σ_s,c p_c(ω·d) / σ_s` towards the light (0 where
    /// `σ_s = 0`), per wavelength.
    pub p_phase: SampledSpectrum,
    /// `Ω · p_ff(t)` and `T_star`: with a direction density they make the density (times Ω)
    /// with which a free-flight collision, a direction draw and an escape would produce the
    /// same pair `(t, ω)` — the competing strategy of the light MIS ([`NeeSample::p_escape_with`]).
    pub escape_pre: SampledSpectrum,
    pub t_light: SampledSpectrum,
    /// The mixture's scattering coefficient at the collision, and the constituents' densities
    /// there.
    pub sigma_s: SampledSpectrum,
    pub densities: crate::atmosphere::Columns,
    /// The collision's distance along the ray and the light's solid angle.
    pub t: f64,
    pub solid_angle: f64,
}

impl NeeSample {
    /// The competing strategy's density (times Ω) for directions drawn with density `p_dir`
    /// (per wavelength): `Ω · p_ff(t) · p_dir · T_star`; `p_escape_with(self.p_phase)` for the
    /// phase function itself.
    #[inline]
    pub fn p_escape_with(&self, p_dir: SampledSpectrum) -> SampledSpectrum {
        SampledSpectrum::from_fn(|k| self.escape_pre[k] * p_dir[k] * self.t_light[k])
    }
}

/// Each constituent's phase function `p_c(μ)`, `μ` the cosine between the light's direction
/// and the ray's.
pub fn scatter_weights(world: &World, ps: &PathSpectra, mu: f64) -> ScatterWeights {
    let mut w = [SampledSpectrum::zero(); MAX_CONSTITUENTS];
    for (c, con) in world.atmosphere.constituents.iter().enumerate() {
        w[c] = con.phase.eval(mu, &ps.wl);
    }
    ScatterWeights(w)
}

/// Next-event estimation of a light along one segment `iv` of `ray`: the light (by
/// `selection`) and its direction from `omega_u`, the distance from `u` with `sampler`. `whole`, if given, holds the
/// columns of the whole segment (see [`PreparedDistance::with_whole_columns`]).
/// `fine`: with `shadow-aware-product`, follow the phase-weighted scattering albedo and refine
/// the pieces where the star's transmittance climbs (see [`PreparedDistance::with_whole_columns`];
/// the camera ray's segment at one wavelength); else the plain product.
#[allow(clippy::too_many_arguments)]
pub fn segment_nee(
    world: &World,
    selection: &crate::world::LightSelection,
    sampler: DistanceSamplerKind,
    ray: &Ray,
    iv: AtmosphereInterval,
    ps: &PathSpectra,
    omega_u: [f64; 2],
    u: f64,
    whole: Option<&Columns>,
    fine: bool,
) -> Option<NeeSample> {
    let atm = &world.atmosphere;
    let (li, pmf, omega) = world.sample_light_with(selection, omega_u);
    let light = &world.lights()[li];
    // The phase functions towards the light, for the product sampler and the estimate alike.
    let mu = omega.dot(ray.dir);
    let weights = scatter_weights(world, ps, mu);
    let product = (fine && sampler == DistanceSamplerKind::ShadowAwareProduct).then_some(&weights);
    let prep = PreparedDistance::with_whole_columns(
        sampler,
        atm,
        &ps.k,
        ray,
        iv,
        omega,
        world.shadow_radius(),
        whole,
        product,
    );
    if prep.is_empty() {
        return None;
    }
    let ds = prep.sample(atm, &ps.k, ray, u)?;
    // A hero density of 0 has no weight to give (the sampler's debug assertion is off in a
    // release build; this guard keeps such a draw from dividing by zero).
    if !(ds.pdf[0] > 0.0) {
        return None;
    }
    let x = ray.at(ds.t);

    // Trace the light's visibility against the ground, then its transmittance.
    let to_light = Ray::new(x, omega);
    if world.ground.occluded(&to_light) {
        return None;
    }
    let tau_light = atm.optical_depth_to_space(&to_light, &ps.k);

    // Scattering towards the camera: Σ_c σ_s,c ρ_c p_c(ω·d).
    let d = atm.densities(x.length());
    let mut scatter = SampledSpectrum::zero();
    let mut sigma_s = SampledSpectrum::zero();
    for c in 0..atm.constituents.len() {
        if d[c] > 0.0 {
            scatter += ps.k.sigma_s[c] * (weights.0[c] * d[c]);
            sigma_s += ps.k.sigma_s[c] * d[c];
        }
    }
    let t_light = tau_light.exp_neg();
    let t_camera = ds.tau.exp_neg();
    let f = t_camera * t_light * scatter * ps.irradiance[li];
    let omega_sr = light.solid_angle();
    let escape_pre = SampledSpectrum::from_fn(|k| omega_sr * ds.sigma_t[k] * t_camera[k]);
    let p_phase = SampledSpectrum::from_fn(|k| if sigma_s[k] > 0.0 { scatter[k] / sigma_s[k] } else { 0.0 });
    debug_assert!(
        f.is_finite() && ds.pdf.is_finite(),
        "non-finite NEE sample {f:?} {:?}",
        ds.pdf
    );
    Some(NeeSample {
        f,
        p_nee: ds.pdf * pmf,
        x,
        omega,
        p_phase,
        escape_pre,
        t_light,
        sigma_s,
        densities: d,
        t: ds.t,
        solid_angle: omega_sr,
    })
}
