//! `dusk probe`: the radiance along one line of sight, by Monte Carlo (with its standard
//! error) and by the deterministic reference, at one wavelength.

use crate::integrator::reference::{DiskRule, reference_single};
use crate::integrator::{Integrator, PathSpectra};
use crate::math::Ray;
use crate::sampling::Stream;
use crate::scene::Scene;
use crate::spectral::SampledWavelengths;
use rayon::prelude::*;
use serde::Serialize;

/// The result of a probe. Radiance in W m⁻² sr⁻¹ nm⁻¹ (sr⁻¹ per unit irradiance with a unit star).
#[derive(Clone, Debug, Serialize)]
pub struct ProbeResult {
    pub radiance: f64,
    pub stderr: f64,
    /// The quadrature reference (single scattering only; `null` for multiple scattering).
    pub reference: Option<f64>,
    pub samples: u64,
    pub seconds: f64,
    pub sampler: String,
    pub wavelength_nm: f64,
    pub elevation_deg: f64,
    pub azimuth_deg: f64,
    pub units: String,
}

/// Samples per work item; fixed so that sums are formed in the same order for any thread count.
const CHUNK: u64 = 4096;

/// Estimates the radiance arriving at the camera from direction (elevation, azimuth relative
/// to the star) at `lambda_nm`.
pub fn probe(scene: &Scene, elevation_deg: f64, azimuth_deg: f64, lambda_nm: f64, samples: u64) -> ProbeResult {
    let start = std::time::Instant::now();
    let ray = Ray::new(
        scene.camera_position(),
        scene.view_direction(elevation_deg, azimuth_deg),
    );
    let ps = PathSpectra::new(&scene.world, SampledWavelengths::monochromatic(lambda_nm));
    let seed = scene.render.seed;
    let chunks = samples.div_ceil(CHUNK);
    let partial: Vec<(f64, f64)> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let (mut s, mut s2) = (0.0, 0.0);
            for i in c * CHUNK..((c + 1) * CHUNK).min(samples) {
                let mut st = Stream::new(i, 0, seed);
                let l = scene.integrator.radiance(&scene.world, &ray, &ps, &mut st).total[0];
                s += l;
                s2 += l * l;
            }
            (s, s2)
        })
        .collect();
    let (sum, sum2) = partial.iter().fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    let n = samples as f64;
    let mean = sum / n;
    let var = if samples > 1 {
        ((sum2 - n * mean * mean) / (n - 1.0)).max(0.0)
    } else {
        0.0
    };
    let seconds = start.elapsed().as_secs_f64();
    let reference = matches!(scene.integrator, Integrator::Single(_))
        .then(|| reference_single(&scene.world, &ray, lambda_nm, DiskRule::default()));
    let units = match scene.star().irradiance_kind() {
        crate::light::Irradiance::Solar => "W m^-2 sr^-1 nm^-1",
        crate::light::Irradiance::Unit => "sr^-1 (per unit top-of-atmosphere irradiance)",
    };
    ProbeResult {
        radiance: mean,
        stderr: (var / n).sqrt(),
        reference,
        samples,
        seconds,
        sampler: scene.integrator.sampler().name().to_string(),
        wavelength_nm: lambda_nm,
        elevation_deg,
        azimuth_deg,
        units: units.to_string(),
    }
}
