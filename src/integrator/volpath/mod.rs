//! Multiple scattering: a volumetric path tracer through the layered atmosphere and the
//! ground, with shadow-aware next-event estimation of the lights on every segment.
//!
//! Each segment of the path gets NEE towards a light along the segment, with the chosen
//! distance sampler (`nds` or `shadow-aware`) drawing its *own* collision — decided before the
//! path's distance is sampled, as in the paper §3. The path then continues with a separately
//! drawn free-flight collision and phase-function sampling (or, on the ground, cosine sampling
//! times the albedo, with NEE of a light at the ground point). Russian roulette on the
//! throughput from the third vertex. The lights' disks are seen directly by camera rays.
//! With `max_depth = 1` the estimate is single scattering's.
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
//! `r_k = p_k/p_hero` accumulate along the path ([`state::Throughput`]), and each contribution
//! is divided by the mean of `r_k` times the strategy densities, which is the balance heuristic
//! over the (wavelength, strategy) pairs: `F_j = f_j / mean_k[prefix_k (p_A,k + p_B,k)]`. With
//! `render.mis = "hero"` the division is by the hero's density alone (`r_0 = 1`).
//!
//! **Layers.** Every contribution is filed by the number of scattering events on its path
//! (a ground reflection counts as one): a light seen directly, once, or more often.
//!
//! **The guide.** The radiance guide's part (direction and collision guiding, roulette,
//! splitting) sits behind one hook object, [`guided::PathGuide`]; without it the driver below
//! is the baseline estimator.
//!
//! The driver ([`multiple_scattering`]) is an outline over a [`state::PathState`]; its steps
//! live beside it: [`segment`] (the segment, its NEE and night-sky light, the path's
//! collision), [`medium`] (scattering in the air), [`ground`] (the ground's NEE and bounce),
//! [`escape`] (the lights seen on leaving the atmosphere).

pub mod escape;
pub mod ground;
pub mod guided;
pub mod medium;
pub mod segment;
pub mod state;

pub use guided::SPLIT_AT;

use super::{Layers, MultipleScattering, PathSpectra, Radiance};
use crate::math::Ray;
use crate::sampling::Stream;
use crate::world::World;
use guided::{Guide, PathGuide};
use segment::{Draws, Flight, Plan, Segment};
use state::{Branches, PathState, Tracer};

/// One path-traced estimate of the radiance along `-camera_ray.dir` at the ray origin.
pub fn multiple_scattering(
    world: &World,
    settings: &MultipleScattering,
    camera_ray: &Ray,
    ps: &PathSpectra,
    st: &mut Stream,
) -> Radiance {
    let tracer = Tracer {
        world,
        ps,
        settings,
        weights_h: std::array::from_fn(|c| ps.k.sigma_t[c][0]),
    };
    // The guide's hooks for this camera path (`None`: the baseline).
    let mut guide = Guide(PathGuide::for_path(world, settings, ps));
    let mut out = Layers::default();
    escape::lights_seen_directly(world, ps, camera_ray, &mut out);

    // Trace the camera path, then the branches splitting left waiting, each from the segment
    // where it split off.
    let mut branches = Branches::new(guide.split_budget());
    let mut path = PathState::camera(*camera_ray);
    loop {
        trace(&tracer, &mut guide, &mut path, &mut branches, st, &mut out);
        let Some(next) = branches.waiting.pop() else {
            break;
        };
        path = next;
    }
    let out = Radiance::from_layers(out);
    debug_assert!(out.total.is_finite(), "non-finite path estimate {:?}", out.total);
    out
}

/// Traces `path` from the start of its segment `path.depth` until it ends, filing what it
/// finds into `out`; branches it splits into wait in `branches`.
fn trace(
    tracer: &Tracer,
    guide: &mut Guide,
    path: &mut PathState,
    branches: &mut Branches,
    st: &mut Stream,
    out: &mut Layers,
) {
    let Tracer {
        world, ps, settings, ..
    } = *tracer;
    let atm = &world.atmosphere;
    let max_depth = settings.max_depth;
    while path.depth <= max_depth {
        let depth = path.depth;
        // Let the guide split a path that heads for much light.
        let ahead = guide.light_ahead(world, path, max_depth, branches.left);
        guide.split(ahead, path, branches);
        // Choose this segment's techniques: the direction mixture of a vertex on it (its NEE's
        // escape density is the same mixture's) and the NEE distance sampler. At one
        // wavelength the camera ray's NEE (the single scattering) takes the fine product: later
        // segments' NEE carries less of the light for the same extra cost, and with four
        // wavelengths the lanes' densities differ more than the fine pieces gain.
        let mixture = guide.mixture(depth, settings.star_directed);
        let sampler = guide.nee_sampler(depth, settings.sampler);
        let fine = depth == 1 && ps.wl.is_monochromatic();

        // Find where the ray is inside the atmosphere.
        let Some(iv) = world.interval(&path.ray) else {
            if depth == 1 {
                escape::background_seen(world, ps, &path.ray, out);
            }
            return;
        };
        // Decide first with what probability the path continues past a collision on this
        // segment, so that the NEE weight knows the competing strategy's odds; then draw.
        let q = guide.survival(depth, max_depth, &path.throughput, ahead);
        let draws = Draws::take(st);
        // The free flight decides whether the path goes on, and whether a phase-sampled
        // direction from the previous vertex escaped into a light.
        let fly = q > 0.0 || (settings.light_mis && path.prev.is_some());

        // The whole segment's columns serve the free flight and, where it samples the whole
        // segment, the NEE sampler; a last segment under shadow-aware NEE needs neither.
        let night = ps.has_night_light();
        let seg = Segment::new(atm, ps, path.ray, iv, fly || !sampler.cuts_shadow() || night);
        let collision = guide.collision_share(world, ps, &seg, depth, fly, branches.left);
        guide.estimate_pixel(world, &seg, &collision);
        let plan = Plan {
            collision: &collision,
            q,
            mixture: &mixture,
            sampler,
            fine,
            selection: guide.nee_selection(world, &seg),
        };

        // Gather the light along the segment: NEE of a light, and the night sky's own.
        segment::nee(tracer, &seg, &plan, &draws, path, out);
        if night {
            segment::night_sky(tracer, &seg, path, st.uniform(), out);
        }
        if !fly {
            return;
        }

        // Fly: scatter in the air, reflect on the ground, or escape.
        let survives = q > 0.0 && draws.u_rr < q;
        match seg.collide(atm, &collision, draws.u_ff, &tracer.weights_h) {
            Flight::Stop => return,
            Flight::Collide(s, col) => {
                if !survives {
                    return;
                }
                path.throughput.divide(q);
                if medium::scatter(tracer, &seg, (s, col), &plan, draws.u_dir, path).is_break() {
                    return;
                }
            }
            Flight::Pass if iv.hits_ground => {
                if !survives || world.ground.albedo() <= 0.0 {
                    return;
                }
                path.throughput.divide(q);
                if ground::reflect(tracer, &mixture, &seg, collision.pass(), path, st, out).is_break() {
                    return;
                }
            }
            Flight::Pass => {
                if settings.light_mis {
                    let tau_full = seg.tau_full.expect("computed whenever the path flies");
                    escape::escape(tracer, path, tau_full, collision.pass(), out);
                }
                return;
            }
        }
        if path.throughput.is_spent() {
            return;
        }
        path.depth += 1;
    }
}
