//! Ray/sphere intersection for spheres centred on the planet centre, and clipping of a ray
//! segment to a spherical shell.
//!
//! Stable form after Haines, Guenther and Akenine-Möller, "Precision improvements for
//! ray/sphere intersection", Ray Tracing Gems ch. 7 (2019): the discriminant is built from the
//! distance of the line to the centre (the impact parameter `p`) as `(r - p)(r + p)`, and the
//! two roots as `c/q` and `q` with `q = b + sign(b)·sqrt(D)`, which never subtracts nearly
//! equal numbers. All lengths in metres.

/// Roots `t0 <= t1` of `|x(t)| = radius` for a ray whose origin has radius `r0` and zenith
/// cosine `mu0` (`mu0 = d·o/|o|`); `None` when the line misses the sphere. A tangent ray
/// returns `t0 == t1`.
#[inline]
pub fn intersect_sphere_r_mu(r0: f64, mu0: f64, radius: f64) -> Option<(f64, f64)> {
    // Impact parameter p = r0 sin(theta) and the half-coefficient b = -r0 mu0 of
    // t² - 2 b t + c = 0.
    let sin2 = ((1.0 - mu0) * (1.0 + mu0)).max(0.0);
    let p = r0 * sin2.sqrt();
    let disc = (radius - p) * (radius + p);
    if disc < 0.0 {
        return None;
    }
    let b = -r0 * mu0;
    let c = (r0 - radius) * (r0 + radius);
    let q = b + disc.sqrt().copysign(b);
    if q == 0.0 {
        // Origin at the centre-facing tangent point with b = 0 and D = 0.
        return Some((0.0, 0.0));
    }
    let (a, z) = (c / q, q);
    Some(if a <= z { (a, z) } else { (z, a) })
}

/// Roots `t0 <= t1` of the ray `origin + t dir` with the sphere of `radius` about the planet
/// centre (`dir` a unit vector); `None` on a miss.
#[inline]
pub fn intersect_sphere(ray: &super::Ray, radius: f64) -> Option<(f64, f64)> {
    let (r0, mu0) = ray.origin_radius_mu();
    intersect_sphere_r_mu(r0, mu0, radius)
}

/// Appends to `out` every `t` strictly inside `(t0, t1)` where the ray from radius `r0` with
/// zenith cosine `mu0` crosses (or touches) one of the spheres of `radii`, and its periapsis
/// `t = −r0 μ0` (where the radius is least) if inside: between consecutive such points the
/// radius is monotone and stays inside one shell, so any function of altitude that is smooth
/// within each shell is smooth along the ray. Roots from [`intersect_sphere_r_mu`] (stable).
pub fn radius_crossings(r0: f64, mu0: f64, radii: &[f64], t0: f64, t1: f64, out: &mut Vec<f64>) {
    let inside = |t: f64| t > t0 && t < t1;
    let tp = -r0 * mu0;
    if inside(tp) {
        out.push(tp);
    }
    for &r in radii {
        if let Some((a, b)) = intersect_sphere_r_mu(r0, mu0, r) {
            out.extend([a, b].into_iter().filter(|&t| inside(t)));
        }
    }
}

/// The parts of `[t0, t1]` along which the ray's radius lies in `[r_lo, r_hi]`: at most two
/// intervals (a ray can leave a shell inwards and come back). `r_lo` may be 0 and `r_hi` may be
/// infinite. Returns the count and the intervals.
pub fn clip_to_shell(r0: f64, mu0: f64, t0: f64, t1: f64, r_lo: f64, r_hi: f64) -> (usize, [(f64, f64); 2]) {
    let mut out = [(0.0, 0.0); 2];
    if t1 <= t0 {
        return (0, out);
    }
    // Inside the outer sphere.
    let (mut a, mut b) = (t0, t1);
    if r_hi.is_finite() {
        match intersect_sphere_r_mu(r0, mu0, r_hi) {
            None => return (0, out),
            Some((h0, h1)) => {
                a = a.max(h0);
                b = b.min(h1);
            }
        }
        if b <= a {
            return (0, out);
        }
    }
    // Outside the inner sphere: remove (i0, i1).
    if r_lo > 0.0
        && let Some((i0, i1)) = intersect_sphere_r_mu(r0, mu0, r_lo)
    {
        let mut n = 0;
        if i0 > a {
            out[n] = (a, i0.min(b));
            n += 1;
        }
        if i1 < b {
            out[n] = (i1.max(a), b);
            n += 1;
        }
        return (n, out);
    }
    out[0] = (a, b);
    (1, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{DVec3, Ray};
    use proptest::prelude::*;

    const R: f64 = 6_371_000.0;

    #[test]
    fn ground_ray_looking_up_hits_top_once_ahead() {
        let ray = Ray::new(DVec3::new(0.0, 0.0, R + 1.0), DVec3::Z);
        let (t0, t1) = intersect_sphere(&ray, R + 100_000.0).unwrap();
        assert!(t0 < 0.0);
        assert!((t1 - 99_999.0).abs() < 1e-6);
    }

    #[test]
    fn grazing_ray_is_tangent() {
        // Horizontal ray at 1 km: tangent to the sphere of radius R + 1000.
        let ray = Ray::new(DVec3::new(0.0, 0.0, R + 1000.0), DVec3::X);
        let (t0, t1) = intersect_sphere(&ray, R + 1000.0).unwrap();
        assert!(t0.abs() < 1e-6 && t1.abs() < 1e-6, "{t0} {t1}");
        // A sphere one millimetre lower is missed.
        assert!(intersect_sphere(&ray, R + 999.999).is_none());
        // The top of the atmosphere at 100 km is hit at sqrt((R+100km)² - (R+1km)²).
        let (_, t) = intersect_sphere(&ray, R + 100_000.0).unwrap();
        let want = ((R + 100_000.0f64).powi(2) - (R + 1000.0f64).powi(2)).sqrt();
        assert!((t - want).abs() < 1e-6, "{t} {want}");
    }

    #[test]
    fn shell_clip_splits_a_ray_through_the_inner_sphere() {
        // From 100 km straight down through the planet.
        let (n, iv) = clip_to_shell(R + 100_000.0, -1.0, 0.0, 1e8, R, R + 60_000.0);
        assert_eq!(n, 2);
        assert!((iv[0].0 - 40_000.0).abs() < 1e-6 && (iv[0].1 - 100_000.0).abs() < 1e-6);
        assert!((iv[1].0 - (100_000.0 + 2.0 * R)).abs() < 1e-4);
    }

    proptest! {
        #[test]
        fn hits_lie_on_the_sphere(h in 0.0f64..3.0e6, mu in -1.0f64..1.0, rad in 1.0e6f64..1.0e7) {
            let r0 = R + h;
            if let Some((t0, t1)) = intersect_sphere_r_mu(r0, mu, rad) {
                for t in [t0, t1] {
                    let r2 = r0 * r0 + t * (2.0 * r0 * mu + t);
                    let rel = (r2.sqrt() - rad).abs() / rad;
                    prop_assert!(rel < 1e-9, "t={t} r={} want {rad}", r2.sqrt());
                }
                prop_assert!(t0 <= t1);
            } else {
                // A miss: the closest approach lies outside the sphere.
                let p = r0 * (1.0 - mu * mu).sqrt();
                prop_assert!(p >= rad * (1.0 - 1e-12));
            }
        }
    }
}
