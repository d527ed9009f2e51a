//! One phase-function sample (direction and pdf) for each phase function.

use criterion::{Criterion, criterion_group, criterion_main};
use dusk::math::DVec3;
use dusk::phase::PhaseFunction;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let dir = DVec3::new(0.3, 0.4, 0.5).normalize();
    for (name, p) in [
        ("rayleigh", PhaseFunction::Rayleigh),
        ("henyey_greenstein", PhaseFunction::HenyeyGreenstein { g: 0.76 }),
        ("cornette_shanks", PhaseFunction::CornetteShanks { g: 0.76 }),
        ("liu", PhaseFunction::Liu { g: 0.76 }),
    ] {
        c.bench_function(&format!("phase_sample_{name}"), |b| {
            let mut u = 0.1234f64;
            b.iter(|| {
                u = (u + 0.618_033_988_749_895).fract();
                p.sample(black_box(dir), [u, 1.0 - u], 550.0)
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
