//! Twilight multiple scattering: the radiance guide's precomputation (seconds; the table's
//! memory is printed) and the cost of one path at −12° towards the zenith for each
//! multiple-scattering estimator (`render.ms_estimator`), hero wavelengths over the visible;
//! one sample of each photometric figure of a twilight sweep; and the star's optical depth
//! from a point, by Chapman columns and from the atmosphere's column table (what the product
//! sampler's piece edges take).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dusk::guide::{GuideResolution, RadianceGuide};
use dusk::integrator::{Integrator, MsEstimator, PathSpectra};
use dusk::math::{DVec3, Ray};
use dusk::sampling::Stream;
use dusk::scene::Scene;
use dusk::spectral::SampledWavelengths;
use std::hint::black_box;

fn fig8(extra: &[&str]) -> Scene {
    let mut o = vec!["star.elevation_deg=-12".to_string()];
    o.extend(extra.iter().map(|s| s.to_string()));
    Scene::load(Some(std::path::Path::new("scenes/fig8.toml")), &o).unwrap()
}

fn guide_build(c: &mut Criterion) {
    let scene = fig8(&[]);
    let mut g = c.benchmark_group("guide_build");
    g.sample_size(10);
    for (name, res) in [
        (
            "small-10x24x16x8",
            GuideResolution {
                altitudes: 10,
                star_angles: 24,
                cosines: 16,
                azimuths: 8,
            },
        ),
        ("default-16x48x32x12", GuideResolution::default()),
    ] {
        let table = RadianceGuide::build(&scene.world, [550.0; 4], res);
        println!("guide {name}: {:.2} MiB", table.bytes() as f64 / (1 << 20) as f64);
        g.bench_function(name, |b| {
            b.iter(|| black_box(RadianceGuide::build(&scene.world, [450.0, 500.0, 550.0, 600.0], res)))
        });
    }
    g.finish();
}

fn path_cost(c: &mut Criterion) {
    let mut g = c.benchmark_group("twilight_path_minus12_zenith");
    g.throughput(Throughput::Elements(1));
    for est in MsEstimator::ALL {
        let scene = fig8(&[&format!("render.ms_estimator={}", est.name())]);
        let Integrator::Multiple(m) = &scene.integrator else {
            panic!("fig8 is a multiple-scattering scene")
        };
        let ray = Ray::new(scene.camera_position(), scene.view_direction(90.0, 0.0));
        let mut i = 0u64;
        g.bench_function(est.name(), |b| {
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

/// One sample of each photometric figure of a `dusk twilight` step at −12° (twilight
/// estimator): zenith luminance/colour/V, and horizontal illuminance (a cosine-weighted sky
/// path plus the disk's NEE).
fn photometry_sample(c: &mut Criterion) {
    use dusk::photometry::estimate::{illuminance_sample, sky_sample};
    let scene = fig8(&["render.experimental.estimator=\"twilight\""]);
    let zenith = scene.view_direction(90.0, 0.0);
    let mut g = c.benchmark_group("twilight_photometry_minus12");
    g.throughput(Throughput::Elements(1));
    let mut i = 0u64;
    g.bench_function("zenith_sample", |b| {
        b.iter(|| {
            i += 1;
            black_box(sky_sample(&scene, zenith, 1, i))
        })
    });
    g.bench_function("illuminance_sample", |b| {
        b.iter(|| {
            i += 1;
            black_box(illuminance_sample(&scene, i))
        })
    });
    g.finish();
}

/// The star's optical depth from 20 km up along a ray just above the horizon (the full model's
/// five constituents, four wavelengths): exact Chapman columns against the column table.
fn star_optical_depth(c: &mut Criterion) {
    let scene = fig8(&[]);
    let atm = &scene.world.atmosphere;
    let k = atm.coefficients(&SampledWavelengths::sample_visible(0.3));
    let x = DVec3::new(0.0, 0.0, atm.planet_radius + 20_000.0);
    let dir = DVec3::new((1.0f64 - 0.02 * 0.02).sqrt(), 0.0, -0.02);
    // Build the table outside the timing.
    black_box(atm.optical_depth_to_space_estimate(x, dir, &k));
    let mut g = c.benchmark_group("star_optical_depth");
    g.bench_function("chapman_columns", |b| {
        b.iter(|| black_box(atm.optical_depth_to_space(&Ray::new(black_box(x), dir), &k)))
    });
    g.bench_function("column_table", |b| {
        b.iter(|| black_box(atm.optical_depth_to_space_estimate(black_box(x), dir, &k)))
    });
    g.finish();
}

criterion_group!(benches, guide_build, path_cost, photometry_sample, star_optical_depth);
criterion_main!(benches);
