//! A precomputed, spherically symmetric radiance guide for direction sampling at twilight.
//!
//! Under a distant star the atmosphere's singly scattered radiance is symmetric about the axis
//! through the planet's centre towards the star, so the radiance arriving at a point `x` from a
//! direction `ω` depends on four numbers only (Bruneton & Neyret 2008): the altitude, the
//! star's zenith angle at `x`, and `ω`'s zenith cosine `μ` and azimuth `φ` about the star's
//! azimuth (mirror-symmetric in `φ`). Before rendering, [`RadianceGuide::build`] fills, at each
//! node of an `(altitude, star angle)` grid, a piecewise-constant distribution over `(μ, φ)`
//! cells proportional to the single-scattered radiance `L₁(x, ω)` (stepped along the ray's lit
//! intervals, each step halved where the light or the density changes by more than e, the
//! star's transmittance from the atmosphere's column table; at a few wavelengths), times the
//! cell's solid angle.
//!
//! At a path vertex the guide draws a direction from the bilinear blend of the four nodes
//! around `x` (a node is chosen with its blending weight, then a cell, then a point uniform in
//! `μ` and `φ` inside it), and [`RadianceGuide::pdf`] returns the blend's density, so the
//! integrator can weight a guided direction by one-sample MIS with the phase function
//! (Herholz et al. 2019 use a guide this way). The guide shapes the sampling only: a wrong
//! table costs variance, never bias, as long as the phase function keeps a share of the
//! mixture. A node where nothing is lit holds the uniform distribution on the sphere.
//!
//! **Higher orders.** Deep in twilight most of the light reaching the shadowed air has been
//! scattered more than once (below a solar depression of about 10° the zenith sees none that
//! was scattered only once), so a table of `L₁` alone sends paths towards the lit shell when the
//! light they need comes from the glow of the sunlit air far towards the star. With `orders > 1`
//! the build adds `L₂, L₃, …` in the manner of Bruneton & Neyret's precomputation, on the same
//! grid: the scattering density `J_n(x, ω) = Σ_c (σ_s,c/σ_t) Σ_cells p_c(ω·ω') L_n(x, ω') ΔΩ'`
//! at every node (one phase matrix per phase function, shared by all nodes: the cells are laid
//! out alike in every node's frame), then `L_{n+1}(x, ω) = ∫ T J_n dτ` along each cell's centre
//! ray, in 16 steps whose lengths grow as the cube of their index, `J_n` looked up at each
//! step's middle (bilinear in the nodes, constant in the cell) and weighted by the step's
//! opacity, estimated from the densities at its ends. No ground reflection. It is a guide: its
//! errors cost variance, never bias.
//!
//! The azimuth is mirrored: `φ ∈ [0, π]` cells are drawn with either sign, each with
//! probability ½. The zenith cosine's cell edges are `μ = v|v|` for `v` uniform in `[−1, 1]`,
//! fine near the horizon where the lit shell is seen from below.

mod build;
mod cells;
mod grid;
mod importance;
mod lazy;
#[cfg(any(test, feature = "testing"))]
mod testing;
mod transport;

pub use build::DEFAULT_ORDERS;
pub use grid::GuideResolution;
pub use importance::{DISTANCE_BINS, SegmentImportance};
pub use lazy::LazyGuide;
#[cfg(any(test, feature = "testing"))]
pub use testing::Corruption;
pub use transport::{Lanes, single_scattered};

use crate::atmosphere::column_table::AltitudeGrid;
use crate::light::MAX_LIGHTS;
use crate::math::DVec3;
use crate::world::{LightSelection, World};
use cells::{Blended, CellDistribution, pick};
use std::f64::consts::PI;

/// Which of a light's direction distributions: the medium vertices' (every node) or the
/// ground bounce's (the lowest nodes).
#[derive(Clone, Copy, Debug)]
enum Directions {
    Medium,
    Ground,
}

