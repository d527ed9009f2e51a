//! Integrators behind one interface, [`Integrator`]: single scattering with next-event
//! estimation of the lights, and the multiple-scattering path tracer. Render, probe, converge
//! and compare all call [`Integrator::radiance`]; the deterministic reference lives beside them.
//!
//! An integrator sees the runtime [`World`] (atmosphere, ground, lights), a ray, the path's
//! wavelengths and a random stream — never the TOML schema.

mod auto;
pub mod emission;
pub mod mixture;
pub mod nee;
pub mod reference;
pub mod single;
pub mod volpath;

use crate::atmosphere::Coefficients;
use crate::distance::DistanceSamplerKind;
use crate::light::MAX_LIGHTS;
use crate::math::Ray;
use crate::sampling::Stream;
use crate::spectral::{SampledSpectrum, SampledWavelengths};
use crate::world::World;
use serde::{Deserialize, Serialize};

pub use auto::{
    AUTO_LIT_SHARE, AUTO_NIGHT_DEPRESSION_DEG, EstimatorChoice, MsEstimator, auto_estimator, lit_share_of_zenith,
};

/// How the estimates at the four hero wavelengths are weighted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum HeroMis {
    /// One-sample MIS with the balance heuristic over the wavelengths: divide by the mean of
    /// the four pdfs (Wilkie et al. 2014).
    #[default]
    Balance,
    /// Divide by the hero wavelength's pdf alone (as the paper did); unbiased, noisier.
    Hero,
}

impl HeroMis {
    /// The combined density of a sample from the per-wavelength densities `p`: their mean
    /// (balance) or the hero's.
    #[inline]
    pub fn combine(self, p: SampledSpectrum) -> f64 {
        match self {
            HeroMis::Balance => p.mean(),
            HeroMis::Hero => p[0],
        }
    }
}

/// Which light transport to compute (`render.integrator` in the TOML).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorKind {
    /// Single scattering with NEE of the lights (the paper's Fig. 1–7, 10).
    Single,
    /// Path-traced multiple scattering with NEE on every segment (Fig. 8, 9).
    Multiple,
}

/// How the multiple-scattering path tracer samples its paths, as built (the scene's
/// [`EstimatorChoice`] resolved).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Estimator {
    /// The mixture's phase function alone (constituent ∝ hero scattering, then its phase),
    /// free-flight collisions, shadow-aware NEE.
    Baseline,
    /// One-sample MIS of the phase function with a lobe about the light's centre
    /// (Buras & Mayer 2011's detector directional importance sampling; see [`StarLobe`]).
    StarDirected,
    /// The precomputed radiance guide ([`crate::guide::RadianceGuide`], scattering orders 1–3):
    /// directions by one-sample MIS of the phase function with the guide, collisions by a
    /// mixture of free flight with the guide's importance along the segment, and product NEE
    /// (`shadow-aware-product`) on the guided segments ([`Guided`]).
    Guided,
    /// The twilight estimator: phase function, star lobe and radiance guide in one mixture.
    Twilight,
}

crate::named_enum!(HeroMis, "hero-wavelength weighting", [Balance => "balance", Hero => "hero"]);
crate::named_enum!(Estimator, "multiple-scattering estimator", [Baseline => "baseline", StarDirected => "star-directed", Guided => "guided", Twilight => "twilight"]);
crate::named_enum!(IntegratorKind, "integrator", [Single => "single", Multiple => "multiple"]);

/// Single scattering: one NEE sample along the camera ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingleScattering {
    pub sampler: DistanceSamplerKind,
    pub mis: HeroMis,
}

/// Multiple scattering: a volumetric path tracer (see [`multiple`]).
#[derive(Clone, Debug, PartialEq)]
pub struct MultipleScattering {
    pub sampler: DistanceSamplerKind,
    pub mis: HeroMis,
    /// Most scattering events per path (≥ 1; 1 equals single scattering).
    pub max_depth: u32,
    /// Weight NEE against phase sampling that reaches a light (balance heuristic).
    pub light_mis: bool,
    /// `None`: directions from the phase function (`render.estimator = "baseline"`);
    /// `Some`: from the star-directed mixture.
    pub star_directed: Option<StarLobe>,
    /// `Some`: the radiance guide takes a share of the direction mixture.
    pub guide: Option<Guided>,
}

