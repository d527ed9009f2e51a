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

use crate::atmosphere::{Coefficients, MAX_CONSTITUENTS};
use crate::distance::shadow::lit_intervals;
use crate::light::MAX_LIGHTS;
use crate::math::float::opacity;
use crate::math::frame::Frame;
use crate::math::{DVec3, Ray};
use crate::spectral::{SampledSpectrum, SampledWavelengths};
use crate::world::{LightSelection, World};
use rayon::prelude::*;
use std::f64::consts::PI;

/// The guide's grid: nodes in altitude and star angle, cells in `μ` and `φ`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GuideResolution {
    /// Altitude nodes from the ground to the top of the atmosphere (≥ 2).
    pub altitudes: usize,
    /// Star-angle nodes from 0 (star at the zenith) to π (at the nadir) (≥ 2).
    pub star_angles: usize,
    /// Cells in the zenith cosine (≥ 2, even).
    pub cosines: usize,
    /// Cells in the azimuth over `[0, π]` (≥ 1).
    pub azimuths: usize,
}

impl Default for GuideResolution {
    fn default() -> Self {
        GuideResolution {
            altitudes: 16,
            star_angles: 48,
            cosines: 32,
            azimuths: 12,
        }
    }
}

/// Steps per lit interval in the build's single scattering ([`single_scattered`]).
const SINGLE_STEPS: usize = 12;
/// A step of [`single_scattered`] thinner than this (hero opacity) is not halved for its
/// density.
const SPLIT_OPACITY: f64 = 1e-3;
/// How deep the halving of one step of [`single_scattered`] may go (up to 2⁴ pieces).
const SPLIT_DEPTH: u32 = 4;
/// Bins of a segment's collision-importance table ([`RadianceGuide::segment_importance`]).
pub const DISTANCE_BINS: usize = 16;
/// Steps along a cell's ray in the higher orders' transport.
const TRANSPORT_STEPS: usize = 16;
/// Scattering orders in a guide's table unless told otherwise.
pub const DEFAULT_ORDERS: usize = 3;
/// Altitude scale of the node spacing (m): nodes are uniform in `ln(1 + h/H₀)`.
const ALTITUDE_SCALE: f64 = 2000.0;

/// Per node, a distribution over the cells of a node's sphere of directions (`cosines ×
/// azimuths`, row-major in `μ`), drawn by a marginal CDF over the `μ` rows and a conditional
/// one over the `φ` columns of the chosen row.
#[derive(Clone, Debug, Default)]
struct CellDistribution {
    /// Per node: the cells' probabilities.
    prob: Vec<f64>,
    /// Per node: the marginal CDF over `μ` cells (`cosines + 1` entries).
    cdf_mu: Vec<f64>,
    /// Per node and `μ` cell: the conditional CDF over `φ` cells (`azimuths + 1` entries).
    cdf_phi: Vec<f64>,
    /// Per node: the sum of the cells' weights the probabilities were normalised by (0 for a
    /// node that saw no light).
    total: Vec<f64>,
}

impl CellDistribution {
    /// Entries held (for the memory figure).
    fn len(&self) -> usize {
        self.prob.len() + self.cdf_mu.len() + self.cdf_phi.len() + self.total.len()
    }
}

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
    log_span: f64,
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

/// A guide built when a path first needs it (so that loading, validating and re-serialising a
/// scene costs no build): what to build, and the table once built. Threads that ask while it is
/// being built wait for it.
#[derive(Debug)]
pub struct LazyGuide {
    pub resolution: GuideResolution,
    pub wavelengths_nm: [f64; 4],
    pub orders: usize,
    /// What the table depends on in the world it will be built for (the planet, the
    /// atmosphere, the lights but for the star's direction, the night sky): a guide is shared
    /// only between scenes with the same key (empty for a substituted table).
    pub world_key: String,
    cell: std::sync::OnceLock<RadianceGuide>,
}

impl LazyGuide {
    /// A guide to build on first use.
    pub fn new(resolution: GuideResolution, wavelengths_nm: [f64; 4], orders: usize, world_key: String) -> Self {
        LazyGuide {
            resolution,
            wavelengths_nm,
            orders,
            world_key,
            cell: std::sync::OnceLock::new(),
        }
    }

    /// An already built table (for tests that substitute one).
    pub fn built(table: RadianceGuide) -> Self {
        let g = LazyGuide::new(table.resolution(), table.wavelengths_nm, table.orders, String::new());
        g.cell.set(table).expect("a fresh cell");
        g
    }

    /// The table, built for `world` on the first call.
    #[inline]
    pub fn get(&self, world: &World) -> &RadianceGuide {
        self.cell
            .get_or_init(|| RadianceGuide::build_orders(world, self.wavelengths_nm, self.resolution, self.orders))
    }

    /// Whether the table has been built.
    pub fn is_built(&self) -> bool {
        self.cell.get().is_some()
    }
}

impl PartialEq for LazyGuide {
    /// Equal when they would be built alike (for the same world).
    fn eq(&self, other: &Self) -> bool {
        self.resolution == other.resolution
            && self.wavelengths_nm == other.wavelengths_nm
            && self.orders == other.orders
            && self.world_key == other.world_key
    }
}

/// A deliberate corruption of a guide's tables (directions and collision importance), for
/// tests: the mean must not move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Corruption {
    /// The cells' probabilities reversed in `μ` (light expected from below the horizon).
    FlipCosine,
    /// Half of the cells (those with `φ` beyond π/2) set to zero, the rest renormalised.
    ZeroHalf,
}

impl RadianceGuide {
    /// Builds the guide for `world`'s lights with [`DEFAULT_ORDERS`] scattering orders.
    pub fn build(world: &World, wavelengths_nm: [f64; 4], res: GuideResolution) -> RadianceGuide {
        Self::build_orders(world, wavelengths_nm, res, DEFAULT_ORDERS)
    }

