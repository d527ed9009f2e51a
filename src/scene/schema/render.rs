//! `[render]`, `[render.guide]` and `[render.experimental]`: what is computed and how.
//!
//! `[render]` holds the keys a user sets; `[render.guide]` the radiance guide's knobs (they map
//! one-to-one onto [`crate::integrator::Guided`]); `[render.experimental]` the switches that only
//! replications and ablations change (hero weighting, the pixels' random numbers, MIS of the
//! lights, the two dominated estimators and the star lobe's shape).

use crate::distance::DistanceSamplerKind;
use crate::integrator::{Estimator, EstimatorChoice, HeroMis, IntegratorKind};
use crate::sampling::PixelSampler;
use serde::{Deserialize, Serialize};

/// `[render]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderSection {
    /// `"single"` or `"multiple"` scattering.
    pub integrator: IntegratorKind,
    /// Multiple scattering: most scattering events per path (≥ 1; 1 equals single scattering).
    pub max_depth: u32,
    /// Samples per pixel (> 0).
    pub spp: u32,
    /// Seed of every random stream.
    pub seed: u64,
    /// Render a single wavelength (nm, 360–830) instead of the visible spectrum.
    pub wavelength_nm: Option<f64>,
    /// Exposure in EV relative to the automatic exposure (PNG only).
    pub exposure_ev: f64,
    /// Multiple scattering: how paths are sampled: `"auto"` (the default: `"guided"` where the
    /// planet's shadow covers the camera's sky, else `"baseline"`; see
    /// [`crate::integrator::auto_estimator`]), `"baseline"` (the phase function, free flight,
    /// shadow-aware NEE) or `"guided"` (the radiance guide, `[render.guide]`).
    pub estimator: EstimatorChoice,
    /// The distance technique of next-event estimation: `"free-flight"`, `"nds"`,
    /// `"shadow-aware"` or `"shadow-aware-product"`.
    pub distance: DistanceSamplerKind,
    /// `[render.guide]`: the radiance guide's settings.
    pub guide: GuideSection,
    /// `[render.experimental]`: switches for replications and ablations.
    pub experimental: ExperimentalSection,
}
impl Default for RenderSection {
    fn default() -> Self {
        RenderSection {
            integrator: IntegratorKind::Single,
            max_depth: 32,
            spp: 16,
            seed: 0,
            wavelength_nm: None,
            exposure_ev: 0.0,
            estimator: EstimatorChoice::Auto,
            distance: DistanceSamplerKind::ShadowAware,
            guide: GuideSection::default(),
            experimental: ExperimentalSection::default(),
        }
    }
}

/// `[render.guide]`: the radiance guide of the `"guided"` (and the experimental `"twilight"`)
/// estimator; each key is the field of the same name of [`crate::integrator::Guided`], but
/// `orders` and `resolution`, which shape its table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GuideSection {
    /// Probability of drawing a direction from the guide (in [0, 1); with the lobe's share
    /// under `"twilight"`, below 1).
    pub fraction: f64,
    /// The guide's share where the air scatters broadly (Rayleigh alone; in [0, 1)), blended
    /// with `fraction` by the broad part of the scattering at the vertex (each constituent
    /// weighted by `1 − |⟨μ⟩|`); with `fraction = 0` no direction is guided. (`"twilight"`,
    /// whose lobe takes a share as well, keeps `fraction` everywhere.)
    pub fraction_broad: f64,
    /// Probability of drawing a collision on a guided segment from the guide's importance
    /// along the segment instead of by free flight (in [0, 1); 0 is free flight alone).
    pub distance_fraction: f64,
    /// Scattering orders summed in the guide's table (1–4; 1 is the single-scattered
    /// radiance alone).
    pub orders: u32,
    /// The guide's grid `[altitudes, star angles, cosines, azimuths]` (2–128 each, cosines
    /// even, azimuths 1–128; see `guide::GuideResolution`).
    pub resolution: [u32; 4],
    /// At most this many extra branches of one camera path by splitting where the light the
    /// guide expects ahead, times the throughput, is at least 4 times its estimate of the pixel
    /// (0 to 64; 0 is no splitting).
    pub split: u32,
    /// Russian roulette lets a path survive at least in proportion to the light the guide
    /// expects ahead of it, relative to the guide's estimate of the pixel; `false` is the
    /// throughput alone.
    pub roulette: bool,
    /// NEE along the segments after guided vertices (and the camera ray) samples its distance
    /// with `shadow-aware-product` when `render.distance = "shadow-aware"`.
    pub product_nee: bool,
    /// The guide draws directions (and collisions) at the first this many scattering vertices
    /// of a path (≥ 1); without it, at every vertex (`render.max_depth`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_depth: Option<u32>,
}
impl Default for GuideSection {
    fn default() -> Self {
        GuideSection {
            fraction: 0.6,
            fraction_broad: 0.9,
            distance_fraction: 0.7,
            orders: 3,
            resolution: [16, 48, 32, 12],
            split: 16,
            roulette: true,
            product_nee: true,
            max_depth: None,
        }
    }
}

