//! # dusk — a spectral path tracer for planetary atmospheres at twilight
//!
//! dusk renders a planet's atmosphere lit by a distant star, with the planetary shadow-aware
//! distance sampling of Breyer & Zirr (EGSR 2022) for next-event estimation: the shadow of the
//! planet is fitted by a cylinder and distances are sampled only in the lit parts of each ray.
//!
//! Modules, from the bottom up: [`math`] (f64 geometry at planetary scale), [`sampling`]
//! (random streams and warps), [`spectral`] (hero wavelengths, CIE, solar spectrum),
//! [`phase`] (phase functions), [`atmosphere`] (analytic optical depth and its inverse),
//! [`light`] and [`ground`] (behind enum interfaces), [`world`] (atmosphere, ground and
//! lights), [`distance`] (the distance samplers), [`integrator`], [`camera`], [`film`],
//! [`render`] (reporting through [`progress`]), [`probe`], [`photometry`], [`twilight`] and
//! [`study`] on top, and [`scene`], which parses the TOML scenes and builds the runtime objects (with [`astro`], the Sun's position from a date, time and
//! place). The command line lives in the binary, not here. SI units throughout; wavelengths in nm.

// Comparisons like `!(x > 0.0)` are deliberate: they reject NaN along with the out-of-range
// values. Index loops over the parallel fixed-size per-constituent arrays read more plainly
// than zipped iterators, and tabulated constants keep the digits of their sources.
#![allow(
    clippy::neg_cmp_op_on_partial_ord,
    clippy::nonminimal_bool,
    clippy::needless_range_loop
)]
#![allow(clippy::excessive_precision)]

#[macro_use]
pub mod names;

pub mod astro;
pub mod atmosphere;
pub mod camera;
pub mod distance;
pub mod film;
pub mod ground;
pub mod guide;
pub mod integrator;
pub mod interrupt;
pub mod light;
pub mod math;
pub mod output;
pub mod phase;
pub mod photometry;
pub mod probe;
pub mod progress;
pub mod render;
pub mod report;
pub mod sampling;
pub mod scene;
pub mod spectral;
pub mod study;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
pub mod twilight;
pub mod world;