    /// Builds the guide for `world`'s lights, summing the radiance of scattering orders
    /// `1..=orders` over `wavelengths_nm` (four lanes, as one path's spectrum). Parallel over
    /// the nodes.
    pub fn build_orders(world: &World, wavelengths_nm: [f64; 4], res: GuideResolution, orders: usize) -> RadianceGuide {
        assert!(orders >= 1, "a guide needs at least one scattering order");
        assert!(
            res.altitudes >= 2
                && res.star_angles >= 2
                && res.cosines >= 2
                && res.cosines.is_multiple_of(2)
                && res.azimuths >= 1,
            "bad guide resolution {res:?}"
        );
        let atm = &world.atmosphere;
        let ground_radius = world.ground.surface_radius();
        let top_radius = atm.top_radius;
        let log_span = ((top_radius - ground_radius) / ALTITUDE_SCALE).ln_1p();
        let mu_edges: Vec<f64> = (0..=res.cosines)
            .map(|j| {
                let v = 2.0 * j as f64 / res.cosines as f64 - 1.0;
                (v * v.abs()).clamp(-1.0, 1.0)
            })
            .collect();
        let ps = Lanes::at(world, wavelengths_nm);
        let mut guide = RadianceGuide {
            res,
            ground_radius,
            top_radius,
            log_span,
            lights: Vec::new(),
            mu_edges,
            wavelengths_nm,
            orders,
            lit: false,
        };
        let phase = guide.phase_matrices(world, wavelengths_nm);
        let irradiance: Vec<f64> = world
            .lights()
            .iter()
            .map(|l| wavelengths_nm.iter().map(|&w| l.irradiance(w)).sum::<f64>() / 4.0)
            .collect();
        let irradiance_sum: f64 = irradiance.iter().sum();
        let mut lit = false;
        for (li, light) in world.lights().iter().enumerate() {
            let scale = if irradiance_sum > 0.0 && irradiance_sum.is_finite() {
                irradiance[li] / irradiance_sum
            } else {
                1.0 / irradiance.len() as f64
            };
            let axis = light.direction();
            let nodes: Vec<(usize, usize)> = (0..res.altitudes)
                .flat_map(|i| (0..res.star_angles).map(move |j| (i, j)))
                .collect();
            let mut tables: Vec<Vec<f64>> = nodes
                .par_iter()
                .map(|&(i, j)| guide.node_radiance(world, &ps, axis, i, j))
                .collect();
            let density_of = |l: &[Vec<f64>]| -> Vec<f64> {
                let d: Vec<Vec<f64>> = nodes
                    .par_iter()
                    .zip(l)
                    .map(|(&(i, _), l)| guide.scattering_density(world, &ps, &phase, i, l))
                    .collect();
                d.concat()
            };
            let mut last = tables.clone();
            for _ in 1..orders {
                let density = density_of(&last);
                last = nodes
                    .par_iter()
                    .map(|&(i, j)| guide.node_transport(world, &ps, axis, i, j, &density))
                    .collect();
                for (t, l) in tables.iter_mut().zip(&last) {
                    for (a, b) in t.iter_mut().zip(l) {
                        *a += b;
                    }
                }
            }
            lit |= tables.iter().any(|t| t.iter().any(|&v| v > 0.0));
            // The lowest nodes (altitude index 0) come first.
            let ground_irradiance = tables[..res.star_angles]
                .iter()
                .map(|l| guide.irradiance_up(l))
                .collect();
            let mut lg = LightGuide {
                axis,
                scale,
                ground_irradiance,
                density: density_of(&tables),
                directions: CellDistribution::default(),
                ground: CellDistribution::default(),
            };
            for radiance in &tables[..res.star_angles] {
                guide.push_node(&mut lg.ground, guide.cell_weights(radiance, true), true);
            }
            for radiance in &tables {
                guide.push_node(&mut lg.directions, guide.cell_weights(radiance, false), false);
            }
            guide.lights.push(lg);
        }
        guide.lit = lit;
        guide
    }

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

    /// The same guide with its tables corrupted (for tests of unbiasedness).
    pub fn corrupted(&self, how: Corruption) -> RadianceGuide {
        let res = self.res;
        let cells = res.cosines * res.azimuths;
        let mut out = RadianceGuide {
            lights: Vec::new(),
            ..self.clone()
        };
        for l in &self.lights {
            // The ground's irradiance: reversed in star angle (light expected where the ground
            // is dark), or its farther half zeroed.
            let mut ground_irradiance = l.ground_irradiance.clone();
            match how {
                Corruption::FlipCosine => ground_irradiance.reverse(),
                Corruption::ZeroHalf => {
                    let n = ground_irradiance.len();
                    ground_irradiance[n / 2..].fill(0.0);
                }
            }
            let mut lg = LightGuide {
                axis: l.axis,
                scale: l.scale,
                ground_irradiance,
                density: l.density.clone(),
                directions: CellDistribution::default(),
                ground: CellDistribution::default(),
            };
            let mut density = l.density.clone();
            for node in density.chunks_mut(cells) {
                corrupt(node, how, res);
            }
            lg.density = density;
            // The cells' probabilities are their weights up to a factor, which push_node
            // divides out; their totals become 1, so the corrupted guide's radiance (its
            // roulette's scale) is as wrong as its shapes.
            for (from, to, upward) in [
                (&l.directions, &mut lg.directions, false),
                (&l.ground, &mut lg.ground, true),
            ] {
                for node in from.prob.chunks(cells) {
                    let mut w: Vec<f64> = node.to_vec();
                    corrupt(&mut w, how, res);
                    out.push_node(to, w, upward);
                }
            }
            out.lights.push(lg);
        }
        out
    }

    /// Solid angle of a cell in row `j` (`Δμ · Δφ`, both mirror halves).
    #[inline]
    fn cell_solid_angle(&self, j: usize) -> f64 {
        (self.mu_edges[j + 1] - self.mu_edges[j]) * 2.0 * PI / self.res.azimuths as f64
    }

