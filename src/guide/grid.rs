//! The guide's grid: nodes in altitude (log-spaced) and star angle, and at each node cells in
//! the zenith cosine `μ` (edges `μ = v|v|` for `v` uniform in `[−1, 1]`) and the azimuth `φ`
//! about the star's azimuth (mirror-symmetric, `[0, π]`); the blend of the four nodes around a
//! point and its local frame.

use super::RadianceGuide;
use crate::math::DVec3;
use crate::math::frame::Frame;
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

impl RadianceGuide {
    /// Solid angle of a cell in row `j` (`Δμ · Δφ`, both mirror halves).
    #[inline]
    pub(super) fn cell_solid_angle(&self, j: usize) -> f64 {
        (self.mu_edges[j + 1] - self.mu_edges[j]) * 2.0 * PI / self.res.azimuths as f64
    }

    /// Altitude of node `i` (m above the ground's surface, [`crate::ground::Ground::surface_radius`]).
    #[inline]
    pub(super) fn node_altitude(&self, i: usize) -> f64 {
        let u = i as f64 / (self.res.altitudes - 1) as f64;
        self.heights.altitude(u)
    }

    /// Position and local frame of node `(i, j)` for a light along `axis`: `z` up, `x`
    /// towards the star's azimuth.
    pub(super) fn node_frame(&self, axis: DVec3, i: usize, j: usize) -> (DVec3, Frame) {
        let theta = PI * j as f64 / (self.res.star_angles - 1) as f64;
        let perp = Frame::from_z(axis).x;
        let up = (axis * theta.cos() + perp * theta.sin()).normalize();
        // Keep the node strictly inside the shell.
        let h = self
            .node_altitude(i)
            .clamp(1.0, self.top_radius - self.ground_radius - 1.0);
        (up * (self.ground_radius + h), local_frame(up, axis))
    }

    /// The direction of cell `c`'s centre in a node's local frame, with the azimuth's sign.
    #[inline]
    pub(super) fn cell_direction(&self, c: usize, sign: f64) -> DVec3 {
        let (a, k) = (c / self.res.azimuths, c % self.res.azimuths);
        let mu = 0.5 * (self.mu_edges[a] + self.mu_edges[a + 1]);
        let phi = sign * PI * (k as f64 + 0.5) / self.res.azimuths as f64;
        let s = (1.0 - mu * mu).max(0.0).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), mu)
    }

    /// A per-node, per-cell table's value at `x` towards `dir`: bilinear in the nodes, constant
    /// in the cell.
    pub(super) fn lookup(&self, table: &[f64], x: DVec3, axis: DVec3, dir: DVec3) -> f64 {
        let (nodes, w, frame) = self.neighbours(x, axis);
        let cell = self.cell_of(frame.to_local(dir));
        let cells = self.res.cosines * self.res.azimuths;
        nodes
            .iter()
            .zip(&w)
            .map(|(&n, &wn)| if wn > 0.0 { wn * table[n * cells + cell] } else { 0.0 })
            .sum()
    }

    /// The cell (`μ` row, `|φ|` column, flat) of a direction in a node's local frame.
    #[inline]
    pub(super) fn cell_of(&self, l: DVec3) -> usize {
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

    /// The star-angle node below the angle between `up` and a light's `axis`, and the weight of
    /// the one above it.
    #[inline]
    pub(super) fn star_angle_cell(&self, up: DVec3, axis: DVec3) -> (usize, f64) {
        let ns = self.res.star_angles;
        let theta = up.dot(axis).clamp(-1.0, 1.0).acos();
        let fj = (theta / PI * (ns - 1) as f64).clamp(0.0, (ns - 1) as f64);
        let j0 = (fj as usize).min(ns - 2);
        (j0, fj - j0 as f64)
    }

    /// The four nodes around `x` (flat indices) and their bilinear weights, for a light along
    /// `axis`; with `x`'s local frame.
    #[inline]
    pub(super) fn neighbours(&self, x: DVec3, axis: DVec3) -> Blend {
        let r = x.length();
        let up = x / r;
        let h = (r - self.ground_radius).max(0.0);
        let fi =
            (self.heights.coordinate(h) * (self.res.altitudes - 1) as f64).clamp(0.0, (self.res.altitudes - 1) as f64);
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

    /// The two lowest nodes around a ground point `x` (indices into the ground's
    /// distribution, padded to four with weight 0), their weights and `x`'s local frame.
    #[inline]
    pub(super) fn ground_neighbours(&self, x: DVec3, axis: DVec3) -> Blend {
        let up = x.normalize();
        let (j0, w) = self.star_angle_cell(up, axis);
        ([j0, j0 + 1, j0, j0 + 1], [1.0 - w, w, 0.0, 0.0], local_frame(up, axis))
    }
}

/// The nodes that blend the guide at a point, their weights, and the frame of the point's
/// directions (about the vertical, azimuth from the light).
pub(super) type Blend = ([usize; 4], [f64; 4], Frame);

/// The local frame at a point with zenith `up`: `x` towards the horizontal projection of
/// `axis` (any horizontal direction when `axis` is vertical).
#[inline]
pub(super) fn local_frame(up: DVec3, axis: DVec3) -> Frame {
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