/// The radiance guide's share of the direction mixture at a medium vertex:
/// `q(ω) = (1 − α_s − α_g)·p_phase,mix + α_s·p_lobe + α_g·p_guide(x, ω)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Guided {
    /// Probability α_g of drawing from the guide (with the lobe's, below 1); also the guided
    /// share of the ground's bounce (against the cosine).
    pub fraction: f64,
    /// The guide's share at a medium vertex where the air scatters broadly (Rayleigh), blended
    /// with `fraction` by the broad part of the scattering there
    /// ([`mixture::BroadAir`]); with `fraction` 0 the guide takes no share anywhere.
    pub fraction_broad: f64,
    /// The guide takes part at the first `max_depth` scattering vertices of a path (≥ 1);
    /// deeper ones draw from the phase function (and lobe) alone. A mixture weight
    /// `f/q ≤ f/((1 − α_g) p)` compounds along a path that keeps leaving the guide's lobe, which
    /// made rare, bright deep-twilight paths heavier-tailed when every vertex was guided.
    pub max_depth: u32,
    /// NEE along the segments that leave guided vertices (and the camera ray) draws its
    /// distance with `shadow-aware-product` where the path's sampler is `shadow-aware`: a
    /// guided direction heads for the lit shell near the terminator, where the star's
    /// transmittance varies by orders of magnitude along the segment. Elsewhere the plain
    /// sampler, which is cheaper.
    pub product_nee: bool,
    /// Probability α_d of drawing a guided segment's collision from the guide's estimate of
    /// where collisions send light back along it ([`crate::guide::SegmentImportance`],
    /// forced inside the segment) instead of by free flight (in [0, 1); 0 is free flight
    /// alone). Applies on the first `max_depth` segments, where the vertices are guided: a
    /// free flight rarely carries a path up to the thin air that sees the lit shell.
    pub distance_fraction: f64,
    /// Russian roulette from the third vertex keeps a path with probability at least
    /// `β L̃(x, ω)/Ĩ` (with a floor; at most 1): the guide's radiance ahead of it `L̃` times
    /// its throughput `β`, over the guide's estimate `Ĩ` of the light along the camera ray
    /// (the camera ray's collision importance integrated along it, or where the guided
    /// collisions are off one lookup where it enters the air; plus the ground's light where
    /// the ray ends on it; the splitting's too). A path whose throughput is low
    /// but whose direction heads for bright light — a vertex in the shadowed air looking at
    /// the twilight arch — is kept instead of surviving rarely with a large weight; `false` is
    /// the throughput alone, as before.
    pub roulette: bool,
    /// Splitting by the guide (the other half of Vorba & Křivánek's ADRRS): at the start of a
    /// segment after the first vertex, where `s = β L̃(x, ω)/Ĩ ≥ 4` (`volpath::SPLIT_AT`; `Ĩ`
    /// the roulette's estimate of the pixel), the path goes on as `⌊s/2⌋`
    /// branches, each with `1/n` of its throughput, as long as the camera path has made fewer
    /// than `split` extra branches (0: no splitting; `n` then capped by what is left). A path that carries a
    /// large weight into bright light — a long grazing segment from the shadowed air into the
    /// sunlit air far away, or a throughput grown by many mixture weights — spreads its one
    /// bright NEE over several independent ones. Any `n` chosen from the path so far keeps the
    /// estimate unbiased.
    pub split: u32,
    /// The precomputed table, built on first use (shared by all threads and by copies of the
    /// integrator).
    pub table: std::sync::Arc<crate::guide::LazyGuide>,
}

/// The star-directed direction mixture at a medium vertex:
/// `q(ω) = (1 − fraction)·p_phase,mix(ω_in·ω) + fraction·Σ_l P_l·p_HG(g; s_l·ω)`, with `s_l` the
/// centre direction of light `l` and `P_l` its selection pmf (see [`multiple`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StarLobe {
    /// Probability α of drawing from the lobe (in `[0, 1)`).
    pub fraction: f64,
    /// Henyey-Greenstein asymmetry of the lobe about the light's centre (in `(-1, 1)`).
    pub g: f64,
}

impl MultipleScattering {
    /// The estimator these settings make (`auto` was resolved when the scene was built): the
    /// star lobe and the guide are its parts.
    pub fn estimator(&self) -> Estimator {
        match (self.star_directed.is_some(), self.guide.is_some()) {
            (false, false) => Estimator::Baseline,
            (true, false) => Estimator::StarDirected,
            (false, true) => Estimator::Guided,
            (true, true) => Estimator::Twilight,
        }
    }

    /// One path-traced estimate (see [`volpath::multiple_scattering`]).
    #[inline]
    pub fn radiance_of(&self, world: &World, ray: &Ray, ps: &PathSpectra, stream: &mut Stream) -> Radiance {
        volpath::multiple_scattering(world, self, ray, ps, stream)
    }
}

/// An integrator with its settings.
#[derive(Clone, Debug, PartialEq)]
pub enum Integrator {
    Single(SingleScattering),
    Multiple(MultipleScattering),
}

