//! Command-line interface of the binary: `dusk render`, `dusk probe` (and the study commands).
//! The library does not depend on it (nor on clap).

pub mod probe;
pub mod progress;
pub mod render;
pub mod study;
pub mod twilight;

use clap::{Args, Parser, Subcommand};
use dusk::distance::DistanceSamplerKind;
use dusk::integrator::{IntegratorKind, MsEstimator};
use dusk::scene::{Scene, SceneError, SceneFile};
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
    /// Convergence study: MAE against spp and seconds for each sampler, CSV, plots, summary.
    Converge(ConvergeArgs),
    /// Equal-time renders of the same scene with several samplers, side by side.
    Compare(CompareArgs),
    /// Re-expose an EXR written by dusk (or any RGB EXR) as a tone-mapped PNG.
    Tonemap(TonemapArgs),
    /// Merge the partial EXRs of a render split with `render --part` into its EXR and PNG.
    Merge(MergeArgs),
    /// Sweep the star through twilight (elevations, or clock times at a place): illuminance,
    /// zenith brightness, colours, fisheye frames; CSV, plots, contact sheet, animation.
    Twilight(TwilightArgs),
}

/// `I/N` for `--part`.
fn parse_part(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("{s:?}: expected I/N, part I (from 0) of N, e.g. 0/4");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    Ok((
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    ))
}

fn parse_sampler(s: &str) -> Result<DistanceSamplerKind, String> {
    DistanceSamplerKind::parse(s)
}

/// An integer flag within `lo..=hi`; the message says what is allowed.
fn bounded(s: &str, lo: u64, hi: u64, what: &str) -> Result<u64, String> {
    let allowed = || format!("{what} must be an integer from {lo} to {hi}");
    let v: u64 = s.trim().parse().map_err(|_| allowed())?;
    if (lo..=hi).contains(&v) { Ok(v) } else { Err(allowed()) }
}

/// Largest samples per pixel (as `render.spp` allows).
pub const MAX_SPP: u64 = dusk::scene::MAX_SPP as u64;
/// Largest probe sample count: 2⁴⁰ ≈ 1.1e12 (days of work; the sums stay exact to 1e-4).
pub const MAX_PROBE_SAMPLES: u64 = 1 << 40;
/// Most worker threads.
pub const MAX_THREADS: u64 = 1024;
/// Longest time budget of `compare` (seconds): 1e6 s, 11.6 days.
pub const MAX_SECONDS: f64 = 1e6;

fn parse_seed(s: &str) -> Result<u64, String> {
    // TOML integers are signed 64-bit, and the seed goes into the scene's TOML.
    bounded(s, 0, i64::MAX as u64, "the seed")
}
fn parse_threads(s: &str) -> Result<usize, String> {
    bounded(s, 1, MAX_THREADS, "the thread count").map(|v| v as usize)
}
fn parse_spp(s: &str) -> Result<u32, String> {
    bounded(s, 1, MAX_SPP, "samples per pixel").map(|v| v as u32)
}
fn parse_side(s: &str) -> Result<u32, String> {
    bounded(s, 1, dusk::scene::MAX_IMAGE_SIDE as u64, "an image side in pixels").map(|v| v as u32)
}
fn parse_samples(s: &str) -> Result<u64, String> {
    // A standard error needs two samples.
    bounded(s, 2, MAX_PROBE_SAMPLES, "the sample count")
}
fn parse_depth(s: &str) -> Result<u32, String> {
    bounded(s, 1, u32::MAX as u64, "the depth").map(|v| v as u32)
}
fn parse_seconds(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("a number of seconds, in (0, {MAX_SECONDS}]"))?;
    if v > 0.0 && v <= MAX_SECONDS {
        Ok(v)
    } else {
        Err(format!("must be a number of seconds in (0, {MAX_SECONDS}]"))
    }
}

