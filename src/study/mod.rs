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

/// Parses a comma-separated sampler list.
pub fn parse_samplers(list: &str) -> Result<Vec<crate::distance::DistanceSamplerKind>, String> {
    let v: Vec<_> = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(crate::distance::DistanceSamplerKind::parse)
        .collect::<Result<_, _>>()?;
    if v.is_empty() {
        return Err("--samplers: name at least one sampler (free-flight, nds, shadow-aware)".into());
    }
    Ok(v)
}
