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
use super::{Layers, MultipleScattering, PathSpectra, Radiance, StarLobe};
use crate::atmosphere::{Atmosphere, Columns, MAX_CONSTITUENTS};
use crate::distance::{DistanceSamplerKind, PreparedDistance};
use crate::guide::{RadianceGuide, SegmentImportance};
use crate::math::float::opacity;
use crate::math::frame::Frame;
use crate::math::{DVec3, Ray};
use crate::phase::PhaseFunction;
use crate::sampling::Stream;
use crate::spectral::SampledSpectrum;
use crate::world::{LightSelection, World};
use std::f64::consts::PI;

/// Russian roulette's lowest survival probability on guided paths (see `multiple_scattering`).
pub const RR_FLOOR_GUIDED: f64 = 0.2;
/// The same floor with the guide's roulette ([`super::Guided::roulette`], where its estimate of
/// the pixel is positive), which keeps a path that heads for bright light whatever its
/// throughput.
pub const RR_FLOOR_ROULETTE: f64 = 0.1;

/// Splitting by the guide ([`super::Guided::split`]): a path splits where its throughput times
/// the guide's light ahead is at least `SPLIT_AT` times the guide's estimate of the pixel, into
/// `⌊s/(SPLIT_AT/2)⌋` branches (each then carries about `SPLIT_AT/2` times the pixel's light,
/// below `SPLIT_AT`, so that a branch does not split again where it starts), as many as the
/// camera path's budget has left.
pub const SPLIT_AT: f64 = 4.0;

/// A path's throughput for its roulette and splitting: the lanes' largest `β`, over the mean of
/// the spectral MIS ratios.
#[inline]
fn throughput_scale(beta: SampledSpectrum, r: SampledSpectrum) -> f64 {
    (beta / r.mean()).0.iter().fold(0.0f64, |a, &b| a.max(b))
}

/// The previous medium vertex, for the MIS weight of a phase-sampled ray that reaches a light.
#[derive(Clone, Copy)]
struct PhaseVertex {
    /// The segment the collision was on.
    ray: Ray,
    iv: crate::atmosphere::AtmosphereInterval,
    t: f64,
    /// The NEE distance sampler of that segment, and whether it was the fine product.
    sampler: DistanceSamplerKind,
    fine: bool,
    /// `q·p_ff,k(t)·p_phase,k(ω)` of the collision and direction, per wavelength.
    p_b: SampledSpectrum,
    /// The light-selection pmf of that segment's NEE.
    selection: LightSelection,
}