    /// Altitude of node `i` (m above the ground's surface, [`crate::ground::Ground::surface_radius`]).
    #[inline]
    fn node_altitude(&self, i: usize) -> f64 {
        let u = i as f64 / (self.res.altitudes - 1) as f64;
        ALTITUDE_SCALE * (u * self.log_span).exp_m1()
    }

    /// Position and local frame of node `(i, j)` for a light along `axis`: `z` up, `x`
    /// towards the star's azimuth.
    fn node_frame(&self, axis: DVec3, i: usize, j: usize) -> (DVec3, Frame) {
        let theta = PI * j as f64 / (self.res.star_angles - 1) as f64;
        let perp = Frame::from_z(axis).x;
        let up = (axis * theta.cos() + perp * theta.sin()).normalize();
        // Keep the node strictly inside the shell.
        let h = self
            .node_altitude(i)
            .clamp(1.0, self.top_radius - self.ground_radius - 1.0);
        (up * (self.ground_radius + h), local_frame(up, axis))
    }

    /// The single-scattered radiance (summed over the lanes) of every cell centre of node
    /// `(i, j)`, row-major in `μ`.
    fn node_radiance(&self, world: &World, ps: &Lanes, axis: DVec3, i: usize, j: usize) -> Vec<f64> {
        let (x, frame) = self.node_frame(axis, i, j);
        let res = self.res;
        (0..res.cosines * res.azimuths)
            .map(|c| {
                let dir = frame.to_world(self.cell_direction(c, 1.0)).normalize();
                single_scattered(world, ps, &Ray::new(x, dir), axis)
            })
            .collect()
    }

