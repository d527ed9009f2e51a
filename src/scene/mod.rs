//! Scene files (TOML): parsing, `--set` overrides, validation, and the runtime [`Scene`].
//!
//! Every key is SI (metres, degrees for angles at the I/O edge). Unknown keys are rejected;
//! every range error names the file, the dotted key, the value and what is allowed.

mod file;
mod overrides;
pub mod preset;

pub use file::*;
pub use overrides::apply_override;

use crate::astro::SunPosition;
use crate::atmosphere::chapman::CHAPMAN_MIN_Z;
use crate::atmosphere::{Atmosphere, Constituent};
use crate::camera::{Camera, Projection};
use crate::distance::DistanceSamplerKind;
use crate::film::{FILM_MEMORY_BUDGET, Film};
use crate::ground::{Ground, SphereGround};
use crate::guide::{GuideResolution, LazyGuide};
use crate::integrator::{
    Guided, Integrator, IntegratorKind, MsEstimator, MultipleScattering, SingleScattering, StarLobe,
};
use crate::light::{Light, Star};
use crate::math::DVec3;
use crate::world::World;
use std::fmt;
use std::path::Path;
use std::sync::Arc;

/// The wavelengths (nm) a radiance guide sums over when the scene renders the visible spectrum.
pub const GUIDE_WAVELENGTHS_NM: [f64; 4] = [450.0, 500.0, 550.0, 600.0];

/// What a radiance guide's table depends on in the scene `file` with `lights` lights: everything
/// but the star's direction (the table is about each light's axis), the camera and the render
/// settings (those the guide reads are compared on their own).
fn guide_world_key(file: &SceneFile, lights: usize) -> String {
    let mut f = file.clone();
    f.star.elevation_deg = None;
    f.star.azimuth_deg = None;
    f.camera = Default::default();
    f.render = RenderSection::default();
    format!("{lights} lights\n{}", toml::to_string(&f).unwrap_or_default())
}

/// The radiance guide with the scene's settings: `reuse` if it would be built alike for the same
/// world (`world_key`), else a new one — built when a path first needs it (seconds; parallel),
/// not here.
fn guide_for(rs: &RenderSection, world_key: String, reuse: Option<&Arc<LazyGuide>>) -> Arc<LazyGuide> {
    let [a, s, c, z] = rs.guide_resolution.map(|x| x as usize);
    let res = GuideResolution {
        altitudes: a,
        star_angles: s,
        cosines: c,
        azimuths: z,
    };
    let wl = rs.wavelength_nm.map_or(GUIDE_WAVELENGTHS_NM, |l| [l; 4]);
    let want = LazyGuide::new(res, wl, rs.guide_orders as usize, world_key);
    match reuse {
        Some(g) if **g == want => Arc::clone(g),
        _ => Arc::new(want),
    }
}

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
    /// The scene as parsed (after overrides).
    file: SceneFile,
}

impl Scene {
    /// Loads a scene file (or the built-in default when `path` is `None`) and applies
    /// `key=value` overrides.
    pub fn load(path: Option<&Path>, overrides: &[String]) -> Result<Scene, SceneError> {
        let (source, text) = match path {
            None => (DEFAULT_SCENE_NAME.to_string(), DEFAULT_SCENE.to_string()),
            Some(p) => (p.display().to_string(), read_scene_file(p)?),
        };
        Scene::from_str(&source, &text, overrides)
    }

    /// Parses scene text; `source` names it in messages.
    pub fn from_str(source: &str, text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
        let value: toml::Table =
            toml::from_str(text).map_err(|e| SceneError(format!("{source}: {}", one_line(&e.to_string()))))?;
        Scene::build(source, file_with_overrides(source, value, overrides)?)
    }

    /// Validates a parsed scene and builds the runtime objects.
    pub fn build(source: &str, file: SceneFile) -> Result<Scene, SceneError> {
        Scene::build_reusing(source, file, None)
    }

