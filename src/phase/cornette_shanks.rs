//! Cornette-Shanks phase function (Cornette & Shanks, Appl. Opt. 31, 1992; in the form used by
//! Bruneton & Neyret 2008):
//! `p(μ) = 3(1−g²)(1+μ²) / (8π(2+g²)(1+g²−2gμ)^{3/2})`, mean cosine `3g(4+g²)/(5(2+g²))`.
//!
//! Sampled exactly by inverting its CDF, which has a closed form. With `a = 1+g²`, `b = 2g`,
//! `w = a − bμ`:
//! `∫(1+μ²) w^{-3/2} dμ = G(μ) = (2(a²+b²)/√w + 4a√w − (2/3)w^{3/2}) / b³`.
//! The CDF `(G(μ) − G(−1))/(G(1) − G(−1))` is inverted by bracketed Newton iteration from the
//! Henyey-Greenstein inverse as a first guess. For `|g| < 0.05` the `1/b³` form cancels, and
//! the CDF is instead integrated by a 24-point Gauss-Legendre rule (the integrand is then a
//! near-polynomial).

use crate::math::quadrature::gauss_legendre_24;
use std::f64::consts::PI;

#[inline]
pub fn eval(g: f64, mu: f64) -> f64 {
    let d = 1.0 + g * g - 2.0 * g * mu;
    3.0 * (1.0 - g * g) * (1.0 + mu * mu) / (8.0 * PI * (2.0 + g * g) * d * d.sqrt())
}

/// CDF in `μ` (probability of a cosine below `mu`).
pub fn cdf(g: f64, mu: f64) -> f64 {
    if g.abs() < 0.05 {
        let (x, w) = gauss_legendre_24();
        let h = 0.5 * (mu + 1.0);
        let s: f64 = x.iter().zip(w).map(|(x, w)| w * eval(g, -1.0 + h * (x + 1.0))).sum();
        return (2.0 * PI * h * s).clamp(0.0, 1.0);
    }
    let a = 1.0 + g * g;
    let b = 2.0 * g;
    let big_g = |m: f64| {
        let w = (a - b * m).max(0.0);
        let sw = w.sqrt();
        2.0 * (a * a + b * b) / sw + 4.0 * a * sw - (2.0 / 3.0) * w * sw
    };
    ((big_g(mu) - big_g(-1.0)) / (big_g(1.0) - big_g(-1.0))).clamp(0.0, 1.0)
}

pub fn sample(g: f64, u: f64) -> f64 {
    // Bracketed Newton on cdf(μ) − u, with dcdf/dμ = 2π p(μ).
    let (mut lo, mut hi) = (-1.0f64, 1.0f64);
    let mut mu = super::henyey_greenstein::sample(g, u);
    for _ in 0..100 {
        let f = cdf(g, mu) - u;
        if f < 0.0 {
            lo = mu;
        } else {
            hi = mu;
        }
        if f.abs() < 1e-14 || hi - lo < 1e-15 {
            break;
        }
        let step = f / (2.0 * PI * eval(g, mu));
        let next = mu - step;
        mu = if next > lo && next < hi && step.is_finite() {
            next
        } else {
            0.5 * (lo + hi)
        };
    }
    mu.clamp(-1.0, 1.0)
}
