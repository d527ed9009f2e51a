//! The light a path finds when it leaves the atmosphere: the lights and the background seen
//! directly by the camera ray, and a phase-sampled direction that escapes into a light's disk,
//! weighted by the light MIS against the NEE of the collision it left.

use super::state::{PathState, Tracer, add};
use crate::atmosphere::AtmosphereInterval;
use crate::distance::{DistanceSamplerKind, PreparedDistance};
use crate::integrator::nee::scatter_weights;
use crate::integrator::{Layers, PathSpectra};
use crate::math::{DVec3, Ray};
use crate::spectral::SampledSpectrum;
use crate::world::{LightSelection, World};

/// The previous medium vertex, for the MIS weight of a phase-sampled ray that reaches a light.
#[derive(Clone, Copy)]
pub struct PhaseVertex {
    /// The segment the collision was on.
    pub ray: Ray,
    pub iv: AtmosphereInterval,
    pub t: f64,
    /// The NEE distance sampler of that segment, and whether it was the fine product.
    pub sampler: DistanceSamplerKind,
    pub fine: bool,
    /// `q·p_ff,k(t)·p_phase,k(ω)` of the collision and direction, per wavelength.
    pub p_b: SampledSpectrum,
    /// The light-selection pmf of that segment's NEE.
    pub selection: LightSelection,
}

/// The lights seen directly along the camera ray, attenuated by the whole atmosphere, into
/// the direct layer.
pub fn lights_seen_directly(world: &World, ps: &PathSpectra, camera_ray: &Ray, out: &mut Layers) {
    for (li, light) in world.lights().iter().enumerate() {
        if light.contains(camera_ray.dir) {
            let iv = world.interval(camera_ray);
            if !iv.is_some_and(|iv| iv.hits_ground) && !world.ground.occluded(camera_ray) {
                let tau = iv.map_or(SampledSpectrum::zero(), |iv| {
                    world.atmosphere.optical_depth(camera_ray, iv.t0, iv.t1, &ps.k)
                });
                out.direct += tau.exp_neg() * ps.irradiance[li] / light.solid_angle();
            }
        }
    }
}

/// A camera ray that misses the atmosphere (from orbit) sees the background itself.
pub fn background_seen(world: &World, ps: &PathSpectra, ray: &Ray, out: &mut Layers) {
    if let Some(bg) = ps.background
        && !world.ground.below(ray.origin.length())
        && !world.ground.occluded(ray)
    {
        out.direct += bg;
        out.emitted += bg;
    }
}

/// The path escapes to space past a segment with optical depth `tau_full`, passed with
/// probability `pass · T`. A phase-sampled direction into a light's disk counts with its MIS
/// weight (the camera ray's own view of the lights is [`lights_seen_directly`]); the path had
/// one event fewer than this segment's depth.
pub fn escape(tracer: &Tracer, path: &PathState, tau_full: SampledSpectrum, pass: f64, out: &mut Layers) {
    let Tracer {
        world, ps, settings, ..
    } = *tracer;
    let mis = settings.mis;
    let Some(pv) = path.prev else {
        return;
    };
    let tr = tau_full.exp_neg();
    let th = path.throughput;
    let (beta, r) = (th.beta * tr / (pass * tr[0]), th.r * tr / tr[0]);
    let tr = tr * pass;
    for (li, light) in world.lights().iter().enumerate() {
        if light.contains(path.ray.dir) {
            let ratio = p_nee_over_p_b(world, ps, &pv, li, path.ray.dir, tr);
            let denom = mis.combine(r * (SampledSpectrum::splat(1.0) + ratio));
            if denom > 0.0 {
                add(
                    out,
                    path.depth - 1,
                    beta * ps.irradiance[li] / (light.solid_angle() * denom),
                );
            }
        }
    }
}

/// `p_A,k / p_B,k` for a phase-sampled direction `omega` into light `li`'s disk from the
/// collision `pv`, whose continuation escaped with transmittance `escape` (per wavelength):
/// `p_A = P_light p_nee(t|ω)/Ω` (`P_light` the segment's own light selection), `p_B = q p_ff p_phase T_escape`.
fn p_nee_over_p_b(
    world: &World,
    ps: &PathSpectra,
    pv: &PhaseVertex,
    li: usize,
    omega: DVec3,
    escape: SampledSpectrum,
) -> SampledSpectrum {
    let atm = &world.atmosphere;
    let weights = (pv.fine && pv.sampler == DistanceSamplerKind::ShadowAwareProduct)
        .then(|| scatter_weights(world, ps, omega.dot(pv.ray.dir)));
    let prep = PreparedDistance::with_whole_columns(
        pv.sampler,
        atm,
        &ps.k,
        &pv.ray,
        pv.iv,
        omega,
        world.shadow_radius(),
        None,
        weights.as_ref(),
    );
    let p_a = prep.pdf(atm, &ps.k, &pv.ray, pv.t) * pv.selection.pmf(li) / world.lights()[li].solid_angle();
    let p_b = pv.p_b * escape;
    SampledSpectrum::from_fn(|k| if p_b[k] > 0.0 { p_a[k] / p_b[k] } else { 0.0 })
}
