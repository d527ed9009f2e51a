//! `dusk compare`: equal-time renders of one scene with several techniques — distance samplers,
//! (`--estimators`) multiple-scattering estimators, or (`--variant`) named sets of the scene's
//! overrides. The techniques take turns in
//! [`ROUNDS`] time slices (in order, then in reverse, …), so a shared machine's wandering speed
//! slows them alike; within its slices each renders in passes that double its sample count (the
//! last sized to the remaining time from the measured cost per sample); then each image is
//! written as `DIR/<technique>.exr`, and `DIR/compare.png` shows the reference and every
//! technique side by side, all at the reference's exposure, labelled with name, spp and MAE.

use super::plot::{svg_to_png, write_text};
use super::{image_errors, reference_image::load_or_compute};
use crate::distance::DistanceSamplerKind;
use crate::film::Film;
use crate::film::exr_io::write_exr;
use crate::film::tonemap::{exposure, to_srgb8};
use crate::integrator::EstimatorChoice;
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
    /// Share of the image's variance carried by its brightest 0.1 % of pixels (fireflies),
    /// from the pixels' sample variance.
    pub firefly_share: f64,
    /// The same pixels' share of the squared error against the reference: the realised error,
    /// honest also for Sobol pixel samples ([`super::firefly_error_share`]).
    pub firefly_error_share: f64,
    /// The share of the squared *relative* error carried by the 0.1 % of pixels whose relative
    /// error is largest: fireflies wherever they lie, whatever the image's spread of brightness
    /// ([`super::firefly_relative_share`]).
    pub firefly_relative_share: f64,
}

/// A technique compared: a distance sampler, a multiple-scattering estimator, or a named
/// variant of the scene (its own `--set` overrides, for an ablation).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Technique {
    Sampler(DistanceSamplerKind),
    Estimator(EstimatorChoice),
    Variant { name: String, overrides: Vec<String> },
}

impl Technique {
    pub fn name(&self) -> &str {
        match self {
            Technique::Sampler(k) => k.name(),
            Technique::Estimator(e) => e.name(),
            Technique::Variant { name, .. } => name,
        }
    }

    /// Parses `NAME:KEY=VALUE[;KEY=VALUE…]` (`--variant`), checking the name (it names the
    /// variant's EXR: letters, digits, `-`, `_`, `.`) and the overrides against `scene`.
    pub fn parse_variant(spec: &str, scene: &Scene) -> Result<Technique, String> {
        let Some((name, sets)) = spec.split_once(':') else {
            return Err(format!(
                "--variant: {spec:?} must be NAME:KEY=VALUE[;KEY=VALUE…], e.g. df97:render.guide.distance_fraction=0.97"
            ));
        };
        let name = name.trim();
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)) {
            return Err(format!(
                "--variant: the name {name:?} must be letters, digits, '-', '_' or '.' (it names DIR/NAME.exr)"
            ));
        }
        let overrides: Vec<String> = sets
            .split(';')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect();
        if overrides.is_empty() {
            return Err(format!("--variant {name}: give at least one KEY=VALUE after the ':'"));
        }
        scene
            .with_changes(&[], &overrides)
            .map_err(|e| format!("--variant {name}: {}", e.0))?;
        Ok(Technique::Variant {
            name: name.to_string(),
            overrides,
        })
    }

    /// `scene` rendered with this technique (an estimator's guide is built here, outside the
    /// timed render).
    pub fn apply(&self, scene: &Scene) -> Scene {
        let s = match self {
            Technique::Sampler(k) => scene.with_sampler(*k),
            Technique::Estimator(e) => scene
                .edit(|d| d.render.set_estimator(*e))
                .expect("a valid scene stays valid with another estimator"),
            Technique::Variant { overrides, .. } => scene
                .with_changes(&[], overrides)
                .expect("a variant's overrides were checked when parsed"),
        };
        s.prepare();
        s
    }
}

/// Time slices of an equal-time comparison: the techniques take turns in this many rounds, so
/// that a machine whose speed wanders (a shared one) slows them alike.
pub const ROUNDS: u32 = 8;

/// One technique's progress through its share of an equal-time comparison.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Progress {
    /// Samples per pixel rendered so far.
    pub spp: u32,
    /// Render time spent so far (s).
    pub seconds: f64,
    /// Seconds per sample of the latest pass (0 before the first).
    pub per_spp: f64,
}

impl Progress {
    /// Renders passes until about `until` seconds are spent in all, through `render(from, to)`
    /// (samples `from..to` per pixel, returning its seconds): the first pass is one sample, each
    /// later one doubles the count but never past what the remaining time allows at the latest
    /// pass's cost per sample (the machine's speed may have changed since the first); it stops
    /// once less than half a sample's cost remains.
    pub fn advance(&mut self, until: f64, mut render: impl FnMut(u32, u32) -> f64) {
        loop {
            let remaining = until - self.seconds;
            let next = if self.spp == 0 {
                1
            } else {
                if remaining <= 0.5 * self.per_spp {
                    return;
                }
                self.spp
                    .min((remaining / self.per_spp.max(1e-12)).round().max(1.0) as u32)
            };
            let s = render(self.spp, self.spp + next);
            self.seconds += s;
            self.spp += next;
            self.per_spp = s / next as f64;
        }
    }
}

