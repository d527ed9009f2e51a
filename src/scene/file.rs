//! The scene file's schema. Units: metres, degrees, nanometres. Defaults are the paper's
//! simple model on Earth (see `scenes/fig1.toml` for a documented example).

use crate::atmosphere::{DensityProfile, SpectralCoefficient};
use crate::distance::DistanceSamplerKind;
use crate::integrator::{HeroMis, IntegratorKind, MsEstimator};
use crate::light::{Irradiance, SUN_ANGULAR_RADIUS_RAD};

use crate::phase::PhaseFunction;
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct NightSection {
    /// Add the airglow layers (`crate::scene::preset::airglow_constituents`). Default false.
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
    /// [`crate::scene::preset::BACKGROUND_V_MAG_ARCSEC2`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub background_v_mag_arcsec2: Option<f64>,
}
fn one() -> f64 {
    1.0
}
fn is_one(x: &f64) -> bool {
    *x == 1.0
}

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

/// `[atmosphere]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AtmosphereSection {
    /// Altitude of the top of the atmosphere (m). Default: 100 km, or 2000 km with the full preset.
    #[serde(default)]
    pub top_altitude_m: Option<f64>,
    /// `"full"`: the paper's full model (see `scene::preset`); its constituents come first and
    /// any `[[atmosphere.constituent]]` tables are added to them.
    #[serde(default)]
    pub preset: Option<Preset>,
    /// Full preset: total ozone column (Dobson units). Default 300.
    #[serde(default)]
    pub ozone_du: Option<f64>,
    /// Full preset: aerosol optical depth at 550 nm (vertical, from the ground). Default 0.1.
    #[serde(default)]
    pub aerosol_optical_depth: Option<f64>,
    /// Full preset: aerosol Ångström exponent. Default 1.3.
    #[serde(default)]
    pub aerosol_angstrom_exponent: Option<f64>,
    /// Full preset: aerosol single-scattering albedo. Default 0.9.
    #[serde(default)]
    pub aerosol_single_scattering_albedo: Option<f64>,
    /// Full preset: aerosol scale height (m). Default 1200.
    #[serde(default)]
    pub aerosol_scale_height_m: Option<f64>,
    /// Full preset: Cornette-Shanks asymmetry of the aerosols. Default 0.76.
    #[serde(default)]
    pub aerosol_g: Option<f64>,
    /// The constituents, as `[[atmosphere.constituent]]` tables.
    #[serde(default)]
    pub constituent: Vec<ConstituentSection>,
}

/// Atmosphere presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// US Standard Atmosphere 1976 air in three exponential layers, ozone, aerosols.
    Full,
}

/// `[[atmosphere.constituent]]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstituentSection {
    pub name: String,
    /// Density profile: `{ type = "exponential" | "constant" | "tent", ... }`.
    pub density: DensityProfile,
    /// Scattering coefficient at reference density: `{ type = "rayleigh" | "angstrom" | "ozone", ... }`.
    #[serde(default)]
    pub scattering: Option<SpectralCoefficient>,
    /// Absorption coefficient at reference density.
    #[serde(default)]
    pub absorption: Option<SpectralCoefficient>,
    /// Phase function: `{ type = "rayleigh" | "isotropic" | "henyey-greenstein" | "cornette-shanks" | "liu", g = … }`.
    #[serde(default = "isotropic")]
    pub phase: PhaseFunction,
    /// Volume emission: `{ lines = [{ wavelength_nm, rayleigh, width_nm }], continuum_rayleigh_per_nm }`
    /// in zenith column intensities (see `crate::atmosphere::emission`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emission: Option<crate::atmosphere::emission::EmissionSection>,
}
fn isotropic() -> PhaseFunction {
    PhaseFunction::Isotropic
}

/// Camera projections.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CameraKind {
    /// Full sphere of directions, longitude across and latitude down (as in the paper).
    Equirectangular,
    /// Upper hemisphere, zenith at the centre, equidistant in zenith angle.
    Fisheye,
    /// Perspective view with a field of view, heading and pitch.
    Pinhole,
}

