//! The film: accumulates spectral samples per pixel as linear sRGB (via CIE 1931 XYZ), as exact
//! mergeable sums of the value and its square ([`sums`]: pairwise over one fixed tree of sample
//! indices, so a render split by samples and merged is bit-identical to one done in one go),
//! and writes OpenEXR (final and partial) and tone-mapped PNG images.
//!
//! A spectral sample with radiances `L_j` at wavelengths `λ_j` drawn with pdfs `p_j` becomes
//! `XYZ = (1/N) Σ_j L_j (x̄, ȳ, z̄)(λ_j) / p_j / ∫ȳ` — normalised so that a spectrally flat
//! radiance of 1 W m⁻² sr⁻¹ nm⁻¹ has Y = 1 — and then linear sRGB (Rec. 709 primaries, D65).
//! A monochromatic render stores the radiance itself in all three channels.

pub mod exr_io;
pub mod partial;
pub mod png_io;
pub mod sums;
pub mod tonemap;

use crate::spectral::color::xyz_to_linear_srgb;
use crate::spectral::table::{cie_xyz, cie_y_integral};
use crate::spectral::{N_LAMBDA, SampledSpectrum, SampledWavelengths};
use sums::{SampleSums, VALUES_LAYERED, VALUES_TOTAL};

/// Statistics of one pixel (linear sRGB): count, mean and sum of squared deviations. A film's
/// are resolved from its exact sums ([`PixelStats::from_sums`]); [`PixelStats::add`] (Welford)
/// serves code that accumulates outside a film.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelStats {
    pub n: u32,
    pub mean: [f64; 3],
    /// Sum of squared deviations from the mean.
    pub m2: [f64; 3],
}

impl PixelStats {
    /// From `n` samples' sums of the value and of its square: mean `Σx/n`, squared deviations
    /// `Σx² − Σx·mean` (clamped at 0 against rounding). Zero for `n = 0`.
    pub fn from_sums(n: u32, sum: [f64; 3], sum_sq: [f64; 3]) -> Self {
        if n == 0 {
            return PixelStats::default();
        }
        let mean = sum.map(|s| s / n as f64);
        PixelStats {
            n,
            mean,
            m2: std::array::from_fn(|c| (sum_sq[c] - sum[c] * mean[c]).max(0.0)),
        }
    }

    /// Adds one sample (Welford's running update).
    #[inline]
    pub fn add(&mut self, rgb: [f64; 3]) {
        self.n += 1;
        let n = self.n as f64;
        for c in 0..3 {
            let d = rgb[c] - self.mean[c];
            self.mean[c] += d / n;
            self.m2[c] += d * (rgb[c] - self.mean[c]);
        }
    }

    /// Standard error of the mean per channel (0 with fewer than two samples), from the sample
    /// variance: exact in expectation for independent samples, an overstatement for the
    /// stratified ones of the Sobol pixel sampler.
    pub fn stderr(&self) -> [f64; 3] {
        if self.n < 2 {
            return [0.0; 3];
        }
        let n = self.n as f64;
        self.m2.map(|m| (m / (n - 1.0) / n).sqrt())
    }
}

/// Linear sRGB of one spectral sample.
#[inline]
pub fn sample_to_rgb(wl: &SampledWavelengths, l: SampledSpectrum) -> [f64; 3] {
    if wl.is_monochromatic() {
        let v = l[0];
        return [v, v, v];
    }
    let mut xyz = [0.0; 3];
    for j in 0..N_LAMBDA {
        if wl.pdf[j] > 0.0 && l[j] != 0.0 {
            let cmf = cie_xyz(wl.lambda[j]);
            for c in 0..3 {
                xyz[c] += l[j] * cmf[c] / wl.pdf[j];
            }
        }
    }
    let norm = 1.0 / (N_LAMBDA as f64 * cie_y_integral());
    xyz_to_linear_srgb(xyz.map(|v| v * norm))
}

