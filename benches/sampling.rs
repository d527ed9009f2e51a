//! Cost of a pixel sample's random numbers: the stream of one sample and its first 40 draws
//! (the Sobol dimensions and some past them), with `render.pixel_sampler` "sobol" and
//! "independent". A fig8 sample at 128 × 64 takes about 54 µs of a core with
//! the guided estimator and 15 µs with the baseline (`dusk compare`, 20 s on two cores).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dusk::sampling::PixelSampler;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("pixel_stream_40_draws");
    g.throughput(Throughput::Elements(1));
    for (name, sampler) in [
        ("sobol", PixelSampler::Sobol),
        ("independent", PixelSampler::Independent),
    ] {
        let mut i = 0u64;
        g.bench_function(name, |b| {
            b.iter(|| {
                i += 1;
                let mut st = sampler.stream(black_box(i % 8192), black_box(i / 8192), 7);
                (0..40).map(|_| st.uniform()).sum::<f64>()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
