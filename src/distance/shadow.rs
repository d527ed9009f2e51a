//! The planet's shadow along a ray and the lit intervals that remain (Breyer & Zirr 2022, §3.1–3.2).
//!
//! For a star direction `ω` (sampled first), the shadow of a planet of radius `Rs` under
//! parallel light is the infinite cylinder of radius `Rs` about `ω` through the planet centre,
//! cut at the terminator plane `x·ω = 0` so that it does not extend into the lit side. With
//! `Rs` the planet's lowest elevation, the cylinder lies inside the true shadow, so cutting it
//! out of a ray never loses light. Its intersection with the atmospheric interval `I = [l1, l2]`
//! leaves at most two lit intervals A and B, in five cases (formulas.md §2.2).

use crate::math::cylinder::{CylinderHit, behind_plane, intersect_cylinder};
use crate::math::{DVec3, Ray};

/// How the shadow meets the atmospheric interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadowCase {
    /// 1: the shadow misses `I`: A = I.
    Unshadowed,
    /// 2: the shadow covers `I`: nothing is lit (the NEE sample is zero at no cost).
    FullyShadowed,
    /// 3: the shadow lies inside `I`: A = [l1, s0], B = [s1, l2].
    Inside,
    /// 4: the shadow covers the start of `I`: A = [s1, l2].
    CoversStart,
    /// 5: the shadow covers the end of `I`: A = [l1, s0].
    CoversEnd,
}

/// The lit parts of an atmospheric interval for one star direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LitIntervals {
    pub case: ShadowCase,
    /// Number of lit intervals (0, 1 or 2).
    pub count: usize,
    /// The intervals, in increasing order; only the first `count` are meaningful.
    pub intervals: [(f64, f64); 2],
}

/// The shadowed interval of the ray for star direction `axis` and cylinder radius `radius`:
/// `(s0, s1)` (possibly infinite), or `None` if the ray never enters the shadow.
pub fn shadow_interval(ray: &Ray, axis: DVec3, radius: f64) -> Option<(f64, f64)> {
    let (c0, c1) = match intersect_cylinder(ray, axis, radius) {
        CylinderHit::Miss => return None,
        CylinderHit::Inside => (f64::NEG_INFINITY, f64::INFINITY),
        CylinderHit::Span(a, b) => (a, b),
    };
    let (p0, p1) = behind_plane(ray, axis)?;
    let (s0, s1) = (c0.max(p0), c1.min(p1));
    (s1 > s0).then_some((s0, s1))
}

