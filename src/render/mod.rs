//! The render loop: rows of pixels on rayon, each pixel's samples drawn from streams seeded by
//! `(pixel index, sample index, seed)` and summed pairwise over one fixed tree of sample
//! indices ([`crate::film::sums`]), so the image is bit-identical for any thread count and for
//! any split of the sample indices into parts rendered apart and merged. The film picks each
//! path's wavelengths and files its radiance by layer; the scene's integrator computes it.

pub mod parts;

use crate::film::exr_io::write_exr;
pub use crate::film::sums::pass_ranges;
use crate::film::sums::{SumStack, VALUES_LAYERED, decomposition, push_node};
use crate::film::tonemap::write_tonemapped_png;
use crate::film::{Film, sample_to_rgb};
use crate::integrator::PathSpectra;
use crate::progress::Progress;
use crate::scene::Scene;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Adds samples `first..end` (per pixel) of the scene to `film`, which must be empty or end at
/// `first`. Calling it for consecutive ranges gives the same image as one call for the whole
/// range; a film started at `first > 0` holds a part of a render, for [`crate::film::partial`].
/// Progress advances by one per row.
///
/// When an interruption is requested ([`crate::interrupt`]) the pass is abandoned: `film` is
/// left as it was and `false` returned; otherwise `true`.
pub fn render_samples(scene: &Scene, film: &mut Film, first: u32, end: u32, progress: Option<&dyn Progress>) -> bool {
    let camera = &scene.camera;
    let (w, h) = camera.resolution();
    assert_eq!((w, h), (film.width, film.height), "film and camera sizes differ");
    assert!(first <= end, "samples {first}..{end}");
    assert!(
        film.sums.end().is_none_or(|e| e == first as u64),
        "render_samples continues a film where it ended"
    );
    let seed = scene.render.seed;
    let pixel_sampler = scene.render.pixel_sampler;
    let layered = film.layers.is_some();
    let k = film.values_per_sample();

    // The decomposition after this pass, shared by every pixel.
    let old_nodes = film.sums.nodes.clone();
    let mut nodes = old_nodes.clone();
    for n in decomposition(first as u64, end as u64) {
        push_node(&mut nodes, n);
    }
    let stride = nodes.len() * k;
    let mut values = vec![0.0; w as usize * h as usize * stride];

    // Each row: every pixel continues its decomposition one sample at a time.
    let film_ref = &*film;
    let abandoned = std::sync::atomic::AtomicBool::new(false);
    values
        .par_chunks_mut((w as usize * stride).max(1))
        .enumerate()
        .for_each_init(
            || SumStack::new(k),
            |stack, (y, row)| {
                let y = y as u32;
                for x in 0..w {
                    if crate::interrupt::requested().is_some() {
                        abandoned.store(true, std::sync::atomic::Ordering::Relaxed);
                        return;
                    }
                    let index = y as usize * w as usize + x as usize;
                    stack.load(&old_nodes, film_ref.sums.pixel(index));
                    for s in first..end {
                        let mut st = pixel_sampler.stream(index as u64, s as u64, seed);
                        let u_film = st.uniform2();
                        let wl = film_ref.sample_wavelengths(st.uniform());
                        let l = camera.generate_ray(x, y, u_film).map(|ray| {
                            let ps = PathSpectra::new(&scene.world, wl);
                            scene.integrator.radiance(&scene.world, &ray, &ps, &mut st)
                        });
                        let mut v = [0.0; VALUES_LAYERED];
                        let rgb = l.map_or([0.0; 3], |l| sample_to_rgb(&wl, l.total));
                        debug_assert!(rgb.iter().all(|v| v.is_finite()), "non-finite pixel sample {rgb:?}");
                        put_value(&mut v, 0, rgb);
                        if layered {
                            let parts = l.map_or([[0.0; 3]; 3], |l| {
                                [l.layers.direct, l.layers.single, l.layers.multiple].map(|v| sample_to_rgb(&wl, v))
                            });
                            for (j, part) in parts.into_iter().enumerate() {
                                put_value(&mut v, 1 + j, part);
                            }
                        }
                        stack.push(crate::film::sums::Node::leaf(s as u64), &v[..k]);
                    }
                    debug_assert_eq!(stack.nodes, nodes);
                    row[x as usize * stride..(x as usize + 1) * stride].copy_from_slice(&stack.values);
                }
                if let Some(p) = progress {
                    p.advance(1);
                }
            },
        );
    if abandoned.into_inner() {
        return false;
    }
    film.sums.nodes = nodes;
    film.sums.values = values;
    film.resolve();
    true
}

/// Writes one sample's value and its square into slot `slot` (0: total, 1–3: layers) of `v`.
#[inline]
fn put_value(v: &mut [f64; VALUES_LAYERED], slot: usize, rgb: [f64; 3]) {
    let o = 6 * slot;
    v[o..o + 3].copy_from_slice(&rgb);
    for c in 0..3 {
        v[o + 3 + c] = rgb[c] * rgb[c];
    }
}

