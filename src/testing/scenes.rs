//! The lines of sight and scenes the estimator tests share: the default scene seen along
//! [`LINES`] with a unit star ([`line_scene`], [`line_ray`]), and `scenes/fig8.toml` with the
//! star moved ([`fig8`]).

use crate::light::star::Irradiance;
use crate::math::Ray;
use crate::scene::{Scene, SceneFile};
use std::path::Path;

/// A line of sight: star elevation, camera altitude, view elevation and azimuth (relative to
/// the star). Every line has light: at dusk (5.711° below) and in deep twilight (9° and 12°
/// below) from the ground, 10 km and 400 km, towards, across and away from the star.
pub const LINES: [(f64, f64, f64, f64); 15] = [
    (30.0, 1.0, 5.0, 0.0),
    (30.0, 1.0, 20.0, 90.0),
    (30.0, 1.0, 10.0, 180.0),
    (-5.711, 1.0, 5.0, 0.0),
    (-5.711, 1.0, 20.0, 90.0),
    (-5.711, 1.0, 10.0, 180.0),
    (-5.711, 10_000.0, 2.0, 0.0),
    (-5.711, 1.0, 80.0, 180.0),
    (-5.711, 400_000.0, -19.0, 0.0),
    (-5.711, 400_000.0, -40.0, 90.0),
    (-9.0, 1.0, 30.0, 0.0),
    (-12.0, 1.0, 5.0, 0.0),
    (-12.0, 1.0, 2.0, 0.0),
    (-12.0, 10_000.0, 5.0, 0.0),
    // From 400 km sideways through the limb: lit, shadow, lit (the "inside" case).
    (-5.711, 400_000.0, -19.5, 90.0),
];

/// The built-in default scene with the star at `star_el` degrees, the camera `cam_alt` metres
/// up and a unit star (radiance per unit irradiance, sr⁻¹); further changes with
/// [`Scene::edit`], or built at once with [`line_scene_with`].
pub fn line_scene(star_el: f64, cam_alt: f64) -> Scene {
    line_scene_with(star_el, cam_alt, |_| {})
}

/// [`line_scene`] with `edit` applied to the description before it is built (one build).
pub fn line_scene_with(star_el: f64, cam_alt: f64, edit: impl FnOnce(&mut SceneFile)) -> Scene {
    Scene::load(None, &[])
        .and_then(|s| {
            s.edit(|d| {
                d.star.elevation_deg = Some(star_el);
                d.camera.altitude_m = cam_alt;
                d.star.irradiance = Irradiance::Unit;
                edit(d);
            })
        })
        .expect("a line of sight's scene is valid")
}

/// The ray from the scene's camera at elevation `el` and azimuth `az` (degrees, the azimuth
/// relative to the star).
pub fn line_ray(s: &Scene, el: f64, az: f64) -> Ray {
    Ray::new(s.camera_position(), s.view_direction(el, az))
}

/// `scenes/fig8.toml` (the full atmosphere: air, ozone and aerosols, multiple scattering) with
/// the star at `star_el` degrees. Paths are relative to the package root, where tests run.
pub fn fig8(star_el: f64) -> Scene {
    Scene::load(Some(Path::new("scenes/fig8.toml")), &[])
        .and_then(|s| s.edit(|d| d.star.elevation_deg = Some(star_el)))
        .expect("scenes/fig8.toml is valid with the star anywhere")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The typed edits make the scene the `key=value` overrides make (same description).
    #[test]
    fn typed_fixtures_equal_their_overrides() {
        let o = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let by_text = Scene::load(
            None,
            &o(&[
                "star.elevation_deg=-5.711",
                "camera.altitude_m=10000",
                "star.irradiance=unit",
            ]),
        )
        .unwrap();
        assert_eq!(line_scene(-5.711, 10_000.0).to_toml(), by_text.to_toml());
        let by_text = Scene::load(Some(Path::new("scenes/fig8.toml")), &o(&["star.elevation_deg=-12"])).unwrap();
        assert_eq!(fig8(-12.0).to_toml(), by_text.to_toml());
    }
}
