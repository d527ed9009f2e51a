//! Rayleigh phase function `3(1+μ²)/(16π)`, sampled by exact inversion of its CDF
//! `(μ³ + 3μ + 4)/8` (Frisvad, JOSA A 28, 2011; formulas.md §4).

use std::f64::consts::PI;

#[inline]
pub fn eval(mu: f64) -> f64 {
    3.0 * (1.0 + mu * mu) / (16.0 * PI)
}

/// `z = 4u − 2`, `w = cbrt(|z| + sqrt(z² + 1))`, `μ = sign(z)(w − 1/w)`: the odd form avoids
/// cancellation for `u` near 0.
#[inline]
pub fn sample(u: f64) -> f64 {
    let z = 4.0 * u - 2.0;
    let w = (z.abs() + (z * z + 1.0).sqrt()).cbrt();
    ((w - 1.0 / w).copysign(z)).clamp(-1.0, 1.0)
}
