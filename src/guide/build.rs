//! The guide's build: at every node the single-scattered radiance of every cell, then the
//! higher orders (the scattering density through the phase matrices, transported along each
//! cell's ray), and the per-light distributions made from the sum.

use super::cells::CellDistribution;
use super::grid::GuideResolution;
use super::transport::{Lanes, approx_tau, single_scattered};
use super::{LightGuide, RadianceGuide};
use crate::atmosphere::MAX_CONSTITUENTS;
use crate::atmosphere::column_table::AltitudeGrid;
use crate::math::{DVec3, Ray};
use crate::world::World;
use rayon::prelude::*;

/// Steps along a cell's ray in the higher orders' transport.
const TRANSPORT_STEPS: usize = 16;
/// Scattering orders in a guide's table unless told otherwise.
pub const DEFAULT_ORDERS: usize = 3;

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
            heights: AltitudeGrid::new(top_radius - ground_radius),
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
    pub(super) fn node_transport(
        &self,
        world: &World,
        ps: &Lanes,
        axis: DVec3,
        i: usize,
        j: usize,
        density: &[f64],
    ) -> Vec<f64> {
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

    /// `∫_{μ>0} L μ dω` of one node's cells' radiance `l` (the sky's irradiance on a surface
    /// facing up).
    fn irradiance_up(&self, l: &[f64]) -> f64 {
        self.cell_weights(l, true).iter().sum()
    }
}

/// The build's phase matrices ([`RadianceGuide::phase_matrices`]): the distinct ones, and
/// which of them each constituent has.
struct PhaseMatrices {
    unique: Vec<Vec<f64>>,
    of: Vec<usize>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guide::tests::{SMALL, fig8, lanes_550};

    /// The higher orders' transport integrates a table along each cell's ray with the optical
    /// depth estimated from the densities at the steps' ends: with a scattering density of 1
    /// everywhere, `∫ T J dτ` must be the ray's opacity `1 − e^{−τ}` from the exact columns — on
    /// every cell of nodes at the ground, 5 km, 30 km and 90 km, at the terminator and in deep
    /// shadow; within 10 % (1e-3 absolute where the ray is nearly transparent; the largest errors
    /// are on upward rays through the aerosol layer's edge, where the density is not exponential
    /// in distance). A transport with the transmittance at the wrong end of a step, or the step
    /// lengths summed wrongly, is off by far more on the dense near-horizontal rays.
    #[test]
    fn transport_integrates_the_opacity() {
        let scene = fig8(-12.0);
        let world = &scene.world;
        let ps = lanes_550(world);
        let guide = RadianceGuide::build_orders(world, [550.0; 4], SMALL, 1);
        let axis = world.lights()[0].direction();
        let cells = SMALL.cosines * SMALL.azimuths;
        let ones = vec![1.0; SMALL.altitudes * SMALL.star_angles * cells];
        const TOLERANCE: f64 = 0.1;
        let mut worst: f64 = 0.0;
        for i in [0, 3, 6, 8] {
            for j in [12, 18] {
                let got = guide.node_transport(world, &ps, axis, i, j, &ones);
                let (x, frame) = guide.node_frame(axis, i, j);
                for (c, &g) in got.iter().enumerate() {
                    let dir = frame.to_world(guide.cell_direction(c, 1.0)).normalize();
                    let ray = Ray::new(x, dir);
                    let iv = world.interval(&ray).unwrap();
                    let want = -(-world.atmosphere.optical_depth(&ray, iv.t0, iv.t1, &ps.k)[0]).exp_m1();
                    let err = (g - want).abs();
                    assert!(
                        err <= (TOLERANCE * want).max(1e-3),
                        "node ({i}, {j}), cell {c}: transport {g}, opacity {want}"
                    );
                    worst = worst.max(err / want.max(1e-3));
                }
            }
        }
        println!(
            "largest relative error of the transport's opacity: {:.2} %",
            100.0 * worst
        );
    }
}
