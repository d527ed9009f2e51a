//! The `dusk` binary: parses the command line, calls the library, reports errors. Bad input
//! (flags, scene keys, values) exits with status 2 and one clear message, a failure while
//! working with 1, an interruption with 128 + the signal. The commands are in [`cli`]'s
//! modules: each turns its flags into a library call and prints what comes back.

mod cli;

use clap::Parser;
use cli::{Cli, Command, SceneArgs, TonemapArgs};
use dusk::output::check_writable;
use dusk::scene::Scene;
use std::process::ExitCode;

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
pub(crate) fn set_threads(n: usize) -> Result<(), CliError> {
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
        Command::Probe(a) => cli::probe::run_probe(a),
        Command::Render(a) => cli::render::run_render(a),
        Command::Converge(a) => cli::study::run_converge(a),
        Command::Compare(a) => cli::study::run_compare(a),
        Command::Tonemap(a) => run_tonemap(a),
        Command::Merge(a) => cli::render::run_merge(a),
        Command::Twilight(a) => cli::twilight::run_twilight(a),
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

/// SIGINT, SIGTERM, SIGHUP (a dropped ssh session) and SIGQUIT: during `render`, the first
/// asks the render to stop after the samples done so far and write them; any other (and a
/// second one) removes every temporary output and exits at once with 128 + the signal.
fn install_signal_handler() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP, SIGQUIT]) else {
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
pub(crate) fn check_out(out: &std::path::Path) -> Result<(), CliError> {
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
pub(crate) fn warn(scene: &Scene) {
    for w in scene.warnings() {
        eprintln!("warning: {}: {w}", scene.source);
    }
}

pub(crate) fn load(args: &SceneArgs) -> Result<Scene, CliError> {
    load_with(args, |_| {})
}

/// [`load`], with a command's own flags written into the description by `edit`.
pub(crate) fn load_with(args: &SceneArgs, edit: impl FnOnce(&mut dusk::scene::SceneFile)) -> Result<Scene, CliError> {
    if let Some(t) = args.threads {
        set_threads(t)?;
    }
    let scene = args.load_with(edit).map_err(|e| CliError::input(e.0))?;
    warn(&scene);
    Ok(scene)
}

/// Creates the study's output directory and checks that files can be written into it.
pub(crate) fn prepare_dir(dir: &std::path::Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::input(format!("--out {}: cannot create the directory: {e}", dir.display())))?;
    check_writable(&dir.join("summary.json")).map_err(CliError::input)
}

/// The `dusk tonemap` command.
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
