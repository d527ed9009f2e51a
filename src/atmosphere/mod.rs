//! The analytic spherical atmosphere: a planet of radius `R`, a top of atmosphere, and any
//! number of constituents, each with a density profile, spectral scattering and absorption
//! coefficients at reference density, and a phase function.
//!
//! The atmosphere answers "what is here?": coefficients at a point, the optical depth of a ray
//! segment for the path's wavelengths, and the inverse (the distance at which a given optical
//! depth is reached). It knows nothing about sampling. Optical depth is
//! `τ(λ) = Σ_c σ_t,c(λ) · ∫ρ_c ds`: each constituent's column is computed once per segment and
//! shared by all wavelengths.

pub mod chapman;
pub mod coefficient;
pub mod column_table;
pub mod density;
pub mod emission;
pub mod models;

pub use coefficient::SpectralCoefficient;
pub use density::DensityProfile;
pub use emission::Emission;

use crate::math::ray::radius_mu;
use crate::math::{DVec3, Ray};
use crate::phase::PhaseFunction;
use crate::spectral::{SampledSpectrum, SampledWavelengths};

/// Most constituents an atmosphere may have (fixed-size arrays keep the hot path allocation-free).
pub const MAX_CONSTITUENTS: usize = 8;

/// One species or layer of the atmosphere.
#[derive(Clone, Debug, PartialEq)]
pub struct Constituent {
    pub name: String,
    pub profile: DensityProfile,
    pub scattering: Option<SpectralCoefficient>,
    pub absorption: Option<SpectralCoefficient>,
    pub phase: PhaseFunction,
    /// Volume emission at unit relative density (airglow), if the constituent glows.
    pub emission: Option<Emission>,
}

/// The atmosphere of a planet. Radii in metres from the planet centre.
#[derive(Clone, Debug, PartialEq)]
pub struct Atmosphere {
    /// Radius of the altitude datum (m): every constituent's altitudes are measured from it.
    /// (The ground that blocks rays is the world's `Ground`.)
    pub planet_radius: f64,
    /// Radius of the top of the atmosphere (m); nothing scatters above it.
    pub top_radius: f64,
    pub constituents: Vec<Constituent>,
    /// The columns to space on a grid, built on first use (see [`column_table`]): for the
    /// samplers that only shape a density by the star's transmittance. Derived from the fields
    /// above: `ColumnCache::default()` in a new atmosphere (a clone starts empty).
    pub column_table: column_table::ColumnCache,
}

/// Per-constituent coefficients at reference density for one set of wavelengths.
#[derive(Clone, Copy, Debug)]
pub struct Coefficients {
    pub count: usize,
    pub sigma_s: [SampledSpectrum; MAX_CONSTITUENTS],
    pub sigma_t: [SampledSpectrum; MAX_CONSTITUENTS],
    /// Volume emission coefficient at reference density (W m⁻³ sr⁻¹ nm⁻¹), zero for the
    /// constituents that do not glow.
    pub emission: [SampledSpectrum; MAX_CONSTITUENTS],
    /// Whether any constituent glows.
    pub emits: bool,
}

/// Per-constituent columns `∫ρ ds` (m) of one segment.
pub type Columns = [f64; MAX_CONSTITUENTS];

