//! `[planet]`: the ground sphere.

use super::check::{Range::*, check, check_rows};
use serde::{Deserialize, Serialize};

/// `[planet]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlanetSection {
    /// Radius of the ground sphere (m). Default: Earth's mean radius, 6,371 km.
    pub radius_m: f64,
    /// Lowest elevation of the terrain relative to `radius_m` (m, ≤ 0): the shadow cylinder's
    /// radius is `radius_m + lowest_elevation_m`. −8848 gives the conservative (Everest) cylinder.
    pub lowest_elevation_m: f64,
    /// Lambertian ground albedo (0…1) for multiple scattering. Default: 0.3 with
    /// `atmosphere.preset = "full"`, else 0 (a black ground, as in validation scenes).
    pub ground_albedo: Option<f64>,
}
impl Default for PlanetSection {
    fn default() -> Self {
        PlanetSection {
            ground_albedo: None,
            radius_m: 6_371_000.0,
            lowest_elevation_m: 0.0,
        }
    }
}

/// The smallest planet radius (m).
pub const MIN_PLANET_RADIUS_M: f64 = 1e3;
/// The largest planet radius (m).
pub const MAX_PLANET_RADIUS_M: f64 = 1e10;

impl PlanetSection {
    /// Range checks of `[planet]`.
    pub fn validate(&self) -> Result<(), String> {
        check_rows(&[(
            "planet.radius_m",
            Some(self.radius_m),
            Closed(MIN_PLANET_RADIUS_M, MAX_PLANET_RADIUS_M),
            "must be between 1000 m and 1e10 m (positions are f64 relative to the planet's centre)",
        )])?;
        check(
            self.lowest_elevation_m <= 0.0 && self.lowest_elevation_m > -self.radius_m,
            "planet.lowest_elevation_m",
            self.lowest_elevation_m,
            "must be ≤ 0 and above the planet centre",
        )?;
        check_rows(&[(
            "planet.ground_albedo",
            self.ground_albedo,
            Closed(0.0, 1.0),
            "must be between 0 and 1",
        )])
    }
}
