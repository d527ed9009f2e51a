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
//! * `shadow-aware-product`: shadow-aware, times a piecewise-exponential estimate of the
//!   transmittance towards the star (after Villeneuve et al. 2021, "Practical product sampling
//!   for single scattering in media"): the star's optical depth `τ★` is evaluated at the ends of
//!   each lit interval (interpolated in the atmosphere's
//!   [`column_table`](crate::atmosphere::column_table), since it only shapes the density: the
//!   weights divide by the same density), and an interval whose ends see it differ by more
//!   than `ln`[`PRODUCT_SPREAD`] is cut into [`PRODUCT_BINS`] pieces of equal opacity (to
//!   within [`EDGE_TOLERANCE`], at the lanes' mean extinction, so the pieces do not depend on
//!   which lane is the hero) with `τ★` at every edge. Inside a piece `ln T★` is interpolated linearly in the camera-side opacity `s`, so
//!   the density in `s` is `∝ e^{−s}·e^{ℓ₀ + (ℓ₁−ℓ₀)s/Δ}` — one exponential, drawn exactly —
//!   and the pdf is `e^{ℓ(t)} σ_t T(l1, t) / Σ_j m_j`. The log-weights are taken relative to
//!   the largest and floored at `ln`[`PRODUCT_FLOOR`], so no lit point loses its density. Near
//!   the terminator `T★` rises by orders of magnitude inside one lit interval; the plain sampler
//!   puts most collisions where it is still tiny.
//!
//! All three are "mass per interval, then uniform in opacity within the interval": each
//! prepared sampler holds its intervals, the optical depth before and across each, and the
//! normaliser, per wavelength. The distance is drawn with the hero wavelength's extinction; the
//! pdf is evaluated for every wavelength, for the hero-wavelength MIS. Opacities use `exp_m1`.

pub mod shadow;

use crate::atmosphere::{Atmosphere, AtmosphereInterval, Coefficients, Columns, MAX_CONSTITUENTS};
use crate::math::float::{opacity, opacity_to_tau};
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
    ShadowAwareProduct,
}

crate::named_enum!(DistanceSamplerKind, "sampler", [
    FreeFlight => "free-flight",
    Nds => "nds",
    ShadowAware => "shadow-aware",
    ShadowAwareProduct => "shadow-aware-product",
]);

impl DistanceSamplerKind {
    /// Whether the technique cuts the shadow out of the ray (and so samples only lit parts).
    #[inline]
    pub fn cuts_shadow(self) -> bool {
        matches!(
            self,
            DistanceSamplerKind::ShadowAware | DistanceSamplerKind::ShadowAwareProduct
        )
    }
}

/// Pieces per lit interval of `shadow-aware-product`.
pub const PRODUCT_BINS: usize = 4;
/// `shadow-aware-product` cuts a lit interval into pieces only where the transmittance towards
/// the star differs by more than this factor between its ends.
pub const PRODUCT_SPREAD: f64 = 3.0;
/// The smallest weight of a `shadow-aware-product` piece, relative to the largest.
pub const PRODUCT_FLOOR: f64 = 1e-3;
/// `shadow-aware-product` halves (in opacity) a piece whose ends' star log-transmittances
/// differ by more than this (lanes' mean, floored like the weights), the largest difference
/// first, up to [`PRODUCT_MAX_BINS`] pieces per lit interval.
pub const PRODUCT_SPLIT: f64 = 0.5;
/// How near its target opacity (relative) a `shadow-aware-product` piece edge is placed: an
/// edge needs exact columns, not an exact place (the pieces need not be of equal opacity), and
/// each step of the inversion costs a column of every constituent.
const EDGE_TOLERANCE: f64 = 0.05;
/// Most pieces of one lit interval of `shadow-aware-product`.
pub const PRODUCT_MAX_BINS: usize = 8;
/// Most pieces a prepared sampler holds (two lit intervals, each cut into bins).
const MAX_PIECES: usize = 2 * PRODUCT_MAX_BINS;

/// Each constituent's phase function `p_c(ω·d)` for one scattering direction, per wavelength
/// (see [`PreparedDistance::with_whole_columns`]).
#[derive(Clone, Copy, Debug)]
pub struct ScatterWeights(pub [SampledSpectrum; MAX_CONSTITUENTS]);