/// Files a contribution of a path with `events` scattering events.
#[inline]
fn add(out: &mut Layers, events: u32, c: SampledSpectrum) {
    if events == 0 {
        out.direct += c;
    } else if events == 1 {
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
        star_directed,
        ref guide,
    } = *settings;
    // A guide whose table saw no light anywhere (a night without a lit Moon) has nothing to
    // say: the path is then the baseline's, number for number.
    let guide = guide.as_ref().filter(|g| !g.table.get(world).is_dark());
    let table = guide.map(|g| g.table.get(world));
    let guide_all = guide.zip(table).map(|(g, t)| (t, g.fraction));
    // The guide's share where the phase function is broad, and each constituent's part in it.
    let broad = guide.map(|g| BroadAir::new(atm, &ps.k, g.fraction_broad));
    let guide_depth = guide.map_or(0, |g| g.max_depth);
    // Russian roulette's lowest survival probability: none for the baseline; with the guide
    // a path's throughput says little of what it will find (a guided direction towards the lit
    // shell has a small `f/p` and a bright future), so survival is never below RR_FLOOR_GUIDED.
    let rr_floor = if guide.is_some() { RR_FLOOR_GUIDED } else { 0.0 };
    // The guided collision's share on segment `d` (0 beyond the guided vertices).
    let distance_share = |d: u32| match guide {
        Some(g) if d <= g.max_depth => g.distance_fraction,
        _ => 0.0,
    };
    // Segments 1..=product_depth (the camera ray and those after guided vertices) use the
    // product sampler for NEE.
    let product_depth = match guide {
        Some(g) if g.product_nee && sampler == DistanceSamplerKind::ShadowAware => g.max_depth + 1,
        _ => 0,
    };
    let albedo = world.ground.albedo();
    let mut i_pix: Option<f64> = None;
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

    // Branches of this camera path waiting to be traced (splitting by the guide), each at the
    // start of a segment: throughput, spectral ratios, ray, previous medium vertex, depth.
    let mut waiting: Vec<(SampledSpectrum, SampledSpectrum, Ray, Option<PhaseVertex>, u32)> = Vec::new();
    let mut splits_left = guide.map_or(0, |g| g.split);
    let roulette = guide.is_some_and(|g| g.roulette);
    let mut first_depth = 1;
    loop {
        for depth in first_depth..=max_depth {
            // The guide's light ahead along this segment and its estimate of the pixel, for its
            // roulette (from the third vertex; none on the last segment, where the path stops
            // anyway) and its splitting (from the second), where that estimate is positive.
            let wanted = (roulette && depth >= 3 && depth < max_depth) || (splits_left > 0 && depth >= 2);
            let light_ahead = match (table, i_pix) {
                (Some(t), Some(i)) if i > 0.0 && wanted => Some((t.radiance(world, ray.origin, ray.dir), i)),
                _ => None,
            };
            // Splitting: where the throughput times the light ahead is at least SPLIT_AT times
            // the pixel's (the guide's estimate of it, below), `n` branches of `1/n` of the
            // throughput each (this one and `n − 1` waiting), within the camera path's budget.
            if depth >= 2
                && splits_left > 0
                && let Some((l, i)) = light_ahead
            {
                let s = throughput_scale(beta, r) * l / i;
                if s >= SPLIT_AT {
                    // ⌊s/2⌋ ≥ 2 (s may be infinite: the cast saturates), within the budget.
                    let n = ((s / (0.5 * SPLIT_AT)) as u32).min(splits_left.saturating_add(1));
                    beta = beta / n as f64;
                    for _ in 1..n {
                        waiting.push((beta, r, ray, phase_vertex, depth));
                    }
                    splits_left -= n - 1;
                }
            }
            // The direction mixture of a vertex on this segment (the guide takes part at the first
            // `guide_depth` vertices only); its NEE's escape density is the same mixture's.
            let mixture = DirectionMixture {
                lobe: star_directed,
                guide: if depth <= guide_depth { guide_all } else { None },
                broad,
            };
            let sampler = if depth <= product_depth {
                DistanceSamplerKind::ShadowAwareProduct
            } else {
                sampler
            };
            // At one wavelength the camera ray's NEE (the single scattering) takes the fine
            // product: later segments' NEE carries less of the light for the same extra cost, and
            // with four wavelengths the lanes' densities differ more than the fine pieces gain.
            let fine = depth == 1 && ps.wl.is_monochromatic();
            let Some(iv) = world.interval(&ray) else {
                // A camera ray that misses the atmosphere (from orbit) sees the background itself.
                if depth == 1
                    && let Some(bg) = ps.background
                    && !world.ground.below(ray.origin.length())
                    && !world.ground.occluded(&ray)
                {
                    out.direct += bg;
                    out.emitted += bg;
                }
                break;
            };
            // A guided collision (share a_d, forced inside the segment) or free flight (1 − a_d,
            // which may also pass the segment): the collision density is
            // `a_d p_g(t) + (1 − a_d) p_ff(t)`, the pass probability `(1 − a_d) T`.
            let a_d = distance_share(depth);
            let a_next = distance_share(depth + 1);
            // Decide first with what probability the path continues past a collision on this
            // segment (Russian roulette from the third vertex; 0 on the last), so that the NEE
            // weight knows the competing strategy's odds.
            let q = if depth == max_depth {
                0.0
            } else if depth >= 3 {
                let thr = throughput_scale(beta, r);
                // With the guide's roulette (where its estimate of the pixel is positive), at least
                // the light it expects ahead along this segment relative to the pixel's, and the
                // lower floor: a path heading for bright light survives by its own account.
                let (ahead, floor) = match light_ahead {
                    Some((l, i)) if roulette => (thr * l / i, RR_FLOOR_ROULETTE),
                    _ => (0.0, rr_floor),
                };
                thr.max(ahead).max(floor).min(1.0)
            } else {
                1.0
            };
            let (omega_u, u_nee) = (st.uniform2(), st.uniform());
            let (u_ff, u_rr, u_dir) = (st.uniform(), st.uniform(), st.uniform2());
            // The free flight decides whether the path goes on, and whether a phase-sampled
            // direction from the previous vertex escaped into a light.
            let fly = q > 0.0 || (light_mis && phase_vertex.is_some());
            // The collision importance only where the path can fly (otherwise no collision is drawn
            // and the NEE's competing strategy has no share).
            let importance = match (table, a_d > 0.0 && fly) {
                (Some(t), true) => Some(t.segment_importance(world, &ps.k, &ray, iv)),
                _ => None,
            };

            // The whole segment's columns serve the free flight and, where it samples the whole
            // segment, the NEE sampler; a last segment under shadow-aware NEE needs neither.
            let (r0, mu0) = ray.origin_radius_mu();
            let (ra, mua) = crate::math::ray::radius_mu(r0, mu0, iv.t0);
            let night = ps.has_night_light();
            let full = (fly || !sampler.cuts_shadow() || night).then(|| atm.columns_r_mu(ra, mua, iv.t1 - iv.t0));
            // Its optical depth per wavelength, once for all that follows.
            let tau_full = full.as_ref().map(|f| Atmosphere::tau_from_columns(f, &ps.k));
            // On a segment that ends on the ground the guided share gives way to the light from
            // beyond it: `a_d I / (I + T L_ground)`, with the guide's in-scattering `I` along the
            // segment and its estimate of the ground's radiance (both lane means, so the share is
            // the same whichever wavelength leads the path). In front of a sky-lit ground (dusk
            // views of the ground) collisions in the air would take most samples for little light.
            // (The collision importance comes with the table and the segment's columns.) The
            // ground's light `T a L_g` also enters the guide's estimate of the pixel, below.
            let pixel_wanted = depth == 1 && (roulette || splits_left > 0);
            let beyond = match table {
                Some(t) if iv.hits_ground && albedo > 0.0 && (importance.is_some() || pixel_wanted) => {
                    let tr = tau_full.map_or(1.0, |tau| (-tau.mean()).exp());
                    tr * albedo * t.ground_radiance(world, ray.at(iv.t1))
                }
                _ => 0.0,
            };
            let a_d = match &importance {
                Some(imp) if iv.hits_ground && albedo > 0.0 => {
                    let inside = imp.total();
                    if inside + beyond > 0.0 {
                        a_d * inside / (inside + beyond)
                    } else {
                        a_d
                    }
                }
                _ => a_d,
            };
            // The guide's estimate of the pixel, for its roulette and its splitting: the guide's
            // in-scattering integrated along the camera ray where the collision importance has
            // it (`∫ σ_t T J dt`), else one lookup where the ray enters the air (a camera in
            // orbit sits above the table's nodes); plus the ground's light where the ray ends on
            // it. The lookup averages a cell of directions, which for a ray grazing the limb from
            // orbit is far from the ray's own light: there it made most paths split for no
            // change in variance, and the roulette keeps paths it need not (the render's cost
            // ×1.06–1.23 on that limb).
            if pixel_wanted && let Some(t) = table {
                let along = match &importance {
                    Some(imp) => imp.total(),
                    None => t.radiance(world, ray.at(iv.t0), ray.dir),
                };
                i_pix = Some(along + beyond);
            }
            // Next-event estimation of a light along this segment, the light chosen (with several
            // lights and the guide) by the guide's light from along the segment.
            let selection = match table {
                Some(t) if world.lights().len() > 1 => t.nee_selection(world, ray.at(iv.t0), ray.dir),
                _ => *world.light_selection(),
            };
            if let Some(n) = segment_nee(
                world,
                &selection,
                sampler,
                &ray,
                iv,
                ps,
                omega_u,
                u_nee,
                full.as_ref(),
                fine,
            ) {
                let competing = if light_mis { q } else { 0.0 };
                let shares = mixture.shares(|| n.densities);
                let p_dir = mixture.density(world, n.x, n.omega, shares, n.p_phase, n.sigma_s);
                let p_escape = match &importance {
                    // Ω (a_d p_g + (1 − a_d) p_ff) p_dir (1 − a_next) T★ (without the columns the
                    // path cannot fly, and the competing strategy has no share).
                    Some(imp) => {
                        let pg = match tau_full {
                            Some(tau) => guided_density(imp, n.t, n.escape_pre, tau, n.solid_angle),
                            None => SampledSpectrum::zero(),
                        };
                        SampledSpectrum::from_fn(|k| {
                            ((1.0 - a_d) * n.escape_pre[k] + a_d * pg[k]) * p_dir[k] * (1.0 - a_next) * n.t_light[k]
                        })
                    }
                    None if a_next > 0.0 => n.p_escape_with(p_dir) * (1.0 - a_next),
                    None => n.p_escape_with(p_dir),
                };
                let denom = mis.combine(r * (n.p_nee + p_escape * competing));
                if denom > 0.0 {
                    add(&mut out, depth, beta * n.f / denom);
                }
            }
            // The night sky's own light reaching this segment's start (the path so far has
            // `depth − 1` scattering events): emission along it, and the background if it leaves
            // the atmosphere.
            if night {
                let full = full.as_ref().expect("computed for the night sky's light");
                let c = night_light(atm, ps, &ray, iv, full, st.uniform());
                let denom = mis.combine(r);
                if denom > 0.0 && !c.is_zero() {
                    add(&mut out, depth - 1, beta * c / denom);
                    if depth == 1 {
                        out.emitted += beta * c / denom;
                    }
                }
            }
            if !fly {
                break;
            }
            let survives = q > 0.0 && u_rr < q;

            // The path's own collision: free flight with the hero's extinction, or (share a_d)
            // from the guide's importance along the segment.
            let full = full.expect("computed whenever the path flies");
            let tau_full = tau_full.expect("computed with the columns");
            let collision = match &importance {
                Some(imp) if u_ff < a_d => {
                    let u = u_ff / a_d;
                    if imp.total() > 0.0 {
                        let t = imp.sample(u).expect("an importance with mass");
                        let s = (t - iv.t0).clamp(0.0, iv.t1 - iv.t0);
                        Some((s, atm.columns_r_mu(ra, mua, s)))
                    } else {
                        // Nothing to guide by: a free flight forced inside the segment.
                        let o = opacity(tau_full[0]);
                        if !(o > 0.0) {
                            break;
                        }
                        let tau_target = -(-u * o).ln_1p();
                        atm.invert_in_segment(ra, mua, iv.t1 - iv.t0, &full, tau_target, &weights_h)
                    }
                }
                _ => {
                    let u = if a_d > 0.0 { (u_ff - a_d) / (1.0 - a_d) } else { u_ff };
                    let tau_target = -(-u).ln_1p();
                    atm.invert_in_segment(ra, mua, iv.t1 - iv.t0, &full, tau_target, &weights_h)
                }
            };
            // The probability of passing the segment, over T.
            let pass = 1.0 - a_d;
            match collision {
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
                    let p_ff = match &importance {
                        Some(imp) => {
                            let pg = guided_density(imp, t, p_ff, tau_full, 1.0);
                            SampledSpectrum::from_fn(|k| (1.0 - a_d) * p_ff[k] + a_d * pg[k])
                        }
                        None => p_ff,
                    };
                    if sigma_s[0] <= 0.0 || p_ff[0] <= 0.0 {
                        break;
                    }
                    // Pick a constituent in proportion to its hero scattering, sample its phase.
                    let hero_scattering: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|i| ps.k.sigma_s[i][0] * d[i]);
                    // (With a lobe or the guide: from their mixture with it.)
                    let shares = mixture.shares(|| d);
                    let (dir, mu) = mixture.sample(
                        world,
                        x,
                        ray.dir,
                        shares,
                        &hero_scattering[..ps.k.count],
                        sigma_s[0],
                        ps.wl.lambda[0],
                        u_dir,
                    );
                    // Per wavelength: f = T σ_s,mix(μ); pdf = p_ff · p_phase,mix(μ) (star-directed:
                    // p_ff · q, the mixture with the lobe, for every wavelength as hero).
                    let mut f = SampledSpectrum::zero();
                    for i in 0..ps.k.count {
                        if d[i] > 0.0 {
                            f += ps.k.sigma_s[i] * (atm.constituents[i].phase.eval(mu, &ps.wl) * d[i]);
                        }
                    }
                    let p_dir = SampledSpectrum::from_fn(|k| if sigma_s[k] > 0.0 { f[k] / sigma_s[k] } else { 0.0 });
                    let p_dir = mixture.density(world, x, dir, shares, p_dir, sigma_s);
                    let p = p_ff * p_dir;
                    beta = beta * tau.exp_neg() * f / p[0];
                    r = r * p / p[0];
                    phase_vertex = Some(PhaseVertex {
                        ray,
                        iv,
                        t,
                        sampler,
                        fine,
                        p_b: p * q,
                        selection,
                    });
                    ray = Ray::new(x, dir);
                }
                None if iv.hits_ground => {
                    // The ground: NEE of a light, then the bounce (cosine-distributed, or mixed with
                    // the guide's below).
                    if !survives || albedo <= 0.0 {
                        break;
                    }
                    beta = beta / q;
                    // No collision on this segment: probability (1 − a_d) T_k for each hero k.
                    let tr = tau_full.exp_neg();
                    beta *= tr / (pass * tr[0]);
                    r = r * tr / tr[0];
                    let (x, n) = world.ground.surface_frame(ray.at(iv.t1));
                    let (omega_u, u_bounce) = (st.uniform2(), st.uniform2());
                    let (li, pmf, omega) = world.sample_light(omega_u);
                    let cos = omega.dot(n);
                    if cos > 0.0 {
                        let to_light = Ray::new(x, omega);
                        let tau_light = atm.optical_depth_to_space(&to_light, &ps.k);
                        let c = beta
                            * tau_light.exp_neg()
                            * ps.irradiance[li]
                            * (albedo / PI * cos / (pmf * mis.combine(r)));
                        add(&mut out, depth, c);
                    }
                    // The bounce: cosine-distributed, or (share α_g, at a guided vertex) from the
                    // guide's light on a horizontal surface, one-sample MIS of the two
                    // (`cos/π / ((1 − α_g) cos/π + α_g p_g)`; the same for every wavelength).
                    let cosine = |u: [f64; 2]| Frame::from_z(n).to_world(cosine_hemisphere(u)).normalize();
                    let dir = match mixture.guide {
                        Some((table, a_g)) if a_g > 0.0 => {
                            let dir = if u_bounce[0] < a_g {
                                let u0 = (u_bounce[0] / a_g).min(1.0 - f64::EPSILON);
                                table.sample_ground(world, x, [u0, u_bounce[1]])
                            } else {
                                let u0 = ((u_bounce[0] - a_g) / (1.0 - a_g)).clamp(0.0, 1.0 - f64::EPSILON);
                                cosine([u0, u_bounce[1]])
                            };
                            let cos = dir.dot(n);
                            if !(cos > 0.0) {
                                break;
                            }
                            let p = (1.0 - a_g) * cos / PI + a_g * table.pdf_ground(world, x, dir);
                            beta *= albedo * (cos / PI) / p;
                            dir
                        }
                        _ => {
                            beta *= albedo;
                            cosine(u_bounce)
                        }
                    };
                    ray = Ray::new(x, dir);
                    // A light seen by a ground bounce is left to the ground NEE.
                    phase_vertex = None;
                }
                None => {
                    // Escaped to space. A phase-sampled direction into a light's disk counts with
                    // its MIS weight (the camera ray's own view of the lights was added above); the
                    // path had one event fewer than this segment's depth.
                    if light_mis && let Some(pv) = phase_vertex {
                        let tr = tau_full.exp_neg();
                        let (beta, r) = (beta * tr / (pass * tr[0]), r * tr / tr[0]);
                        let tr = tr * pass;
                        for (li, light) in world.lights().iter().enumerate() {
                            if light.contains(ray.dir) {
                                let ratio = p_nee_over_p_b(world, ps, &pv, li, ray.dir, tr);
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
        let Some(next) = waiting.pop() else {
            break;
        };
        (beta, r, ray, phase_vertex, first_depth) = next;
    }
    let out = Radiance::from_layers(out);
    debug_assert!(out.total.is_finite(), "non-finite path estimate {:?}", out.total);
    out
}

/// The night sky's light arriving along `-ray.dir` at the start of segment `iv` (whose whole
/// columns are `full`), divided by nothing the path carries: one sample of the emission along
/// the segment — a point drawn in proportion to the glowing constituents' weighted column
/// (uniform in "emitter column", exact for one glowing constituent up to the transmittance) from
/// the uniform number `u` — plus, where the segment leaves the atmosphere, the background's
/// radiance times the segment's transmittance (its expected value over the free flight's
/// escape, so it needs no sample).
pub fn night_light(
    atm: &Atmosphere,
    ps: &PathSpectra,
    ray: &Ray,
    iv: crate::atmosphere::AtmosphereInterval,
    full: &crate::atmosphere::Columns,
    u: f64,
) -> SampledSpectrum {
    let mut c = SampledSpectrum::zero();
    if let Some(bg) = ps.background
        && !iv.hits_ground
    {
        c += Atmosphere::tau_from_columns(full, &ps.k).exp_neg() * bg;
    }
    if let Some(w) = ps.emission_weights {
        let n = ps.k.count;
        let total: f64 = (0..n).map(|i| w[i] * full[i]).sum();
        if total > 0.0 {
            let (r0, mu0) = ray.origin_radius_mu();
            let (ra, mua) = crate::math::ray::radius_mu(r0, mu0, iv.t0);
            if let Some((s, col)) = atm.invert_in_segment(ra, mua, iv.t1 - iv.t0, full, u * total, &w) {
                let d = atm.densities(ray.at(iv.t0 + s).length());
                let pdf: f64 = (0..n).map(|i| w[i] * d[i]).sum::<f64>() / total;
                if pdf > 0.0 {
                    let mut j = SampledSpectrum::zero();
                    for i in 0..n {
                        if d[i] > 0.0 {
                            j += ps.k.emission[i] * d[i];
                        }
                    }
                    c += Atmosphere::tau_from_columns(&col, &ps.k).exp_neg() * j / pdf;
                }
            }
        }
    }
    debug_assert!(c.is_finite(), "non-finite night-sky light {c:?}");
    c
}

/// The guided collision's density at `t` per wavelength as hero, times `scale`: the segment
/// importance's, or where it has nothing to guide by (total 0: no light reaches the guide's
/// table) a free flight forced inside the segment, `p_ff,k / (1 − T_k)`, from `scaled_p_ff`
/// (the free-flight density times `scale`) and the segment's optical depth `tau_full`.
#[inline]
fn guided_density(
    imp: &SegmentImportance,
    t: f64,
    scaled_p_ff: SampledSpectrum,
    tau_full: SampledSpectrum,
    scale: f64,
) -> SampledSpectrum {
    if imp.total() > 0.0 {
        SampledSpectrum::splat(scale * imp.pdf(t))
    } else {
        SampledSpectrum::from_fn(|k| {
            let o = opacity(tau_full[k]);
            if o > 0.0 { scaled_p_ff[k] / o } else { 0.0 }
        })
    }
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

impl StarLobe {
    /// The lobe's density (sr⁻¹) at direction `dir`: `Σ_l P_l p_HG(g; s_l·dir)` over the lights'
    /// centre directions `s_l`. Independent of wavelength and of the path.
    #[inline]
    pub fn pdf(&self, world: &World, dir: DVec3) -> f64 {
        let hg = PhaseFunction::HenyeyGreenstein { g: self.g };
        let mut p = 0.0;
        for (li, light) in world.lights().iter().enumerate() {
            p += world.light_pmf(li) * hg.eval_at(light.direction().dot(dir).clamp(-1.0, 1.0), 0.0);
        }
        p
    }
}

/// The direction mixture at a medium vertex: the phase function, with optionally the star
/// lobe (share α_s) and the radiance guide (share α_g),
/// `q(ω) = (1 − α_s − α_g)·p_phase,mix(ω_in·ω) + α_s·p_lobe(ω) + α_g·p_guide(x, ω)`.
/// Without either it is the phase function itself, drawn and weighted exactly as the baseline.
#[derive(Clone, Copy)]
pub struct DirectionMixture<'a> {
    pub lobe: Option<StarLobe>,
    /// The guide and its share `α_g` (where the phase functions are peaked; see `broad`).
    pub guide: Option<(&'a RadianceGuide, f64)>,
    /// With the guide: its share where the phase functions are broad.
    pub broad: Option<BroadAir>,
}

/// The guide's share of a medium vertex's direction mixture where the air scatters broadly
/// ([`super::Guided::fraction_broad`]): `α_g(x) = α_g + (α_b − α_g)·s(x)`, with `s(x)` the share
/// of the scattering at `x` (lanes' mean) weighted by `1 − |⟨μ⟩|` of each constituent's phase
/// function — 1 in air that scatters by Rayleigh alone, about a quarter in aerosols with
/// `⟨μ⟩ ≈ 0.75`. A broad phase function knows little of where the light comes from, and the
/// guide's share can be large; a forward peak is where the phase function's own share pays.
/// The share depends on `x` only, so it is the same for every wavelength as hero.
#[derive(Clone, Copy, Debug)]
pub struct BroadAir {
    /// `α_b`.
    pub fraction: f64,
    /// Per constituent: the lanes' mean scattering cross-section, and it times `1 − |⟨μ⟩|`.
    sigma_s: [f64; MAX_CONSTITUENTS],
    broad: [f64; MAX_CONSTITUENTS],
    count: usize,
}

impl BroadAir {
    pub fn new(atm: &Atmosphere, k: &crate::atmosphere::Coefficients, fraction: f64) -> BroadAir {
        let sigma_s: [f64; MAX_CONSTITUENTS] =
            std::array::from_fn(|c| if c < k.count { k.sigma_s[c].mean() } else { 0.0 });
        let broad = std::array::from_fn(|c| {
            if c < k.count {
                sigma_s[c] * (1.0 - atm.constituents[c].phase.mean_cosine().abs())
            } else {
                0.0
            }
        });
        BroadAir {
            fraction,
            sigma_s,
            broad,
            count: k.count,
        }
    }

    /// The guide's share at a point with the densities `d` (asked for only when they matter),
    /// given its share `a_g` in peaked air (0 stays 0: no guided directions anywhere).
    #[inline]
    fn share(&self, d: impl FnOnce() -> Columns, a_g: f64) -> f64 {
        if a_g <= 0.0 || self.fraction == a_g {
            return a_g;
        }
        let d = d();
        let (mut all, mut broad) = (0.0, 0.0);
        for c in 0..self.count {
            all += self.sigma_s[c] * d[c];
            broad += self.broad[c] * d[c];
        }
        let s = if all > 0.0 { (broad / all).clamp(0.0, 1.0) } else { 0.0 };
        a_g + (self.fraction - a_g) * s
    }
}

impl DirectionMixture<'_> {
    /// `(α_s, α_g)` at a vertex with the constituents' densities `d` (called only where the
    /// guide's share depends on them), 0 for an absent part; a vertex's [`Self::sample`] and
    /// [`Self::density`] take them, computed once.
    #[inline]
    pub fn shares(&self, d: impl FnOnce() -> Columns) -> (f64, f64) {
        let a_g = self.guide.map_or(0.0, |g| g.1);
        let a_g = match self.broad {
            Some(b) if self.guide.is_some() => b.share(d, a_g),
            _ => a_g,
        };
        (self.lobe.map_or(0.0, |l| l.fraction), a_g)
    }

    /// The mixture's density at `x` towards `dir` per wavelength, with the shares at `x`
    /// ([`Self::shares`]), from the phase density `p_phase` there: `p_phase` itself without lobe and guide, else `q_k`, 0 where the mixture
    /// does not scatter (a path with that hero would have stopped).
    #[inline]
    pub fn density(
        &self,
        world: &World,
        x: DVec3,
        dir: DVec3,
        (a_s, a_g): (f64, f64),
        p_phase: SampledSpectrum,
        sigma_s: SampledSpectrum,
    ) -> SampledSpectrum {
        if self.lobe.is_none() && self.guide.is_none() {
            return p_phase;
        }
        let mut rest = 0.0;
        if let Some(l) = self.lobe {
            rest += a_s * l.pdf(world, dir);
        }
        if let Some((table, _)) = self.guide {
            rest += a_g * table.pdf(world, x, dir);
        }
        let a_p = 1.0 - a_s - a_g;
        SampledSpectrum::from_fn(|k| if sigma_s[k] > 0.0 { a_p * p_phase[k] + rest } else { 0.0 })
    }

    /// Draws a direction at `x` after travel direction `dir_in`, with the shares at `x`
    /// ([`Self::shares`]): with probability `α_s` the
    /// lobe (a light by its pmf, then Henyey-Greenstein about its centre), with `α_g` the
    /// guide, else a constituent in proportion to its hero scattering `w` (`total` = Σ w) and
    /// its phase function. Returns the direction and its scattering cosine `dir_in·dir`. Without
    /// lobe and guide (or with zero shares) it consumes `u` exactly as the baseline does.
    #[allow(clippy::too_many_arguments)]
    pub fn sample(
        &self,
        world: &World,
        x: DVec3,
        dir_in: DVec3,
        (a_s, a_g): (f64, f64),
        w: &[f64],
        total: f64,
        lambda_nm: f64,
        u: [f64; 2],
    ) -> (DVec3, f64) {
        let phase = |u0: f64| {
            let (chosen, u0) = select_constituent(w, total, u0);
            let smp = world.atmosphere.constituents[chosen]
                .phase
                .sample(dir_in, [u0, u[1]], lambda_nm);
            (smp.dir, smp.mu)
        };
        if self.lobe.is_none() && self.guide.is_none() {
            return phase(u[0]);
        }
        if u[0] < a_s {
            let l = self.lobe.expect("α_s > 0 only with a lobe");
            let (li, _, u0) = world.select_light((u[0] / a_s).min(1.0 - f64::EPSILON));
            let s = world.lights()[li].direction();
            let smp = PhaseFunction::HenyeyGreenstein { g: l.g }.sample(s, [u0, u[1]], lambda_nm);
            return (smp.dir, dir_in.dot(smp.dir).clamp(-1.0, 1.0));
        }
        if let Some((table, _)) = self.guide
            && u[0] < a_s + a_g
        {
            let u0 = ((u[0] - a_s) / a_g).clamp(0.0, 1.0 - f64::EPSILON);
            let dir = table.sample(world, x, [u0, u[1]]);
            return (dir, dir_in.dot(dir).clamp(-1.0, 1.0));
        }
        phase(((u[0] - a_s - a_g) / (1.0 - a_s - a_g)).clamp(0.0, 1.0 - f64::EPSILON))
    }
}

/// `p_A,k / p_B,k` for a phase-sampled direction `omega` into light `li`'s disk from the
/// collision `pv`, whose continuation escaped with transmittance `escape` (per wavelength):
/// `p_A = P_light p_nee(t|ω)/Ω` (`P_light` the segment's own light selection), `p_B = q p_ff p_phase T_escape`.
fn p_nee_over_p_b(
    world: &World,
    ps: &PathSpectra,
    pv: &PhaseVertex,
    li: usize,
    omega: DVec3,
    escape: SampledSpectrum,
) -> SampledSpectrum {
    let atm = &world.atmosphere;
    let weights = (pv.fine && pv.sampler == DistanceSamplerKind::ShadowAwareProduct)
        .then(|| super::single::scatter_weights(world, ps, omega.dot(pv.ray.dir)));
    let prep = PreparedDistance::with_whole_columns(
        pv.sampler,
        atm,
        &ps.k,
        &pv.ray,
        pv.iv,
        omega,
        world.shadow_radius(),
        None,
        weights.as_ref(),
    );
    let p_a = prep.pdf(atm, &ps.k, &pv.ray, pv.t) * pv.selection.pmf(li) / world.lights()[li].solid_angle();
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
    use crate::integrator::{HeroMis, MultipleScattering};
    use crate::math::frame::Frame;
    use crate::sampling::testing::{Chi2, sidak_alpha};
    use crate::scene::Scene;
    use crate::spectral::SampledWavelengths;
    use std::path::Path;

    fn fig8(star_el: f64) -> Scene {
        Scene::load(
            Some(Path::new("scenes/fig8.toml")),
            &[format!("star.elevation_deg={star_el}")],
        )
        .unwrap()
    }

    /// The star-directed mixture sampler against its claimed density
    /// `q = (1 − α) Σ w_c p_c(ω_in·ω)/Σw + α p_HG(g; s·ω)` on the sphere, binned in `(cos θ, φ)`
    /// about the star's centre `s`, at 500 m in the full model (air and aerosols), for two
    /// `(α, g)`; the returned cosine is `ω_in·ω`. The same samples must reject the phase
    /// function alone (α = 0) as their density.
    #[test]
    fn star_directed_sampler_passes_chi_square() {
        let scene = fig8(-12.0);
        let world = &scene.world;
        let atm = &world.atmosphere;
        let ps = PathSpectra::new(world, SampledWavelengths::monochromatic(550.0));
        let d = atm.densities(world.ground.surface_radius() + 500.0);
        let w: Vec<f64> = (0..ps.k.count).map(|i| ps.k.sigma_s[i][0] * d[i]).collect();
        let total: f64 = w.iter().sum();
        assert!(w.iter().filter(|&&x| x > 0.0).count() >= 2, "{w:?}");
        let s_dir = world.lights()[0].direction();
        let frame = Frame::from_z(s_dir);
        let dir_in = DVec3::new(0.3, -0.5, 0.8).normalize();
        let density = |a: f64, g: f64, c: f64, phi: f64| {
            let st = (1.0 - c * c).max(0.0).sqrt();
            let omega = frame.to_world(DVec3::new(st * phi.cos(), st * phi.sin(), c));
            let mu = dir_in.dot(omega).clamp(-1.0, 1.0);
            let phase: f64 = (0..w.len())
                .map(|i| w[i] * atm.constituents[i].phase.eval_at(mu, 550.0))
                .sum::<f64>()
                / total;
            (1.0 - a) * phase + a * PhaseFunction::HenyeyGreenstein { g }.eval_at(c, 550.0)
        };
        let cases = [(0.3, 0.9), (0.5, 0.6)];
        let alpha = sidak_alpha(0.01, cases.len());
        let chi2 = Chi2::new([-1.0, 1.0], [-PI, PI], 41, 13);
        for (k, &(a, g)) in cases.iter().enumerate() {
            let lobe = StarLobe { fraction: a, g };
            let mut st = Stream::new(11, k as u64, 5);
            let samples: Vec<[f64; 2]> = (0..200_000)
                .map(|_| {
                    let mixture = DirectionMixture {
                        lobe: Some(lobe),
                        guide: None,
                        broad: None,
                    };
                    let x = DVec3::new(0.0, 0.0, world.ground.surface_radius() + 500.0);
                    let shares = mixture.shares(|| atm.densities(x.length()));
                    let (dir, mu) = mixture.sample(world, x, dir_in, shares, &w, total, 550.0, st.uniform2());
                    assert!((dir.length() - 1.0).abs() < 1e-12 && (mu - dir_in.dot(dir)).abs() < 1e-12);
                    let l = frame.to_local(dir);
                    [l.z.clamp(-1.0, 1.0), l.y.atan2(l.x)]
                })
                .collect();
            chi2.assert_fits(
                &samples,
                |c, phi| density(a, g, c, phi),
                alpha,
                &format!("α = {a}, g = {g}"),
            );
            assert!(chi2.p_value(&samples, |c, phi| density(0.0, g, c, phi)) < 1e-6);
        }
    }

    /// The guided mixture with the broad air's share against its density, binned in
    /// `(cos θ, φ)` about the local zenith at −12°: `(1 − a) p_phase,mix + a p_guide` with
    /// `a = 0.6 + (0.9 − 0.6)·s(x)`, `s` the scattering's share weighted by `1 − |⟨μ⟩|` — at
    /// 500 m (aerosols and air; the test asserts `s` well below 1) and at 25 km (air alone,
    /// `s ≈ 1`). The integrator's density (`DirectionMixture::density`) must be this one, and the
    /// samples at 25 km must reject the mixture at the peaked air's share 0.6.
    #[test]
    fn guided_mixture_with_the_broad_share_passes_chi_square() {
        use crate::guide::{GuideResolution, RadianceGuide};
        let scene = fig8(-12.0);
        let world = &scene.world;
        let atm = &world.atmosphere;
        let res = GuideResolution {
            altitudes: 10,
            star_angles: 24,
            cosines: 16,
            azimuths: 8,
        };
        let guide = RadianceGuide::build(world, [550.0; 4], res);
        let ps = PathSpectra::new(world, SampledWavelengths::monochromatic(550.0));
        let dir_in = DVec3::new(0.3, -0.5, 0.8).normalize();
        let places = [(500.0, 0.2, 0.8), (25_000.0, 0.97, 1.0)];
        let alpha = sidak_alpha(0.01, places.len());
        let chi2 = Chi2::new([-1.0, 1.0], [-PI, PI], 31, 15);
        for (k, &(h, s_min, s_max)) in places.iter().enumerate() {
            let x = DVec3::new(0.0, 0.0, world.ground.surface_radius() + h);
            let d = atm.densities(x.length());
            let w: Vec<f64> = (0..ps.k.count).map(|i| ps.k.sigma_s[i][0] * d[i]).collect();
            let total: f64 = w.iter().sum();
            let broad: f64 = (0..w.len())
                .map(|i| w[i] * (1.0 - atm.constituents[i].phase.mean_cosine().abs()))
                .sum::<f64>()
                / total;
            assert!((s_min..=s_max).contains(&broad), "broad share {broad} at {h} m");
            let a = 0.6 + 0.3 * broad;
            let frame = Frame::from_z(x.normalize());
            let dir_at = |c: f64, phi: f64| {
                let st = (1.0 - c * c).max(0.0).sqrt();
                frame.to_world(DVec3::new(st * phi.cos(), st * phi.sin(), c))
            };
            let phase = |omega: DVec3| {
                let mu = dir_in.dot(omega).clamp(-1.0, 1.0);
                (0..w.len())
                    .map(|i| w[i] * atm.constituents[i].phase.eval_at(mu, 550.0))
                    .sum::<f64>()
                    / total
            };
            let density = |a: f64, c: f64, phi: f64| {
                let omega = dir_at(c, phi);
                (1.0 - a) * phase(omega) + a * guide.pdf(world, x, omega)
            };
            let mixture = DirectionMixture {
                lobe: None,
                guide: Some((&guide, 0.6)),
                broad: Some(BroadAir::new(atm, &ps.k, 0.9)),
            };
            for (c, phi) in [(0.9, 0.3), (0.05, -2.0), (-0.4, 1.2)] {
                let omega = dir_at(c, phi);
                let sigma_s = SampledSpectrum::splat(total);
                let shares = mixture.shares(|| d);
                let q = mixture.density(world, x, omega, shares, SampledSpectrum::splat(phase(omega)), sigma_s)[0];
                assert!((q / density(a, c, phi) - 1.0).abs() < 1e-9, "{q} at {h} m");
            }
            let mut st = Stream::new(13, k as u64, 7);
            let samples: Vec<[f64; 2]> = (0..200_000)
                .map(|_| {
                    let (dir, _) =
                        mixture.sample(world, x, dir_in, mixture.shares(|| d), &w, total, 550.0, st.uniform2());
                    let l = frame.to_local(dir);
                    [l.z.clamp(-1.0, 1.0), l.y.atan2(l.x)]
                })
                .collect();
            chi2.assert_fits(&samples, |c, phi| density(a, c, phi), alpha, &format!("{h} m"));
            if h > 10_000.0 {
                assert!(chi2.p_value(&samples, |c, phi| density(0.6, c, phi)) < 1e-6);
            }
        }
    }

    /// With `α = 0` the star-directed estimator is the baseline, path for path: the same
    /// random numbers give the same bits, in the full model, with hero-wavelength spectra (so
    /// that the spectral MIS ratios differ), on lines at dusk and in deep twilight.
    #[test]
    fn star_directed_at_zero_fraction_is_the_baseline() {
        for (star, el, az) in [
            (-5.711, 90.0, 0.0),
            (-5.711, 10.0, 180.0),
            (-12.0, 5.0, 0.0),
            (-18.0, 90.0, 0.0),
        ] {
            let scene = fig8(star);
            let base = MultipleScattering {
                sampler: crate::distance::DistanceSamplerKind::ShadowAware,
                mis: HeroMis::Balance,
                max_depth: 32,
                light_mis: true,
                star_directed: None,
                guide: None,
            };
            let zero = MultipleScattering {
                star_directed: Some(StarLobe { fraction: 0.0, g: 0.9 }),
                ..base.clone()
            };
            let ray = Ray::new(scene.camera_position(), scene.view_direction(el, az));
            let mut nonzero = 0;
            for i in 0..20_000u64 {
                let ps = PathSpectra::new(
                    &scene.world,
                    SampledWavelengths::sample_visible((i as f64 + 0.5) / 20_000.0),
                );
                let a = base.radiance_of(&scene.world, &ray, &ps, &mut Stream::new(i, 0, 3));
                let b = zero.radiance_of(&scene.world, &ray, &ps, &mut Stream::new(i, 0, 3));
                let bits = |r: &Radiance| {
                    [r.total, r.layers.direct, r.layers.single, r.layers.multiple].map(|x| x.0.map(f64::to_bits))
                };
                assert_eq!(bits(&a), bits(&b), "star {star}°, view ({el}°, {az}°), path {i}");
                nonzero += usize::from(a.total[0] > 0.0);
            }
            assert!(nonzero > 100, "star {star}°: only {nonzero} paths carry light");
        }
    }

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
