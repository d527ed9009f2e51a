//! The `dusk` binary: parses the command line, calls the library, reports errors.
//! Bad input (flags, scene keys, values) exits with status 2 and one clear message.

mod cli;

use clap::Parser;
use cli::{
    Cli, Command, CompareArgs, ConvergeArgs, MergeArgs, ProbeArgs, RenderArgs, SceneArgs, StudyArgs, TonemapArgs,
    TwilightArgs,
};
use dusk::film::Film;
use dusk::film::sums::decomposition;
use dusk::output::check_writable;
use dusk::progress::Progress;
use dusk::render::parts::{describe_ranges, part_range, render_part, write_part};
use dusk::render::{multiply_scattered_share, output_paths, render, write_images};
use dusk::scene::Scene;
use std::process::ExitCode;
use std::time::Instant;

/// An error of a command: a message and the exit status (2 for bad input, 1 for a failure
/// while working, 128 + the signal when interrupted).
#[derive(Debug)]
pub struct CliError {
    pub message: String,
    pub code: u8,
}

impl CliError {
    /// Bad input: exit status 2.
    pub fn input(message: String) -> Self {
        CliError { message, code: 2 }
    }
    /// A failure while working (I/O): exit status 1.
    pub fn failure(message: String) -> Self {
        CliError { message, code: 1 }
    }
}

impl From<dusk::render::parts::MergeError> for CliError {
    fn from(e: dusk::render::parts::MergeError) -> Self {
        use dusk::render::parts::MergeError;
        match e {
            MergeError::Input(m) => CliError::input(m),
            MergeError::Failure(m) => CliError::failure(m),
        }
    }
}

/// Sets the worker thread count of the global pool (once per process).
fn set_threads(n: usize) -> Result<(), CliError> {
    if n == 0 {
        return Err(CliError::input("--threads 0: must be at least 1".to_string()));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global()
        .map_err(|e| CliError::failure(format!("cannot start {n} threads: {e}")))
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => return clap_error(e),
    };
    install_signal_handler();
    let result = match cli.command {
        Command::Probe(a) => run_probe(a),
        Command::Render(a) => run_render(a),
        Command::Converge(a) => run_converge(a),
        Command::Compare(a) => run_compare(a),
        Command::Tonemap(a) => run_tonemap(a),
        Command::Merge(a) => run_merge(a),
        Command::Twilight(a) => run_twilight(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // Interrupted: the message says what was kept.
        Err(e) if e.code >= 128 => {
            eprintln!("{}", e.message);
            ExitCode::from(e.code)
        }
        Err(e) => {
            eprintln!("error: {}", e.message);
            ExitCode::from(e.code)
        }
    }
}

/// A command-line error as one line (clap's own runs to several: the error, a tip, the usage),
/// exit status 2; help and version print as clap writes them, exit 0.
fn clap_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        // clap's own status: 0 for help and version, 2 for help shown in place of a command.
        let _ = e.print();
        return ExitCode::from(e.exit_code() as u8);
    }
    let text = e.render().to_string();
    let mut parts: Vec<String> = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.is_empty() || line.starts_with("Usage:") || line.starts_with("For more information") {
            continue;
        }
        parts.push(line.trim_start_matches("error: ").to_string());
    }
    eprintln!("error: {}; see dusk --help", parts.join("; "));
    ExitCode::from(2)
}

/// SIGINT and SIGTERM: during `render`, the first asks the render to stop after the samples
/// done so far and write them; any other (and a second one) removes every temporary output
/// and exits at once with 128 + the signal.
fn install_signal_handler() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        for sig in signals.forever() {
            let name = dusk::interrupt::signal_name(sig);
            if dusk::interrupt::keeps_work() && dusk::interrupt::requested().is_none() {
                dusk::interrupt::request(sig);
                eprintln!("\n{name}: stopping; the samples done so far will be written (again to stop at once)");
            } else {
                dusk::output::abandon_all();
                eprintln!("\n{name}: stopped; no output written");
                std::process::exit(128 + sig);
            }
        }
    });
}

