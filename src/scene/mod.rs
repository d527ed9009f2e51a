//! Scene files (TOML): the schema ([`schema`], one file per table), loading with `--set`
//! overrides ([`load`]), building the runtime [`Scene`] ([`build`]), typed edits ([`edit`]),
//! cache keys ([`keys`]) and reports ([`report`]).
//!
//! Every key is SI (metres, degrees for angles at the I/O edge). Unknown keys are rejected;
//! every range error names the file, the dotted key, the value and what is allowed.

mod build;
mod edit;
mod keys;
mod load;
mod overrides;
pub mod preset;
mod report;
pub mod schema;

pub use build::GUIDE_WAVELENGTHS_NM;
pub use keys::guide_key;
pub use load::MAX_SCENE_FILE_BYTES;
pub use overrides::apply_override;
pub use schema::*;

use crate::astro::SunPosition;
use crate::camera::Camera;
use crate::film::Film;
use crate::integrator::Integrator;
use crate::light::Light;
use crate::math::DVec3;
use crate::world::World;
use std::fmt;

/// A scene error: one line naming where it happened and what is allowed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError(pub String);

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for SceneError {}

/// The built-in default scene: the paper's Fig. 1 setting (`scenes/fig1.toml`).
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/fig1.toml");
/// The name under which the built-in scene is reported.
pub const DEFAULT_SCENE_NAME: &str = "<built-in fig1>";

/// The render settings that are not part of the world, the camera or the integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    pub spp: u32,
    pub seed: u64,
    /// Render this one wavelength (nm) instead of the visible spectrum.
    pub wavelength_nm: Option<f64>,
    /// PNG exposure offset (EV).
    pub exposure_ev: f64,
    /// Where the pixel samples draw their random numbers.
    pub pixel_sampler: crate::sampling::PixelSampler,
}

/// A scene ready to render: the runtime objects built from a scene file. Everything below
/// `scene` (integrators, camera, film, render loop, probe, studies) sees these, never the
/// file's schema, which stays private here (for metadata and rebuilding with other settings).
#[derive(Clone, Debug)]
pub struct Scene {
    /// Where it came from (file path or the built-in name), for messages and metadata.
    pub source: String,
    pub world: World,
    pub camera: Camera,
    pub integrator: Integrator,
    pub render: RenderSettings,
    /// The Sun's position from `time.utc` and `[site]`, when given.
    sun: Option<SunPosition>,
    /// The star's azimuth (degrees, from +x towards +y; the compass azimuth with `time.utc`).
    star_azimuth_deg: f64,
    /// The deprecation warnings of the old key names the scene was given with.
    deprecated: Vec<String>,
    /// The scene as parsed (after overrides).
    file: SceneFile,
}

impl Scene {
    /// An empty film for this scene: its size, wavelengths and (for multiple scattering) layers.
    pub fn film(&self) -> Film {
        Film::new(self.camera.width, self.camera.height)
            .with_wavelength(self.render.wavelength_nm)
            .with_layers(self.integrator.has_layers())
    }

    /// The scene's `[night]` table, if it has one.
    pub fn file_night(&self) -> Option<&NightSection> {
        self.file.night.as_ref()
    }

    /// The top of the atmosphere above the datum (m).
    pub fn top_altitude_m(&self) -> f64 {
        self.file.top_altitude_m()
    }

    /// The Sun's position computed from `time.utc` and `[site]` (`None` without `[time]`).
    pub fn sun_position(&self) -> Option<SunPosition> {
        self.sun
    }

    /// The first light (`[star]`), for reports and the reference.
    pub fn star(&self) -> &Light {
        &self.world.lights()[0]
    }

    /// The first light's elevation above the camera's horizon (degrees).
    pub fn star_elevation_deg(&self) -> f64 {
        elevation_azimuth_deg(self.star().direction()).0
    }

    /// The first light's azimuth (degrees, absolute; 0 at the zenith or nadir).
    pub fn star_azimuth_deg(&self) -> f64 {
        elevation_azimuth_deg(self.star().direction()).1
    }

    /// Camera position: on the `+z` axis at the camera altitude.
    pub fn camera_position(&self) -> DVec3 {
        self.camera.position
    }

    /// Unit view direction at `elevation_deg` above the camera's horizon and `azimuth_deg`
    /// relative to the star's azimuth (0 = towards the star).
    pub fn view_direction(&self, elevation_deg: f64, azimuth_deg: f64) -> DVec3 {
        crate::light::star::direction_from_elevation_azimuth(elevation_deg, self.star_azimuth_deg + azimuth_deg)
    }
}

/// Elevation above the camera's horizon and azimuth (from `+x` towards `+y`; 0 at the zenith
/// or nadir) of a unit direction, in degrees.
fn elevation_azimuth_deg(d: DVec3) -> (f64, f64) {
    let az = if d.x.hypot(d.y) < 1e-12 {
        0.0
    } else {
        d.y.atan2(d.x).to_degrees()
    };
    (d.z.clamp(-1.0, 1.0).asin().to_degrees(), az)
}

#[cfg(test)]
mod tests;
