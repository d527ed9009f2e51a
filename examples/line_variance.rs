//! Per-path statistics of the multiple-scattering estimators on one line of sight, as an image
//! samples it: hero wavelengths over the visible (not one wavelength, as `dusk probe` does), each
//! path's estimate weighted by the CIE ȳ at its wavelengths, split into single and multiple
//! scattering. It prints, per estimator, the mean, the relative standard deviation per path of
//! the total and of each part, the cost per path and the efficiency 1/(relative variance × time
//! per path), and how heavy the multiple scattering's tail is: the share of its variance carried
//! by the paths with the largest 0.1 % and 1 % of squared deviations. With
//! `--set render.wavelength_nm=NM` every path is at that one wavelength (its radiance, as a
//! monochromatic render's pixel gets it; not comparable with the ȳ-weighted figures).
//! The tool behind the README's spectral band analysis.
//!
//! ```text
//! cargo run --release --example line_variance -- SCENE PATHS ELEVATION AZIMUTH [ESTIMATORS] [--set KEY=VALUE]...
//! cargo run --release --example line_variance -- scenes/fig8.toml 40000 7 0 baseline,guided
//! cargo run --release --example line_variance -- scenes/fig8.toml 40000 5 0 guided --set render.wavelength_nm=650 --set render.max_depth=2
//! ```
//!
//! Elevation and azimuth in degrees (azimuth from the star's). One thread; the guide is built
//! before the clock starts.

use dusk::integrator::PathSpectra;
use dusk::math::Ray;
use dusk::sampling::Stream;
use dusk::scene::Scene;
use dusk::spectral::{SampledSpectrum, SampledWavelengths};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: line_variance SCENE PATHS ELEVATION AZIMUTH [ESTIMATORS] [--set KEY=VALUE]...";
    let positional: Vec<&String> = args.iter().take_while(|a| *a != "--set").collect();
    if positional.len() < 4 {
        eprintln!("{usage}");
        std::process::exit(2);
    }
    let number = |i: usize, what: &str| -> f64 {
        positional[i].parse().unwrap_or_else(|_| {
            eprintln!("{what} must be a number, got {:?}\n{usage}", positional[i]);
            std::process::exit(2)
        })
    };
    let paths = number(1, "PATHS") as u64;
    let (elevation, azimuth) = (number(2, "ELEVATION"), number(3, "AZIMUTH"));
    let estimators = positional.get(4).map_or("baseline,guided", |s| s.as_str());
    let overrides: Vec<String> = args
        .iter()
        .skip_while(|a| *a != "--set")
        .filter(|a| *a != "--set")
        .cloned()
        .collect();
    if paths < 2 {
        eprintln!("PATHS must be at least 2");
        std::process::exit(2);
    }
    // One thread, so that the time per path is one core's.
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()
        .expect("the first and only thread pool");
    for est in estimators.split(',') {
        let mut o = overrides.clone();
        o.push(format!("render.ms_estimator={est}"));
        let scene = Scene::load(Some(std::path::Path::new(positional[0].as_str())), &o).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        });
        scene.prepare();
        let ray = Ray::new(scene.camera_position(), scene.view_direction(elevation, azimuth));
        let start = Instant::now();
        // The total, the single and the multiple scattering of each path.
        let values: Vec<[f64; 3]> = (0..paths)
            .map(|i| {
                let mut st = Stream::new(i, 1, 1);
                let u = st.uniform();
                let wl = match scene.render.wavelength_nm {
                    Some(nm) => SampledWavelengths::monochromatic(nm),
                    None => SampledWavelengths::sample_visible(u),
                };
                let ps = PathSpectra::new(&scene.world, wl);
                let r = scene.integrator.radiance(&scene.world, &ray, &ps, &mut st);
                let y = |x: SampledSpectrum| {
                    if wl.is_monochromatic() {
                        return x[0];
                    }
                    (0..4)
                        .map(|l| x[l] * dusk::spectral::table::cie_xyz(wl.lambda[l])[1] / wl.pdf[l])
                        .sum::<f64>()
                        / 4.0
                };
                [y(r.total), y(r.layers.single), y(r.layers.multiple)]
            })
            .collect();
        let per_path = start.elapsed().as_secs_f64() / paths as f64;
        let n = paths as f64;
        let mean = |k: usize| values.iter().map(|v| v[k]).sum::<f64>() / n;
        let sq_dev = |k: usize| -> Vec<f64> {
            let m = mean(k);
            values.iter().map(|v| (v[k] - m).powi(2)).collect()
        };
        // Relative standard deviation per path (0 for a part that is 0 on every path).
        let rel = |k: usize| {
            let sd = (sq_dev(k).iter().sum::<f64>() / (n - 1.0)).sqrt();
            if sd > 0.0 { sd / mean(k) } else { 0.0 }
        };
        let total = rel(0);
        println!(
            "{est}: mean {:.4e}, relative std per path {total:.3} (single {:.3e}: {:.3}, multiple {:.3e}: {:.3}), \
             {:.1} µs a path, efficiency {:.3e}",
            mean(0),
            mean(1),
            rel(1),
            mean(2),
            rel(2),
            1e6 * per_path,
            1.0 / (total * total * per_path)
        );
        let mut dev = sq_dev(2);
        dev.sort_by(|a, b| b.total_cmp(a));
        let all: f64 = dev.iter().sum();
        let top = |f: f64| dev[..((n * f).ceil() as usize).max(1)].iter().sum::<f64>() / all;
        if all > 0.0 {
            println!(
                "  multiple scattering's variance: {:.3} in the top 0.1 % of paths, {:.3} in the top 1 %",
                top(0.001),
                top(0.01)
            );
        } else {
            println!("  no multiple scattering on this line");
        }
    }
}