/// Options shared by every command that reads a scene.
#[derive(Args, Debug, Clone)]
pub struct SceneArgs {
    /// Scene file (TOML). Without one, the built-in default scene (the paper's Fig. 1) is used.
    pub scene: Option<PathBuf>,
    /// Override any scene value, e.g. `--set star.elevation_deg=-12` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Distance sampling technique: free-flight, nds, shadow-aware or shadow-aware-product
    /// (overrides render.distance).
    #[arg(long, value_parser = parse_sampler)]
    pub distance: Option<DistanceSamplerKind>,
    /// The old name of --distance (deprecated: a warning says so).
    #[arg(long, value_parser = parse_sampler, hide = true, conflicts_with = "distance")]
    pub sampler: Option<DistanceSamplerKind>,
    /// Seed of the random streams (overrides render.seed), 0 to 2^63−1.
    #[arg(long, value_parser = parse_seed, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// Worker threads (default: all cores), 1 to 1024. Results do not depend on it.
    #[arg(long, value_parser = parse_threads, allow_negative_numbers = true)]
    pub threads: Option<usize>,
    /// Light transport: single or multiple (overrides render.integrator).
    #[arg(long, value_parser = IntegratorKind::parse)]
    pub integrator: Option<IntegratorKind>,
    /// Most scattering events per path with the multiple integrator (overrides render.max_depth).
    #[arg(long, value_parser = parse_depth, allow_negative_numbers = true)]
    pub max_depth: Option<u32>,
}

impl SceneArgs {
    /// Writes the dedicated flags into the scene's description (after `--set`, so a flag wins
    /// over a `--set` of the same key); a deprecated flag's warning goes to stderr here.
    pub fn apply(&self, d: &mut SceneFile) {
        if self.sampler.is_some() {
            eprintln!("warning: --sampler is deprecated; use --distance");
        }
        if let Some(s) = self.distance.or(self.sampler) {
            d.render.distance = s;
        }
        if let Some(s) = self.seed {
            d.render.seed = s;
        }
        if let Some(i) = self.integrator {
            d.render.integrator = i;
        }
        if let Some(m) = self.max_depth {
            d.render.max_depth = m;
        }
    }

    /// Loads the scene with `--set` and the flags applied, then `edit` (a command's own flags).
    pub fn load_with(&self, edit: impl FnOnce(&mut SceneFile)) -> Result<Scene, SceneError> {
        Scene::load_edited(self.scene.as_deref(), &self.set, |d| {
            self.apply(d);
            edit(d);
        })
    }
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Samples per pixel (overrides render.spp), 1 to 2^24.
    #[arg(long, value_parser = parse_spp, allow_negative_numbers = true)]
    pub spp: Option<u32>,
    /// Image width in pixels (overrides camera.width).
    #[arg(long, value_parser = parse_side, allow_negative_numbers = true)]
    pub width: Option<u32>,
    /// Image height in pixels (overrides camera.height).
    #[arg(long, value_parser = parse_side, allow_negative_numbers = true)]
    pub height: Option<u32>,
    /// Output path without extension: writes PATH.exr and PATH.png (default dusk); a part writes
    /// the partial PATH.exr (default dusk-part-I-of-N or dusk-samples-A-B).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Render only part I of N (from 0) of every pixel's sample indices, into a partial EXR for
    /// `dusk merge`.
    #[arg(long, value_name = "I/N", value_parser = parse_part, conflicts_with_all = ["samples_from", "samples_to"])]
    pub part: Option<(u32, u32)>,
    /// Render only the samples from index A (default 0) into a partial EXR.
    #[arg(long, value_name = "A")]
    pub samples_from: Option<u32>,
    /// Render only the samples before index B (default: the spp) into a partial EXR.
    #[arg(long, value_name = "B")]
    pub samples_to: Option<u32>,
}

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The partial EXRs (`render --part`), in any order.
    #[arg(required = true, value_name = "PARTS")]
    pub parts: Vec<PathBuf>,
    /// Output path without extension: writes PATH.exr and PATH.png.
    #[arg(long)]
    pub out: PathBuf,
    /// Merge what is there when parts are missing (a warning, and the spp actually merged).
    #[arg(long)]
    pub allow_partial: bool,
    /// Worker threads (default: all cores), 1 to 1024. Results do not depend on it.
    #[arg(long, value_parser = parse_threads, allow_negative_numbers = true)]
    pub threads: Option<usize>,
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
    /// Wavelength (nm, 360–830; default: the scene's render.wavelength_nm, else 550).
    #[arg(long, allow_negative_numbers = true)]
    pub wavelength: Option<f64>,
    /// Number of Monte Carlo samples, 2 to 2^40.
    #[arg(long, default_value_t = 100_000, value_parser = parse_samples, allow_negative_numbers = true)]
    pub samples: u64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Photometry of the line of sight over the visible spectrum instead of one wavelength:
    /// luminance (cd/m²), V mag/arcsec², chromaticity, CCT, multiply scattered share.
    #[arg(long, conflicts_with_all = ["wavelength", "spectrum", "illuminance"])]
    pub photometry: bool,
    /// Horizontal illuminance at the camera (lux), sky and light's disk, instead of a line of sight.
    #[arg(long, conflicts_with_all = ["wavelength", "spectrum"])]
    pub illuminance: bool,
    /// Write the spectral radiance of the line of sight to this CSV (every 10 nm, 360–830 nm,
    /// `--samples` at each wavelength).
    #[arg(long, value_name = "CSV", conflicts_with = "wavelength")]
    pub spectrum: Option<PathBuf>,
}