/// `[camera]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraSection {
    /// Altitude above the ground (m, > 0).
    pub altitude_m: f64,
    #[serde(rename = "type")]
    pub kind: CameraKind,
    /// Image width and height (pixels).
    pub width: u32,
    pub height: u32,
    /// Pinhole: horizontal field of view (degrees, 0 < fov < 180).
    pub fov_deg: f64,
    /// Pinhole: heading relative to the star's azimuth (degrees; 0 looks towards the star).
    /// Equirectangular and fisheye: azimuth of the image centre relative to the star.
    pub heading_deg: f64,
    /// Pinhole: pitch above the horizon (degrees, −90 … 90).
    pub pitch_deg: f64,
}
impl Default for CameraSection {
    fn default() -> Self {
        CameraSection {
            altitude_m: 1.0,
            kind: CameraKind::Equirectangular,
            width: 192,
            height: 96,
            fov_deg: 60.0,
            heading_deg: 0.0,
            pitch_deg: 10.0,
        }
    }
}

/// `[render]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderSection {
    /// Distance sampler: `"free-flight"`, `"nds"` or `"shadow-aware"`.
    pub sampler: DistanceSamplerKind,
    /// Hero-wavelength weighting: `"balance"` (MIS over the four wavelengths) or `"hero"`.
    pub mis: HeroMis,
    /// Render a single wavelength (nm, 360–830) instead of the visible spectrum.
    pub wavelength_nm: Option<f64>,
    /// Samples per pixel (> 0).
    pub spp: u32,
    /// Seed of every random stream.
    pub seed: u64,
    /// Where pixel samples draw their random numbers: `"sobol"` (the default: the first draws
    /// of each sample from the pixel's Owen-scrambled Sobol sequence, stratified over its
    /// samples) or `"independent"` (every draw independent, as before; the pixel's sample
    /// variance is then its error).
    pub pixel_sampler: crate::sampling::PixelSampler,
    /// Exposure in EV relative to the automatic exposure (PNG only).
    pub exposure_ev: f64,
    /// `"single"` or `"multiple"` scattering.
    pub integrator: IntegratorKind,
    /// Multiple scattering: most scattering events per path (≥ 1; 1 equals single scattering).
    pub max_depth: u32,
    /// Multiple scattering: weight NEE of the star against phase sampling that reaches the
    /// star by the balance heuristic (`true`), or leave the star to NEE alone (`false`).
    pub light_mis: bool,
    /// Multiple scattering: how paths are sampled: `"auto"` (the default: `"guided"` where the
    /// planet's shadow covers the camera's sky, else `"baseline"`; see
    /// [`crate::integrator::auto_estimator`]), `"baseline"` (the phase function, free flight,
    /// shadow-aware NEE), `"star-directed"` (a mixture with a lobe about the star, one-sample
    /// MIS), `"guided"` (the radiance guide) or `"twilight"` (guide and lobe).
    pub ms_estimator: MsEstimator,
    /// `"star-directed"`: probability of drawing from the lobe about the star (in [0, 1)).
    pub star_directed_fraction: f64,
    /// `"star-directed"`: Henyey-Greenstein asymmetry of the lobe about the star (in [0, 1)).
    pub star_directed_g: f64,
    /// `"guided"`, `"twilight"`: probability of drawing from the radiance guide (in [0, 1);
    /// with the lobe's share under `"twilight"`, below 1).
    pub guide_fraction: f64,
    /// `"guided"`: the guide's share where the air scatters broadly (Rayleigh alone; in [0, 1)),
    /// blended with `guide_fraction` by the broad part of the scattering at the vertex (each
    /// constituent weighted by `1 − |⟨μ⟩|`); with `guide_fraction = 0` no direction is guided.
    /// (`"twilight"`, whose lobe takes a share as well, keeps `guide_fraction` everywhere.)
    pub guide_fraction_broad: f64,
    /// `"guided"`, `"twilight"`: the guide's grid `[altitudes, star angles, cosines,
    /// azimuths]` (2–128 each, cosines even; see `guide::GuideResolution`).
    pub guide_resolution: [u32; 4],
    /// `"guided"`, `"twilight"`: the guide draws directions at the first this many scattering
    /// vertices of a path (≥ 1).
    pub guide_max_depth: u32,
    /// `"guided"`, `"twilight"`: NEE along the segments after guided vertices (and the camera
    /// ray) samples its distance with `shadow-aware-product` when `sampler = "shadow-aware"`.
    pub guide_product_nee: bool,
    /// `"guided"`, `"twilight"`: scattering orders summed in the guide's table (1–4; 1 is the
    /// single-scattered radiance alone).
    pub guide_orders: u32,
    /// `"guided"`, `"twilight"`: probability of drawing a collision on the first
    /// `guide_max_depth` segments from the guide's importance along the segment instead of by
    /// free flight (in [0, 1); 0 is free flight alone).
    pub guide_distance_fraction: f64,
    /// `"guided"`, `"twilight"`: Russian roulette lets a path survive at least in proportion to
    /// the light the guide expects ahead of it, relative to the guide's estimate of the pixel
    /// (a dim path heading for bright light is kept); `false` is the throughput alone.
    pub guide_roulette: bool,
    /// `"guided"`, `"twilight"`: at most this many extra branches of one camera path by
    /// splitting where the light the guide expects ahead, times the throughput, is at least
    /// 4 times its estimate of the pixel (0 to 64; 0 is no splitting).
    pub guide_split: u32,
}
impl Default for RenderSection {
    fn default() -> Self {
        RenderSection {
            integrator: IntegratorKind::Single,
            max_depth: 32,
            light_mis: true,
            ms_estimator: MsEstimator::Auto,
            star_directed_fraction: 0.3,
            star_directed_g: 0.9,
            guide_fraction: 0.6,
            guide_fraction_broad: 0.9,
            guide_resolution: [16, 48, 32, 12],
            guide_max_depth: 32,
            guide_product_nee: true,
            guide_orders: 3,
            guide_distance_fraction: 0.7,
            guide_roulette: true,
            guide_split: 16,
            sampler: DistanceSamplerKind::ShadowAware,
            mis: HeroMis::Balance,
            wavelength_nm: None,
            spp: 16,
            seed: 0,
            pixel_sampler: crate::sampling::PixelSampler::Sobol,
            exposure_ev: 0.0,
        }
    }
}