    /// [`Scene::build`], taking the radiance guide from `reuse` when it was built alike (for
    /// rebuilds that change only the sampler, seed or sample count).
    fn build_reusing(source: &str, mut file: SceneFile, reuse: Option<&Arc<LazyGuide>>) -> Result<Scene, SceneError> {
        let err = |e: String| SceneError(format!("{source}: {e}"));
        file.validate().map_err(err)?;
        // The star: from `time.utc` and `[site]`, else the keys (their defaults written in, so
        // that the scene's TOML reads as it always has).
        let dated = file.sun_site().map_err(err)?;
        let sun = match dated {
            Some((t, site, refraction)) => {
                Some(crate::astro::try_sun_position(t, &site, refraction).map_err(|e| err(format!("time.utc: {e}")))?)
            }
            None => {
                file.star.elevation_deg = Some(file.star.elevation_deg());
                file.star.azimuth_deg = Some(file.star.azimuth_deg());
                None
            }
        };
        let (star_elevation_deg, star_azimuth_deg) = match sun {
            Some(p) => (p.elevation_deg, p.azimuth_deg),
            None => (file.star.elevation_deg(), file.star.azimuth_deg()),
        };
        let r = file.planet.radius_m;
        let mut constituents = match file.atmosphere.preset {
            Some(Preset::Full) => preset::full_constituents(&file.atmosphere),
            None => Vec::new(),
        };
        let top_radius = r + file.top_altitude_m();
        // A glowing constituent's intensities are zenith columns: its profile's vertical column
        // from the datum to the top turns them into a coefficient per unit density.
        let glowing = |mut c: Constituent, e: Option<&crate::atmosphere::emission::EmissionSection>| {
            if let Some(e) = e {
                let column = c.profile.column(r, 1.0, top_radius - r, r);
                if !(column > 0.0 && column.is_finite()) {
                    return Err(err(format!(
                        "{}: emission needs a density profile with a positive column between the ground and the top of the atmosphere",
                        c.name
                    )));
                }
                c.emission = Some(crate::atmosphere::Emission::new(e, column));
            }
            Ok(c)
        };
        for c in &file.atmosphere.constituent {
            let con = Constituent {
                name: c.name.clone(),
                profile: c.density,
                scattering: c.scattering,
                absorption: c.absorption,
                phase: c.phase,
                emission: None,
            };
            constituents.push(glowing(con, c.emission.as_ref())?);
        }
        if let Some(night) = file.night.as_ref().filter(|n| n.airglow) {
            if file.top_altitude_m() < preset::AIRGLOW_TOP_M {
                return Err(err(format!(
                    "night.airglow = true: needs atmosphere.top_altitude_m ≥ {} m (the OI 630 nm layer's top), not {} m",
                    preset::AIRGLOW_TOP_M,
                    file.top_altitude_m()
                )));
            }
            for (c, e) in preset::airglow_constituents(night.airglow_scale) {
                constituents.push(glowing(c, Some(&e))?);
            }
        }
        let atmosphere = Atmosphere {
            planet_radius: r,
            top_radius,
            constituents,
            column_table: Default::default(),
        };
        atmosphere
            .validate()
            .map_err(|e| SceneError(format!("{source}: atmosphere: {e}")))?;
        let ground = Ground::Sphere(SphereGround {
            radius: r,
            lowest_elevation: file.planet.lowest_elevation_m,
            albedo: file.ground_albedo(),
        });
        let star = Star::new(
            star_elevation_deg,
            star_azimuth_deg,
            file.star.angular_radius_deg.to_radians(),
            file.star.irradiance,
        );
        let mut lights = vec![Light::DistantDisk(star)];
        for (i, l) in file.light.iter().enumerate() {
            lights.push(Light::DistantDisk(build_light(dated, i, l, &star, source)?));
        }
        let world = World::new(atmosphere, ground, lights).map_err(err)?;
        let background = file.night.as_ref().filter(|n| n.background).map(|n| {
            crate::world::Background::from_v_surface_brightness(
                n.background_v_mag_arcsec2.unwrap_or(preset::BACKGROUND_V_MAG_ARCSEC2),
            )
        });
        let world = world.with_background(background);
        let world = if world.lights().len() > 1 {
            let c = DVec3::new(0.0, 0.0, r + file.camera.altitude_m);
            let weights = light_weights(&world, c);
            world.with_light_weights(&weights)
        } else {
            world
        };

        let c = &file.camera;
        let heading_deg = star_azimuth_deg + c.heading_deg;
        let projection = match c.kind {
            CameraKind::Equirectangular => Projection::Equirectangular { heading_deg },
            CameraKind::Fisheye => Projection::Fisheye { heading_deg },
            CameraKind::Pinhole => Projection::Pinhole {
                heading_deg,
                pitch_deg: c.pitch_deg,
                fov_deg: c.fov_deg,
            },
        };
        let camera = Camera {
            position: DVec3::new(0.0, 0.0, r + c.altitude_m),
            width: c.width,
            height: c.height,
            projection,
        };

        let rs = &file.render;
        // The film must fit in memory (and its pixel count in the index types): checked before
        // the radiance guide is built.
        let pixels = c.width as u64 * c.height as u64;
        let per_pixel = Film::bytes_per_pixel(rs.integrator == IntegratorKind::Multiple, rs.spp);
        if pixels.saturating_mul(per_pixel) > FILM_MEMORY_BUDGET {
            return Err(err(format!(
                "camera.width × camera.height = {} × {} = {pixels} pixels: the film would need {:.1} GiB, \
                 at most {} GiB are allowed (about {} pixels)",
                c.width,
                c.height,
                pixels as f64 * per_pixel as f64 / (1u64 << 30) as f64,
                FILM_MEMORY_BUDGET >> 30,
                FILM_MEMORY_BUDGET / per_pixel
            )));
        }
        // `auto` is the guided estimator where the planet's shadow covers the camera's sky.
        let ms_estimator = match rs.ms_estimator {
            MsEstimator::Auto => crate::integrator::auto_estimator(&world, camera.position),
            e => e,
        };
        let integrator = match rs.integrator {
            IntegratorKind::Single => Integrator::Single(SingleScattering {
                sampler: rs.sampler,
                mis: rs.mis,
            }),
            IntegratorKind::Multiple => Integrator::Multiple(MultipleScattering {
                sampler: rs.sampler,
                mis: rs.mis,
                max_depth: rs.max_depth,
                light_mis: rs.light_mis,
                star_directed: match ms_estimator {
                    MsEstimator::Baseline | MsEstimator::Guided | MsEstimator::Auto => None,
                    MsEstimator::StarDirected | MsEstimator::Twilight => Some(StarLobe {
                        fraction: rs.star_directed_fraction,
                        g: rs.star_directed_g,
                    }),
                },
                guide: match ms_estimator {
                    MsEstimator::Baseline | MsEstimator::StarDirected | MsEstimator::Auto => None,
                    MsEstimator::Guided | MsEstimator::Twilight => Some(Guided {
                        fraction: rs.guide_fraction,
                        fraction_broad: match ms_estimator {
                            MsEstimator::Twilight => rs.guide_fraction,
                            _ => rs.guide_fraction_broad,
                        },
                        max_depth: rs.guide_max_depth,
                        product_nee: rs.guide_product_nee,
                        distance_fraction: rs.guide_distance_fraction,
                        roulette: rs.guide_roulette,
                        split: rs.guide_split,
                        table: guide_for(rs, guide_world_key(&file, world.lights().len()), reuse),
                    }),
                },
            }),
        };
        Ok(Scene {
            source: source.to_string(),
            world,
            camera,
            integrator,
            render: RenderSettings {
                spp: rs.spp,
                seed: rs.seed,
                wavelength_nm: rs.wavelength_nm,
                exposure_ev: rs.exposure_ev,
                pixel_sampler: rs.pixel_sampler,
            },
            sun,
            star_azimuth_deg,
            file,
        })
    }

