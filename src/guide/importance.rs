//! The guide's collision importance along a segment: where collisions send light back along
//! the ray, as a piecewise-linear density in distance.

use super::transport::approx_tau;
use super::{RadianceGuide, axis_of};
use crate::atmosphere::{Coefficients, MAX_CONSTITUENTS};
use crate::math::Ray;
use crate::world::World;

/// Bins of a segment's collision-importance table ([`RadianceGuide::segment_importance`]).
pub const DISTANCE_BINS: usize = 16;

impl RadianceGuide {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guide::grid::local_frame;
    use crate::guide::tests::{SMALL, fig8, point};
    use crate::math::DVec3;
    use crate::sampling::Stream;
    use crate::spectral::SampledWavelengths;
    use crate::testing::{Chi2, sidak_alpha};

    /// The segment-importance sampler (piecewise linear in distance over quadratically spaced
    /// edges) against its own density on three segments at −12°: the zenith from the ground (the
    /// camera ray of a twilight sky), a horizontal ray at 10 km towards the star (through the lit
    /// shell) and a ray from 30 km 45° down away from it (onto the ground). The density integrates to
    /// one, and the same samples reject the uniform density in distance.
    #[test]
    fn segment_importance_passes_chi_square() {
        let scene = fig8(-12.0);
        let world = &scene.world;
        let guide = RadianceGuide::build(world, [550.0; 4], SMALL);
        let k = world.atmosphere.coefficients(&SampledWavelengths::monochromatic(550.0));
        let s = world.lights()[0].direction();
        let rays = [(1.0, 90.0, 0.0), (10_000.0, 0.0, 0.0), (30_000.0, -45.0, 180.0)];
        let alpha = sidak_alpha(0.01, rays.len());
        for (n, &(h, el, az)) in rays.iter().enumerate() {
            let x = point(world, h, 0.0);
            let frame = local_frame(x.normalize(), s);
            let (e, a) = (f64::to_radians(el), f64::to_radians(az));
            let ray = Ray::new(
                x,
                frame.to_world(DVec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin())),
            );
            let iv = world.interval(&ray).unwrap();
            let imp = guide.segment_importance(world, &k, &ray, iv);
            assert!(imp.total() > 0.0, "ray {n}: nothing to guide by");
            let total = crate::math::quadrature::integrate(|t| imp.pdf(t), iv.t0, iv.t1, 1e-10, 0.0);
            assert!((total - 1.0).abs() < 1e-6, "ray {n}: ∫pdf = {total}");
            let mut st = Stream::new(9, n as u64, 2);
            let samples: Vec<[f64; 2]> = (0..100_000)
                .map(|_| {
                    let t = imp.sample(st.uniform()).unwrap();
                    assert!(t >= iv.t0 && t <= iv.t1 && imp.pdf(t) > 0.0, "ray {n}: t = {t}");
                    [t, 0.5]
                })
                .collect();
            let chi2 = Chi2::line([iv.t0, iv.t1], 41);
            chi2.assert_fits(
                &samples,
                |t, _| imp.pdf(t),
                alpha,
                &format!("segment importance, ray {n}"),
            );
            assert!(chi2.p_value(&samples, |_, _| 1.0 / (iv.t1 - iv.t0)) < 1e-6, "ray {n}");
        }
    }
}
