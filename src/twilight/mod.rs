//! `dusk twilight`: a sweep of the star's elevation (or of clock times at a place) through
//! twilight, measuring at each step what people ask of twilight — horizontal illuminance at the
//! camera, zenith luminance and V-band surface brightness, the colour of the zenith and of the
//! horizon below the star, the share of multiply scattered light — each with its standard
//! error, and rendering a fisheye frame. [`Sweep`] plans and runs a sweep; [`write_outputs`]
//! writes the table, plots, a colour strip, the frames, a contact sheet and an animation.
//!
//! Every estimate runs to a relative standard error target with sample counts doubling from a
//! minimum to a cap ([`crate::sampling::estimate::sum_until`]); counts depend only on
//! the samples, so results are the same for any thread count.

pub mod plot;
pub mod sweep;

pub use sweep::{GeometricEnds, Plan, PreparedSweep, StarAt, Summary, Sweep, SweepError, SweepReport};

use crate::film::Film;
use crate::film::tonemap::{auto_exposure, to_srgb8};
use crate::photometry::estimate::{Budget, Illuminance, Measure, SkyPhotometry, horizontal_illuminance, sky_along};
use crate::photometry::{correlated_colour_temperature, hex_colour};
use crate::scene::Scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Most steps of one sweep.
pub const MAX_STEPS: usize = 2000;

/// The elevations of a sweep from `from` towards `to` in steps of `step` (degrees, > 0; the
/// sign of the direction is taken from `from` and `to`), both ends included when the step
/// divides the range.
pub fn elevations(from: f64, to: f64, step: f64) -> Result<Vec<f64>, String> {
    for (name, v) in [("--from", from), ("--to", to)] {
        if !(-90.0..=90.0).contains(&v) {
            return Err(format!("{name} {v}: a star elevation must be in [-90, 90] degrees"));
        }
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(format!(
            "--step {step}: must be a positive number of degrees (the sweep goes from --from towards --to)"
        ));
    }
    // Counted in f64: a tiny step's count is beyond any integer type.
    let count = ((from - to).abs() / step + 1e-9).floor() + 1.0;
    if !(count <= MAX_STEPS as f64) {
        return Err(format!(
            "--from {from} --to {to} --step {}: {} steps, at most {MAX_STEPS} are allowed \
             (--step at least {:.6} degrees here)",
            shown(step),
            shown(count),
            (from - to).abs() / (MAX_STEPS - 1) as f64
        ));
    }
    let n = count as usize;
    let dir = if to < from { -1.0 } else { 1.0 };
    Ok((0..n).map(|i| round6(from + dir * step * i as f64)).collect())
}

/// A number as typed: in exponent form when very small or large (`1e-300`, not 300 zeros).
fn shown(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e15).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Rounds to 1e-6 so that 0.1-degree steps print as typed.
fn round6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// What each step measures and renders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Sample budget of each estimate (zenith, horizon, illuminance).
    pub budget: Budget,
    /// Elevation of the "horizon" line of sight (degrees), towards the star's azimuth.
    pub horizon_elevation_deg: f64,
    /// Fisheye frame side (pixels) and samples per pixel; no frames when `frame_size` is 0.
    pub frame_size: u32,
    pub frame_spp: u32,
}

/// One step of a sweep.
#[derive(Clone, Debug)]
pub struct Step {
    pub elevation_deg: f64,
    pub azimuth_deg: f64,
    /// The clock time of a date sweep.
    pub utc: Option<chrono::DateTime<chrono::Utc>>,
    pub illuminance: Illuminance,
    pub zenith: SkyPhotometry,
    pub horizon: SkyPhotometry,
    /// The fisheye frame (linear sRGB film).
    pub frame: Option<Film>,
    pub seconds: f64,
}

/// The scene with the star at `elevation_deg`, `azimuth_deg` (a date and time in the scene are
/// dropped: the sweep sets the star).
pub fn scene_at(base: &Scene, elevation_deg: f64, azimuth_deg: f64) -> Result<Scene, String> {
    base.edit(|d| {
        d.time = None;
        d.star.elevation_deg = Some(elevation_deg);
        d.star.azimuth_deg = Some(azimuth_deg);
    })
    .map_err(|e| e.0)
}

/// The fisheye camera of the frames: zenith at the centre, the star's azimuth at the top.
pub fn frame_scene(scene: &Scene, size: u32, spp: u32) -> Result<Scene, String> {
    scene
        .edit(|d| {
            d.camera.kind = crate::scene::CameraKind::Fisheye;
            d.camera.width = size;
            d.camera.height = size;
            d.camera.heading_deg = 0.0;
            d.render.spp = spp;
        })
        .map_err(|e| e.0)
}