    /// This scene with its description changed by `edit` (typed: `scene.edit(|d|
    /// d.star.elevation_deg = Some(-12.0))`), validated again and rebuilt; the radiance guide is
    /// reused when it was built alike.
    pub fn edit(&self, edit: impl FnOnce(&mut SceneFile)) -> Result<Scene, SceneError> {
        let mut file = self.file.clone();
        edit(&mut file);
        Scene::build_reusing(&self.source, file, self.guide_table())
    }

    /// The radiance guide's table, for rebuilds that may reuse it.
    fn guide_table(&self) -> Option<&Arc<LazyGuide>> {
        match &self.integrator {
            Integrator::Multiple(m) => m.guide.as_ref().map(|g| &g.table),
            Integrator::Single(_) => None,
        }
    }

    /// The same scene with another distance sampler.
    pub fn with_sampler(&self, sampler: DistanceSamplerKind) -> Scene {
        self.edit(|f| f.render.sampler = sampler)
            .expect("a valid scene stays valid with another sampler")
    }

    /// The same scene with another seed and sample count (`spp` ≥ 1).
    pub fn with_seed_and_spp(&self, seed: u64, spp: u32) -> Scene {
        self.edit(|f| {
            f.render.seed = seed;
            f.render.spp = spp.max(1);
        })
        .expect("a valid scene stays valid with another seed")
    }