    /// The direction of cell `c`'s centre in a node's local frame, with the azimuth's sign.
    #[inline]
    fn cell_direction(&self, c: usize, sign: f64) -> DVec3 {
        let (a, k) = (c / self.res.azimuths, c % self.res.azimuths);
        let mu = 0.5 * (self.mu_edges[a] + self.mu_edges[a + 1]);
        let phi = sign * PI * (k as f64 + 0.5) / self.res.azimuths as f64;
        let s = (1.0 - mu * mu).max(0.0).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), mu)
    }

    /// Per constituent, the matrix `P[out·cells + in] = Σ_± p(ω_out·ω_in,±) ΔΩ_in/2` over the
    /// two mirror halves of cell `in`, at the lanes' mean wavelength; constituents with the
    /// same phase function (the air's layers) share one, so the scattering density takes one
    /// product per phase function rather than per constituent.
    fn phase_matrices(&self, world: &World, wavelengths_nm: [f64; 4]) -> PhaseMatrices {
        let cells = self.res.cosines * self.res.azimuths;
        let lambda = wavelengths_nm.iter().sum::<f64>() / 4.0;
        let dirs: Vec<(DVec3, DVec3)> = (0..cells)
            .map(|c| (self.cell_direction(c, 1.0), self.cell_direction(c, -1.0)))
            .collect();
        let mut out = PhaseMatrices {
            unique: Vec::new(),
            of: Vec::new(),
        };
        let mut seen: Vec<crate::phase::PhaseFunction> = Vec::new();
        for con in &world.atmosphere.constituents {
            if let Some(u) = seen.iter().position(|p| *p == con.phase) {
                out.of.push(u);
                continue;
            }
            let mut m = vec![0.0; cells * cells];
            for (o, (d_out, _)) in dirs.iter().enumerate() {
                for (i, (plus, minus)) in dirs.iter().enumerate() {
                    let half = 0.5 * self.cell_solid_angle(i / self.res.azimuths);
                    let p = con.phase.eval_at(d_out.dot(*plus).clamp(-1.0, 1.0), lambda)
                        + con.phase.eval_at(d_out.dot(*minus).clamp(-1.0, 1.0), lambda);
                    m[o * cells + i] = p * half;
                }
            }
            out.of.push(out.unique.len());
            out.unique.push(m);
            seen.push(con.phase);
        }
        out
    }

    /// The scattering density per unit opacity `Σ_c (σ_s,c/σ_t) ∫ p_c L dω'` of every cell at
    /// a node of altitude index `i`, from the node's cell radiances `l` (lanes' means).
    fn scattering_density(&self, world: &World, ps: &Lanes, phase: &PhaseMatrices, i: usize, l: &[f64]) -> Vec<f64> {
        let atm = &world.atmosphere;
        let cells = l.len();
        let d = atm.densities(self.ground_radius + self.node_altitude(i).max(1.0));
        let n = ps.k.count;
        let sigma_t: f64 = (0..n).map(|c| ps.k.sigma_t[c].mean() * d[c]).sum();
        let mut out = vec![0.0; cells];
        if !(sigma_t > 0.0) {
            return out;
        }
        let mut w = vec![0.0; phase.unique.len()];
        for c in 0..n {
            let x = ps.k.sigma_s[c].mean() * d[c] / sigma_t;
            if x > 0.0 {
                w[phase.of[c]] += x;
            }
        }
        for (m, &w) in phase.unique.iter().zip(&w) {
            if !(w > 0.0) {
                continue;
            }
            for (o, x) in out.iter_mut().enumerate() {
                let row = &m[o * cells..(o + 1) * cells];
                *x += w * row.iter().zip(l).map(|(p, v)| p * v).sum::<f64>();
            }
        }
        out
    }

    /// The radiance of the next order at every cell centre of node `(i, j)`:
    /// `∫ T J dτ` along the cell's ray through the table of scattering densities `density`.
    fn node_transport(&self, world: &World, ps: &Lanes, axis: DVec3, i: usize, j: usize, density: &[f64]) -> Vec<f64> {
        let atm = &world.atmosphere;
        let (x, frame) = self.node_frame(axis, i, j);
        let cells = self.res.cosines * self.res.azimuths;
        let mean_k: [f64; MAX_CONSTITUENTS] =
            std::array::from_fn(|c| if c < ps.k.count { ps.k.sigma_t[c].mean() } else { 0.0 });
        (0..cells)
            .map(|c| {
                let dir = frame.to_world(self.cell_direction(c, 1.0)).normalize();
                let ray = Ray::new(x, dir);
                let Some(iv) = world.interval(&ray) else {
                    return 0.0;
                };
                let len = iv.t1 - iv.t0;
                let (mut tau, mut acc) = (0.0f64, 0.0);
                let mut ta = iv.t0;
                let (r0, mu0) = ray.origin_radius_mu();
                let mut da = atm.densities(crate::math::ray::radius_mu(r0, mu0, ta).0);
                for step in 1..=TRANSPORT_STEPS {
                    let f = step as f64 / TRANSPORT_STEPS as f64;
                    let tb = iv.t0 + len * f * f * f;
                    let db = atm.densities(crate::math::ray::radius_mu(r0, mu0, tb).0);
                    let dtau = approx_tau(atm, &ray, (ta, tb), (&da, &db), &mean_k, true);
                    da = db;
                    if dtau > 0.0 {
                        let y = ray.at(0.5 * (ta + tb));
                        let jv = self.lookup(density, y, axis, dir);
                        acc += jv * (-tau).exp() * -(-dtau).exp_m1();
                    }
                    tau += dtau;
                    ta = tb;
                    if tau > 50.0 {
                        break;
                    }
                }
                acc
            })
            .collect()
    }

    /// A per-node, per-cell table's value at `x` towards `dir`: bilinear in the nodes, constant
    /// in the cell.
    fn lookup(&self, table: &[f64], x: DVec3, axis: DVec3, dir: DVec3) -> f64 {
        let (nodes, w, frame) = self.neighbours(x, axis);
        let cell = self.cell_of(frame.to_local(dir));
        let cells = self.res.cosines * self.res.azimuths;
        nodes
            .iter()
            .zip(&w)
            .map(|(&n, &wn)| if wn > 0.0 { wn * table[n * cells + cell] } else { 0.0 })
            .sum()
    }

    /// The guide's estimate of where along segment `iv` of `ray` collisions send light back
    /// along the ray: `σ_t T(t0, t) J̃(x(t), ray.dir)` (lanes' means; the lights mixed by their
    /// pmf) at [`DISTANCE_BINS`]` + 1` edges spaced quadratically from the segment's start,
    /// as a piecewise-linear density in `t`.
    pub fn segment_importance(
        &self,
        world: &World,
        k: &Coefficients,
        ray: &Ray,
        iv: crate::atmosphere::AtmosphereInterval,
    ) -> SegmentImportance {
        let atm = &world.atmosphere;
        let mut out = SegmentImportance {
            t: [0.0; DISTANCE_BINS + 1],
            v: [0.0; DISTANCE_BINS + 1],
            cum: [0.0; DISTANCE_BINS + 1],
        };
        let len = iv.t1 - iv.t0;
        let (r0, mu0) = ray.origin_radius_mu();
        let mean_k: [f64; MAX_CONSTITUENTS] =
            std::array::from_fn(|c| if c < k.count { k.sigma_t[c].mean() } else { 0.0 });
        let mut tau = 0.0;
        let mut d_prev = [0.0; MAX_CONSTITUENTS];
        for e in 0..=DISTANCE_BINS {
            let f = e as f64 / DISTANCE_BINS as f64;
            let t = iv.t0 + len * f * f;
            let (r, _) = crate::math::ray::radius_mu(r0, mu0, t);
            let d = atm.densities(r);
            if e > 0 {
                tau += approx_tau(atm, ray, (out.t[e - 1], t), (&d_prev, &d), &mean_k, false);
            }
            d_prev = d;
            out.t[e] = t;
            let sigma_t: f64 = (0..k.count).map(|c| mean_k[c] * d[c]).sum();
            let y = ray.at(t);
            let g: f64 = self
                .lights
                .iter()
                .enumerate()
                .map(|(li, lg)| lg.scale * self.lookup(&lg.density, y, axis_of(world, li, lg), ray.dir))
                .sum();
            let v = sigma_t * (-tau).exp() * g;
            out.v[e] = if v.is_finite() && v > 0.0 { v } else { 0.0 };
            if e > 0 {
                out.cum[e] = out.cum[e - 1] + 0.5 * (out.v[e - 1] + out.v[e]) * (t - out.t[e - 1]);
            }
        }
        out
    }

    /// `∫_{μ>0} L μ dω` of one node's cells' radiance `l` (the sky's irradiance on a surface
    /// facing up).
    fn irradiance_up(&self, l: &[f64]) -> f64 {
        self.cell_weights(l, true).iter().sum()
    }

    /// Each cell's share of one node's radiance `l` (per solid angle): `L Ω`, or with `upward`
    /// the light it gives a surface facing up, `L μ Ω` (`μ` at the cell's centre; 0 below the
    /// horizon). A cell of non-finite or negative radiance gets 0.
    fn cell_weights(&self, l: &[f64], upward: bool) -> Vec<f64> {
        let res = self.res;
        (0..res.cosines * res.azimuths)
            .map(|c| {
                let a = c / res.azimuths;
                let mu = 0.5 * (self.mu_edges[a] + self.mu_edges[a + 1]);
                let factor = if upward { mu } else { 1.0 };
                if factor > 0.0 && l[c].is_finite() && l[c] > 0.0 {
                    l[c] * factor * self.cell_solid_angle(a)
                } else {
                    0.0
                }
            })
            .collect()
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

    /// The cell (`μ` row, `|φ|` column, flat) of a direction in a node's local frame.
    #[inline]
    fn cell_of(&self, l: DVec3) -> usize {
        let res = self.res;
        let mu = l.z.clamp(-1.0, 1.0);
        let v = mu.signum() * mu.abs().sqrt();
        let a = (((v + 1.0) * 0.5 * res.cosines as f64) as usize).min(res.cosines - 1);
        // Rounding at an edge: the cell whose edges hold μ.
        let a = if mu < self.mu_edges[a] && a > 0 {
            a - 1
        } else if mu > self.mu_edges[a + 1] && a + 1 < res.cosines {
            a + 1
        } else {
            a
        };
        let phi = l.y.atan2(l.x).abs();
        let k = ((phi / PI * res.azimuths as f64) as usize).min(res.azimuths - 1);
        a * res.azimuths + k
    }

    /// Appends one node's distribution from its cells' weights `w` (of [`Self::cell_weights`];
    /// the same `upward`). A node that saw no light gets the distribution of a uniform radiance:
    /// uniform on the sphere, or with `upward` cosine-weighted on the upper hemisphere.
    fn push_node(&self, cells: &mut CellDistribution, mut w: Vec<f64>, upward: bool) {
        let res = self.res;
        let mut total: f64 = w.iter().sum();
        cells.total.push(if total > 0.0 { total } else { 0.0 });
        if !(total > 0.0) {
            w = self.cell_weights(&vec![1.0; w.len()], upward);
            total = w.iter().sum();
        }
        let mut acc = 0.0;
        cells.cdf_mu.push(0.0);
        for a in 0..res.cosines {
            let row = &w[a * res.azimuths..(a + 1) * res.azimuths];
            let row_sum: f64 = row.iter().sum();
            acc += row_sum / total;
            cells.cdf_mu.push(acc);
            let mut racc = 0.0;
            cells.cdf_phi.push(0.0);
            for &x in row {
                racc += if row_sum > 0.0 {
                    x / row_sum
                } else {
                    1.0 / res.azimuths as f64
                };
                cells.cdf_phi.push(racc);
            }
        }
        cells.prob.extend(w.iter().map(|x| x / total));
    }

    /// The star-angle node below the angle between `up` and a light's `axis`, and the weight of
    /// the one above it.
    #[inline]
    fn star_angle_cell(&self, up: DVec3, axis: DVec3) -> (usize, f64) {
        let ns = self.res.star_angles;
        let theta = up.dot(axis).clamp(-1.0, 1.0).acos();
        let fj = (theta / PI * (ns - 1) as f64).clamp(0.0, (ns - 1) as f64);
        let j0 = (fj as usize).min(ns - 2);
        (j0, fj - j0 as f64)
    }

    /// The four nodes around `x` (flat indices) and their bilinear weights, for a light along
    /// `axis`; with `x`'s local frame.
    #[inline]
    fn neighbours(&self, x: DVec3, axis: DVec3) -> Blend {
        let r = x.length();
        let up = x / r;
        let h = (r - self.ground_radius).max(0.0);
        let fi = ((h / ALTITUDE_SCALE).ln_1p() / self.log_span * (self.res.altitudes - 1) as f64)
            .clamp(0.0, (self.res.altitudes - 1) as f64);
        let i0 = (fi as usize).min(self.res.altitudes - 2);
        let (j0, wj) = self.star_angle_cell(up, axis);
        let wi = fi - i0 as f64;
        let ns = self.res.star_angles;
        let idx = |i: usize, j: usize| i * ns + j;
        (
            [idx(i0, j0), idx(i0, j0 + 1), idx(i0 + 1, j0), idx(i0 + 1, j0 + 1)],
            [(1.0 - wi) * (1.0 - wj), (1.0 - wi) * wj, wi * (1.0 - wj), wi * wj],
            local_frame(up, axis),
        )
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

    /// The two lowest nodes around a ground point `x` (indices into the ground's
    /// distribution, padded to four with weight 0), their weights and `x`'s local frame.
    #[inline]
    fn ground_neighbours(&self, x: DVec3, axis: DVec3) -> Blend {
        let up = x.normalize();
        let (j0, w) = self.star_angle_cell(up, axis);
        ([j0, j0 + 1, j0, j0 + 1], [1.0 - w, w, 0.0, 0.0], local_frame(up, axis))
    }

    /// A direction drawn from node `node` of `cells` (a `μ` cell, a `φ` cell and sign, a point
    /// in the cell), in the node's local `frame`.
    fn sample_cells(&self, cells: &CellDistribution, node: usize, frame: &Frame, u: [f64; 2]) -> DVec3 {
        let res = self.res;
        let cdf = &cells.cdf_mu[node * (res.cosines + 1)..(node + 1) * (res.cosines + 1)];
        let (a, u0) = invert_cdf(cdf, u[0]);
        let base = (node * res.cosines + a) * (res.azimuths + 1);
        let cdf = &cells.cdf_phi[base..base + res.azimuths + 1];
        // The sign of φ from the first half of u[1], the cell from the rest.
        let (sign, u1) = if u[1] < 0.5 {
            (1.0, 2.0 * u[1])
        } else {
            (-1.0, (2.0 * u[1] - 1.0).min(1.0 - f64::EPSILON))
        };
        let (k, u1) = invert_cdf(cdf, u1);
        let mu = self.mu_edges[a] + u0 * (self.mu_edges[a + 1] - self.mu_edges[a]);
        let phi = sign * PI * (k as f64 + u1) / res.azimuths as f64;
        let s = (1.0 - mu * mu).max(0.0).sqrt();
        frame.to_world(DVec3::new(s * phi.cos(), s * phi.sin(), mu)).normalize()
    }

    /// The density (sr⁻¹) of `dir` under `cells`' nodes `nodes` blended by `w`, in `frame`.
    #[inline]
    fn cells_pdf(&self, cells: &CellDistribution, nodes: &[usize; 4], w: &[f64; 4], frame: &Frame, dir: DVec3) -> f64 {
        let res = self.res;
        let cell = self.cell_of(frame.to_local(dir));
        let mut p = 0.0;
        for (n, &wn) in nodes.iter().zip(w) {
            if wn > 0.0 {
                p += wn * cells.prob[n * res.cosines * res.azimuths + cell];
            }
        }
        p / self.cell_solid_angle(cell / res.azimuths)
    }
}

/// The optical depth (at extinctions `k` per unit density) of `span = [ta, tb]` on `ray` from
/// the densities `ends` at its ends: each constituent's density taken as exponential in
/// distance between them (their logarithmic mean) — a guide's estimate, cheap beside a Chapman
/// column. Where the ray's closest approach to the centre lies inside (the density peaks
/// there, not at an end), or a density is 0 at one end only (a layer's edge): with `exact`,
/// the exact column (the guide's transport); without, the step split at the closest approach
/// (one more density) and a layer's edge taken by the mean of its ends (the collision
/// importance, whose exact columns cost as much as the rest of it together; it only shapes a
/// density that the weights divide out, so its error costs variance, never bias).
fn approx_tau(
    atm: &crate::atmosphere::Atmosphere,
    ray: &Ray,
    (ta, tb): (f64, f64),
    (da, db): (&[f64; MAX_CONSTITUENTS], &[f64; MAX_CONSTITUENTS]),
    k: &[f64; MAX_CONSTITUENTS],
    exact: bool,
) -> f64 {
    let perigee = -ray.origin.dot(ray.dir);
    let n = atm.constituents.len();
    let inside = perigee > ta && perigee < tb;
    if exact && (inside || (0..n).any(|c| (da[c] > 0.0) != (db[c] > 0.0))) {
        let col = atm.columns(ray, ta, tb);
        return (0..n).map(|c| k[c] * col[c]).sum();
    }
    if inside {
        let (r0, mu0) = ray.origin_radius_mu();
        let dp = atm.densities(crate::math::ray::radius_mu(r0, mu0, perigee).0);
        return log_mean_tau(perigee - ta, da, &dp, k, n) + log_mean_tau(tb - perigee, &dp, db, k, n);
    }
    log_mean_tau(tb - ta, da, db, k, n)
}

/// `Σ_c k_c ρ̄_c dt` with `ρ̄_c` the logarithmic mean of the end densities `da`, `db` (each
/// taken as exponential in distance over the step; their plain mean where one is 0).
#[inline]
fn log_mean_tau(
    dt: f64,
    da: &[f64; MAX_CONSTITUENTS],
    db: &[f64; MAX_CONSTITUENTS],
    k: &[f64; MAX_CONSTITUENTS],
    n: usize,
) -> f64 {
    let mean = log_mean_densities(da, db, n);
    (0..n).map(|c| k[c] * mean[c] * dt).sum()
}

/// The logarithmic means of the end densities `da`, `db` of a step (their plain mean where one
/// is 0), per constituent.
#[inline]
fn log_mean_densities(da: &[f64; MAX_CONSTITUENTS], db: &[f64; MAX_CONSTITUENTS], n: usize) -> [f64; MAX_CONSTITUENTS] {
    std::array::from_fn(|c| {
        let (a, b) = (da[c], db[c]);
        if c >= n {
            0.0
        } else if a > 0.0 && b > 0.0 && (a - b).abs() > 1e-9 * a {
            (a - b) / (a / b).ln()
        } else {
            0.5 * (a + b)
        }
    })
}

/// A piecewise-linear density in distance along one segment, from the guide's estimate of
/// the light collisions there send back along the ray.
#[derive(Clone, Copy, Debug)]
pub struct SegmentImportance {
    /// Edges (distance along the ray).
    t: [f64; DISTANCE_BINS + 1],
    /// The unnormalised density at the edges.
    v: [f64; DISTANCE_BINS + 1],
    /// Its integral from the first edge.
    cum: [f64; DISTANCE_BINS + 1],
}

impl SegmentImportance {
    /// The density's integral (0: nothing to guide by).
    #[inline]
    pub fn total(&self) -> f64 {
        self.cum[DISTANCE_BINS]
    }

    /// Draws a distance from one uniform number (`None` where the total is 0).
    pub fn sample(&self, u: f64) -> Option<f64> {
        let total = self.total();
        if !(total > 0.0) {
            return None;
        }
        let target = u * total;
        let b = self.cum[1..].partition_point(|&c| c <= target).min(DISTANCE_BINS - 1);
        // Skip empty bins rounding may land on.
        let b = (b..DISTANCE_BINS)
            .find(|&i| self.cum[i + 1] > self.cum[i])
            .or_else(|| (0..b).rev().find(|&i| self.cum[i + 1] > self.cum[i]))?;
        let mass = self.cum[b + 1] - self.cum[b];
        let xi = ((target - self.cum[b]) / mass).clamp(0.0, 1.0);
        let (va, vb) = (self.v[b], self.v[b + 1]);
        // Inverse of the linear density's CDF on [0, 1], in the form without cancellation.
        let x = if va + vb > 0.0 {
            let root = (va * va + xi * (vb * vb - va * va)).max(0.0).sqrt();
            if va + root > 0.0 {
                xi * (va + vb) / (va + root)
            } else {
                xi
            }
        } else {
            xi
        };
        let (ta, tb) = (self.t[b], self.t[b + 1]);
        Some((ta + x.clamp(0.0, 1.0) * (tb - ta)).clamp(ta, tb))
    }

    /// The density (m⁻¹) of [`SegmentImportance::sample`] at `t` (0 outside the segment).
    pub fn pdf(&self, t: f64) -> f64 {
        let total = self.total();
        if !(total > 0.0) || !(t >= self.t[0] && t <= self.t[DISTANCE_BINS]) {
            return 0.0;
        }
        let b = self.t[1..].partition_point(|&e| e < t).min(DISTANCE_BINS - 1);
        let (ta, tb) = (self.t[b], self.t[b + 1]);
        if !(tb > ta) {
            return 0.0;
        }
        let x = ((t - ta) / (tb - ta)).clamp(0.0, 1.0);
        (self.v[b] + x * (self.v[b + 1] - self.v[b])) / total
    }
}

/// The nodes that blend the guide at a point, their weights, and the frame of the point's
/// directions (about the vertical, azimuth from the light).
type Blend = ([usize; 4], [f64; 4], Frame);

/// A light's direction cells of one kind and the blend of their nodes at a point.
type Blended<'a> = (&'a CellDistribution, Blend);

