//! Scene files (TOML): parsing, `--set` overrides, validation, and the runtime [`Scene`].
//!
//! Every key is SI (metres, degrees for angles at the I/O edge). Unknown keys are rejected;
//! every range error names the file, the dotted key, the value and what is allowed.

mod file;
mod overrides;
pub mod preset;

pub use file::*;
pub use overrides::apply_override;

use crate::atmosphere::{Atmosphere, Constituent};
use crate::distance::DistanceSamplerKind;
use crate::integrator::HeroMis;
use crate::light::Star;
use std::fmt;
use std::path::Path;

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

/// A scene ready to render.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Where it came from (file path or the built-in name), for messages and metadata.
    pub source: String,
    /// The scene as parsed (after overrides), for metadata and re-serialisation.
    pub file: SceneFile,
    pub atmosphere: Atmosphere,
    pub star: Star,
    /// Radius of the shadow cylinder (m): the planet radius plus its lowest elevation.
    pub shadow_radius: f64,
    pub sampler: DistanceSamplerKind,
    pub mis: HeroMis,
}

impl Scene {
    /// Loads a scene file (or the built-in default when `path` is `None`) and applies
    /// `key=value` overrides.
    pub fn load(path: Option<&Path>, overrides: &[String]) -> Result<Scene, SceneError> {
        let (source, text) = match path {
            None => (DEFAULT_SCENE_NAME.to_string(), DEFAULT_SCENE.to_string()),
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .map_err(|e| SceneError(format!("{}: cannot read the scene file: {e}", p.display())))?;
                (p.display().to_string(), text)
            }
        };
        Scene::from_str(&source, &text, overrides)
    }

    /// Parses scene text; `source` names it in messages.
    pub fn from_str(source: &str, text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
        let mut value: toml::Table =
            toml::from_str(text).map_err(|e| SceneError(format!("{source}: {}", one_line(&e.to_string()))))?;
        for o in overrides {
            apply_override(&mut value, o).map_err(|e| SceneError(format!("{source}: --set {o}: {e}")))?;
        }
        let file: SceneFile = toml::Value::Table(value)
            .try_into()
            .map_err(|e: toml::de::Error| SceneError(format!("{source}: {}", one_line(&e.to_string()))))?;
        Scene::build(source, file)
    }

    /// Validates a parsed scene and builds the runtime objects.
    pub fn build(source: &str, file: SceneFile) -> Result<Scene, SceneError> {
        file.validate().map_err(|e| SceneError(format!("{source}: {e}")))?;
        let r = file.planet.radius_m;
        let mut constituents = match file.atmosphere.preset {
            Some(Preset::Full) => preset::full_constituents(&file.atmosphere),
            None => Vec::new(),
        };
        constituents.extend(file.atmosphere.constituent.iter().map(|c| Constituent {
            name: c.name.clone(),
            profile: c.density,
            scattering: c.scattering,
            absorption: c.absorption,
            phase: c.phase,
        }));
        let atmosphere = Atmosphere {
            planet_radius: r,
            top_radius: r + file.top_altitude_m(),
            constituents,
        };
        atmosphere
            .validate()
            .map_err(|e| SceneError(format!("{source}: atmosphere: {e}")))?;
        let star = Star::new(
            file.star.elevation_deg,
            file.star.azimuth_deg,
            file.star.angular_radius_deg.to_radians(),
            file.star.irradiance,
        );
        Ok(Scene {
            source: source.to_string(),
            shadow_radius: r + file.planet.lowest_elevation_m,
            sampler: file.render.sampler,
            mis: file.render.mis,
            atmosphere,
            star,
            file,
        })
    }

    /// Camera position: on the `+z` axis at the camera altitude.
    pub fn camera_position(&self) -> crate::math::DVec3 {
        crate::math::DVec3::new(0.0, 0.0, self.atmosphere.planet_radius + self.file.camera.altitude_m)
    }

    /// Unit view direction at `elevation_deg` above the camera's horizon and `azimuth_deg`
    /// relative to the star's azimuth (0 = towards the star).
    pub fn view_direction(&self, elevation_deg: f64, azimuth_deg: f64) -> crate::math::DVec3 {
        crate::light::star::direction_from_elevation_azimuth(elevation_deg, self.file.star.azimuth_deg + azimuth_deg)
    }
}

/// toml's messages span several lines (with a source excerpt); keep the essential line(s).
fn one_line(msg: &str) -> String {
    msg.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('|') && !l.chars().all(|c| c == '^' || c == ' '))
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests;
