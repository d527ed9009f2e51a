//! Multiple scattering: a volumetric path tracer through the layered atmosphere and a
//! Lambertian ground, with shadow-aware next-event estimation of the star on every segment.
//!
//! Each segment of the path gets NEE towards the star along the segment, with the scene's
//! distance sampler (`nds` or `shadow-aware`) drawing its *own* collision — decided before the
//! path's distance is sampled, as in the paper §3. The path then continues with a separately
//! drawn free-flight collision and phase-function sampling (or, on the ground, cosine sampling
//! times the albedo, with NEE of the star at the ground point). Russian roulette on the
//! throughput from the third vertex. The star's disk is seen directly by camera rays.
//!
//! **Fewer fireflies without clamping.** With `render.light_mis = "balance"`, a phase-sampled
//! direction that escapes into the star's disk also counts, and it and the segment NEE are
//! weighted by the balance heuristic over the two ways of producing the same (collision, star
//! direction) pair: `p_A = p_nee(t|ω)/Ω` and `p_B = q·p_ff(t)·p_phase(ω)`, with `q` the
//! probability that the path continues. Without it (`"none"`), only NEE sees the star.
//!
//! Paths are driven by the hero wavelength: distance and direction pdfs are the hero's and the
//! other wavelengths carry the ratio `f_j/p_hero` (unbiased per wavelength; the balance
//! heuristic over wavelengths is used for single scattering only).

use super::PathSpectra;
use super::single::{NeeWeight, segment_nee};
use crate::atmosphere::{Atmosphere, MAX_CONSTITUENTS};
use crate::distance::{DistanceSamplerKind, PreparedDistance};
use crate::math::frame::Frame;
use crate::math::sphere::intersect_sphere;
use crate::math::{DVec3, Ray};
use crate::sampling::Stream;
use crate::scene::Scene;
use crate::spectral::SampledSpectrum;
use std::f64::consts::PI;

/// Radiance split by scattering order.
#[derive(Clone, Copy, Debug, Default)]
pub struct OrderedRadiance {
    /// Everything: the directly seen star, single and multiple scattering.
    pub total: SampledSpectrum,
    /// Light scattered exactly once (in the air or on the ground).
    pub single: SampledSpectrum,
}

/// The previous medium vertex, for the MIS weight of a phase-sampled ray that reaches the star.
#[derive(Clone, Copy)]
struct PhaseVertex {
    /// The segment the collision was on.
    ray: Ray,
    iv: crate::atmosphere::AtmosphereInterval,
    t: f64,
    /// `q·p_ff(t)·p_phase(ω)` is assembled from these when a direction is known.
    continue_prob: f64,
    p_ff: f64,
    p_dir: f64,
}

