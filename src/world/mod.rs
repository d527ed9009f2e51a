//! The runtime world: what a path meets. An [`Atmosphere`] (what scatters and absorbs), a
//! [`Ground`] (what blocks and reflects) and the [`Light`]s, built by `scene` from a scene
//! file; nothing here knows the file's schema.
//!
//! Lights are chosen for next-event estimation with a selection pmf ([`World::select_light`];
//! uniform unless [`World::with_light_weights`] sets it in proportion to each light's estimated
//! contribution) that enters every MIS weight, so a world with several lights stays unbiased
//! whichever light a sample picks.
//!
//! The night sky's diffuse light from above the atmosphere (integrated starlight and zodiacal
//! light) is a [`Background`]: an isotropic radiance entering at the top of the atmosphere.

use crate::atmosphere::{Atmosphere, AtmosphereInterval};
use crate::ground::Ground;
use crate::light::{Light, MAX_LIGHTS};
use crate::math::{DVec3, Ray};
use crate::sampling::discrete::sample_tabulated;

/// Atmosphere, ground and lights.
#[derive(Clone, Debug)]
pub struct World {
    pub atmosphere: Atmosphere,
    pub ground: Ground,
    lights: Vec<Light>,
    /// The light-selection pmf of next-event estimation.
    selection: LightSelection,
    /// Diffuse light entering at the top of the atmosphere, if any.
    pub background: Option<Background>,
    /// Per constituent, the weight with which emission is sampled along a segment
    /// ([`Atmosphere::emission_weights`], computed once here; `None` when nothing glows).
    emission_weights: Option<[f64; crate::atmosphere::MAX_CONSTITUENTS]>,
}

/// An isotropic radiance incident on the top of the atmosphere from every direction above it,
/// with the Sun's spectral shape: `L(λ) = scale · E_sun(λ)` (W m⁻² sr⁻¹ nm⁻¹). The night sky's
/// integrated starlight and zodiacal light (both close to solar in colour; stated, not fitted).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Background {
    /// sr⁻¹: the radiance per unit of the solar spectral irradiance at 1 au.
    pub scale: f64,
}

impl Background {
    /// A background of V-band surface brightness `mag_per_arcsec2` above the atmosphere:
    /// a solar-shaped spectrum `m − V_sun` magnitudes fainter per square arcsecond than the Sun.
    pub fn from_v_surface_brightness(mag_per_arcsec2: f64) -> Background {
        Background {
            scale: 10f64.powf(-0.4 * (mag_per_arcsec2 - crate::light::SUN_V_MAGNITUDE)) / crate::math::ARCSEC2_SR,
        }
    }

    /// Radiance (W m⁻² sr⁻¹ nm⁻¹) at `lambda_nm`.
    #[inline]
    pub fn radiance(&self, lambda_nm: f64) -> f64 {
        self.scale * crate::spectral::table::solar_irradiance(lambda_nm)
    }
}

/// A pmf over a world's lights (at most [`MAX_LIGHTS`]) with its cumulative sums, for choosing
/// the light of a next-event estimate. The world holds one ([`World::light_selection`]); an
/// integrator may build its own per segment, and every MIS weight of that segment's NEE must
/// then use the same.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSelection {
    n: usize,
    /// Each light's probability and the cumulative sums (`cdf[i]` = Σ_{j<i} pmf_j).
    pmf: [f64; MAX_LIGHTS],
    cdf: [f64; MAX_LIGHTS],
}

impl LightSelection {
    /// The pmf in proportion to `p` (one weight per light, ≥ 0, with a positive sum).
    pub fn from_weights(p: &[f64]) -> LightSelection {
        assert!(!p.is_empty() && p.len() <= MAX_LIGHTS, "{} lights", p.len());
        let total: f64 = p.iter().sum();
        debug_assert!(total > 0.0 && total.is_finite(), "light weights {p:?}");
        let mut s = LightSelection {
            n: p.len(),
            pmf: [0.0; MAX_LIGHTS],
            cdf: [0.0; MAX_LIGHTS],
        };
        let mut acc = 0.0;
        for (i, &pi) in p.iter().enumerate() {
            s.pmf[i] = pi / total;
            s.cdf[i] = acc;
            acc += s.pmf[i];
        }
        s
    }

    /// Probability of light `i`.
    #[inline]
    pub fn pmf(&self, i: usize) -> f64 {
        self.pmf[i]
    }

