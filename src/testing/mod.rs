//! The shared test kit: what the unit tests in `src/` and the integration tests in `tests/it/`
//! both use. Compiled for the crate's own unit tests and, for other crates, behind the
//! `testing` feature (the integration tests get it through the dev-dependency on `dusk`
//! itself); never part of a normal build.
//!
//! - [`chi2`]: the chi-square goodness-of-fit test every sampler passes;
//! - [`compare`]: Welch's test between two independent estimates, with a power bound, and the
//!   [`Power`] of a test tier;
//! - [`scenes`]: the lines of sight and the scenes the estimator tests share.

pub mod chi2;
pub mod compare;
pub mod scenes;

pub use chi2::{Chi2, sidak_alpha};
pub use compare::{FAST, FULL, Power, against, against_values, welch};
pub use scenes::{LINES, fig8, line_ray, line_scene, line_scene_with};
