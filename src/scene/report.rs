//! What a scene says about itself: warnings, its lights and the Sun's position in words, and
//! its description as TOML, for messages and metadata.

use super::Scene;
use super::elevation_azimuth_deg;
use crate::atmosphere::chapman::CHAPMAN_MIN_Z;

impl Scene {
    /// The scene as TOML (after overrides), for metadata.
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.file).unwrap_or_default()
    }

    /// What the user should know about this scene that is not an error, one line each: the old
    /// key names it was given with (`render.sampler is deprecated; use render.distance`), and
    /// exponential layers whose `(planet radius + reference altitude) / scale height` is below
    /// [`CHAPMAN_MIN_Z`], where optical depths are integrated numerically instead of by the
    /// Chapman function — correct, but much slower (small planets: Mars, Titan).
    pub fn warnings(&self) -> Vec<String> {
        let atm = &self.world.atmosphere;
        let slow = atm
            .constituents
            .iter()
            .enumerate()
            .filter_map(|(i, c)| match c.profile {
                crate::atmosphere::DensityProfile::Exponential {
                    scale_height_m,
                    reference_altitude_m,
                    ..
                } => {
                    let z = (atm.planet_radius + reference_altitude_m) / scale_height_m;
                    (z < CHAPMAN_MIN_Z).then(|| {
                        format!(
                            "constituent {i} ({}): (planet radius + reference altitude) / scale height = {z:.0}, below \
                             {CHAPMAN_MIN_Z}: its optical depths are integrated numerically instead of by the Chapman \
                             function — exact, but renders are about 30–40× slower",
                            c.name
                        )
                    })
                }
                _ => None,
            });
        self.deprecated.iter().cloned().chain(slow).collect()
    }

    /// [`Scene::sun_position`] in words, for metadata (ASCII: EXR text is Latin-1): "elevation … deg, azimuth … deg (SPA,
    /// refraction on) at <utc>, lat … deg, lon … deg".
    pub fn sun_position_text(&self) -> Option<String> {
        let (p, time, site) = (self.sun?, self.file.time.as_ref()?, self.file.site.as_ref()?);
        let t = crate::astro::parse_utc(&time.utc).ok()?;
        Some(format!(
            "elevation {:.4} deg, azimuth {:.4} deg (SPA, refraction {}) at {}, lat {} deg, lon {} deg, altitude {} m",
            p.elevation_deg,
            p.azimuth_deg,
            if site.refraction { "on" } else { "off" },
            t.to_rfc3339_opts(chrono::SecondsFormat::AutoSi, true),
            site.latitude_deg,
            site.longitude_deg,
            site.altitude_m
        ))
    }

    /// Every light in words, for metadata (ASCII): per light its elevation and azimuth, disk
    /// radius, irradiance at 550 nm relative to the Sun's and selection probability.
    pub fn lights_text(&self) -> String {
        let w = &self.world;
        w.lights()
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let (el, az) = elevation_azimuth_deg(l.direction());
                format!(
                    "{i}: elevation {:.4} deg, azimuth {:.4} deg, radius {:.4} deg, E(550 nm) {:.4e} x solar, pmf {:.3}",
                    el,
                    az.rem_euclid(360.0),
                    l.angular_radius().to_degrees(),
                    l.irradiance(550.0) / crate::spectral::table::solar_irradiance(550.0),
                    w.light_pmf(i)
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    }
}
