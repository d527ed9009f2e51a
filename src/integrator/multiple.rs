//! Multiple scattering: a volumetric path tracer through the layered atmosphere and the
//! ground, with shadow-aware next-event estimation of the lights on every segment.
//!
//! Each segment of the path gets NEE towards a light along the segment, with the chosen
//! distance sampler (`nds` or `shadow-aware`) drawing its *own* collision — decided before the
//! path's distance is sampled, as in the paper §3. The path then continues with a separately
//! drawn free-flight collision and phase-function sampling (or, on the ground, cosine sampling
//! times the albedo, with NEE of a light at the ground point). Russian roulette on the
//! throughput from the third vertex. The lights' disks are seen directly by camera rays.
//!
//! **Fewer fireflies without clamping.** With `render.light_mis = true`, a phase-sampled
//! direction that escapes into a light's disk also counts, and it and the segment NEE are
//! weighted by the balance heuristic over the two ways of producing the same (collision,
//! light direction) pair: `p_A = P_light·p_nee(t|ω)/Ω` and `p_B = q·p_ff(t)·p_phase(ω)·T`, with
//! `q` the probability that the path continues past the collision. The escape is looked for on
//! every segment that follows a medium vertex — also the last one, where the path stops
//! scattering (pbrt-v4's VolPath likewise counts an escaped ray's light, with its MIS weight,
//! before the depth cut); otherwise NEE at the second-to-last vertex would claim a weight for a
//! strategy that never runs. Without it (`false`), only NEE sees the lights.
//!
//! **Spectral MIS.** Paths are driven by the hero wavelength, and every decision's pdf is also
//! evaluated for the other three (pbrt-v4's scheme): `beta_j = f_j/p_hero` and
//! `r_k = p_k/p_hero` accumulate along the path, and each contribution is divided by the mean of
//! `r_k` times the strategy densities, which is the balance heuristic over the (wavelength,
//! strategy) pairs: `F_j = f_j / mean_k[prefix_k (p_A,k + p_B,k)]`. With `render.mis = "hero"`
//! the division is by the hero's density alone (`r_0 = 1`).
//!
//! **Layers.** Every contribution is filed by the number of scattering events on its path
//! (a ground reflection counts as one): a light seen directly, once, or more often.

use super::single::segment_nee;
use super::{Layers, MultipleScattering, PathSpectra, Radiance};
use crate::atmosphere::{Atmosphere, MAX_CONSTITUENTS};
use crate::distance::{DistanceSamplerKind, PreparedDistance};
use crate::math::frame::Frame;
use crate::math::{DVec3, Ray};
use crate::sampling::Stream;
use crate::spectral::SampledSpectrum;
use crate::world::World;
use std::f64::consts::PI;

/// The previous medium vertex, for the MIS weight of a phase-sampled ray that reaches a light.
#[derive(Clone, Copy)]
struct PhaseVertex {
    /// The segment the collision was on.
    ray: Ray,
    iv: crate::atmosphere::AtmosphereInterval,
    t: f64,
    /// `q·p_ff,k(t)·p_phase,k(ω)` of the collision and direction, per wavelength.
    p_b: SampledSpectrum,
}

/// Files a contribution of a path with `events` scattering events.
#[inline]
fn add(out: &mut Layers, events: u32, c: SampledSpectrum) {
    if events == 1 {
        out.single += c;
    } else {
        out.multiple += c;
    }
}