/// Most memory the film of one render may take (bytes): the statistics of every pixel and
/// layer, plus the image buffers written at the end. Scenes are checked against it before
/// anything is allocated.
pub const FILM_MEMORY_BUDGET: u64 = 8 << 30;

/// Which layers a film keeps besides the total.
pub const LAYER_NAMES: [&str; 3] = ["direct", "single", "multiple"];

/// An image of pixel statistics, row-major from the top-left. The film decides the path's
/// wavelengths (the visible spectrum by hero-wavelength sampling, or one wavelength) and turns
/// spectral estimates into linear sRGB; with layers it accumulates the directly seen light,
/// single and multiple scattering separately (none derived by subtraction).
///
/// `sums` holds the samples themselves (exact, mergeable); `pixels` and `layers` are resolved
/// from them by [`Film::resolve`] after every render pass or merge, and are what images are
/// written from.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    /// Render this one wavelength (nm) instead of the visible spectrum.
    pub wavelength_nm: Option<f64>,
    /// Statistics of the total radiance.
    pub pixels: Vec<PixelStats>,
    /// Statistics of each layer of [`LAYER_NAMES`], if kept.
    pub layers: Option<Vec<[PixelStats; 3]>>,
    /// The per-pixel sums of every sample value and its square, total then layers.
    pub sums: SampleSums,
}

impl Film {
    /// A spectral film without layers.
    pub fn new(width: u32, height: u32) -> Self {
        Film {
            width,
            height,
            wavelength_nm: None,
            pixels: vec![PixelStats::default(); width as usize * height as usize],
            layers: None,
            sums: SampleSums::new(VALUES_TOTAL),
        }
    }

    /// Bytes a film of `spp` samples per pixel and its output images take per pixel: the sums
    /// of a render of `[0, spp)` at their peak while it runs in passes (the nodes before and
    /// after the pass, [`sums::peak_pass_nodes`]), the
    /// resolved statistics of the total and, if `layered`, of the three layers; the EXR's float
    /// channels and the PNG's bytes.
    pub fn bytes_per_pixel(layered: bool, spp: u32) -> u64 {
        Self::bytes_per_pixel_with_nodes(layered, sums::peak_pass_nodes(spp))
    }

    /// [`Film::bytes_per_pixel`] for sums of `nodes` tree nodes (a partial render's range).
    pub fn bytes_per_pixel_with_nodes(layered: bool, nodes: u64) -> u64 {
        let stats = std::mem::size_of::<PixelStats>() as u64 * if layered { 4 } else { 1 };
        let k = if layered { VALUES_LAYERED } else { VALUES_TOTAL } as u64;
        let channels = if layered { 16 } else { 7 };
        nodes * k * 8 + stats + 4 * channels + 3
    }

    /// Whether a `width × height` film whose sums hold `nodes` tree nodes per pixel fits in
    /// [`FILM_MEMORY_BUDGET`]; `Err` gives the bytes it would need.
    pub fn check_budget(width: u32, height: u32, layered: bool, nodes: u64) -> Result<(), u64> {
        let bytes = (width as u64 * height as u64).saturating_mul(Self::bytes_per_pixel_with_nodes(layered, nodes));
        if bytes > FILM_MEMORY_BUDGET { Err(bytes) } else { Ok(()) }
    }

    /// Values per sample in [`Film::sums`]: [`VALUES_TOTAL`], or [`VALUES_LAYERED`] with layers.
    pub fn values_per_sample(&self) -> usize {
        if self.layers.is_some() {
            VALUES_LAYERED
        } else {
            VALUES_TOTAL
        }
    }