    /// Chooses a light from the uniform number `u`: the light's index, its probability, and
    /// `u` rescaled to a fresh uniform number (so with one light `u` is consumed and returned
    /// unchanged).
    #[inline]
    pub fn select(&self, u: f64) -> (usize, f64, f64) {
        let n = self.n;
        if n == 1 {
            return (0, 1.0, u);
        }
        let (i, rest) = sample_tabulated(&self.pmf[..n], &self.cdf[..n], u);
        (i, self.pmf[i], rest)
    }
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
        let n = lights.len();
        let emission_weights = atmosphere.emission_weights();
        Ok(World {
            atmosphere,
            ground,
            lights,
            selection: LightSelection::from_weights(&[1.0; MAX_LIGHTS][..n]),
            background: None,
            emission_weights,
        })
    }

    /// The same world with light-selection probabilities in proportion to `weights` (one per
    /// light, ≥ 0: each light's estimated contribution), mixed with 10 % uniform so that no
    /// light's pmf is 0 — a light that the estimate misses is still sampled, and every MIS
    /// weight stays finite. All-zero (or non-finite) weights give the uniform pmf.
    pub fn with_light_weights(mut self, weights: &[f64]) -> World {
        assert_eq!(weights.len(), self.lights.len(), "one weight per light");
        let total: f64 = weights.iter().sum();
        let n = weights.len() as f64;
        if total > 0.0 && total.is_finite() && weights.iter().all(|&w| w >= 0.0) {
            let p: Vec<f64> = weights.iter().map(|&w| 0.9 * w / total + 0.1 / n).collect();
            self.selection = LightSelection::from_weights(&p);
        }
        self
    }

    /// Whether the night sky's own light (a glowing constituent, the background) is present.
    pub fn has_night_light(&self) -> bool {
        self.background.is_some() || self.emission_weights.is_some()
    }

    /// Per constituent, the weight with which emission is sampled along a segment (`None` when
    /// nothing glows).
    #[inline]
    pub fn emission_weights(&self) -> Option<[f64; crate::atmosphere::MAX_CONSTITUENTS]> {
        self.emission_weights
    }

    /// The same world with a diffuse background above the atmosphere.
    pub fn with_background(mut self, background: Option<Background>) -> World {
        self.background = background;
        self
    }

    /// The lights.
    #[inline]
    pub fn lights(&self) -> &[Light] {
        &self.lights
    }

    /// Probability with which [`World::select_light`] picks light `i`.
    #[inline]
    pub fn light_pmf(&self, i: usize) -> f64 {
        self.selection.pmf(i)
    }

    /// The world's light-selection pmf (see [`LightSelection`]).
    #[inline]
    pub fn light_selection(&self) -> &LightSelection {
        &self.selection
    }

    /// Chooses a light for next-event estimation from the uniform number `u` by the world's
    /// pmf ([`LightSelection::select`]).
    #[inline]
    pub fn select_light(&self, u: f64) -> (usize, f64, f64) {
        self.selection.select(u)
    }

    /// Chooses a light ([`World::select_light`]) and a direction towards it from two uniform
    /// numbers: the light's index, its selection probability and the direction (drawn with the
    /// light's own direction pdf).
    #[inline]
    pub fn sample_light(&self, u: [f64; 2]) -> (usize, f64, DVec3) {
        self.sample_light_with(&self.selection, u)
    }

    /// [`World::sample_light`] with the light chosen by `selection` instead of the world's pmf
    /// (an integrator's own, e.g. one that changes along the path).
    #[inline]
    pub fn sample_light_with(&self, selection: &LightSelection, u: [f64; 2]) -> (usize, f64, DVec3) {
        let (i, pmf, u0) = selection.select(u[0]);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Stream;
    use crate::scene::Scene;
    use crate::testing::{Chi2, sidak_alpha};

    fn three_lights() -> World {
        let s = Scene::from_str(
            "three.toml",
            "[star]\nelevation_deg = 20.0\n[[light]]\nelevation_deg = 60.0\nazimuth_deg = 90.0\nangular_radius_deg = 3.0\n\
             [[light]]\nelevation_deg = 5.0\nazimuth_deg = 200.0\nangular_radius_deg = 1.0\nirradiance_scale = 0.1\n\
             [[atmosphere.constituent]]\nname = \"air\"\ndensity = { type = \"exponential\", scale_height_m = 8000.0 }\n\
             scattering = { type = \"rayleigh\" }\nphase = { type = \"rayleigh\" }\n",
            &[],
        )
        .unwrap();
        s.world
    }

    /// Light selection picks light `i` with its pmf and hands on a fresh uniform number: `i + u'`
    /// is distributed with density `pmf_i` on `[i, i + 1)`, for the uniform pmf and for one by
    /// estimated contribution (three unequal lights); the samples reject the uniform pmf in
    /// the second case.
    #[test]
    fn light_selection_passes_chi_square() {
        let w = three_lights();
        let pmf: Vec<f64> = (0..3).map(|i| w.light_pmf(i)).collect();
        assert!((pmf.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{pmf:?}");
        assert!(
            pmf.iter().all(|&p| p >= 0.1 / 3.0 - 1e-12) && (pmf[0] - pmf[2]).abs() > 0.1,
            "{pmf:?}"
        );
        // 0.9 w/Σw + 0.1/3 for the weights (3, 1, 0.2).
        let weighted = w.clone().with_light_weights(&[3.0, 1.0, 0.2]);
        for (i, want) in [
            0.676_190_476_190_476_2,
            0.247_619_047_619_047_6,
            0.076_190_476_190_476_2,
        ]
        .into_iter()
        .enumerate()
        {
            assert!(
                (weighted.light_pmf(i) - want).abs() < 1e-12,
                "{i}: {}",
                weighted.light_pmf(i)
            );
        }
        // Stratified u: the picks are the pmf to one part in 10⁶.
        let n = 1_000_000;
        let mut counts = [0usize; 3];
        for k in 0..n {
            counts[weighted.select_light((k as f64 + 0.5) / n as f64).0] += 1;
        }
        for i in 0..3 {
            assert!(
                (counts[i] as f64 - weighted.light_pmf(i) * n as f64).abs() <= 1.0,
                "{counts:?}"
            );
        }
        // One light: pmf exactly 1, u handed on unchanged, whatever the weights.
        let one = Scene::from_str(
            "one.toml",
            "[[atmosphere.constituent]]\nname = \"a\"\ndensity = { type = \"exponential\", scale_height_m = 8000.0 }\n",
            &[],
        )
        .unwrap()
        .world;
        for wt in [0.0, 5.0] {
            let o = one.clone().with_light_weights(&[wt]);
            assert_eq!(o.light_pmf(0), 1.0);
            for u in [0.0, 0.3, 1.0 - f64::EPSILON] {
                let (i, p, rest) = o.select_light(u);
                assert!(i == 0 && p == 1.0 && rest.to_bits() == u.to_bits());
            }
        }
        let weights = [vec![1.0; 3], vec![3.0, 1.0, 0.2]];
        let alpha = sidak_alpha(0.01, weights.len() + 1);
        for (k, wts) in weights.iter().enumerate() {
            let world = w.clone().with_light_weights(wts);
            let p: Vec<f64> = (0..3).map(|i| world.light_pmf(i)).collect();
            let mut st = Stream::new(5, k as u64, 2);
            let samples: Vec<[f64; 2]> = (0..100_000)
                .map(|_| {
                    let (i, pi, rest) = world.select_light(st.uniform());
                    assert!(pi == p[i] && (0.0..1.0).contains(&rest));
                    [i as f64 + rest, 0.5]
                })
                .collect();
            let chi2 = Chi2::line([0.0, 3.0], 31);
            chi2.assert_fits(&samples, |x, _| p[(x as usize).min(2)], alpha, &format!("{wts:?}"));
            if k == 1 {
                assert!(chi2.p_value(&samples, |_, _| 1.0 / 3.0) < 1e-6);
            }
        }
    }

    /// Next-event estimation's light and direction: `sample_light` gives light `i` with its
    /// pmf and a direction uniform in its cone. Binned as `(i + v, φ)` with
    /// `v = (1 − cos θ)/(1 − cos θ_i)` about light `i`'s centre (uniform in the cone's solid
    /// angle) — density `pmf_i / 2π` — for three lights of different sizes and pmfs.
    #[test]
    fn per_light_directions_pass_chi_square() {
        let world = three_lights().with_light_weights(&[3.0, 1.0, 0.2]);
        let frames: Vec<_> = world
            .lights()
            .iter()
            .map(|l| crate::math::frame::Frame::from_z(l.direction()))
            .collect();
        let mut st = Stream::new(9, 1, 4);
        let samples: Vec<[f64; 2]> = (0..150_000)
            .map(|_| {
                let (i, pmf, w) = world.sample_light(st.uniform2());
                let l = &world.lights()[i];
                assert!(l.contains(w) && pmf == world.light_pmf(i));
                let local = frames[i].to_local(w);
                let v = crate::math::float::one_minus_cos(local.z.clamp(-1.0, 1.0).acos())
                    / crate::math::float::one_minus_cos(l.angular_radius());
                [i as f64 + v.clamp(0.0, 1.0 - 1e-15), local.y.atan2(local.x)]
            })
            .collect();
        let p: Vec<f64> = (0..3).map(|i| world.light_pmf(i)).collect();
        let pi = std::f64::consts::PI;
        Chi2::new([0.0, 3.0], [-pi, pi], 30, 8).assert_fits(
            &samples,
            |x, _| p[(x as usize).min(2)] / (2.0 * pi),
            0.01,
            "three lights",
        );
    }
}