/// The axis light `li`'s table is read about: the light's direction in `world` (the table
/// depends on the star only through it, so a guide reused after the star moved — a sweep —
/// follows it), or the direction it was built for if `world` has no such light.
#[inline]
fn axis_of(world: &World, li: usize, lg: &LightGuide) -> DVec3 {
    world.lights().get(li).map_or(lg.axis, |l| l.direction())
}

/// Applies a [`Corruption`] to one node's cells (row-major in `μ`).
fn corrupt(w: &mut [f64], how: Corruption, res: GuideResolution) {
    match how {
        Corruption::FlipCosine => {
            for a in 0..res.cosines / 2 {
                for k in 0..res.azimuths {
                    w.swap(a * res.azimuths + k, (res.cosines - 1 - a) * res.azimuths + k);
                }
            }
        }
        Corruption::ZeroHalf => {
            for (c, x) in w.iter_mut().enumerate() {
                if (c % res.azimuths) as f64 + 0.5 > res.azimuths as f64 / 2.0 {
                    *x = 0.0;
                }
            }
        }
    }
}

/// The local frame at a point with zenith `up`: `x` towards the horizontal projection of
/// `axis` (any horizontal direction when `axis` is vertical).
#[inline]
fn local_frame(up: DVec3, axis: DVec3) -> Frame {
    let h = axis - up * axis.dot(up);
    let len = h.length();
    if len < 1e-9 {
        return Frame::from_z(up);
    }
    let x = h / len;
    Frame {
        x,
        y: up.cross(x),
        z: up,
    }
}

