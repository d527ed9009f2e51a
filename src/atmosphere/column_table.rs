//! A table of every constituent's column from a point out to space, `C_c(r, μ)`, for the
//! samplers that only need the star's transmittance to *shape* a density
//! (`shadow-aware-product`'s pieces): one bilinear look-up in place of a Chapman column per
//! layer. Its error moves samples, never the estimate: the density it shapes is the one the
//! weights divide by.
//!
//! The grid: altitude `h` spaced as `ln(1 + h/H₀)` from the datum to the top
//! ([`AltitudeGrid`]: dense near the ground, where the aerosols' and the air's scale heights
//! are short), and the zenith cosine `μ` above the datum's horizon `μ_h(r) = −√(1 − (R/r)²)` as `v = √((μ − μ_h)/(1 − μ_h))`
//! (the column climbs steeply towards the horizon). Each node holds `ln C_c`, so the
//! exponential profiles interpolate almost linearly.

use super::{Atmosphere, Columns, MAX_CONSTITUENTS};
use crate::math::{DVec3, Ray};
use std::sync::{Arc, OnceLock};

/// Altitude nodes of the table.
const ALTITUDES: usize = 128;
/// Zenith-cosine nodes of the table.
const COSINES: usize = 192;
/// The smallest column stored (m): a zero column (ozone above its layer) becomes this, whose
/// logarithm interpolates.
const TINY: f64 = 1e-30;

/// Altitudes spaced uniformly in `ln(1 + h/H₀)` between a bottom and a top: dense near the
/// bottom, where the aerosols' and the air's scale heights are short. The column table's and
/// the radiance guide's altitude nodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AltitudeGrid {
    /// `ln(1 + (top − bottom)/H₀)`.
    log_span: f64,
}

impl AltitudeGrid {
    /// The altitude scale `H₀` (m) of the spacing.
    pub const SCALE_M: f64 = 2000.0;

    /// The grid over `depth_m` (m, > 0) from the bottom to the top.
    pub fn new(depth_m: f64) -> AltitudeGrid {
        AltitudeGrid {
            log_span: (depth_m / Self::SCALE_M).ln_1p(),
        }
    }

    /// The altitude (m above the bottom) at grid coordinate `u` (0 at the bottom, 1 at the top).
    #[inline]
    pub fn altitude(&self, u: f64) -> f64 {
        Self::SCALE_M * (u * self.log_span).exp_m1()
    }

    /// The grid coordinate of altitude `h_m` (m above the bottom, ≥ 0): the inverse of
    /// [`AltitudeGrid::altitude`].
    #[inline]
    pub fn coordinate(&self, h_m: f64) -> f64 {
        (h_m / Self::SCALE_M).ln_1p() / self.log_span
    }
}

/// The columns to space on the table's grid.
pub struct ColumnTable {
    planet_radius: f64,
    top_radius: f64,
    heights: AltitudeGrid,
    constituents: usize,
    /// `ln C_c` at node `(i, j)` for constituent `c`: index `(i · COSINES + j) · n + c`.
    ln_col: Vec<f32>,
}

impl ColumnTable {
    /// Tabulates `atm`'s columns to space (exact Chapman columns at the nodes).
    pub fn build(atm: &Atmosphere) -> ColumnTable {
        let n = atm.constituents.len();
        let mut t = ColumnTable {
            planet_radius: atm.planet_radius,
            top_radius: atm.top_radius,
            heights: AltitudeGrid::new(atm.top_radius - atm.planet_radius),
            constituents: n,
            ln_col: Vec::with_capacity(ALTITUDES * COSINES * n),
        };
        for i in 0..ALTITUDES {
            let r = t.node_radius(i);
            let mu_h = horizon(atm.planet_radius, r);
            for j in 0..COSINES {
                let v = j as f64 / (COSINES - 1) as f64;
                let mu = (mu_h + v * v * (1.0 - mu_h)).clamp(-1.0, 1.0);
                let dir = DVec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
                let col = atm.columns_to_space(&Ray::new(DVec3::new(0.0, 0.0, r), dir));
                t.ln_col.extend(col[..n].iter().map(|&c| c.max(TINY).ln() as f32));
            }
        }
        t
    }