/// One light's table (its axis is the light's centre direction).
#[derive(Clone, Debug)]
struct LightGuide {
    axis: DVec3,
    /// The light's irradiance over the lights' sum (means over the guide's wavelengths; 1 for
    /// one light): the tables are per unit irradiance, and this weighs them against each other.
    scale: f64,
    /// Per node `(altitude, star angle)`: directions in proportion to the table's radiance
    /// (`L Ω` per cell), for the medium's vertices.
    directions: CellDistribution,
    /// Per node and cell (flat, `node · cells + cell`): the scattering density per unit
    /// opacity `J̃(x, ω)` of the table's radiance — the light a collision there sends towards
    /// `−ω`, used to guide collision distances ([`RadianceGuide::segment_importance`]).
    density: Vec<f64>,
    /// Per star angle: the irradiance the table's radiance gives a horizontal surface at the
    /// lowest node (`∫_{μ>0} L μ dω`), for the light the ground sends back
    /// ([`RadianceGuide::ground_radiance`]).
    ground_irradiance: Vec<f64>,
    /// Per star angle, at the lowest node: directions in proportion to the light a horizontal
    /// surface receives (`L μ Ω` per cell of the upper hemisphere), for the ground's bounce
    /// ([`RadianceGuide::sample_ground`]).
    ground: CellDistribution,
}

/// The guide: one table per light, mixed by the lights' selection pmf.
#[derive(Clone, Debug)]
pub struct RadianceGuide {
    res: GuideResolution,
    ground_radius: f64,
    top_radius: f64,
    /// The altitude nodes' spacing, from the ground's surface to the top.
    heights: AltitudeGrid,
    lights: Vec<LightGuide>,
    /// Zenith-cosine cell edges (`cosines + 1`).
    mu_edges: Vec<f64>,
    /// The wavelengths the radiance was summed over.
    pub wavelengths_nm: [f64; 4],
    /// Scattering orders summed in the table (1: single scattering).
    pub orders: usize,
    /// Whether any cell of any node saw light.
    lit: bool,
}

impl PartialEq for RadianceGuide {
    /// Two guides are equal when they were built alike (tables are a function of the world
    /// and these).
    fn eq(&self, other: &Self) -> bool {
        self.res == other.res
            && self.wavelengths_nm == other.wavelengths_nm
            && self.orders == other.orders
            && self.ground_radius == other.ground_radius
            && self.top_radius == other.top_radius
            && self.lights.len() == other.lights.len()
            && self.lights.iter().zip(&other.lights).all(|(a, b)| a.axis == b.axis)
    }
}

impl RadianceGuide {
    /// Whether the table saw no light at all (every light below the planet's shadow for every
    /// node): the integrator then leaves the guide out.
    pub fn is_dark(&self) -> bool {
        !self.lit
    }

    /// The grid this guide was built on.
    pub fn resolution(&self) -> GuideResolution {
        self.res
    }

    /// Memory held by the tables (bytes).
    pub fn bytes(&self) -> usize {
        self.lights
            .iter()
            .map(|l| 8 * (l.directions.len() + l.density.len() + l.ground_irradiance.len() + l.ground.len()))
            .sum::<usize>()
            + 8 * self.mu_edges.len()
    }

    /// The guide's estimate of the radiance a Lambertian ground of albedo 1 sends up at `x` (on
    /// the ground): the lowest nodes' irradiance over π, linear in the star angle, the lights
    /// mixed by their pmf as in [`RadianceGuide::segment_importance`] (so the two compare).
    pub fn ground_radiance(&self, world: &World, x: DVec3) -> f64 {
        let up = x.normalize();
        let e: f64 = self
            .lights
            .iter()
            .enumerate()
            .map(|(li, lg)| {
                let (j0, w) = self.star_angle_cell(up, axis_of(world, li, lg));
                lg.scale * ((1.0 - w) * lg.ground_irradiance[j0] + w * lg.ground_irradiance[j0 + 1])
            })
            .sum();
        e / PI
    }

