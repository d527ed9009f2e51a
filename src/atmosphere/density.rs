//! Density profiles: the relative density `ρ(h)` (dimensionless, 1 at the profile's reference)
//! of one constituent as a function of altitude `h` above the planet's radius (m), and its
//! column `∫ ρ ds` (m) along a ray segment.
//!
//! * `exponential`: `ρ = exp(−(h − h_ref)/H)` between optional bottom and top altitudes;
//!   column by the Chapman function ([`super::chapman`]).
//! * `constant`: `ρ = 1` between a bottom and a top altitude; column = path length inside.
//! * `tent`: piecewise linear, 0 at the bottom, 1 at the peak, 0 at the top (ozone); column
//!   by 7-point Gauss-Legendre on pieces split where the ray crosses the kinks and at its
//!   periapsis, where the integrand is smooth (error below 1e-13 relative).

use super::chapman::exponential_column;
use crate::math::quadrature::gauss_legendre_7;
use crate::math::ray::radius_mu;
use crate::math::sphere::clip_to_shell;
use serde::{Deserialize, Serialize};

fn neg_inf() -> f64 {
    f64::NEG_INFINITY
}
fn pos_inf() -> f64 {
    f64::INFINITY
}

/// How one constituent's density varies with altitude.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum DensityProfile {
    Exponential {
        scale_height_m: f64,
        #[serde(default)]
        reference_altitude_m: f64,
        #[serde(default = "neg_inf")]
        bottom_altitude_m: f64,
        #[serde(default = "pos_inf")]
        top_altitude_m: f64,
    },
    Constant {
        bottom_altitude_m: f64,
        top_altitude_m: f64,
    },
    Tent {
        bottom_altitude_m: f64,
        peak_altitude_m: f64,
        top_altitude_m: f64,
    },
}

impl DensityProfile {
    /// An unbounded exponential layer with reference density at sea level.
    pub fn exponential(scale_height_m: f64) -> Self {
        DensityProfile::Exponential {
            scale_height_m,
            reference_altitude_m: 0.0,
            bottom_altitude_m: f64::NEG_INFINITY,
            top_altitude_m: f64::INFINITY,
        }
    }