/// One path-traced estimate of the radiance along `-ray.dir` at the ray origin.
pub fn multiple_scattering(scene: &Scene, camera_ray: &Ray, ps: &PathSpectra, st: &mut Stream) -> OrderedRadiance {
    let atm = &scene.atmosphere;
    let max_depth = scene.file.render.max_depth;
    let light_mis = scene.file.render.light_mis;
    let albedo = scene.file.ground_albedo();
    let mut out = OrderedRadiance::default();
    let mut beta = SampledSpectrum::splat(1.0);
    let mut ray = *camera_ray;
    let mut phase_vertex: Option<PhaseVertex> = None;
    let weights_h: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|c| ps.k.sigma_t[c][0]);

    // The star seen directly by the camera, attenuated by the whole atmosphere.
    if scene.star.contains(camera_ray.dir) {
        let iv = atm.interval(camera_ray);
        if !iv.is_some_and(|iv| iv.hits_ground) && !hits_planet(atm, camera_ray) {
            let tau = iv.map_or(SampledSpectrum::zero(), |iv| {
                atm.optical_depth(camera_ray, iv.t0, iv.t1, &ps.k)
            });
            out.total += tau.exp_neg() * ps.irradiance / scene.star.solid_angle();
        }
    }

    for depth in 1..=max_depth {
        let Some(iv) = atm.interval(&ray) else {
            break;
        };
        // Decide first whether the path continues after this segment (Russian roulette from
        // the third vertex), so that the NEE weight knows the competing strategy's odds.
        let q = if depth == max_depth {
            0.0
        } else if depth >= 3 {
            beta.0.iter().fold(0.0f64, |a, &b| a.max(b)).min(1.0)
        } else {
            1.0
        };
        let (omega_u, u_nee) = (st.uniform2(), st.uniform());
        let (u_ff, u_rr, u_dir) = (st.uniform(), st.uniform(), st.uniform2());

        // Next-event estimation of the star along this segment.
        let nee = segment_nee(
            scene,
            &ray,
            iv,
            ps,
            omega_u,
            u_nee,
            NeeWeight::Path {
                continue_prob: q,
                light_mis,
            },
        );
        let c = beta * nee;
        out.total += c;
        if depth == 1 {
            out.single += c;
        }
        if q <= 0.0 || u_rr >= q {
            break;
        }
        beta = beta / q;

        // The path's own collision: free flight with the hero's extinction.
        let tau_target = -(-u_ff).ln_1p();
        let (r0, mu0) = ray.origin_radius_mu();
        let (ra, mua) = crate::atmosphere::density::radius_mu(r0, mu0, iv.t0);
        let full = atm.columns_r_mu(ra, mua, iv.t1 - iv.t0);
        let tau_full = Atmosphere::tau_from_columns(&full, &ps.k);
        match atm.invert_in_segment(ra, mua, iv.t1 - iv.t0, &full, tau_target, &weights_h) {
            Some((s, col)) => {
                // Scatter in the medium.
                let t = iv.t0 + s;
                let tau = Atmosphere::tau_from_columns(&col, &ps.k);
                let x = ray.at(t);
                let d = atm.densities(x.length());
                let (_, sigma_t) = atm.sigma_at(x.length(), &ps.k);
                let p_ff = sigma_t[0] * (-tau[0]).exp();
                // Pick a constituent in proportion to its hero scattering, sample its phase.
                let mut sig_s_h = [0.0; MAX_CONSTITUENTS];
                let mut total_h = 0.0;
                for i in 0..ps.k.count {
                    sig_s_h[i] = ps.k.sigma_s[i][0] * d[i];
                    total_h += sig_s_h[i];
                }
                if total_h <= 0.0 || p_ff <= 0.0 {
                    break;
                }
                let mut pick = u_dir[0] * total_h;
                let mut chosen = ps.k.count - 1;
                for i in 0..ps.k.count {
                    if pick < sig_s_h[i] {
                        chosen = i;
                        break;
                    }
                    pick -= sig_s_h[i];
                }
                let u0 = (pick / sig_s_h[chosen]).clamp(0.0, 1.0 - f64::EPSILON);
                let smp = atm.constituents[chosen].phase.sample(ray.dir, [u0, u_dir[1]]);
                // Mixture phase pdf (hero) and per-wavelength scattering f.
                let mut p_dir = 0.0;
                let mut f = SampledSpectrum::zero();
                for i in 0..ps.k.count {
                    if d[i] > 0.0 {
                        let p = atm.constituents[i].phase.eval(smp.mu);
                        p_dir += sig_s_h[i] * p / total_h;
                        f += ps.k.sigma_s[i] * (d[i] * p);
                    }
                }
                beta = beta * tau.exp_neg() * f / (p_ff * p_dir);
                phase_vertex = Some(PhaseVertex {
                    ray,
                    iv,
                    t,
                    continue_prob: q,
                    p_ff,
                    p_dir,
                });
                ray = Ray::new(x, smp.dir);
            }
            None => {
                // No collision on this segment: weight by T_j / T_hero.
                beta *= tau_full.exp_neg() / (-tau_full[0]).exp();
                if iv.hits_ground {
                    // The ground: NEE of the star, then a cosine-distributed bounce.
                    if albedo <= 0.0 {
                        break;
                    }
                    let p = ray.at(iv.t1);
                    let n = p.normalize();
                    let x = n * atm.planet_radius * (1.0 + 1e-12);
                    let (omega_u, u_bounce) = (st.uniform2(), st.uniform2());
                    let omega = scene.star.sample_direction(omega_u);
                    let cos = omega.dot(n);
                    if cos > 0.0 {
                        let to_star = Ray::new(x, omega);
                        let t_top = intersect_sphere(&to_star, atm.top_radius).map_or(0.0, |(_, t1)| t1.max(0.0));
                        let tau_star = atm.optical_depth(&to_star, 0.0, t_top, &ps.k);
                        let c = beta * tau_star.exp_neg() * ps.irradiance * (albedo / PI * cos);
                        out.total += c;
                        if depth == 1 {
                            out.single += c;
                        }
                    }
                    beta *= albedo;
                    let local = cosine_hemisphere(u_bounce);
                    ray = Ray::new(x, Frame::from_z(n).to_world(local).normalize());
                    // The star seen by a ground bounce is left to the ground NEE.
                    phase_vertex = None;
                } else {
                    // Escaped to space. A phase-sampled direction into the star's disk counts
                    // with its MIS weight (the camera ray's own view of the star was added above).
                    if depth > 1
                        && light_mis
                        && scene.star.contains(ray.dir)
                        && let Some(pv) = phase_vertex
                    {
                        let w = phase_mis_weight(scene, ps, &pv, ray.dir);
                        let c = beta * ps.irradiance * (w / scene.star.solid_angle());
                        out.total += c;
                    }
                    break;
                }
            }
        }
        if !beta.is_finite() || beta.is_zero() {
            break;
        }
    }
    debug_assert!(out.total.is_finite(), "non-finite path estimate {:?}", out.total);
    out
}

/// Balance-heuristic weight of phase sampling for a direction `omega` in the star's disk,
/// scattered at `pv`: `p_B / (p_A + p_B)`.
fn phase_mis_weight(scene: &Scene, ps: &PathSpectra, pv: &PhaseVertex, omega: DVec3) -> f64 {
    let atm = &scene.atmosphere;
    let prep = PreparedDistance::new(scene.sampler, atm, &ps.k, &pv.ray, pv.iv, omega, scene.shadow_radius);
    let p_a = if prep.kind == DistanceSamplerKind::FreeFlight && prep.is_empty() {
        0.0
    } else {
        prep.pdf(atm, &ps.k, &pv.ray, pv.t)[0] / scene.star.solid_angle()
    };
    let p_b = pv.continue_prob * pv.p_ff * pv.p_dir;
    if p_a + p_b > 0.0 { p_b / (p_a + p_b) } else { 0.0 }
}

fn hits_planet(atm: &Atmosphere, ray: &Ray) -> bool {
    matches!(intersect_sphere(ray, atm.planet_radius), Some((t0, _)) if t0 > 0.0)
}

/// Cosine-weighted direction on the hemisphere about +z (Malley's method).
fn cosine_hemisphere(u: [f64; 2]) -> DVec3 {
    let r = u[0].sqrt();
    let phi = 2.0 * PI * u[1];
    DVec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u[0]).max(0.0).sqrt())
}