    /// Draws a direction at `x` from two uniform numbers (a light by `world`'s pmf, a node by
    /// its blending weight, a `μ` cell, a `φ` cell and sign, a point in the cell).
    pub fn sample(&self, world: &World, x: DVec3, u: [f64; 2]) -> DVec3 {
        let dir = self.sample_from(Directions::Medium, world, x, u);
        debug_assert!(dir.is_finite(), "non-finite guided direction at {x:?}");
        dir
    }

    /// The density (sr⁻¹) with which [`RadianceGuide::sample`] draws `dir` at `x`.
    pub fn pdf(&self, world: &World, x: DVec3, dir: DVec3) -> f64 {
        self.pdf_of(Directions::Medium, world, x, dir)
    }

    /// Draws the direction of a bounce off the ground at `x` (on the ground) from two uniform
    /// numbers, in proportion to the light the table gives a horizontal surface there from
    /// each cell (`L μ`; the lowest nodes, by the star angle's blending weight). Directions
    /// below the horizon have density 0.
    pub fn sample_ground(&self, world: &World, x: DVec3, u: [f64; 2]) -> DVec3 {
        let dir = self.sample_from(Directions::Ground, world, x, u);
        debug_assert!(dir.is_finite(), "non-finite guided bounce at {x:?}");
        dir
    }

    /// The density (sr⁻¹) with which [`RadianceGuide::sample_ground`] draws `dir` at `x`.
    pub fn pdf_ground(&self, world: &World, x: DVec3, dir: DVec3) -> f64 {
        self.pdf_of(Directions::Ground, world, x, dir)
    }

    /// The table's radiance arriving at `x` from `dir` (summed over the lanes; the lights
    /// weighed by their irradiance, as in [`RadianceGuide::ground_radiance`], so that the two
    /// add up; bilinear in the nodes, constant in the cell): the light a path heading along
    /// `dir` from `x` can expect to find, for Russian roulette.
    pub fn radiance(&self, world: &World, x: DVec3, dir: DVec3) -> f64 {
        self.lights
            .iter()
            .enumerate()
            .map(|(li, lg)| lg.scale * self.light_radiance(world, li, lg, x, dir))
            .sum()
    }

    /// One light's table's radiance at `x` from `dir`, per unit irradiance.
    fn light_radiance(&self, world: &World, li: usize, lg: &LightGuide, x: DVec3, dir: DVec3) -> f64 {
        let res = self.res;
        let (nodes, w, frame) = self.neighbours(x, axis_of(world, li, lg));
        let cell = self.cell_of(frame.to_local(dir));
        let d = &lg.directions;
        let omega = self.cell_solid_angle(cell / res.azimuths);
        let mut l = 0.0;
        for (&n, &wn) in nodes.iter().zip(&w) {
            if wn > 0.0 {
                l += wn * d.prob[n * res.cosines * res.azimuths + cell] * d.total[n] / omega;
            }
        }
        l
    }

    /// A light-selection pmf for next-event estimation along a segment that leaves `x`
    /// along `dir`: half in proportion to each light's share of the table's radiance from
    /// `dir` (the light the segment's in-scattering holds, all orders of the table), half the
    /// world's pmf (which knows the light that reaches the ground directly). The world's pmf
    /// where the table holds no light from `dir`. Under a star deep below the horizon with a
    /// Moon up, the world's pmf (single scattering at the zenith, and direct light) gives the
    /// star a few per cent although its multiply scattered light is most of the sky.
    pub fn nee_selection(&self, world: &World, x: DVec3, dir: DVec3) -> LightSelection {
        let n = self.lights.len();
        if n == 1 || n != world.lights().len() {
            return *world.light_selection();
        }
        let mut w = [0.0; MAX_LIGHTS];
        for (li, lg) in self.lights.iter().enumerate() {
            w[li] = lg.scale * self.light_radiance(world, li, lg, x, dir);
        }
        let sum: f64 = w[..n].iter().sum();
        if !(sum > 0.0 && sum.is_finite()) {
            return *world.light_selection();
        }
        let p: [f64; MAX_LIGHTS] = std::array::from_fn(|i| {
            if i < n {
                0.5 * w[i] / sum + 0.5 * world.light_pmf(i)
            } else {
                0.0
            }
        });
        LightSelection::from_weights(&p[..n])
    }

