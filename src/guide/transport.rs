//! The guide's transport along a ray: the single-scattered radiance of the build (stepped over
//! the lit intervals, each step halved where the light or the density changes by more than e)
//! and the optical-depth estimates of the higher orders and the collision importance.

use crate::atmosphere::{Coefficients, MAX_CONSTITUENTS};
use crate::distance::shadow::lit_intervals;
use crate::math::float::opacity;
use crate::math::{DVec3, Ray};
use crate::spectral::{SampledSpectrum, SampledWavelengths};
use crate::world::World;

/// Steps per lit interval in the build's single scattering ([`single_scattered`]).
const SINGLE_STEPS: usize = 12;
/// A step of [`single_scattered`] thinner than this (hero opacity) is not halved for its
/// density.
const SPLIT_OPACITY: f64 = 1e-3;
/// How deep the halving of one step of [`single_scattered`] may go (up to 2⁴ pieces).
const SPLIT_DEPTH: u32 = 4;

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
pub(super) fn single_scattered_in(world: &World, ps: &Lanes, ray: &Ray, axis: DVec3, steps: usize) -> f64 {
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
pub(super) fn exponential_step(delta: f64, g0: f64, g1: f64) -> f64 {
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

/// The optical depth (at extinctions `k` per unit density) of `span = [ta, tb]` on `ray` from
/// the densities `ends` at its ends: each constituent's density taken as exponential in
/// distance between them (their logarithmic mean) — a guide's estimate, cheap beside a Chapman
/// column. Where the ray's closest approach to the centre lies inside (the density peaks
/// there, not at an end), or a density is 0 at one end only (a layer's edge): with `exact`,
/// the exact column (the guide's transport); without, the step split at the closest approach
/// (one more density) and a layer's edge taken by the mean of its ends (the collision
/// importance, whose exact columns cost as much as the rest of it together; it only shapes a
/// density that the weights divide out, so its error costs variance, never bias).
pub(super) fn approx_tau(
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
pub(super) fn log_mean_densities(
    da: &[f64; MAX_CONSTITUENTS],
    db: &[f64; MAX_CONSTITUENTS],
    n: usize,
) -> [f64; MAX_CONSTITUENTS] {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guide::grid::local_frame;
    use crate::guide::tests::{fig8, lanes_550, point};
    use crate::integrator::reference::{DiskRule, reference_single_spectrum};

    /// Lines of sight at −6°: (altitude, distance towards the star's azimuth, elevation, azimuth);
    /// the last starts lit 300 km towards the star, crosses the shadow's edge and ends on the ground.
    const LINES_AT_MINUS_6: &[(f64, f64, f64, f64)] = &[
        (1.0, 0.0, 90.0, 0.0),
        (1.0, 0.0, 5.0, 0.0),
        (1.0, 0.0, 2.0, 30.0),
        (1.0, 0.0, 20.0, 180.0),
        (10_000.0, 0.0, 0.0, 0.0),
        (30_000.0, 0.0, -3.0, 20.0),
        (30_000.0, 300e3, -20.0, 0.0),
    ];

    /// The ray of one of [`LINES_AT_MINUS_6`]: from `h` metres up, `dist` metres towards the
    /// star's azimuth, at elevation `el` and azimuth `az` (degrees, from the star's) in the local
    /// frame there.
    fn line_ray(world: &World, &(h, dist, el, az): &(f64, f64, f64, f64)) -> Ray {
        let x = point(world, h, dist / 6.371e6);
        let frame = local_frame(x.normalize(), world.lights()[0].direction());
        let (e, a) = (f64::to_radians(el), f64::to_radians(az));
        Ray::new(
            x,
            frame.to_world(DVec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin())),
        )
    }

    /// The build's single scattering (steps halved where a lane's light or the density changes by
    /// more than e, point star, `T★` from the column table) against the deterministic
    /// single-scattering reference on lines of sight at −6°, lit and partly shadowed, one of them
    /// ending on the ground: within 10 % with four lanes at 550 nm and at 440/520/600/680 nm (the
    /// halving must follow every lane's light). The line 5° up is the hard one: near the
    /// terminator the transmittance towards the star climbs twenty-fold inside one plain step.
    /// A guide only shapes the sampling, so its error costs variance, not bias; a wrong formula
    /// (phase, transmittance, shadow, a lane mixed up with another) would be off by far more.
    #[test]
    fn guide_quadrature_matches_the_reference() {
        let scene = fig8(-6.0);
        let world = &scene.world;
        let light = world.lights()[0];
        let s = light.direction();
        // One wavelength in all four lanes, and four different ones (a lane mixed up with the
        // hero would be off by the spectrum's slope).
        let spread = [440.0, 520.0, 600.0, 680.0];
        let spread_lanes = Lanes::at(world, spread);
        let mut checked = 0;
        for (ps, lambdas) in [(lanes_550(world), vec![550.0; 4]), (spread_lanes, spread.to_vec())] {
            for line in LINES_AT_MINUS_6 {
                let &(h, dist, el, az) = line;
                let ray = line_ray(world, line);
                let got = single_scattered(world, &ps, &ray, s);
                let want: f64 = reference_single_spectrum(world, &light, &ray, &lambdas, DiskRule::Point)
                    .iter()
                    .sum();
                assert!(want > 0.0, "line ({h} m, {dist} m, {el}°, {az}°) is dark");
                println!(
                    "line ({h} m, {dist} m, {el}°, {az}°) at {lambdas:?} nm: guide {got:e}, reference {want:e}, {:+.2} %",
                    100.0 * (got / want - 1.0)
                );
                assert!(
                    (got - want).abs() <= 0.1 * want,
                    "line ({h} m, {dist} m, {el}°, {az}°) at {lambdas:?} nm: guide {got:e}, reference {want:e}"
                );
                checked += 1;
            }
        }
        assert_eq!(checked, 14);
    }

    /// `exponential_step` against a fine midpoint rule of `∫₀^Δ g(s) e^{−s} ds`, `g` exponential
    /// between the ends (linear where one is 0), from thin to thick steps and from flat to steep
    /// ones; and finite where the ends are 300 orders of magnitude apart (a subnormal `T★` at one
    /// end), where the logarithm of their ratio overflows.
    #[test]
    fn exponential_step_matches_quadrature() {
        let quad = |delta: f64, g0: f64, g1: f64| {
            let n = 200_000;
            let h = delta / n as f64;
            (0..n)
                .map(|i| {
                    let s = (i as f64 + 0.5) * h;
                    let g = if g0 > 0.0 && g1 > 0.0 {
                        g0 * (g1 / g0).powf(s / delta)
                    } else {
                        g0 + (g1 - g0) * s / delta
                    };
                    g * (-s).exp() * h
                })
                .sum::<f64>()
        };
        for &delta in &[1e-7, 1e-3, 0.3, 2.0, 20.0] {
            for &(g0, g1) in &[(1.0, 1.0), (1.0, 3.0), (3.0, 1.0), (1e-6, 1.0), (0.0, 1.0), (1.0, 0.0)] {
                let got = exponential_step(delta, g0, g1);
                let want = quad(delta, g0, g1);
                assert!(
                    (got - want).abs() <= 1e-6 * want,
                    "Δ = {delta}, g = ({g0}, {g1}): {got:e} against {want:e}"
                );
            }
        }
        // With g0 = 1e-310 the exponent x = Δ − ln(g1/g0) is about −710 and the step is
        // Δ (g0 − g1 e^{−Δ})/x ≈ g1 e^{−Δ} Δ/|x| (a midpoint rule cannot follow 309 decades).
        let v = exponential_step(1.0, 1e-310, 0.1);
        let want = 0.1 * (-1.0f64).exp() / ((0.1f64).ln() - 1e-310f64.ln() - 1.0);
        assert!(
            v.is_finite() && (v - want).abs() <= 1e-9 * want,
            "{v:e} against {want:e}"
        );
        assert_eq!(exponential_step(0.0, 1.0, 2.0), 0.0);
        assert_eq!(exponential_step(1.0, 0.0, 0.0), 0.0);
    }

    /// The same stepping with 16 times the steps before the halving converges on the reference:
    /// within 1 % on every line at 440/520/600/680 nm, so the default's error is the coarse
    /// grid's, not a fault of the scheme; a biased step integral, a lane's optical depth taken at
    /// the wrong end of a step or a lane mixed up with another would not converge.
    #[test]
    fn guide_single_scattering_converges() {
        let scene = fig8(-6.0);
        let world = &scene.world;
        let light = world.lights()[0];
        let s = light.direction();
        let lambdas = [440.0, 520.0, 600.0, 680.0];
        let ps = Lanes::at(world, lambdas);
        for line in LINES_AT_MINUS_6 {
            let &(h, dist, el, az) = line;
            let ray = line_ray(world, line);
            let got = single_scattered_in(world, &ps, &ray, s, 16 * SINGLE_STEPS);
            let want: f64 = reference_single_spectrum(world, &light, &ray, &lambdas, DiskRule::Point)
                .iter()
                .sum();
            println!(
                "line ({h} m, {dist} m, {el}°, {az}°): {:+.3} %",
                100.0 * (got / want - 1.0)
            );
            assert!(
                want > 0.0 && (got - want).abs() <= 0.01 * want,
                "line ({h} m, {dist} m, {el}°, {az}°): {got:e} against {want:e}"
            );
        }
    }
}