fn parse_rel_error(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| "a relative error in (0, 1]".to_string())?;
    if v > 0.0 && v <= 1.0 {
        Ok(v)
    } else {
        Err("must be a relative error in (0, 1], e.g. 0.02".to_string())
    }
}
fn parse_frame_size(s: &str) -> Result<u32, String> {
    bounded(s, 0, 4096, "the frame side in pixels (0: no frames)").map(|v| v as u32)
}
fn parse_minutes(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| "a number of minutes in (0, 720]".to_string())?;
    if v > 0.0 && v <= 720.0 {
        Ok(v)
    } else {
        Err("must be a number of minutes in (0, 720]".to_string())
    }
}

#[derive(Args, Debug)]
pub struct TwilightArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// First star elevation of the sweep (degrees).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, conflicts_with = "date")]
    pub from: f64,
    /// Last star elevation of the sweep (degrees).
    #[arg(long, default_value_t = -18.0, allow_negative_numbers = true, conflicts_with = "date")]
    pub to: f64,
    /// Step between elevations (degrees, > 0; the sweep goes from --from towards --to).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true, conflicts_with = "date")]
    pub step: f64,
    /// Sweep the clock times of this evening (YYYY-MM-DD) at --lat/--lon instead of elevations.
    #[arg(long, requires_all = ["lat", "lon"])]
    pub date: Option<String>,
    /// Latitude of the site (degrees north, −90 to 90).
    #[arg(long, allow_negative_numbers = true, requires = "date")]
    pub lat: Option<f64>,
    /// Longitude of the site (degrees east, −180 to 180).
    #[arg(long, allow_negative_numbers = true, requires = "date")]
    pub lon: Option<f64>,
    /// Altitude of the site above sea level (m).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, requires = "date")]
    pub alt: f64,
    /// Minutes between clock times of a date sweep.
    #[arg(long, default_value_t = 5.0, value_parser = parse_minutes, allow_negative_numbers = true, requires = "date")]
    pub minutes: f64,
    /// Use the geometric (unrefracted) position of the Sun in a date sweep.
    #[arg(long, requires = "date")]
    pub no_refraction: bool,
    /// Multiple-scattering estimator of the sweep (overrides render.estimator): auto (the
    /// default: guided where the planet's shadow covers the sky, else baseline, step by step),
    /// baseline, star-directed, guided or twilight.
    #[arg(long, default_value = "auto", value_parser = MsEstimator::parse)]
    pub ms_estimator: MsEstimator,
    /// Leave out the night sky's own light (airglow, starlight and zodiacal light), which the
    /// sweep otherwise adds to a scene without a [night] table — so that the curves level off
    /// at the night-sky floor instead of falling towards 0 after astronomical twilight.
    #[arg(long)]
    pub no_night: bool,
    /// Output directory (created if missing).
    #[arg(long, default_value = "twilight")]
    pub out: PathBuf,
    /// Relative standard error each figure is run to (unless --max-samples comes first).
    #[arg(long, default_value_t = 0.02, value_parser = parse_rel_error, allow_negative_numbers = true)]
    pub rel_error: f64,
    /// Fewest samples of each figure of a step.
    #[arg(long, default_value_t = 16_384, value_parser = parse_samples, allow_negative_numbers = true)]
    pub min_samples: u64,
    /// Most samples of each figure of a step (the figure then states a larger error).
    #[arg(long, default_value_t = 1 << 21, value_parser = parse_samples, allow_negative_numbers = true)]
    pub max_samples: u64,
    /// Elevation of the horizon line of sight, towards the star (degrees, 0–89).
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    pub horizon_elevation: f64,
    /// Side of each fisheye frame (pixels; 0: no frames, contact sheet or animation).
    #[arg(long, default_value_t = 128, value_parser = parse_frame_size, allow_negative_numbers = true)]
    pub frame_size: u32,
    /// Samples per pixel of each frame, 1 to 2^24.
    #[arg(long, default_value_t = 16, value_parser = parse_spp, allow_negative_numbers = true)]
    pub frame_spp: u32,
}

