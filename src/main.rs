//! The `dusk` binary: parses the command line, calls the library, reports errors.
//! Bad input (flags, scene keys, values) exits with status 2 and one clear message.

mod cli;

use clap::Parser;
use cli::{Cli, Command, CompareArgs, ConvergeArgs, ProbeArgs, RenderArgs, SceneArgs, StudyArgs, TonemapArgs};
use dusk::film::png_io::check_writable;
use dusk::render::{multiply_scattered_share, output_paths, render, tile_count, write_images};
use dusk::scene::Scene;
use indicatif::{ProgressBar, ProgressStyle};
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Probe(a) => run_probe(a),
        Command::Render(a) => run_render(a),
        Command::Converge(a) => run_converge(a),
        Command::Compare(a) => run_compare(a),
        Command::Tonemap(a) => run_tonemap(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", e.message);
            ExitCode::from(e.code)
        }
    }
}

fn load(args: &SceneArgs) -> Result<Scene, dusk::CliError> {
    if let Some(t) = args.threads {
        dusk::set_threads(t)?;
    }
    Scene::load(args.scene.as_deref(), &args.overrides()).map_err(|e| dusk::CliError::input(e.0))
}

/// The `dusk render` command.
fn run_render(a: RenderArgs) -> Result<(), dusk::CliError> {
    if let Some(t) = a.scene.threads {
        dusk::set_threads(t)?;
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
    let scene = Scene::load(a.scene.scene.as_deref(), &overrides).map_err(|e| dusk::CliError::input(e.0))?;
    let (exr, png) = output_paths(&a.out);
    check_writable(&exr).map_err(dusk::CliError::input)?;
    check_writable(&png).map_err(dusk::CliError::input)?;

    let (w, h) = scene.camera.resolution();
    let bar = ProgressBar::new(tile_count(w, h));
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} tiles, {elapsed} elapsed, {eta} left")
            .expect("valid template"),
    );
    let start = Instant::now();
    let film = render(&scene, Some(&bar));
    let seconds = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    write_images(&scene, &film, &a.out, seconds).map_err(dusk::CliError::failure)?;
    let spp = scene.render.spp;
    let samples = scene.camera.pixel_count() as f64 * spp as f64;
    println!(
        "rendered {} ({w}x{h}, {spp} spp, {}) in {seconds:.2} s: {:.3} M samples/s; wrote {} and {}",
        scene.source,
        scene.integrator.sampler(),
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

fn run_probe(a: ProbeArgs) -> Result<(), dusk::CliError> {
    let scene = load(&a.scene)?;
    if !(360.0..=830.0).contains(&a.wavelength) {
        return Err(dusk::CliError::input(format!(
            "--wavelength {}: must be between 360 and 830 nm",
            a.wavelength
        )));
    }
    if !a.azimuth.is_finite() {
        return Err(dusk::CliError::input(format!(
            "--azimuth {}: must be a finite number of degrees",
            a.azimuth
        )));
    }
    if !(-90.0..=90.0).contains(&a.elevation) {
        return Err(dusk::CliError::input(format!(
            "--elevation {}: must be between -90 and 90 degrees",
            a.elevation
        )));
    }
    if a.samples == 0 {
        return Err(dusk::CliError::input("--samples 0: must be at least 1".to_string()));
    }
    let r = dusk::probe::probe(&scene, a.elevation, a.azimuth, a.wavelength, a.samples);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r).expect("probe result serialises"));
    } else {
        println!("scene      {}", scene.source);
        println!(
            "view       elevation {}°, azimuth {}° from the star, {} nm",
            r.elevation_deg, r.azimuth_deg, r.wavelength_nm
        );
        println!(
            "radiance   {:.6e} ± {:.2e} (1 stderr) {}",
            r.radiance, r.stderr, r.units
        );
        match r.reference {
            Some(v) => println!("reference  {v:.6e}"),
            None => println!("reference  none (no deterministic reference for multiple scattering)"),
        }
        println!("samples    {} in {:.3} s with {}", r.samples, r.seconds, r.sampler);
    }
    Ok(())
}

