//! Ray / infinite cylinder about an axis through the planet centre, and the half-space behind
//! the plane through the centre perpendicular to that axis (the terminator plane).
//!
//! With `w` the unit axis, `o` the ray origin and `d` the unit direction, the cylinder
//! `|x × w| = rc` gives `a t² + 2 b t + c = 0` with `a = |d × w|²`, `b = o·d − (o·w)(d·w)`,
//! `c = |o × w|² − rc²`. The discriminant is formed by Lagrange's identity as
//! `b² − a c = a rc² − ((o × d)·w)²`, i.e. `(√a rc − |m|)(√a rc + |m|)`, which keeps its
//! precision for grazing rays; the roots are `q/a` and `c/q` with `q = −(b + sign(b)√D)`.
//! (formulas.md §3.2.) Lengths in metres.

use super::{DVec3, Ray};

/// The ray parameters where the ray is inside an infinite cylinder.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CylinderHit {
    /// The line never enters the cylinder.
    Miss,
    /// The line runs parallel to the axis inside the cylinder: all `t`.
    Inside,
    /// Inside for `t0 < t < t1` (`t0 <= t1`; either may be negative).
    Span(f64, f64),
}

/// Below this `|d × w|²` (angle ≈ 1e-12 rad) a ray counts as parallel to the axis; over
/// 10⁷ m such a ray drifts by less than 1e-5 m.
const PARALLEL_EPS: f64 = 1e-24;

/// Intersects the ray with the infinite cylinder of radius `rc` about the unit `axis` through
/// the origin (the planet centre).
pub fn intersect_cylinder(ray: &Ray, axis: DVec3, rc: f64) -> CylinderHit {
    let (o, d) = (ray.origin, ray.dir);
    let ow = o.dot(axis);
    let dw = d.dot(axis);
    let a = d.cross(axis).length_squared();
    let c = {
        // |o × w|² - rc² = (|o×w| - rc)(|o×w| + rc), cancellation-free near the surface.
        let l = o.cross(axis).length();
        (l - rc) * (l + rc)
    };
    if a < PARALLEL_EPS {
        return if c < 0.0 {
            CylinderHit::Inside
        } else {
            CylinderHit::Miss
        };
    }
    let b = o.dot(d) - ow * dw;
    let m = o.cross(d).dot(axis).abs();
    let sa = a.sqrt();
    let disc = (sa * rc - m) * (sa * rc + m);
    if disc < 0.0 {
        return CylinderHit::Miss;
    }
    let q = -(b + disc.sqrt().copysign(b));
    if q == 0.0 {
        return CylinderHit::Span(0.0, 0.0);
    }
    let (t_a, t_b) = (q / a, c / q);
    CylinderHit::Span(t_a.min(t_b), t_a.max(t_b))
}

/// The interval of `t` where the ray lies behind the plane through the centre with normal
/// `axis`, i.e. where `x(t)·axis < 0`: `(lo, hi)` possibly infinite, or `None` if never.
pub fn behind_plane(ray: &Ray, axis: DVec3) -> Option<(f64, f64)> {
    let ow = ray.origin.dot(axis);
    let dw = ray.dir.dot(axis);
    if dw == 0.0 {
        return (ow < 0.0).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let tp = -ow / dw;
    Some(if dw > 0.0 {
        (f64::NEG_INFINITY, tp)
    } else {
        (tp, f64::INFINITY)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn perpendicular_ray_through_axis() {
        let ray = Ray::new(DVec3::new(-10.0, 0.0, 0.0), DVec3::X);
        assert_eq!(intersect_cylinder(&ray, DVec3::Z, 2.0), CylinderHit::Span(8.0, 12.0));
    }

    #[test]
    fn parallel_rays() {
        let inside = Ray::new(DVec3::new(1.0, 0.0, 5.0), DVec3::Z);
        assert_eq!(intersect_cylinder(&inside, DVec3::Z, 2.0), CylinderHit::Inside);
        let outside = Ray::new(DVec3::new(3.0, 0.0, 5.0), -DVec3::Z);
        assert_eq!(intersect_cylinder(&outside, DVec3::Z, 2.0), CylinderHit::Miss);
    }

    #[test]
    fn grazing_ray_at_planetary_scale() {
        // A ray tangent to a cylinder of Earth's radius, 1 m outside it: must miss; 1 m inside: hit
        // with a chord of 2 sqrt(2 R · 1 m).
        let r = 6_371_000.0;
        let miss = Ray::new(DVec3::new(-1e7, r + 1.0, 0.0), DVec3::X);
        assert_eq!(intersect_cylinder(&miss, DVec3::Z, r), CylinderHit::Miss);
        let hit = Ray::new(DVec3::new(-1e7, r - 1.0, 0.0), DVec3::X);
        match intersect_cylinder(&hit, DVec3::Z, r) {
            CylinderHit::Span(t0, t1) => {
                let chord = 2.0 * (r * r - (r - 1.0) * (r - 1.0)).sqrt();
                assert!(((t1 - t0) - chord).abs() < 1e-6 * chord, "{} {chord}", t1 - t0);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn plane_half_space() {
        let ray = Ray::new(DVec3::new(0.0, 0.0, 5.0), -DVec3::Z);
        assert_eq!(behind_plane(&ray, DVec3::Z), Some((5.0, f64::INFINITY)));
        let side = Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::X);
        assert_eq!(behind_plane(&side, DVec3::Z), None);
        assert_eq!(behind_plane(&side, -DVec3::Z), Some((f64::NEG_INFINITY, f64::INFINITY)));
    }

    proptest! {
        #[test]
        fn hits_lie_on_the_cylinder(
            ox in -2e7f64..2e7, oy in -2e7f64..2e7, oz in -2e7f64..2e7,
            dx in -1.0f64..1.0, dy in -1.0f64..1.0, dz in -1.0f64..1.0,
            ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in -1.0f64..1.0,
        ) {
            let d = DVec3::new(dx, dy, dz);
            let w = DVec3::new(ax, ay, az);
            prop_assume!(d.length() > 1e-3 && w.length() > 1e-3);
            let ray = Ray::new(DVec3::new(ox, oy, oz), d.normalize());
            let w = w.normalize();
            let rc = 6.3e6;
            if let CylinderHit::Span(t0, t1) = intersect_cylinder(&ray, w, rc) {
                for t in [t0, t1] {
                    let dist = ray.at(t).cross(w).length();
                    prop_assert!((dist - rc).abs() < 1e-6 * rc, "{dist}");
                }
                let mid = ray.at(0.5 * (t0 + t1)).cross(w).length();
                prop_assert!(mid <= rc * (1.0 + 1e-9));
            }
        }
    }
}
