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
    let err = |i: usize| squared_error(film, reference, i);
    let total: f64 = (0..reference.len()).map(err).sum();
    if total <= 0.0 {
        return 0.0;
    }
    brightest(film).iter().map(|&i| err(i)).sum::<f64>() / total
}

/// Fireflies wherever they lie: the share of the image's summed squared *relative* error
/// against `reference` carried by the 0.1 % of pixels (at least one) whose relative error is
/// largest. A pixel's relative error is `Σ_c (m_c − r_c)² / max(Σ_c r_c², f²)`, with the floor
/// `f` a hundredth of the reference's mean `√(Σ_c r_c²)`, so that a nearly black pixel is not
/// judged by its relative error alone. Unlike [`firefly_share`] and [`firefly_error_share`] it
/// does not depend on how the image's brightness is spread: noise of the same relative size in
/// every pixel gives about 0.012 (the largest 0.1 % of Gaussian noise's squares),
/// a few pixels far off their value give near 1, however bright or dim those pixels are.
pub fn firefly_relative_share(film: &Film, reference: &[[f64; 3]]) -> f64 {
    assert_eq!(film.pixels.len(), reference.len(), "image and reference sizes differ");
    let norm2 = |r: &[f64; 3]| r.iter().map(|c| c * c).sum::<f64>();
    let floor = 0.01 * reference.iter().map(|r| norm2(r).sqrt()).sum::<f64>() / reference.len().max(1) as f64;
    let mut rel: Vec<f64> = (0..reference.len())
        .map(|i| {
            let scale = norm2(&reference[i]).max(floor * floor);
            if scale > 0.0 {
                squared_error(film, reference, i) / scale
            } else {
                0.0
            }
        })
        .collect();
    let total: f64 = rel.iter().sum();
    if total <= 0.0 {
        return 0.0;
    }
    rel.sort_by(|a, b| b.total_cmp(a));
    rel[..reference.len().div_ceil(1000)].iter().sum::<f64>() / total
}

/// Pixel `i`'s squared error against `reference`, summed over the channels.
fn squared_error(film: &Film, reference: &[[f64; 3]], i: usize) -> f64 {
    (0..3).map(|c| (film.pixels[i].mean[c] - reference[i][c]).powi(2)).sum()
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

    /// The relative share finds a firefly wherever it lies and does not depend on how the
    /// image's brightness is spread: the same relative noise on a flat image and on one whose
    /// halves differ 30× gives the same share, near Gaussian noise's (about 0.012 for the
    /// largest 2 of 2000 squares); one dim pixel six times its value takes most of it, where
    /// the brightest pixels' share of the error does not move; a nearly black pixel off by its own
    /// value does not count as wrong as a firefly.
    #[test]
    fn firefly_relative_share_finds_fireflies_wherever_they_lie() {
        let mut rng = crate::sampling::Stream::new(7, 0, 0);
        let noise: Vec<f64> = (0..2000)
            .map(|_| {
                let [u, v] = rng.uniform2();
                (-2.0 * (1.0 - u).ln()).sqrt() * (std::f64::consts::TAU * v).cos()
            })
            .collect();
        let image = |value: &dyn Fn(usize) -> f64, firefly: Option<usize>| {
            let mut film = Film::new(100, 20);
            let mut reference = Vec::new();
            for (i, p) in film.pixels.iter_mut().enumerate() {
                let r = value(i);
                let m = if firefly == Some(i) {
                    6.0 * r
                } else {
                    r * (1.0 + 0.05 * noise[i])
                };
                p.add([m, m, m]);
                reference.push([r; 3]);
            }
            (film, reference)
        };
        let flat = |_: usize| 1.0;
        let spread = |i: usize| if i < 1000 { 30.0 } else { 1.0 };
        let (f, r) = image(&flat, None);
        let even = firefly_relative_share(&f, &r);
        let (f, r) = image(&spread, None);
        let even_spread = firefly_relative_share(&f, &r);
        assert!((0.005..0.03).contains(&even), "{even}");
        assert!((even - even_spread).abs() < 1e-9, "{even} vs {even_spread}");
        // A firefly in a dim pixel: most of the relative error, none of the brightest pixels'.
        let (f, r) = image(&spread, Some(1500));
        // Its squared relative error 25 against the rest's 1999 × 0.05² ≈ 5.
        let rel = firefly_relative_share(&f, &r);
        assert!(rel > 0.8, "{rel}");
        // The brightest pixels' share of the error is what it was without it.
        let abs = firefly_error_share(&f, &r);
        let (f0, r0) = image(&spread, None);
        let abs0 = firefly_error_share(&f0, &r0);
        assert!((abs - abs0).abs() < 0.1 * abs0, "{abs} vs {abs0}");
        // A nearly black reference pixel off by its own value is judged against the floor
        // (without it, its relative error 1 would be a sixth of the total).
        let (mut f, mut r) = image(&spread, None);
        r[3] = [1e-6; 3];
        f.pixels[3] = PixelStats::default();
        f.pixels[3].add([2e-6; 3]);
        let black = firefly_relative_share(&f, &r);
        assert!((black - even_spread).abs() < 0.002, "{black} vs {even_spread}");
    }
}
