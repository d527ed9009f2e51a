//! Column density of an exponential layer along a ray segment in a spherical planet, via the
//! Chapman function in the two-term approximation of Huestis (JQSRT 69, 2001) as used by
//! Golubev ("Sampling Analytic Participating Media", 2020); formulas.md §1.
//!
//! Density `ρ(r) = exp(−(r − r_ref)/H)`. For a point at radius `r` looking along a direction
//! with zenith cosine `μ`, with `z = r/H` and `Z = r_ref/H`, the column to infinity is
//! `H·Ĉ(z, μ)` with the rescaled Chapman function `Ĉ = e^{Z−z} C(z, μ)`. Upper hemisphere
//! (`μ ≥ 0`), with `s = sin θ`, `p = 1 + s`, `X = √z·μ/√p`:
//! `C_u = (μ/p)(1 − 1/(2p)) + √(π/p)·erfcx(X)·[√z (s − 1/2 + 1/p) + (2p − 1)/(4p√z)]`.
//! Lower hemisphere through the periapsis `z₀ = z s`: `Ĉ = 2e^{Z−z₀} C_h(z₀) − e^{Z−z} C_u(z, |μ|)`.
//! We take the horizontal value as `C_h(z) = C_u(z, 0) = √(πz/2)(1 + 3/(8z))`, dropping
//! Huestis's `−15/(128z²)` term: the column is then continuous where a ray passes its
//! periapsis (which the bracketed inversion relies on), at a cost of `15/(128 z²)` relative
//! (2e-7 for Earth's air, `z ≈ 750`).
//!
//! A segment's column is a difference of two such values; for short segments that difference
//! cancels (formulas.md pitfall 8), so the first `min(L, H)` metres of every segment are
//! integrated by a 4-point Gauss-Legendre rule (error below 1e-9 relative for an exponential
//! over one scale height) and only the rest by the Chapman difference. The column is then
//! continuous and increasing in the segment's length, and accurate to machine precision for
//! short segments.
//!
//! **Accuracy** of the Chapman approximation itself, measured by
//! `tests::chapman_accuracy_table` against adaptive quadrature (worst over zenith cosines
//! 1 … −0.2 from 1 km altitude, R = 6371 km): 1.1e-8 for H = 1.2 km, 5.6e-7 for H = 8.5 km,
//! 2.0e-6 for 16 km, 6.8e-6 for 30 km, 7.0e-5 for 100 km and 4.4e-3 for 1000 km: the
//! expansion is asymptotic in `z = r/H` and weakens for broad layers. Layers with
//! `z < CHAPMAN_MIN_Z` (H above about 12.7 km at Earth's radius) are therefore integrated by
//! composite Gauss-Legendre quadrature instead, accurate to better than 1e-10.

use crate::math::float::safe_sqrt;
use crate::math::quadrature::gauss_legendre_7;
use crate::math::ray::radius_mu;
use crate::math::special::erfcx;
use std::f64::consts::PI;

/// Below this `z = r_ref/H` (H > 12.7 km at Earth's radius), where the Chapman approximation's
/// error would exceed about 1e-6, composite Gauss-Legendre quadrature is used instead.
pub const CHAPMAN_MIN_Z: f64 = 500.0;

/// Upper-hemisphere Chapman function `C_u(z, μ)`, `μ ∈ [0, 1]`.
#[inline]
fn chapman_upper(z: f64, mu: f64) -> f64 {
    let s = safe_sqrt((1.0 - mu) * (1.0 + mu));
    let p = 1.0 + s;
    let sz = z.sqrt();
    let x = sz * mu / p.sqrt();
    (mu / p) * (1.0 - 0.5 / p)
        + (PI / p).sqrt() * erfcx(x) * (sz * (s - 0.5 + 1.0 / p) + (2.0 * p - 1.0) / (4.0 * p * sz))
}

/// Horizontal Chapman function, `C_u(z, 0)` (see the module notes).
#[inline]
fn chapman_horizontal(z: f64) -> f64 {
    (0.5 * PI * z).sqrt() * (1.0 + 3.0 / (8.0 * z))
}

