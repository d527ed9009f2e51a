//! Integrators: the Monte Carlo single-scattering estimator with next-event estimation of the
//! star, and the deterministic reference it is checked against.

pub mod multiple;
pub mod reference;
pub mod single;

use crate::atmosphere::Coefficients;
use crate::spectral::{SampledSpectrum, SampledWavelengths};
use serde::{Deserialize, Serialize};

/// How the estimates at the four hero wavelengths are weighted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum HeroMis {
    /// One-sample MIS with the balance heuristic over the wavelengths: divide by the mean of
    /// the four distance pdfs (Wilkie et al. 2014).
    #[default]
    Balance,
    /// Divide by the hero wavelength's pdf alone (as the paper did); unbiased, noisier.
    Hero,
}

/// Per-path spectral quantities, computed once per camera sample.
#[derive(Clone, Copy, Debug)]
pub struct PathSpectra {
    pub wl: SampledWavelengths,
    /// Constituent coefficients at the path's wavelengths.
    pub k: Coefficients,
    /// Star irradiance at the path's wavelengths (W m⁻² nm⁻¹).
    pub irradiance: SampledSpectrum,
}

impl PathSpectra {
    pub fn new(scene: &crate::scene::Scene, wl: SampledWavelengths) -> Self {
        PathSpectra {
            wl,
            k: scene.atmosphere.coefficients(&wl),
            irradiance: wl.eval(|l| scene.star.irradiance.eval(l)),
        }
    }
}

#[cfg(test)]
mod tests;