/// One path-traced estimate of the radiance along `-camera_ray.dir` at the ray origin.
pub fn multiple_scattering(
    world: &World,
    settings: &MultipleScattering,
    camera_ray: &Ray,
    ps: &PathSpectra,
    st: &mut Stream,
) -> Radiance {
    let atm = &world.atmosphere;
    let MultipleScattering {
        sampler,
        mis,
        max_depth,
        light_mis,
    } = *settings;
    let albedo = world.ground.albedo();
    let mut out = Layers::default();
    // f/p_hero and p_k/p_hero of the path so far.
    let mut beta = SampledSpectrum::splat(1.0);
    let mut r = SampledSpectrum::splat(1.0);
    let mut ray = *camera_ray;
    let mut phase_vertex: Option<PhaseVertex> = None;
    let weights_h: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|c| ps.k.sigma_t[c][0]);

    // The lights seen directly by the camera, attenuated by the whole atmosphere.
    for (li, light) in world.lights().iter().enumerate() {
        if light.contains(camera_ray.dir) {
            let iv = world.interval(camera_ray);
            if !iv.is_some_and(|iv| iv.hits_ground) && !world.ground.occluded(camera_ray) {
                let tau = iv.map_or(SampledSpectrum::zero(), |iv| {
                    atm.optical_depth(camera_ray, iv.t0, iv.t1, &ps.k)
                });
                out.direct += tau.exp_neg() * ps.irradiance[li] / light.solid_angle();
            }
        }
    }

    for depth in 1..=max_depth {
        let Some(iv) = world.interval(&ray) else {
            break;
        };
        // Decide first with what probability the path continues past a collision on this
        // segment (Russian roulette from the third vertex; 0 on the last), so that the NEE
        // weight knows the competing strategy's odds.
        let q = if depth == max_depth {
            0.0
        } else if depth >= 3 {
            (beta / r.mean()).0.iter().fold(0.0f64, |a, &b| a.max(b)).min(1.0)
        } else {
            1.0
        };
        let (omega_u, u_nee) = (st.uniform2(), st.uniform());
        let (u_ff, u_rr, u_dir) = (st.uniform(), st.uniform(), st.uniform2());
        // The free flight decides whether the path goes on, and whether a phase-sampled
        // direction from the previous vertex escaped into a light.
        let fly = q > 0.0 || (light_mis && phase_vertex.is_some());

        // The whole segment's columns serve the free flight and, where it samples the whole
        // segment, the NEE sampler; a last segment under shadow-aware NEE needs neither.
        let (r0, mu0) = ray.origin_radius_mu();
        let (ra, mua) = crate::math::ray::radius_mu(r0, mu0, iv.t0);
        let full =
            (fly || sampler != DistanceSamplerKind::ShadowAware).then(|| atm.columns_r_mu(ra, mua, iv.t1 - iv.t0));
        // Next-event estimation of a light along this segment.
        if let Some(n) = segment_nee(world, sampler, &ray, iv, ps, omega_u, u_nee, full.as_ref()) {
            let competing = if light_mis { q } else { 0.0 };
            let denom = mis.combine(r * (n.p_nee + n.p_phase_escape * competing));
            if denom > 0.0 {
                add(&mut out, depth, beta * n.f / denom);
            }
        }
        if !fly {
            break;
        }
        let survives = q > 0.0 && u_rr < q;

        // The path's own collision: free flight with the hero's extinction.
        let tau_target = -(-u_ff).ln_1p();
        let full = full.expect("computed whenever the path flies");
        let tau_full = Atmosphere::tau_from_columns(&full, &ps.k);
        match atm.invert_in_segment(ra, mua, iv.t1 - iv.t0, &full, tau_target, &weights_h) {
            Some((s, col)) => {
                if !survives {
                    break;
                }
                beta = beta / q;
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
                let hero_scattering: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|i| ps.k.sigma_s[i][0] * d[i]);
                let (chosen, u0) = select_constituent(&hero_scattering[..ps.k.count], sigma_s[0], u_dir[0]);
                let smp = atm.constituents[chosen]
                    .phase
                    .sample(ray.dir, [u0, u_dir[1]], ps.wl.lambda[0]);
                // Per wavelength: f = T σ_s,mix(μ); pdf = p_ff · p_phase,mix(μ).
                let mut f = SampledSpectrum::zero();
                for i in 0..ps.k.count {
                    if d[i] > 0.0 {
                        f += ps.k.sigma_s[i] * (atm.constituents[i].phase.eval(smp.mu, &ps.wl) * d[i]);
                    }
                }
                let p_dir = SampledSpectrum::from_fn(|k| if sigma_s[k] > 0.0 { f[k] / sigma_s[k] } else { 0.0 });
                let p = p_ff * p_dir;
                beta = beta * tau.exp_neg() * f / p[0];
                r = r * p / p[0];
                phase_vertex = Some(PhaseVertex { ray, iv, t, p_b: p * q });
                ray = Ray::new(x, smp.dir);
            }
            None if iv.hits_ground => {
                // The ground: NEE of a light, then a cosine-distributed bounce.
                if !survives || albedo <= 0.0 {
                    break;
                }
                beta = beta / q;
                // No collision on this segment: probability T_k for each hero k.
                let tr = tau_full.exp_neg();
                beta *= tr / tr[0];
                r = r * tr / tr[0];
                let (x, n) = world.ground.surface_frame(ray.at(iv.t1));
                let (omega_u, u_bounce) = (st.uniform2(), st.uniform2());
                let (li, pmf, u0) = world.select_light(omega_u[0]);
                let light = &world.lights()[li];
                let omega = light.sample_direction([u0, omega_u[1]]);
                let cos = omega.dot(n);
                if cos > 0.0 {
                    let to_light = Ray::new(x, omega);
                    let tau_light = atm.optical_depth_to_space(&to_light, &ps.k);
                    let c =
                        beta * tau_light.exp_neg() * ps.irradiance[li] * (albedo / PI * cos / (pmf * mis.combine(r)));
                    add(&mut out, depth, c);
                }
                beta *= albedo;
                let local = cosine_hemisphere(u_bounce);
                ray = Ray::new(x, Frame::from_z(n).to_world(local).normalize());
                // A light seen by a ground bounce is left to the ground NEE.
                phase_vertex = None;
            }
            None => {
                // Escaped to space. A phase-sampled direction into a light's disk counts with
                // its MIS weight (the camera ray's own view of the lights was added above); the
                // path had one event fewer than this segment's depth.
                if light_mis && let Some(pv) = phase_vertex {
                    let tr = tau_full.exp_neg();
                    let (beta, r) = (beta * tr / tr[0], r * tr / tr[0]);
                    for (li, light) in world.lights().iter().enumerate() {
                        if light.contains(ray.dir) {
                            let ratio = p_nee_over_p_b(world, sampler, ps, &pv, li, ray.dir, tr);
                            let denom = mis.combine(r * (SampledSpectrum::splat(1.0) + ratio));
                            if denom > 0.0 {
                                add(
                                    &mut out,
                                    depth - 1,
                                    beta * ps.irradiance[li] / (light.solid_angle() * denom),
                                );
                            }
                        }
                    }
                }
                break;
            }
        }
        if !beta.is_finite() || beta.is_zero() {
            break;
        }
    }
    let out = Radiance::from_layers(out);
    debug_assert!(out.total.is_finite(), "non-finite path estimate {:?}", out.total);
    out
}

