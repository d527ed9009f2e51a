//! `dusk converge`: each technique renders the scene in passes that double the sample count,
//! with the same scene and seeds; after each pass the mean absolute error and RMSE against the
//! reference image are recorded with the spp and render seconds. Writes `convergence.csv`,
//! `convergence.svg` and `.png` (MAE against spp and against seconds, log-log) and
//! `summary.json`: for each technique, the time it needs to reach the error `nds` reaches at its
//! largest spp (interpolated on the log-log curve, or extrapolated with the Monte Carlo slope
//! −1/2 beyond its first or last pass), its ratio to `nds` (`time_to_error_speedup`), the per-sample cost
//! ratio (`cost_per_sample_ratio`) and the efficiency ratio 1/(MAE²·time)
//! (`efficiency_ratio`), both at the largest spp.

use super::plot::{Panel, Series, loglog_svg, svg_to_png, write_text};
use super::{image_errors, reference_image::load_or_compute};
use crate::distance::DistanceSamplerKind;
use crate::render::render_samples;
use crate::scene::Scene;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// One pass of one technique.
#[derive(Clone, Debug, Serialize)]
pub struct PassRecord {
    pub technique: String,
    pub spp: u32,
    pub seconds: f64,
    pub mae: f64,
    pub rmse: f64,
}

/// Per-technique summary.
#[derive(Clone, Debug, Serialize)]
pub struct TechniqueSummary {
    pub technique: String,
    pub spp: u32,
    pub seconds: f64,
    pub mae: f64,
    pub rmse: f64,
    /// Seconds to reach the baseline's final MAE.
    pub time_to_error: f64,
    /// Whether `time_to_error` was extrapolated beyond the last pass.
    pub extrapolated: bool,
    pub time_to_error_speedup: f64,
    pub cost_per_sample_ratio: f64,
    pub efficiency_ratio: f64,
    /// Share of the image's variance carried by its brightest 0.1 % of pixels (fireflies).
    pub firefly_share: f64,
}

/// The whole study.
#[derive(Clone, Debug, Serialize)]
pub struct ConvergenceSummary {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub baseline: String,
    pub target_mae: f64,
    pub reference_seconds: f64,
    pub techniques: Vec<TechniqueSummary>,
}

/// The spp after each pass: 1, 2, 4, … up to and including `max_spp`.
pub fn pass_schedule(max_spp: u32) -> Vec<u32> {
    let mut v = Vec::new();
    let mut s = 1;
    while s < max_spp {
        v.push(s);
        s *= 2;
    }
    v.push(max_spp);
    v
}

/// Seconds at which the (seconds, MAE) curve reaches `target` for good: the first pass after
/// which every later pass stays at or below `target`, interpolated log-log with the pass
/// before it. Where even the first pass is below, or the last is still above, the Monte Carlo
/// slope MAE ∝ t^−1/2 extrapolates from that pass (flagged by the second value). Heavy-tailed
/// techniques (NDS at deep twilight) can show a *lower* MAE at 1 spp, when every sample misses
/// the lit part, than later; requiring the curve to stay below keeps that from counting.
pub fn time_to_error(passes: &[PassRecord], target: f64) -> (f64, bool) {
    let last = passes.last().expect("at least one pass");
    if last.mae > target {
        return (last.seconds * (last.mae / target).powi(2), true);
    }
    let k = passes.iter().rposition(|p| p.mae > target).map_or(0, |i| i + 1);
    let p = &passes[k];
    if k == 0 {
        return (p.seconds * (p.mae / target).powi(2), p.mae < target);
    }
    let q = &passes[k - 1];
    let f = (target.ln() - q.mae.ln()) / (p.mae.ln() - q.mae.ln());
    ((q.seconds.ln() + f * (p.seconds.ln() - q.seconds.ln())).exp(), false)
}

