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

/// Largest number of scale heights the exponential's reference altitude may lie above the
/// lowest altitude of its layer: `exp(700)` ≈ 1e304 is still finite.
const MAX_E_FOLDS: f64 = 700.0;

/// How one constituent's density varies with altitude.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum DensityProfile {
    Exponential {
        scale_height_m: f64,
        #[serde(default)]
        reference_altitude_m: f64,
        /// Lowest altitude of the layer (m); left out: no lower bound (−∞ at run time, so the
        /// hot path needs no `Option`; a TOML file may not write infinities itself).
        #[serde(default = "neg_inf", skip_serializing_if = "is_infinite")]
        bottom_altitude_m: f64,
        /// Top of the layer (m); left out: no upper bound.
        #[serde(default = "pos_inf", skip_serializing_if = "is_infinite")]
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

fn neg_inf() -> f64 {
    f64::NEG_INFINITY
}
fn pos_inf() -> f64 {
    f64::INFINITY
}
fn is_infinite(x: &f64) -> bool {
    x.is_infinite()
}

/// `Err("key = value: allowed")` unless `ok`.
fn check(ok: bool, key: &str, value: f64, allowed: &str) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(format!("{key} = {}: {allowed}", crate::names::shown(value)))
    }
}

/// A finite altitude (m).
/// The largest altitude (m, either sign) a layer bound may name: far beyond any atmosphere,
/// and small enough that squared radii stay exact enough in f64 (`1e160` overflowed them).
pub const MAX_LAYER_ALTITUDE_M: f64 = 1e9;

