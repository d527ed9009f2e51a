//! `dusk render` (whole, or a part) and `dusk merge`: the library renders and writes; this
//! maps the outcome to messages and exit codes.

use crate::cli::progress::Shown;
use crate::cli::{MergeArgs, RenderArgs};
use crate::{CliError, check_out, set_threads, warn};
use dusk::film::Film;
use dusk::film::sums::decomposition;
use dusk::output::check_writable;
use dusk::render::parts::{describe_ranges, part_range, render_part, write_part};
use dusk::render::{RenderOutcome, multiply_scattered_share, output_paths, render, write_outcome};
use dusk::scene::Scene;
use std::path::PathBuf;
use std::time::Instant;

/// The samples `[first, end)` a render command asks for (`--part` or a range), checked.
fn sample_range(a: &RenderArgs, spp: u32) -> Result<Option<(u32, u32)>, CliError> {
    Ok(match (a.part, a.samples_from, a.samples_to) {
        (Some((i, n)), _, _) => Some(part_range(spp, i, n).map_err(CliError::input)?),
        (None, None, None) => None,
        (None, from, to) => {
            let (from, to) = (from.unwrap_or(0), to.unwrap_or(spp));
            if to > spp {
                return Err(CliError::input(format!(
                    "--samples-to {to}: must not exceed the render's spp, {spp} (render.spp, --spp)"
                )));
            }
            if from >= to {
                return Err(CliError::input(format!(
                    "--samples-from {from} --samples-to {to}: the range is empty (allowed: 0 ≤ A < B ≤ {spp})"
                )));
            }
            Some((from, to))
        }
    })
}

/// The `dusk render` command.
pub fn run_render(a: RenderArgs) -> Result<(), CliError> {
    if let Some(t) = a.scene.threads {
        set_threads(t)?;
    }
    if let Some(out) = &a.out {
        check_out(out)?;
    }
    let scene = a
        .scene
        .load_with(|d| {
            if let Some(s) = a.spp {
                d.render.spp = s;
            }
            if let Some(w) = a.width {
                d.camera.width = w;
            }
            if let Some(h) = a.height {
                d.camera.height = h;
            }
        })
        .map_err(|e| CliError::input(e.0))?;
    warn(&scene);
    let spp = scene.render.spp;
    if let Some(range) = sample_range(&a, spp)? {
        return run_render_part(&scene, a.out, a.part, range);
    }
    let out = a.out.unwrap_or_else(|| "dusk".into());
    let (exr, png) = output_paths(&out);
    check_writable(&exr).map_err(CliError::input)?;
    check_writable(&png).map_err(CliError::input)?;

    let (w, h) = scene.camera.resolution();
    let start = Instant::now();
    // The radiance guide is built before the first pass, so that a signal during its build
    // stops at once (it keeps no work) instead of waiting for a whole first pass.
    scene.prepare();
    let shown = Shown::on_stderr();
    // Ctrl-C from here on keeps the passes done (a second one stops at once).
    dusk::interrupt::set_keeps_work(true);
    let film = render(&scene, Some(&shown));
    let seconds = start.elapsed().as_secs_f64();
    let outcome = RenderOutcome::of(&scene, &film);
    let written = write_outcome(&scene, &film, outcome, &out, seconds);
    // A signal during the render (or after its last pass) decides the exit status, whether or
    // not the images could be written.
    let signal = match outcome {
        RenderOutcome::Interrupted { signal, .. } => Some(signal),
        RenderOutcome::Complete => dusk::interrupt::requested(),
    };
    if let Some(sig) = signal {
        let name = dusk::interrupt::signal_name(sig);
        let what = match outcome {
            RenderOutcome::Interrupted { done, .. } => {
                format!("interrupted after {done} of {spp} spp ({seconds:.2} s)")
            }
            RenderOutcome::Complete => "the render was complete".to_string(),
        };
        let message = match (written, outcome) {
            (Ok(None), _) => format!("{name}: interrupted before the first sample pass was done; no output written"),
            (Ok(Some((exr, png))), RenderOutcome::Interrupted { done, .. }) => format!(
                "{name}: {what}; wrote {} and {} with the {done} spp done",
                exr.display(),
                png.display()
            ),
            (Ok(Some((exr, png))), RenderOutcome::Complete) => {
                format!("{name}: {what}; wrote {} and {}", exr.display(), png.display())
            }
            (Err(e), _) => format!("{name}: {what}; nothing written: {e}"),
        };
        return Err(CliError {
            message,
            code: (128 + sig) as u8,
        });
    }
    written.map_err(CliError::failure)?;
    let samples = scene.camera.pixel_count() as f64 * spp as f64;
    println!(
        "rendered {} ({w}x{h}, {spp} spp, {}) in {seconds:.2} s: {:.3} M samples/s; wrote {} and {}",
        scene.source,
        scene.integrator.sampler_and_estimator(),
        samples / seconds / 1e6,
        exr.display(),
        png.display()
    );
    if let Some(share) = multiply_scattered_share(&film) {
        println!(
            "light scattered more than once: {:.1} % of the scattered light's luminance (the lights seen directly \
             excluded; EXR layers direct.*, single.*, multiple.*)",
            100.0 * share
        );
    }
    Ok(())
}

