//! The render loop: tiles of 16×16 pixels on rayon, each pixel's samples drawn from streams
//! seeded by `(pixel index, sample index, seed)`, so the image is bit-identical for any
//! thread count. Also the `dusk render` command: scene, output checks, progress, images.

use crate::CliError;
use crate::camera::Camera;
use crate::cli::RenderArgs;
use crate::film::exr_io::write_exr;
use crate::film::png_io::check_writable;
use crate::film::tonemap::write_tonemapped_png;
use crate::film::{Film, PixelStats, sample_to_rgb};
use crate::integrator::PathSpectra;
use crate::integrator::multiple::multiple_scattering;
use crate::integrator::single::single_scattering;
use crate::sampling::Stream;
use crate::scene::IntegratorKind;
use crate::scene::Scene;
use crate::spectral::SampledWavelengths;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

const TILE: u32 = 16;

/// Adds samples `first..end` (per pixel) of the scene to `film`. Calling it for consecutive
/// ranges gives the same image as one call for the whole range. With the multiple-scattering
/// integrator the film's `single` layer receives the once-scattered part.
pub fn render_samples(scene: &Scene, film: &mut Film, first: u32, end: u32, progress: Option<&ProgressBar>) {
    let camera = Camera::from_scene(scene);
    let (w, h) = camera.resolution();
    assert_eq!((w, h), (film.width, film.height), "film and camera sizes differ");
    let seed = scene.file.render.seed;
    let mono = scene.file.render.wavelength_nm;
    let multiple = scene.file.render.integrator == IntegratorKind::Multiple;
    if multiple && film.single.is_none() {
        film.single = Some(vec![PixelStats::default(); film.pixels.len()]);
    }
    let tiles_x = w.div_ceil(TILE);
    let tiles: Vec<u32> = (0..tiles_x * h.div_ceil(TILE)).collect();
    let film_ref = &*film;
    let results: Vec<(u32, Vec<(PixelStats, PixelStats)>)> = tiles
        .par_iter()
        .map(|&tile| {
            let (tx, ty) = (tile % tiles_x * TILE, tile / tiles_x * TILE);
            let mut out = Vec::with_capacity((TILE * TILE) as usize);
            for y in ty..(ty + TILE).min(h) {
                for x in tx..(tx + TILE).min(w) {
                    let index = (y * w + x) as usize;
                    let mut stats = film_ref.pixels[index];
                    let mut single = film_ref.single.as_ref().map_or(PixelStats::default(), |s| s[index]);
                    for s in first..end {
                        let mut st = Stream::new(index as u64, s as u64, seed);
                        let u_film = st.uniform2();
                        let u_lambda = st.uniform();
                        let wl = match mono {
                            Some(l) => SampledWavelengths::monochromatic(l),
                            None => SampledWavelengths::sample_visible(u_lambda),
                        };
                        let (rgb, rgb_single) = match camera.generate_ray(x, y, u_film) {
                            Some(ray) => {
                                let ps = PathSpectra::new(scene, wl);
                                if multiple {
                                    let l = multiple_scattering(scene, &ray, &ps, &mut st);
                                    (sample_to_rgb(&wl, l.total), sample_to_rgb(&wl, l.single))
                                } else {
                                    let l = sample_to_rgb(&wl, single_scattering(scene, &ray, &ps, &mut st));
                                    (l, l)
                                }
                            }
                            None => ([0.0; 3], [0.0; 3]),
                        };
                        debug_assert!(rgb.iter().all(|v| v.is_finite()), "non-finite pixel sample {rgb:?}");
                        stats.add(rgb);
                        if multiple {
                            single.add(rgb_single);
                        }
                    }
                    out.push((stats, single));
                }
            }
            if let Some(p) = progress {
                p.inc(1);
            }
            (tile, out)
        })
        .collect();
    for (tile, stats) in results {
        let (tx, ty) = (tile % tiles_x * TILE, tile / tiles_x * TILE);
        let mut i = 0;
        for y in ty..(ty + TILE).min(h) {
            for x in tx..(tx + TILE).min(w) {
                let index = (y * w + x) as usize;
                film.pixels[index] = stats[i].0;
                if let Some(s) = film.single.as_mut() {
                    s[index] = stats[i].1;
                }
                i += 1;
            }
        }
    }
}