fn finite_altitude(key: &str, value: f64) -> Result<(), String> {
    check(
        value.abs() <= MAX_LAYER_ALTITUDE_M,
        key,
        value,
        "must be a finite altitude in metres, within ±1e9 m",
    )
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

    /// Checks the parameters: every one finite, the scale height positive, the bounds in
    /// order, the density finite throughout the layer above the ground. The message starts
    /// with `field = value`, so that the caller can prefix the field's path.
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            DensityProfile::Exponential {
                scale_height_m,
                reference_altitude_m,
                bottom_altitude_m,
                top_altitude_m,
            } => {
                check(
                    scale_height_m > 0.0 && scale_height_m.is_finite(),
                    "scale_height_m",
                    scale_height_m,
                    "must be a positive finite number of metres",
                )?;
                finite_altitude("reference_altitude_m", reference_altitude_m)?;
                // Left out, a bound is ±inf (no bound); written, it is a finite altitude.
                check(
                    bottom_altitude_m == f64::NEG_INFINITY || bottom_altitude_m.abs() <= MAX_LAYER_ALTITUDE_M,
                    "bottom_altitude_m",
                    bottom_altitude_m,
                    "must be a finite altitude in metres, within ±1e9 m (leave it out for no lower bound)",
                )?;
                check(
                    top_altitude_m == f64::INFINITY || top_altitude_m.abs() <= MAX_LAYER_ALTITUDE_M,
                    "top_altitude_m",
                    top_altitude_m,
                    "must be a finite altitude in metres, within ±1e9 m (leave it out for no upper bound)",
                )?;
                check(
                    top_altitude_m > bottom_altitude_m,
                    "top_altitude_m",
                    top_altitude_m,
                    &format!("must be above bottom_altitude_m = {bottom_altitude_m}"),
                )?;
                // Rays stay above the ground (altitude 0), where the density is largest at the
                // layer's lowest point.
                let lowest = bottom_altitude_m.max(0.0);
                let limit = lowest + MAX_E_FOLDS * scale_height_m;
                check(
                    reference_altitude_m < limit,
                    "reference_altitude_m",
                    reference_altitude_m,
                    &format!(
                        "must be below {limit} m ({MAX_E_FOLDS} scale heights above the layer's lowest altitude, {lowest} m), or the density overflows"
                    ),
                )?;
            }
            DensityProfile::Constant {
                bottom_altitude_m,
                top_altitude_m,
            } => {
                finite_altitude("bottom_altitude_m", bottom_altitude_m)?;
                finite_altitude("top_altitude_m", top_altitude_m)?;
                check(
                    top_altitude_m > bottom_altitude_m,
                    "top_altitude_m",
                    top_altitude_m,
                    &format!("must be above bottom_altitude_m = {bottom_altitude_m}"),
                )?;
            }
            DensityProfile::Tent {
                bottom_altitude_m,
                peak_altitude_m,
                top_altitude_m,
            } => {
                finite_altitude("bottom_altitude_m", bottom_altitude_m)?;
                finite_altitude("peak_altitude_m", peak_altitude_m)?;
                finite_altitude("top_altitude_m", top_altitude_m)?;
                check(
                    peak_altitude_m > bottom_altitude_m,
                    "peak_altitude_m",
                    peak_altitude_m,
                    &format!("must be above bottom_altitude_m = {bottom_altitude_m}"),
                )?;
                check(
                    top_altitude_m > peak_altitude_m,
                    "top_altitude_m",
                    top_altitude_m,
                    &format!("must be above peak_altitude_m = {peak_altitude_m}"),
                )?;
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

    /// The altitudes (m) where the profile or its slope jumps or peaks: the finite layer
    /// bounds and a tent's peak. Between consecutive breakpoints the density is smooth in
    /// altitude (and, along a ray, between the crossings of their spheres and the periapsis),
    /// so a quadrature that splits there first cannot step over a thin layer.
    pub fn breakpoints(&self) -> impl Iterator<Item = f64> {
        let (lo, hi) = self.altitude_range();
        let peak = match *self {
            DensityProfile::Tent { peak_altitude_m, .. } => peak_altitude_m,
            _ => f64::NAN,
        };
        [lo, peak, hi].into_iter().filter(|h| h.is_finite())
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
    fn breakpoints_are_the_finite_bounds_and_the_peak() {
        let tent = DensityProfile::Tent {
            bottom_altitude_m: 10.0,
            peak_altitude_m: 25.0,
            top_altitude_m: 40.0,
        };
        assert_eq!(tent.breakpoints().collect::<Vec<_>>(), [10.0, 25.0, 40.0]);
        assert_eq!(DensityProfile::exponential(8000.0).breakpoints().count(), 0);
        let capped = DensityProfile::Exponential {
            scale_height_m: 8000.0,
            reference_altitude_m: 0.0,
            bottom_altitude_m: f64::NEG_INFINITY,
            top_altitude_m: 5.0,
        };
        assert_eq!(capped.breakpoints().collect::<Vec<_>>(), [5.0]);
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

    /// Every field rejects NaN and ±inf with a message that starts `field = value:` — except an
    /// exponential layer's −∞ bottom and +∞ top, which mean "unbounded" (the values its bounds
    /// take when left out; the TOML cannot write them, see `scene::first_non_finite`).
    #[test]
    fn every_field_rejects_non_finite_values() {
        const NONE_B: f64 = f64::NEG_INFINITY;
        const NONE_T: f64 = f64::INFINITY;
        let exp = |h: f64, r: f64, b: f64, t: f64| DensityProfile::Exponential {
            scale_height_m: h,
            reference_altitude_m: r,
            bottom_altitude_m: b,
            top_altitude_m: t,
        };
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let cases: [(&str, DensityProfile); 9] = [
                ("scale_height_m", exp(x, 0.0, NONE_B, NONE_T)),
                ("reference_altitude_m", exp(8000.0, x, NONE_B, NONE_T)),
                (
                    "bottom_altitude_m",
                    exp(8000.0, 0.0, if x == NONE_B { f64::NAN } else { x }, NONE_T),
                ),
                (
                    "top_altitude_m",
                    exp(8000.0, 0.0, NONE_B, if x == NONE_T { f64::NAN } else { x }),
                ),
                (
                    "bottom_altitude_m",
                    DensityProfile::Constant {
                        bottom_altitude_m: x,
                        top_altitude_m: 1.0,
                    },
                ),
                (
                    "top_altitude_m",
                    DensityProfile::Constant {
                        bottom_altitude_m: 0.0,
                        top_altitude_m: x,
                    },
                ),
                (
                    "bottom_altitude_m",
                    DensityProfile::Tent {
                        bottom_altitude_m: x,
                        peak_altitude_m: 1.0,
                        top_altitude_m: 2.0,
                    },
                ),
                (
                    "peak_altitude_m",
                    DensityProfile::Tent {
                        bottom_altitude_m: 0.0,
                        peak_altitude_m: x,
                        top_altitude_m: 2.0,
                    },
                ),
                (
                    "top_altitude_m",
                    DensityProfile::Tent {
                        bottom_altitude_m: 0.0,
                        peak_altitude_m: 1.0,
                        top_altitude_m: x,
                    },
                ),
            ];
            for (field, p) in cases {
                let e = p.validate().unwrap_err();
                assert!(e.starts_with(&format!("{field} = ")) && e.contains(": "), "{p:?}: {e}");
            }
        }
        // Meaningless values: an empty layer, an overflowing density.
        for p in [
            exp(8000.0, 0.0, 5.0, 5.0),
            DensityProfile::Constant {
                bottom_altitude_m: 5.0,
                top_altitude_m: 5.0,
            },
            DensityProfile::Tent {
                bottom_altitude_m: 0.0,
                peak_altitude_m: 2.0,
                top_altitude_m: 2.0,
            },
        ] {
            assert!(p.validate().unwrap_err().starts_with("top_altitude_m = "), "{p:?}");
        }
        let e = exp(8000.0, 6e6, NONE_B, NONE_T).validate().unwrap_err();
        assert!(
            e.starts_with("reference_altitude_m = 6000000: ") && e.contains("overflows"),
            "{e}"
        );
        // Just inside the limit the density at the layer's lowest point is still finite.
        let p = exp(8000.0, 5.5e6, 1000.0, NONE_T);
        assert!(p.validate().is_ok() && p.density(1000.0).is_finite());
        assert!(DensityProfile::exponential(8000.0).validate().is_ok());
    }
}
