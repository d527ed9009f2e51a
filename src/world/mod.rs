//! The runtime world: what a path meets. An [`Atmosphere`] (what scatters and absorbs), a
//! [`Ground`] (what blocks and reflects) and the [`Light`]s, built by `scene` from a scene
//! file; nothing here knows the file's schema.
//!
//! Lights are chosen for next-event estimation with a selection pmf ([`World::select_light`],
//! uniform today) that enters every MIS weight, so a world with several lights stays unbiased
//! whichever light a sample picks.

use crate::atmosphere::{Atmosphere, AtmosphereInterval};
use crate::ground::Ground;
use crate::light::{Light, MAX_LIGHTS};
use crate::math::{DVec3, Ray};

/// Atmosphere, ground and lights.
#[derive(Clone, Debug)]
pub struct World {
    pub atmosphere: Atmosphere,
    pub ground: Ground,
    lights: Vec<Light>,
}

impl World {
    /// A world; at least one and at most [`MAX_LIGHTS`] lights.
    pub fn new(atmosphere: Atmosphere, ground: Ground, lights: Vec<Light>) -> Result<World, String> {
        if lights.is_empty() || lights.len() > MAX_LIGHTS {
            return Err(format!(
                "{} lights: a world needs between 1 and {MAX_LIGHTS}",
                lights.len()
            ));
        }
        Ok(World {
            atmosphere,
            ground,
            lights,
        })
    }

    /// The lights.
    #[inline]
    pub fn lights(&self) -> &[Light] {
        &self.lights
    }

    /// Probability with which [`World::select_light`] picks light `i`.
    #[inline]
    pub fn light_pmf(&self, _i: usize) -> f64 {
        1.0 / self.lights.len() as f64
    }

    /// Chooses a light for next-event estimation from the uniform number `u`: the light's
    /// index, its selection probability, and `u` rescaled to a fresh uniform number (so a
    /// world with one light consumes and returns `u` unchanged).
    #[inline]
    pub fn select_light(&self, u: f64) -> (usize, f64, f64) {
        let n = self.lights.len();
        if n == 1 {
            return (0, 1.0, u);
        }
        let i = ((u * n as f64) as usize).min(n - 1);
        let rest = (u * n as f64 - i as f64).clamp(0.0, 1.0 - f64::EPSILON);
        (i, self.light_pmf(i), rest)
    }

    /// Chooses a light ([`World::select_light`]) and a direction towards it from two uniform
    /// numbers: the light's index, its selection probability and the direction (drawn with the
    /// light's own direction pdf).
    #[inline]
    pub fn sample_light(&self, u: [f64; 2]) -> (usize, f64, DVec3) {
        let (i, pmf, u0) = self.select_light(u[0]);
        (i, pmf, self.lights[i].sample_direction([u0, u[1]]))
    }

    /// The part `[t0, t1]` of `ray` inside the atmosphere and before the ground, clipped to
    /// `t ≥ 0`, and whether it ends on the ground. `None` if the ray never enters the
    /// atmosphere or starts below the ground.
    pub fn interval(&self, ray: &Ray) -> Option<AtmosphereInterval> {
        let (r0, mu0) = ray.origin_radius_mu();
        let (a, b) = self.atmosphere.shell_interval_r_mu(r0, mu0)?;
        let (mut l1, mut l2) = (a.max(0.0), b);
        let mut hits_ground = false;
        if let Some(g0) = self.ground.intersect_r_mu(r0, mu0)
            && g0 < l2
        {
            l2 = g0;
            hits_ground = true;
        }
        if self.ground.below(r0) {
            return None;
        }
        l1 = l1.min(l2);
        (l2 > l1).then_some(AtmosphereInterval {
            t0: l1,
            t1: l2,
            hits_ground,
        })
    }

    /// The radius of the shadow cylinder the shadow-aware sampler fits about a light direction.
    #[inline]
    pub fn shadow_radius(&self) -> f64 {
        self.ground.min_radius()
    }
}
