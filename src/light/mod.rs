//! Light sources. dusk has one: a distant star seen as a uniform disk.

pub mod star;

pub use star::{Irradiance, SUN_ANGULAR_RADIUS_RAD, Star};
