//! Henyey-Greenstein phase function (Henyey & Greenstein 1941) and its exact inverse-CDF
//! sampler (formulas.md §4). Mean cosine `g`.

use std::f64::consts::PI;

#[inline]
pub fn eval(g: f64, mu: f64) -> f64 {
    let d = 1.0 + g * g - 2.0 * g * mu;
    (1.0 - g * g) / (4.0 * PI * d * d.sqrt())
}

/// Inverse CDF, `μ = (1 + g² − ((1 − g²)/(1 − g + 2gu))²)/(2g)`; uniform for `|g| < 1e-4`,
/// where the formula cancels and the function is isotropic to 4e-4.
#[inline]
pub fn sample(g: f64, u: f64) -> f64 {
    if g.abs() < 1e-4 {
        return 2.0 * u - 1.0;
    }
    let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
    ((1.0 + g * g - s * s) / (2.0 * g)).clamp(-1.0, 1.0)
}