impl ScatterWeights {
    /// `ln(Σ σ_s,c p_c ρ_c / Σ σ_t,c ρ_c)` at radius `r` per wavelength, `−∞` where nothing scatters
    /// (the product's floor takes it). At the atmosphere's top edge, where the densities end,
    /// the ratio just below it (it only enters as the weight at a piece's end); where nothing
    /// is there at all, the largest constituent's ratio.
    fn log_albedo(&self, atm: &Atmosphere, k: &Coefficients, r: f64) -> SampledSpectrum {
        let d = atm.densities(r.min(atm.top_radius - 1.0));
        let (mut num, mut den) = (SampledSpectrum::zero(), SampledSpectrum::zero());
        for c in 0..k.count {
            if d[c] > 0.0 {
                num += k.sigma_s[c] * (self.0[c] * d[c]);
                den += k.sigma_t[c] * d[c];
            }
        }
        SampledSpectrum::from_fn(|l| {
            if den[l] > 0.0 {
                (num[l] / den[l]).ln()
            } else {
                let ratio = |c: usize| {
                    if k.sigma_t[c][l] > 0.0 {
                        k.sigma_s[c][l] * self.0[c][l] / k.sigma_t[c][l]
                    } else {
                        0.0
                    }
                };
                (0..k.count).map(ratio).fold(0.0, f64::max).ln()
            }
        })
    }
}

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
    /// The pieces sampled: the lit intervals, or (product) their bins, in increasing order.
    pieces: usize,
    piece: [(f64, f64); MAX_PIECES],
    /// Optical depth from `l1` to the start of each piece.
    tau_before: [SampledSpectrum; MAX_PIECES],
    /// Optical depth across each piece.
    tau_across: [SampledSpectrum; MAX_PIECES],
    /// Constituent columns across each piece (reused by the inversion).
    col_across: [Columns; MAX_PIECES],
    /// Log-weights at the start and the end of each piece, relative to the largest (0 but for
    /// the product sampler).
    ell: [[SampledSpectrum; 2]; MAX_PIECES],
    /// Sampling mass of each piece: `T(l1, j0)·O(J)`, or for the product sampler
    /// `T(l1, j0)·e^{ℓ₀}·∫₀^Δ e^{−c s} ds` with `c = 1 − (ℓ₁ − ℓ₀)/Δ`.
    mass: [SampledSpectrum; MAX_PIECES],
    /// Normaliser of the pdf: 1 (free flight), `O(I)` (NDS) or `Σ m_j` (shadow-aware).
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
        Self::with_whole_columns(kind, atm, k, ray, iv, star_dir, shadow_radius, None, None)
    }

    /// [`PreparedDistance::new`] reusing the caller's columns of the whole interval `iv`
    /// (`whole`), wherever an interval to be sampled is the whole one (always for `nds` and
    /// `free-flight`, and for `shadow-aware` on unshadowed rays): a path tracer that needs them
    /// anyway saves an optical depth per segment.
    ///
    /// `scatter`, if given, holds each constituent's phase function `p_c(ω·d)` towards the
    /// star (per wavelength): `shadow-aware-product` then also follows the
    /// phase-weighted scattering albedo `Σ σ_s,c p_c ρ_c / σ_t` along the ray (see
    /// [`ScatterWeights`]), so its density is `∝ Σ σ_s,c p_c ρ_c T T★` rather than
    /// `σ_t T T★`: near the horizon at dusk ozone absorbs three times what the air scatters at
    /// 25 km, and the forward-peaked aerosols outshine the air below 8 km.
    #[allow(clippy::too_many_arguments)] // the seven of `new`, plus the optional reuse and weights
    pub fn with_whole_columns(
        kind: DistanceSamplerKind,
        atm: &Atmosphere,
        k: &Coefficients,
        ray: &Ray,
        iv: AtmosphereInterval,
        star_dir: DVec3,
        shadow_radius: f64,
        whole: Option<&Columns>,
        scatter: Option<&ScatterWeights>,
    ) -> Self {
        let (l1, l2) = (iv.t0, iv.t1);
        let lit = if kind.cuts_shadow() {
            lit_intervals(ray, l1, l2, star_dir, shadow_radius)
        } else {
            LitIntervals {
                case: ShadowCase::Unshadowed,
                count: 1,
                intervals: [(l1, l2), (0.0, 0.0)],
            }
        };
        let zero = SampledSpectrum::zero();
        let one = SampledSpectrum::splat(1.0);
        let mut p = PreparedDistance {
            kind,
            l1,
            l2,
            lit,
            pieces: 0,
            piece: [(0.0, 0.0); MAX_PIECES],
            tau_before: [zero; MAX_PIECES],
            tau_across: [zero; MAX_PIECES],
            col_across: [[0.0; MAX_CONSTITUENTS]; MAX_PIECES],
            ell: [[zero; 2]; MAX_PIECES],
            mass: [zero; MAX_PIECES],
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
            if kind == DistanceSamplerKind::ShadowAwareProduct {
                // The star's log-transmittance at the ends; the interval is cut only where it
                // changes along it (by more than PRODUCT_SPREAD, lanes' mean), which keeps the
                // cost near shadow-aware's elsewhere.
                // (`T★` from the atmosphere's column table: it only shapes the density, and
                // the Chapman columns of every edge cost as much as the rest of the NEE.)
                let ell = |t: f64| {
                    let x = ray.at(t);
                    let l = atm.optical_depth_to_space_estimate(x, star_dir, k).map(|x| -x);
                    match scatter {
                        Some(w) => l + w.log_albedo(atm, k, x.length()),
                        None => l,
                    }
                };
                let (ea, eb) = (ell(a), ell(b));
                if (ea.mean() - eb.mean()).abs() > PRODUCT_SPREAD.ln() {
                    let most = if scatter.is_some() {
                        PRODUCT_MAX_BINS
                    } else {
                        PRODUCT_BINS
                    };
                    let edges = product_edges(atm, k, ray, a, b, &col, ea, eb, &ell, most);
                    for j in 0..edges.count - 1 {
                        let (pa, ca, e0) = edges.at[j];
                        let (pb, cb, e1) = edges.at[j + 1];
                        let pcol: Columns = std::array::from_fn(|c| (cb[c] - ca[c]).max(0.0));
                        p.push_piece((pa, pb), pcol, &mut before, k);
                        p.ell[p.pieces - 1] = [e0, e1];
                    }
                } else {
                    p.push_piece((a, b), col, &mut before, k);
                    p.ell[p.pieces - 1] = [ea, eb];
                }
            } else {
                p.push_piece((a, b), col, &mut before, k);
            }
            pos = b;
        }
        if kind == DistanceSamplerKind::ShadowAwareProduct {
            p.relative_log_weights();
            for j in 0..p.pieces {
                let [e0, e1] = p.ell[j];
                p.mass[j] = SampledSpectrum::from_fn(|l| {
                    let (delta, c) = exponent(p.tau_across[j][l], e0[l], e1[l]);
                    (e0[l] - p.tau_before[j][l]).exp() * delta * exprel_neg(c * delta)
                });
            }
        } else {
            for j in 0..p.pieces {
                p.mass[j] = p.tau_before[j].exp_neg() * p.tau_across[j].map(opacity);
            }
        }
        p.norm = match kind {
            DistanceSamplerKind::FreeFlight => one,
            _ => p.mass[..p.pieces].iter().fold(zero, |acc, &m| acc + m),
        };
        p
    }

    /// Appends the piece `range` with columns `col`, after optical depth `before` (which it
    /// advances past the piece).
    #[inline]
    fn push_piece(&mut self, range: (f64, f64), col: Columns, before: &mut SampledSpectrum, k: &Coefficients) {
        let across = Atmosphere::tau_from_columns(&col, k);
        let j = self.pieces;
        self.piece[j] = range;
        self.col_across[j] = col;
        self.tau_before[j] = *before;
        self.tau_across[j] = across;
        *before += across;
        self.pieces += 1;
    }

    /// The product sampler's log-weights relative to each lane's largest, floored at
    /// `ln`[`PRODUCT_FLOOR`] (all 0 where the star is dark everywhere on the ray).
    fn relative_log_weights(&mut self) {
        let mut largest = SampledSpectrum::splat(f64::NEG_INFINITY);
        for e in &self.ell[..self.pieces] {
            largest = SampledSpectrum::from_fn(|l| largest[l].max(e[0][l]).max(e[1][l]));
        }
        let floor = PRODUCT_FLOOR.ln();
        for e in &mut self.ell[..self.pieces] {
            for x in e.iter_mut() {
                *x = SampledSpectrum::from_fn(|l| {
                    if largest[l].is_finite() {
                        (x[l] - largest[l]).max(floor)
                    } else {
                        0.0
                    }
                });
            }
        }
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
        for i in 0..self.pieces {
            if m < self.mass[i][0] {
                pick = Some(i);
                break;
            }
            m -= self.mass[i][0];
        }
        let i = pick?;
        let (a, b) = self.piece[i];
        let xi = (m / self.mass[i][0]).clamp(0.0, 1.0);
        let tau_local = if self.kind == DistanceSamplerKind::ShadowAwareProduct {
            // Density ∝ e^{−c s} in the piece's opacity s ∈ [0, Δ].
            let [e0, e1] = self.ell[i];
            let (delta, c) = exponent(self.tau_across[i][0], e0[0], e1[0]);
            sample_exponential(c, delta, xi)
        } else {
            // Uniform in opacity inside the interval: τ' = −ln(1 − ξ' O(J)).
            let o = opacity(self.tau_across[i][0]);
            opacity_to_tau(xi * o)
        };
        let weights: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|c| k.sigma_t[c][0]);
        let (r0, mu0) = ray.origin_radius_mu();
        let (ra, mua) = crate::math::ray::radius_mu(r0, mu0, a);
        let target = tau_local.min(self.tau_across[i][0]);
        let (s, col) = atm.invert_in_segment(ra, mua, b - a, &self.col_across[i], target, &weights)?;
        let t = a + s;
        let tau = self.tau_before[i] + Atmosphere::tau_from_columns(&col, k);
        let (r, _) = crate::math::ray::radius_mu(r0, mu0, t);
        let (_, sigma_t) = atm.sigma_at(r, k);
        // A draw next to a piece's far end that rounds onto the atmosphere's top edge (ξ ≈ 1 on
        // a segment that leaves the air) lands where the densities end: it has no density and
        // no light to give, so it gives no sample (a set of measure zero: no bias).
        if r >= atm.top_radius && !(sigma_t[0] > 0.0) {
            return None;
        }
        let pdf = SampledSpectrum::from_fn(|j| self.density_in(i, j, sigma_t[j], tau[j]));
        debug_assert!(pdf.is_finite() && pdf[0] > 0.0, "distance pdf {pdf:?} at t = {t}");
        Some(DistanceSample { t, pdf, tau, sigma_t })
    }

    /// Density (m⁻¹) of distance `t` for each wavelength as hero; 0 outside the intervals.
    pub fn pdf(&self, atm: &Atmosphere, k: &Coefficients, ray: &Ray, t: f64) -> SampledSpectrum {
        let Some(i) = self.piece[..self.pieces].iter().position(|&(a, b)| t >= a && t <= b) else {
            return SampledSpectrum::zero();
        };
        let tau = atm.optical_depth(ray, self.l1, t, k);
        let (r0, mu0) = ray.origin_radius_mu();
        let (r, _) = crate::math::ray::radius_mu(r0, mu0, t);
        let (_, sigma_t) = atm.sigma_at(r, k);
        SampledSpectrum::from_fn(|j| self.density_in(i, j, sigma_t[j], tau[j]))
    }

    /// The density of lane `j` as hero in piece `i`, at a point with extinction `sigma_t` and
    /// optical depth `tau` from `l1`: `e^{ℓ(s)} σ_t e^{−τ} / norm`, `ℓ` interpolated linearly
    /// in the piece's opacity `s = τ − τ_before` (0 but for the product sampler).
    #[inline]
    fn density_in(&self, i: usize, j: usize, sigma_t: f64, tau: f64) -> f64 {
        let [e0, e1] = self.ell[i];
        let (delta, e0, e1) = (self.tau_across[i][j], e0[j], e1[j]);
        let ell = if delta > 0.0 {
            let s = (tau - self.tau_before[i][j]).clamp(0.0, delta);
            e0 + (e1 - e0) * (s / delta)
        } else {
            e0
        };
        piece_density(ell.exp(), sigma_t, tau, self.norm[j])
    }
}