    /// The same scene with the top-level tables `remove` dropped and `key=value` overrides
    /// applied (as `--set` does), validated again; the radiance guide is kept when it was built
    /// alike (it does not depend on the star's direction). For sweeps: `dusk twilight` moves the
    /// star and swaps the camera this way.
    pub fn with_changes(&self, remove: &[&str], overrides: &[String]) -> Result<Scene, SceneError> {
        let mut value = toml::Table::try_from(&self.file).map_err(|e| SceneError(format!("{}: {e}", self.source)))?;
        for key in remove {
            value.remove(*key);
        }
        let file = file_with_overrides(&self.source, value, overrides)?;
        Scene::build_reusing(&self.source, file, self.guide_table())
    }

    /// The scene as TOML (after overrides), for metadata.
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.file).unwrap_or_default()
    }

    /// A key for the physical content of the scene (everything but the sampler, spp, seed,
    /// hero weighting, multiple-scattering estimator and exposure), for caching references.
    pub fn reference_key(&self) -> String {
        let mut f = self.file.clone();
        let d = crate::scene::file::RenderSection::default();
        f.render.ms_estimator = d.ms_estimator;
        f.render.star_directed_fraction = d.star_directed_fraction;
        f.render.star_directed_g = d.star_directed_g;
        f.render.guide_fraction = d.guide_fraction;
        f.render.guide_fraction_broad = d.guide_fraction_broad;
        f.render.guide_resolution = d.guide_resolution;
        f.render.guide_max_depth = d.guide_max_depth;
        f.render.guide_product_nee = d.guide_product_nee;
        f.render.guide_orders = d.guide_orders;
        f.render.guide_distance_fraction = d.guide_distance_fraction;
        f.render.guide_roulette = d.guide_roulette;
        f.render.guide_split = d.guide_split;
        f.render.sampler = DistanceSamplerKind::ShadowAware;
        f.render.spp = 1;
        f.render.seed = 0;
        f.render.exposure_ev = 0.0;
        f.render.mis = crate::integrator::HeroMis::Balance;
        f.render.pixel_sampler = d.pixel_sampler;
        toml::to_string(&f).unwrap_or_default()
    }

    /// Builds what the integrator precomputes (the radiance guide, otherwise built when the
    /// first path needs it), so that the timings that follow count the rendering alone.
    pub fn prepare(&self) {
        if let Some(g) = self.guide_table() {
            g.get(&self.world);
        }
    }

    /// An empty film for this scene: its size, wavelengths and (for multiple scattering) layers.
    pub fn film(&self) -> Film {
        Film::new(self.camera.width, self.camera.height)
            .with_wavelength(self.render.wavelength_nm)
            .with_layers(self.integrator.has_layers())
    }

    /// What the user should know about this scene that is not an error, one line each: today,
    /// exponential layers whose `(planet radius + reference altitude) / scale height` is below
    /// [`CHAPMAN_MIN_Z`], where optical depths are integrated numerically instead of by the
    /// Chapman function — correct, but renders about 30–40× slower (small planets: Mars, Titan).
    pub fn warnings(&self) -> Vec<String> {
        let atm = &self.world.atmosphere;
        atm.constituents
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
            })
            .collect()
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