/// Number of tiles of an image (for progress bars).
pub fn tile_count(width: u32, height: u32) -> u64 {
    (width.div_ceil(TILE) * height.div_ceil(TILE)) as u64
}

/// Renders the scene at its `render.spp`.
pub fn render(scene: &Scene, progress: Option<&ProgressBar>) -> Film {
    let c = &scene.file.camera;
    let mut film = Film::new(c.width, c.height);
    render_samples(scene, &mut film, 0, scene.file.render.spp, progress);
    film
}

/// `PATH.exr` and `PATH.png` for `--out PATH` (a trailing `.exr` or `.png` is dropped).
pub fn output_paths(out: &Path) -> (PathBuf, PathBuf) {
    let s = out.to_string_lossy();
    let base = s
        .strip_suffix(".exr")
        .or_else(|| s.strip_suffix(".png"))
        .unwrap_or(&s)
        .to_string();
    (
        PathBuf::from(format!("{base}.exr")),
        PathBuf::from(format!("{base}.png")),
    )
}

/// Writes the EXR (with metadata) and the tone-mapped PNG of a rendered film.
pub fn write_images(scene: &Scene, film: &Film, out: &Path, seconds: f64) -> Result<(PathBuf, PathBuf), String> {
    let (exr, png) = output_paths(out);
    let r = &scene.file.render;
    let scene_toml = toml::to_string(&scene.file).unwrap_or_default();
    let meta = [
        ("scene", scene.source.clone()),
        ("scene_toml", scene_toml),
        ("sampler", scene.sampler.name().to_string()),
        ("integrator", format!("{:?}", r.integrator).to_lowercase()),
        ("max_depth", r.max_depth.to_string()),
        ("spp", r.spp.to_string()),
        ("seed", r.seed.to_string()),
        ("render_seconds", format!("{seconds:.3}")),
        (
            "units",
            "linear Rec.709 (sRGB) primaries from CIE XYZ; Y = radiance for a flat spectrum".to_string(),
        ),
    ];
    write_exr(film, &exr, &meta)?;
    write_tonemapped_png(&png, film.width, film.height, &film.rgb(), r.exposure_ev)?;
    Ok((exr, png))
}

/// The `dusk render` command.
pub fn run_cli(a: RenderArgs) -> Result<(), CliError> {
    if let Some(t) = a.scene.threads {
        crate::set_threads(t)?;
    }
    let mut overrides = a.scene.overrides();
    if let Some(s) = a.spp {
        overrides.push(format!("render.spp={s}"));
    }
    if let Some(w) = a.width {
        overrides.push(format!("camera.width={w}"));
    }
    if let Some(h) = a.height {
        overrides.push(format!("camera.height={h}"));
    }
    let scene = Scene::load(a.scene.scene.as_deref(), &overrides).map_err(|e| CliError::input(e.0))?;
    let (exr, png) = output_paths(&a.out);
    check_writable(&exr).map_err(CliError::input)?;
    check_writable(&png).map_err(CliError::input)?;

    let c = &scene.file.camera;
    let bar = ProgressBar::new(tile_count(c.width, c.height));
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} tiles, {elapsed} elapsed, {eta} left")
            .expect("valid template"),
    );
    let start = Instant::now();
    let film = render(&scene, Some(&bar));
    let seconds = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    write_images(&scene, &film, &a.out, seconds).map_err(CliError::failure)?;
    let samples = c.width as u64 * c.height as u64 * scene.file.render.spp as u64;
    println!(
        "rendered {} ({}x{}, {} spp, {}) in {:.2} s: {:.3} M samples/s; wrote {} and {}",
        scene.source,
        c.width,
        c.height,
        scene.file.render.spp,
        scene.sampler,
        seconds,
        samples as f64 / seconds / 1e6,
        exr.display(),
        png.display()
    );
    if let Some(single) = &film.single {
        use crate::film::tonemap::luminance;
        let total: f64 = film.pixels.iter().map(|p| luminance(p.mean)).sum();
        let once: f64 = single.iter().map(|p| luminance(p.mean)).sum();
        if total > 0.0 {
            println!(
                "light scattered more than once: {:.1} % of the image's luminance (EXR layers single.*, multiple.*)",
                100.0 * (1.0 - once / total)
            );
        }
    }
    Ok(())
}
