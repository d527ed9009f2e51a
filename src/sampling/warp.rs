//! Warps from uniform numbers to directions, each as a triple sample / pdf / invert.
//!
//! Directions are unit `DVec3`; pdfs are with respect to solid angle (sr⁻¹).

use crate::math::float::{one_minus_cos, safe_sqrt};
use crate::math::frame::Frame;
use glam::DVec3;
use std::f64::consts::PI;

/// Direction with cosine `mu` to `axis` and azimuth `phi` about it.
#[inline]
pub fn direction_about(axis: DVec3, mu: f64, phi: f64) -> DVec3 {
    let s = safe_sqrt((1.0 - mu) * (1.0 + mu));
    let (sp, cp) = phi.sin_cos();
    Frame::from_z(axis).to_world(DVec3::new(s * cp, s * sp, mu))
}

/// Cosine-weighted direction on the hemisphere about +z (Malley's method): a uniform point
/// on the unit disk, `r = √u0`, `φ = 2π u1`, lifted to the hemisphere.
pub fn sample_cosine_hemisphere(u: [f64; 2]) -> DVec3 {
    let r = u[0].sqrt();
    let phi = 2.0 * PI * u[1];
    DVec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u[0]).max(0.0).sqrt())
}

/// pdf w.r.t. solid angle of [`sample_cosine_hemisphere`] at a direction with cosine `cos_theta`
/// to +z: `cos θ / π` above the horizon, 0 below.
pub fn cosine_hemisphere_pdf(cos_theta: f64) -> f64 {
    if cos_theta > 0.0 { cos_theta / PI } else { 0.0 }
}

/// Inverse of [`sample_cosine_hemisphere`]: the `u` that maps to the unit direction `w`
/// (`u0 = sin²θ`, `u1 = φ/2π` in `[0, 1)`).
pub fn invert_cosine_hemisphere(w: DVec3) -> [f64; 2] {
    let mut phi = w.y.atan2(w.x);
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    [(w.x * w.x + w.y * w.y).min(1.0), phi / (2.0 * PI)]
}

/// A cone of directions about a unit axis with half-angle `theta_max`, with
/// `1 - cos(theta_max)` stored as `2 sin²(theta_max/2)` so that cones of a few milliradians keep
/// full precision.
#[derive(Clone, Copy, Debug)]
pub struct Cone {
    pub frame: Frame,
    pub theta_max: f64,
    /// `1 - cos(theta_max)`.
    pub one_minus_cos_max: f64,
}

impl Cone {
    /// Cone about `axis` (normalised) with half-angle `theta_max` in `(0, π]` radians.
    pub fn new(axis: DVec3, theta_max: f64) -> Self {
        debug_assert!(theta_max > 0.0 && theta_max <= PI);
        Cone {
            frame: Frame::from_z(axis),
            theta_max,
            one_minus_cos_max: one_minus_cos(theta_max),
        }
    }

    /// Uniform direction inside the cone: `1 - cos θ = u0 (1 - cos θmax)`.
    pub fn sample_uniform_cone(&self, u: [f64; 2]) -> DVec3 {
        // With v = 1 - cos θ, sin θ = sqrt(v (2 - v)) avoids forming 1 - cos² for tiny v.
        let v = u[0] * self.one_minus_cos_max;
        let sin_t = safe_sqrt(v * (2.0 - v));
        let (sp, cp) = (2.0 * PI * u[1]).sin_cos();
        self.frame
            .to_world(DVec3::new(sin_t * cp, sin_t * sp, 1.0 - v))
            .normalize()
    }

    /// pdf w.r.t. solid angle: `1 / (2π (1 - cos θmax))` inside the cone, 0 outside.
    pub fn uniform_cone_pdf(&self, w: DVec3) -> f64 {
        if self.contains(w) {
            1.0 / (2.0 * PI * self.one_minus_cos_max)
        } else {
            0.0
        }
    }

    /// Whether a unit direction lies inside the cone.
    pub fn contains(&self, w: DVec3) -> bool {
        // 1 - cos θ = |w - axis|²/2, exact for small angles.
        0.5 * (w - self.frame.z).length_squared() <= self.one_minus_cos_max
    }

