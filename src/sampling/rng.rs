//! Deterministic random streams: PCG32 (O'Neill 2014, via `rand_pcg`) seeded by hashing
//! `(pixel, sample index, seed)`, so every sample sees the same numbers whatever the thread
//! count or scheduling; a pixel sample's stream may take its first draws from the pixel's
//! Owen-scrambled Sobol sequence ([`Stream::pixel`]).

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
    /// The Sobol dimensions of a pixel sample ([`Stream::pixel`]); `None` for a plain stream.
    sobol: Option<SobolDims>,
}

/// How many of a pixel sample's first draws come from its Sobol point ([`Stream::pixel`]):
/// the film position, the wavelength and the first vertices' decisions. Later draws differ in
/// meaning from path to path, so stratifying them buys little.
pub const SOBOL_DIMS: u32 = 32;

/// A point of an Owen-scrambled Sobol sequence (Burley 2020, "Practical Hash-based Owen
/// Scrambling", via `sobol_burley`), handed out one dimension at a time in padded blocks of
/// four: each block is the sequence's first four dimensions under an index shuffle and
/// scramble of its own, so the blocks are independent of one another while one block's points
/// are stratified over the pixel's samples (pbrt-v4's padded Sobol sampler, by fours).
struct SobolDims {
    /// The sample's index in its run of 2¹⁶ (the sequence's length).
    index: u32,
    /// The scramble of the pixel, the seed and the run.
    seed: u64,
    /// Dimensions handed out so far.
    dim: u32,
    block: [f32; 4],
}

impl Stream {
    /// The stream for one sample: a pure function of its three keys.
    pub fn new(key: u64, index: u64, seed: u64) -> Self {
        let state = mix64(key ^ mix64(seed.wrapping_add(0x9e37_79b9_7f4a_7c15)));
        let stream = mix64(index.wrapping_mul(0xd1b5_4a32_d192_ed03) ^ seed);
        Stream {
            pcg: Pcg32::new(state, stream),
            sobol: None,
        }
    }

