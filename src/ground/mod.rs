//! The ground, behind one interface: [`Ground`]. Today's only variant is a sphere (the planet's
//! surface at `radius`) with a Lambertian albedo and a declared lowest terrain elevation, which
//! sets the radius of the shadow cylinder ([`Ground::min_radius`]): the shadow-aware sampler
//! needs a cylinder that contains the true shadow, so a terrain heightfield would report its
//! lowest point here and keep the rest of the renderer unchanged.

use crate::math::sphere::intersect_sphere_r_mu;
use crate::math::{DVec3, Ray};

/// A spherical ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereGround {
    /// Radius of the surface (m).
    pub radius: f64,
    /// Lowest terrain elevation relative to `radius` (m, ≤ 0).
    pub lowest_elevation: f64,
    /// Lambertian albedo (0…1).
    pub albedo: f64,
}

/// The ground of a world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ground {
    Sphere(SphereGround),
}

impl Ground {
    /// Distance to the first intersection of `ray` with the ground at `t ≥ 0`, if any.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<f64> {
        let (r0, mu0) = ray.origin_radius_mu();
        self.intersect_r_mu(r0, mu0)
    }

    /// [`Ground::intersect`] for a ray from radius `r0` with zenith cosine `mu0`.
    #[inline]
    pub fn intersect_r_mu(&self, r0: f64, mu0: f64) -> Option<f64> {
        match self {
            Ground::Sphere(g) => match intersect_sphere_r_mu(r0, mu0, g.radius) {
                Some((t0, _)) if t0 >= 0.0 => Some(t0),
                _ => None,
            },
        }
    }

    /// Whether the ground blocks `ray` ahead of its origin (the visibility of a light).
    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        match self {
            Ground::Sphere(g) => {
                matches!(crate::math::sphere::intersect_sphere(ray, g.radius), Some((t0, _)) if t0 > 0.0)
            }
        }
    }

    /// Whether a point at radius `r` is below the surface (inside the planet).
    #[inline]
    pub fn below(&self, r: f64) -> bool {
        match self {
            Ground::Sphere(g) => r < g.radius,
        }
    }

    /// The radius of a cylinder about any light direction that contains the planet's shadow:
    /// the lowest point of the terrain.
    #[inline]
    pub fn min_radius(&self) -> f64 {
        match self {
            Ground::Sphere(g) => g.radius + g.lowest_elevation,
        }
    }

    /// The lowest radius of the surface that paths meet, where the air begins: the sphere's
    /// radius (its declared lowest terrain only lowers the shadow cylinder's radius,
    /// [`Ground::min_radius`], so that the cylinder stays inside the true shadow; a heightfield
    /// would give its lowest point). Tables over altitude (the radiance guide's nodes) start
    /// here, so that none lies inside the planet. (For the sphere the same radius as
    /// [`Ground::exact_shadow_radius`], which answers another question.)
    #[inline]
    pub fn surface_radius(&self) -> f64 {
        match self {
            Ground::Sphere(g) => g.radius,
        }
    }

    /// The radius of the cylinder that is the planet's exact shadow under parallel light (for
    /// the deterministic reference, which integrates only the truly lit parts of a ray).
    #[inline]
    pub fn exact_shadow_radius(&self) -> f64 {
        match self {
            Ground::Sphere(g) => g.radius,
        }
    }

    /// Lambertian albedo.
    #[inline]
    pub fn albedo(&self) -> f64 {
        match self {
            Ground::Sphere(g) => g.albedo,
        }
    }

    /// The surface point under a hit position `p` (nudged outwards so that rays leaving it do
    /// not hit the surface again) and its outward unit normal.
    #[inline]
    pub fn surface_frame(&self, p: DVec3) -> (DVec3, DVec3) {
        match self {
            Ground::Sphere(g) => {
                let n = p.normalize();
                (n * g.radius * (1.0 + 1e-12), n)
            }
        }
    }
}
