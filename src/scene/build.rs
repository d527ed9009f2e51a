//! Building a [`Scene`] from its description: validate, place the star, then one builder per
//! runtime object — the atmosphere, the lights (with their selection weights), the camera,
//! the film's memory budget and the integrator (with its radiance guide).

use super::keys::guide_key;
use super::schema::*;
use super::{RenderSettings, Scene, SceneError, preset};
use crate::astro::{Site, SunPosition};
use crate::atmosphere::{Atmosphere, Constituent};
use crate::camera::{Camera, Projection};
use crate::film::{FILM_MEMORY_BUDGET, Film};
use crate::ground::{Ground, SphereGround};
use crate::guide::{GuideResolution, LazyGuide};
use crate::integrator::{
    Estimator, Guided, Integrator, IntegratorKind, MultipleScattering, SingleScattering, StarLobe,
};
use crate::light::{Light, Star};
use crate::math::DVec3;
use crate::world::World;
use std::sync::Arc;

/// The wavelengths (nm) a radiance guide sums over when the scene renders the visible spectrum.
pub const GUIDE_WAVELENGTHS_NM: [f64; 4] = [450.0, 500.0, 550.0, 600.0];

/// `time.utc` parsed with its `[site]` and refraction setting.
type Dated = Option<(chrono::DateTime<chrono::Utc>, Site, bool)>;

impl Scene {
    /// Validates a parsed scene and builds the runtime objects.
    pub fn build(source: &str, file: SceneFile) -> Result<Scene, SceneError> {
        Scene::build_reusing(source, file, None)
    }

    /// [`Scene::build`], taking the radiance guide from `reuse` when it was built alike (for
    /// rebuilds that change only the star's direction, the camera or the sampling).
    pub(super) fn build_reusing(
        source: &str,
        mut file: SceneFile,
        reuse: Option<&Arc<LazyGuide>>,
    ) -> Result<Scene, SceneError> {
        let err = |e: String| SceneError(format!("{source}: {e}"));
        file.validate().map_err(err)?;
        let (dated, sun) = place_star(&mut file).map_err(err)?;
        let (star_elevation_deg, star_azimuth_deg) = match sun {
            Some(p) => (p.elevation_deg, p.azimuth_deg),
            None => (file.star.elevation_deg(), file.star.azimuth_deg()),
        };
        let atmosphere = build_atmosphere(&file, source)?;
        let ground = Ground::Sphere(SphereGround {
            radius: file.planet.radius_m,
            lowest_elevation: file.planet.lowest_elevation_m,
            albedo: file.ground_albedo(),
        });
        let lights = build_lights(&file, dated, star_elevation_deg, star_azimuth_deg, source)?;
        let world = build_world(&file, atmosphere, ground, lights).map_err(err)?;
        let camera = build_camera(&file.camera, file.planet.radius_m, star_azimuth_deg);
        check_film_budget(&file).map_err(err)?;
        let integrator = build_integrator(&file.render, &world, &camera, reuse);
        let rs = &file.render;
        Ok(Scene {
            source: source.to_string(),
            render: RenderSettings {
                spp: rs.spp,
                seed: rs.seed,
                wavelength_nm: rs.wavelength_nm,
                exposure_ev: rs.exposure_ev,
                pixel_sampler: rs.experimental.random_numbers,
            },
            world,
            camera,
            integrator,
            sun,
            star_azimuth_deg,
            deprecated: Vec::new(),
            file,
        })
    }
}

/// The star: from `time.utc` and `[site]`, else the keys (their defaults written into `file`,
/// so that the scene's TOML names where the star was).
fn place_star(file: &mut SceneFile) -> Result<(Dated, Option<SunPosition>), String> {
    let dated = file.sun_site()?;
    let sun = match dated {
        Some((t, site, refraction)) => {
            Some(crate::astro::try_sun_position(t, &site, refraction).map_err(|e| format!("time.utc: {e}"))?)
        }
        None => {
            file.star.elevation_deg = Some(file.star.elevation_deg());
            file.star.azimuth_deg = Some(file.star.azimuth_deg());
            None
        }
    };
    Ok((dated, sun))
}