/// The scene with the night sky's own light, unless it says what it wants (`[night]`): the
/// background (starlight and zodiacal light) always, airglow where the atmosphere reaches its
/// layers ([`crate::scene::preset::AIRGLOW_TOP_M`]).
pub fn with_night_sky(base: &Scene) -> Result<Scene, String> {
    if base.file_night().is_some() {
        return Ok(base.clone());
    }
    let airglow = base.top_altitude_m() >= crate::scene::preset::AIRGLOW_TOP_M;
    base.edit(|d| {
        d.night = Some(crate::scene::NightSection {
            background: true,
            airglow,
            ..Default::default()
        })
    })
    .map_err(|e| e.to_string())
}

/// Measures one step of the sweep on `scene` (the star already placed).
pub fn measure(
    scene: &Scene,
    opts: &Options,
    utc: Option<chrono::DateTime<chrono::Utc>>,
    azimuth_deg: f64,
) -> Result<Step, String> {
    let start = std::time::Instant::now();
    let zenith = sky_along(scene, scene.view_direction(90.0, 0.0), 1, opts.budget);
    let horizon = sky_along(
        scene,
        scene.view_direction(opts.horizon_elevation_deg, 0.0),
        2,
        opts.budget,
    );
    let illuminance = horizontal_illuminance(scene, opts.budget);
    let frame = if opts.frame_size > 0 {
        let fs = frame_scene(scene, opts.frame_size, opts.frame_spp)?;
        Some(crate::render::render(&fs, None))
    } else {
        None
    };
    Ok(Step {
        elevation_deg: round6(scene.star_elevation_deg()),
        azimuth_deg,
        utc,
        illuminance,
        zenith,
        horizon,
        frame,
        seconds: start.elapsed().as_secs_f64(),
    })
}

fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    format!("{x:.6e}")
}

fn opt(m: Option<Measure>, digits: usize) -> (String, String) {
    m.map_or((String::new(), String::new()), |m| {
        (format!("{:.*}", digits, m.mean), format!("{:.*}", digits, m.stderr))
    })
}

fn cct(p: &SkyPhotometry) -> String {
    correlated_colour_temperature(p.xyz()).map_or(String::new(), |(t, _)| format!("{t:.0}"))
}

/// The sweep as CSV: one row per step; empty fields where a quantity is undefined (a black
/// sky has no colour or magnitude).
pub fn csv(steps: &[Step]) -> String {
    let dated = steps.iter().any(|s| s.utc.is_some());
    let mut out = String::new();
    if dated {
        out.push_str("utc,");
    }
    out.push_str(
        "star_elevation_deg,star_azimuth_deg,illuminance_lx,illuminance_stderr_lx,direct_lx,sky_lx,\
         zenith_luminance_cd_m2,zenith_luminance_stderr,zenith_v_mag_arcsec2,zenith_v_mag_stderr,\
         zenith_colour,zenith_cct_k,horizon_luminance_cd_m2,horizon_luminance_stderr,horizon_colour,horizon_cct_k,\
         ms_share_illuminance,ms_share_illuminance_stderr,ms_share_zenith,ms_share_zenith_stderr,\
         samples_illuminance,samples_zenith,samples_horizon,seconds\n",
    );
    for s in steps {
        if dated {
            let _ = write!(out, "{},", s.utc.map(rfc3339).unwrap_or_default());
        }
        let (e, z, h) = (s.illuminance.total(), s.zenith.luminance(), s.horizon.luminance());
        let (vm, vs) = opt(s.zenith.v_magnitude(), 3);
        let (mi, mis) = opt(s.illuminance.multiple_share(), 4);
        let (mz, mzs) = opt(s.zenith.multiple_share(), 4);
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{vm},{vs},{},{},{},{},{},{},{mi},{mis},{mz},{mzs},{},{},{},{:.2}",
            s.elevation_deg,
            round6(s.azimuth_deg),
            num(e.mean),
            num(e.stderr),
            num(s.illuminance.direct().mean),
            num(s.illuminance.sky().mean),
            num(z.mean),
            num(z.stderr),
            hex_colour(s.zenith.xyz()),
            cct(&s.zenith),
            num(h.mean),
            num(h.stderr),
            hex_colour(s.horizon.xyz()),
            cct(&s.horizon),
            s.illuminance.sums.n,
            s.zenith.sums.n,
            s.horizon.sums.n,
            s.seconds
        );
    }
    out
}