    /// One light's distribution of the kind `which` and the nodes around `x` that blend it
    /// (indices into it, weights, `x`'s local frame).
    #[inline]
    fn distribution<'a>(&self, which: Directions, lg: &'a LightGuide, x: DVec3, axis: DVec3) -> Blended<'a> {
        match which {
            Directions::Medium => (&lg.directions, self.neighbours(x, axis)),
            Directions::Ground => (&lg.ground, self.ground_neighbours(x, axis)),
        }
    }

    /// Each light's distribution of kind `which` with the nodes around `x` that blend it
    /// ([`Self::distribution`]), and its share of the directions there: its irradiance
    /// (`scale`) times its table's light at `x` (the blended nodes' totals: `∫ L dω`, or for the
    /// ground `∫ L μ dω`), over the lights' sum — so that the mixture of the lights'
    /// distributions follows their radiance together. The world's pmf where no light's table
    /// holds any; with one light, its share is 1.
    fn light_mixture<'a>(
        &'a self,
        which: Directions,
        world: &World,
        x: DVec3,
    ) -> ([Option<Blended<'a>>; MAX_LIGHTS], [f64; MAX_LIGHTS]) {
        let mut dists = [None; MAX_LIGHTS];
        let mut w = [0.0; MAX_LIGHTS];
        for (li, lg) in self.lights.iter().enumerate() {
            let (cells, (nodes, wn, frame)) = self.distribution(which, lg, x, axis_of(world, li, lg));
            if self.lights.len() > 1 {
                let t: f64 = nodes
                    .iter()
                    .zip(&wn)
                    .map(|(&n, &a)| if a > 0.0 { a * cells.total[n] } else { 0.0 })
                    .sum();
                w[li] = lg.scale * t;
            }
            dists[li] = Some((cells, (nodes, wn, frame)));
        }
        if self.lights.len() == 1 {
            w[0] = 1.0;
            return (dists, w);
        }
        let sum: f64 = w.iter().sum();
        let shares = if sum > 0.0 && sum.is_finite() {
            w.map(|x| x / sum)
        } else {
            std::array::from_fn(|i| if i < self.lights.len() { world.light_pmf(i) } else { 0.0 })
        };
        (dists, shares)
    }

    /// A direction from the distributions of kind `which` at `x`: a light by its share there
    /// ([`Self::light_mixture`]), a node by its blending weight, then a cell and a point in it.
    fn sample_from(&self, which: Directions, world: &World, x: DVec3, u: [f64; 2]) -> DVec3 {
        let (dists, shares) = self.light_mixture(which, world, x);
        // One light: `u` handed on as it is.
        let (li, u0) = if self.lights.len() == 1 {
            (0, u[0])
        } else {
            pick(&shares, u[0])
        };
        let (cells, (nodes, w, frame)) = dists[li].expect("a distribution for every light");
        let (n, u0) = pick(&w, u0);
        self.sample_cells(cells, nodes[n], &frame, [u0, u[1]])
    }

    /// The density (sr⁻¹) with which [`RadianceGuide::sample_from`] draws `dir` at `x`.
    fn pdf_of(&self, which: Directions, world: &World, x: DVec3, dir: DVec3) -> f64 {
        let (dists, shares) = self.light_mixture(which, world, x);
        let mut p = 0.0;
        for (dist, &share) in dists.iter().zip(&shares) {
            if let Some((cells, (nodes, w, frame))) = dist
                && share > 0.0
            {
                p += share * self.cells_pdf(cells, nodes, w, frame, dir);
            }
        }
        p
    }
}

/// The axis light `li`'s table is read about: the light's direction in `world` (the table
/// depends on the star only through it, so a guide reused after the star moved — a sweep —
/// follows it), or the direction it was built for if `world` has no such light.
#[inline]
fn axis_of(world: &World, li: usize, lg: &LightGuide) -> DVec3 {
    world.lights().get(li).map_or(lg.axis, |l| l.direction())
}

#[cfg(test)]
mod tests;