/// Picks index `i` with probability `w[i]` (Σ w = 1) and rescales `u`.
#[inline]
fn pick(w: &[f64; 4], u: f64) -> (usize, f64) {
    let mut acc = 0.0;
    let last = w.iter().rposition(|&x| x > 0.0).unwrap_or(3);
    for (i, &wi) in w.iter().enumerate() {
        if wi > 0.0 && (u < acc + wi || i == last) {
            return (i, ((u - acc) / wi).clamp(0.0, 1.0 - f64::EPSILON));
        }
        acc += wi;
    }
    (last, 0.5)
}

/// The cell `i` with `cdf[i] ≤ u < cdf[i+1]` (skipping empty cells) and `u` rescaled in it.
#[inline]
fn invert_cdf(cdf: &[f64], u: f64) -> (usize, f64) {
    let n = cdf.len() - 1;
    let total = cdf[n];
    let target = u * total;
    let mut i = cdf.partition_point(|&c| c <= target).saturating_sub(1).min(n - 1);
    // Land on a cell with mass (rounding can leave target on an empty cell's edge).
    while i + 1 < n && cdf[i + 1] <= cdf[i] {
        i += 1;
    }
    while cdf[i + 1] <= cdf[i] && i > 0 {
        i -= 1;
    }
    let width = cdf[i + 1] - cdf[i];
    let rest = if width > 0.0 { (target - cdf[i]) / width } else { 0.5 };
    (i, rest.clamp(0.0, 1.0 - f64::EPSILON))
}

