//! Distance sampling along a camera ray for next-event estimation of the star.
//!
//! Three techniques share one interface, selected by name:
//! * `free-flight`: the classic free-flight distance, pdf `σ_t(t) T(l1, t)` on `[l1, ∞)`; a
//!   sample beyond the atmosphere (`l2`) is an escape and contributes nothing.
//! * `nds`: normalised distance sampling (Villemin, Wrenninge & Fong 2018): uniform in opacity
//!   over `I = [l1, l2]`, pdf `σ_t T(l1, t) / O(I)` with `O(I) = 1 − T(I)`.
//! * `shadow-aware`: the paper (Breyer & Zirr 2022, §3): the same, restricted to the lit
//!   intervals A ∪ B left after cutting out the shadow cylinder about the sampled star
//!   direction, pdf `σ_t T(l1, t) / (m_A + m_B)` with `m_J = T(l1, j0)·O(J)`; this is the
//!   NDS density scaled by `O(I)/(m_A + m_B)` (§3.3).
//!
//! All three are "mass per interval, then uniform in opacity within the interval": each
//! prepared sampler holds its intervals, the optical depth before and across each, and the
//! normaliser, per wavelength. The distance is drawn with the hero wavelength's extinction; the
//! pdf is evaluated for every wavelength, for the hero-wavelength MIS. Opacities use `exp_m1`.

pub mod shadow;

use crate::atmosphere::{Atmosphere, AtmosphereInterval, Coefficients, Columns, MAX_CONSTITUENTS};
use crate::math::float::opacity;
use crate::math::{DVec3, Ray};
use crate::spectral::SampledSpectrum;
use serde::{Deserialize, Serialize};
use shadow::{LitIntervals, ShadowCase, lit_intervals};

/// The distance-sampling technique, by its TOML / CLI name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DistanceSamplerKind {
    FreeFlight,
    Nds,
    ShadowAware,
}

crate::named_enum!(DistanceSamplerKind, "sampler", [
    FreeFlight => "free-flight",
    Nds => "nds",
    ShadowAware => "shadow-aware",
]);

/// A sampled distance.
#[derive(Clone, Copy, Debug)]
pub struct DistanceSample {
    /// Distance along the ray (m).
    pub t: f64,
    /// Density of `t` (m⁻¹) had each wavelength been the hero.
    pub pdf: SampledSpectrum,
    /// Optical depth from `l1` to `t` at each wavelength.
    pub tau: SampledSpectrum,
    /// Extinction coefficient at `t` (m⁻¹) at each wavelength.
    pub sigma_t: SampledSpectrum,
}

/// A distance sampler prepared for one ray, atmosphere interval and star direction.
#[derive(Clone, Copy, Debug)]
pub struct PreparedDistance {
    pub kind: DistanceSamplerKind,
    pub l1: f64,
    pub l2: f64,
    /// Lit (or, for the baselines, whole) intervals.
    pub lit: LitIntervals,
    /// Optical depth from `l1` to the start of each interval.
    tau_before: [SampledSpectrum; 2],
    /// Optical depth across each interval.
    tau_across: [SampledSpectrum; 2],
    /// Constituent columns across each interval (reused by the inversion).
    col_across: [Columns; 2],
    /// Sampling mass of each interval, `T(l1, j0)·O(J)`.
    mass: [SampledSpectrum; 2],
    /// Normaliser of the pdf: 1 (free flight), `O(I)` (NDS) or `m_A + m_B` (shadow-aware).
    norm: SampledSpectrum,
}

impl PreparedDistance {
    /// Prepares the technique `kind` on the atmospheric interval `iv` of `ray`. `star_dir` and
    /// `shadow_radius` (the cylinder radius, m) are used by `shadow-aware` only.
    pub fn new(
        kind: DistanceSamplerKind,
        atm: &Atmosphere,
        k: &Coefficients,
        ray: &Ray,
        iv: AtmosphereInterval,
        star_dir: DVec3,
        shadow_radius: f64,
    ) -> Self {
        Self::with_whole_columns(kind, atm, k, ray, iv, star_dir, shadow_radius, None)
    }