/// Cuts the shadow out of `[l1, l2]`.
pub fn lit_intervals(ray: &Ray, l1: f64, l2: f64, axis: DVec3, radius: f64) -> LitIntervals {
    let one = |case, a, b| LitIntervals {
        case,
        count: 1,
        intervals: [(a, b), (0.0, 0.0)],
    };
    let Some((s0, s1)) = shadow_interval(ray, axis, radius) else {
        return one(ShadowCase::Unshadowed, l1, l2);
    };
    if s1 <= l1 || s0 >= l2 {
        return one(ShadowCase::Unshadowed, l1, l2);
    }
    match (s0 > l1, s1 < l2) {
        (false, false) => LitIntervals {
            case: ShadowCase::FullyShadowed,
            count: 0,
            intervals: [(0.0, 0.0); 2],
        },
        (true, true) => LitIntervals {
            case: ShadowCase::Inside,
            count: 2,
            intervals: [(l1, s0), (s1, l2)],
        },
        (false, true) => one(ShadowCase::CoversStart, s1, l2),
        (true, false) => one(ShadowCase::CoversEnd, l1, s0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // A toy planet of radius 1000 m lit from +x: the shadow is |(y, z)| < 1000 with x < 0.
    const W: DVec3 = DVec3::X;
    const RC: f64 = 1000.0;

    fn ray(o: [f64; 3], d: [f64; 3]) -> Ray {
        Ray::new(DVec3::from_array(o), DVec3::from_array(d).normalize())
    }

    fn close(a: (f64, f64), b: (f64, f64)) -> bool {
        (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9
    }

    #[test]
    fn five_cases_with_hand_computed_intervals() {
        // Behind the terminator, crossing the cylinder at t = 2000 .. 4000.
        let r = ray([-500.0, -3000.0, 0.0], [0.0, 1.0, 0.0]);
        // 3: shadow inside I.
        let l = lit_intervals(&r, 0.0, 6000.0, W, RC);
        assert_eq!((l.case, l.count), (ShadowCase::Inside, 2));
        assert!(
            close(l.intervals[0], (0.0, 2000.0)) && close(l.intervals[1], (4000.0, 6000.0)),
            "{l:?}"
        );
        // 2: shadow covers I.
        let l = lit_intervals(&r, 2500.0, 3500.0, W, RC);
        assert_eq!((l.case, l.count), (ShadowCase::FullyShadowed, 0));
        // 4: covers the start.
        let l = lit_intervals(&r, 2500.0, 6000.0, W, RC);
        assert_eq!(l.case, ShadowCase::CoversStart);
        assert!(close(l.intervals[0], (4000.0, 6000.0)));
        // 5: covers the end.
        let l = lit_intervals(&r, 0.0, 3000.0, W, RC);
        assert_eq!(l.case, ShadowCase::CoversEnd);
        assert!(close(l.intervals[0], (0.0, 2000.0)));
        // 1: in front of the terminator plane there is no shadow.
        let front = ray([500.0, -3000.0, 0.0], [0.0, 1.0, 0.0]);
        let l = lit_intervals(&front, 0.0, 6000.0, W, RC);
        assert_eq!(l.case, ShadowCase::Unshadowed);
        assert!(close(l.intervals[0], (0.0, 6000.0)));
        // 1 again: the cylinder is crossed, but outside I.
        let l = lit_intervals(&r, 4500.0, 6000.0, W, RC);
        assert_eq!(l.case, ShadowCase::Unshadowed);
    }

    #[test]
    fn terminator_plane_bounds_the_cylinder() {
        // Along a diagonal, inside the cylinder for t in (0, ~2828) but behind the plane only
        // while x < 0, i.e. t < 707.1 (x = -500 + t/√2).
        let r = ray([-500.0, -500.0, 0.0], [1.0, 1.0, 0.0]);
        let (s0, s1) = shadow_interval(&r, W, RC).unwrap();
        assert!((s1 - 500.0 * 2f64.sqrt()).abs() < 1e-9, "{s0} {s1}");
    }

    #[test]
    fn ray_parallel_to_the_axis() {
        // Inside the cylinder everywhere, behind the plane until x = 0 at t = 5000.
        let r = ray([-5000.0, 500.0, 0.0], [1.0, 0.0, 0.0]);
        let l = lit_intervals(&r, 0.0, 8000.0, W, RC);
        assert_eq!(l.case, ShadowCase::CoversStart);
        assert!(close(l.intervals[0], (5000.0, 8000.0)), "{l:?}");
        // Away from the star, parallel: shadowed for all t > 0.
        let r = ray([-5000.0, 500.0, 0.0], [-1.0, 0.0, 0.0]);
        assert_eq!(lit_intervals(&r, 0.0, 8000.0, W, RC).case, ShadowCase::FullyShadowed);
        // Parallel outside the cylinder: unshadowed.
        let r = ray([-5000.0, 1500.0, 0.0], [1.0, 0.0, 0.0]);
        assert_eq!(lit_intervals(&r, 0.0, 8000.0, W, RC).case, ShadowCase::Unshadowed);
    }

    #[test]
    fn ray_starting_inside_the_shadow() {
        let r = ray([-500.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let l = lit_intervals(&r, 0.0, 5000.0, W, RC);
        assert_eq!(l.case, ShadowCase::CoversStart);
        assert!(close(l.intervals[0], (1000.0, 5000.0)));
    }

    #[test]
    fn camera_above_the_atmosphere() {
        // From 10 km out, I is the atmosphere's chord [8000, 12000]; the shadow (9000, 11000).
        let r = ray([-500.0, -10_000.0, 0.0], [0.0, 1.0, 0.0]);
        let l = lit_intervals(&r, 8000.0, 12_000.0, W, RC);
        assert_eq!(l.case, ShadowCase::Inside);
        assert!(close(l.intervals[0], (8000.0, 9000.0)) && close(l.intervals[1], (11_000.0, 12_000.0)));
    }
}