/// The build's phase matrices ([`RadianceGuide::phase_matrices`]): the distinct ones, and
/// which of them each constituent has.
struct PhaseMatrices {
    unique: Vec<Vec<f64>>,
    of: Vec<usize>,
}

/// The wavelengths a guide is built at and the constituents' coefficients there.
#[derive(Clone, Copy, Debug)]
pub struct Lanes {
    pub wl: SampledWavelengths,
    pub k: Coefficients,
}

impl Lanes {
    /// Four lanes at `wavelengths_nm` (unit densities) and `world`'s coefficients there.
    pub fn at(world: &World, wavelengths_nm: [f64; 4]) -> Lanes {
        let wl = SampledWavelengths {
            lambda: wavelengths_nm,
            pdf: [1.0; 4],
        };
        Lanes {
            wl,
            k: world.atmosphere.coefficients(&wl),
        }
    }
}

/// Single-scattered radiance per unit irradiance along `-ray.dir` at the ray origin, summed
/// over the lanes of `ps`, from a light at the centre direction `axis` (a point star). Each
/// lit interval is cut into [`SINGLE_STEPS`] steps spaced cubically from its start (half of
/// them on each side of the ray's closest approach to the centre where it lies inside, the
/// density peaking there), each halved as [`needs_split`] says. On a step the optical depth is
/// the log-mean of the end densities ([`log_mean_densities`]), and the light per unit opacity
/// `g = Σ_c σ_s,c p_c / σ_t · T★` (`T★` from the atmosphere's column table) is taken as
/// exponential in the step's opacity between its ends (linear where one end is dark), whose
/// `∫ g e^{−τ} dτ` [`exponential_step`] gives exactly. No Chapman column at any step: a guide's
/// errors cost variance, never bias.
pub fn single_scattered(world: &World, ps: &Lanes, ray: &Ray, axis: DVec3) -> f64 {
    single_scattered_in(world, ps, ray, axis, SINGLE_STEPS)
}

