//! `[star]`, `[[light]]` and `[night]`: the lights and the night sky's own light.

use super::check::{Range::*, check, check_rows};
use crate::light::{Irradiance, SUN_ANGULAR_RADIUS_RAD};
use serde::{Deserialize, Serialize};

/// `[star]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StarSection {
    /// Elevation of the star's centre above the camera's horizon (degrees, −90 … 90).
    /// Default −5.711; refused together with `time.utc`, which computes it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elevation_deg: Option<f64>,
    /// Azimuth of the star (degrees, from +x towards +y). Default 0; refused together with
    /// `time.utc` (which makes it the Sun's compass azimuth).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub azimuth_deg: Option<f64>,
    /// Angular radius of the disk (degrees, 0 < r ≤ 10). Default: the Sun, 4.65 mrad.
    pub angular_radius_deg: f64,
    /// `"solar"` (ASTM G173) or `"unit"` (1 W m⁻² nm⁻¹).
    pub irradiance: Irradiance,
}
impl Default for StarSection {
    fn default() -> Self {
        StarSection {
            elevation_deg: None,
            azimuth_deg: None,
            angular_radius_deg: SUN_ANGULAR_RADIUS_RAD.to_degrees(),
            irradiance: Irradiance::Solar,
        }
    }
}

/// The star's elevation without `star.elevation_deg` or `time.utc` (degrees).
pub const DEFAULT_STAR_ELEVATION_DEG: f64 = -5.711;

impl StarSection {
    /// `star.elevation_deg`, or its default.
    pub fn elevation_deg(&self) -> f64 {
        self.elevation_deg.unwrap_or(DEFAULT_STAR_ELEVATION_DEG)
    }
    /// `star.azimuth_deg`, or its default (0).
    pub fn azimuth_deg(&self) -> f64 {
        self.azimuth_deg.unwrap_or(0.0)
    }
}

/// What a `[[light]]` table is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum LightKind {
    /// A distant disk with its own spectrum (like `[star]`).
    #[default]
    Star,
    /// The Moon: the Sun's spectrum reflected with the Allen / Lane & Irvine phase law and a
    /// reddening (`crate::astro::moon`); placed by `elevation_deg`/`azimuth_deg` or, with
    /// `[time]` and `[site]`, by its ephemeris.
    Moon,
}
crate::named_enum!(LightKind, "light kind", [Star => "star", Moon => "moon"]);

/// `[[light]]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LightSection {
    /// `"star"` (default) or `"moon"`.
    #[serde(default)]
    pub kind: LightKind,
    /// Elevation of the centre above the camera's horizon (degrees, −90 … 90). Needed, except
    /// for a Moon placed by `[time]` and `[site]` (then refused).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elevation_deg: Option<f64>,
    /// Azimuth (degrees, the same frame as `star.azimuth_deg`). Default 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub azimuth_deg: Option<f64>,
    /// Angular radius (degrees, 0 < r ≤ 10). Default: a star the Sun's, the Moon's from its
    /// distance (0.259° at the mean distance).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angular_radius_deg: Option<f64>,
    /// A star's spectrum, `"solar"` (default) or `"unit"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub irradiance: Option<Irradiance>,
    /// A star's spectrum multiplier (0 … 1e6). Default 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub irradiance_scale: Option<f64>,
    /// The Moon's phase angle (Sun–Moon–observer, degrees, 0 … 180; 0 = full). Default: from
    /// the elongation between it and `[star]`, `180° − elongation`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phase_angle_deg: Option<f64>,
    /// The Moon's distance from the observer (km, 350 000 … 410 000). Default 384 400.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distance_km: Option<f64>,
}

/// `[night]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NightSection {
    /// Add the airglow layers (`crate::atmosphere::models::airglow_constituents`). Default false.
    #[serde(default)]
    pub airglow: bool,
    /// Multiplies every airglow intensity (0 … 100; airglow varies by a factor 2 with the
    /// solar cycle and through the night). Default 1.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub airglow_scale: f64,
    /// Add integrated starlight and zodiacal light above the atmosphere. Default false.
    #[serde(default)]
    pub background: bool,
    /// Their V-band surface brightness above the atmosphere (mag/arcsec², 15 … 30). Default
    /// [`crate::atmosphere::models::BACKGROUND_V_MAG_ARCSEC2`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub background_v_mag_arcsec2: Option<f64>,
}
/// The defaults of an empty `[night]` table (the serde defaults above).
impl Default for NightSection {
    fn default() -> Self {
        NightSection {
            airglow: false,
            airglow_scale: one(),
            background: false,
            background_v_mag_arcsec2: None,
        }
    }
}