impl Atmosphere {
    /// Checks the whole atmosphere; messages name the constituent and field.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.planet_radius > 0.0 && self.planet_radius.is_finite()) {
            return Err(format!(
                "planet radius = {} m: must be a positive finite number",
                self.planet_radius
            ));
        }
        if !(self.top_radius > self.planet_radius && self.top_radius.is_finite()) {
            return Err(format!(
                "top of atmosphere = {} m above the ground: must be positive and finite",
                self.top_radius - self.planet_radius
            ));
        }
        if self.constituents.len() > MAX_CONSTITUENTS {
            return Err(format!(
                "{} constituents: at most {MAX_CONSTITUENTS} are allowed",
                self.constituents.len()
            ));
        }
        for (i, c) in self.constituents.iter().enumerate() {
            let at = |e: String| format!("constituent {i} ({}): {e}", c.name);
            c.profile.validate().map_err(at)?;
            if let Some(s) = &c.scattering {
                s.validate().map_err(|e| at(format!("scattering: {e}")))?;
            }
            if let Some(a) = &c.absorption {
                a.validate().map_err(|e| at(format!("absorption: {e}")))?;
            }
            c.phase.validate().map_err(|e| at(format!("phase: {e}")))?;
        }
        Ok(())
    }

    /// Coefficients at reference density of every constituent at the wavelengths `wl`.
    pub fn coefficients(&self, wl: &SampledWavelengths) -> Coefficients {
        let mut c = Coefficients {
            count: self.constituents.len(),
            sigma_s: [SampledSpectrum::zero(); MAX_CONSTITUENTS],
            sigma_t: [SampledSpectrum::zero(); MAX_CONSTITUENTS],
            emission: [SampledSpectrum::zero(); MAX_CONSTITUENTS],
            emits: false,
        };
        for (i, k) in self.constituents.iter().enumerate() {
            let s = k.scattering.map_or(SampledSpectrum::zero(), |s| wl.eval(|l| s.eval(l)));
            let a = k.absorption.map_or(SampledSpectrum::zero(), |a| wl.eval(|l| a.eval(l)));
            c.sigma_s[i] = s;
            c.sigma_t[i] = s + a;
            if let Some(e) = &k.emission {
                c.emission[i] = wl.eval(|l| e.eval(l));
                c.emits = true;
            }
        }
        c
    }

    /// Per constituent, the weight with which emission is sampled along a segment (the
    /// emitted photon rate at unit density; 0 for constituents that do not glow), and whether
    /// any constituent glows.
    pub fn emission_weights(&self) -> Option<[f64; MAX_CONSTITUENTS]> {
        let mut w = [0.0; MAX_CONSTITUENTS];
        let mut any = false;
        for (i, c) in self.constituents.iter().enumerate() {
            if let Some(e) = &c.emission {
                w[i] = e.weight();
                any |= w[i] > 0.0;
            }
        }
        any.then_some(w)
    }

    /// The radii (m, ascending, distinct) where some constituent's density or its slope jumps
    /// or peaks ([`DensityProfile::breakpoints`]), and the top of the atmosphere: the spheres a
    /// quadrature along a ray must split at (with the ray's periapsis) so that each piece sees
    /// every constituent either everywhere or nowhere.
    pub fn breakpoint_radii(&self) -> Vec<f64> {
        let mut r: Vec<f64> = self
            .constituents
            .iter()
            .flat_map(|c| c.profile.breakpoints())
            .map(|h| self.planet_radius + h)
            .filter(|&r| r > 0.0 && r < self.top_radius)
            .chain(std::iter::once(self.top_radius))
            .collect();
        r.sort_by(f64::total_cmp);
        r.dedup();
        r
    }

    /// Relative densities of every constituent at radius `r`.
    #[inline]
    pub fn densities(&self, r: f64) -> Columns {
        let mut d = [0.0; MAX_CONSTITUENTS];
        let h = r - self.planet_radius;
        if r > self.top_radius {
            return d;
        }
        for (i, c) in self.constituents.iter().enumerate() {
            d[i] = c.profile.density(h);
        }
        d
    }

    /// Scattering and extinction coefficients (m⁻¹) at radius `r`.
    #[inline]
    pub fn sigma_at(&self, r: f64, k: &Coefficients) -> (SampledSpectrum, SampledSpectrum) {
        Self::sigma_from_densities(&self.densities(r), k)
    }

    /// Scattering and extinction coefficients (m⁻¹) from relative densities already at hand.
    #[inline]
    pub fn sigma_from_densities(d: &Columns, k: &Coefficients) -> (SampledSpectrum, SampledSpectrum) {
        let mut s = SampledSpectrum::zero();
        let mut t = SampledSpectrum::zero();
        for i in 0..k.count {
            s += k.sigma_s[i] * d[i];
            t += k.sigma_t[i] * d[i];
        }
        (s, t)
    }

    /// Columns of every constituent over `[0, len]` of a ray from radius `r0` with zenith
    /// cosine `mu0`. Callers keep the segment inside the atmosphere (above the ground and below
    /// the top); constituents clip to their own altitude ranges.
    #[inline]
    pub fn columns_r_mu(&self, r0: f64, mu0: f64, len: f64) -> Columns {
        let mut col = [0.0; MAX_CONSTITUENTS];
        for (i, c) in self.constituents.iter().enumerate() {
            col[i] = c.profile.column(r0, mu0, len, self.planet_radius);
        }
        col
    }

    /// Columns over the segment `[t0, t1]` of `ray` (the ray is re-based at `t0`).
    pub fn columns(&self, ray: &Ray, t0: f64, t1: f64) -> Columns {
        let (r0, mu0) = ray.origin_radius_mu();
        let (ra, mua) = radius_mu(r0, mu0, t0);
        self.columns_r_mu(ra, mua, t1 - t0)
    }

    /// Optical depth at the wavelengths of `k` from columns.
    #[inline]
    pub fn tau_from_columns(col: &Columns, k: &Coefficients) -> SampledSpectrum {
        let mut tau = SampledSpectrum::zero();
        for i in 0..k.count {
            tau += k.sigma_t[i] * col[i];
        }
        tau
    }

    /// Columns from the ray origin (inside the atmosphere or below its top) out to space.
    pub fn columns_to_space(&self, ray: &Ray) -> Columns {
        let t_top = crate::math::sphere::intersect_sphere(ray, self.top_radius).map_or(0.0, |(_, t1)| t1.max(0.0));
        self.columns(ray, 0.0, t_top)
    }

    /// Optical depth from the ray origin out to space (the star's transmittance is `exp(−τ)`).
    pub fn optical_depth_to_space(&self, ray: &Ray, k: &Coefficients) -> SampledSpectrum {
        Self::tau_from_columns(&self.columns_to_space(ray), k)
    }

    /// The optical depth from `x` out to space towards `dir`, interpolated in the
    /// atmosphere's [`column_table`] (exact where the table has nothing: from below the datum
    /// or through it). Within a few per cent where the star is not dimmed past recognition
    /// (`tests`); for shaping sampling densities, never for a weight.
    pub fn optical_depth_to_space_estimate(&self, x: DVec3, dir: DVec3, k: &Coefficients) -> SampledSpectrum {
        let r = x.length();
        let mu = if r > 0.0 {
            (x.dot(dir) / r).clamp(-1.0, 1.0)
        } else {
            1.0
        };
        match self.column_table.get(self).columns_to_space(r, mu) {
            Some(col) => Self::tau_from_columns(&col, k),
            None => self.optical_depth_to_space(&Ray::new(x, dir), k),
        }
    }

    /// Optical depth of `[t0, t1]` along `ray` at the wavelengths of `k`.
    pub fn optical_depth(&self, ray: &Ray, t0: f64, t1: f64, k: &Coefficients) -> SampledSpectrum {
        let tau = Self::tau_from_columns(&self.columns(ray, t0, t1), k);
        debug_assert!(
            tau.is_finite() && tau.0.iter().all(|&t| t >= 0.0),
            "bad optical depth {tau:?}"
        );
        tau
    }

    /// The distance `t ∈ [t0, t1]` along `ray` at which the optical depth from `t0`, weighted
    /// per constituent by `weights` (usually `σ_t,c` at the hero wavelength), reaches `tau`.
    /// `None` when `tau` exceeds the segment's optical depth (or is not finite).
    pub fn invert(&self, ray: &Ray, t0: f64, t1: f64, tau: f64, weights: &[f64; MAX_CONSTITUENTS]) -> Option<f64> {
        let (r0, mu0) = ray.origin_radius_mu();
        let (ra, mua) = radius_mu(r0, mu0, t0);
        self.invert_r_mu(ra, mua, t1 - t0, tau, weights).map(|s| t0 + s)
    }

    /// [`Atmosphere::invert`] for a ray from radius `r0`, zenith cosine `mu0`, over `[0, len]`.
    ///
    /// The safeguarded Halley iteration of [`Atmosphere::invert_in_segment`]: converges to
    /// `|f| ≤ 1e-10 τ*` (or the bracket reaching float resolution), so `τ(0, s(τ*)) = τ*` to
    /// about 1e-10 relative.
    pub fn invert_r_mu(&self, r0: f64, mu0: f64, len: f64, tau: f64, weights: &[f64; MAX_CONSTITUENTS]) -> Option<f64> {
        self.invert_with_columns(r0, mu0, len, tau, weights).map(|(s, _)| s)
    }

    /// [`Atmosphere::invert_r_mu`], also returning the columns of `[0, s]` (which the last
    /// iteration computed anyway), so callers get the optical depth at every wavelength for free.
    pub fn invert_with_columns(
        &self,
        r0: f64,
        mu0: f64,
        len: f64,
        tau: f64,
        weights: &[f64; MAX_CONSTITUENTS],
    ) -> Option<(f64, Columns)> {
        if !(len >= 0.0) {
            return None;
        }
        let full = self.columns_r_mu(r0, mu0, len);
        self.invert_in_segment(r0, mu0, len, &full, tau, weights)
    }

    /// The inversion of [`Atmosphere::invert_with_columns`] when the caller already has the
    /// columns of the whole segment `[0, len]` (`full`).
    ///
    /// Halley's method on `f(s) = τ(0, s) − τ*`, with `f' = σ_t(s)` and
    /// `f'' = Σ_c w_c (dρ_c/dh) μ(s)`, inside a bracket `f(lo) < 0 ≤ f(hi)` that every iterate
    /// updates; a step that leaves the bracket is replaced by bisection (formulas.md §2.3).
    /// The first guess is exact for small `τ*` and for plane-parallel exponential media. Stops at
    /// `|f| ≤ 1e-10 τ*` or when the
    /// bracket reaches float resolution.
    pub fn invert_in_segment(
        &self,
        r0: f64,
        mu0: f64,
        len: f64,
        full: &Columns,
        tau: f64,
        weights: &[f64; MAX_CONSTITUENTS],
    ) -> Option<(f64, Columns)> {
        self.invert_in_segment_within(r0, mu0, len, full, tau, weights, 1e-10)
    }

    /// [`Atmosphere::invert_in_segment`] stopping at `|f| ≤ rel_tol · τ*`: for the callers that
    /// only need *some* point near the target, with its exact columns (the product sampler's
    /// piece edges; each iteration is a column of every constituent).
    #[allow(clippy::too_many_arguments)] // invert_in_segment's six, plus the tolerance
    pub fn invert_in_segment_within(
        &self,
        r0: f64,
        mu0: f64,
        len: f64,
        full: &Columns,
        tau: f64,
        weights: &[f64; MAX_CONSTITUENTS],
        rel_tol: f64,
    ) -> Option<(f64, Columns)> {
        if !(tau >= 0.0 && tau.is_finite()) || !(len >= 0.0) {
            return None;
        }
        let n = self.constituents.len();
        let weighted = |col: &Columns| (0..n).map(|i| weights[i] * col[i]).sum::<f64>();
        // σ_t(s) and dσ_t/ds.
        let sigma = |s: f64| {
            let (r, mu) = radius_mu(r0, mu0, s);
            let h = r - self.planet_radius;
            if r > self.top_radius {
                return (0.0, 0.0);
            }
            let (mut v, mut dv) = (0.0, 0.0);
            for i in 0..n {
                let (d, dd) = self.constituents[i].profile.density_and_slope(h);
                v += weights[i] * d;
                dv += weights[i] * dd * mu;
            }
            (v, dv)
        };
        let total = weighted(full);
        if tau > total {
            return None;
        }
        if tau == 0.0 {
            return Some((0.0, [0.0; MAX_CONSTITUENTS]));
        }
        if tau == total {
            return Some((len, *full));
        }
        let (mut lo, mut hi) = (0.0f64, len);
        // First guess: extinction falling exponentially along the ray at its local rate
        // κ = −σ'/σ (Golubev's plane-parallel start), τ(s) = σ0 (1 − e^{−κs})/κ; the linear
        // guess where that model cannot reach τ*.
        let (s0, ds0) = sigma(0.0);
        let mut s = len * tau / total;
        if s0 > 0.0 {
            let kappa = -ds0 / s0;
            let x = kappa * tau / s0;
            let guess = if x.abs() < 1e-8 {
                tau / s0
            } else if x < 1.0 {
                -(-x).ln_1p() / kappa
            } else {
                f64::NAN
            };
            if guess > lo && guess < hi {
                s = guess;
            }
        }
        let mut last_f = f64::INFINITY;
        for _ in 0..200 {
            let col = self.columns_r_mu(r0, mu0, s);
            let f = weighted(&col) - tau;
            if f.abs() <= rel_tol * tau {
                return Some((s, col));
            }
            if f < 0.0 {
                lo = s;
            } else {
                hi = s;
            }
            if hi - lo <= 2.0 * f64::EPSILON * hi {
                return Some((s, col));
            }
            let (d, dd) = sigma(s);
            let newton = f / d;
            let denom = 1.0 - 0.5 * newton * dd / d;
            let step = if denom > 0.5 { newton / denom } else { newton };
            let next = s - step;
            // Bisect when the step leaves the bracket or when the last step did not at least
            // halve |f| (Newton crawls where the extinction varies by orders of magnitude
            // between the iterate and the root, e.g. across layers).
            let crawling = f.abs() > 0.5 * last_f;
            last_f = f.abs();
            s = if d > 0.0 && next > lo && next < hi && !crawling {
                next
            } else {
                0.5 * (lo + hi)
            };
        }
        let col = self.columns_r_mu(r0, mu0, s);
        Some((s, col))
    }

    /// Where a ray from radius `r0` with zenith cosine `mu0` is inside the top sphere:
    /// `(t_in, t_out)` (the entry may be behind the origin). The ground is the world's business
    /// (`World::interval` clips this at it).
    #[inline]
    pub fn shell_interval_r_mu(&self, r0: f64, mu0: f64) -> Option<(f64, f64)> {
        crate::math::sphere::intersect_sphere_r_mu(r0, mu0, self.top_radius)
    }
}

/// Where a ray is inside the atmosphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtmosphereInterval {
    pub t0: f64,
    pub t1: f64,
    /// The ray ends on the ground at `t1` (otherwise it leaves to space).
    pub hits_ground: bool,
}

#[cfg(test)]
mod tests;
