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

// Comparisons like `!(x > 0.0)` are deliberate: they reject NaN along with the out-of-range
// values. Index loops over the parallel fixed-size per-constituent arrays read more plainly
// than zipped iterators, and tabulated constants keep the digits of their sources.
#![allow(
    clippy::neg_cmp_op_on_partial_ord,
    clippy::nonminimal_bool,
    clippy::needless_range_loop
)]
#![allow(clippy::excessive_precision)]

pub mod atmosphere;
pub mod distance;
pub mod integrator;
pub mod light;
pub mod math;
pub mod phase;
pub mod sampling;
pub mod scene;
pub mod spectral;
