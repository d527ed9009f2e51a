//! Cache keys from typed values: what the radiance guide's table and the deterministic
//! reference depend on, and nothing else.

use super::Scene;
use super::schema::*;
use crate::integrator::IntegratorKind;
use crate::light::Light;
use crate::world::World;
use serde::Serialize;

/// What a radiance guide's table depends on in `world`: the atmosphere, the ground, the night
/// sky's background and each light's disk and spectrum — not the lights' directions (the
/// table is built about each light's axis), the camera or the render settings (those the
/// guide reads are compared on their own, see [`crate::guide::LazyGuide`]).
pub fn guide_key(world: &World) -> String {
    let atm = &world.atmosphere;
    let lights: Vec<_> = world
        .lights()
        .iter()
        .map(|l| match l {
            Light::DistantDisk(s) => (s.angular_radius, s.irradiance, s.scale, s.slope_per_nm, s.pivot_nm),
        })
        .collect();
    format!(
        "planet {:?}, top {:?}, constituents {:?}, ground {:?}, background {:?}, lights {lights:?}",
        atm.planet_radius, atm.top_radius, atm.constituents, world.ground, world.background
    )
}

/// What the deterministic reference of a scene depends on: its physical content, the camera,
/// and the integrator's kind, depth and wavelength. The estimator, the distance technique, the
/// sampling (`spp`, seed, `[render.guide]`, `[render.experimental]`) and the exposure are left
/// out by construction.
#[derive(Serialize)]
struct ReferenceKey<'a> {
    planet: &'a PlanetSection,
    star: &'a StarSection,
    atmosphere: &'a AtmosphereSection,
    camera: &'a CameraSection,
    integrator: IntegratorKind,
    max_depth: u32,
    wavelength_nm: Option<f64>,
    time: Option<&'a TimeSection>,
    site: Option<&'a SiteSection>,
    night: Option<&'a NightSection>,
    light: &'a [LightSection],
}

impl Scene {
    /// A key for the physical content of the scene (see `ReferenceKey`), for caching
    /// references.
    pub fn reference_key(&self) -> String {
        let f = &self.file;
        let key = ReferenceKey {
            planet: &f.planet,
            star: &f.star,
            atmosphere: &f.atmosphere,
            camera: &f.camera,
            integrator: f.render.integrator,
            max_depth: f.render.max_depth,
            wavelength_nm: f.render.wavelength_nm,
            time: f.time.as_ref(),
            site: f.site.as_ref(),
            night: f.night.as_ref(),
            light: &f.light,
        };
        toml::to_string(&key).unwrap_or_default()
    }
}