/// Light `i` of `[[light]]`: a star, or the Moon — placed by its keys (its phase angle from
/// them or from the elongation to the first star `sun`), or with `[time]` and `[site]` by its
/// ephemeris (topocentric, with the site's refraction setting; phase angle and distance from it).
fn build_light(
    dated: Option<(chrono::DateTime<chrono::Utc>, crate::astro::Site, bool)>,
    i: usize,
    l: &LightSection,
    sun: &Star,
    source: &str,
) -> Result<Star, SceneError> {
    let (el, az) = (l.elevation_deg.unwrap_or(0.0), l.azimuth_deg.unwrap_or(0.0));
    match l.kind {
        LightKind::Star => {
            let radius = l
                .angular_radius_deg
                .map_or(crate::light::SUN_ANGULAR_RADIUS_RAD, f64::to_radians);
            let s = Star::new(el, az, radius, l.irradiance.unwrap_or(crate::light::Irradiance::Solar));
            Ok(s.with_spectrum_factors(l.irradiance_scale.unwrap_or(1.0), 0.0, 550.0))
        }
        LightKind::Moon => {
            let (el, az, phase, distance, ephemeris_radius) = match dated {
                Some((t, site, refraction)) => {
                    let p = crate::astro::try_moon_position(t, &site, refraction)
                        .map_err(|e| SceneError(format!("{source}: light.{i}: time.utc: {e}")))?;
                    (
                        p.elevation_deg,
                        p.azimuth_deg,
                        l.phase_angle_deg.unwrap_or(p.phase_angle_deg),
                        l.distance_km.unwrap_or(p.distance_km),
                        Some(p.angular_radius_deg),
                    )
                }
                None => {
                    let dir = crate::light::star::direction_from_elevation_azimuth(el, az);
                    let elongation = dir.dot(sun.dir).clamp(-1.0, 1.0).acos().to_degrees();
                    (
                        el,
                        az,
                        l.phase_angle_deg.unwrap_or(180.0 - elongation),
                        l.distance_km.unwrap_or(crate::astro::MEAN_DISTANCE_KM),
                        None,
                    )
                }
            };
            let radius_deg = l
                .angular_radius_deg
                .or(ephemeris_radius)
                .unwrap_or_else(|| (crate::astro::MOON_RADIUS_KM / distance).asin().to_degrees());
            let (scale, slope, pivot) = crate::astro::moon_spectrum_factors(phase, distance);
            Ok(
                Star::new(el, az, radius_deg.to_radians(), crate::light::Irradiance::Solar)
                    .with_spectrum_factors(scale, slope, pivot),
            )
        }
    }
}