/// A product piece's opacity `Δ` and decay rate `c = 1 − (ℓ₁ − ℓ₀)/Δ` in its opacity (`c = 1`
/// for an empty piece).
#[inline]
fn exponent(delta: f64, e0: f64, e1: f64) -> (f64, f64) {
    if delta > 0.0 {
        (delta, 1.0 - (e1 - e0) / delta)
    } else {
        (0.0, 1.0)
    }
}

/// `(1 − e^{−x})/x` (1 at 0), stable for small `|x|`; `x ≥ ln PRODUCT_FLOOR` here, so no
/// overflow.
#[inline]
fn exprel_neg(x: f64) -> f64 {
    if x.abs() < 1e-9 {
        1.0 - 0.5 * x
    } else {
        -(-x).exp_m1() / x
    }
}

/// The inverse CDF of the density `∝ e^{−c s}` on `[0, Δ]` at `ξ`.
#[inline]
fn sample_exponential(c: f64, delta: f64, xi: f64) -> f64 {
    let x = c * delta;
    let s = if x.abs() < 1e-9 {
        xi * delta
    } else {
        -(xi * (-x).exp_m1()).ln_1p() / c
    };
    s.clamp(0.0, delta)
}

/// The density `w σ_t e^{−τ} / norm` of a piece of weight `w` (0 where `norm` is 0). Behind a
/// dense limb at a short wavelength `σ_t e^{−τ}` can underflow to 0 although the piece had mass
/// and was drawn (a zero hero pdf: found by `tests/random_scenes.rs` when the weights were the
/// raw transmittance), so that case is taken in logarithms.
#[inline]
fn piece_density(w: f64, sigma_t: f64, tau: f64, norm: f64) -> f64 {
    if !(norm > 0.0) {
        return 0.0;
    }
    let p = w * sigma_t * (-tau).exp() / norm;
    if p == 0.0 && w > 0.0 && sigma_t > 0.0 {
        (w.ln() + sigma_t.ln() - tau - norm.ln()).exp()
    } else {
        p
    }
}

