//! The simplified Liu (1994) phase function `p(μ) = (a+1)(1+μ)^a / (2^{a+1}·2π)` with
//! `a = 2g/(1−g)` (Liu, Phys. Med. Biol. 39:1025; as in IceCube clsim). Mean cosine exactly
//! `g`; CDF `((1+μ)/2)^{a+1}`, so `μ = 2u^{(1−g)/(1+g)} − 1` (formulas.md §4).

use std::f64::consts::{LN_2, PI};

#[inline]
pub fn eval(g: f64, mu: f64) -> f64 {
    let a = 2.0 * g / (1.0 - g);
    // (1+μ)^a / 2^{a+1} as one exponential, so large a neither overflows nor underflows early.
    let log = a * mu.ln_1p() - (a + 1.0) * LN_2;
    (a + 1.0) * log.exp() / (2.0 * PI)
}

#[inline]
pub fn sample(g: f64, u: f64) -> f64 {
    (2.0 * u.powf((1.0 - g) / (1.0 + g)) - 1.0).clamp(-1.0, 1.0)
}
