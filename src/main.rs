//! The `dusk` binary: parses the command line, calls the library, reports errors.
//! Bad input (flags, scene keys, values) exits with status 2 and one clear message.

use clap::Parser;
use dusk::cli::{Cli, Command, ProbeArgs, SceneArgs};
use dusk::scene::Scene;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Probe(a) => run_probe(a),
        Command::Render(a) => dusk::render::run_cli(a),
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

fn run_probe(a: ProbeArgs) -> Result<(), dusk::CliError> {
    let scene = load(&a.scene)?;
    if !(360.0..=830.0).contains(&a.wavelength) {
        return Err(dusk::CliError::input(format!(
            "--wavelength {}: must be between 360 and 830 nm",
            a.wavelength
        )));
    }
    if !(-90.0..=90.0).contains(&a.elevation) {
        return Err(dusk::CliError::input(format!(
            "--elevation {}: must be between -90 and 90 degrees",
            a.elevation
        )));
    }
    if a.samples == 0 {
        return Err(dusk::CliError::input(
            "--samples 0: must be at least 1".to_string(),
        ));
    }
    let r = dusk::probe::probe(&scene, a.elevation, a.azimuth, a.wavelength, a.samples);
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&r).expect("probe result serialises")
        );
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
        println!("reference  {:.6e}", r.reference);
        println!(
            "samples    {} in {:.3} s with {}",
            r.samples, r.seconds, r.sampler
        );
    }
    Ok(())
}