/// The edges of a product-sampled lit interval: position, columns from its start, and the
/// star's log-transmittance there.
struct ProductEdges {
    count: usize,
    at: [(f64, Columns, SampledSpectrum); PRODUCT_MAX_BINS + 1],
}

/// Cuts `[a, b]` (columns `col`, log-weights `ea`, `eb` at the ends, `ell` at any
/// point) into [`PRODUCT_BINS`] pieces of equal opacity (to within [`EDGE_TOLERANCE`]) at the
/// lanes' mean extinction, then halves (in that opacity, as nearly), while fewer than `most`
/// pieces exist, the piece with the largest mass times log-weight difference among those whose
/// ends differ by more than [`PRODUCT_SPLIT`].
/// Near the terminator `T★` climbs from nothing to nearly 1 inside the first of the equal
/// pieces that reaches high air, and one exponential in opacity cannot follow it there.
#[allow(clippy::too_many_arguments)] // the interval, its columns, and its ends' weights
fn product_edges(
    atm: &Atmosphere,
    k: &Coefficients,
    ray: &Ray,
    a: f64,
    b: f64,
    col: &Columns,
    ea: SampledSpectrum,
    eb: SampledSpectrum,
    ell: &dyn Fn(f64) -> SampledSpectrum,
    most: usize,
) -> ProductEdges {
    let zero_col = [0.0; MAX_CONSTITUENTS];
    let mut e = ProductEdges {
        count: 1,
        at: [(a, zero_col, ea); PRODUCT_MAX_BINS + 1],
    };
    for (_, pb, pcol) in product_bins(atm, k, ray, a, b, col) {
        let prev = e.at[e.count - 1].1;
        let cum: Columns = std::array::from_fn(|c| prev[c] + pcol[c]);
        let end = if pb >= b { eb } else { ell(pb) };
        e.at[e.count] = (pb, if pb >= b { *col } else { cum }, end);
        e.count += 1;
    }
    let n = k.count;
    let mean: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|c| if c < n { k.sigma_t[c].mean() } else { 0.0 });
    let opacity_at = |c: &Columns| (0..n).map(|i| mean[i] * c[i]).sum::<f64>();
    let (r0, mu0) = ray.origin_radius_mu();
    let (ra, mua) = crate::math::ray::radius_mu(r0, mu0, a);
    while e.count - 1 < most {
        // The weights are floored at PRODUCT_FLOOR of the largest: differences below it do not count.
        let top = e.at[..e.count]
            .iter()
            .map(|x| x.2.mean())
            .fold(f64::NEG_INFINITY, f64::max);
        let floored = |x: f64| x.max(top + PRODUCT_FLOOR.ln());
        // Of the pieces that differ by more than PRODUCT_SPLIT, the one with the most mass
        // times difference: a dim piece near the shadow matters less than a bright one.
        let (mut worst, mut score) = (None, 0.0);
        for j in 0..e.count - 1 {
            let (e0, e1) = (floored(e.at[j].2.mean()), floored(e.at[j + 1].2.mean()));
            let d = (e1 - e0).abs();
            let (o0, o1) = (opacity_at(&e.at[j].1), opacity_at(&e.at[j + 1].1));
            let mass = (e0.max(e1) - top - o0).exp() * opacity(o1 - o0);
            if d > PRODUCT_SPLIT && d * mass > score {
                (worst, score) = (Some(j), d * mass);
            }
        }
        let Some(j) = worst else { break };
        let target = 0.5 * (opacity_at(&e.at[j].1) + opacity_at(&e.at[j + 1].1));
        let Some((s, c)) = atm.invert_in_segment_within(ra, mua, b - a, col, target, &mean, EDGE_TOLERANCE) else {
            break;
        };
        let t = a + s;
        if !(t > e.at[j].0 && t < e.at[j + 1].0) {
            break;
        }
        e.at.copy_within(j + 1..e.count, j + 2);
        e.at[j + 1] = (t, c, ell(t));
        e.count += 1;
    }
    e
}

