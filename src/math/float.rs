//! Small floating-point helpers: square roots kept inside their domain, opacity and its inverse
//! without cancellation, `1 - cos θ` for tiny angles.

/// `sqrt(max(x, 0))`: rounding can push a quantity that is mathematically ≥ 0 slightly below zero.
#[inline]
pub fn safe_sqrt(x: f64) -> f64 {
    x.max(0.0).sqrt()
}

/// Opacity `1 - exp(-tau)` without cancellation for small `tau`.
#[inline]
pub fn opacity(tau: f64) -> f64 {
    -(-tau).exp_m1()
}

/// Optical depth at which the opacity `1 - exp(-tau)` equals `o` (inverse of [`opacity`]).
/// `o` must lie in `[0, 1)`.
#[inline]
pub fn opacity_to_tau(o: f64) -> f64 {
    -(-o).ln_1p()
}

/// `1 - cos(theta)` computed as `2 sin²(theta/2)`, exact for tiny cones.
#[inline]
pub fn one_minus_cos(theta: f64) -> f64 {
    let s = (0.5 * theta).sin();
    2.0 * s * s
}