    /// [`PreparedDistance::new`] reusing the caller's columns of the whole interval `iv`
    /// (`whole`), wherever an interval to be sampled is the whole one (always for `nds` and
    /// `free-flight`, and for `shadow-aware` on unshadowed rays): a path tracer that needs them
    /// anyway saves an optical depth per segment.
    #[allow(clippy::too_many_arguments)] // the seven of `new`, plus the optional reuse
    pub fn with_whole_columns(
        kind: DistanceSamplerKind,
        atm: &Atmosphere,
        k: &Coefficients,
        ray: &Ray,
        iv: AtmosphereInterval,
        star_dir: DVec3,
        shadow_radius: f64,
        whole: Option<&Columns>,
    ) -> Self {
        let (l1, l2) = (iv.t0, iv.t1);
        let lit = match kind {
            DistanceSamplerKind::ShadowAware => lit_intervals(ray, l1, l2, star_dir, shadow_radius),
            _ => LitIntervals {
                case: ShadowCase::Unshadowed,
                count: 1,
                intervals: [(l1, l2), (0.0, 0.0)],
            },
        };
        let zero = SampledSpectrum::zero();
        let mut p = PreparedDistance {
            kind,
            l1,
            l2,
            lit,
            tau_before: [zero; 2],
            tau_across: [zero; 2],
            col_across: [[0.0; MAX_CONSTITUENTS]; 2],
            mass: [zero; 2],
            norm: zero,
        };
        // Walk l1 → A → (shadow) → B, accumulating optical depth.
        let mut pos = l1;
        let mut before = zero;
        for i in 0..lit.count {
            let (a, b) = lit.intervals[i];
            if a > pos {
                before += atm.optical_depth(ray, pos, a, k);
            }
            let col = match whole {
                Some(c) if (a, b) == (l1, l2) => *c,
                _ => atm.columns(ray, a, b),
            };
            let across = Atmosphere::tau_from_columns(&col, k);
            p.col_across[i] = col;
            p.tau_before[i] = before;
            p.tau_across[i] = across;
            p.mass[i] = before.exp_neg() * across.map(opacity);
            before += across;
            pos = b;
        }
        p.norm = match kind {
            DistanceSamplerKind::FreeFlight => SampledSpectrum::splat(1.0),
            _ => p.mass[0] + p.mass[1],
        };
        p
    }

    /// Whether nothing can be sampled (the ray is in shadow end to end).
    pub fn is_empty(&self) -> bool {
        self.lit.count == 0
    }

    /// Draws a distance with the hero wavelength (index 0) from one uniform number. `None`
    /// for a free-flight escape, a fully shadowed ray, or a hero wavelength with no extinction.
    pub fn sample(&self, atm: &Atmosphere, k: &Coefficients, ray: &Ray, u: f64) -> Option<DistanceSample> {
        // Choose the interval in proportion to its hero mass.
        let mut m = u * self.norm[0];
        let mut pick = None;
        for i in 0..self.lit.count {
            if m < self.mass[i][0] {
                pick = Some(i);
                break;
            }
            m -= self.mass[i][0];
        }
        let i = pick?;
        let (a, b) = self.lit.intervals[i];
        // Uniform in opacity inside the interval: τ' = −ln(1 − ξ' O(J)).
        let xi = (m / self.mass[i][0]).clamp(0.0, 1.0);
        let o = opacity(self.tau_across[i][0]);
        let tau_local = -(-xi * o).ln_1p();
        let weights: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|c| k.sigma_t[c][0]);
        let (r0, mu0) = ray.origin_radius_mu();
        let (ra, mua) = crate::math::ray::radius_mu(r0, mu0, a);
        let target = tau_local.min(self.tau_across[i][0]);
        let (s, col) = atm.invert_in_segment(ra, mua, b - a, &self.col_across[i], target, &weights)?;
        let t = a + s;
        let tau = self.tau_before[i] + Atmosphere::tau_from_columns(&col, k);
        let (r, _) = crate::math::ray::radius_mu(r0, mu0, t);
        let (_, sigma_t) = atm.sigma_at(r, k);
        let pdf = SampledSpectrum::from_fn(|j| {
            if self.norm[j] > 0.0 {
                sigma_t[j] * (-tau[j]).exp() / self.norm[j]
            } else {
                0.0
            }
        });
        debug_assert!(pdf.is_finite() && pdf[0] > 0.0, "distance pdf {pdf:?} at t = {t}");
        Some(DistanceSample { t, pdf, tau, sigma_t })
    }

    /// Density (m⁻¹) of distance `t` for each wavelength as hero; 0 outside the intervals.
    pub fn pdf(&self, atm: &Atmosphere, k: &Coefficients, ray: &Ray, t: f64) -> SampledSpectrum {
        let inside = self.lit.intervals[..self.lit.count]
            .iter()
            .any(|&(a, b)| t >= a && t <= b);
        if !inside {
            return SampledSpectrum::zero();
        }
        let tau = atm.optical_depth(ray, self.l1, t, k);
        let (r0, mu0) = ray.origin_radius_mu();
        let (r, _) = crate::math::ray::radius_mu(r0, mu0, t);
        let (_, sigma_t) = atm.sigma_at(r, k);
        SampledSpectrum::from_fn(|j| {
            if self.norm[j] > 0.0 {
                sigma_t[j] * (-tau[j]).exp() / self.norm[j]
            } else {
                0.0
            }
        })
    }
}

#[cfg(test)]
mod tests;