/// Rescaled Chapman function `Ĉ = e^{Z−z} C(z, μ)` for a point at radius `r` with zenith
/// cosine `mu`, for the density `exp(−(r − r_ref)/H)`: the column to infinity over `H`.
#[inline]
pub fn chapman_rescaled(r: f64, mu: f64, r_ref: f64, h: f64) -> f64 {
    let z = r / h;
    let e = ((r_ref - r) / h).exp();
    if mu >= 0.0 {
        return e * chapman_upper(z, mu);
    }
    // Through the periapsis at r₀ = r s: z − z₀ = z μ²/(1 + s) without cancellation.
    let s = safe_sqrt((1.0 - mu) * (1.0 + mu));
    let z0 = z * s;
    let e0 = ((r_ref - r) / h + z * mu * mu / (1.0 + s)).exp();
    2.0 * e0 * chapman_horizontal(z0) - e * chapman_upper(z, -mu)
}

/// `∫ ρ ds` over `[0, len]` of a ray from radius `r0` with zenith cosine `mu0` in the
/// exponential density `exp(−(r − r_ref)/H)` (no shell bounds; callers clip). `len ≥ 0`.
pub fn exponential_column(r0: f64, mu0: f64, len: f64, r_ref: f64, h: f64) -> f64 {
    if len <= 0.0 {
        return 0.0;
    }
    if r_ref / h < CHAPMAN_MIN_Z {
        return quadrature_column(r0, mu0, len, r_ref, h);
    }
    let l0 = len.min(h);
    let near = gl4_column(r0, mu0, l0, r_ref, h);
    if l0 >= len {
        return near;
    }
    let (rx, mux) = radius_mu(r0, mu0, l0);
    let (ry, muy) = radius_mu(r0, mu0, len);
    near + h * chapman_difference(rx, mux, ry, muy, r_ref, h)
}

/// `Ĉ(x) − Ĉ(y)` for two points of one ray (`y` after `x`), choosing the form that subtracts
/// only quantities of the same direction (Golubev's three cases), clamped at 0.
#[inline]
fn chapman_difference(rx: f64, mux: f64, ry: f64, muy: f64, r_ref: f64, h: f64) -> f64 {
    let d = if mux >= 0.0 {
        // Both ends look up.
        chapman_rescaled(rx, mux, r_ref, h) - chapman_rescaled(ry, muy, r_ref, h)
    } else if muy < 0.0 {
        // Both look down: the reversed segment looks up from y to x.
        chapman_rescaled(ry, -muy, r_ref, h) - chapman_rescaled(rx, -mux, r_ref, h)
    } else {
        // Passes the periapsis.
        chapman_rescaled(rx, mux, r_ref, h) - chapman_rescaled(ry, muy, r_ref, h)
    };
    d.max(0.0)
}

/// Radius at distance `t` minus `r_ref`, without forming the difference of two large radii:
/// `r(t) − r0 = t(2 r0 μ0 + t)/(r(t) + r0)`.
#[inline]
fn altitude_above(r0: f64, mu0: f64, t: f64, r_ref: f64) -> f64 {
    let r = (r0 * r0 + t * (2.0 * r0 * mu0 + t)).max(0.0).sqrt();
    (r0 - r_ref) + t * (2.0 * r0 * mu0 + t) / (r + r0)
}

/// 7-point Gauss-Legendre column over `[a, b]`.
#[inline]
fn gl7_column(r0: f64, mu0: f64, a: f64, b: f64, r_ref: f64, h: f64) -> f64 {
    let (x, w) = gauss_legendre_7();
    let c = 0.5 * (a + b);
    let hw = 0.5 * (b - a);
    let mut s = 0.0;
    for i in 0..7 {
        s += w[i] * (-altitude_above(r0, mu0, c + hw * x[i], r_ref) / h).exp();
    }
    s * hw
}