/// Each light's estimated contribution, for the light-selection pmf: its single-scattered
/// zenith radiance at 550 nm at the camera (the deterministic reference, a point light), plus
/// its direct horizontal irradiance at the camera over π where it is up — the light that
/// reaches the ground and the air about the camera.
fn light_weights(world: &World, camera: DVec3) -> Vec<f64> {
    use crate::integrator::reference::{DiskRule, reference_single_spectrum};
    use crate::math::Ray;
    let zenith = Ray::new(camera, DVec3::Z);
    let k = world
        .atmosphere
        .coefficients(&crate::spectral::SampledWavelengths::monochromatic(550.0));
    world
        .lights()
        .iter()
        .map(|l| {
            let e = l.irradiance(550.0);
            let ss = reference_single_spectrum(world, l, &zenith, &[550.0], DiskRule::Point)[0];
            let to_light = Ray::new(camera, l.direction());
            let direct = if l.direction().z > 0.0 && !world.ground.occluded(&to_light) {
                (-world.atmosphere.optical_depth_to_space(&to_light, &k)[0]).exp() * l.direction().z
                    / std::f64::consts::PI
            } else {
                0.0
            };
            e * (ss + direct)
        })
        .collect()
}

/// A parsed scene table with `key=value` overrides applied (as `--set` does), checked for
/// NaN and infinities, and read into the file schema.
fn file_with_overrides(source: &str, mut value: toml::Table, overrides: &[String]) -> Result<SceneFile, SceneError> {
    for o in overrides {
        apply_override(&mut value, o).map_err(|e| SceneError(format!("{source}: --set {o}: {e}")))?;
    }
    // `utc = 2026-12-13T15:30:00Z` without quotes (or `--set time.utc=…`) is a TOML
    // datetime: read it as its text, which `astro::parse_utc` checks.
    if let Some(toml::Value::Table(t)) = value.get_mut("time")
        && let Some(toml::Value::Datetime(d)) = t.get("utc")
    {
        let text = d.to_string();
        t.insert("utc".into(), toml::Value::String(text));
    }
    // No key may be NaN or infinite (TOML can write both); the message names its path.
    if let Some((key, v)) = first_non_finite(&value, "") {
        return Err(SceneError(format!("{source}: {key} = {v}: must be a finite number")));
    }
    toml::Value::Table(value)
        .try_into()
        .map_err(|e: toml::de::Error| SceneError(format!("{source}: {}", one_line(&e.to_string()))))
}

/// The largest scene file read (bytes): scenes are a few kilobytes; this stops `/dev/zero` or a
/// wrong multi-gigabyte file from being read into memory.
pub const MAX_SCENE_FILE_BYTES: u64 = 1 << 20;

/// A scene file's text, read with a size cap; errors name the file.
fn read_scene_file(p: &Path) -> Result<String, SceneError> {
    use std::io::Read;
    let err = |e: String| SceneError(format!("{}: cannot read the scene file: {e}", p.display()));
    if p.is_dir() {
        return Err(err("it is a directory".into()));
    }
    let file = std::fs::File::open(p).map_err(|e| err(e.to_string()))?;
    let mut bytes = Vec::new();
    file.take(MAX_SCENE_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| err(e.to_string()))?;
    if bytes.len() as u64 > MAX_SCENE_FILE_BYTES {
        return Err(err(format!(
            "larger than {} MiB; a scene file is TOML text of a few kilobytes",
            MAX_SCENE_FILE_BYTES >> 20
        )));
    }
    String::from_utf8(bytes).map_err(|e| err(format!("not UTF-8 text ({e})")))
}

/// The dotted path (list entries by index, as in `--set`) and value of the first float in the
/// parse tree that is NaN or infinite.
fn first_non_finite(table: &toml::Table, prefix: &str) -> Option<(String, f64)> {
    fn walk(v: &toml::Value, path: String) -> Option<(String, f64)> {
        match v {
            toml::Value::Float(x) if !x.is_finite() => Some((path, *x)),
            toml::Value::Table(t) => first_non_finite(t, &path),
            toml::Value::Array(a) => a.iter().enumerate().find_map(|(i, x)| walk(x, format!("{path}.{i}"))),
            _ => None,
        }
    }
    table.iter().find_map(|(k, v)| {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        walk(v, path)
    })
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
