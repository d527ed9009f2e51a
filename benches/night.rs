//! The night sky: the cost of one path towards the zenith with and without the night sky's own
//! light (airglow emission sampled on every segment, the background on every escape), with the
//! Moon as a second light, and the scene build's light-selection estimate (one quadrature per
//! light).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dusk::integrator::{Integrator, PathSpectra};
use dusk::math::Ray;
use dusk::sampling::Stream;
use dusk::scene::Scene;
use dusk::spectral::SampledWavelengths;
use std::hint::black_box;

fn load(path: &str, extra: &[&str]) -> Scene {
    let o: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    Scene::load(Some(std::path::Path::new(path)), &o).unwrap()
}

fn path_cost(c: &mut Criterion) {
    let mut g = c.benchmark_group("night_path_zenith");
    g.throughput(Throughput::Elements(1));
    for (name, scene) in [
        (
            "dark-without-night-light",
            load(
                "scenes/night-dark.toml",
                &["night.airglow=false", "night.background=false"],
            ),
        ),
        ("dark-airglow-and-background", load("scenes/night-dark.toml", &[])),
        ("moon-and-sun", load("scenes/night-moon.toml", &[])),
    ] {
        let Integrator::Multiple(m) = &scene.integrator else {
            panic!("night scenes use multiple scattering")
        };
        let ray = Ray::new(scene.camera_position(), scene.view_direction(90.0, 0.0));
        let mut i = 0u64;
        g.bench_function(name, |b| {
            b.iter(|| {
                i += 1;
                let mut st = Stream::new(i, 0, 1);
                let ps = PathSpectra::new(&scene.world, SampledWavelengths::sample_visible(st.uniform()));
                black_box(m.radiance_of(&scene.world, &ray, &ps, &mut st))
            })
        });
    }
    g.finish();
}

/// Building a two-light scene (its light-selection weights need one single-scattering
/// quadrature per light) against the same scene with one light.
fn scene_build(c: &mut Criterion) {
    let text = std::fs::read_to_string("scenes/twilight-moonrise.toml").unwrap();
    let one = text.replace(
        "[[light]]\nkind = \"moon\"\nelevation_deg = 2.0\nazimuth_deg = 180.0\n",
        "",
    );
    assert_ne!(one, text);
    let mut g = c.benchmark_group("night_scene_build");
    g.sample_size(20);
    for (name, t) in [("one-light", &one), ("sun-and-moon", &text)] {
        let t = t.replace("estimator = \"guided\"", "estimator = \"baseline\"");
        g.bench_function(name, |b| {
            b.iter(|| black_box(Scene::from_str("s.toml", &t, &[]).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, path_cost, scene_build);
criterion_main!(benches);