/// 4-point Gauss-Legendre nodes and weights on [-1, 1] (checked against the generated rule).
const GL4_X: [f64; 4] = [
    -0.861_136_311_594_052_6,
    -0.339_981_043_584_856_3,
    0.339_981_043_584_856_3,
    0.861_136_311_594_052_6,
];
const GL4_W: [f64; 4] = [
    0.347_854_845_137_453_8,
    0.652_145_154_862_546_1,
    0.652_145_154_862_546_1,
    0.347_854_845_137_453_8,
];

/// 4-point Gauss-Legendre column over `[0, b]` with `b ≤ H`: the quadrature error for an
/// exponential over one scale height is `(4!)⁴/(9·(8!)³) ≈ 6e-10` relative, below the Chapman
/// approximation's, at four exponentials instead of seven.
#[inline]
fn gl4_column(r0: f64, mu0: f64, b: f64, r_ref: f64, h: f64) -> f64 {
    let hw = 0.5 * b;
    let mut s = 0.0;
    for i in 0..4 {
        s += GL4_W[i] * (-altitude_above(r0, mu0, hw * (1.0 + GL4_X[i]), r_ref) / h).exp();
    }
    s * hw
}

/// Composite 7-point Gauss-Legendre over pieces of at most H/2, split at the periapsis.
fn quadrature_column(r0: f64, mu0: f64, len: f64, r_ref: f64, h: f64) -> f64 {
    let tp = -r0 * mu0;
    let mut total = 0.0;
    let mut pieces = |a: f64, b: f64| {
        let n = ((b - a) / (0.5 * h)).ceil().max(1.0) as usize;
        let step = (b - a) / n as f64;
        for i in 0..n {
            total += gl7_column(r0, mu0, a + i as f64 * step, a + (i + 1) as f64 * step, r_ref, h);
        }
    };
    if tp > 0.0 && tp < len {
        pieces(0.0, tp);
        pieces(tp, len);
    } else {
        pieces(0.0, len);
    }
    total
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::math::quadrature::integrate;
    use crate::math::sphere::intersect_sphere_r_mu;

    const R: f64 = 6_371_000.0;

    /// Reference column by adaptive Gauss-Kronrod, split at the periapsis.
    pub(crate) fn reference_column(r0: f64, mu0: f64, len: f64, r_ref: f64, h: f64) -> f64 {
        let f = |t: f64| (-altitude_above(r0, mu0, t, r_ref) / h).exp();
        let tp = -r0 * mu0;
        if tp > 0.0 && tp < len {
            integrate(f, 0.0, tp, 1e-13, 0.0) + integrate(f, tp, len, 1e-13, 0.0)
        } else {
            integrate(f, 0.0, len, 1e-13, 0.0)
        }
    }

    /// The rays of the acceptance list, each as (name, r0, mu0, length), for an atmosphere of
    /// thickness `top` above the ground.
    pub(crate) fn acceptance_rays(top: f64) -> Vec<(&'static str, f64, f64, f64)> {
        let rt = R + top;
        let to_top = |r0: f64, mu0: f64| intersect_sphere_r_mu(r0, mu0, rt).unwrap().1;
        let mut v = Vec::new();
        for (name, mu) in [
            ("ground up", 1.0),
            ("ground 45°", std::f64::consts::FRAC_1_SQRT_2),
            ("ground sideways", 0.1),
            ("ground horizon", 0.0),
        ] {
            v.push((name, R + 1.0, mu, to_top(R + 1.0, mu)));
        }
        // Grazing: from 5 km, looking down just enough to skim 10 m above the ground.
        let r0 = R + 5000.0;
        let mu_graze = -(1.0 - ((R + 10.0) / r0).powi(2)).sqrt();
        v.push(("grazing", r0, mu_graze, to_top(r0, mu_graze)));
        // Passing the periapsis at 2 km from 20 km.
        let r0 = R + 20_000.0;
        let mu_p = -(1.0 - ((R + 2000.0) / r0).powi(2)).sqrt();
        v.push(("through periapsis", r0, mu_p, to_top(r0, mu_p)));
        // Only up to the periapsis, and a short piece after it.
        v.push(("to periapsis", r0, mu_p, -r0 * mu_p));
        v.push(("across periapsis", r0, mu_p, -r0 * mu_p + 3000.0));
        // From space (at the top) crossing the whole shell, periapsis at 30 km.
        let mu_s = -(1.0 - ((R + 30_000.0) / rt).powi(2)).sqrt();
        v.push(("space, across the shell", rt, mu_s, to_top(rt, mu_s)));
        // From space to the ground.
        // Shallow: aimed so the line passes 100 km inside the planet's radius.
        let mu_shallow = -(1.0 - ((R - 100_000.0) / rt).powi(2)).sqrt();
        for (name, mu) in [
            ("space to ground, steep", -0.9),
            ("space to ground, shallow", mu_shallow),
        ] {
            let len = intersect_sphere_r_mu(rt, mu, R).unwrap().0;
            v.push((name, rt, mu, len));
        }
        // Short pieces at many lengths, to exercise the quadrature/Chapman hand-over.
        for len in [1e-3, 1.0, 100.0, 1e4] {
            v.push(("short", R + 3000.0, 0.05, len));
        }
        v
    }

    fn worst_error(h: f64, top: f64) -> f64 {
        let mut worst = 0.0f64;
        for (name, r0, mu0, len) in acceptance_rays(top) {
            let got = exponential_column(r0, mu0, len, R, h);
            let want = reference_column(r0, mu0, len, R, h);
            let err = (got - want).abs() / want.max(1e-300);
            assert!(got.is_finite() && got >= 0.0, "{name}: {got}");
            assert!(
                err < 1e-5 || (got - want).abs() < 1e-9,
                "H = {h}: {name}: got {got}, want {want} (rel {err:.2e})"
            );
            worst = worst.max(err);
        }
        worst
    }

    #[test]
    fn four_point_rule_matches_the_generated_one() {
        let (x, w) = crate::math::quadrature::gauss_legendre(4);
        for i in 0..4 {
            assert!((x[i] - GL4_X[i]).abs() < 1e-15 && (w[i] - GL4_W[i]).abs() < 1e-15);
        }
    }

    #[test]
    fn exponential_column_matches_quadrature() {
        let e85 = worst_error(8_500.0, 100_000.0);
        let e12 = worst_error(1_200.0, 100_000.0);
        assert!(e85 < 1e-6 && e12 < 1e-6, "{e85:.2e} {e12:.2e}");
    }

    #[test]
    fn large_scale_heights_fall_back_to_quadrature() {
        // z = R/H < CHAPMAN_MIN_Z: integrated numerically, so accuracy is kept.
        for h in [100_000.0, 1_000_000.0] {
            let e = worst_error(h, 3_000_000.0);
            assert!(e < 1e-9, "H = {h}: {e:.2e}");
        }
    }

    /// Measures (and bounds) the Chapman approximation itself at large scale heights, the
    /// figures quoted in the module notes.
    #[test]
    fn chapman_accuracy_table() {
        let mut table = Vec::new();
        for h in [1_200.0, 8_500.0, 16_000.0, 30_000.0, 100_000.0, 1_000_000.0] {
            let mut worst = 0.0f64;
            for mu in [1.0, 0.5, 0.2, 0.05, 0.0, -0.05, -0.2] {
                let r = R + 1000.0;
                let got = h * chapman_rescaled(r, mu, R, h);
                // Reference: column to a far radius (density there < 1e-40 of the start).
                let far = intersect_sphere_r_mu(r, mu, r + 95.0 * h).unwrap().1;
                let want = reference_column(r, mu, far, R, h);
                if mu < 0.0 && intersect_sphere_r_mu(r, mu, R).is_some() {
                    continue;
                }
                worst = worst.max((got - want).abs() / want);
            }
            table.push((h, worst));
        }
        let bound = |h: f64| match h {
            h if h <= 10_000.0 => 1e-6,
            h if h <= 30_000.0 => 1e-5,
            h if h <= 100_000.0 => 1e-4,
            _ => 1e-2,
        };
        for (h, e) in &table {
            assert!(*e < bound(*h), "H = {h}: Chapman relative error {e:.2e}");
        }
        eprintln!("Chapman approximation error by scale height: {table:?}");
    }
}