/// The study's scene at its requested size, and its samplers.
fn study_setup(s: &StudyArgs) -> Result<(Scene, Vec<dusk::distance::DistanceSamplerKind>), dusk::CliError> {
    let samplers = dusk::study::parse_samplers(&s.samplers).map_err(dusk::CliError::input)?;
    let mut a = s.scene.clone();
    if let Some(w) = s.width {
        a.set.push(format!("camera.width={w}"));
    }
    if let Some(h) = s.height {
        a.set.push(format!("camera.height={h}"));
    }
    Ok((load(&a)?, samplers))
}

fn run_converge(a: ConvergeArgs) -> Result<(), dusk::CliError> {
    if a.max_spp == 0 {
        return Err(dusk::CliError::input("--max-spp 0: must be at least 1".to_string()));
    }
    let (scene, samplers) = study_setup(&a.study)?;
    let s = dusk::study::converge::converge(&scene, &samplers, a.max_spp, &a.out, a.study.reference.as_deref())
        .map_err(dusk::CliError::failure)?;
    println!(
        "convergence study of {} ({}x{}), baseline {}, target MAE {:.4e}",
        s.scene, s.width, s.height, s.baseline, s.target_mae
    );
    println!(
        "{:<14} {:>6} {:>9} {:>11} {:>13} {:>9} {:>9} {:>11}",
        "technique", "spp", "seconds", "MAE", "t(target) s", "speed-up", "cost/spp", "efficiency"
    );
    for t in &s.techniques {
        println!(
            "{:<14} {:>6} {:>9.2} {:>11.4e} {:>12.2}{} {:>9.2} {:>9.3} {:>11.2}",
            t.technique,
            t.spp,
            t.seconds,
            t.mae,
            t.time_to_error,
            if t.extrapolated { "*" } else { " " },
            t.time_to_error_speedup,
            t.cost_per_sample_ratio,
            t.efficiency_ratio
        );
    }
    println!(
        "(* extrapolated with MAE ∝ time^-1/2) wrote {}/convergence.csv, convergence.svg, convergence.png, summary.json",
        a.out.display()
    );
    Ok(())
}

fn run_compare(a: CompareArgs) -> Result<(), dusk::CliError> {
    if a.seconds.is_nan() || a.seconds <= 0.0 {
        return Err(dusk::CliError::input(format!(
            "--seconds {}: must be positive",
            a.seconds
        )));
    }
    let (scene, samplers) = study_setup(&a.study)?;
    let entries = dusk::study::compare::compare(&scene, &samplers, a.seconds, &a.out, a.study.reference.as_deref())
        .map_err(dusk::CliError::failure)?;
    for e in &entries {
        println!(
            "{:<14} {:>6} spp in {:>6.2} s: MAE {:.4e}, RMSE {:.4e}, firefly share {:.3}",
            e.technique, e.spp, e.seconds, e.mae, e.rmse, e.firefly_share
        );
    }
    println!(
        "wrote {}/compare.png, compare.json and one EXR per technique",
        a.out.display()
    );
    Ok(())
}

fn run_tonemap(a: TonemapArgs) -> Result<(), dusk::CliError> {
    if !a.exposure_ev.is_finite() {
        return Err(dusk::CliError::input(format!(
            "--exposure-ev {}: must be a finite number",
            a.exposure_ev
        )));
    }
    let (w, h, rgb) = dusk::film::exr_io::read_exr_rgb(&a.input).map_err(dusk::CliError::input)?;
    let out = a.out.clone().unwrap_or_else(|| a.input.with_extension("png"));
    dusk::film::tonemap::write_tonemapped_png(&out, w, h, &rgb, a.exposure_ev).map_err(dusk::CliError::failure)?;
    println!(
        "wrote {} ({w}x{h}, exposure {:+} EV from automatic)",
        out.display(),
        a.exposure_ev
    );
    Ok(())
}
