//! One segment of a path: where its ray is inside the atmosphere, its whole columns and optical
//! depth, the uniform numbers drawn at its start, the light found along it (NEE, the night
//! sky) and the path's own collision on it.

use super::guided::SegmentGuide;
use super::state::{PathState, Tracer, add};
use crate::atmosphere::{Atmosphere, AtmosphereInterval, Columns, MAX_CONSTITUENTS};
use crate::distance::DistanceSamplerKind;
use crate::integrator::emission::night_light;
use crate::integrator::mixture::DirectionMixture;
use crate::integrator::nee::segment_nee;
use crate::integrator::{Layers, PathSpectra};
use crate::math::Ray;
use crate::math::float::opacity_to_tau;
use crate::sampling::Stream;
use crate::spectral::SampledSpectrum;
use crate::world::LightSelection;

/// A segment inside the atmosphere, built once when the path reaches it.
pub struct Segment {
    pub ray: Ray,
    pub iv: AtmosphereInterval,
    /// Radius and direction cosine where the ray enters the interval.
    pub ra: f64,
    pub mua: f64,
    /// The whole interval's columns and optical depth per wavelength, where something needs
    /// them (see [`Segment::new`]).
    pub full: Option<Columns>,
    pub tau_full: Option<SampledSpectrum>,
}

impl Segment {
    /// The segment `iv` of `ray`, with its whole columns where `columns` (the path may fly on,
    /// NEE samples the whole segment, or the night sky glows along it).
    pub fn new(atm: &Atmosphere, ps: &PathSpectra, ray: Ray, iv: AtmosphereInterval, columns: bool) -> Self {
        let (r0, mu0) = ray.origin_radius_mu();
        let (ra, mua) = crate::math::ray::radius_mu(r0, mu0, iv.t0);
        let full = columns.then(|| atm.columns_r_mu(ra, mua, iv.t1 - iv.t0));
        let tau_full = full.as_ref().map(|f| Atmosphere::tau_from_columns(f, &ps.k));
        Segment {
            ray,
            iv,
            ra,
            mua,
            full,
            tau_full,
        }
    }

    /// The interval's length.
    #[inline]
    pub fn len(&self) -> f64 {
        self.iv.t1 - self.iv.t0
    }

    /// The path's own collision from `u_ff`: free flight with the hero's extinction or (share
    /// `a_d` where the guide's importance is given) a guided one. The columns must be there.
    pub fn collide(
        &self,
        atm: &Atmosphere,
        guide: &SegmentGuide,
        u_ff: f64,
        weights_h: &[f64; MAX_CONSTITUENTS],
    ) -> Flight {
        let full = self.full.as_ref().expect("computed whenever the path flies");
        let a_d = guide.a_d;
        if let Some(imp) = &guide.importance
            && u_ff < a_d
        {
            return guide.sample_collision(imp, self, atm, u_ff / a_d, weights_h);
        }
        let u = if a_d > 0.0 { (u_ff - a_d) / (1.0 - a_d) } else { u_ff };
        let tau_target = opacity_to_tau(u);
        Flight::from(atm.invert_in_segment(self.ra, self.mua, self.len(), full, tau_target, weights_h))
    }
}

/// How the path samples one segment: the guided collision's share, the survival probability
/// `q` past a collision, the direction mixture of a vertex on it, and its NEE's technique and
/// light selection (kept at a vertex for the light MIS of a later escape).
pub struct Plan<'m> {
    pub collision: &'m SegmentGuide,
    pub q: f64,
    pub mixture: &'m DirectionMixture<'m>,
    pub sampler: DistanceSamplerKind,
    pub fine: bool,
    pub selection: LightSelection,
}

/// Next-event estimation of a light along the segment, weighted by the light MIS against the
/// path's own collision, direction and escape (with probability `q` past the collision, where
/// the light MIS is on).
pub fn nee(tracer: &Tracer, seg: &Segment, plan: &Plan, draws: &Draws, path: &PathState, out: &mut Layers) {
    let Tracer {
        world, ps, settings, ..
    } = *tracer;
    let Some(n) = segment_nee(
        world,
        &plan.selection,
        plan.sampler,
        &seg.ray,
        seg.iv,
        ps,
        draws.omega_u,
        draws.u_nee,
        seg.full.as_ref(),
        plan.fine,
    ) else {
        return;
    };
    let competing = if settings.light_mis { plan.q } else { 0.0 };
    let shares = plan.mixture.shares(|| n.densities);
    let p_dir = plan.mixture.density(world, n.x, n.omega, shares, n.p_phase, n.sigma_s);
    let p_escape = plan.collision.escape_density(&n, p_dir, seg.tau_full);
    if let Some(c) = path.throughput.weigh(n.f, n.p_nee + p_escape * competing, settings.mis) {
        add(out, path.depth, c);
    }
}

/// The night sky's own light reaching the segment's start (the path so far has `depth − 1`
/// scattering events): emission along it from the uniform number `u`, and the background if
/// it leaves the atmosphere.
pub fn night_sky(tracer: &Tracer, seg: &Segment, path: &PathState, u: f64, out: &mut Layers) {
    let Tracer {
        world, ps, settings, ..
    } = *tracer;
    let full = seg.full.as_ref().expect("computed for the night sky's light");
    let c = night_light(&world.atmosphere, ps, &seg.ray, seg.iv, full, u);
    if !c.is_zero()
        && let Some(c) = path.throughput.weigh_alone(c, settings.mis)
    {
        add(out, path.depth - 1, c);
        if path.depth == 1 {
            out.emitted += c;
        }
    }
}

/// Where the path's own flight along a segment ends.
pub enum Flight {
    /// A collision at distance `s` from the interval's start, with the columns up to it.
    Collide(f64, Columns),
    /// Past the interval's end: on the ground or out to space.
    Pass,
    /// Nowhere to go: the path ends.
    Stop,
}

impl From<Option<(f64, Columns)>> for Flight {
    fn from(c: Option<(f64, Columns)>) -> Self {
        match c {
            Some((s, col)) => Flight::Collide(s, col),
            None => Flight::Pass,
        }
    }
}

/// The uniform numbers a segment draws at its start, in this order: the light direction and
/// the distance for NEE, then the free flight, the roulette and the scattered direction.
#[derive(Clone, Copy)]
pub struct Draws {
    pub omega_u: [f64; 2],
    pub u_nee: f64,
    pub u_ff: f64,
    pub u_rr: f64,
    pub u_dir: [f64; 2],
}

impl Draws {
    pub fn take(st: &mut Stream) -> Self {
        let (omega_u, u_nee) = (st.uniform2(), st.uniform());
        let (u_ff, u_rr, u_dir) = (st.uniform(), st.uniform(), st.uniform2());
        Draws {
            omega_u,
            u_nee,
            u_ff,
            u_rr,
            u_dir,
        }
    }
}