    /// The radius of altitude node `i`.
    fn node_radius(&self, i: usize) -> f64 {
        let u = i as f64 / (ALTITUDES - 1) as f64;
        let r = self.planet_radius + self.heights.altitude(u);
        r.min(self.top_radius)
    }

    /// The columns to space from radius `r` towards zenith cosine `mu`, interpolated; `None`
    /// below the datum or towards it (the ray would pass through the planet's datum sphere,
    /// where the table holds nothing): the caller then takes the exact columns.
    pub fn columns_to_space(&self, r: f64, mu: f64) -> Option<Columns> {
        let n = self.constituents;
        let mut out = [0.0; MAX_CONSTITUENTS];
        if r >= self.top_radius && mu >= 0.0 {
            return Some(out);
        }
        if !(r >= self.planet_radius && r <= self.top_radius) {
            return None;
        }
        let mu_h = horizon(self.planet_radius, r);
        if !(mu >= mu_h) {
            return None;
        }
        let u = self.heights.coordinate(r - self.planet_radius);
        let v = ((mu - mu_h) / (1.0 - mu_h)).clamp(0.0, 1.0).sqrt();
        let (i, fi) = cell(u, ALTITUDES);
        let (j, fj) = cell(v, COSINES);
        let empty = (TINY.ln() + 1.0) as f32;
        let bilinear = |f: &dyn Fn(usize, usize) -> f64| {
            let lo = f(i, j) + fj * (f(i, j + 1) - f(i, j));
            let hi = f(i + 1, j) + fj * (f(i + 1, j + 1) - f(i + 1, j));
            lo + fi * (hi - lo)
        };
        for (c, o) in out.iter_mut().enumerate().take(n) {
            let corners = [(i, j), (i, j + 1), (i + 1, j), (i + 1, j + 1)];
            let at = |i: usize, j: usize| self.ln_col[(i * COSINES + j) * n + c];
            *o = if corners.iter().all(|&(i, j)| at(i, j) > empty) {
                // Inside a constituent's layer: its logarithm, nearly linear.
                bilinear(&|i, j| at(i, j) as f64).exp()
            } else if corners.iter().all(|&(i, j)| at(i, j) <= empty) {
                0.0
            } else {
                // At a layer's edge (the column is 0 on one side): the columns themselves.
                bilinear(&|i, j| if at(i, j) > empty { (at(i, j) as f64).exp() } else { 0.0 })
            };
        }
        Some(out)
    }
}

/// The zenith cosine of the horizon of the sphere of radius `datum` seen from radius `r`.
#[inline]
fn horizon(datum: f64, r: f64) -> f64 {
    let s = datum / r;
    -(1.0 - s * s).max(0.0).sqrt()
}

/// The lower node and the fraction past it of `x ∈ [0, 1]` on a grid of `nodes` nodes.
#[inline]
fn cell(x: f64, nodes: usize) -> (usize, f64) {
    let s = x.clamp(0.0, 1.0) * (nodes - 1) as f64;
    let i = (s.floor() as usize).min(nodes - 2);
    (i, s - i as f64)
}

/// An atmosphere's [`ColumnTable`], built on first use. It is derived data: two caches always
/// compare equal, and a clone starts empty (a cloned atmosphere may be changed before it is
/// used, and then builds its own).
#[derive(Default)]
pub struct ColumnCache(OnceLock<Arc<ColumnTable>>);

impl ColumnCache {
    /// The table of `atm` (whose cache this is).
    pub fn get(&self, atm: &Atmosphere) -> &ColumnTable {
        self.0.get_or_init(|| Arc::new(ColumnTable::build(atm)))
    }
}

impl Clone for ColumnCache {
    fn clone(&self) -> Self {
        ColumnCache::default()
    }
}

