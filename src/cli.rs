//! Command-line interface: `dusk render`, `dusk probe` (and the study commands).

use crate::distance::DistanceSamplerKind;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// dusk: a spectral path tracer for planetary atmospheres at twilight.
#[derive(Parser, Debug)]
#[command(name = "dusk", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a scene to PATH.exr and PATH.png.
    Render(RenderArgs),
    /// Radiance along one line of sight: Monte Carlo estimate, standard error and reference.
    Probe(ProbeArgs),
}

fn parse_sampler(s: &str) -> Result<DistanceSamplerKind, String> {
    DistanceSamplerKind::parse(s)
}

/// Options shared by every command that reads a scene.
#[derive(Args, Debug, Clone)]
pub struct SceneArgs {
    /// Scene file (TOML). Without one, the built-in default scene (the paper's Fig. 1) is used.
    pub scene: Option<PathBuf>,
    /// Override any scene value, e.g. `--set star.elevation_deg=-12` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Distance sampler: free-flight, nds or shadow-aware (overrides render.sampler).
    #[arg(long, value_parser = parse_sampler)]
    pub sampler: Option<DistanceSamplerKind>,
    /// Seed of the random streams (overrides render.seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
}

impl SceneArgs {
    /// The `--set` list with the dedicated flags folded in.
    pub fn overrides(&self) -> Vec<String> {
        let mut o = self.set.clone();
        if let Some(s) = self.sampler {
            o.push(format!("render.sampler={}", s.name()));
        }
        if let Some(s) = self.seed {
            o.push(format!("render.seed={s}"));
        }
        o
    }
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Samples per pixel (overrides render.spp).
    #[arg(long)]
    pub spp: Option<u32>,
    /// Image width in pixels (overrides camera.width).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels (overrides camera.height).
    #[arg(long)]
    pub height: Option<u32>,
    /// Output path without extension: writes PATH.exr and PATH.png.
    #[arg(long, default_value = "dusk")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct ProbeArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// View elevation above the camera's horizon (degrees).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub elevation: f64,
    /// View azimuth relative to the star's azimuth (degrees; 0 = towards the star).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub azimuth: f64,
    /// Wavelength (nm, 360–830).
    #[arg(long, default_value_t = 550.0)]
    pub wavelength: f64,
    /// Number of Monte Carlo samples.
    #[arg(long, default_value_t = 100_000)]
    pub samples: u64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}
