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
//! **Spectral MIS.** Paths are driven by the hero wavelength, and every decision's pdf is also
//! evaluated for the other three (pbrt-v4's scheme): `beta_j = f_j/p_hero` and
//! `r_k = p_k/p_hero` accumulate along the path, and each contribution is divided by the mean of
//! `r_k` times the strategy densities, which is the balance heuristic over the (wavelength,
//! strategy) pairs: `F_j = f_j / mean_k[prefix_k (p_A,k + p_B,k)]`.

use super::PathSpectra;
use super::single::segment_nee;
use crate::atmosphere::{Atmosphere, MAX_CONSTITUENTS};
use crate::distance::{DistanceSamplerKind, PreparedDistance};
use crate::math::frame::Frame;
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
    /// `q·p_ff,k(t)·p_phase,k(ω)` of the collision and direction, per wavelength.
    p_b: SampledSpectrum,
}

/// One path-traced estimate of the radiance along `-ray.dir` at the ray origin.
pub fn multiple_scattering(scene: &Scene, camera_ray: &Ray, ps: &PathSpectra, st: &mut Stream) -> OrderedRadiance {
    let atm = &scene.atmosphere;
    let max_depth = scene.file.render.max_depth;
    let light_mis = scene.file.render.light_mis;
    let albedo = scene.file.ground_albedo();
    let mut out = OrderedRadiance::default();
    // f/p_hero and p_k/p_hero of the path so far.
    let mut beta = SampledSpectrum::splat(1.0);
    let mut r = SampledSpectrum::splat(1.0);
    let mut ray = *camera_ray;
    let mut phase_vertex: Option<PhaseVertex> = None;
    let weights_h: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|c| ps.k.sigma_t[c][0]);

    // The star seen directly by the camera, attenuated by the whole atmosphere.
    if scene.star.contains(camera_ray.dir) {
        let iv = atm.interval(camera_ray);
        if !iv.is_some_and(|iv| iv.hits_ground) && !atm.blocked_by_ground(camera_ray) {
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
            (beta / r.mean()).0.iter().fold(0.0f64, |a, &b| a.max(b)).min(1.0)
        } else {
            1.0
        };
        let (omega_u, u_nee) = (st.uniform2(), st.uniform());
        let (u_ff, u_rr, u_dir) = (st.uniform(), st.uniform(), st.uniform2());

        // The whole segment's columns serve the free flight and, where it samples the whole
        // segment, the NEE sampler; a last segment under shadow-aware NEE needs neither.
        let (r0, mu0) = ray.origin_radius_mu();
        let (ra, mua) = crate::math::ray::radius_mu(r0, mu0, iv.t0);
        let full = (q > 0.0 || scene.sampler != DistanceSamplerKind::ShadowAware)
            .then(|| atm.columns_r_mu(ra, mua, iv.t1 - iv.t0));
        // Next-event estimation of the star along this segment.
        if let Some(n) = segment_nee(scene, &ray, iv, ps, omega_u, u_nee, full.as_ref()) {
            let competing = if light_mis { q } else { 0.0 };
            let denom = (r * (n.p_nee + n.p_phase_escape * competing)).mean();
            if denom > 0.0 {
                let c = beta * n.f / denom;
                out.total += c;
                if depth == 1 {
                    out.single += c;
                }
            }
        }
        if q <= 0.0 || u_rr >= q {
            break;
        }
        beta = beta / q;

        // The path's own collision: free flight with the hero's extinction.
        let tau_target = -(-u_ff).ln_1p();
        let full = full.expect("computed whenever the path continues");
        let tau_full = Atmosphere::tau_from_columns(&full, &ps.k);
        match atm.invert_in_segment(ra, mua, iv.t1 - iv.t0, &full, tau_target, &weights_h) {
            Some((s, col)) => {
                // Scatter in the medium.
                let t = iv.t0 + s;
                let tau = Atmosphere::tau_from_columns(&col, &ps.k);
                let x = ray.at(t);
                let d = atm.densities(x.length());
                let (sigma_s, sigma_t) = Atmosphere::sigma_from_densities(&d, &ps.k);
                let p_ff = sigma_t * tau.exp_neg();
                if sigma_s[0] <= 0.0 || p_ff[0] <= 0.0 {
                    break;
                }
                // Pick a constituent in proportion to its hero scattering, sample its phase.
                let mut pick = u_dir[0] * sigma_s[0];
                let mut chosen = ps.k.count - 1;
                for i in 0..ps.k.count {
                    let si = ps.k.sigma_s[i][0] * d[i];
                    if pick < si {
                        chosen = i;
                        break;
                    }
                    pick -= si;
                }
                let s_chosen = ps.k.sigma_s[chosen][0] * d[chosen];
                let u0 = (pick / s_chosen).clamp(0.0, 1.0 - f64::EPSILON);
                let smp = atm.constituents[chosen].phase.sample(ray.dir, [u0, u_dir[1]]);
                // Per wavelength: f = T σ_s,mix(μ); pdf = p_ff · p_phase,mix(μ).
                let mut f = SampledSpectrum::zero();
                for i in 0..ps.k.count {
                    if d[i] > 0.0 {
                        f += ps.k.sigma_s[i] * (d[i] * atm.constituents[i].phase.eval(smp.mu));
                    }
                }
                let p_dir = SampledSpectrum::from_fn(|k| if sigma_s[k] > 0.0 { f[k] / sigma_s[k] } else { 0.0 });
                let p = p_ff * p_dir;
                beta = beta * tau.exp_neg() * f / p[0];
                r = r * p / p[0];
                phase_vertex = Some(PhaseVertex { ray, iv, t, p_b: p * q });
                ray = Ray::new(x, smp.dir);
            }
            None => {
                // No collision on this segment: probability T_k for each hero k.
                let tr = tau_full.exp_neg();
                beta *= tr / tr[0];
                r = r * tr / tr[0];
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
                        let tau_star = atm.optical_depth_to_space(&to_star, &ps.k);
                        let c = beta * tau_star.exp_neg() * ps.irradiance * (albedo / PI * cos / r.mean());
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
                        let ratio = p_nee_over_p_b(scene, ps, &pv, ray.dir, tr);
                        let denom = (r * (SampledSpectrum::splat(1.0) + ratio)).mean();
                        if denom > 0.0 {
                            out.total += beta * ps.irradiance / (scene.star.solid_angle() * denom);
                        }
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

/// `p_A,k / p_B,k` for a phase-sampled direction `omega` into the star's disk from the
/// collision `pv`, whose continuation escaped with transmittance `escape` (per wavelength):
/// `p_A = p_nee(t|ω)/Ω`, `p_B = q p_ff p_phase T_escape`.
fn p_nee_over_p_b(
    scene: &Scene,
    ps: &PathSpectra,
    pv: &PhaseVertex,
    omega: DVec3,
    escape: SampledSpectrum,
) -> SampledSpectrum {
    let atm = &scene.atmosphere;
    let prep = PreparedDistance::new(scene.sampler, atm, &ps.k, &pv.ray, pv.iv, omega, scene.shadow_radius);
    let p_a = prep.pdf(atm, &ps.k, &pv.ray, pv.t) / scene.star.solid_angle();
    let p_b = pv.p_b * escape;
    SampledSpectrum::from_fn(|k| if p_b[k] > 0.0 { p_a[k] / p_b[k] } else { 0.0 })
}

/// Cosine-weighted direction on the hemisphere about +z (Malley's method).
fn cosine_hemisphere(u: [f64; 2]) -> DVec3 {
    let r = u[0].sqrt();
    let phi = 2.0 * PI * u[1];
    DVec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u[0]).max(0.0).sqrt())
}
