//! Tests of the integrators, by the file they test: [`single`] (single scattering against the
//! reference, the distance samplers' gains), [`reference`] (the reference against brute-force
//! quadratures), [`volpath`] (the path tracer's direct light, lights and estimates),
//! [`emission`] (the night sky's own light), [`auto`] (the `auto` estimator's measure). This
//! file holds the lines of sight and the estimators' sums they share.

use super::reference::{DiskRule, reference_single};
use super::single::single_scattering;
use super::*;
use crate::distance::DistanceSamplerKind;
use crate::math::sphere::intersect_sphere;
use crate::math::{DVec3, Ray};
use crate::sampling::Stream;
use crate::scene::{Scene, SceneFile};
use crate::world::World;

pub(crate) use crate::testing::{LINES, fig8, line_ray, line_scene_with as line_scene};

/// The single-scattering settings of a scene.
pub(crate) fn single_settings(s: &Scene) -> SingleScattering {
    match &s.integrator {
        Integrator::Single(x) => *x,
        Integrator::Multiple(m) => SingleScattering {
            sampler: m.sampler,
            mis: m.mis,
        },
    }
}

const WL: [f64; 4] = [440.0, 550.0, 610.0, 680.0];

/// Per-wavelength sums `(Σx, Σx²)` of the estimates with sample indices `from..to`. The
/// distance is always drawn with the hero (slot 0), so, as in rendering, where the set of
/// wavelengths is random and each of its members is equally likely to be the hero, the fixed
/// set is rotated cyclically from sample to sample; the balance heuristic is unbiased only over
/// that choice. Chunks of fixed size on rayon, summed in order: deterministic for any thread
/// count.
fn sums(s: &Scene, ray: &Ray, from: usize, to: usize, seed: u64) -> ([f64; 4], [f64; 4]) {
    use rayon::prelude::*;
    const CHUNK: usize = 8192;
    let settings = single_settings(s);
    let parts: Vec<([f64; 4], [f64; 4])> = (from / CHUNK..to.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let (mut m1, mut m2) = ([0.0; 4], [0.0; 4]);
            for i in (c * CHUNK).max(from)..((c + 1) * CHUNK).min(to) {
                let rot = i % 4;
                let lambda = std::array::from_fn(|j| WL[(j + rot) % 4]);
                let ps = PathSpectra::new(&s.world, SampledWavelengths { lambda, pdf: [1.0; 4] });
                let mut st = Stream::new(i as u64, 0, seed);
                let l = single_scattering(&s.world, &settings, ray, &ps, &mut st);
                for j in 0..4 {
                    let x = l[(j + 4 - rot) % 4];
                    m1[j] += x;
                    m2[j] += x * x;
                }
            }
            (m1, m2)
        })
        .collect();
    parts.iter().fold(([0.0; 4], [0.0; 4]), |mut acc, p| {
        for j in 0..4 {
            acc.0[j] += p.0[j];
            acc.1[j] += p.1[j];
        }
        acc
    })
}

/// Mean and standard error per wavelength from sums over `n` samples.
fn mean_and_stderr(m1: [f64; 4], m2: [f64; 4], n: usize) -> ([f64; 4], [f64; 4]) {
    let nf = n as f64;
    let mean: [f64; 4] = std::array::from_fn(|j| m1[j] / nf);
    let se = std::array::from_fn(|j| ((m2[j] - nf * mean[j] * mean[j]).max(0.0) / (nf - 1.0) / nf).sqrt());
    (mean, se)
}

/// Mean and standard error of `n` estimates per wavelength.
fn estimate(s: &Scene, ray: &Ray, n: usize, seed: u64) -> ([f64; 4], [f64; 4]) {
    let (m1, m2) = sums(s, ray, 0, n, seed);
    mean_and_stderr(m1, m2, n)
}

mod auto;
mod emission;
mod reference;
mod single;
mod volpath;
