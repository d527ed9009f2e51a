//! Deliberate corruptions of a guide's tables, for tests of unbiasedness (test builds and the
//! `testing` feature only).

use super::cells::CellDistribution;
use super::grid::GuideResolution;
use super::{LightGuide, RadianceGuide};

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
