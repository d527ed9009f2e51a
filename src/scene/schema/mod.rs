//! The scene file's schema, one file per TOML table with its `validate()` beside it. Units:
//! metres, degrees, nanometres. Defaults are the paper's simple model on Earth (see
//! `scenes/fig1.toml` for a documented example).

mod atmosphere;
mod camera;
pub(crate) mod check;
mod place;
mod planet;
pub mod renamed;
mod render;
mod star;

pub use atmosphere::*;
pub use camera::*;
pub use place::*;
pub use planet::*;
pub use render::*;
pub use star::*;

use serde::{Deserialize, Serialize};

/// A whole scene file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    #[serde(default)]
    pub planet: PlanetSection,
    #[serde(default)]
    pub star: StarSection,
    pub atmosphere: AtmosphereSection,
    #[serde(default)]
    pub camera: CameraSection,
    #[serde(default)]
    pub render: RenderSection,
    /// `[time]`: with `[site]`, places the star from the date and time (see `crate::astro`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<TimeSection>,
    /// `[site]`: the observer on the Earth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub site: Option<SiteSection>,
    /// `[[light]]`: more lights after `[star]` (which stays the first): stars or the Moon.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub light: Vec<LightSection>,
    /// `[night]`: the night sky's own light (airglow, starlight and zodiacal light).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub night: Option<NightSection>,
}

impl SceneFile {
    /// The top of the atmosphere (m), with the preset's default.
    pub fn top_altitude_m(&self) -> f64 {
        self.atmosphere.top_altitude_m.unwrap_or(match self.atmosphere.preset {
            Some(Preset::Full) => 2_000_000.0,
            None => 100_000.0,
        })
    }

    /// The ground albedo, with the preset's default.
    pub fn ground_albedo(&self) -> f64 {
        self.planet
            .ground_albedo
            .unwrap_or(if self.atmosphere.preset.is_some() { 0.3 } else { 0.0 })
    }

    /// Range checks of every key, NaN and infinities rejected everywhere; the message names
    /// the key, its value and what is allowed. Each table checks its own keys; the checks
    /// across tables (`time.utc` against `[star]`, the top of the atmosphere for the
    /// constituents) are made here.
    pub fn validate(&self) -> Result<(), String> {
        self.planet.validate()?;
        self.star.validate()?;
        self.sun_site()?;
        self.atmosphere.validate(self.top_altitude_m())?;
        validate_lights(&self.light, self.time.is_some(), self.night.as_ref())?;
        self.camera.validate()?;
        self.render.validate()
    }
}
