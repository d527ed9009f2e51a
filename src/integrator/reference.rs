//! The deterministic reference for single scattering: the same integral as
//! [`super::single::single_scattering`], by quadrature.
//!
//! For each direction of a fixed rule over the star's disk, the ray's lit intervals are found
//! with the *exact* shadow (cylinder of the planet's own radius behind the terminator plane,
//! which is the planet's shadow under parallel light), and the now smooth integrand
//! `T(l1, t) Σ σ_s,c p_c T_star E` is integrated over each by adaptive Gauss-Kronrod with
//! relative tolerance 1e-7. The disk rule is Gauss-Legendre in `(θ/θs)²` (area-uniform radius)
//! times the trapezoid rule in azimuth, exact for smooth integrands to high order; a point-star
//! option uses the disk centre alone.

use crate::distance::shadow::lit_intervals;
use crate::light::Light;
use crate::math::quadrature::{gauss_legendre, integrate_many};
use crate::math::{DVec3, Ray};
use crate::sampling::warp::direction_about;
use crate::world::World;
use std::f64::consts::PI;

/// How the star's disk is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiskRule {
    /// The disk centre only (a point star).
    Point,
    /// `radial × azimuthal` directions over the disk.
    Disk { radial: usize, azimuthal: usize },
}

impl Default for DiskRule {
    fn default() -> Self {
        DiskRule::Disk {
            radial: 4,
            azimuthal: 8,
        }
    }
}

/// Directions and weights (summing to 1) of the rule for a light's disk.
pub fn disk_directions(light: &Light, rule: DiskRule) -> Vec<(DVec3, f64)> {
    let (dir, radius) = (light.direction(), light.angular_radius());
    match rule {
        DiskRule::Point => vec![(dir, 1.0)],
        DiskRule::Disk { radial, azimuthal } => {
            let (x, w) = gauss_legendre(radial);
            let mut out = Vec::with_capacity(radial * azimuthal);
            for i in 0..radial {
                // v = (θ/θs)² in [0, 1] is uniform in area.
                let v = 0.5 * (x[i] + 1.0);
                let theta = radius * v.sqrt();
                for j in 0..azimuthal {
                    let phi = 2.0 * PI * (j as f64 + 0.5) / azimuthal as f64;
                    out.push((direction_about(dir, theta.cos(), phi), 0.5 * w[i] / azimuthal as f64));
                }
            }
            out
        }
    }
}

/// Single-scattered radiance (W m⁻² sr⁻¹ nm⁻¹) along `-ray.dir` at `lambda_nm`, by quadrature,
/// summed over the world's lights.
pub fn reference_single(world: &World, ray: &Ray, lambda_nm: f64, rule: DiskRule) -> f64 {
    world
        .lights()
        .iter()
        .map(|l| reference_single_spectrum(world, l, ray, &[lambda_nm], rule)[0] * l.irradiance(lambda_nm))
        .sum()
}

/// Single-scattered radiance of one light per unit of its irradiance (sr⁻¹) at many
/// wavelengths at once: the columns along the ray are wavelength-independent, so one adaptive
/// quadrature of the vector-valued integrand serves every wavelength.
pub fn reference_single_spectrum(world: &World, light: &Light, ray: &Ray, lambdas: &[f64], rule: DiskRule) -> Vec<f64> {
    let atm = &world.atmosphere;
    let n = lambdas.len();
    let mut total = vec![0.0; n];
    let Some(iv) = world.interval(ray) else {
        return total;
    };
    // Per constituent and wavelength: σ_s and σ_t at reference density.
    let nc = atm.constituents.len();
    let coef = |f: &dyn Fn(&crate::atmosphere::Constituent, f64) -> f64| -> Vec<Vec<f64>> {
        atm.constituents
            .iter()
            .map(|c| lambdas.iter().map(|&l| f(c, l)).collect())
            .collect()
    };
    let sigma_s = coef(&|c, l| c.scattering.map_or(0.0, |s| s.eval(l)));
    let sigma_t = coef(&|c, l| c.scattering.map_or(0.0, |s| s.eval(l)) + c.absorption.map_or(0.0, |a| a.eval(l)));
    let (r0, mu0) = ray.origin_radius_mu();
    let (r1, mu1) = crate::math::ray::radius_mu(r0, mu0, iv.t0);
    for (omega, weight) in disk_directions(light, rule) {
        let mu = omega.dot(ray.dir);
        let phase: Vec<Vec<f64>> = atm
            .constituents
            .iter()
            .map(|c| lambdas.iter().map(|&l| c.phase.eval_at(mu, l)).collect())
            .collect();
        let integrand = |t: f64, out: &mut [f64]| {
            let x = ray.at(t);
            let d = atm.densities(x.length());
            let to_star = Ray::new(x, omega);
            let cam = atm.columns_r_mu(r1, mu1, t - iv.t0);
            let star = atm.columns_to_space(&to_star);
            for (i, o) in out.iter_mut().enumerate() {
                let (mut s, mut tau) = (0.0, 0.0);
                for c in 0..nc {
                    s += sigma_s[c][i] * d[c] * phase[c][i];
                    tau += sigma_t[c][i] * (cam[c] + star[c]);
                }
                *o = if s > 0.0 { s * (-tau).exp() } else { 0.0 };
            }
        };
        let lit = lit_intervals(ray, iv.t0, iv.t1, omega, world.ground.exact_shadow_radius());
        for &(a, b) in &lit.intervals[..lit.count] {
            let v = integrate_many(integrand, n, a, b, 1e-7, 0.0);
            for i in 0..n {
                total[i] += weight * v[i];
            }
        }
    }
    total
}