/// `dusk render --part I/N` (or a sample range): the samples `[first, end)` into a partial EXR.
fn run_render_part(
    scene: &Scene,
    out: Option<PathBuf>,
    part: Option<(u32, u32)>,
    (first, end): (u32, u32),
) -> Result<(), CliError> {
    let out = out.unwrap_or_else(|| match part {
        Some((i, n)) => format!("dusk-part-{i}-of-{n}").into(),
        None => format!("dusk-samples-{first}-{end}").into(),
    });
    check_out(&out)?;
    let (exr, _) = output_paths(&out);
    check_writable(&exr).map_err(CliError::input)?;
    let (w, h) = scene.camera.resolution();
    let nodes = decomposition(first as u64, end as u64).len() as u64;
    if Film::check_budget(w, h, scene.integrator.has_layers(), nodes).is_err() {
        return Err(CliError::input(format!(
            "samples {first}..{end} of a {w}x{h} image: the part's sums ({nodes} tree nodes) would exceed the \
             {} GiB film budget; choose part boundaries at multiples of a larger power of two",
            dusk::film::FILM_MEMORY_BUDGET >> 30
        )));
    }
    let shown = Shown::on_stderr();
    let start = Instant::now();
    let film = render_part(scene, first, end, Some(&shown));
    let seconds = start.elapsed().as_secs_f64();
    write_part(scene, &film, &exr, (first, end), part, seconds).map_err(CliError::failure)?;
    let label = part.map_or(String::new(), |(i, n)| format!(", part {i}/{n}"));
    println!(
        "rendered {} ({w}x{h}, samples {first}..{end} of {} spp{label}) in {seconds:.2} s; wrote the partial {} \
         (dusk merge joins the parts)",
        scene.source,
        scene.render.spp,
        exr.display()
    );
    Ok(())
}

/// `dusk merge PARTS… --out PATH`.
pub fn run_merge(a: MergeArgs) -> Result<(), CliError> {
    if let Some(t) = a.threads {
        set_threads(t)?;
    }
    check_out(&a.out)?;
    let r = dusk::render::parts::merge(&a.parts, &a.out, a.allow_partial)?;
    if !r.missing.is_empty() {
        eprintln!(
            "warning: --allow-partial: {} of the render's {} spp are missing ({}); merged {} spp",
            r.render_spp - r.spp,
            r.render_spp,
            describe_ranges(&r.missing),
            r.spp
        );
    }
    println!(
        "merged {} parts ({}x{}, {} of {} spp, {:.2} s of rendering) in {:.2} s; wrote {} and {}",
        r.parts,
        r.width,
        r.height,
        r.spp,
        r.render_spp,
        r.render_seconds,
        r.merge_seconds,
        r.exr.display(),
        r.png.display()
    );
    Ok(())
}