impl PartialEq for ColumnCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for ColumnCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.get().is_some() {
            "ColumnCache(built)"
        } else {
            "ColumnCache(empty)"
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Stream;
    use crate::scene::Scene;
    use crate::spectral::SampledWavelengths;
    use std::path::Path;

    /// The table against the exact columns of the full model (layered air, the ozone tent,
    /// aerosols) at 440 and 680 nm, from random points up to 100 km towards random directions
    /// above the datum's horizon, wherever the star would still be seen (`τ` < 15): the error
    /// relative to `max(τ, 1)` is below 2 % at 99 % of the points and below 10 % at all (the
    /// worst are rays that graze a layer's edge — the troposphere's column grows as the square
    /// root of the depth its tangent point lies below 11 km). An index off by one node, the altitude or cosine spacing mapped wrongly,
    /// or a constituent's stride mixed up is off by far more.
    #[test]
    fn column_table_matches_the_exact_columns() {
        let scene = Scene::load(Some(Path::new("scenes/fig8.toml")), &[]).unwrap();
        let atm = &scene.world.atmosphere;
        let table = ColumnTable::build(atm);
        let mut st = Stream::new(3, 0, 0);
        let mut errors = Vec::new();
        for lambda in [440.0, 680.0] {
            let k = atm.coefficients(&SampledWavelengths::monochromatic(lambda));
            for _ in 0..20_000 {
                let h = 100_000.0 * st.uniform().powi(2);
                let r = atm.planet_radius + h;
                let mu_h = horizon(atm.planet_radius, r);
                let mu = mu_h + (1.0 - mu_h) * st.uniform().powi(3);
                let dir = DVec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
                let want = atm.optical_depth_to_space(&Ray::new(DVec3::new(0.0, 0.0, r), dir), &k)[0];
                let got = Atmosphere::tau_from_columns(&table.columns_to_space(r, mu).expect("above the datum"), &k)[0];
                if want < 15.0 {
                    let err = (got - want).abs() / want.max(1.0);
                    assert!(
                        err < 0.1,
                        "{lambda} nm, h = {h:.0} m, mu = {mu:.6}: table {got}, exact {want}"
                    );
                    errors.push(err);
                }
            }
        }
        assert!(
            errors.len() > 30_000,
            "only {} points where the star is seen",
            errors.len()
        );
        errors.sort_by(f64::total_cmp);
        let p99 = errors[errors.len() * 99 / 100];
        assert!(p99 < 0.02, "99th percentile of the error {p99}");
        println!(
            "column table: error of max(τ, 1) {:.2} % at the 99th percentile, {:.2} % at most",
            100.0 * p99,
            100.0 * errors[errors.len() - 1]
        );
        // Below the datum's horizon the table has nothing (the caller takes the exact column).
        let r = atm.planet_radius + 10_000.0;
        assert!(
            table
                .columns_to_space(r, horizon(atm.planet_radius, r) - 1e-6)
                .is_none()
        );
        assert!(table.columns_to_space(atm.planet_radius - 1.0, 1.0).is_none());
    }

    /// The altitude grid runs from the bottom (coordinate 0) to the top (coordinate 1), its
    /// coordinate inverts its altitude, and it is log-spaced: the middle coordinate sits at
    /// `H₀ (√(1 + D/H₀) − 1)`, far below half the depth `D`.
    #[test]
    fn altitude_grid_spans_the_depth_and_inverts() {
        let depth = 100_000.0;
        let grid = AltitudeGrid::new(depth);
        assert_eq!(grid.altitude(0.0), 0.0);
        assert!((grid.altitude(1.0) - depth).abs() < 1e-9 * depth);
        let h0 = AltitudeGrid::SCALE_M;
        let mid = h0 * ((1.0 + depth / h0).sqrt() - 1.0);
        assert!((grid.altitude(0.5) - mid).abs() < 1e-9 * mid, "{}", grid.altitude(0.5));
        for k in 0..=20 {
            let u = k as f64 / 20.0;
            assert!((grid.coordinate(grid.altitude(u)) - u).abs() < 1e-12, "u = {u}");
        }
    }
}
