//! The radiance guide's part in the path tracer, as one hook object: [`PathGuide`].
//!
//! The driver holds a [`Guide`], an `Option<PathGuide>` (`None` is the baseline: a scene
//! without the guide, or a guide whose table saw no light anywhere), and asks it what the
//! guide changes: the light ahead of a segment (for roulette and splitting), the survival
//! probability, splitting, the direction mixture's guided share, the NEE distance sampler and
//! light selection, and the guided collision's share, sampling and density along a segment
//! ([`SegmentGuide`]). Each hook gives the baseline's answer for `None`.

use super::segment::{Flight, Segment};
use super::state::{Branches, PathState, Throughput};
use crate::atmosphere::MAX_CONSTITUENTS;
use crate::distance::DistanceSamplerKind;
use crate::guide::{RadianceGuide, SegmentImportance};
use crate::integrator::mixture::{BroadAir, DirectionMixture};
use crate::integrator::nee::NeeSample;
use crate::integrator::{Guided, MultipleScattering, PathSpectra, StarLobe};
use crate::math::float::{opacity, opacity_to_tau};
use crate::spectral::SampledSpectrum;
use crate::world::{LightSelection, World};

/// Russian roulette's lowest survival probability on guided paths: a path's throughput says
/// little of what it will find (a guided direction towards the lit shell has a small `f/p`
/// and a bright future), so survival is never below it.
pub const RR_FLOOR_GUIDED: f64 = 0.2;
/// The same floor with the guide's roulette ([`Guided::roulette`], where its estimate of
/// the pixel is positive), which keeps a path that heads for bright light whatever its
/// throughput.
pub const RR_FLOOR_ROULETTE: f64 = 0.1;

/// Splitting by the guide ([`Guided::split`]): a path splits where its throughput times
/// the guide's light ahead is at least `SPLIT_AT` times the guide's estimate of the pixel, into
/// `⌊s/(SPLIT_AT/2)⌋` branches (each then carries about `SPLIT_AT/2` times the pixel's light,
/// below `SPLIT_AT`, so that a branch does not split again where it starts), as many as the
/// camera path's budget has left.
pub const SPLIT_AT: f64 = 4.0;

/// The guide's state for one camera path.
pub struct PathGuide<'a> {
    table: &'a RadianceGuide,
    settings: &'a Guided,
    /// The guide's share where the phase function is broad, and each constituent's part in it.
    broad: BroadAir,
    /// Segments `1..=product_depth` (the camera ray and those after guided vertices) use the
    /// product sampler for NEE.
    product_depth: u32,
    /// The guide's estimate of the pixel, set on the camera ray's segment where wanted.
    pixel: Option<f64>,
}

impl<'a> PathGuide<'a> {
    /// The guide of `settings` for a path with spectra `ps`; `None` without one, or where its
    /// table saw no light anywhere (a night without a lit Moon): it then has nothing to say.
    pub fn for_path(world: &'a World, settings: &'a MultipleScattering, ps: &PathSpectra) -> Option<Self> {
        let g = settings.guide.as_ref()?;
        let table = g.table.get(world);
        if table.is_dark() {
            return None;
        }
        let product_depth = if g.product_nee && settings.sampler == DistanceSamplerKind::ShadowAware {
            g.max_depth + 1
        } else {
            0
        };
        Some(PathGuide {
            table,
            settings: g,
            broad: BroadAir::new(&world.atmosphere, &ps.k, g.fraction_broad),
            product_depth,
            pixel: None,
        })
    }

    /// The guided collision's share on segment `d` (0 beyond the guided vertices).
    fn distance_share(&self, d: u32) -> f64 {
        if d <= self.settings.max_depth {
            self.settings.distance_fraction
        } else {
            0.0
        }
    }
}

/// The guide's light ahead along a segment `L̃` and its estimate of the pixel `Ĩ > 0`.
pub type LightAhead = Option<(f64, f64)>;

/// What the guide changes in the path tracer: a guide for the path, or none (`None` answers
/// as the baseline does).
pub struct Guide<'a>(pub Option<PathGuide<'a>>);

impl<'a> Guide<'a> {
    /// How many extra branches splitting may make for the camera path.
    pub(super) fn split_budget(&self) -> u32 {
        self.0.as_ref().map_or(0, |g| g.settings.split)
    }

