//! Cost of one single-scattering spectral sample (star direction, distance, NEE, hero
//! wavelengths) for each distance sampler on the Fig. 5 scene, over the equirectangular
//! camera rays of a 64×64 image (so all shadow cases are mixed as in a render).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dusk::distance::DistanceSamplerKind;
use dusk::integrator::single::single_scattering;
use dusk::integrator::{Integrator, PathSpectra};
use dusk::sampling::Stream;
use dusk::scene::Scene;
use dusk::spectral::SampledWavelengths;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("single_scattering_sample");
    g.throughput(Throughput::Elements(1));
    for kind in DistanceSamplerKind::ALL {
        let scene = Scene::load(
            Some(std::path::Path::new("scenes/fig5.toml")),
            &[
                format!("render.distance={}", kind.name()),
                "camera.width=64".into(),
                "camera.height=64".into(),
            ],
        )
        .unwrap();
        let cam = scene.camera;
        let Integrator::Single(settings) = scene.integrator else {
            panic!("fig5 is a single-scattering scene")
        };
        let rays: Vec<_> = (0..64 * 64)
            .filter_map(|i| cam.generate_ray(i % 64, i / 64, [0.5, 0.5]))
            .collect();
        let mut i = 0u64;
        g.bench_function(kind.name(), |b| {
            b.iter(|| {
                i += 1;
                let mut st = Stream::new(i, 0, 1);
                let ray = &rays[(i as usize * 7919) % rays.len()];
                let wl = SampledWavelengths::sample_visible(st.uniform());
                let ps = PathSpectra::new(&scene.world, wl);
                black_box(single_scattering(&scene.world, &settings, black_box(ray), &ps, &mut st))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
