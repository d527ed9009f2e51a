//! `dusk converge` and `dusk compare`: the studies run in the library; this checks their
//! inputs and prints their tables.

use crate::cli::{CompareArgs, ConvergeArgs, StudyArgs};
use crate::{CliError, load_with, prepare_dir};
use dusk::scene::Scene;

/// The study's scene at its requested size, and its samplers.
fn study_setup(s: &StudyArgs) -> Result<(Scene, Vec<dusk::distance::DistanceSamplerKind>), CliError> {
    let samplers = dusk::study::parse_samplers(&s.samplers).map_err(CliError::input)?;
    let scene = load_with(&s.scene, |d| {
        if let Some(w) = s.width {
            d.camera.width = w;
        }
        if let Some(h) = s.height {
            d.camera.height = h;
        }
    })?;
    // Everything about the inputs and the output directory is checked before any work.
    if let Some(r) = &s.reference {
        dusk::study::reference_image::read_reference(&scene, r).map_err(CliError::input)?;
    }
    Ok((scene, samplers))
}

pub fn run_converge(a: ConvergeArgs) -> Result<(), CliError> {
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

pub fn run_compare(a: CompareArgs) -> Result<(), CliError> {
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