fn one() -> f64 {
    1.0
}
fn is_one(x: &f64) -> bool {
    *x == 1.0
}

impl StarSection {
    /// Range checks of `[star]` (its placement against `[time]` is [`super::SceneFile::sun_site`]'s).
    pub fn validate(&self) -> Result<(), String> {
        check_rows(&[
            (
                "star.elevation_deg",
                Some(self.elevation_deg()),
                Closed(-90.0, 90.0),
                "must be between -90 and 90 degrees",
            ),
            (
                "star.azimuth_deg",
                Some(self.azimuth_deg()),
                Finite,
                "must be a finite number of degrees",
            ),
            (
                "star.angular_radius_deg",
                Some(self.angular_radius_deg),
                OpenClosed(0.0, 10.0),
                "must be in (0, 10] degrees",
            ),
        ])
    }
}

impl LightSection {
    /// Checks light `i`; `dated`: the scene has `[time]` (which places a Moon).
    fn validate(&self, i: usize, dated: bool) -> Result<(), String> {
        let key = |f: &str| format!("light.{i}.{f}");
        if self.kind == LightKind::Moon && dated {
            for (field, given) in [
                ("elevation_deg", self.elevation_deg.is_some()),
                ("azimuth_deg", self.azimuth_deg.is_some()),
            ] {
                if given {
                    return Err(format!(
                        "{} and time.utc: give one or the other (with time.utc the Moon's position comes from its ephemeris)",
                        key(field)
                    ));
                }
            }
        } else if self.elevation_deg.is_none() {
            return Err(format!(
                "{}: missing; a light needs its elevation (or, for kind = \"moon\", [time] and [site])",
                key("elevation_deg")
            ));
        }
        let only = |given: bool, field: &str, kind: &str| {
            if given {
                Err(format!(
                    "{}: only for kind = \"{kind}\" (this light is \"{}\")",
                    key(field),
                    self.kind.name()
                ))
            } else {
                Ok(())
            }
        };
        match self.kind {
            LightKind::Star => {
                only(self.phase_angle_deg.is_some(), "phase_angle_deg", "moon")?;
                only(self.distance_km.is_some(), "distance_km", "moon")?;
            }
            LightKind::Moon => {
                only(self.irradiance.is_some(), "irradiance", "star")?;
                only(self.irradiance_scale.is_some(), "irradiance_scale", "star")?;
            }
        }
        let (el, az, r, scale, phase, distance) = (
            key("elevation_deg"),
            key("azimuth_deg"),
            key("angular_radius_deg"),
            key("irradiance_scale"),
            key("phase_angle_deg"),
            key("distance_km"),
        );
        check_rows(&[
            (
                &el,
                self.elevation_deg,
                Closed(-90.0, 90.0),
                "must be between -90 and 90 degrees",
            ),
            (&az, self.azimuth_deg, Finite, "must be a finite number of degrees"),
            (
                &r,
                self.angular_radius_deg,
                OpenClosed(0.0, 10.0),
                "must be in (0, 10] degrees",
            ),
            (&scale, self.irradiance_scale, Closed(0.0, 1e6), "must be in [0, 1e6]"),
            (
                &phase,
                self.phase_angle_deg,
                Closed(0.0, 180.0),
                "must be in [0, 180] degrees",
            ),
            (
                &distance,
                self.distance_km,
                Closed(350_000.0, 410_000.0),
                "must be in [350000, 410000] km (the Moon's orbit)",
            ),
        ])
    }
}

/// Checks `[[light]]` (`dated`: the scene has `[time]`) and `[night]`.
pub fn validate_lights(lights: &[LightSection], dated: bool, night: Option<&NightSection>) -> Result<(), String> {
    check(
        lights.len() < crate::light::MAX_LIGHTS,
        "light",
        format!("{} tables", lights.len()),
        &format!(
            "with [star], at most {} lights are allowed (at most {} [[light]] tables)",
            crate::light::MAX_LIGHTS,
            crate::light::MAX_LIGHTS - 1
        ),
    )?;
    for (i, l) in lights.iter().enumerate() {
        l.validate(i, dated)?;
    }
    if let Some(night) = night {
        check_rows(&[
            (
                "night.airglow_scale",
                Some(night.airglow_scale),
                Closed(0.0, 100.0),
                "must be in [0, 100]",
            ),
            (
                "night.background_v_mag_arcsec2",
                night.background_v_mag_arcsec2,
                Closed(15.0, 30.0),
                "must be in [15, 30] V mag/arcsec²",
            ),
        ])?;
    }
    Ok(())
}
