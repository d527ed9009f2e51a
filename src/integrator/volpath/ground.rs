//! The path on the ground: it passed the segment (probability `(1 − a_d) T`), takes NEE of a
//! light at the ground point, and bounces (cosine-distributed, or mixed with the guide's light
//! on a horizontal surface).

use super::segment::Segment;
use super::state::{PathState, Tracer, add};
use crate::integrator::Layers;
use crate::integrator::mixture::DirectionMixture;
use crate::math::Ray;
use crate::math::frame::Frame;
use crate::sampling::Stream;
use crate::sampling::warp::sample_cosine_hemisphere;
use std::f64::consts::PI;
use std::ops::ControlFlow;

/// Reflects the path at the end of its segment `seg` (passed with probability `pass · T`): NEE of a light from the ground point, then the bounce, drawing two
/// pairs of uniform numbers from `st`. Breaks where a guided bounce goes below the horizon.
pub fn reflect(
    tracer: &Tracer,
    mixture: &DirectionMixture,
    seg: &Segment,
    pass: f64,
    path: &mut PathState,
    st: &mut Stream,
    out: &mut Layers,
) -> ControlFlow<()> {
    let Tracer {
        world, ps, settings, ..
    } = *tracer;
    let mis = settings.mis;
    let tau_full = seg.tau_full.expect("computed with the columns");
    let albedo = world.ground.albedo();
    let th = &mut path.throughput;
    // No collision on this segment: probability (1 − a_d) T_k for each hero k.
    let tr = tau_full.exp_neg();
    th.beta *= tr / (pass * tr[0]);
    th.r = th.r * tr / tr[0];
    let (x, n) = world.ground.surface_frame(seg.ray.at(seg.iv.t1));
    let (omega_u, u_bounce) = (st.uniform2(), st.uniform2());
    let (li, pmf, omega) = world.sample_light(omega_u);
    let cos = omega.dot(n);
    if cos > 0.0 {
        let to_light = Ray::new(x, omega);
        let tau_light = world.atmosphere.optical_depth_to_space(&to_light, &ps.k);
        let c = th.beta * tau_light.exp_neg() * ps.irradiance[li] * (albedo / PI * cos / (pmf * mis.combine(th.r)));
        add(out, path.depth, c);
    }
    // The bounce: cosine-distributed, or (share α_g, at a guided vertex) from the guide's light
    // on a horizontal surface, one-sample MIS of the two
    // (`cos/π / ((1 − α_g) cos/π + α_g p_g)`; the same for every wavelength).
    let cosine = |u: [f64; 2]| Frame::from_z(n).to_world(sample_cosine_hemisphere(u)).normalize();
    let dir = match mixture.guide {
        Some((table, a_g)) if a_g > 0.0 => {
            let dir = if u_bounce[0] < a_g {
                let u0 = (u_bounce[0] / a_g).min(1.0 - f64::EPSILON);
                table.sample_ground(world, x, [u0, u_bounce[1]])
            } else {
                let u0 = ((u_bounce[0] - a_g) / (1.0 - a_g)).clamp(0.0, 1.0 - f64::EPSILON);
                cosine([u0, u_bounce[1]])
            };
            let cos = dir.dot(n);
            if !(cos > 0.0) {
                return ControlFlow::Break(());
            }
            let p = (1.0 - a_g) * cos / PI + a_g * table.pdf_ground(world, x, dir);
            th.beta *= albedo * (cos / PI) / p;
            dir
        }
        _ => {
            th.beta *= albedo;
            cosine(u_bounce)
        }
    };
    path.ray = Ray::new(x, dir);
    // A light seen by a ground bounce is left to the ground NEE.
    path.prev = None;
    ControlFlow::Continue(())
}
