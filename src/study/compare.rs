//! `dusk compare`: equal-time renders of one scene with several techniques — distance samplers,
//! or (`--estimators`) multiple-scattering estimators. Each technique
//! renders in passes that double its sample count until its time budget is spent (the last
//! pass is sized to the remaining time from the measured cost per sample); then each image is
//! written as `DIR/<technique>.exr`, and `DIR/compare.png` shows the reference and every
//! technique side by side, all at the reference's exposure, labelled with name, spp and MAE.

use super::plot::{svg_to_png, write_text};
use super::{image_errors, reference_image::load_or_compute};
use crate::distance::DistanceSamplerKind;
use crate::film::Film;
use crate::film::exr_io::write_exr;
use crate::film::tonemap::{exposure, to_srgb8};
use crate::integrator::MsEstimator;
use crate::render::render_samples;
use crate::scene::Scene;
use base64::Engine;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// The result for one technique.
#[derive(Clone, Debug, Serialize)]
pub struct CompareEntry {
    pub technique: String,
    pub spp: u32,
    pub seconds: f64,
    pub mae: f64,
    pub rmse: f64,
    /// Share of the image's variance carried by its brightest 0.1 % of pixels (fireflies).
    pub firefly_share: f64,
}

/// A technique compared: a distance sampler, or a multiple-scattering estimator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Technique {
    Sampler(DistanceSamplerKind),
    Estimator(MsEstimator),
}

impl Technique {
    pub fn name(self) -> &'static str {
        match self {
            Technique::Sampler(k) => k.name(),
            Technique::Estimator(e) => e.name(),
        }
    }

    /// `scene` rendered with this technique (an estimator's guide is built here, outside the
    /// timed render).
    pub fn apply(self, scene: &Scene) -> Scene {
        let s = match self {
            Technique::Sampler(k) => scene.with_sampler(k),
            Technique::Estimator(e) => scene
                .with_changes(&[], &[format!("render.ms_estimator={}", e.name())])
                .expect("a valid scene stays valid with another estimator"),
        };
        s.prepare();
        s
    }
}

/// Renders `s` for about `budget` seconds.
pub fn render_for(s: &Scene, budget: f64) -> (Film, u32, f64) {
    let mut film = s.film();
    let (mut spp, mut seconds) = (0u32, 0.0f64);
    let mut next = 1u32;
    loop {
        let start = Instant::now();
        render_samples(s, &mut film, spp, spp + next, None);
        seconds += start.elapsed().as_secs_f64();
        spp += next;
        let per_spp = seconds / spp as f64;
        let remaining = budget - seconds;
        if remaining <= 0.5 * per_spp {
            return (film, spp, seconds);
        }
        // Double, but never past what the remaining time allows.
        next = spp.min((remaining / per_spp).round().max(1.0) as u32);
    }
}

/// Runs the comparison and writes its files into `dir`.
pub fn compare(
    scene: &Scene,
    techniques: &[Technique],
    budget: f64,
    dir: &Path,
    reference: Option<&Path>,
) -> Result<Vec<CompareEntry>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    // Every file of the study (the cached reference included) lands together, or none does.
    let batch = crate::output::Batch::begin();
    // A long-render reference (multiple scattering) gets about four budgets' worth of samples.
    let long_spp = {
        scene.prepare();
        let mut probe = scene.film();
        let start = Instant::now();
        render_samples(scene, &mut probe, 0, 1, None);
        ((4.0 * budget / start.elapsed().as_secs_f64().max(1e-6)) as u32).clamp(16, 1 << 16)
    };
    let (reference_img, _) = load_or_compute(scene, dir, reference, long_spp)?;
    let (w, h) = scene.camera.resolution();
    let scale = exposure(&reference_img, scene.render.exposure_ev);
    let mut panels = vec![("reference".to_string(), to_srgb8(&reference_img, scale))];
    let mut entries = Vec::new();
    for &kind in techniques {
        let (film, spp, seconds) = render_for(&kind.apply(scene), budget);
        let (mae, rmse) = image_errors(&film, &reference_img);
        let meta = [
            ("technique", kind.name().to_string()),
            ("spp", spp.to_string()),
            ("render_seconds", format!("{seconds:.3}")),
            ("scene", scene.source.clone()),
        ];
        write_exr(&film, &dir.join(format!("{}.exr", kind.name())), &meta)?;
        panels.push((
            format!("{} — {spp} spp, {seconds:.1} s, MAE {mae:.3e}", kind.name()),
            to_srgb8(&film.rgb(), scale),
        ));
        let firefly_share = super::firefly_share(&film);
        entries.push(CompareEntry {
            technique: kind.name().into(),
            spp,
            seconds,
            mae,
            rmse,
            firefly_share,
        });
    }
    write_text(
        &dir.join("compare.json"),
        &serde_json::to_string_pretty(&entries).expect("serialises"),
    )?;

    // Compose the panels side by side with labels underneath (an SVG with embedded PNGs).
    let scale = (480.0 / w as f64).clamp(1.0, 4.0);
    let (pw, ph) = (w as f64 * scale, h as f64 * scale);
    let total_w = pw * panels.len() as f64 + 10.0 * (panels.len() as f64 + 1.0);
    let mut svg = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{total_w}" height="{}" font-family="DejaVu Sans, sans-serif" font-size="13"><rect width="100%" height="100%" fill="white"/>"#,
        ph + 40.0
    );
    for (i, (label, rgb)) in panels.iter().enumerate() {
        let x = 10.0 + i as f64 * (pw + 10.0);
        let png = crate::film::png_io::encode_png(w, h, rgb)?;
        let b64 = base64::engine::general_purpose::STANDARD.encode(png);
        svg.push_str(&format!(
            r#"<image x="{x}" y="8" width="{pw}" height="{ph}" style="image-rendering:pixelated" href="data:image/png;base64,{b64}"/><text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            x + pw / 2.0,
            ph + 28.0,
            label.replace('&', "&amp;").replace('<', "&lt;")
        ));
    }
    svg.push_str("</svg>");
    svg_to_png(&svg, &dir.join("compare.png"))?;
    batch.commit()?;
    Ok(entries)
}
