//! Optical depth of one segment at four wavelengths and one distance inversion, in the simple
//! (one exponential layer, Rayleigh + Mie) model of the paper's Fig. 1.

use criterion::{Criterion, criterion_group, criterion_main};
use dusk::atmosphere::{Atmosphere, Constituent, DensityProfile, MAX_CONSTITUENTS, SpectralCoefficient};
use dusk::math::{DVec3, Ray};
use dusk::phase::PhaseFunction;
use dusk::spectral::SampledWavelengths;
use std::hint::black_box;

fn simple() -> Atmosphere {
    let r = 6_371_000.0;
    Atmosphere {
        planet_radius: r,
        top_radius: r + 100_000.0,
        constituents: vec![Constituent {
            name: "air".into(),
            profile: DensityProfile::exponential(8_500.0),
            scattering: Some(SpectralCoefficient::Rayleigh {
                number_density_m3: 2.547_43e25,
            }),
            absorption: None,
            phase: PhaseFunction::Rayleigh,
            emission: None,
        }],
        column_table: Default::default(),
    }
}

fn bench(c: &mut Criterion) {
    let atm = simple();
    let wl = SampledWavelengths::sample_visible(0.3);
    let k = atm.coefficients(&wl);
    let dir = DVec3::new(0.995, 0.0, 0.0998).normalize();
    let ray = Ray::new(DVec3::new(0.0, 0.0, atm.planet_radius + 10.0), dir);
    // The ray leaves through the top: its segment ends where it exits the top sphere.
    let (r0, mu0) = ray.origin_radius_mu();
    let (t_in, t_out) = atm.shell_interval_r_mu(r0, mu0).unwrap();
    let iv = (t_in.max(0.0), t_out);
    c.bench_function("optical_depth_segment_4_wavelengths", |b| {
        b.iter(|| atm.optical_depth(black_box(&ray), black_box(iv.0), black_box(iv.1), &k))
    });
    let w: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|i| if i < k.count { k.sigma_t[i][0] } else { 0.0 });
    let total = atm.optical_depth(&ray, iv.0, iv.1, &k)[0];
    c.bench_function("invert_optical_depth", |b| {
        b.iter(|| atm.invert(black_box(&ray), iv.0, iv.1, black_box(0.37 * total), &w))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
