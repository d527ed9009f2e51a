//! Deterministic random streams: PCG32 (O'Neill 2014, via `rand_pcg`) seeded by hashing
//! `(pixel, sample index, seed)`, so every sample sees the same numbers whatever the thread
//! count or scheduling.

use rand_core::Rng;
use rand_pcg::Pcg32;

/// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A stream of uniform numbers in `[0, 1)`.
pub struct Stream {
    pcg: Pcg32,
}

impl Stream {
    /// The stream for one sample: a pure function of its three keys.
    pub fn new(key: u64, index: u64, seed: u64) -> Self {
        let state = mix64(key ^ mix64(seed.wrapping_add(0x9e37_79b9_7f4a_7c15)));
        let stream = mix64(index.wrapping_mul(0xd1b5_4a32_d192_ed03) ^ seed);
        Stream {
            pcg: Pcg32::new(state, stream),
        }
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.pcg.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Two uniforms.
    #[inline]
    pub fn uniform2(&mut self) -> [f64; 2] {
        [self.uniform(), self.uniform()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<f64> = (0..4)
            .map(|_| 0.0)
            .scan(Stream::new(1, 2, 3), |s, _| Some(s.uniform()))
            .collect();
        let b: Vec<f64> = (0..4)
            .map(|_| 0.0)
            .scan(Stream::new(1, 2, 3), |s, _| Some(s.uniform()))
            .collect();
        let c: Vec<f64> = (0..4)
            .map(|_| 0.0)
            .scan(Stream::new(1, 3, 3), |s, _| Some(s.uniform()))
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
        let mut s = Stream::new(7, 7, 7);
        let mean = (0..100_000).map(|_| s.uniform()).sum::<f64>() / 1e5;
        // Mean of U(0,1): 0.5 ± 4·sqrt(1/12/1e5).
        assert!((mean - 0.5).abs() < 4.0 * (1.0 / 12.0 / 1e5f64).sqrt());
    }
}