/// [`single_scattered`] with `steps` steps per lit interval before the halving.
fn single_scattered_in(world: &World, ps: &Lanes, ray: &Ray, axis: DVec3, steps: usize) -> f64 {
    let atm = &world.atmosphere;
    let Some(iv) = world.interval(ray) else {
        return 0.0;
    };
    let lit = lit_intervals(ray, iv.t0, iv.t1, axis, world.ground.exact_shadow_radius());
    let mu_scatter = axis.dot(ray.dir).clamp(-1.0, 1.0);
    let n = ps.k.count;
    // Per constituent and lane, σ_s,c p_c per unit density.
    let scatter: [SampledSpectrum; MAX_CONSTITUENTS] = std::array::from_fn(|c| {
        atm.constituents.get(c).map_or(SampledSpectrum::zero(), |con| {
            ps.k.sigma_s[c] * con.phase.eval(mu_scatter, &ps.wl)
        })
    });
    let lane_k: [[f64; MAX_CONSTITUENTS]; 4] =
        std::array::from_fn(|l| std::array::from_fn(|c| if c < n { ps.k.sigma_t[c][l] } else { 0.0 }));
    let (r0, mu0) = ray.origin_radius_mu();
    let sigma_hero = |d: &[f64; MAX_CONSTITUENTS]| (0..n).map(|c| lane_k[0][c] * d[c]).sum::<f64>();
    // Densities, the light per unit opacity (per lane) and the hero's extinction at distance t.
    let at = |t: f64| {
        let d = atm.densities(crate::math::ray::radius_mu(r0, mu0, t).0);
        let y = ray.at(t);
        let mut g = SampledSpectrum::zero();
        if !world.ground.occluded(&Ray::new(y, axis)) {
            let (mut sigma_t, mut sc) = (SampledSpectrum::zero(), SampledSpectrum::zero());
            for c in 0..n {
                if d[c] > 0.0 {
                    sigma_t += ps.k.sigma_t[c] * d[c];
                    sc += scatter[c] * d[c];
                }
            }
            let star = atm.optical_depth_to_space_estimate(y, axis, &ps.k).exp_neg();
            g = SampledSpectrum::from_fn(|l| {
                if sigma_t[l] > 0.0 {
                    sc[l] / sigma_t[l] * star[l]
                } else {
                    0.0
                }
            });
        }
        (d, g, sigma_hero(&d))
    };
    let perigee = -ray.origin.dot(ray.dir);
    let mut total = 0.0;
    let mut tau = SampledSpectrum::zero();
    let mut pos = iv.t0;
    for &(a, b) in &lit.intervals[..lit.count] {
        if a > pos {
            tau += atm.optical_depth(ray, pos, a, &ps.k);
        }
        let parts: [(f64, f64, usize); 2] = if perigee > a && perigee < b {
            [(a, perigee, steps / 2), (perigee, b, steps - steps / 2)]
        } else {
            [(a, b, steps), (b, b, 0)]
        };
        // The walk's position and probe, carried from one part into the next.
        let (mut ta, mut ea) = (a, at(a));
        for (pa, pb, steps) in parts {
            for step in 1..=steps {
                let f = step as f64 / steps as f64;
                let tb = pa + (pb - pa) * f * f * f;
                // Left to right, halving a step while its ends differ too much.
                let mut pending: [(f64, Probe, u32); SPLIT_DEPTH as usize + 1] =
                    [(tb, at(tb), 0); SPLIT_DEPTH as usize + 1];
                let mut top = 1;
                while top > 0 {
                    let (tc, ec, depth) = pending[top - 1];
                    let mean = log_mean_densities(&ea.0, &ec.0, n);
                    let lane_tau = |l: usize| (0..n).map(|c| lane_k[l][c] * mean[c]).sum::<f64>() * (tc - ta);
                    if depth < SPLIT_DEPTH && needs_split(&ea, &ec, lane_tau(0)) {
                        let tm = 0.5 * (ta + tc);
                        pending[top - 1].2 = depth + 1;
                        pending[top] = (tm, at(tm), depth + 1);
                        top += 1;
                        continue;
                    }
                    top -= 1;
                    let dtau = SampledSpectrum::from_fn(lane_tau);
                    for l in 0..4 {
                        total += (-tau[l]).exp() * exponential_step(dtau[l], ea.1[l], ec.1[l]);
                    }
                    tau += dtau;
                    (ta, ea) = (tc, ec);
                }
                if tau.0.iter().all(|&t| t > 50.0) {
                    return total;
                }
            }
        }
        pos = b;
    }
    total
}

/// Densities, light per unit opacity and hero extinction at a point of [`single_scattered`].
type Probe = ([f64; MAX_CONSTITUENTS], SampledSpectrum, f64);

/// Whether a step of [`single_scattered`] (hero opacity `hero_tau`) is halved: a lane's light
/// per unit opacity changes by more than a factor e between its ends (or is 0 at one end
/// only: the terminator), or its extinction does and the step is not thinner than
/// [`SPLIT_OPACITY`] (the thin air up to the top at 2000 km would use every halving of every
/// step there for nothing).
fn needs_split(a: &Probe, b: &Probe, hero_tau: f64) -> bool {
    let differ = |x: f64, y: f64| {
        if x > 0.0 && y > 0.0 {
            (x / y).ln().abs() > 1.0
        } else {
            (x > 0.0) != (y > 0.0)
        }
    };
    (0..4).any(|l| differ(a.1[l], b.1[l])) || (differ(a.2, b.2) && hero_tau > SPLIT_OPACITY)
}

/// `∫₀^Δ g(s) e^{−s} ds` with `g` exponential in `s` from `g0` to `g1` (linear where either is
/// 0), exactly. In the exponential case it is `Δ (g0 − g1 e^{−Δ}) / x` with
/// `x = Δ − ln(g1/g0)`, which neither overflows nor divides `inf` by `inf` however far apart
/// `g0` and `g1` are (a subnormal `T★` at one end of a step, a bright one at the other).
#[inline]
fn exponential_step(delta: f64, g0: f64, g1: f64) -> f64 {
    if !(delta > 0.0) || !(g0 > 0.0 || g1 > 0.0) {
        return 0.0;
    }
    let v = if g0 > 0.0 && g1 > 0.0 {
        let x = delta - (g1.ln() - g0.ln());
        if x.abs() < 1e-6 {
            // (1 − e^{−x})/x to second order.
            g0 * delta * (1.0 - x * (0.5 - x / 6.0))
        } else {
            delta * (g0 - g1 * (-delta).exp()) / x
        }
    } else {
        // g0 (1 − e^{−Δ}) + (g1 − g0) (1 − e^{−Δ}(1 + Δ))/Δ.
        let q = if delta < 1e-4 {
            delta * (0.5 - delta / 3.0)
        } else {
            (opacity(delta) - delta * (-delta).exp()) / delta
        };
        g0 * opacity(delta) + (g1 - g0) * q
    };
    debug_assert!(v.is_finite(), "guide step {v} from ({delta}, {g0}, {g1})");
    v.max(0.0)
}

#[cfg(test)]
mod tests;
