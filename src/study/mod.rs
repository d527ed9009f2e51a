//! Studies: the convergence study (`dusk converge`) and equal-time comparisons
//! (`dusk compare`) against a deterministic reference image, with CSV, JSON and plots.

pub mod compare;
pub mod converge;
pub mod plot;
pub mod reference_image;

use crate::film::Film;

/// Mean absolute error and root-mean-square error of a film's pixel means against a reference
/// image (linear sRGB), over all pixels and channels.
pub fn image_errors(film: &Film, reference: &[[f64; 3]]) -> (f64, f64) {
    assert_eq!(film.pixels.len(), reference.len(), "image and reference sizes differ");
    let (mut abs, mut sq) = (0.0, 0.0);
    for (p, r) in film.pixels.iter().zip(reference) {
        for c in 0..3 {
            let d = p.mean[c] - r[c];
            abs += d.abs();
            sq += d * d;
        }
    }
    let n = 3.0 * reference.len() as f64;
    (abs / n, (sq / n).sqrt())
}

/// The share of the image's variance (sum over pixels of the variance of the pixel mean,
/// averaged over channels) carried by its brightest 0.1 % of pixels (at least one): near 0.001
/// for even noise, near 1 when a few fireflies dominate.
pub fn firefly_share(film: &Film) -> f64 {
    let var = |p: &crate::film::PixelStats| p.stderr().iter().map(|s| s * s).sum::<f64>() / 3.0;
    let total: f64 = film.pixels.iter().map(var).sum();
    if total <= 0.0 {
        return 0.0;
    }
    brightest(film).iter().map(|&i| var(&film.pixels[i])).sum::<f64>() / total
}

/// The same pixels' share of the image's squared error against `reference` (linear sRGB, summed
/// over channels): the realised error, honest whatever the pixel sampler (a Sobol render's
/// sample variance overstates its error, and not alike in every pixel).
pub fn firefly_error_share(film: &Film, reference: &[[f64; 3]]) -> f64 {
    assert_eq!(film.pixels.len(), reference.len(), "image and reference sizes differ");
    let err = |i: usize| {
        (0..3)
            .map(|c| (film.pixels[i].mean[c] - reference[i][c]).powi(2))
            .sum::<f64>()
    };
    let total: f64 = (0..reference.len()).map(err).sum();
    if total <= 0.0 {
        return 0.0;
    }
    brightest(film).iter().map(|&i| err(i)).sum::<f64>() / total
}

/// The film's brightest 0.1 % of pixels (at least one), by the luminance of their means.
fn brightest(film: &Film) -> Vec<usize> {
    let mut order: Vec<usize> = (0..film.pixels.len()).collect();
    let lum = |i: usize| crate::film::tonemap::luminance(film.pixels[i].mean);
    order.sort_by(|&a, &b| lum(b).total_cmp(&lum(a)));
    order.truncate(film.pixels.len().div_ceil(1000));
    order
}

/// Parses a comma-separated sampler list.
pub fn parse_samplers(list: &str) -> Result<Vec<crate::distance::DistanceSamplerKind>, String> {
    let v: Vec<_> = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(crate::distance::DistanceSamplerKind::parse)
        .collect::<Result<_, _>>()?;
    if v.is_empty() {
        return Err(format!(
            "--samplers: name at least one sampler (allowed are {})",
            crate::distance::DistanceSamplerKind::allowed()
        ));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::film::PixelStats;

    #[test]
    fn firefly_share_sees_a_dominant_pixel() {
        let mut film = Film::new(100, 20);
        for (i, p) in film.pixels.iter_mut().enumerate() {
            for k in 0..4 {
                let v = 1.0 + 0.1 * ((i + k) % 3) as f64;
                p.add([v, v, v]);
            }
        }
        let even = firefly_share(&film);
        assert!(even < 0.01, "{even}");
        // One pixel with a huge sample: bright and noisy.
        film.pixels[7] = PixelStats::default();
        for v in [1.0, 1.0, 1.0, 1000.0] {
            film.pixels[7].add([v, v, v]);
        }
        assert!(firefly_share(&film) > 0.99);
    }

    /// The error share sees where the realised error lies among the brightest pixels: near 1
    /// when the brightest pixel carries it, near 0 when a dim pixel does, about 1/1000 when every
    /// pixel is off alike.
    #[test]
    fn firefly_error_share_follows_the_error() {
        let mut film = Film::new(100, 20);
        for (i, p) in film.pixels.iter_mut().enumerate() {
            // Pixel 7 the brightest, pixel 8 the dimmest.
            let v = match i {
                7 => 10.0,
                8 => 0.5,
                _ => 1.0,
            };
            p.add([v, v, v]);
        }
        let off = |k: usize, by: f64| -> Vec<[f64; 3]> {
            film.pixels
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let d = if i == k { by } else { 0.01 };
                    p.mean.map(|m| m - d)
                })
                .collect()
        };
        // The brightest pixel (7) off by 1, the rest by 0.01; the two brightest of 2000 carry
        // (1 + 1e-4) / (1 + 1999 × 1e-4).
        let bright = firefly_error_share(&film, &off(7, 1.0));
        assert!((bright - 1.0001 / 1.1999).abs() < 1e-9, "{bright}");
        // The dimmest pixel (8) off by 1 instead: the brightest carry only their 0.01s.
        let dim = firefly_error_share(&film, &off(8, 1.0));
        assert!(dim < 1e-3, "{dim}");
        // Every pixel off alike: the two brightest of 2000 carry 1/1000.
        let even = firefly_error_share(&film, &off(0, 0.01));
        assert!((even - 1e-3).abs() < 1e-12, "{even}");
    }
}
