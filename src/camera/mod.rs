//! Cameras: equirectangular (full sphere, as in the paper), fisheye (upper hemisphere, zenith
//! at the centre) and pinhole. All sit on the planet's `+z` axis at the scene's altitude, with
//! the local zenith `+z`; azimuths are measured relative to the star's azimuth, so heading 0
//! faces the star.

use crate::light::star::direction_from_elevation_azimuth;
use crate::math::{DVec3, Ray};
use crate::scene::{CameraKind, Scene};

/// A camera generating primary rays for pixel positions.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub kind: CameraKind,
    pub width: u32,
    pub height: u32,
    pub position: DVec3,
    /// Absolute azimuth (degrees) of the image centre / view direction.
    pub heading_deg: f64,
    pub pitch_deg: f64,
    pub fov_deg: f64,
}

impl Camera {
    /// The scene's camera.
    pub fn from_scene(scene: &Scene) -> Self {
        let c = &scene.file.camera;
        Camera {
            kind: c.kind,
            width: c.width,
            height: c.height,
            position: scene.camera_position(),
            heading_deg: scene.file.star.azimuth_deg + c.heading_deg,
            pitch_deg: c.pitch_deg,
            fov_deg: c.fov_deg,
        }
    }

    /// (width, height) in pixels.
    pub fn resolution(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The ray through film position `(px + u0, py + u1)`; `None` outside the fisheye disk.
    pub fn generate_ray(&self, px: u32, py: u32, u: [f64; 2]) -> Option<Ray> {
        let x = (px as f64 + u[0]) / self.width as f64;
        let y = (py as f64 + u[1]) / self.height as f64;
        let dir = match self.kind {
            CameraKind::Equirectangular => {
                // Longitude across (centre = heading, increasing to the left as seen from
                // inside the sphere), latitude down from the zenith.
                let az = self.heading_deg + (0.5 - x) * 360.0;
                let el = 90.0 - y * 180.0;
                direction_from_elevation_azimuth(el, az)
            }
            CameraKind::Fisheye => {
                // Equidistant: distance from the centre ∝ zenith angle, horizon at the rim.
                let s = self.width.min(self.height) as f64;
                let nx = (x * self.width as f64 - 0.5 * self.width as f64) / (0.5 * s);
                let ny = (y * self.height as f64 - 0.5 * self.height as f64) / (0.5 * s);
                let r = (nx * nx + ny * ny).sqrt();
                if r > 1.0 {
                    return None;
                }
                let az = self.heading_deg + (-nx).atan2(-ny).to_degrees();
                direction_from_elevation_azimuth(90.0 * (1.0 - r), az)
            }
            CameraKind::Pinhole => {
                let fwd = direction_from_elevation_azimuth(self.pitch_deg, self.heading_deg);
                // Right and up of the view; at pitch ±90° the heading fixes "right".
                let right = direction_from_elevation_azimuth(0.0, self.heading_deg - 90.0);
                let up = right.cross(fwd).normalize();
                let tx = (0.5 * self.fov_deg.to_radians()).tan();
                let ty = tx * self.height as f64 / self.width as f64;
                (fwd + right * ((2.0 * x - 1.0) * tx) + up * ((1.0 - 2.0 * y) * ty)).normalize()
            }
        };
        Some(Ray::new(self.position, dir))
    }

    /// Inverse of the equirectangular mapping: the pixel that sees `(elevation, azimuth)`
    /// (degrees, azimuth absolute); for tests and overlays.
    pub fn equirect_pixel(&self, elevation_deg: f64, azimuth_deg: f64) -> (f64, f64) {
        let mut dx = (azimuth_deg - self.heading_deg) / 360.0;
        dx -= dx.round();
        (
            (0.5 - dx) * self.width as f64,
            (90.0 - elevation_deg) / 180.0 * self.height as f64,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(kind: &str) -> Scene {
        Scene::load(
            None,
            &[
                format!("camera.type={kind}"),
                "camera.width=64".into(),
                "camera.height=32".into(),
            ],
        )
        .unwrap()
    }

    #[test]
    fn equirect_maps_rows_to_elevation_and_centre_to_the_star() {
        let c = Camera::from_scene(&scene("equirectangular"));
        let centre = c.generate_ray(32, 16, [0.0, 0.0]).unwrap().dir;
        // Image centre: horizon, towards the star (azimuth 0 → +x).
        assert!((centre - DVec3::X).length() < 1e-12, "{centre:?}");
        let top = c.generate_ray(10, 0, [0.5, 0.0]).unwrap().dir;
        assert!((top.z - 1.0).abs() < 1e-12);
        let (px, py) = c.equirect_pixel(0.0, 0.0);
        assert!((px - 32.0).abs() < 1e-9 && (py - 16.0).abs() < 1e-9);
    }

    #[test]
    fn fisheye_centre_is_zenith_and_corners_are_empty() {
        let c = Camera::from_scene(
            &Scene::load(
                None,
                &[
                    "camera.type=fisheye".into(),
                    "camera.width=32".into(),
                    "camera.height=32".into(),
                ],
            )
            .unwrap(),
        );
        assert!((c.generate_ray(16, 16, [0.0, 0.0]).unwrap().dir.z - 1.0).abs() < 1e-12);
        assert!(c.generate_ray(0, 0, [0.0, 0.0]).is_none());
        // Top edge of the disk: horizon towards the star.
        let d = c.generate_ray(16, 0, [0.0, 0.0]).unwrap().dir;
        assert!((d - DVec3::X).length() < 1e-9, "{d:?}");
    }

    #[test]
    fn pinhole_looks_along_heading_and_pitch() {
        let s = Scene::load(
            None,
            &[
                "camera.type=pinhole".into(),
                "camera.pitch_deg=30".into(),
                "camera.heading_deg=90".into(),
                "camera.width=20".into(),
                "camera.height=10".into(),
            ],
        )
        .unwrap();
        let c = Camera::from_scene(&s);
        let d = c.generate_ray(10, 5, [0.0, 0.0]).unwrap().dir;
        let want = direction_from_elevation_azimuth(30.0, 90.0);
        assert!((d - want).length() < 1e-12, "{d:?}");
        // The left edge is at half the field of view.
        let l = c.generate_ray(0, 5, [0.0, 0.0]).unwrap().dir;
        assert!((l.dot(d).acos().to_degrees() - 30.0).abs() < 1e-9);
    }
}