/// `[render.experimental]`: switches that replications and ablations change; a scene for
/// pictures leaves them alone.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExperimentalSection {
    /// Hero-wavelength weighting: `"balance"` (MIS over the four wavelengths) or `"hero"` (the
    /// hero's pdf alone, as the paper did).
    pub hero_mis: HeroMis,
    /// Where pixel samples draw their random numbers: `"sobol"` (the first draws of each
    /// sample from the pixel's Owen-scrambled Sobol sequence, stratified over its samples) or
    /// `"independent"` (every draw independent; the pixel's sample variance is then its error).
    pub random_numbers: PixelSampler,
    /// Multiple scattering: weight NEE of the star against phase sampling that reaches the
    /// star by the balance heuristic (`true`), or leave the star to NEE alone (`false`).
    pub light_mis: bool,
    /// Multiple scattering: an estimator that replaces `render.estimator`, for ablations:
    /// `"star-directed"` (a mixture with a lobe about the star, one-sample MIS) or
    /// `"twilight"` (guide and lobe), or any of `"baseline"` and `"guided"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimator: Option<Estimator>,
    /// `"star-directed"`, `"twilight"`: probability of drawing from the lobe about the star
    /// (in [0, 1)).
    pub star_directed_fraction: f64,
    /// `"star-directed"`, `"twilight"`: Henyey-Greenstein asymmetry of the lobe about the star
    /// (in [0, 1)).
    pub star_directed_g: f64,
}
impl Default for ExperimentalSection {
    fn default() -> Self {
        ExperimentalSection {
            hero_mis: HeroMis::Balance,
            random_numbers: PixelSampler::Sobol,
            light_mis: true,
            estimator: None,
            star_directed_fraction: 0.3,
            star_directed_g: 0.9,
        }
    }
}

impl RenderSection {
    /// The estimator asked for: `render.experimental.estimator` if given, else
    /// `render.estimator` (`auto` still to be resolved).
    pub fn estimator_choice(&self) -> EstimatorChoice {
        self.experimental
            .estimator
            .map_or(self.estimator, EstimatorChoice::Fixed)
    }

    /// Asks for the estimator `e`: the two ablation-only ones (`star-directed`, `twilight`) as
    /// `render.experimental.estimator`, the others as `render.estimator` (clearing the
    /// experimental one, which would take precedence).
    pub fn set_estimator(&mut self, e: EstimatorChoice) {
        match e {
            EstimatorChoice::Fixed(x @ (Estimator::StarDirected | Estimator::Twilight)) => {
                self.experimental.estimator = Some(x)
            }
            _ => {
                self.estimator = e;
                self.experimental.estimator = None;
            }
        }
    }
}

/// The most samples per pixel.
pub const MAX_SPP: u32 = 1 << 24;

impl RenderSection {
    /// Range checks of `[render]`, `[render.guide]` and `[render.experimental]`.
    pub fn validate(&self) -> Result<(), String> {
        use super::check::{Range::*, check, check_rows};
        let (g, x) = (&self.guide, &self.experimental);
        check(
            (1..=MAX_SPP).contains(&self.spp),
            "render.spp",
            self.spp,
            "must be 1 to 2^24 = 16777216 samples per pixel",
        )?;
        check(
            self.max_depth >= 1,
            "render.max_depth",
            self.max_depth,
            "must be at least 1",
        )?;
        if let EstimatorChoice::Fixed(e @ (Estimator::StarDirected | Estimator::Twilight)) = self.estimator {
            return Err(format!(
                "render.estimator = \"{e}\": allowed are \"auto\", \"baseline\", \"guided\"; \"{e}\" is an \
                 ablation: set render.experimental.estimator"
            ));
        }
        let unit = "must be in [0, 1)";
        check_rows(&[
            (
                "render.wavelength_nm",
                self.wavelength_nm,
                Closed(crate::spectral::LAMBDA_MIN, crate::spectral::LAMBDA_MAX),
                "must be between 360 and 830 nm",
            ),
            (
                "render.exposure_ev",
                Some(self.exposure_ev),
                Finite,
                "must be a finite number",
            ),
            ("render.guide.fraction", Some(g.fraction), ClosedOpen(0.0, 1.0), unit),
            (
                "render.guide.fraction_broad",
                Some(g.fraction_broad),
                ClosedOpen(0.0, 1.0),
                unit,
            ),
            (
                "render.guide.distance_fraction",
                Some(g.distance_fraction),
                ClosedOpen(0.0, 1.0),
                unit,
            ),
            (
                "render.experimental.star_directed_fraction",
                Some(x.star_directed_fraction),
                ClosedOpen(0.0, 1.0),
                unit,
            ),
            (
                "render.experimental.star_directed_g",
                Some(x.star_directed_g),
                ClosedOpen(0.0, 1.0),
                unit,
            ),
        ])?;
        if self.estimator_choice() == EstimatorChoice::Fixed(Estimator::Twilight) {
            check(
                g.fraction + x.star_directed_fraction < 1.0,
                "render.guide.fraction",
                g.fraction,
                &format!(
                    "must leave the phase function a share: with render.experimental.star_directed_fraction = {} it \
                     must be below {}",
                    x.star_directed_fraction,
                    1.0 - x.star_directed_fraction
                ),
            )?;
        }
        if let Some(d) = g.max_depth {
            check(d >= 1, "render.guide.max_depth", d, "must be at least 1")?;
        }
        check(
            g.split <= 64,
            "render.guide.split",
            g.split,
            "must be 0–64 (extra branches of one camera path; 0 is no splitting)",
        )?;
        check(
            (1..=4).contains(&g.orders),
            "render.guide.orders",
            g.orders,
            "must be 1–4",
        )?;
        let [na, ns, nc, nz] = g.resolution;
        let side = |n: u32| (2..=128).contains(&n);
        check(
            side(na) && side(ns) && side(nc) && nc.is_multiple_of(2) && (1..=128).contains(&nz),
            "render.guide.resolution",
            format!("{:?}", g.resolution),
            "must be [altitudes, star angles, cosines, azimuths] with altitudes, star angles and cosines in 2–128 \
             (cosines even) and azimuths in 1–128",
        )
    }
}