/// `--out PATH` must name a file (without extension), not a directory.
fn check_out(out: &std::path::Path) -> Result<(), CliError> {
    let s = out.to_string_lossy();
    if s.is_empty() || s.ends_with('/') || out.is_dir() || out.file_name().is_none() {
        return Err(CliError::input(format!(
            "--out {s}: names a directory; give a file path without extension, e.g. {}dusk",
            if s.ends_with('/') || s.is_empty() {
                s.to_string()
            } else {
                format!("{s}/")
            }
        )));
    }
    Ok(())
}

/// Prints the scene's warnings (one line each) on stderr.
fn warn(scene: &Scene) {
    for w in scene.warnings() {
        eprintln!("warning: {}: {w}", scene.source);
    }
}

fn load(args: &SceneArgs) -> Result<Scene, CliError> {
    if let Some(t) = args.threads {
        set_threads(t)?;
    }
    let scene = Scene::load(args.scene.as_deref(), &args.overrides()).map_err(|e| CliError::input(e.0))?;
    warn(&scene);
    Ok(scene)
}

/// The `dusk render` command.
fn run_render(a: RenderArgs) -> Result<(), CliError> {
    if let Some(t) = a.scene.threads {
        set_threads(t)?;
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
    if let Some(out) = &a.out {
        check_out(out)?;
    }
    let scene = Scene::load(a.scene.scene.as_deref(), &overrides).map_err(|e| CliError::input(e.0))?;
    warn(&scene);
    let spp = scene.render.spp;

    // A part: which samples, checked before any work.
    let range = match (a.part, a.samples_from, a.samples_to) {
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
    };
    if let Some((first, end)) = range {
        return run_render_part(&scene, a.out, a.part, (first, end));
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
    let shown = cli::progress::Shown::on_stderr();
    // Ctrl-C from here on keeps the passes done (a second one stops at once).
    dusk::interrupt::set_keeps_work(true);
    let film = render(&scene, Some(&shown));
    let seconds = start.elapsed().as_secs_f64();
    let done = film.sums.samples() as u32;
    if done < spp {
        let sig = dusk::interrupt::requested().unwrap_or(2);
        let name = dusk::interrupt::signal_name(sig);
        if done == 0 {
            return Err(CliError {
                message: format!("{name}: interrupted before the first sample pass was done; no output written"),
                code: (128 + sig) as u8,
            });
        }
        // The image of the samples done is the image of a render of that many.
        let partial = scene.with_seed_and_spp(scene.render.seed, done);
        let mut meta = dusk::render::image_metadata(&partial, seconds);
        meta.push(("interrupted", format!("{name} after {done} of {spp} spp")));
        dusk::render::write_images_with(&film, &out, &meta, scene.render.exposure_ev).map_err(CliError::failure)?;
        return Err(CliError {
            message: format!(
                "{name}: interrupted after {done} of {spp} spp ({seconds:.2} s); wrote {} and {} with the {done} spp done",
                exr.display(),
                png.display()
            ),
            code: (128 + sig) as u8,
        });
    }
    write_images(&scene, &film, &out, seconds).map_err(CliError::failure)?;
    if let Some(sig) = dusk::interrupt::requested() {
        return Err(CliError {
            message: format!(
                "{}: the render was complete; wrote {} and {}",
                dusk::interrupt::signal_name(sig),
                exr.display(),
                png.display()
            ),
            code: (128 + sig) as u8,
        });
    }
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
    out: Option<std::path::PathBuf>,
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
    let per_pixel = Film::bytes_per_pixel_with_nodes(scene.integrator.has_layers(), nodes);
    if (w as u64 * h as u64).saturating_mul(per_pixel) > dusk::film::FILM_MEMORY_BUDGET {
        return Err(CliError::input(format!(
            "samples {first}..{end} of a {w}x{h} image: the part's sums ({nodes} tree nodes) would exceed the \
             {} GiB film budget; choose part boundaries at multiples of a larger power of two",
            dusk::film::FILM_MEMORY_BUDGET >> 30
        )));
    }
    let shown = cli::progress::Shown::on_stderr();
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
fn run_merge(a: MergeArgs) -> Result<(), CliError> {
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

fn run_probe(a: ProbeArgs) -> Result<(), CliError> {
    let scene = load(&a.scene)?;
    let wavelength = a.wavelength.or(scene.render.wavelength_nm).unwrap_or(550.0);
    if !(360.0..=830.0).contains(&wavelength) {
        return Err(CliError::input(format!(
            "--wavelength {wavelength}: must be between 360 and 830 nm"
        )));
    }
    if !a.azimuth.is_finite() {
        return Err(CliError::input(format!(
            "--azimuth {}: must be a finite number of degrees",
            a.azimuth
        )));
    }
    if !(-90.0..=90.0).contains(&a.elevation) {
        return Err(CliError::input(format!(
            "--elevation {}: must be between -90 and 90 degrees",
            a.elevation
        )));
    }
    if a.photometry || a.illuminance {
        return probe_photometry(&scene, &a);
    }
    if let Some(path) = &a.spectrum {
        return probe_spectrum(&scene, &a, path);
    }
    let r = dusk::probe::probe(&scene, a.elevation, a.azimuth, wavelength, a.samples);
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
fn study_setup(s: &StudyArgs) -> Result<(Scene, Vec<dusk::distance::DistanceSamplerKind>), CliError> {
    let samplers = dusk::study::parse_samplers(&s.samplers).map_err(CliError::input)?;
    let mut a = s.scene.clone();
    if let Some(w) = s.width {
        a.set.push(format!("camera.width={w}"));
    }
    if let Some(h) = s.height {
        a.set.push(format!("camera.height={h}"));
    }
    let scene = load(&a)?;
    // Everything about the inputs and the output directory is checked before any work.
    if let Some(r) = &s.reference {
        dusk::study::reference_image::read_reference(&scene, r).map_err(CliError::input)?;
    }
    Ok((scene, samplers))
}

/// Creates the study's output directory and checks that files can be written into it.
fn prepare_dir(dir: &std::path::Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::input(format!("--out {}: cannot create the directory: {e}", dir.display())))?;
    check_writable(&dir.join("summary.json")).map_err(CliError::input)
}

fn run_converge(a: ConvergeArgs) -> Result<(), CliError> {
    let (scene, samplers) = study_setup(&a.study)?;
    prepare_dir(&a.out)?;
    let s = dusk::study::converge::converge(&scene, &samplers, a.max_spp, &a.out, a.study.reference.as_deref())
        .map_err(CliError::failure)?;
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

fn run_compare(a: CompareArgs) -> Result<(), CliError> {
    use dusk::study::compare::Technique;
    let (scene, samplers) = study_setup(&a.study)?;
    let mut techniques: Vec<Technique> = match &a.estimators {
        None => samplers.into_iter().map(Technique::Sampler).collect(),
        Some(list) => {
            if scene.integrator.kind() != dusk::integrator::IntegratorKind::Multiple {
                return Err(CliError::input(
                    "--estimators: the scene's render.integrator must be multiple".to_string(),
                ));
            }
            let mut out = Vec::new();
            for name in list.split(',').map(str::trim) {
                let e = dusk::integrator::MsEstimator::parse(name)
                    .map_err(|e| CliError::input(format!("--estimators: {e}")))?;
                if !out.contains(&Technique::Estimator(e)) {
                    out.push(Technique::Estimator(e));
                }
            }
            out
        }
    };
    for spec in &a.variant {
        let v = Technique::parse_variant(spec, &scene).map_err(CliError::input)?;
        if techniques.iter().any(|t| t.name() == v.name()) {
            return Err(CliError::input(format!(
                "--variant: the name {:?} is taken by another technique of this comparison",
                v.name()
            )));
        }
        techniques.push(v);
    }
    prepare_dir(&a.out)?;
    let entries = dusk::study::compare::compare(&scene, &techniques, a.seconds, &a.out, a.study.reference.as_deref())
        .map_err(CliError::failure)?;
    for e in &entries {
        println!(
            "{:<14} {:>6} spp in {:>6.2} s: MAE {:.4e}, RMSE {:.4e}, firefly share {:.3} (of the error {:.3}; worst pixels' share of the relative error {:.3})",
            e.technique,
            e.spp,
            e.seconds,
            e.mae,
            e.rmse,
            e.firefly_share,
            e.firefly_error_share,
            e.firefly_relative_share
        );
    }
    println!(
        "wrote {}/compare.png, compare.json and one EXR per technique",
        a.out.display()
    );
    Ok(())
}

fn run_tonemap(a: TonemapArgs) -> Result<(), CliError> {
    if !a.exposure_ev.is_finite() {
        return Err(CliError::input(format!(
            "--exposure-ev {}: must be a finite number",
            a.exposure_ev
        )));
    }
    let out = a.out.clone().unwrap_or_else(|| a.input.with_extension("png"));
    // tonemap writes a PNG: never over its input, nor under an EXR's name.
    let same = out == a.input || matches!((out.canonicalize(), a.input.canonicalize()), (Ok(x), Ok(y)) if x == y);
    if same || out.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr")) {
        return Err(CliError::input(format!(
            "--out {}: tonemap writes a PNG; name a .png file other than the input {}",
            out.display(),
            a.input.display()
        )));
    }
    check_writable(&out).map_err(CliError::input)?;
    if let Some(l) = a.mid_grey
        && !(l > 0.0 && l.is_finite())
    {
        return Err(CliError::input(format!(
            "--mid-grey {l}: must be a positive luminance in cd/m²"
        )));
    }
    let (w, h, rgb) = dusk::film::exr_io::read_exr_rgb(&a.input).map_err(CliError::input)?;
    use dusk::film::tonemap::{auto_exposure, exposure_for_mid_grey, write_png_at_exposure};
    let base = a.mid_grey.map_or_else(|| auto_exposure(&rgb), exposure_for_mid_grey);
    let m = base * 2f64.powf(a.exposure_ev);
    write_png_at_exposure(&out, w, h, &rgb, m).map_err(CliError::failure)?;
    println!(
        "wrote {} ({w}x{h}, exposure {:+} EV from {}: {:.3e} cd/m² shown as middle grey)",
        out.display(),
        a.exposure_ev,
        if a.mid_grey.is_some() {
            "--mid-grey"
        } else {
            "automatic"
        },
        exposure_for_mid_grey(m)
    );
    Ok(())
}

/// One step of a sweep's plan: the star's elevation and azimuth (degrees), and the clock time
/// of a date sweep.
type StarAt = (f64, f64, Option<chrono::DateTime<chrono::Utc>>);

/// The `dusk twilight` command: a sweep of elevations (or of clock times at a place).
fn run_twilight(a: TwilightArgs) -> Result<(), CliError> {
    use dusk::photometry::estimate::Budget;
    use dusk::twilight::{Options, Step, measure, scene_at};
    let mut scene_args = a.scene.clone();
    scene_args
        .set
        .push(format!("render.ms_estimator=\"{}\"", a.ms_estimator.name()));
    let mut base = load(&scene_args)?;
    // The night sky's own light, unless the scene says what it wants ([night]) or --no-night:
    // the background always, airglow where the atmosphere reaches its layers (320 km).
    if !a.no_night && base.file_night().is_none() {
        let mut night = vec!["night.background=true".to_string()];
        if base.top_altitude_m() >= dusk::scene::preset::AIRGLOW_TOP_M {
            night.push("night.airglow=true".to_string());
        }
        base = base
            .with_changes(&[], &night)
            .map_err(|e| CliError::input(e.to_string()))?;
    }
    if base.render.wavelength_nm.is_some() {
        return Err(CliError::input(format!(
            "{}: render.wavelength_nm is set: photometry needs the visible spectrum (remove it for dusk twilight)",
            base.source
        )));
    }
    if base.star().irradiance_kind() == dusk::light::Irradiance::Unit {
        return Err(CliError::input(format!(
            "{}: star.irradiance = \"unit\": lux, cd/m² and the twilight light levels need the solar spectrum (star.irradiance = \"solar\")",
            base.source
        )));
    }
    if !(0.0..90.0).contains(&a.horizon_elevation) {
        return Err(CliError::input(format!(
            "--horizon-elevation {}: must be in [0, 90) degrees",
            a.horizon_elevation
        )));
    }
    if a.min_samples > a.max_samples {
        return Err(CliError::input(format!(
            "--min-samples {} --max-samples {}: the minimum exceeds the maximum",
            a.min_samples, a.max_samples
        )));
    }
    // The positions of the star: (elevation, azimuth, UTC) per step.
    let plan: Vec<StarAt> = match &a.date {
        None => dusk::twilight::elevations(a.from, a.to, a.step)
            .map_err(CliError::input)?
            .into_iter()
            .map(|e| (e, base.star_azimuth_deg(), None))
            .collect(),
        Some(date) => date_plan(date, &a)?,
    };
    prepare_dir(&a.out)?;
    let opts = Options {
        budget: Budget {
            min: a.min_samples,
            max: a.max_samples,
            rel_error: a.rel_error,
        },
        horizon_elevation_deg: a.horizon_elevation,
        frame_size: a.frame_size,
        frame_spp: a.frame_spp,
    };
    let bar = cli::progress::Shown::on_stderr();
    bar.start("twilight", plan.len() as u64, "steps");
    let start = Instant::now();
    let mut steps: Vec<Step> = Vec::with_capacity(plan.len());
    for (e, az, utc) in &plan {
        bar.message(&format!(
            "star {e:+.2}°{}",
            utc.map(|u| format!(" at {}", dusk::twilight::rfc3339(u)))
                .unwrap_or_default()
        ));
        let scene = scene_at(&base, *e, *az).map_err(CliError::input)?;
        let step = measure(&scene, &opts, *utc, *az).map_err(CliError::failure)?;
        if let Some(sig) = dusk::interrupt::requested() {
            bar.finish();
            dusk::output::abandon_all();
            return Err(CliError {
                message: format!("{}: stopped; no output written", dusk::interrupt::signal_name(sig)),
                code: (128 + sig) as u8,
            });
        }
        steps.push(step);
        bar.advance(1);
    }
    bar.finish();
    let seconds = start.elapsed().as_secs_f64();
    let ends: serde_json::Map<String, serde_json::Value> = dusk::twilight::light_level_ends(&steps)
        .into_iter()
        .map(|(k, v)| (k.to_string(), v.into()))
        .collect();
    let summary = serde_json::json!({
        "scene": base.source,
        "command": std::env::args().collect::<Vec<_>>().join(" "),
        "steps": steps.len(),
        "seconds": seconds,
        "rel_error_target": a.rel_error,
        "samples_per_figure": [a.min_samples, a.max_samples],
        "ends_by_light_level": ends,
        "ends_geometric": geometric_ends(&a)?,
        "light_levels_lux": dusk::twilight::END_LUX.iter().map(|(n, v)| (n.to_string(), *v)).collect::<std::collections::BTreeMap<_, _>>(),
    });
    let written = dusk::twilight::write_outputs(&a.out, &steps, &summary).map_err(CliError::failure)?;
    println!(
        "{:>9} {:>12} {:>7} {:>12} {:>7} {:>8} {:>8} {:>7}",
        "star (°)", "illum (lx)", "±%", "zenith cd/m²", "±%", "V mag", "colour", "ms"
    );
    for s in &steps {
        let (e, z) = (s.illuminance.total(), s.zenith.luminance());
        println!(
            "{:>9.2} {:>12.4e} {:>7.2} {:>12.4e} {:>7.2} {:>8} {:>8} {:>7}",
            s.elevation_deg,
            e.mean,
            100.0 * e.relative(),
            z.mean,
            100.0 * z.relative(),
            s.zenith.v_magnitude().map_or("-".into(), |m| format!("{:.2}", m.mean)),
            dusk::photometry::hex_colour(s.zenith.xyz()),
            s.illuminance
                .multiple_share()
                .map_or("-".into(), |m| format!("{:.3}", m.mean)),
        );
    }
    let geometric = &summary["ends_geometric"];
    for (name, lux) in dusk::twilight::END_LUX {
        let by_light = ends[name].as_str().unwrap_or("-");
        match geometric[name].as_str() {
            Some(g) => println!("{name} twilight ends: {by_light} by dusk's light level ({lux} lx), {g} geometric"),
            None => println!("{name} twilight ends: {by_light} by dusk's light level ({lux} lx)"),
        }
    }
    println!(
        "{} steps in {seconds:.1} s; wrote {} files under {}",
        steps.len(),
        written.len(),
        a.out.display()
    );
    Ok(())
}

/// The star's positions over the evening of `date` at the place of `a`: (elevation, compass
/// azimuth, UTC) every `--minutes`, from SPA (refracted unless `--no-refraction`).
fn date_plan(date: &str, a: &TwilightArgs) -> Result<Vec<StarAt>, CliError> {
    let (d, site) = date_site(date, a)?;
    let (t0, t1) = dusk::astro::evening_span(d, &site).ok_or_else(|| {
        CliError::input(format!(
            "--date {date} --lat {} --lon {}: the Sun neither sets nor dips below the horizon that evening",
            site.latitude_deg, site.longitude_deg
        ))
    })?;
    let step = chrono::Duration::milliseconds((a.minutes * 60_000.0).round() as i64);
    let mut plan = Vec::new();
    let mut t = t0;
    while t <= t1 {
        if plan.len() >= dusk::twilight::MAX_STEPS {
            return Err(CliError::input(format!(
                "--minutes {}: more than {} steps over the evening ({t0} to {t1}); take a longer step",
                a.minutes,
                dusk::twilight::MAX_STEPS
            )));
        }
        let p = dusk::astro::sun_position(t, &site, !a.no_refraction);
        plan.push((p.elevation_deg, p.azimuth_deg, Some(t)));
        t += step;
    }
    Ok(plan)
}

fn date_site(date: &str, a: &TwilightArgs) -> Result<(chrono::NaiveDate, dusk::astro::Site), CliError> {
    let d = dusk::astro::parse_date(date).map_err(|e| CliError::input(format!("--date: {e}")))?;
    let site = dusk::astro::Site::new(a.lat.unwrap_or(f64::NAN), a.lon.unwrap_or(f64::NAN), a.alt)
        .map_err(|e| CliError::input(flag_names(&e)))?;
    Ok((d, site))
}

/// A site error names the scene key; on the command line it is the flag.
fn flag_names(e: &str) -> String {
    e.replace("site.latitude_deg", "--lat")
        .replace("site.longitude_deg", "--lon")
        .replace("site.altitude_m", "--alt")
}

/// The geometric ends of the evening's twilights (almanac definitions), or null without a date.
fn geometric_ends(a: &TwilightArgs) -> Result<serde_json::Value, CliError> {
    let Some(date) = &a.date else {
        return Ok(serde_json::Value::Null);
    };
    let (d, site) = date_site(date, a)?;
    let t = dusk::astro::evening_twilight(d, &site);
    let f = |x: Option<chrono::DateTime<chrono::Utc>>| {
        x.map_or(
            "none (the Sun does not get that low)".to_string(),
            dusk::twilight::rfc3339,
        )
    };
    Ok(serde_json::json!({
        "sunset": f(t.sunset),
        "civil": f(t.civil_end),
        "nautical": f(t.nautical_end),
        "astronomical": f(t.astronomical_end),
    }))
}

/// `probe --photometry` / `--illuminance`: photometry over the visible spectrum.
fn probe_photometry(scene: &Scene, a: &ProbeArgs) -> Result<(), CliError> {
    use dusk::photometry::estimate::{Budget, horizontal_illuminance, sky_along};
    use dusk::photometry::{chromaticity, correlated_colour_temperature, hex_colour};
    if scene.render.wavelength_nm.is_some() {
        return Err(CliError::input(format!(
            "{}: render.wavelength_nm is set: photometry needs the visible spectrum (remove it, or probe without --photometry/--illuminance)",
            scene.source
        )));
    }
    if scene.star().irradiance_kind() == dusk::light::Irradiance::Unit {
        eprintln!(
            "warning: {}: star.irradiance = \"unit\": the figures below are per unit top-of-atmosphere irradiance (1 W m⁻² nm⁻¹ at every wavelength), not absolute lux or cd/m²",
            scene.source
        );
    }
    let budget = Budget::fixed(a.samples);
    let start = Instant::now();
    let mut out = serde_json::Map::new();
    out.insert("scene".into(), scene.source.clone().into());
    if a.illuminance {
        let e = horizontal_illuminance(scene, budget);
        let j = |m: dusk::photometry::estimate::Measure| serde_json::json!({"lux": m.mean, "stderr": m.stderr});
        out.insert("horizontal_illuminance".into(), j(e.total()));
        out.insert("from_light_disk".into(), j(e.direct()));
        out.insert("from_sky".into(), j(e.sky()));
        out.insert(
            "multiply_scattered_share_of_sky".into(),
            serde_json::json!(e.multiple_share()),
        );
        if !a.json {
            println!("scene        {}", scene.source);
            println!(
                "illuminance  {:.6e} ± {:.2e} lx (horizontal, at the camera)",
                e.total().mean,
                e.total().stderr
            );
            println!(
                "  light      {:.6e} ± {:.2e} lx (the lights' disks, attenuated)",
                e.direct().mean,
                e.direct().stderr
            );
            println!("  sky        {:.6e} ± {:.2e} lx", e.sky().mean, e.sky().stderr);
            if let Some(m) = e.multiple_share() {
                println!("  ms share   {:.4} ± {:.4} of the sky's", m.mean, m.stderr);
            }
        }
    }
    if a.photometry {
        let p = sky_along(scene, scene.view_direction(a.elevation, a.azimuth), 0, budget);
        let (l, xyz) = (p.luminance(), p.xyz());
        let cct = correlated_colour_temperature(xyz);
        out.insert("elevation_deg".into(), a.elevation.into());
        out.insert("azimuth_deg".into(), a.azimuth.into());
        out.insert(
            "luminance_cd_m2".into(),
            serde_json::json!({"mean": l.mean, "stderr": l.stderr}),
        );
        out.insert("v_mag_arcsec2".into(), serde_json::json!(p.v_magnitude()));
        out.insert("v_mean_radiance".into(), serde_json::json!(p.v_mean()));
        out.insert("chromaticity_xy".into(), serde_json::json!(chromaticity(xyz)));
        out.insert("cct_k".into(), serde_json::json!(cct.map(|c| c.0)));
        out.insert("duv".into(), serde_json::json!(cct.map(|c| c.1)));
        out.insert("colour".into(), hex_colour(xyz).into());
        out.insert("multiply_scattered_share".into(), serde_json::json!(p.multiple_share()));
        if !a.json {
            println!("scene        {}", scene.source);
            println!(
                "view         elevation {}°, azimuth {}° from the star, visible spectrum",
                a.elevation, a.azimuth
            );
            println!("luminance    {:.6e} ± {:.2e} cd/m²", l.mean, l.stderr);
            if let Some(m) = p.v_magnitude() {
                println!(
                    "V            {:.3} ± {:.3} mag/arcsec² (Bessell V, Vega zero point)",
                    m.mean, m.stderr
                );
            }
            if let Some((x, y)) = chromaticity(xyz) {
                println!("colour       {} (x, y) = ({x:.4}, {y:.4})", hex_colour(xyz));
            }
            match cct {
                Some((t, duv)) => println!("CCT          {t:.0} K (Duv {duv:+.4})"),
                None => println!("CCT          none (too far from the Planckian locus, or beyond 1000 K–1e6 K)"),
            }
            if let Some(m) = p.multiple_share() {
                println!("ms share     {:.4} ± {:.4}", m.mean, m.stderr);
            }
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    out.insert("samples".into(), a.samples.into());
    out.insert("seconds".into(), seconds.into());
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out).expect("serialises"));
    } else {
        println!("samples      {} in {seconds:.3} s", a.samples);
    }
    Ok(())
}

/// `probe --spectrum CSV`: the spectral radiance of the line of sight every 10 nm.
fn probe_spectrum(scene: &Scene, a: &ProbeArgs, path: &std::path::Path) -> Result<(), CliError> {
    check_writable(path).map_err(CliError::input)?;
    let mut csv = String::from("wavelength_nm,radiance,stderr,reference\n");
    let mut units = String::new();
    for l in (360..=830).step_by(10) {
        let r = dusk::probe::probe(scene, a.elevation, a.azimuth, l as f64, a.samples);
        csv.push_str(&format!(
            "{l},{:.6e},{:.6e},{}\n",
            r.radiance,
            r.stderr,
            r.reference.map_or(String::new(), |v| format!("{v:.6e}"))
        ));
        units = r.units;
    }
    let header = format!(
        "# dusk probe {}: elevation {}°, azimuth {}° from the star; radiance in {units}; {} samples per wavelength\n",
        scene.source, a.elevation, a.azimuth, a.samples
    );
    dusk::output::write_atomically(path, |tmp| {
        std::fs::write(tmp, header + &csv).map_err(|e| e.to_string())
    })
    .map_err(CliError::failure)?;
    println!("wrote {} (48 wavelengths, 360–830 nm)", path.display());
    Ok(())
}
