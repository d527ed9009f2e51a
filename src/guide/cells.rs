//! A per-node piecewise-constant distribution over a node's cells of directions (a 2-D
//! distribution: a marginal over the `μ` rows, a conditional over the `φ` columns), its
//! sampling and its density, and the discrete inversions they use.

use super::RadianceGuide;
use super::grid::Blend;
use crate::math::DVec3;
use crate::math::frame::Frame;
use std::f64::consts::PI;

/// Per node, a distribution over the cells of a node's sphere of directions (`cosines ×
/// azimuths`, row-major in `μ`), drawn by a marginal CDF over the `μ` rows and a conditional
/// one over the `φ` columns of the chosen row.
#[derive(Clone, Debug, Default)]
pub(super) struct CellDistribution {
    /// Per node: the cells' probabilities.
    pub(super) prob: Vec<f64>,
    /// Per node: the marginal CDF over `μ` cells (`cosines + 1` entries).
    pub(super) cdf_mu: Vec<f64>,
    /// Per node and `μ` cell: the conditional CDF over `φ` cells (`azimuths + 1` entries).
    pub(super) cdf_phi: Vec<f64>,
    /// Per node: the sum of the cells' weights the probabilities were normalised by (0 for a
    /// node that saw no light).
    pub(super) total: Vec<f64>,
}

impl CellDistribution {
    /// Entries held (for the memory figure).
    pub(super) fn len(&self) -> usize {
        self.prob.len() + self.cdf_mu.len() + self.cdf_phi.len() + self.total.len()
    }
}

/// A light's direction cells of one kind and the blend of their nodes at a point.
pub(super) type Blended<'a> = (&'a CellDistribution, Blend);

impl RadianceGuide {
    /// Each cell's share of one node's radiance `l` (per solid angle): `L Ω`, or with `upward`
    /// the light it gives a surface facing up, `L μ Ω` (`μ` at the cell's centre; 0 below the
    /// horizon). A cell of non-finite or negative radiance gets 0.
    pub(super) fn cell_weights(&self, l: &[f64], upward: bool) -> Vec<f64> {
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

    /// Appends one node's distribution from its cells' weights `w` (of [`Self::cell_weights`];
    /// the same `upward`). A node that saw no light gets the distribution of a uniform radiance:
    /// uniform on the sphere, or with `upward` cosine-weighted on the upper hemisphere.
    pub(super) fn push_node(&self, cells: &mut CellDistribution, mut w: Vec<f64>, upward: bool) {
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

    /// A direction drawn from node `node` of `cells` (a `μ` cell, a `φ` cell and sign, a point
    /// in the cell), in the node's local `frame`.
    pub(super) fn sample_cells(&self, cells: &CellDistribution, node: usize, frame: &Frame, u: [f64; 2]) -> DVec3 {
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
    pub(super) fn cells_pdf(
        &self,
        cells: &CellDistribution,
        nodes: &[usize; 4],
        w: &[f64; 4],
        frame: &Frame,
        dir: DVec3,
    ) -> f64 {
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

/// Picks index `i` with probability `w[i]` (Σ w = 1) and rescales `u`.
#[inline]
pub(super) fn pick(w: &[f64; 4], u: f64) -> (usize, f64) {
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
pub(super) fn invert_cdf(cdf: &[f64], u: f64) -> (usize, f64) {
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
