//! The deterministic reference for single scattering: the same integral as
//! [`super::single::single_scattering`], by quadrature.
//!
//! For each direction of a fixed rule over the star's disk, the ray's lit intervals are found
//! with the *exact* shadow (cylinder of the planet's own radius behind the terminator plane,
//! which is the planet's shadow under parallel light), and the now smooth integrand
//! `T(l1, t) Σ σ_s,c p_c T_star E` is integrated over each by adaptive Gauss-Kronrod with
//! relative tolerance 1e-7. Before adapting, each lit interval is split wherever the integrand
//! has a kink or a jump that a first 15-point rule could step over (`kinks`): where the ray
//! crosses a sphere of a constituent's layer bound or peak (and at its periapsis), and where
//! the star ray's closest approach passes such a sphere. A layer thinner than the rule's node
//! spacing (a 1 km layer at 40 km seen 10° up) then starts a piece of its own instead of being
//! missed with an error indicator of zero (the reference was 0 there, against 8.985e-3 by
//! Monte Carlo). The disk rule is Gauss-Legendre in `(θ/θs)²` (area-uniform radius)
//! times the trapezoid rule in azimuth, exact for smooth integrands to high order; a point-star
//! option uses the disk centre alone.

use crate::distance::shadow::lit_intervals;
use crate::light::Light;
use crate::math::cylinder::{CylinderHit, intersect_cylinder};
use crate::math::quadrature::{gauss_legendre, integrate_many_pieces};
use crate::math::sphere::radius_crossings;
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
    let radii = atm.breakpoint_radii();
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
        let pieces = split_at_kinks(&lit.intervals[..lit.count], &kinks(ray, omega, &radii));
        let v = integrate_many_pieces(integrand, n, &pieces, 1e-7, 0.0);
        for i in 0..n {
            total[i] += weight * v[i];
        }
    }
    total
}

/// The `t` along `ray` (unsorted, any sign) where the single-scattering integrand for star
/// direction `omega` may have a kink or a jump, given the atmosphere's breakpoint radii
/// ([`crate::atmosphere::Atmosphere::breakpoint_radii`]):
/// * the crossings of each sphere and the periapsis: a constituent's density (and so the
///   camera column's slope) jumps or kinks there;
/// * the crossings of the cylinder of each radius about `omega`: there the star ray's closest
///   approach passes that sphere, where the star column (the path length through a shell, say)
///   has a square-root kink. (Where the closest approach lies behind the point the crossing is
///   harmless: a split in a smooth stretch.)
///
/// The shadow's ends are the lit intervals' own ends.
fn kinks(ray: &Ray, omega: DVec3, radii: &[f64]) -> Vec<f64> {
    let (r0, mu0) = ray.origin_radius_mu();
    let mut out = Vec::with_capacity(4 * radii.len() + 1);
    radius_crossings(r0, mu0, radii, f64::NEG_INFINITY, f64::INFINITY, &mut out);
    for &r in radii {
        if let CylinderHit::Span(a, b) = intersect_cylinder(ray, omega, r) {
            out.extend([a, b]);
        }
    }
    out
}

/// The intervals cut at every point of `cuts` strictly inside one of them.
fn split_at_kinks(intervals: &[(f64, f64)], cuts: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for &(a, b) in intervals {
        let mut inner: Vec<f64> = cuts.iter().copied().filter(|&t| t > a && t < b).collect();
        inner.sort_by(f64::total_cmp);
        let mut start = a;
        for t in inner.into_iter().chain(std::iter::once(b)) {
            if t > start {
                out.push((start, t));
                start = t;
            }
        }
    }
    out
}