/// The colour of the sky from the zenith (top) down to the horizon (bottom) below the star, one
/// column per step from its fisheye frame: each row the mean of the frame's pixels in that band
/// of zenith angle within ±[`STRIP_HALF_WIDTH_DEG`] of the star's azimuth (the top of the
/// frame), each column at its frame's exposure. `height` rows.
pub fn strip(frames: &[FrameImage], height: u32) -> Option<(u32, u32, Vec<u8>)> {
    if frames.is_empty() {
        return None;
    }
    let col_w = 8u32;
    let w = col_w * frames.len() as u32;
    let mut rgb = vec![[0.0f64; 3]; (w * height) as usize];
    for (k, f) in frames.iter().enumerate() {
        let (pixels, exposure) = (&f.linear, f.exposure);
        let s = f.width.min(f.height) as f64;
        let mut bins = vec![([0.0f64; 3], 0u32); height as usize];
        for y in 0..f.height {
            for x in 0..f.width {
                // The fisheye's mapping (camera::Projection::Fisheye): radius ∝ zenith angle,
                // azimuth 0 (the star's) at the top.
                let nx = (x as f64 + 0.5 - 0.5 * f.width as f64) / (0.5 * s);
                let ny = (y as f64 + 0.5 - 0.5 * f.height as f64) / (0.5 * s);
                let r = nx.hypot(ny);
                let az = (-nx).atan2(-ny).to_degrees();
                if r < 1.0 && az.abs() <= STRIP_HALF_WIDTH_DEG {
                    let b = &mut bins[((r * height as f64) as usize).min(height as usize - 1)];
                    let p = pixels[(y * f.width + x) as usize];
                    for c in 0..3 {
                        b.0[c] += p[c];
                    }
                    b.1 += 1;
                }
            }
        }
        // A band with no pixel centre in it (near the zenith of a small frame) repeats the one
        // above it.
        let mut last = [0.0; 3];
        for (row, (sum, n)) in bins.iter().enumerate() {
            if *n > 0 {
                last = sum.map(|c| c / *n as f64 * exposure);
            }
            let v = last;
            for c in 0..col_w {
                rgb[(row as u32 * w + k as u32 * col_w + c) as usize] = v;
            }
        }
    }
    Some((w, height, to_srgb8(&rgb, 1.0)))
}

/// Half the azimuth range about the star's of [`strip`]'s bands (degrees).
pub const STRIP_HALF_WIDTH_DEG: f64 = 20.0;

/// A frame resolved once for every output made of it: its linear sRGB pixels, automatic
/// exposure, tone-mapped 8-bit sRGB, and the exposure's EV relative to the sweep's first frame.
pub struct FrameImage {
    pub width: u32,
    pub height: u32,
    pub linear: Vec<[f64; 3]>,
    pub exposure: f64,
    pub srgb: Vec<u8>,
    pub ev: f64,
}

/// The steps' frames as [`FrameImage`]s, each at its own exposure.
pub fn frame_images(steps: &[Step]) -> Vec<FrameImage> {
    let mut first = None;
    steps
        .iter()
        .filter_map(|s| s.frame.as_ref())
        .map(|f| {
            let linear = f.rgb();
            let exposure = auto_exposure(&linear);
            FrameImage {
                width: f.width,
                height: f.height,
                srgb: to_srgb8(&linear, exposure),
                ev: (exposure / *first.get_or_insert(exposure)).log2(),
                linear,
                exposure,
            }
        })
        .collect()
}

