//! Photometry reports of a scene for front ends: the preconditions of photometry
//! ([`check_photometric`]), and `probe --photometry` / `--illuminance` as serialisable values
//! ([`probe_photometry`]).

use super::estimate::{Budget, Illuminance, Measure, SkyPhotometry, horizontal_illuminance, sky_along};
use super::{chromaticity, correlated_colour_temperature, hex_colour};
use crate::scene::Scene;
use serde::Serialize;

/// Why a scene's figures are not absolute photometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NotPhotometric {
    /// `render.wavelength_nm` is set: one wavelength, not the visible spectrum.
    Monochromatic,
    /// `star.irradiance = "unit"`: per unit irradiance, not lux or cd/m².
    UnitIrradiance,
}

impl NotPhotometric {
    /// What is wrong, naming the key.
    pub fn explain(&self) -> &'static str {
        match self {
            NotPhotometric::Monochromatic => "render.wavelength_nm is set: photometry needs the visible spectrum",
            NotPhotometric::UnitIrradiance => {
                "star.irradiance = \"unit\": lux, cd/m² and the twilight light levels need the solar spectrum \
                 (star.irradiance = \"solar\")"
            }
        }
    }
}

/// Whether the scene gives absolute photometry: the visible spectrum (checked first) and the
/// solar spectrum.
pub fn check_photometric(scene: &Scene) -> Result<(), NotPhotometric> {
    if scene.render.wavelength_nm.is_some() {
        return Err(NotPhotometric::Monochromatic);
    }
    if scene.star().irradiance_kind() == crate::light::Irradiance::Unit {
        return Err(NotPhotometric::UnitIrradiance);
    }
    Ok(())
}

/// An illuminance with its standard error (lux).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Lux {
    pub lux: f64,
    pub stderr: f64,
}

impl From<Measure> for Lux {
    fn from(m: Measure) -> Lux {
        Lux {
            lux: m.mean,
            stderr: m.stderr,
        }
    }
}

/// The horizontal illuminance at the camera, split into the lights' disks and the sky.
#[derive(Clone, Debug, Serialize)]
pub struct IlluminanceReport {
    pub horizontal_illuminance: Lux,
    pub from_light_disk: Lux,
    pub from_sky: Lux,
    pub multiply_scattered_share_of_sky: Option<Measure>,
    #[serde(skip)]
    pub estimate: Illuminance,
}

impl IlluminanceReport {
    pub fn new(e: Illuminance) -> IlluminanceReport {
        IlluminanceReport {
            horizontal_illuminance: e.total().into(),
            from_light_disk: e.direct().into(),
            from_sky: e.sky().into(),
            multiply_scattered_share_of_sky: e.multiple_share(),
            estimate: e,
        }
    }
}

/// The photometry of one line of sight.
#[derive(Clone, Debug, Serialize)]
pub struct LineReport {
    pub elevation_deg: f64,
    pub azimuth_deg: f64,
    pub luminance_cd_m2: Measure,
    pub v_mag_arcsec2: Option<Measure>,
    pub v_mean_radiance: Measure,
    pub chromaticity_xy: Option<(f64, f64)>,
    pub cct_k: Option<f64>,
    pub duv: Option<f64>,
    pub colour: String,
    pub multiply_scattered_share: Option<Measure>,
}

impl LineReport {
    pub fn new(p: &SkyPhotometry, elevation_deg: f64, azimuth_deg: f64) -> LineReport {
        let xyz = p.xyz();
        let cct = correlated_colour_temperature(xyz);
        LineReport {
            elevation_deg,
            azimuth_deg,
            luminance_cd_m2: p.luminance(),
            v_mag_arcsec2: p.v_magnitude(),
            v_mean_radiance: p.v_mean(),
            chromaticity_xy: chromaticity(xyz),
            cct_k: cct.map(|c| c.0),
            duv: cct.map(|c| c.1),
            colour: hex_colour(xyz),
            multiply_scattered_share: p.multiple_share(),
        }
    }
}

/// `probe --photometry` and/or `--illuminance`: what was measured, flattened into one object.
#[derive(Clone, Debug, Serialize)]
pub struct PhotometryReport {
    pub scene: String,
    #[serde(flatten)]
    pub illuminance: Option<IlluminanceReport>,
    #[serde(flatten)]
    pub line: Option<LineReport>,
    pub samples: u64,
    pub seconds: f64,
}

/// What to measure in [`probe_photometry`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhotometryProbe {
    /// The horizontal illuminance at the camera.
    pub illuminance: bool,
    /// The line of sight at this elevation and azimuth from the star (degrees).
    pub line: Option<(f64, f64)>,
    pub samples: u64,
}

/// Measures what `what` asks, each figure with `samples` samples.
pub fn probe_photometry(scene: &Scene, what: &PhotometryProbe) -> PhotometryReport {
    let budget = Budget::fixed(what.samples);
    let start = std::time::Instant::now();
    let illuminance = what
        .illuminance
        .then(|| IlluminanceReport::new(horizontal_illuminance(scene, budget)));
    let line = what.line.map(|(el, az)| {
        let p = sky_along(scene, scene.view_direction(el, az), 0, budget);
        LineReport::new(&p, el, az)
    });
    PhotometryReport {
        scene: scene.source.clone(),
        illuminance,
        line,
        samples: what.samples,
        seconds: start.elapsed().as_secs_f64(),
    }
}