    /// Inverse of [`Cone::sample_uniform_cone`]: the `u` that maps to `w`.
    pub fn invert_uniform_cone(&self, w: DVec3) -> [f64; 2] {
        let v = 0.5 * (w - self.frame.z).length_squared();
        let l = self.frame.to_local(w);
        let mut phi = l.y.atan2(l.x);
        if phi < 0.0 {
            phi += 2.0 * PI;
        }
        [v / self.one_minus_cos_max, phi / (2.0 * PI)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Stream;
    use crate::testing::{Chi2, sidak_alpha};

    #[test]
    fn cone_round_trips_at_sun_size() {
        let cone = Cone::new(DVec3::new(0.3, -0.2, 0.9).normalize(), 4.65e-3);
        for (a, b) in [(0.1, 0.2), (0.5, 0.7), (0.99, 0.01), (1e-6, 0.5)] {
            let w = cone.sample_uniform_cone([a, b]);
            assert!((w.length() - 1.0).abs() < 1e-14);
            assert!(cone.contains(w));
            let u = cone.invert_uniform_cone(w);
            assert!((u[0] - a).abs() < 1e-6 && (u[1] - b).abs() < 1e-9, "{u:?} vs {a} {b}");
        }
    }

    /// Chi-square of the cone sampler at the Sun's size and at a wide cone, binned in the
    /// cone's own (1 - cos θ, φ) coordinates recovered from the returned world direction.
    #[test]
    fn cone_sampler_passes_chi_square() {
        let alpha = sidak_alpha(0.01, 2);
        for (i, theta) in [4.65e-3, 0.8].into_iter().enumerate() {
            let cone = Cone::new(DVec3::new(-0.5, 0.1, 0.2).normalize(), theta);
            let mut s = Stream::new(11, i as u64, 5);
            let pdf = cone.uniform_cone_pdf(cone.frame.z);
            let samples: Vec<[f64; 2]> = (0..200_000)
                .map(|_| {
                    let w = cone.sample_uniform_cone(s.uniform2());
                    let v = 0.5 * (w - cone.frame.z).length_squared();
                    let l = cone.frame.to_local(w);
                    [v, l.y.atan2(l.x)]
                })
                .collect();
            // Density over (v, φ) is pdf (dω = dv dφ).
            let chi = Chi2::new([0.0, cone.one_minus_cos_max], [-PI, PI], 15, 21);
            chi.assert_fits(&samples, |_, _| pdf, alpha, "sun cone");
            // Normalisation: pdf · solid angle = 1.
            assert!((pdf * 2.0 * PI * cone.one_minus_cos_max - 1.0).abs() < 1e-12);
        }
    }

    /// The ground bounce's cosine sampler against `cos θ / π` on the hemisphere, binned in
    /// `(cos θ, φ)` (where the density is `cos θ / π` per unit `cos θ` and `φ`).
    #[test]
    fn cosine_hemisphere_passes_chi_square() {
        let mut s = Stream::new(3, 1, 4);
        let samples: Vec<[f64; 2]> = (0..200_000)
            .map(|_| {
                let d = sample_cosine_hemisphere(s.uniform2());
                assert!((d.length() - 1.0).abs() < 1e-12 && d.z >= 0.0, "{d:?}");
                [d.z, d.y.atan2(d.x)]
            })
            .collect();
        Chi2::new([0.0, 1.0], [-PI, PI], 21, 11).assert_fits(&samples, |c, _| c / PI, 0.01, "cosine hemisphere");
        // The helper would see a uniform hemisphere instead.
        let uniform: Vec<[f64; 2]> = (0..200_000)
            .map(|_| {
                let u = s.uniform2();
                [u[0], PI * (2.0 * u[1] - 1.0)]
            })
            .collect();
        assert!(Chi2::new([0.0, 1.0], [-PI, PI], 21, 11).p_value(&uniform, |c, _| c / PI) < 1e-6);
    }

    /// `invert_cosine_hemisphere(sample_cosine_hemisphere(u)) ≈ u`, and the pdf integrates to 1
    /// over the hemisphere (midpoint rule in `cos θ`, the density times `2π`).
    #[test]
    fn cosine_hemisphere_round_trips_and_integrates_to_one() {
        for u in [[0.1, 0.2], [0.5, 0.7], [0.99, 0.01], [1e-6, 0.5], [0.3, 0.999]] {
            let w = sample_cosine_hemisphere(u);
            assert!((w.length() - 1.0).abs() < 1e-12);
            let back = invert_cosine_hemisphere(w);
            assert!(
                (back[0] - u[0]).abs() < 1e-9 && (back[1] - u[1]).abs() < 1e-9,
                "{back:?} vs {u:?}"
            );
        }
        let n = 10_000;
        let integral: f64 = (0..n)
            .map(|i| cosine_hemisphere_pdf((i as f64 + 0.5) / n as f64) * 2.0 * PI / n as f64)
            .sum();
        assert!((integral - 1.0).abs() < 1e-6, "{integral}");
        assert_eq!(cosine_hemisphere_pdf(-0.3), 0.0);
    }
}
