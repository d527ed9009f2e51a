//! A distant star: a uniform disk of angular radius `θs` in a fixed direction, delivering the
//! spectral irradiance `E(λ)` (W m⁻² nm⁻¹) at the top of the atmosphere on a surface facing it.
//! Its radiance is `E / Ω` with `Ω = 2π(1 − cos θs)`, so next-event estimation that samples
//! the cone uniformly returns `E(λ)·f/…` without ever forming the (huge) radiance.
//!
//! Directions are in the planet frame whose `+z` is the local zenith at the camera; elevation
//! is measured from the horizontal plane there, azimuth from `+x` towards `+y`.

use crate::math::float::one_minus_cos;
use crate::sampling::warp::Cone;
use crate::spectral::table::solar_irradiance;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The Sun's angular radius: 695,700 km / 1 au = 4.65 mrad (formulas.md §6).
pub const SUN_ANGULAR_RADIUS_RAD: f64 = 4.65e-3;

/// Spectral irradiance of the star at the top of the atmosphere.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Irradiance {
    /// ASTM G173-03 extraterrestrial spectrum (W m⁻² nm⁻¹).
    Solar,
    /// 1 W m⁻² nm⁻¹ at every wavelength (for validation: radiance per unit irradiance, sr⁻¹).
    Unit,
}

impl Irradiance {
    /// Irradiance (W m⁻² nm⁻¹) at `lambda_nm`.
    pub fn eval(&self, lambda_nm: f64) -> f64 {
        match self {
            Irradiance::Solar => solar_irradiance(lambda_nm),
            Irradiance::Unit => 1.0,
        }
    }
}

/// A star: direction, disk size and spectrum.
#[derive(Clone, Copy, Debug)]
pub struct Star {
    /// Unit direction to the centre of the disk.
    pub dir: DVec3,
    /// Angular radius (rad), > 0.
    pub angular_radius: f64,
    pub irradiance: Irradiance,
    /// `E(λ) = irradiance(λ) · scale · max(0, 1 + slope_per_nm (λ − pivot_nm))`: a star is
    /// `(1, 0, ·)`; the Moon is the Sun's spectrum dimmed by its phase law and reddened by its
    /// reflectance (the Moon module of `astro`).
    pub scale: f64,
    pub slope_per_nm: f64,
    pub pivot_nm: f64,
    cone: Cone,
}

impl Star {
    /// A star from elevation and azimuth (degrees) and its angular radius (radians).
    pub fn new(elevation_deg: f64, azimuth_deg: f64, angular_radius: f64, irradiance: Irradiance) -> Self {
        let dir = direction_from_elevation_azimuth(elevation_deg, azimuth_deg);
        Star {
            dir,
            angular_radius,
            irradiance,
            scale: 1.0,
            slope_per_nm: 0.0,
            pivot_nm: 550.0,
            cone: Cone::new(dir, angular_radius),
        }
    }

    /// The same disk with its spectrum scaled by `scale · max(0, 1 + slope_per_nm (λ − pivot_nm))`.
    pub fn with_spectrum_factors(self, scale: f64, slope_per_nm: f64, pivot_nm: f64) -> Self {
        debug_assert!(scale >= 0.0 && scale.is_finite() && slope_per_nm.is_finite() && pivot_nm.is_finite());
        Star {
            scale,
            slope_per_nm,
            pivot_nm,
            ..self
        }
    }

    /// Spectral irradiance (W m⁻² nm⁻¹) at the top of the atmosphere on a surface facing it.
    #[inline]
    pub fn irradiance_at(&self, lambda_nm: f64) -> f64 {
        self.irradiance.eval(lambda_nm) * self.scale * (1.0 + self.slope_per_nm * (lambda_nm - self.pivot_nm)).max(0.0)
    }

    /// Solid angle of the disk (sr), `2π·2 sin²(θs/2)`.
    pub fn solid_angle(&self) -> f64 {
        2.0 * PI * one_minus_cos(self.angular_radius)
    }

    /// A direction uniformly inside the disk's cone (`pdf` = 1/Ω w.r.t. solid angle).
    #[inline]
    pub fn sample_direction(&self, u: [f64; 2]) -> DVec3 {
        self.cone.sample_uniform_cone(u)
    }

    /// pdf w.r.t. solid angle of [`Star::sample_direction`] (0 outside the disk).
    #[inline]
    pub fn direction_pdf(&self, w: DVec3) -> f64 {
        self.cone.uniform_cone_pdf(w)
    }

    /// Whether direction `w` sees the disk.
    #[inline]
    pub fn contains(&self, w: DVec3) -> bool {
        self.cone.contains(w)
    }
}

/// Unit vector at `elevation_deg` above the `xy` plane and `azimuth_deg` from `+x` towards `+y`.
pub fn direction_from_elevation_azimuth(elevation_deg: f64, azimuth_deg: f64) -> DVec3 {
    let (se, ce) = elevation_deg.to_radians().sin_cos();
    let (sa, ca) = azimuth_deg.to_radians().sin_cos();
    DVec3::new(ce * ca, ce * sa, se)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_and_disk() {
        let s = Star::new(-5.711, 0.0, SUN_ANGULAR_RADIUS_RAD, Irradiance::Unit);
        assert!((s.dir.z - (-5.711f64).to_radians().sin()).abs() < 1e-15);
        assert!(s.dir.y.abs() < 1e-15 && s.dir.x > 0.0);
        // Ω = π θ² to leading order: 6.793e-5 sr for the Sun.
        let omega = s.solid_angle();
        assert!((omega / (PI * 4.65e-3f64.powi(2)) - 1.0).abs() < 1e-5, "{omega}");
        let w = s.sample_direction([0.3, 0.8]);
        assert!(s.contains(w) && s.direction_pdf(w) > 0.0);
        assert!((s.direction_pdf(w) * omega - 1.0).abs() < 1e-12);
        assert_eq!(s.direction_pdf(-s.dir), 0.0);
    }
}