/// Limits of the scene schema, each far beyond any sensible scene, so that sizes, counts
/// and f64 geometry stay well inside their types.
pub const MIN_PLANET_RADIUS_M: f64 = 1e3;
pub const MAX_PLANET_RADIUS_M: f64 = 1e10;
pub const MAX_TOP_ALTITUDE_M: f64 = 1e7;
pub const MAX_CAMERA_ALTITUDE_M: f64 = 1e9;
pub const MAX_IMAGE_SIDE: u32 = 1 << 16;
pub const MAX_PIXELS: u64 = 1 << 28;
pub const MAX_SPP: u32 = 1 << 24;

fn check(ok: bool, key: &str, value: impl std::fmt::Display, allowed: &str) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(format!("{key} = {}: {allowed}", crate::names::shown(value)))
    }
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

    /// Checks `[[light]]` and `[night]`.
    fn validate_lights(&self) -> Result<(), String> {
        let n = 1 + self.light.len();
        check(
            n <= crate::light::MAX_LIGHTS,
            "light",
            format!("{} tables", self.light.len()),
            &format!(
                "with [star], at most {} lights are allowed (at most {} [[light]] tables)",
                crate::light::MAX_LIGHTS,
                crate::light::MAX_LIGHTS - 1
            ),
        )?;
        for (i, l) in self.light.iter().enumerate() {
            let key = |f: &str| format!("light.{i}.{f}");
            let placed_by_time = l.kind == LightKind::Moon && self.time.is_some();
            if placed_by_time {
                for (field, given) in [
                    ("elevation_deg", l.elevation_deg.is_some()),
                    ("azimuth_deg", l.azimuth_deg.is_some()),
                ] {
                    if given {
                        return Err(format!(
                            "{} and time.utc: give one or the other (with time.utc the Moon's position comes from its ephemeris)",
                            key(field)
                        ));
                    }
                }
            } else {
                match l.elevation_deg {
                    Some(e) => check(
                        (-90.0..=90.0).contains(&e),
                        &key("elevation_deg"),
                        e,
                        "must be between -90 and 90 degrees",
                    )?,
                    None => {
                        return Err(format!(
                            "{}: missing; a light needs its elevation (or, for kind = \"moon\", [time] and [site])",
                            key("elevation_deg")
                        ));
                    }
                }
            }
            if let Some(a) = l.azimuth_deg {
                check(
                    a.is_finite(),
                    &key("azimuth_deg"),
                    a,
                    "must be a finite number of degrees",
                )?;
            }
            if let Some(r) = l.angular_radius_deg {
                check(
                    r > 0.0 && r <= 10.0,
                    &key("angular_radius_deg"),
                    r,
                    "must be in (0, 10] degrees",
                )?;
            }
            let only = |given: bool, field: &str, kind: &str| {
                if given {
                    Err(format!(
                        "{}: only for kind = \"{kind}\" (this light is \"{}\")",
                        key(field),
                        l.kind.name()
                    ))
                } else {
                    Ok(())
                }
            };
            match l.kind {
                LightKind::Star => {
                    only(l.phase_angle_deg.is_some(), "phase_angle_deg", "moon")?;
                    only(l.distance_km.is_some(), "distance_km", "moon")?;
                    if let Some(s) = l.irradiance_scale {
                        check(
                            (0.0..=1e6).contains(&s),
                            &key("irradiance_scale"),
                            s,
                            "must be in [0, 1e6]",
                        )?;
                    }
                }
                LightKind::Moon => {
                    only(l.irradiance.is_some(), "irradiance", "star")?;
                    only(l.irradiance_scale.is_some(), "irradiance_scale", "star")?;
                    if let Some(a) = l.phase_angle_deg {
                        check(
                            (0.0..=180.0).contains(&a),
                            &key("phase_angle_deg"),
                            a,
                            "must be in [0, 180] degrees",
                        )?;
                    }
                    if let Some(d) = l.distance_km {
                        check(
                            (350_000.0..=410_000.0).contains(&d),
                            &key("distance_km"),
                            d,
                            "must be in [350000, 410000] km (the Moon's orbit)",
                        )?;
                    }
                }
            }
        }
        if let Some(night) = &self.night {
            check(
                (0.0..=100.0).contains(&night.airglow_scale),
                "night.airglow_scale",
                night.airglow_scale,
                "must be in [0, 100]",
            )?;
            if let Some(m) = night.background_v_mag_arcsec2 {
                check(
                    (15.0..=30.0).contains(&m),
                    "night.background_v_mag_arcsec2",
                    m,
                    "must be in [15, 30] V mag/arcsec²",
                )?;
            }
        }
        Ok(())
    }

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
    /// the key, its value and what is allowed.
    pub fn validate(&self) -> Result<(), String> {
        let p = &self.planet;
        check(
            (MIN_PLANET_RADIUS_M..=MAX_PLANET_RADIUS_M).contains(&p.radius_m),
            "planet.radius_m",
            p.radius_m,
            "must be between 1000 m and 1e10 m (positions are f64 relative to the planet's centre)",
        )?;
        check(
            p.lowest_elevation_m <= 0.0 && p.lowest_elevation_m > -p.radius_m,
            "planet.lowest_elevation_m",
            p.lowest_elevation_m,
            "must be ≤ 0 and above the planet centre",
        )?;
        let s = &self.star;
        check(
            (-90.0..=90.0).contains(&s.elevation_deg()),
            "star.elevation_deg",
            s.elevation_deg(),
            "must be between -90 and 90 degrees",
        )?;
        check(
            s.azimuth_deg().is_finite(),
            "star.azimuth_deg",
            s.azimuth_deg(),
            "must be a finite number of degrees",
        )?;
        self.sun_site()?;
        check(
            s.angular_radius_deg > 0.0 && s.angular_radius_deg <= 10.0,
            "star.angular_radius_deg",
            s.angular_radius_deg,
            "must be in (0, 10] degrees",
        )?;
        let a = &self.atmosphere;
        let top = self.top_altitude_m();
        check(
            top > 0.0 && top <= MAX_TOP_ALTITUDE_M,
            "atmosphere.top_altitude_m",
            top,
            "must be a positive number of metres, at most 1e7 m",
        )?;
        check(
            !a.constituent.is_empty() || a.preset.is_some(),
            "atmosphere.constituent",
            "[]",
            "needs at least one [[atmosphere.constituent]] (or atmosphere.preset = \"full\")",
        )?;
        for (i, c) in a.constituent.iter().enumerate() {
            // Each part's `validate` says `field = value: allowed`; the path makes it the key.
            let at = |part: &'static str| move |e: String| format!("atmosphere.constituent.{i}.{part}.{e}");
            c.density.validate().map_err(at("density"))?;
            let (bottom, top_of_layer) = c.density.altitude_range();
            let key = |field: &str| format!("atmosphere.constituent.{i}.density.{field}");
            check(
                bottom < top,
                &key("bottom_altitude_m"),
                bottom,
                &format!("must be below atmosphere.top_altitude_m = {top} m, or the layer is empty"),
            )?;
            check(
                top_of_layer > 0.0,
                &key("top_altitude_m"),
                top_of_layer,
                "must be above the ground (> 0 m), or the layer is empty",
            )?;
            if let Some(s) = &c.scattering {
                s.validate().map_err(at("scattering"))?;
            }
            if let Some(s) = &c.absorption {
                s.validate().map_err(at("absorption"))?;
            }
            c.phase.validate().map_err(at("phase"))?;
            if let Some(e) = &c.emission {
                e.validate().map_err(|e| format!("atmosphere.constituent.{i}.{e}"))?;
            }
        }
        self.validate_lights()?;
        let c = &self.camera;
        check(
            c.altitude_m > 0.0 && c.altitude_m <= MAX_CAMERA_ALTITUDE_M,
            "camera.altitude_m",
            c.altitude_m,
            "must be above the ground (> 0 m) and at most 1e9 m",
        )?;
        check(
            (1..=MAX_IMAGE_SIDE).contains(&c.width),
            "camera.width",
            c.width,
            "must be 1 to 65536 pixels",
        )?;
        check(
            (1..=MAX_IMAGE_SIDE).contains(&c.height),
            "camera.height",
            c.height,
            "must be 1 to 65536 pixels",
        )?;
        let pixels = c.width as u64 * c.height as u64;
        check(
            pixels <= MAX_PIXELS,
            "camera.width × camera.height",
            format!("{} × {} = {pixels}", c.width, c.height),
            "must be at most 2^28 = 268435456 pixels",
        )?;
        check(
            c.fov_deg > 0.0 && c.fov_deg < 180.0,
            "camera.fov_deg",
            c.fov_deg,
            "must be in (0, 180) degrees",
        )?;
        check(
            (-90.0..=90.0).contains(&c.pitch_deg),
            "camera.pitch_deg",
            c.pitch_deg,
            "must be between -90 and 90 degrees",
        )?;
        check(
            c.heading_deg.is_finite(),
            "camera.heading_deg",
            c.heading_deg,
            "must be a finite number of degrees",
        )?;
        let r = &self.render;
        check(
            (1..=MAX_SPP).contains(&r.spp),
            "render.spp",
            r.spp,
            "must be 1 to 2^24 = 16777216 samples per pixel",
        )?;
        if let Some(l) = r.wavelength_nm {
            check(
                (360.0..=830.0).contains(&l),
                "render.wavelength_nm",
                l,
                "must be between 360 and 830 nm",
            )?;
        }
        check(
            r.exposure_ev.is_finite(),
            "render.exposure_ev",
            r.exposure_ev,
            "must be a finite number",
        )?;
        check(r.max_depth >= 1, "render.max_depth", r.max_depth, "must be at least 1")?;
        check(
            (0.0..1.0).contains(&r.star_directed_fraction),
            "render.star_directed_fraction",
            r.star_directed_fraction,
            "must be in [0, 1)",
        )?;
        check(
            (0.0..1.0).contains(&r.guide_fraction),
            "render.guide_fraction",
            r.guide_fraction,
            "must be in [0, 1)",
        )?;
        check(
            (0.0..1.0).contains(&r.guide_fraction_broad),
            "render.guide_fraction_broad",
            r.guide_fraction_broad,
            "must be in [0, 1)",
        )?;
        if r.ms_estimator == MsEstimator::Twilight {
            check(
                r.guide_fraction + r.star_directed_fraction < 1.0,
                "render.guide_fraction",
                r.guide_fraction,
                &format!(
                    "must leave the phase function a share: with render.star_directed_fraction = {} it must be below {}",
                    r.star_directed_fraction,
                    1.0 - r.star_directed_fraction
                ),
            )?;
        }
        check(
            r.guide_max_depth >= 1,
            "render.guide_max_depth",
            r.guide_max_depth,
            "must be at least 1",
        )?;
        check(
            (0.0..1.0).contains(&r.guide_distance_fraction),
            "render.guide_distance_fraction",
            r.guide_distance_fraction,
            "must be in [0, 1)",
        )?;
        check(
            r.guide_split <= 64,
            "render.guide_split",
            r.guide_split,
            "must be 0–64 (extra branches of one camera path; 0 is no splitting)",
        )?;
        check(
            (1..=4).contains(&r.guide_orders),
            "render.guide_orders",
            r.guide_orders,
            "must be 1–4",
        )?;
        let [na, ns, nc, nz] = r.guide_resolution;
        check(
            (2..=128).contains(&na)
                && (2..=128).contains(&ns)
                && (2..=128).contains(&nc)
                && nc.is_multiple_of(2)
                && (1..=128).contains(&nz),
            "render.guide_resolution",
            format!("{:?}", r.guide_resolution),
            "must be [altitudes, star angles, cosines, azimuths] with altitudes, star angles and cosines in 2–128 (cosines even) and azimuths in 1–128",
        )?;
        check(
            (0.0..1.0).contains(&r.star_directed_g),
            "render.star_directed_g",
            r.star_directed_g,
            "must be in [0, 1)",
        )?;
        if let Some(al) = p.ground_albedo {
            check(
                (0.0..=1.0).contains(&al),
                "planet.ground_albedo",
                al,
                "must be between 0 and 1",
            )?;
        }
        let opt = |key: &str, v: Option<f64>, ok: &dyn Fn(f64) -> bool, allowed: &str| match v {
            Some(x) => check(ok(x), key, x, allowed),
            None => Ok(()),
        };
        opt(
            "atmosphere.ozone_du",
            a.ozone_du,
            &|x| (0.0..1e4).contains(&x),
            "must be in [0, 10000) Dobson units",
        )?;
        opt(
            "atmosphere.aerosol_optical_depth",
            a.aerosol_optical_depth,
            &|x| (0.0..100.0).contains(&x),
            "must be in [0, 100)",
        )?;
        opt(
            "atmosphere.aerosol_angstrom_exponent",
            a.aerosol_angstrom_exponent,
            &|x| x.abs() < 10.0,
            "must be in (-10, 10)",
        )?;
        opt(
            "atmosphere.aerosol_single_scattering_albedo",
            a.aerosol_single_scattering_albedo,
            &|x| (0.0..=1.0).contains(&x),
            "must be between 0 and 1",
        )?;
        opt(
            "atmosphere.aerosol_scale_height_m",
            a.aerosol_scale_height_m,
            &|x| x > 0.0 && x < 1e6,
            "must be positive (m)",
        )?;
        opt(
            "atmosphere.aerosol_g",
            a.aerosol_g,
            &|x| x > -1.0 && x < 1.0,
            "must be in (-1, 1)",
        )?;
        if a.preset.is_none() {
            for (k, v) in [
                ("ozone_du", a.ozone_du),
                ("aerosol_optical_depth", a.aerosol_optical_depth),
                ("aerosol_angstrom_exponent", a.aerosol_angstrom_exponent),
                ("aerosol_single_scattering_albedo", a.aerosol_single_scattering_albedo),
                ("aerosol_scale_height_m", a.aerosol_scale_height_m),
                ("aerosol_g", a.aerosol_g),
            ] {
                check(
                    v.is_none(),
                    &format!("atmosphere.{k}"),
                    v.unwrap_or(0.0),
                    "applies only with atmosphere.preset = \"full\"",
                )?;
            }
        }
        Ok(())
    }
}
