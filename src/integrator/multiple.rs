//! The path tracer's module path before [`super::volpath`], re-exported for the callers that
//! still name it.

pub use super::emission::night_light;
pub use super::mixture::{BroadAir, DirectionMixture};
pub use super::volpath::{RR_FLOOR_GUIDED, RR_FLOOR_ROULETTE, SPLIT_AT, multiple_scattering};
pub use crate::sampling::warp::sample_cosine_hemisphere as cosine_hemisphere;
