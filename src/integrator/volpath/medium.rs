//! The path's scattering in the medium: at its collision on a segment, draw a new direction
//! from the direction mixture and update the throughput by `f/p` per wavelength.

use super::escape::PhaseVertex;
use super::segment::{Plan, Segment};
use super::state::{PathState, Tracer};
use crate::atmosphere::{Atmosphere, Columns, MAX_CONSTITUENTS};
use crate::math::Ray;
use crate::spectral::SampledSpectrum;
use std::ops::ControlFlow;

/// Scatters the path at distance `s` into segment `seg` (columns `col` up to it), with the
/// direction drawn from `u_dir`: `β ← β T f/p_hero`, `r ← r p/p_hero` with
/// `f = Σ_c σ_s,c ρ_c p_c(μ)` and `p` the collision density times the mixture's direction
/// density. Breaks where the hero sees no scattering or no collision density.
pub fn scatter(
    tracer: &Tracer,
    seg: &Segment,
    (s, col): (f64, Columns),
    plan: &Plan,
    u_dir: [f64; 2],
    path: &mut PathState,
) -> ControlFlow<()> {
    let Tracer { world, ps, .. } = *tracer;
    let atm = &world.atmosphere;
    let tau_full = seg.tau_full.expect("computed with the columns");
    let (ray, iv) = (seg.ray, seg.iv);
    let t = iv.t0 + s;
    let transmittance = Atmosphere::tau_from_columns(&col, &ps.k).exp_neg();
    let x = ray.at(t);
    let d = atm.densities(x.length());
    let (sigma_s, sigma_t) = Atmosphere::sigma_from_densities(&d, &ps.k);
    let p_ff = plan.collision.collision_density(t, sigma_t * transmittance, tau_full);
    if sigma_s[0] <= 0.0 || p_ff[0] <= 0.0 {
        return ControlFlow::Break(());
    }
    // Pick a constituent in proportion to its hero scattering, sample its phase (with a lobe
    // or the guide: from their mixture with it).
    let hero_scattering: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|i| ps.k.sigma_s[i][0] * d[i]);
    let shares = plan.mixture.shares(|| d);
    let (dir, mu) = plan.mixture.sample(
        world,
        x,
        ray.dir,
        shares,
        &hero_scattering[..ps.k.count],
        sigma_s[0],
        ps.wl.lambda[0],
        u_dir,
    );
    // Per wavelength: f = T σ_s,mix(μ); pdf = p_ff · p_phase,mix(μ) (with a lobe or the guide:
    // p_ff times the mixture's density, for every wavelength as hero).
    let mut f = SampledSpectrum::zero();
    for i in 0..ps.k.count {
        if d[i] > 0.0 {
            f += ps.k.sigma_s[i] * (atm.constituents[i].phase.eval(mu, &ps.wl) * d[i]);
        }
    }
    let p_dir = SampledSpectrum::from_fn(|k| if sigma_s[k] > 0.0 { f[k] / sigma_s[k] } else { 0.0 });
    let p_dir = plan.mixture.density(world, x, dir, shares, p_dir, sigma_s);
    let p = p_ff * p_dir;
    let th = &mut path.throughput;
    th.beta = th.beta * transmittance * f / p[0];
    th.r = th.r * p / p[0];
    path.prev = Some(PhaseVertex {
        ray,
        iv,
        t,
        sampler: plan.sampler,
        fine: plan.fine,
        p_b: p * plan.q,
        selection: plan.selection,
    });
    path.ray = Ray::new(x, dir);
    ControlFlow::Continue(())
}