    /// The stream of sample `index` of pixel `pixel`: its first [`SOBOL_DIMS`] draws are the
    /// sample's point of the pixel's Owen-scrambled Sobol sequence (scrambled by the pixel and
    /// the seed, and afresh every 2¹⁶ samples), the rest PCG32. Each point is uniform on the
    /// unit cube, so every estimate stays unbiased; over a pixel's samples the points are
    /// stratified, so a pixel's error falls faster than with independent draws — and the
    /// pixel's sample variance, which assumes independent samples, overstates it.
    pub fn pixel(pixel: u64, index: u64, seed: u64) -> Self {
        let mut st = Stream::new(pixel, index, seed);
        st.sobol = Some(SobolDims {
            index: (index & 0xffff) as u32,
            seed: mix64(pixel ^ mix64(seed ^ 0x5b0b_0100_dead_beef) ^ mix64(index >> 16)),
            dim: 0,
            block: [0.0; 4],
        });
        st
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        let fine = (self.pcg.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        match &mut self.sobol {
            Some(q) if q.dim < SOBOL_DIMS => {
                let k = (q.dim % 4) as usize;
                if k == 0 {
                    q.block = sobol_burley::sample_4d(q.index, 0, mix64(q.seed ^ u64::from(q.dim)) as u32);
                }
                q.dim += 1;
                // The point's coordinate is a multiple of 2⁻²³; the PCG draw spreads it over its
                // cell, so that the coordinate is uniform on [0, 1), not on a grid of 2²³.
                let u = f64::from(q.block[k]) + fine * (1.0 / (1u64 << 23) as f64);
                debug_assert!((0.0..=1.0).contains(&u), "Sobol draw {u}");
                u.min(1.0 - f64::EPSILON / 2.0)
            }
            _ => fine,
        }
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

    /// The first `n` draws of `st`.
    fn draws(mut st: Stream, n: usize) -> Vec<f64> {
        (0..n).map(|_| st.uniform()).collect()
    }

    /// The first `n` draws of sample `index`'s pixel stream.
    fn pixel_draws(pixel: u64, index: u64, seed: u64, n: usize) -> Vec<f64> {
        draws(Stream::pixel(pixel, index, seed), n)
    }

    /// Over one pixel's samples, over pixels at one sample index, and past the sequence's
    /// length of 2¹⁶, pairs of a pixel stream's draws — within a block of four, across blocks
    /// and past the Sobol dimensions — are uniform on the unit square.
    #[test]
    fn pixel_streams_are_uniform() {
        use crate::testing::{Chi2, sidak_alpha};
        // Within a block, across neighbouring blocks (also the same coordinate of two blocks:
        // blocks scrambled alike would put these on the diagonal), and past the Sobol dimensions.
        let pairs = [
            (0, 1),
            (2, 3),
            (3, 4),
            (1, 6),
            (0, 4),
            (1, 5),
            (0, 28),
            (28, 31),
            (31, 32),
            (40, 41),
        ];
        let sets: [(&str, Vec<Vec<f64>>); 3] = [
            (
                "one pixel's samples",
                (0..20_000).map(|i| pixel_draws(7, i, 3, 42)).collect(),
            ),
            (
                "pixels at sample 5",
                (0..20_000).map(|p| pixel_draws(p, 5, 3, 42)).collect(),
            ),
            (
                "samples 65 000 … 85 000",
                (65_000..85_000).map(|i| pixel_draws(7, i, 3, 42)).collect(),
            ),
        ];
        let alpha = sidak_alpha(0.01, pairs.len() * sets.len());
        for (what, draws) in &sets {
            for &(a, b) in &pairs {
                let samples: Vec<[f64; 2]> = draws.iter().map(|d| [d[a], d[b]]).collect();
                Chi2::new([0.0, 1.0], [0.0, 1.0], 13, 13).assert_fits(
                    &samples,
                    |_, _| 1.0,
                    alpha,
                    &format!("{what}, draws {a} and {b}"),
                );
            }
        }
        // Samples i and i + 2¹⁶ of one pixel come from scrambles of their own: their first draws
        // are independent (a sequence that repeated after 2¹⁶ would put them on the diagonal).
        let wrapped: Vec<[f64; 2]> = (0..20_000)
            .map(|i| [sets[0].1[i][0], pixel_draws(7, i as u64 + 65_536, 3, 1)[0]])
            .collect();
        Chi2::new([0.0, 1.0], [0.0, 1.0], 13, 13).assert_fits(&wrapped, |_, _| 1.0, 0.01, "samples i and i + 2^16");
        // Each Sobol coordinate's mean over 2¹⁴ samples of a pixel is 0.5 to within 1e-3 (a
        // scrambled net's mean errs by about 1/n; independent draws' by 2.3e-3): a draw scaled
        // or shifted by a few per mille fails.
        let n = 1 << 14;
        let draws: Vec<Vec<f64>> = (0..n).map(|i| pixel_draws(9, i, 4, SOBOL_DIMS as usize)).collect();
        for d in 0..SOBOL_DIMS as usize {
            let mean = draws.iter().map(|v| v[d]).sum::<f64>() / n as f64;
            assert!((mean - 0.5).abs() < 1e-3, "draw {d}: mean {mean} over {n} samples");
        }
        // The fill of the 2⁻²³ cells is uniform: the draws' position inside their cell.
        let cells: Vec<[f64; 2]> = draws
            .iter()
            .flat_map(|v| v.iter().map(|u| [(u * (1u64 << 23) as f64).fract(), 0.0]))
            .collect();
        Chi2::line([0.0, 1.0], 31).assert_fits(&cells, |_, _| 1.0, 0.01, "position inside the 2^-23 cell");
        // The draws fill the Sobol grid's cells of 2⁻²³: not one in a thousand lies on the grid.
        let on_grid = sets[0]
            .1
            .iter()
            .flat_map(|d| &d[..SOBOL_DIMS as usize])
            .filter(|u| (*u * (1u64 << 23) as f64).fract() == 0.0);
        assert!(on_grid.count() < 20_000 * SOBOL_DIMS as usize / 1000);
    }

    /// A pixel's Sobol draws are stratified over its samples: 256 samples estimate the area of a
    /// disk (a discontinuous integrand, the worst case of a pixel's edge) with a mean squared
    /// error over 64 pixels at least 5× below independent draws' (the scrambled net's error
    /// falls as n^-1.5, about 16× below at n = 256), in every block of dimensions; past the
    /// Sobol dimensions the draws are independent again.
    #[test]
    fn pixel_streams_stratify_a_pixels_samples() {
        let area = std::f64::consts::PI * 0.16; // radius 0.4 about (0.5, 0.5)
        let inside = |x: f64, y: f64| ((x - 0.5).powi(2) + (y - 0.5).powi(2) < 0.16) as u32 as f64;
        let mse = |dims: (usize, usize), pixel_stream: bool| {
            (0..64u64)
                .map(|p| {
                    let est = (0..256u64)
                        .map(|i| {
                            let st = if pixel_stream {
                                Stream::pixel(p, i, 11)
                            } else {
                                Stream::new(p, i, 11)
                            };
                            let d = draws(st, 36);
                            inside(d[dims.0], d[dims.1])
                        })
                        .sum::<f64>()
                        / 256.0;
                    (est - area).powi(2)
                })
                .sum::<f64>()
                / 64.0
        };
        for dims in [(0, 1), (2, 3), (12, 13), (28, 29)] {
            let (q, r) = (mse(dims, true), mse(dims, false));
            assert!(q < r / 5.0, "draws {dims:?}: Sobol MSE {q:.3e}, independent {r:.3e}");
        }
        // Draws 32 and 33 lie past the Sobol dimensions: no better than independent ones.
        let (q, r) = (mse((32, 33), true), mse((32, 33), false));
        assert!(q > r / 3.0, "draws 32, 33: {q:.3e} against {r:.3e}");
    }
}
