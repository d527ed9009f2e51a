//! `[time]` and `[site]`: the date, time and place that put the Sun (and the Moon) in the sky.

use super::SceneFile;
use serde::{Deserialize, Serialize};

/// `[time]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSection {
    /// RFC 3339 time, `"2026-12-13T15:30:00Z"` (offsets converted to UTC). A TOML datetime
    /// written without quotes is read as its text.
    pub utc: String,
}

/// `[site]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiteSection {
    /// Geodetic latitude (degrees, −90 … 90).
    pub latitude_deg: f64,
    /// Longitude (degrees east, −180 … 180).
    pub longitude_deg: f64,
    /// Altitude above sea level (m, −500 … 10 000). Default 0.
    #[serde(default)]
    pub altitude_m: f64,
    /// Add standard atmospheric refraction to the star's elevation. Default `true`.
    #[serde(default = "yes")]
    pub refraction: bool,
}
fn yes() -> bool {
    true
}

impl SceneFile {
    /// The parsed `[time]` and `[site]`: `Some((time, site, refraction))` when `time.utc`
    /// places the star, `None` without `[time]`. Errors: a bad time or site, `[time]` without
    /// `[site]`, or `time.utc` together with `star.elevation_deg` / `star.azimuth_deg`.
    pub fn sun_site(&self) -> Result<Option<(chrono::DateTime<chrono::Utc>, crate::astro::Site, bool)>, String> {
        let site = match &self.site {
            Some(s) => Some((
                crate::astro::Site::new(s.latitude_deg, s.longitude_deg, s.altitude_m)?,
                s.refraction,
            )),
            None => None,
        };
        let Some(time) = &self.time else {
            return Ok(None);
        };
        let t = crate::astro::parse_utc(&time.utc).map_err(|e| format!("time.utc = {e}"))?;
        let Some((site, refraction)) = site else {
            return Err(format!(
                "time.utc = {:?}: needs a [site] table (site.latitude_deg, site.longitude_deg) to place the star",
                time.utc
            ));
        };
        for (key, given) in [
            ("star.elevation_deg", self.star.elevation_deg.is_some()),
            ("star.azimuth_deg", self.star.azimuth_deg.is_some()),
        ] {
            if given {
                return Err(format!(
                    "{key} and time.utc: give one or the other (with time.utc the star's elevation and azimuth \
                     come from the date, time and [site])"
                ));
            }
        }
        Ok(Some((t, site, refraction)))
    }
}