/// Cuts `[a, b]` (columns `col`) into [`PRODUCT_BINS`] pieces of equal opacity (to within
/// [`EDGE_TOLERANCE`]) at the lanes' mean extinction; fewer where the inversion cannot place an
/// edge. Each piece with its columns.
fn product_bins(
    atm: &Atmosphere,
    k: &Coefficients,
    ray: &Ray,
    a: f64,
    b: f64,
    col: &Columns,
) -> impl Iterator<Item = (f64, f64, Columns)> {
    let n = k.count;
    let mean: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|c| if c < n { k.sigma_t[c].mean() } else { 0.0 });
    let tau: f64 = (0..n).map(|c| mean[c] * col[c]).sum();
    let o = opacity(tau);
    let (r0, mu0) = ray.origin_radius_mu();
    let (ra, mua) = crate::math::ray::radius_mu(r0, mu0, a);
    let mut edges = [(a, [0.0; MAX_CONSTITUENTS]); PRODUCT_BINS + 1];
    let mut count = 1;
    if tau > 0.0 && tau.is_finite() {
        for j in 1..PRODUCT_BINS {
            let target = opacity_to_tau(j as f64 / PRODUCT_BINS as f64 * o);
            if let Some((s, c)) = atm.invert_in_segment_within(ra, mua, b - a, col, target, &mean, EDGE_TOLERANCE) {
                let t = a + s;
                if t > edges[count - 1].0 && t < b {
                    edges[count] = (t, c);
                    count += 1;
                }
            }
        }
    }
    edges[count] = (b, *col);
    (0..count).map(move |j| {
        let (ta, ca) = edges[j];
        let (tb, cb) = edges[j + 1];
        let pc: Columns = std::array::from_fn(|c| (cb[c] - ca[c]).max(0.0));
        (ta, tb, pc)
    })
}

#[cfg(test)]
mod tests;
