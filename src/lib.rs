//! # dusk — a spectral path tracer for planetary atmospheres at twilight
//!
//! dusk renders a planet's atmosphere lit by a distant star, with the planetary shadow-aware
//! distance sampling of Breyer & Zirr (EGSR 2022) for next-event estimation: the shadow of the
//! planet is fitted by a cylinder and distances are sampled only in the lit parts of each ray.
//!
//! Modules, from the bottom up: [`math`] (f64 geometry at planetary scale), [`sampling`]
//! (random streams and warps), [`spectral`] (hero wavelengths, CIE, solar spectrum),
//! [`phase`] (phase functions), [`atmosphere`] (analytic optical depth and its inverse),
//! [`light`] (the star). SI units throughout; wavelengths in nm.

pub mod atmosphere;
pub mod light;
pub mod math;
pub mod phase;
pub mod sampling;
pub mod spectral;