    /// The direction mixture at a vertex on segment `depth` (the guide takes part at its
    /// first `max_depth` vertices only).
    pub(super) fn mixture(&self, depth: u32, lobe: Option<StarLobe>) -> DirectionMixture<'a> {
        DirectionMixture {
            lobe,
            guide: match &self.0 {
                Some(g) if depth <= g.settings.max_depth => Some((g.table, g.settings.fraction)),
                _ => None,
            },
            broad: self.0.as_ref().map(|g| g.broad),
        }
    }

    /// The NEE distance sampler on segment `depth`.
    pub(super) fn nee_sampler(&self, depth: u32, sampler: DistanceSamplerKind) -> DistanceSamplerKind {
        match &self.0 {
            Some(g) if depth <= g.product_depth => DistanceSamplerKind::ShadowAwareProduct,
            _ => sampler,
        }
    }

    /// The light ahead along this segment, for the guide's roulette (from the third vertex;
    /// none on the last segment, where the path stops anyway) and its splitting (from the
    /// second), where the estimate of the pixel is positive.
    pub(super) fn light_ahead(&self, world: &World, path: &PathState, max_depth: u32, splits_left: u32) -> LightAhead {
        let g = self.0.as_ref()?;
        let depth = path.depth;
        let wanted = (g.settings.roulette && depth >= 3 && depth < max_depth) || (splits_left > 0 && depth >= 2);
        match g.pixel {
            Some(i) if i > 0.0 && wanted => Some((g.table.radiance(world, path.ray.origin, path.ray.dir), i)),
            _ => None,
        }
    }

    /// Splitting: where the throughput times the light ahead is at least [`SPLIT_AT`] times the
    /// pixel's, `n` branches of `1/n` of the throughput each (this one and `n − 1` waiting),
    /// within the camera path's budget.
    pub(super) fn split(&self, ahead: LightAhead, path: &mut PathState, branches: &mut Branches) {
        if path.depth >= 2
            && branches.left > 0
            && let Some((l, i)) = ahead
        {
            let s = path.throughput.scale() * l / i;
            if s >= SPLIT_AT {
                // ⌊s/2⌋ ≥ 2 (s may be infinite: the cast saturates), within the budget.
                let n = ((s / (0.5 * SPLIT_AT)) as u32).min(branches.left.saturating_add(1));
                path.throughput.divide(n as f64);
                for _ in 1..n {
                    branches.waiting.push(*path);
                }
                branches.left -= n - 1;
            }
        }
    }

    /// The probability that the path continues past a collision on segment `depth`: 1 before
    /// the third vertex, 0 on the last segment, else Russian roulette on the throughput (with
    /// the guide: a floor, and with its roulette at least the light it expects ahead relative
    /// to the pixel's).
    pub(super) fn survival(&self, depth: u32, max_depth: u32, throughput: &Throughput, ahead: LightAhead) -> f64 {
        if depth == max_depth {
            return 0.0;
        }
        if depth < 3 {
            return 1.0;
        }
        let thr = throughput.scale();
        let (ahead, floor) = match (&self.0, ahead) {
            (Some(g), Some((l, i))) if g.settings.roulette => (thr * l / i, RR_FLOOR_ROULETTE),
            (Some(_), _) => (0.0, RR_FLOOR_GUIDED),
            (None, _) => (0.0, 0.0),
        };
        thr.max(ahead).max(floor).min(1.0)
    }

    /// The guided collision on this segment (`fly`: the path draws a collision at all), and
    /// the ground's light beyond it.
    pub(super) fn collision_share(
        &self,
        world: &World,
        ps: &PathSpectra,
        seg: &Segment,
        depth: u32,
        fly: bool,
        splits_left: u32,
    ) -> SegmentGuide {
        let Some(g) = &self.0 else {
            return SegmentGuide::none();
        };
        // A guided collision (share a_d, forced inside the segment) or free flight (1 − a_d,
        // which may also pass the segment): the collision density is
        // `a_d p_g(t) + (1 − a_d) p_ff(t)`, the pass probability `(1 − a_d) T`.
        let (a_d, a_next) = (g.distance_share(depth), g.distance_share(depth + 1));
        // The collision importance only where the path can fly (otherwise no collision is drawn
        // and the NEE's competing strategy has no share).
        let importance = (a_d > 0.0 && fly).then(|| g.table.segment_importance(world, &ps.k, &seg.ray, seg.iv));
        // On a segment that ends on the ground the guided share gives way to the light from
        // beyond it: `a_d I / (I + T L_ground)`, with the guide's in-scattering `I` along the
        // segment and its estimate of the ground's radiance (both lane means, so the share is
        // the same whichever wavelength leads the path). In front of a sky-lit ground (dusk
        // views of the ground) collisions in the air would take most samples for little light.
        // The ground's light `T a L_g` also enters the guide's estimate of the pixel.
        let pixel_wanted = depth == 1 && (g.settings.roulette || splits_left > 0);
        let albedo = world.ground.albedo();
        let ground = seg.iv.hits_ground && albedo > 0.0;
        let beyond = if ground && (importance.is_some() || pixel_wanted) {
            let tr = seg.tau_full.map_or(1.0, |tau| (-tau.mean()).exp());
            tr * albedo * g.table.ground_radiance(world, seg.ray.at(seg.iv.t1))
        } else {
            0.0
        };
        let a_d = match &importance {
            Some(imp) if ground => {
                let inside = imp.total();
                if inside + beyond > 0.0 {
                    a_d * inside / (inside + beyond)
                } else {
                    a_d
                }
            }
            _ => a_d,
        };
        SegmentGuide {
            importance,
            a_d,
            a_next,
            beyond,
            pixel_wanted,
        }
    }

    /// The guide's estimate of the pixel, taken on the camera ray where its roulette or its
    /// splitting wants it.
    pub(super) fn estimate_pixel(&mut self, world: &World, seg: &Segment, sg: &SegmentGuide) {
        // The guide's in-scattering integrated along the camera ray where the collision
        // importance has it (`∫ σ_t T J dt`), else one lookup where the ray enters the air (a
        // camera in orbit sits above the table's nodes); plus the ground's light where the ray
        // ends on it. The lookup averages a cell of directions, which for a ray grazing the limb
        // from orbit is far from the ray's own light.
        if let Some(g) = &mut self.0
            && sg.pixel_wanted
        {
            let along = match &sg.importance {
                Some(imp) => imp.total(),
                None => g.table.radiance(world, seg.ray.at(seg.iv.t0), seg.ray.dir),
            };
            g.pixel = Some(along + sg.beyond);
        }
    }

    /// The light selection of this segment's NEE.
    pub(super) fn nee_selection(&self, world: &World, seg: &Segment) -> LightSelection {
        match &self.0 {
            Some(g) if world.lights().len() > 1 => g.table.nee_selection(world, seg.ray.at(seg.iv.t0), seg.ray.dir),
            _ => *world.light_selection(),
        }
    }
}