/// The atmosphere: the preset's constituents, the file's, then the airglow layers.
fn build_atmosphere(file: &SceneFile, source: &str) -> Result<Atmosphere, SceneError> {
    let err = |e: String| SceneError(format!("{source}: {e}"));
    let r = file.planet.radius_m;
    let mut constituents = match file.atmosphere.preset {
        Some(Preset::Full) => preset::preset_constituents(&file.atmosphere),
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
    Ok(atmosphere)
}

/// The lights: `[star]` at `star_elevation_deg`, `star_azimuth_deg` first, then each
/// `[[light]]`.
fn build_lights(
    file: &SceneFile,
    dated: Dated,
    star_elevation_deg: f64,
    star_azimuth_deg: f64,
    source: &str,
) -> Result<Vec<Light>, SceneError> {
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
    Ok(lights)
}

/// The world: atmosphere, ground and lights, the night sky's background, and the lights'
/// selection weights seen from the camera.
fn build_world(file: &SceneFile, atmosphere: Atmosphere, ground: Ground, lights: Vec<Light>) -> Result<World, String> {
    let r = file.planet.radius_m;
    let world = World::new(atmosphere, ground, lights)?;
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
    Ok(world)
}

/// The camera on the `+z` axis; its heading relative to the star's azimuth.
fn build_camera(c: &CameraSection, planet_radius_m: f64, star_azimuth_deg: f64) -> Camera {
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
    Camera {
        position: DVec3::new(0.0, 0.0, planet_radius_m + c.altitude_m),
        width: c.width,
        height: c.height,
        projection,
    }
}

/// The film must fit in memory (and its pixel count in the index types): checked before the
/// radiance guide is built.
fn check_film_budget(file: &SceneFile) -> Result<(), String> {
    let (c, rs) = (&file.camera, &file.render);
    let pixels = c.width as u64 * c.height as u64;
    let per_pixel = Film::bytes_per_pixel(rs.integrator == IntegratorKind::Multiple, rs.spp);
    if pixels.saturating_mul(per_pixel) > FILM_MEMORY_BUDGET {
        return Err(format!(
            "camera.width × camera.height = {} × {} = {pixels} pixels: the film would need {:.1} GiB, \
             at most {} GiB are allowed (about {} pixels)",
            c.width,
            c.height,
            pixels as f64 * per_pixel as f64 / (1u64 << 30) as f64,
            FILM_MEMORY_BUDGET >> 30,
            FILM_MEMORY_BUDGET / per_pixel
        ));
    }
    Ok(())
}

/// The integrator the render settings ask for; `auto` is resolved for `world` seen from
/// `camera`, and the radiance guide taken from `reuse` when it would be built alike.
fn build_integrator(rs: &RenderSection, world: &World, camera: &Camera, reuse: Option<&Arc<LazyGuide>>) -> Integrator {
    let x = &rs.experimental;
    // `auto` is the guided estimator where the planet's shadow covers the camera's sky.
    let estimator = rs.estimator_choice().resolve(world, camera.position);
    match rs.integrator {
        IntegratorKind::Single => Integrator::Single(SingleScattering {
            sampler: rs.distance,
            mis: x.hero_mis,
        }),
        IntegratorKind::Multiple => Integrator::Multiple(MultipleScattering {
            sampler: rs.distance,
            mis: x.hero_mis,
            max_depth: rs.max_depth,
            light_mis: x.light_mis,
            star_directed: match estimator {
                Estimator::Baseline | Estimator::Guided => None,
                Estimator::StarDirected | Estimator::Twilight => Some(StarLobe {
                    fraction: x.star_directed_fraction,
                    g: x.star_directed_g,
                }),
            },
            guide: match estimator {
                Estimator::Baseline | Estimator::StarDirected => None,
                Estimator::Guided | Estimator::Twilight => Some(guided(rs, estimator, world, reuse)),
            },
        }),
    }
}

/// The radiance guide's settings (`[render.guide]`) for `estimator`; the twilight mixture
/// keeps `fraction` everywhere (its lobe takes a share as well).
fn guided(rs: &RenderSection, estimator: Estimator, world: &World, reuse: Option<&Arc<LazyGuide>>) -> Guided {
    let g = &rs.guide;
    Guided {
        fraction: g.fraction,
        fraction_broad: match estimator {
            Estimator::Twilight => g.fraction,
            _ => g.fraction_broad,
        },
        max_depth: g.max_depth.unwrap_or(rs.max_depth),
        product_nee: g.product_nee,
        distance_fraction: g.distance_fraction,
        roulette: g.roulette,
        split: g.split,
        table: guide_for(rs, guide_key(world), reuse),
    }
}

/// The radiance guide with the scene's settings: `reuse` if it would be built alike for the same
/// world (`world_key`), else a new one — built when a path first needs it (seconds; parallel),
/// not here.
fn guide_for(rs: &RenderSection, world_key: String, reuse: Option<&Arc<LazyGuide>>) -> Arc<LazyGuide> {
    let [a, s, c, z] = rs.guide.resolution.map(|x| x as usize);
    let res = GuideResolution {
        altitudes: a,
        star_angles: s,
        cosines: c,
        azimuths: z,
    };
    let wl = rs.wavelength_nm.map_or(GUIDE_WAVELENGTHS_NM, |l| [l; 4]);
    let want = LazyGuide::new(res, wl, rs.guide.orders as usize, world_key);
    match reuse {
        Some(g) if **g == want => Arc::clone(g),
        _ => Arc::new(want),
    }
}

/// Light `i` of `[[light]]`: a star, or the Moon — placed by its keys (its phase angle from
/// them or from the elongation to the first star `sun`), or with `[time]` and `[site]` by its
/// ephemeris (topocentric, with the site's refraction setting; phase angle and distance from it).
fn build_light(dated: Dated, i: usize, l: &LightSection, sun: &Star, source: &str) -> Result<Star, SceneError> {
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