    /// Recomputes `pixels` (and `layers`) from `sums`: each pixel's left fold of its nodes
    /// (see [`sums`]), then mean and squared deviations.
    pub fn resolve(&mut self) {
        use rayon::prelude::*;
        let k = self.sums.k;
        assert_eq!(k, self.values_per_sample(), "film sums and layers disagree");
        let n = u32::try_from(self.sums.samples()).expect("at most 2^32 − 1 samples per pixel");
        let sums = &self.sums;
        let stats =
            |v: &[f64], o: usize| PixelStats::from_sums(n, [v[o], v[o + 1], v[o + 2]], [v[o + 3], v[o + 4], v[o + 5]]);
        self.pixels.par_iter_mut().enumerate().for_each(|(i, p)| {
            let mut t = [0.0; VALUES_LAYERED];
            sums::fold(sums.pixel(i), k, &mut t);
            *p = stats(&t, 0);
        });
        if let Some(layers) = self.layers.as_mut() {
            layers.par_iter_mut().enumerate().for_each(|(i, l)| {
                let mut t = [0.0; VALUES_LAYERED];
                sums::fold(sums.pixel(i), k, &mut t);
                *l = [stats(&t, 6), stats(&t, 12), stats(&t, 18)];
            });
        }
    }

    /// This film at one wavelength (`Some`) or over the visible spectrum (`None`).
    pub fn with_wavelength(mut self, wavelength_nm: Option<f64>) -> Self {
        self.wavelength_nm = wavelength_nm;
        self
    }

    /// This film, keeping the direct, single and multiple layers if `layered`.
    pub fn with_layers(mut self, layered: bool) -> Self {
        self.layers = layered.then(|| vec![[PixelStats::default(); 3]; self.pixels.len()]);
        self.sums = SampleSums::new(self.values_per_sample());
        self
    }

    /// The wavelengths of one path from one uniform number.
    #[inline]
    pub fn sample_wavelengths(&self, u: f64) -> SampledWavelengths {
        match self.wavelength_nm {
            Some(l) => SampledWavelengths::monochromatic(l),
            None => SampledWavelengths::sample_visible(u),
        }
    }

    /// Pixel means as linear sRGB.
    pub fn rgb(&self) -> Vec<[f64; 3]> {
        self.pixels.iter().map(|p| p.mean).collect()
    }

    /// The summed luminance of each layer's pixel means (`None` without layers).
    pub fn layer_luminance(&self) -> Option<[f64; 3]> {
        let layers = self.layers.as_ref()?;
        let mut sum = [0.0; 3];
        for px in layers {
            for (s, p) in sum.iter_mut().zip(px) {
                *s += tonemap::luminance(p.mean);
            }
        }
        Some(sum)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Stream;

    #[test]
    fn welford_matches_two_pass() {
        let mut p = PixelStats::default();
        let xs = [1.0, 4.0, 2.0, 8.0, 5.0];
        for x in xs {
            p.add([x, 2.0 * x, 0.0]);
        }
        let mean = xs.iter().sum::<f64>() / 5.0;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 4.0;
        assert!((p.mean[0] - mean).abs() < 1e-12 && (p.stderr()[0] - (var / 5.0).sqrt()).abs() < 1e-12);
        assert!((p.stderr()[1] - 2.0 * (var / 5.0).sqrt()).abs() < 1e-12);
    }

    /// Spectral white furnace: a flat spectrum of 1 averages to Y = 1 and to the sRGB of the
    /// equal-energy white (X = Y = Z = 1) under hero-wavelength sampling.
    #[test]
    fn flat_spectrum_averages_to_equal_energy_white() {
        let mut s = Stream::new(1, 2, 3);
        let mut p = PixelStats::default();
        let n = 200_000;
        let mut y = 0.0;
        for _ in 0..n {
            let wl = SampledWavelengths::sample_visible(s.uniform());
            let rgb = sample_to_rgb(&wl, SampledSpectrum::splat(1.0));
            p.add(rgb);
            y += 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
        }
        let want = xyz_to_linear_srgb([1.0, 1.0, 1.0]);
        for c in 0..3 {
            assert!(
                (p.mean[c] - want[c]).abs() < 4.0 * p.stderr()[c] + 2e-3,
                "{:?} vs {want:?}",
                p.mean
            );
        }
        assert!((y / n as f64 - 1.0).abs() < 0.01);
    }
}