/// Runs the study and writes its files into `dir`.
pub fn converge(
    scene: &Scene,
    samplers: &[DistanceSamplerKind],
    max_spp: u32,
    dir: &Path,
    reference: Option<&Path>,
) -> Result<ConvergenceSummary, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    // Every file of the study (the cached reference included) lands together, or none does.
    let batch = crate::output::Batch::begin();
    let t0 = Instant::now();
    let (reference_img, computed) = load_or_compute(scene, dir, reference, 8 * max_spp)?;
    let reference_seconds = if computed { t0.elapsed().as_secs_f64() } else { 0.0 };
    let (w, h) = scene.camera.resolution();

    let mut records: Vec<PassRecord> = Vec::new();
    let mut fireflies = Vec::new();
    for &kind in samplers {
        let s = scene.with_sampler(kind);
        s.prepare();
        let mut film = s.film();
        let (mut prev, mut seconds) = (0u32, 0.0);
        for spp in pass_schedule(max_spp) {
            let start = Instant::now();
            render_samples(&s, &mut film, prev, spp, None);
            seconds += start.elapsed().as_secs_f64();
            prev = spp;
            let (mae, rmse) = image_errors(&film, &reference_img);
            records.push(PassRecord {
                technique: kind.name().into(),
                spp,
                seconds,
                mae,
                rmse,
            });
        }
        fireflies.push(super::firefly_share(&film));
    }

    // Summaries relative to the baseline (nds if present, else the first technique).
    let baseline = if samplers.contains(&DistanceSamplerKind::Nds) {
        DistanceSamplerKind::Nds
    } else {
        samplers[0]
    };
    let of = |k: DistanceSamplerKind| {
        records
            .iter()
            .filter(|r| r.technique == k.name())
            .cloned()
            .collect::<Vec<_>>()
    };
    let base = of(baseline);
    let base_last = base.last().expect("baseline passes").clone();
    let target = base_last.mae;
    // By definition the baseline reaches its own final error at its final time.
    let base_tte = base_last.seconds;
    let eff = |r: &PassRecord| 1.0 / (r.mae * r.mae * r.seconds);
    let techniques = samplers
        .iter()
        .enumerate()
        .map(|(i, &k)| {
            let passes = of(k);
            let last = passes.last().expect("passes").clone();
            let (tte, extrapolated) = if k == baseline {
                (base_tte, false)
            } else {
                time_to_error(&passes, target)
            };
            TechniqueSummary {
                technique: k.name().into(),
                spp: last.spp,
                seconds: last.seconds,
                mae: last.mae,
                rmse: last.rmse,
                time_to_error: tte,
                extrapolated,
                time_to_error_speedup: base_tte / tte,
                cost_per_sample_ratio: (last.seconds / last.spp as f64) / (base_last.seconds / base_last.spp as f64),
                efficiency_ratio: eff(&last) / eff(&base_last),
                firefly_share: fireflies[i],
            }
        })
        .collect();
    let summary = ConvergenceSummary {
        scene: scene.source.clone(),
        width: w,
        height: h,
        baseline: baseline.name().into(),
        target_mae: target,
        reference_seconds,
        techniques,
    };

    // Files: CSV, plots, summary.
    let mut csv = String::from("technique,spp,seconds,mae,rmse\n");
    for r in &records {
        csv.push_str(&format!(
            "{},{},{:.6},{:.9e},{:.9e}\n",
            r.technique, r.spp, r.seconds, r.mae, r.rmse
        ));
    }
    write_text(&dir.join("convergence.csv"), &csv)?;
    let series = |x: &dyn Fn(&PassRecord) -> f64| -> Vec<Series> {
        samplers
            .iter()
            .map(|k| Series {
                name: k.name().into(),
                points: of(*k).iter().map(|r| (x(r), r.mae)).collect(),
            })
            .collect()
    };
    let panels = [
        Panel {
            title: format!("{} — error against samples", scene.source),
            x_label: "samples per pixel".into(),
            y_label: "mean absolute error".into(),
            series: series(&|r| r.spp as f64),
        },
        Panel {
            title: "error against render time".into(),
            x_label: "render seconds".into(),
            y_label: "mean absolute error".into(),
            series: series(&|r| r.seconds),
        },
    ];
    let svg = loglog_svg(&panels);
    write_text(&dir.join("convergence.svg"), &svg)?;
    svg_to_png(&svg, &dir.join("convergence.png"))?;
    write_text(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary).expect("summary serialises"),
    )?;
    batch.commit()?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_and_interpolation() {
        assert_eq!(pass_schedule(16), vec![1, 2, 4, 8, 16]);
        assert_eq!(pass_schedule(12), vec![1, 2, 4, 8, 12]);
        assert_eq!(pass_schedule(1), vec![1]);
        let rec = |s: f64, m: f64| PassRecord {
            technique: "x".into(),
            spp: 1,
            seconds: s,
            mae: m,
            rmse: m,
        };
        let passes = [rec(1.0, 1.0), rec(4.0, 0.5), rec(16.0, 0.25)];
        // MAE ∝ t^-1/2: reaching 0.5/√2 takes 8 s.
        let (t, ex) = time_to_error(&passes, 0.5 / 2f64.sqrt());
        assert!((t - 8.0).abs() < 1e-9 && !ex);
        let (t, ex) = time_to_error(&passes, 0.125);
        assert!((t - 64.0).abs() < 1e-9 && ex);
        let (t, ex) = time_to_error(&passes, 2.0);
        assert!((t - 0.25).abs() < 1e-9 && ex);
        // A curve that dips below the target early and comes back up counts from where it
        // stays below.
        let bumpy = [rec(1.0, 0.1), rec(2.0, 0.4), rec(4.0, 0.2), rec(8.0, 0.1)];
        let (t, ex) = time_to_error(&bumpy, 0.2);
        assert!((t - 4.0).abs() < 1e-9 && !ex, "{t}");
    }
}