/// Options shared by the study commands.
#[derive(Args, Debug)]
pub struct StudyArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Comma-separated samplers, e.g. nds,shadow-aware,free-flight.
    #[arg(long, default_value = "nds,shadow-aware")]
    pub samplers: String,
    /// Reference image (EXR with R, G, B) instead of the computed, cached one.
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// Image width (overrides camera.width).
    #[arg(long, value_parser = parse_side, allow_negative_numbers = true)]
    pub width: Option<u32>,
    /// Image height (overrides camera.height).
    #[arg(long, value_parser = parse_side, allow_negative_numbers = true)]
    pub height: Option<u32>,
}

#[derive(Args, Debug)]
pub struct ConvergeArgs {
    #[command(flatten)]
    pub study: StudyArgs,
    /// Largest samples per pixel (passes double up to it), 1 to 2^24.
    #[arg(long, default_value_t = 64, value_parser = parse_spp, allow_negative_numbers = true)]
    pub max_spp: u32,
    /// Output directory (created if missing).
    #[arg(long, default_value = "converge")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    pub study: StudyArgs,
    /// Render-time budget per technique (seconds, at most 1e6).
    #[arg(long, default_value_t = 10.0, value_parser = parse_seconds, allow_negative_numbers = true)]
    pub seconds: f64,
    /// Compare these comma-separated multiple-scattering estimators (e.g. baseline,guided)
    /// instead of distance samplers; the scene's integrator must be multiple.
    #[arg(long)]
    pub estimators: Option<String>,
    /// A named variant of the scene as a technique of its own, for an ablation:
    /// `NAME:KEY=VALUE[;KEY=VALUE…]`, e.g. `df97:render.guide.distance_fraction=0.97`
    /// (repeatable; compared after the samplers, or after those of --estimators).
    #[arg(long)]
    pub variant: Vec<String>,
    /// Output directory (created if missing).
    #[arg(long, default_value = "compare")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct TonemapArgs {
    /// The EXR to read (its R, G, B channels).
    pub input: PathBuf,
    /// Exposure in EV relative to the automatic exposure (or to --mid-grey's).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure_ev: f64,
    /// A fixed exposure instead of the automatic one: this luminance (cd/m², > 0) is shown as
    /// middle grey (0.18 before the filmic curve) — for night skies, which the automatic
    /// exposure would brighten to day.
    #[arg(long)]
    pub mid_grey: Option<f64>,
    /// Output PNG (default: the input with the extension .png).
    #[arg(long)]
    pub out: Option<PathBuf>,
}
