//! A ray `o + t d` in planet-centred coordinates (metres), with `d` a unit vector.

use glam::DVec3;

/// A ray with origin relative to the planet centre (m) and a unit direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: DVec3,
    pub dir: DVec3,
}

impl Ray {
    /// Builds a ray; `dir` must be normalised (checked in debug builds).
    pub fn new(origin: DVec3, dir: DVec3) -> Self {
        debug_assert!(origin.is_finite(), "ray origin not finite: {origin:?}");
        debug_assert!(
            (dir.length_squared() - 1.0).abs() < 1e-9,
            "ray direction not normalised: {dir:?}"
        );
        Ray { origin, dir }
    }

    /// The point at distance `t` (m).
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + t * self.dir
    }

    /// Radius and zenith cosine at the origin.
    #[inline]
    pub fn origin_radius_mu(&self) -> (f64, f64) {
        let r = self.origin.length();
        if r == 0.0 {
            return (0.0, 1.0);
        }
        (r, (self.origin.dot(self.dir) / r).clamp(-1.0, 1.0))
    }
}

/// Radius (distance to the planet centre) and zenith cosine `mu = d·x/|x|` at distance `t`
/// along a ray whose origin has radius `r0` and zenith cosine `mu0`, computed without forming
/// the point (so small steps near a large radius keep their precision). At the centre itself
/// the zenith cosine is taken as 1.
#[inline]
pub fn radius_mu(r0: f64, mu0: f64, t: f64) -> (f64, f64) {
    let r = (r0 * r0 + t * (2.0 * r0 * mu0 + t)).max(0.0).sqrt();
    if r == 0.0 {
        return (0.0, 1.0);
    }
    (r, ((r0 * mu0 + t) / r).clamp(-1.0, 1.0))
}
