//! Random streams and warps from the unit square.

pub mod discrete;
pub mod estimate;
pub mod rng;
pub mod warp;

pub use rng::Stream;

use serde::{Deserialize, Serialize};

/// Where a render's pixel samples draw their random numbers (`render.pixel_sampler`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PixelSampler {
    /// The first [`rng::SOBOL_DIMS`] draws of each sample from the pixel's Owen-scrambled Sobol
    /// sequence, the rest independent ([`Stream::pixel`]).
    #[default]
    Sobol,
    /// Every draw independent (PCG32): the pixel's sample variance estimates its error.
    Independent,
}

impl PixelSampler {
    /// The stream of sample `index` of pixel `pixel`.
    #[inline]
    pub fn stream(self, pixel: u64, index: u64, seed: u64) -> Stream {
        match self {
            PixelSampler::Sobol => Stream::pixel(pixel, index, seed),
            PixelSampler::Independent => Stream::new(pixel, index, seed),
        }
    }
}
