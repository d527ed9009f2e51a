//! The simplified Liu (1994) phase function `p(μ) = (a+1)(1+μ)^a / (2^{a+1}·2π)` with
//! `a = 2g/(1−g)` (Liu, Phys. Med. Biol. 39:1025; as in IceCube clsim). Mean cosine exactly
//! `g`; CDF `((1+μ)/2)^{a+1}`, so `μ = 2u^{(1−g)/(1+g)} − 1` (formulas.md §4). At `g = 0`
//! (`a = 0`) it is the isotropic `1/(4π)` everywhere, `μ = −1` included (`0⁰ = 1`).

use std::f64::consts::PI;

#[inline]
pub fn eval(g: f64, mu: f64) -> f64 {
    let a = 2.0 * g / (1.0 - g);
    // (a+1)(1+μ)^a/(2^{a+1}·2π) = (a+1)((1+μ)/2)^a/(4π): the base is in [0, 1], so large a
    // cannot overflow, and powf(0, 0) = 1 keeps g = 0 finite at μ = −1. A cosine rounded just
    // outside [−1, 1] (a dot product of unit vectors) is clamped rather than taken to NaN.
    let base = 0.5 * (1.0 + mu.clamp(-1.0, 1.0));
    (a + 1.0) * base.powf(a) / (4.0 * PI)
}

#[inline]
pub fn sample(g: f64, u: f64) -> f64 {
    (2.0 * u.powf((1.0 - g) / (1.0 + g)) - 1.0).clamp(-1.0, 1.0)
}