/// An animated PNG (APNG) of equal-sized 8-bit RGB frames, `delay_ms` each, looping.
pub fn encode_apng(frames: &[FrameImage], delay_ms: u16) -> Result<Vec<u8>, String> {
    let (w, h) = (frames[0].width, frames[0].height);
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        enc.set_animated(frames.len() as u32, 0).map_err(|e| e.to_string())?;
        enc.set_frame_delay(delay_ms, 1000).map_err(|e| e.to_string())?;
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        for f in frames {
            wr.write_image_data(&f.srgb).map_err(|e| e.to_string())?;
        }
        wr.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// The files [`write_outputs`] writes under `dir`, frames excluded.
pub const OUTPUT_FILES: [&str; 7] = [
    "twilight.csv",
    "twilight.svg",
    "twilight.png",
    "strip.png",
    "contact.png",
    "animation.png",
    "summary.json",
];

/// Writes every output of a sweep under `dir` as one set (all renamed together at the end):
/// `twilight.csv`, `twilight.svg`/`.png`, `strip.png`, `frames/step-NNN.png` and `.exr`,
/// `contact.png`, `animation.png` (APNG) and `summary.json` (`summary` is its content). Once
/// they are in place, what an earlier sweep wrote there and this one did not is removed
/// ([`remove_stale`]), so the directory holds this sweep only.
pub fn write_outputs(dir: &Path, steps: &[Step], summary: &impl serde::Serialize) -> Result<Vec<PathBuf>, String> {
    use crate::output::{Batch, write_atomically};
    let batch = Batch::begin();
    let mut written = Vec::new();
    let put = |name: &str, bytes: &[u8], written: &mut Vec<PathBuf>| -> Result<(), String> {
        let p = dir.join(name);
        write_atomically(&p, |tmp| std::fs::write(tmp, bytes).map_err(|e| e.to_string()))?;
        written.push(p);
        Ok(())
    };
    put("twilight.csv", csv(steps).as_bytes(), &mut written)?;
    let svg = plot::sweep_svg(steps);
    put("twilight.svg", svg.as_bytes(), &mut written)?;
    let png_path = dir.join("twilight.png");
    crate::report::plot::svg_to_png(&svg, &png_path)?;
    written.push(png_path);
    let frames = frame_images(steps);
    if !frames.is_empty() {
        std::fs::create_dir_all(dir.join("frames")).map_err(|e| format!("{}: {e}", dir.join("frames").display()))?;
        let mut k = 0;
        for s in steps {
            if let Some(f) = &s.frame {
                let base = dir.join(format!("frames/step-{k:03}"));
                let meta = vec![
                    ("star_elevation_deg", s.elevation_deg.to_string()),
                    ("utc", s.utc.map(rfc3339).unwrap_or_default()),
                ];
                crate::film::exr_io::write_exr(f, &base.with_extension("exr"), &meta)?;
                let f = &frames[k];
                crate::film::png_io::write_png(&base.with_extension("png"), f.width, f.height, &f.srgb)?;
                written.push(base.with_extension("png"));
                k += 1;
            }
        }
        if let Some((w, h, data)) = strip(&frames, 96) {
            crate::film::png_io::write_png(&dir.join("strip.png"), w, h, &data)?;
            written.push(dir.join("strip.png"));
        }
        let labels: Vec<String> = steps
            .iter()
            .filter(|s| s.frame.is_some())
            .zip(&frames)
            .map(|(s, f)| {
                let t = s.utc.map(|u| format!("{} ", u.format("%H:%M"))).unwrap_or_default();
                format!("{t}{:+.1}°, {:+.1} EV", s.elevation_deg, f.ev)
            })
            .collect();
        let sheet = plot::contact_sheet_svg(&frames, &labels)?;
        let p = dir.join("contact.png");
        crate::report::plot::svg_to_png(&sheet, &p)?;
        written.push(p);
        put("animation.png", &encode_apng(&frames, 400)?, &mut written)?;
    }
    let json = serde_json::to_string_pretty(summary).map_err(|e| e.to_string())?;
    put("summary.json", json.as_bytes(), &mut written)?;
    batch.commit()?;
    remove_stale(dir, &written)?;
    Ok(written)
}

/// Whether `name` is one of the frames [`write_outputs`] writes (`step-NNN.png`, `.exr`).
fn is_frame_name(name: &str) -> bool {
    let Some(stem) = name.strip_suffix(".png").or_else(|| name.strip_suffix(".exr")) else {
        return false;
    };
    stem.strip_prefix("step-")
        .is_some_and(|n| n.len() >= 3 && n.bytes().all(|b| b.is_ascii_digit()))
}

/// Removes the outputs of an earlier sweep under `dir` that `written` (this sweep's) does not
/// hold: frames named as [`write_outputs`] names them and the files of [`OUTPUT_FILES`]; other
/// files are left alone, and `frames/` is removed once empty.
pub fn remove_stale(dir: &Path, written: &[PathBuf]) -> Result<(), String> {
    let mine = |p: &Path| written.iter().any(|w| w == p) || written.iter().any(|w| w.with_extension("exr") == p);
    for name in OUTPUT_FILES {
        let p = dir.join(name);
        if p.is_file() && !mine(&p) {
            std::fs::remove_file(&p).map_err(|e| format!("cannot remove the stale {}: {e}", p.display()))?;
        }
    }
    let frames = dir.join("frames");
    let Ok(entries) = std::fs::read_dir(&frames) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let p = e.path();
        if is_frame_name(&e.file_name().to_string_lossy()) && p.is_file() && !mine(&p) {
            std::fs::remove_file(&p).map_err(|e| format!("cannot remove the stale {}: {e}", p.display()))?;
        }
    }
    // Only when empty: a directory with files of the user's own stays.
    let _ = std::fs::remove_dir(&frames);
    Ok(())
}