/// Picks index `i` with probability `w[i] / total` (`total` = Σ w) from the uniform number
/// `u`, and returns it with `u` rescaled to a fresh uniform number in `[0, 1)`.
#[inline]
pub fn select_constituent(w: &[f64], total: f64, u: f64) -> (usize, f64) {
    let mut pick = u * total;
    // Should rounding carry `pick` past the end, the last index with any weight.
    let mut chosen = w.iter().rposition(|&x| x > 0.0).unwrap_or(w.len() - 1);
    for (i, &wi) in w.iter().enumerate() {
        if pick < wi {
            chosen = i;
            break;
        }
        pick -= wi;
    }
    let rest = if w[chosen] > 0.0 { pick / w[chosen] } else { 0.5 };
    (chosen, rest.clamp(0.0, 1.0 - f64::EPSILON))
}

/// `p_A,k / p_B,k` for a phase-sampled direction `omega` into light `li`'s disk from the
/// collision `pv`, whose continuation escaped with transmittance `escape` (per wavelength):
/// `p_A = P_light p_nee(t|ω)/Ω`, `p_B = q p_ff p_phase T_escape`.
fn p_nee_over_p_b(
    world: &World,
    sampler: DistanceSamplerKind,
    ps: &PathSpectra,
    pv: &PhaseVertex,
    li: usize,
    omega: DVec3,
    escape: SampledSpectrum,
) -> SampledSpectrum {
    let atm = &world.atmosphere;
    let prep = PreparedDistance::new(sampler, atm, &ps.k, &pv.ray, pv.iv, omega, world.shadow_radius());
    let p_a = prep.pdf(atm, &ps.k, &pv.ray, pv.t) * world.light_pmf(li) / world.lights()[li].solid_angle();
    let p_b = pv.p_b * escape;
    SampledSpectrum::from_fn(|k| if p_b[k] > 0.0 { p_a[k] / p_b[k] } else { 0.0 })
}