/// Shares `budget` seconds among `n` techniques in [`ROUNDS`] turns: round `i` brings each to
/// `i/ROUNDS` of its budget, the techniques in order in odd rounds and in reverse in even ones
/// (A B, B A, …), so a drift of the machine's speed within the comparison falls on all of them
/// alike. `render(technique, from, to)` renders samples `from..to` of one and returns the seconds.
pub fn share_time(n: usize, budget: f64, mut render: impl FnMut(usize, u32, u32) -> f64) -> Vec<Progress> {
    let mut progress = vec![Progress::default(); n];
    for round in 1..=ROUNDS {
        let until = budget * round as f64 / ROUNDS as f64;
        let order: Vec<usize> = if round % 2 == 1 {
            (0..n).collect()
        } else {
            (0..n).rev().collect()
        };
        for i in order {
            progress[i].advance(until, |from, to| render(i, from, to));
        }
    }
    progress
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
    // Every technique's scene prepared (its guide built) before the clock starts.
    let scenes: Vec<Scene> = techniques.iter().map(|k| k.apply(scene)).collect();
    let mut films: Vec<Film> = scenes.iter().map(|s| s.film()).collect();
    let progress = share_time(scenes.len(), budget, |i, from, to| {
        let start = Instant::now();
        render_samples(&scenes[i], &mut films[i], from, to, None);
        start.elapsed().as_secs_f64()
    });
    for ((kind, film), p) in techniques.iter().zip(films).zip(progress) {
        let (spp, seconds) = (p.spp, p.seconds);
        let (mae, rmse) = image_errors(&film, &reference_img);
        let meta = [
            ("technique", kind.name().to_string()),
            ("spp", spp.to_string()),
            ("render_seconds", format!("{seconds:.3}")),
            ("scene", scene.source.clone()),
        ];
        write_exr(&film, &dir.join(format!("{}.exr", kind.name())), &meta)?;
        panels.push((
            format!("{}\n{spp} spp, {seconds:.1} s, MAE {mae:.3e}", kind.name()),
            to_srgb8(&film.rgb(), scale),
        ));
        let firefly_share = super::firefly_share(&film);
        let firefly_error_share = super::firefly_error_share(&film, &reference_img);
        let firefly_relative_share = super::firefly_relative_share(&film, &reference_img);
        entries.push(CompareEntry {
            technique: kind.name().into(),
            spp,
            seconds,
            mae,
            rmse,
            firefly_share,
            firefly_error_share,
            firefly_relative_share,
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
        ph + 56.0
    );
    for (i, (label, rgb)) in panels.iter().enumerate() {
        let x = 10.0 + i as f64 * (pw + 10.0);
        let png = crate::film::png_io::encode_png(w, h, rgb)?;
        let b64 = base64::engine::general_purpose::STANDARD.encode(png);
        svg.push_str(&format!(
            r#"<image x="{x}" y="8" width="{pw}" height="{ph}" style="image-rendering:pixelated" href="data:image/png;base64,{b64}"/>"#
        ));
        // The technique's name, and its figures on a line of their own (panels may be narrow).
        for (j, line) in label.lines().enumerate() {
            svg.push_str(&format!(
                r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
                x + pw / 2.0,
                ph + 28.0 + 16.0 * j as f64,
                line.replace('&', "&amp;").replace('<', "&lt;")
            ));
        }
    }
    svg.push_str("</svg>");
    svg_to_png(&svg, &dir.join("compare.png"))?;
    batch.commit()?;
    Ok(entries)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A simulated machine that slows down as it works: a sample of technique `i` costs
    /// `cost[i]·(1 + clock/20 s)`. Returns each technique's progress under `share_time`, and
    /// under one technique's whole budget after the other's (the order before time slices).
    fn drifting(cost: [f64; 2], budget: f64) -> (Vec<Progress>, Vec<Progress>) {
        let machine = || {
            let mut clock = 0.0;
            move |i: usize, from: u32, to: u32| {
                let s = (to - from) as f64 * cost[i] * (1.0 + clock / 20.0);
                clock += s;
                s
            }
        };
        let shared = share_time(2, budget, machine());
        let mut pass = machine();
        let mut one_after_other = vec![Progress::default(); 2];
        for (i, p) in one_after_other.iter_mut().enumerate() {
            p.advance(budget, |from, to| pass(i, from, to));
        }
        (shared, one_after_other)
    }

    #[test]
    fn time_slices_share_a_drifting_machine_fairly() {
        let budget = 20.0;
        let (shared, one_after_other) = drifting([0.01, 0.01], budget);
        // The drift is strong: one technique after the other, the first gets far more samples.
        let r = one_after_other[0].spp as f64 / one_after_other[1].spp as f64;
        assert!(r > 1.3, "the simulated drift should favour the first: {r}");
        // In time slices two equal techniques get equal samples, and each its budget.
        let r = shared[0].spp as f64 / shared[1].spp as f64;
        assert!((r - 1.0).abs() < 0.03, "equal techniques, unequal samples: {shared:?}");
        for p in &shared {
            assert!((p.seconds - budget).abs() < 0.02 * budget, "budget not kept: {p:?}");
        }
        // A technique twice as costly gets half the samples.
        let (shared, _) = drifting([0.01, 0.02], budget);
        let r = shared[0].spp as f64 / shared[1].spp as f64;
        assert!((r - 2.0).abs() < 0.06, "{shared:?}");
    }
}
