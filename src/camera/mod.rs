//! Cameras: equirectangular (full sphere, as in the paper), fisheye (upper hemisphere, zenith
//! at the centre) and pinhole, each projection with its own parameters. All sit at `position`
//! (on the planet's `+z` axis, built by `scene`) with the local zenith `+z`; headings are
//! absolute azimuths (from `+x` towards `+y`).

use crate::light::star::direction_from_elevation_azimuth;
use crate::math::{DVec3, Ray};

/// How film positions map to directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Longitude across (the centre at `heading_deg`), latitude down from the zenith.
    Equirectangular { heading_deg: f64 },
    /// Equidistant in zenith angle, zenith at the centre, horizon at the rim; `heading_deg` at
    /// the top of the disk.
    Fisheye { heading_deg: f64 },
    /// Perspective: looking along `heading_deg` at `pitch_deg` above the horizon, horizontal
    /// field of view `fov_deg`.
    Pinhole {
        heading_deg: f64,
        pitch_deg: f64,
        fov_deg: f64,
    },
}

/// A camera generating primary rays for pixel positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub position: DVec3,
    pub width: u32,
    pub height: u32,
    pub projection: Projection,
}

impl Camera {
    /// (width, height) in pixels.
    pub fn resolution(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Number of pixels.
    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// The ray through film position `(px + u0, py + u1)`; `None` outside the fisheye disk.
    pub fn generate_ray(&self, px: u32, py: u32, u: [f64; 2]) -> Option<Ray> {
        let x = (px as f64 + u[0]) / self.width as f64;
        let y = (py as f64 + u[1]) / self.height as f64;
        let dir = match self.projection {
            Projection::Equirectangular { heading_deg } => {
                // Longitude across (centre = heading, increasing to the left as seen from
                // inside the sphere), latitude down from the zenith.
                let az = heading_deg + (0.5 - x) * 360.0;
                let el = 90.0 - y * 180.0;
                direction_from_elevation_azimuth(el, az)
            }
            Projection::Fisheye { heading_deg } => {
                // Equidistant: distance from the centre ∝ zenith angle, horizon at the rim.
                let s = self.width.min(self.height) as f64;
                let nx = (x * self.width as f64 - 0.5 * self.width as f64) / (0.5 * s);
                let ny = (y * self.height as f64 - 0.5 * self.height as f64) / (0.5 * s);
                let r = (nx * nx + ny * ny).sqrt();
                if r > 1.0 {
                    return None;
                }
                let az = heading_deg + (-nx).atan2(-ny).to_degrees();
                direction_from_elevation_azimuth(90.0 * (1.0 - r), az)
            }
            Projection::Pinhole {
                heading_deg,
                pitch_deg,
                fov_deg,
            } => {
                let fwd = direction_from_elevation_azimuth(pitch_deg, heading_deg);
                // Right and up of the view; at pitch ±90° the heading fixes "right".
                let right = direction_from_elevation_azimuth(0.0, heading_deg - 90.0);
                let up = right.cross(fwd).normalize();
                let tx = (0.5 * fov_deg.to_radians()).tan();
                let ty = tx * self.height as f64 / self.width as f64;
                (fwd + right * ((2.0 * x - 1.0) * tx) + up * ((1.0 - 2.0 * y) * ty)).normalize()
            }
        };
        Some(Ray::new(self.position, dir))
    }

    /// Inverse of the equirectangular mapping: the pixel that sees `(elevation, azimuth)`
    /// (degrees, azimuth absolute); for tests and overlays.
    pub fn equirect_pixel(&self, elevation_deg: f64, azimuth_deg: f64) -> (f64, f64) {
        let heading = match self.projection {
            Projection::Equirectangular { heading_deg }
            | Projection::Fisheye { heading_deg }
            | Projection::Pinhole { heading_deg, .. } => heading_deg,
        };
        let mut dx = (azimuth_deg - heading) / 360.0;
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

    fn camera(width: u32, height: u32, projection: Projection) -> Camera {
        Camera {
            position: DVec3::new(0.0, 0.0, 6_371_001.0),
            width,
            height,
            projection,
        }
    }

    #[test]
    fn equirect_maps_rows_to_elevation_and_centre_to_the_heading() {
        let c = camera(64, 32, Projection::Equirectangular { heading_deg: 0.0 });
        let centre = c.generate_ray(32, 16, [0.0, 0.0]).unwrap().dir;
        // Image centre: horizon, at the heading (azimuth 0 → +x).
        assert!((centre - DVec3::X).length() < 1e-12, "{centre:?}");
        let top = c.generate_ray(10, 0, [0.5, 0.0]).unwrap().dir;
        assert!((top.z - 1.0).abs() < 1e-12);
        let (px, py) = c.equirect_pixel(0.0, 0.0);
        assert!((px - 32.0).abs() < 1e-9 && (py - 16.0).abs() < 1e-9);
        // A quarter of the width to the left is 90° of azimuth.
        let left = c.generate_ray(16, 16, [0.0, 0.0]).unwrap().dir;
        assert!((left - DVec3::Y).length() < 1e-12, "{left:?}");
    }

    #[test]
    fn fisheye_centre_is_zenith_and_corners_are_empty() {
        let c = camera(32, 32, Projection::Fisheye { heading_deg: 0.0 });
        assert!((c.generate_ray(16, 16, [0.0, 0.0]).unwrap().dir.z - 1.0).abs() < 1e-12);
        assert!(c.generate_ray(0, 0, [0.0, 0.0]).is_none());
        // Top edge of the disk: horizon at the heading.
        let d = c.generate_ray(16, 0, [0.0, 0.0]).unwrap().dir;
        assert!((d - DVec3::X).length() < 1e-9, "{d:?}");
    }

    #[test]
    fn pinhole_looks_along_heading_and_pitch() {
        let c = camera(
            20,
            10,
            Projection::Pinhole {
                heading_deg: 90.0,
                pitch_deg: 30.0,
                fov_deg: 60.0,
            },
        );
        let d = c.generate_ray(10, 5, [0.0, 0.0]).unwrap().dir;
        let want = direction_from_elevation_azimuth(30.0, 90.0);
        assert!((d - want).length() < 1e-12, "{d:?}");
        // The left edge is at half the field of view.
        let l = c.generate_ray(0, 5, [0.0, 0.0]).unwrap().dir;
        assert!((l.dot(d).acos().to_degrees() - 30.0).abs() < 1e-9);
    }
}
