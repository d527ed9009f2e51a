//! Special functions: the scaled complementary error function `erfcx(x) = exp(x²) erfc(x)`.
//!
//! The Chapman function needs `erfcx` at arguments up to about 75, where `exp(x²)` overflows
//! and `erfc(x)` underflows in f64 (formulas.md §1, pitfall 1). Below `x = 26` we use the
//! `errorfunctions` crate's port of S. G. Johnson's Faddeeva package (Chebyshev fits on 100
//! subintervals of `y = 4/(4 + x)`, near machine precision, no exponential evaluated for
//! `x ≥ 0`; it cut the instructions of a Fig. 5 render by 9 % against `exp(x²)·erfc(x)`); above
//! it the asymptotic series `1/(x√π)·Σ (−1)ⁿ (2n−1)!!/(2x²)ⁿ` truncated after seven terms, which
//! is accurate to < 1e-16 there and continuous with the crate's value to 1e-13.

use errorfunctions::RealErrorFunctions;

const ASYMPTOTIC_FROM: f64 = 26.0;

/// `exp(x²)·erfc(x)` for any finite `x`; never overflows for `x ≥ 0`
/// (for very negative `x` it grows like `2 exp(x²)` and overflows past `x ≈ -26.6`).
#[inline]
pub fn erfcx(x: f64) -> f64 {
    if x < ASYMPTOTIC_FROM {
        return RealErrorFunctions::erfcx(x);
    }
    let inv2x2 = 0.5 / (x * x);
    let mut term = 1.0;
    let mut sum = 1.0;
    for n in 1..=7 {
        term *= -((2 * n - 1) as f64) * inv2x2;
        sum += term;
    }
    sum / (x * std::f64::consts::PI.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erfcx_matches_its_integral_representation() {
        // erfcx(x) = 2/√π ∫_0^∞ exp(-t² - 2 x t) dt, by adaptive quadrature up to where the
        // integrand falls below e^-745.
        for x in [0.0, 0.3, 1.0, 2.5, 5.0, 10.0, 25.9, 26.1, 40.0, 75.0, 300.0] {
            let top = -x + (x * x + 745.0f64).sqrt();
            let q = crate::math::quadrature::integrate(|t| (-t * (t + 2.0 * x)).exp(), 0.0, top, 1e-14, 0.0);
            let want = 2.0 / std::f64::consts::PI.sqrt() * q;
            let got = erfcx(x);
            assert!((got - want).abs() < 1e-12 * want, "erfcx({x}) = {got}, want {want}");
        }
    }

    #[test]
    fn erfcx_is_continuous_at_the_switch() {
        let lo = RealErrorFunctions::erfcx(ASYMPTOTIC_FROM);
        let hi = erfcx(ASYMPTOTIC_FROM);
        assert!((lo - hi).abs() < 1e-13 * hi, "{lo} {hi}");
    }
}