    /// Checks the parameters; the message names the field, its value and what is allowed.
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            DensityProfile::Exponential {
                scale_height_m,
                bottom_altitude_m,
                top_altitude_m,
                ..
            } => {
                if !(scale_height_m > 0.0 && scale_height_m.is_finite()) {
                    return Err(format!(
                        "scale_height_m = {scale_height_m}: must be a positive number of metres"
                    ));
                }
                if !(bottom_altitude_m < top_altitude_m) {
                    return Err(format!(
                        "bottom_altitude_m = {bottom_altitude_m} must be below top_altitude_m = {top_altitude_m}"
                    ));
                }
            }
            DensityProfile::Constant {
                bottom_altitude_m,
                top_altitude_m,
            } => {
                if !(bottom_altitude_m < top_altitude_m) || !top_altitude_m.is_finite() {
                    return Err(format!(
                        "bottom_altitude_m = {bottom_altitude_m} must be below a finite top_altitude_m = {top_altitude_m}"
                    ));
                }
            }
            DensityProfile::Tent {
                bottom_altitude_m,
                peak_altitude_m,
                top_altitude_m,
            } => {
                if !(bottom_altitude_m < peak_altitude_m && peak_altitude_m < top_altitude_m)
                    || !top_altitude_m.is_finite()
                {
                    return Err(format!(
                        "need bottom_altitude_m < peak_altitude_m < top_altitude_m, got {bottom_altitude_m}, {peak_altitude_m}, {top_altitude_m}"
                    ));
                }
            }
        }
        Ok(())
    }

    /// Altitude range (m) where the density can be non-zero.
    pub fn altitude_range(&self) -> (f64, f64) {
        match *self {
            DensityProfile::Exponential {
                bottom_altitude_m,
                top_altitude_m,
                ..
            }
            | DensityProfile::Constant {
                bottom_altitude_m,
                top_altitude_m,
            }
            | DensityProfile::Tent {
                bottom_altitude_m,
                top_altitude_m,
                ..
            } => (bottom_altitude_m, top_altitude_m),
        }
    }

    /// Relative density at altitude `h` (m); layers are half-open, `[bottom, top)`, so stacked
    /// layers do not count their shared boundary twice.
    #[inline]
    pub fn density(&self, h: f64) -> f64 {
        self.density_and_slope(h).0
    }

    /// Relative density at altitude `h` and its derivative `dρ/dh` (m⁻¹).
    #[inline]
    pub fn density_and_slope(&self, h: f64) -> (f64, f64) {
        let (lo, hi) = self.altitude_range();
        if h < lo || h >= hi {
            return (0.0, 0.0);
        }
        match *self {
            DensityProfile::Exponential {
                scale_height_m,
                reference_altitude_m,
                ..
            } => {
                let d = (-(h - reference_altitude_m) / scale_height_m).exp();
                (d, -d / scale_height_m)
            }
            DensityProfile::Constant { .. } => (1.0, 0.0),
            DensityProfile::Tent {
                bottom_altitude_m: b,
                peak_altitude_m: p,
                top_altitude_m: t,
            } => {
                if h <= p {
                    ((h - b) / (p - b), 1.0 / (p - b))
                } else {
                    ((t - h) / (t - p), -1.0 / (t - p))
                }
            }
        }
    }

    /// `∫ρ(h(s)) ds` (m) over the segment `[0, len]` of a ray from radius `r0` with zenith
    /// cosine `mu0`, for a planet of radius `planet_r` (altitudes are `r − planet_r`).
    pub fn column(&self, r0: f64, mu0: f64, len: f64, planet_r: f64) -> f64 {
        if len <= 0.0 {
            return 0.0;
        }
        let (lo, hi) = self.altitude_range();
        let (n, pieces) = clip_to_shell(r0, mu0, 0.0, len, (planet_r + lo).max(0.0), planet_r + hi);
        let mut total = 0.0;
        for &(a, b) in &pieces[..n] {
            total += match *self {
                DensityProfile::Exponential {
                    scale_height_m,
                    reference_altitude_m,
                    ..
                } => {
                    // Re-base the ray at the piece's start so the column formula sees [0, b − a].
                    let (ra, mua) = radius_mu(r0, mu0, a);
                    exponential_column(ra, mua, b - a, planet_r + reference_altitude_m, scale_height_m)
                }
                DensityProfile::Constant { .. } => b - a,
                DensityProfile::Tent { peak_altitude_m, .. } => {
                    self.tent_column(r0, mu0, a, b, planet_r, planet_r + peak_altitude_m)
                }
            };
        }
        total
    }

    fn tent_column(&self, r0: f64, mu0: f64, a: f64, b: f64, planet_r: f64, r_peak: f64) -> f64 {
        // Split at the periapsis and where the ray crosses the peak radius.
        let mut cuts = [a, b, a, a, a];
        let mut n = 2;
        let tp = -r0 * mu0;
        if tp > a && tp < b {
            cuts[n] = tp;
            n += 1;
        }
        if let Some((p0, p1)) = crate::math::sphere::intersect_sphere_r_mu(r0, mu0, r_peak) {
            for p in [p0, p1] {
                if p > a && p < b {
                    cuts[n] = p;
                    n += 1;
                }
            }
        }
        let cuts = &mut cuts[..n];
        cuts.sort_by(f64::total_cmp);
        let (x, w) = gauss_legendre_7();
        let mut total = 0.0;
        for win in cuts.windows(2) {
            // Pieces longer than 200 km are subdivided so the hyperbola r(s) stays
            // polynomial-like on each.
            let m = ((win[1] - win[0]) / 200_000.0).ceil().max(1.0) as usize;
            let step = (win[1] - win[0]) / m as f64;
            for k in 0..m {
                let c = win[0] + (k as f64 + 0.5) * step;
                let hw = 0.5 * step;
                let s: f64 = (0..7)
                    .map(|i| {
                        let (r, _) = radius_mu(r0, mu0, c + hw * x[i]);
                        w[i] * self.density(r - planet_r)
                    })
                    .sum();
                total += s * hw;
            }
        }
        total
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::quadrature::integrate;

    const R: f64 = 6_371_000.0;

    fn reference(p: &DensityProfile, r0: f64, mu0: f64, len: f64) -> f64 {
        // Adaptive quadrature with many initial pieces so kinks are resolved.
        let n = 400;
        (0..n)
            .map(|i| {
                let (a, b) = (len * i as f64 / n as f64, len * (i + 1) as f64 / n as f64);
                integrate(|t| p.density(radius_mu(r0, mu0, t).0 - R), a, b, 1e-12, 1e-14)
            })
            .sum()
    }

    #[test]
    fn tent_and_constant_columns_match_quadrature() {
        let tent = DensityProfile::Tent {
            bottom_altitude_m: 10_000.0,
            peak_altitude_m: 25_000.0,
            top_altitude_m: 40_000.0,
        };
        let slab = DensityProfile::Constant {
            bottom_altitude_m: 0.0,
            top_altitude_m: 2_000_000.0,
        };
        let bounded = DensityProfile::Exponential {
            scale_height_m: 8000.0,
            reference_altitude_m: 11_000.0,
            bottom_altitude_m: 11_000.0,
            top_altitude_m: 60_000.0,
        };
        for p in [tent, slab, bounded] {
            for (r0, mu0, len) in [
                (R + 1.0, 1.0, 60_000.0),
                (R + 1.0, 0.0, 1_500_000.0),
                (R + 50_000.0, -0.3, 200_000.0),
                (R + 100_000.0, -0.05, 2_000_000.0),
            ] {
                let got = p.column(r0, mu0, len, R);
                let want = reference(&p, r0, mu0, len);
                // Tent and constant are exact to quadrature precision; the exponential carries
                // the Chapman approximation (about 1e-7 for H = 8 km).
                let tol = if matches!(p, DensityProfile::Exponential { .. }) {
                    1e-6
                } else {
                    1e-10
                };
                assert!(
                    (got - want).abs() <= tol * want + 1e-9,
                    "{p:?} ({r0}, {mu0}, {len}): {got} vs {want}"
                );
            }
        }
        // Vertical through the whole tent: its integral, 15 km.
        let v = tent.column(R, 1.0, 100_000.0, R);
        assert!((v - 15_000.0).abs() < 1e-6, "{v}");
    }

    #[test]
    fn validation_messages_name_fields() {
        let e = DensityProfile::exponential(-1.0).validate().unwrap_err();
        assert!(e.contains("scale_height_m") && e.contains("-1"), "{e}");
        let e = DensityProfile::Tent {
            bottom_altitude_m: 5.0,
            peak_altitude_m: 1.0,
            top_altitude_m: 9.0,
        }
        .validate()
        .unwrap_err();
        assert!(e.contains("peak_altitude_m"), "{e}");
    }
}