/// Checks before any work that every output of a sweep can be written under `dir` (created,
/// with its parents, when missing): each file of [`OUTPUT_FILES`] and, with `frames`, the
/// `frames/` directory. On an error, the directories this call created are removed again.
pub fn check_outputs(dir: &Path, frames: bool) -> Result<(), String> {
    let missing: Vec<PathBuf> = dir
        .ancestors()
        .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
        .map(Path::to_path_buf)
        .collect();
    std::fs::create_dir_all(dir).map_err(|e| format!("--out {}: cannot create the directory: {e}", dir.display()))?;
    let check = || -> Result<(), String> {
        for name in OUTPUT_FILES {
            crate::output::check_writable(&dir.join(name))?;
        }
        if frames {
            let f = dir.join("frames");
            if f.exists() && !f.is_dir() {
                return Err(format!(
                    "cannot write the frames under {}: it is not a directory",
                    f.display()
                ));
            }
            let probe = if f.is_dir() { f.join("step-000.png") } else { f.clone() };
            crate::output::check_writable(&probe)?;
        }
        Ok(())
    };
    check().inspect_err(|_| {
        for d in &missing {
            let _ = std::fs::remove_dir(d);
        }
    })
}

/// Where, between consecutive steps, `value` first falls below `threshold` going through the
/// sweep in order: the fractional step index, interpolated in log(value). `None` if it never
/// does (or starts below).
pub fn crossing(values: &[f64], threshold: f64) -> Option<f64> {
    if values.first().is_none_or(|v| *v < threshold) {
        return None;
    }
    values.windows(2).enumerate().find_map(|(i, w)| {
        (w[0] >= threshold && w[1] < threshold).then(|| {
            if w[1] > 0.0 && w[0] > 0.0 {
                i as f64 + (w[0].ln() - threshold.ln()) / (w[0].ln() - w[1].ln())
            } else {
                i as f64 + 1.0
            }
        })
    })
}

/// A UTC time as RFC 3339 to the second (`2026-12-13T15:07:47Z`).
pub fn rfc3339(t: chrono::DateTime<chrono::Utc>) -> String {
    t.to_rfc3339_opts(chrono::SecondsFormat::Secs, true)
}

/// When each twilight of [`END_LUX`] ends by dusk's light level in a sweep: where the
/// horizontal illuminance first falls below the level, interpolated in log(lux) between steps —
/// a UTC time in a date sweep (interpolated linearly in time), else "star at …°"; "not within
/// the sweep" when it never does.
pub fn light_level_ends(steps: &[Step]) -> Vec<(&'static str, String)> {
    let lux: Vec<f64> = steps.iter().map(|s| s.illuminance.total().mean).collect();
    END_LUX
        .iter()
        .map(|&(name, level)| {
            let v = crossing(&lux, level).map_or("not within the sweep".to_string(), |f| {
                let (i, t) = (f.floor() as usize, f.fract());
                let (a, b) = (&steps[i], &steps[(i + 1).min(steps.len() - 1)]);
                match (a.utc, b.utc) {
                    (Some(x), Some(y)) => {
                        let ms = ((y - x).num_milliseconds() as f64 * t).round() as i64;
                        rfc3339(x + chrono::Duration::milliseconds(ms))
                    }
                    _ => format!(
                        "star at {:.2}°",
                        a.elevation_deg + t * (b.elevation_deg - a.elevation_deg)
                    ),
                }
            });
            (name, v)
        })
        .collect()
}

/// Light levels that end each twilight by dusk's own measure (horizontal illuminance, lux): the
/// clear-sky values the AMS Glossary of Meteorology gives at the geometric ends — civil ∼3.5–2
/// lx at −6°, nautical ∼0.008 lx at −12°, astronomical ∼6×10⁻⁴ lx at −18° (entries "civil",
/// "nautical" and "astronomical twilight").
pub const END_LUX: [(&str, f64); 3] = [("civil", 3.4), ("nautical", 8e-3), ("astronomical", 6e-4)];

#[cfg(test)]
mod tests;
