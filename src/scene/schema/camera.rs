//! `[camera]`: where the camera is, what it sees and the image size.

use super::check::{Range::*, check, check_rows};
use serde::{Deserialize, Serialize};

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

/// The camera's highest altitude (m).
pub const MAX_CAMERA_ALTITUDE_M: f64 = 1e9;
/// The longest image side (pixels).
pub const MAX_IMAGE_SIDE: u32 = 1 << 16;
/// The most pixels of an image.
pub const MAX_PIXELS: u64 = 1 << 28;

impl CameraSection {
    /// Range checks of `[camera]`.
    pub fn validate(&self) -> Result<(), String> {
        let side = "must be 1 to 65536 pixels";
        check_rows(&[
            (
                "camera.altitude_m",
                Some(self.altitude_m),
                OpenClosed(0.0, MAX_CAMERA_ALTITUDE_M),
                "must be above the ground (> 0 m) and at most 1e9 m",
            ),
            (
                "camera.width",
                Some(self.width.into()),
                Closed(1.0, MAX_IMAGE_SIDE.into()),
                side,
            ),
            (
                "camera.height",
                Some(self.height.into()),
                Closed(1.0, MAX_IMAGE_SIDE.into()),
                side,
            ),
        ])?;
        let pixels = self.width as u64 * self.height as u64;
        check(
            pixels <= MAX_PIXELS,
            "camera.width × camera.height",
            format!("{} × {} = {pixels}", self.width, self.height),
            "must be at most 2^28 = 268435456 pixels",
        )?;
        check_rows(&[
            (
                "camera.fov_deg",
                Some(self.fov_deg),
                Open(0.0, 180.0),
                "must be in (0, 180) degrees",
            ),
            (
                "camera.pitch_deg",
                Some(self.pitch_deg),
                Closed(-90.0, 90.0),
                "must be between -90 and 90 degrees",
            ),
            (
                "camera.heading_deg",
                Some(self.heading_deg),
                Finite,
                "must be a finite number of degrees",
            ),
        ])
    }
}