/// Radiance by where it comes from. `total` is their sum.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Layers {
    /// A light seen directly (attenuated by the atmosphere).
    pub direct: SampledSpectrum,
    /// Light scattered exactly once, in the air or on the ground.
    pub single: SampledSpectrum,
    /// Light scattered more than once.
    pub multiple: SampledSpectrum,
    /// Of `direct`, the night sky's own light (emission, the background) seen unscattered — the
    /// part of the sky that is not a light's disk (not added again into `total`).
    pub emitted: SampledSpectrum,
}

/// One estimate of the radiance along a ray, at the path's wavelengths.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Radiance {
    pub total: SampledSpectrum,
    pub layers: Layers,
}

impl Radiance {
    /// From the layers; the total is their sum.
    #[inline]
    pub fn from_layers(layers: Layers) -> Self {
        Radiance {
            total: layers.direct + layers.single + layers.multiple,
            layers,
        }
    }
}

impl Integrator {
    /// One estimate of the radiance arriving along `-ray.dir` at the ray origin
    /// (W m⁻² sr⁻¹ nm⁻¹) at the wavelengths of `ps`.
    #[inline]
    pub fn radiance(&self, world: &World, ray: &Ray, ps: &PathSpectra, stream: &mut Stream) -> Radiance {
        match self {
            Integrator::Single(s) => {
                let (l, night) = single::single_scattering_parts(world, s, ray, ps, stream);
                Radiance {
                    total: l + night,
                    layers: Layers {
                        direct: night,
                        single: l,
                        multiple: SampledSpectrum::zero(),
                        emitted: night,
                    },
                }
            }
            Integrator::Multiple(m) => volpath::multiple_scattering(world, m, ray, ps, stream),
        }
    }

    pub fn kind(&self) -> IntegratorKind {
        match self {
            Integrator::Single(_) => IntegratorKind::Single,
            Integrator::Multiple(_) => IntegratorKind::Multiple,
        }
    }

    /// The distance sampler of next-event estimation, and for multiple scattering the
    /// estimator (`auto` resolved), for messages: `shadow-aware, guided`.
    pub fn sampler_and_estimator(&self) -> String {
        match self {
            Integrator::Single(s) => s.sampler.name().to_string(),
            Integrator::Multiple(m) => format!("{}, {}", m.sampler.name(), m.estimator().name()),
        }
    }

    /// The distance sampler.
    pub fn sampler(&self) -> DistanceSamplerKind {
        match self {
            Integrator::Single(s) => s.sampler,
            Integrator::Multiple(m) => m.sampler,
        }
    }

    /// The same integrator with another distance sampler.
    pub fn with_sampler(self, sampler: DistanceSamplerKind) -> Self {
        match self {
            Integrator::Single(s) => Integrator::Single(SingleScattering { sampler, ..s }),
            Integrator::Multiple(m) => Integrator::Multiple(MultipleScattering { sampler, ..m }),
        }
    }

    /// Whether the radiance is split into meaningful layers (direct, single, multiple).
    pub fn has_layers(&self) -> bool {
        matches!(self, Integrator::Multiple(_))
    }
}

/// Per-path spectral quantities, computed once per camera sample.
#[derive(Clone, Copy, Debug)]
pub struct PathSpectra {
    pub wl: SampledWavelengths,
    /// Constituent coefficients at the path's wavelengths.
    pub k: Coefficients,
    /// Each light's irradiance at the path's wavelengths (W m⁻² nm⁻¹).
    pub irradiance: [SampledSpectrum; MAX_LIGHTS],
    /// The diffuse background's radiance above the atmosphere (W m⁻² sr⁻¹ nm⁻¹), if any.
    pub background: Option<SampledSpectrum>,
    /// Per constituent, the weight with which emission is sampled along a segment (`None`
    /// when nothing glows).
    pub emission_weights: Option<[f64; crate::atmosphere::MAX_CONSTITUENTS]>,
}

impl PathSpectra {
    pub fn new(world: &World, wl: SampledWavelengths) -> Self {
        let mut irradiance = [SampledSpectrum::zero(); MAX_LIGHTS];
        for (i, l) in world.lights().iter().enumerate() {
            irradiance[i] = wl.eval(|x| l.irradiance(x));
        }
        PathSpectra {
            wl,
            k: world.atmosphere.coefficients(&wl),
            irradiance,
            background: world.background.map(|b| wl.eval(|x| b.radiance(x))),
            emission_weights: world.emission_weights(),
        }
    }

    /// Whether the night sky's own light (emission, background) is present.
    #[inline]
    pub fn has_night_light(&self) -> bool {
        self.background.is_some() || self.emission_weights.is_some()
    }
}

#[cfg(test)]
mod tests;