/// The guided collision on one segment: the guide's importance along it (where the path may
/// fly and the guide takes a share), the share `a_d` of collisions drawn from it and the share
/// `a_next` on the next segment.
pub struct SegmentGuide {
    pub importance: Option<SegmentImportance>,
    pub a_d: f64,
    pub a_next: f64,
    /// The ground's light `T a L_g` beyond the segment (0 where not needed).
    beyond: f64,
    pixel_wanted: bool,
}

impl SegmentGuide {
    /// Free flight alone.
    pub fn none() -> Self {
        SegmentGuide {
            importance: None,
            a_d: 0.0,
            a_next: 0.0,
            beyond: 0.0,
            pixel_wanted: false,
        }
    }

    /// The probability of passing the segment, over `T`.
    #[inline]
    pub fn pass(&self) -> f64 {
        1.0 - self.a_d
    }

    /// A guided collision from the importance `imp` and the uniform number `u`, or where it
    /// has nothing to guide by a free flight forced inside the segment.
    pub fn sample_collision(
        &self,
        imp: &SegmentImportance,
        seg: &Segment,
        atm: &crate::atmosphere::Atmosphere,
        u: f64,
        weights_h: &[f64; MAX_CONSTITUENTS],
    ) -> Flight {
        let full = seg.full.as_ref().expect("computed whenever the path flies");
        if imp.total() > 0.0 {
            let t = imp.sample(u).expect("an importance with mass");
            let s = (t - seg.iv.t0).clamp(0.0, seg.len());
            return Flight::Collide(s, atm.columns_r_mu(seg.ra, seg.mua, s));
        }
        let tau_full = seg.tau_full.expect("computed with the columns");
        let o = opacity(tau_full[0]);
        if !(o > 0.0) {
            return Flight::Stop;
        }
        let tau_target = opacity_to_tau(u * o);
        Flight::from(atm.invert_in_segment(seg.ra, seg.mua, seg.len(), full, tau_target, weights_h))
    }

    /// The collision density at `t` per wavelength as hero, from the free flight's `p_ff`:
    /// `(1 − a_d) p_ff + a_d p_g`.
    #[inline]
    pub fn collision_density(&self, t: f64, p_ff: SampledSpectrum, tau_full: SampledSpectrum) -> SampledSpectrum {
        match &self.importance {
            Some(imp) => {
                let pg = guided_density(imp, t, p_ff, tau_full, 1.0);
                SampledSpectrum::from_fn(|k| (1.0 - self.a_d) * p_ff[k] + self.a_d * pg[k])
            }
            None => p_ff,
        }
    }

    /// The competing strategy's density (times Ω) of NEE sample `n` under the light MIS: a
    /// collision (guided or free flight) at its distance, a direction drawn with density
    /// `p_dir` and an escape past the next segment's guided share, `Ω (a_d p_g + (1 − a_d) p_ff)
    /// p_dir (1 − a_next) T★` (without the columns the path cannot fly, and the competing
    /// strategy has no share).
    pub fn escape_density(
        &self,
        n: &NeeSample,
        p_dir: SampledSpectrum,
        tau_full: Option<SampledSpectrum>,
    ) -> SampledSpectrum {
        let (a_d, a_next) = (self.a_d, self.a_next);
        match &self.importance {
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
        }
    }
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