/// Units of progress of a render (rows), for progress bars.
pub fn progress_len(_width: u32, height: u32) -> u64 {
    height as u64
}

/// Renders the scene at its `render.spp`, in the passes of [`pass_ranges`]. When an
/// interruption is requested the current pass is abandoned and the film holds the passes
/// done (`film.sums.samples()` of them per pixel; none if the first pass was not done).
/// Progress is one stage, "render", counting the rows of every pass.
pub fn render(scene: &Scene, progress: Option<&dyn Progress>) -> Film {
    let mut film = scene.film();
    let passes = pass_ranges(scene.render.spp);
    if let Some(p) = progress {
        let rows = progress_len(scene.camera.width, scene.camera.height) * passes.len() as u64;
        p.start("render", rows, "rows");
    }
    for (first, end) in passes {
        if !render_samples(scene, &mut film, first, end, progress) {
            break;
        }
    }
    if let Some(p) = progress {
        p.finish();
    }
    film
}

/// How a render ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RenderOutcome {
    /// Every sample was rendered.
    Complete,
    /// Stopped by `signal` ([`crate::interrupt`]) after the passes of `done` of the render's
    /// spp (0: not even the first pass).
    Interrupted { done: u32, signal: i32 },
}

impl RenderOutcome {
    /// How [`render`]'s `film` of `scene` ended.
    pub fn of(scene: &Scene, film: &Film) -> RenderOutcome {
        let done = film.sums.samples() as u32;
        if done >= scene.render.spp {
            RenderOutcome::Complete
        } else {
            let signal = crate::interrupt::requested().unwrap_or(2);
            RenderOutcome::Interrupted { done, signal }
        }
    }
}

/// Writes the images of a render that ended with `outcome` for `--out PATH`: a complete
/// render's as [`write_images`]; an interrupted one's as the render of the `done` spp it holds
/// (which it is, sample for sample), its metadata saying so; nothing (`Ok(None)`) when no pass
/// was done.
pub fn write_outcome(
    scene: &Scene,
    film: &Film,
    outcome: RenderOutcome,
    out: &Path,
    seconds: f64,
) -> Result<Option<(PathBuf, PathBuf)>, String> {
    match outcome {
        RenderOutcome::Complete => write_images(scene, film, out, seconds).map(Some),
        RenderOutcome::Interrupted { done: 0, .. } => Ok(None),
        RenderOutcome::Interrupted { done, signal } => {
            let partial = scene.with_seed_and_spp(scene.render.seed, done);
            let mut meta = image_metadata(&partial, seconds);
            let name = crate::interrupt::signal_name(signal);
            meta.push((
                "interrupted",
                format!("{name} after {done} of {} spp", scene.render.spp),
            ));
            write_images_with(film, out, &meta, scene.render.exposure_ev).map(Some)
        }
    }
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

/// The metadata of a render's EXR (`dusk.<key>`): scene, its TOML, sampler, integrator,
/// maximal depth, spp, seed, seconds and units.
pub fn image_metadata(scene: &Scene, seconds: f64) -> Vec<(&'static str, String)> {
    let max_depth = match &scene.integrator {
        crate::integrator::Integrator::Multiple(m) => m.max_depth.to_string(),
        crate::integrator::Integrator::Single(_) => "1".to_string(),
    };
    let mut meta = vec![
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
    if let Some(text) = scene.sun_position_text() {
        meta.push(("sun_position", text));
    }
    if scene.world.lights().len() > 1 {
        meta.push(("lights", scene.lights_text()));
    }
    meta
}

/// Writes the EXR (with metadata) and the tone-mapped PNG of a rendered film.
pub fn write_images(scene: &Scene, film: &Film, out: &Path, seconds: f64) -> Result<(PathBuf, PathBuf), String> {
    write_images_with(film, out, &image_metadata(scene, seconds), scene.render.exposure_ev)
}

/// Writes `PATH.exr` with `metadata` and `PATH.png` at `exposure_ev` for `--out PATH`.
pub fn write_images_with(
    film: &Film,
    out: &Path,
    metadata: &[(&str, String)],
    exposure_ev: f64,
) -> Result<(PathBuf, PathBuf), String> {
    let (exr, png) = output_paths(out);
    // Both or neither: a failure on the PNG leaves the previous EXR in place.
    let batch = crate::output::Batch::begin();
    write_exr(film, &exr, metadata)?;
    write_tonemapped_png(&png, film.width, film.height, &film.rgb(), exposure_ev)?;
    batch.commit()?;
    Ok((exr, png))
}

/// The share of a layered film's luminance that was scattered more than once, of all the
/// scattered light (the directly seen lights excluded); `None` without layers or light.
pub fn multiply_scattered_share(film: &Film) -> Option<f64> {
    let [_, single, multiple] = film.layer_luminance()?;
    (single + multiple > 0.0).then(|| multiple / (single + multiple))
}
