//! The render loop: tiles of 16×16 pixels on rayon, each pixel's samples drawn from streams
//! seeded by `(pixel index, sample index, seed)`, so the image is bit-identical for any
//! thread count. The film picks each path's wavelengths and files its radiance by layer; the
//! scene's integrator computes it.

use crate::film::exr_io::write_exr;
use crate::film::tonemap::write_tonemapped_png;
use crate::film::{Film, PixelStats, sample_to_rgb};
use crate::integrator::PathSpectra;
use crate::sampling::Stream;
use crate::scene::Scene;
use indicatif::ProgressBar;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

const TILE: u32 = 16;

/// One pixel's statistics: the total and, for a layered film, each layer.
type PixelAccum = (PixelStats, [PixelStats; 3]);

/// Adds samples `first..end` (per pixel) of the scene to `film`. Calling it for consecutive
/// ranges gives the same image as one call for the whole range.
pub fn render_samples(scene: &Scene, film: &mut Film, first: u32, end: u32, progress: Option<&ProgressBar>) {
    let camera = &scene.camera;
    let (w, h) = camera.resolution();
    assert_eq!((w, h), (film.width, film.height), "film and camera sizes differ");
    let seed = scene.render.seed;
    let layered = film.layers.is_some();
    let tiles_x = w.div_ceil(TILE);
    let tiles: Vec<u64> = (0..tiles_x as u64 * h.div_ceil(TILE) as u64).collect();
    let film_ref = &*film;
    let results: Vec<(u64, Vec<PixelAccum>)> = tiles
        .par_iter()
        .map(|&tile| {
            let (tx, ty) = tile_origin(tile, tiles_x);
            let mut out = Vec::with_capacity((TILE * TILE) as usize);
            for y in ty..(ty + TILE).min(h) {
                for x in tx..(tx + TILE).min(w) {
                    let index = y as usize * w as usize + x as usize;
                    let mut stats = film_ref.pixels[index];
                    let mut layers = film_ref
                        .layers
                        .as_ref()
                        .map_or([PixelStats::default(); 3], |l| l[index]);
                    for s in first..end {
                        let mut st = Stream::new(index as u64, s as u64, seed);
                        let u_film = st.uniform2();
                        let wl = film_ref.sample_wavelengths(st.uniform());
                        let l = camera.generate_ray(x, y, u_film).map(|ray| {
                            let ps = PathSpectra::new(&scene.world, wl);
                            scene.integrator.radiance(&scene.world, &ray, &ps, &mut st)
                        });
                        let rgb = l.map_or([0.0; 3], |l| sample_to_rgb(&wl, l.total));
                        debug_assert!(rgb.iter().all(|v| v.is_finite()), "non-finite pixel sample {rgb:?}");
                        stats.add(rgb);
                        if layered {
                            let parts = l.map_or([[0.0; 3]; 3], |l| {
                                [l.layers.direct, l.layers.single, l.layers.multiple].map(|v| sample_to_rgb(&wl, v))
                            });
                            for (acc, v) in layers.iter_mut().zip(parts) {
                                acc.add(v);
                            }
                        }
                    }
                    out.push((stats, layers));
                }
            }
            if let Some(p) = progress {
                p.inc(1);
            }
            (tile, out)
        })
        .collect();
    for (tile, stats) in results {
        let (tx, ty) = tile_origin(tile, tiles_x);
        let mut i = 0;
        for y in ty..(ty + TILE).min(h) {
            for x in tx..(tx + TILE).min(w) {
                let index = y as usize * w as usize + x as usize;
                film.pixels[index] = stats[i].0;
                if let Some(l) = film.layers.as_mut() {
                    l[index] = stats[i].1;
                }
                i += 1;
            }
        }
    }
}

/// The top-left pixel of a tile.
fn tile_origin(tile: u64, tiles_x: u32) -> (u32, u32) {
    (
        (tile % tiles_x as u64) as u32 * TILE,
        (tile / tiles_x as u64) as u32 * TILE,
    )
}

/// Number of tiles of an image (for progress bars).
pub fn tile_count(width: u32, height: u32) -> u64 {
    width.div_ceil(TILE) as u64 * height.div_ceil(TILE) as u64
}

/// Renders the scene at its `render.spp`.
pub fn render(scene: &Scene, progress: Option<&ProgressBar>) -> Film {
    let mut film = scene.film();
    render_samples(scene, &mut film, 0, scene.render.spp, progress);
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
    let max_depth = match &scene.integrator {
        crate::integrator::Integrator::Multiple(m) => m.max_depth.to_string(),
        crate::integrator::Integrator::Single(_) => "1".to_string(),
    };
    let meta = [
        ("scene", scene.source.clone()),
        ("scene_toml", scene.to_toml()),
        ("sampler", scene.integrator.sampler().name().to_string()),
        ("integrator", scene.integrator.kind().name().to_string()),
        ("max_depth", max_depth),
        ("spp", scene.render.spp.to_string()),
        ("seed", scene.render.seed.to_string()),
        ("render_seconds", format!("{seconds:.3}")),
        (
            "units",
            "linear Rec.709 (sRGB) primaries from CIE XYZ; Y = radiance for a flat spectrum".to_string(),
        ),
    ];
    write_exr(film, &exr, &meta)?;
    write_tonemapped_png(&png, film.width, film.height, &film.rgb(), scene.render.exposure_ev)?;
    Ok((exr, png))
}

/// The share of a layered film's luminance that was scattered more than once, of all the
/// scattered light (the directly seen lights excluded); `None` without layers or light.
pub fn multiply_scattered_share(film: &Film) -> Option<f64> {
    let [_, single, multiple] = film.layer_luminance()?;
    (single + multiple > 0.0).then(|| multiple / (single + multiple))
}