/// Cosine-weighted direction on the hemisphere about +z (Malley's method).
pub fn cosine_hemisphere(u: [f64; 2]) -> DVec3 {
    let r = u[0].sqrt();
    let phi = 2.0 * PI * u[1];
    DVec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u[0]).max(0.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::testing::{Chi2, sidak_alpha};

    /// The ground bounce's cosine sampler against `cos θ / π` on the hemisphere, binned in
    /// `(cos θ, φ)` (where the density is `cos θ / π` per unit `cos θ` and `φ`).
    #[test]
    fn cosine_hemisphere_passes_chi_square() {
        let mut s = Stream::new(3, 1, 4);
        let samples: Vec<[f64; 2]> = (0..200_000)
            .map(|_| {
                let d = cosine_hemisphere(s.uniform2());
                assert!((d.length() - 1.0).abs() < 1e-12 && d.z >= 0.0, "{d:?}");
                [d.z, d.y.atan2(d.x)]
            })
            .collect();
        Chi2::new([0.0, 1.0], [-PI, PI], 21, 11).assert_fits(&samples, |c, _| c / PI, 0.01, "cosine hemisphere");
        // The helper would see a uniform hemisphere instead.
        let uniform: Vec<[f64; 2]> = (0..200_000)
            .map(|_| {
                let u = s.uniform2();
                [u[0], PI * (2.0 * u[1] - 1.0)]
            })
            .collect();
        assert!(Chi2::new([0.0, 1.0], [-PI, PI], 21, 11).p_value(&uniform, |c, _| c / PI) < 1e-6);
    }

    /// Constituent selection picks index `i` with probability `w_i / Σw` and hands on a fresh
    /// uniform number: `x = i + u'` must be distributed with density `w_i / Σw` on `[i, i+1)`.
    /// Weights as in the full model at the ground (air, ozone without scattering, aerosols),
    /// and with a zero weight last, where rounding must not select it.
    #[test]
    fn constituent_selection_passes_chi_square() {
        let cases: [&[f64]; 3] = [&[1.2e-5, 0.0, 7.4e-5], &[0.3, 0.7], &[2.0, 1.0, 0.0]];
        let alpha = sidak_alpha(0.01, cases.len());
        for (k, w) in cases.iter().enumerate() {
            let total: f64 = w.iter().sum();
            let mut s = Stream::new(7, k as u64, 9);
            let samples: Vec<[f64; 2]> = (0..100_000)
                .map(|_| {
                    let (i, rest) = select_constituent(w, total, s.uniform());
                    assert!(w[i] > 0.0 && (0.0..1.0).contains(&rest), "{w:?}: {i} {rest}");
                    [i as f64 + rest, 0.5]
                })
                .collect();
            let n = w.len() as f64;
            Chi2::line([0.0, n], 10 * w.len() + 1).assert_fits(
                &samples,
                |x, _| w[(x as usize).min(w.len() - 1)] / total,
                alpha,
                &format!("{w:?}"),
            );
        }
        // u → 1 with a zero last weight still picks a constituent that scatters.
        assert_eq!(select_constituent(&[2.0, 1.0, 0.0], 3.0, 1.0 - 1e-17).0, 1);
    }
}
