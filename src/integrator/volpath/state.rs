//! What a path carries from one segment to the next: its throughput, its ray, the previous
//! medium vertex (for the light MIS of an escape) and its depth; and the branches of a camera
//! path that wait to be traced after splitting.

use super::escape::PhaseVertex;
use crate::atmosphere::MAX_CONSTITUENTS;
use crate::integrator::{HeroMis, Layers, MultipleScattering, PathSpectra};
use crate::math::Ray;
use crate::spectral::SampledSpectrum;
use crate::world::World;

/// What every step of a camera path reads: the world, the path's spectra and the settings.
#[derive(Clone, Copy)]
pub struct Tracer<'a> {
    pub world: &'a World,
    pub ps: &'a PathSpectra,
    pub settings: &'a MultipleScattering,
    /// Each constituent's hero extinction cross-section, the free flight's weights.
    pub weights_h: [f64; MAX_CONSTITUENTS],
}

/// A path's throughput under spectral MIS: `β_j = f_j/p_hero` per wavelength and the ratios
/// `r_k = p_k/p_hero` of every decision's density with wavelength `k` as hero to the hero's.
/// The driver only scales it and asks it to weigh contributions; the steps update it.
#[derive(Clone, Copy, Debug)]
pub struct Throughput {
    pub(super) beta: SampledSpectrum,
    pub(super) r: SampledSpectrum,
}

impl Throughput {
    /// The throughput of a camera ray: 1 at every wavelength.
    pub fn one() -> Self {
        Throughput {
            beta: SampledSpectrum::splat(1.0),
            r: SampledSpectrum::splat(1.0),
        }
    }

    /// One number for roulette and splitting: the lanes' largest `β` over the mean of the
    /// spectral MIS ratios.
    #[inline]
    pub fn scale(&self) -> f64 {
        (self.beta / self.r.mean()).0.iter().fold(0.0f64, |a, &b| a.max(b))
    }

    /// Divides `β` by `x` (a survival probability, a branch count).
    #[inline]
    pub fn divide(&mut self, x: f64) {
        self.beta = self.beta / x;
    }

    /// Whether the path can carry no more light (`β` zero or not finite).
    #[inline]
    pub fn is_spent(&self) -> bool {
        !self.beta.is_finite() || self.beta.is_zero()
    }

    /// The contribution `β f / combine(r·p)` of an estimate `f` reached by strategies whose
    /// summed densities are `p` per wavelength as hero (balance heuristic over wavelengths and
    /// strategies); `None` where that density is 0.
    #[inline]
    pub fn weigh(&self, f: SampledSpectrum, p: SampledSpectrum, mis: HeroMis) -> Option<SampledSpectrum> {
        let denom = mis.combine(self.r * p);
        (denom > 0.0).then(|| self.beta * f / denom)
    }

    /// The contribution `β c / combine(r)` of light `c` that only this path's own decisions
    /// reach (no competing strategy); `None` where that density is 0.
    #[inline]
    pub fn weigh_alone(&self, c: SampledSpectrum, mis: HeroMis) -> Option<SampledSpectrum> {
        let denom = mis.combine(self.r);
        (denom > 0.0).then(|| self.beta * c / denom)
    }
}

/// A path at the start of its segment `depth` (1 is the camera ray).
#[derive(Clone, Copy)]
pub struct PathState {
    pub throughput: Throughput,
    pub ray: Ray,
    /// The previous medium vertex; `None` after the camera or a ground bounce.
    pub prev: Option<PhaseVertex>,
    pub depth: u32,
}

impl PathState {
    /// A camera ray, before its first segment.
    pub fn camera(ray: Ray) -> Self {
        PathState {
            throughput: Throughput::one(),
            ray,
            prev: None,
            depth: 1,
        }
    }
}

/// The branches of one camera path that wait to be traced (from splitting), and how many more
/// the camera path may make.
pub struct Branches {
    pub waiting: Vec<PathState>,
    pub left: u32,
}

impl Branches {
    /// No branch waiting, a budget of `left` extra branches.
    pub fn new(left: u32) -> Self {
        Branches {
            waiting: Vec::new(),
            left,
        }
    }
}

/// Files a contribution of a path with `events` scattering events (a ground reflection counts
/// as one).
#[inline]
pub fn add(out: &mut Layers, events: u32, c: SampledSpectrum) {
    if events == 0 {
        out.direct += c;
    } else if events == 1 {
        out.single += c;
    } else {
        out.multiple += c;
    }
}
