//! `dusk probe`: one line of sight at one wavelength, its spectrum, or its photometry; the
//! library measures, this prints text or JSON.

use crate::cli::ProbeArgs;
use crate::{CliError, load};
use dusk::output::check_writable;
use dusk::photometry::report::{PhotometryProbe, probe_photometry};
use dusk::photometry::{NotPhotometric, check_photometric};
use dusk::scene::Scene;

/// The `dusk probe` command.
pub fn run_probe(a: ProbeArgs) -> Result<(), CliError> {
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
        return photometry(&scene, &a);
    }
    if let Some(path) = &a.spectrum {
        return spectrum(&scene, &a, path);
    }
    let r = dusk::probe::probe(&scene, a.elevation, a.azimuth, wavelength, a.samples);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r).expect("probe result serialises"));
        return Ok(());
    }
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
    Ok(())
}

/// `probe --photometry` / `--illuminance`: photometry over the visible spectrum.
fn photometry(scene: &Scene, a: &ProbeArgs) -> Result<(), CliError> {
    match check_photometric(scene) {
        Err(e @ NotPhotometric::Monochromatic) => {
            return Err(CliError::input(format!(
                "{}: {} (remove it, or probe without --photometry/--illuminance)",
                scene.source,
                e.explain()
            )));
        }
        Err(NotPhotometric::UnitIrradiance) => eprintln!(
            "warning: {}: star.irradiance = \"unit\": the figures below are per unit top-of-atmosphere irradiance \
             (1 W m⁻² nm⁻¹ at every wavelength), not absolute lux or cd/m²",
            scene.source
        ),
        Ok(()) => {}
    }
    let what = PhotometryProbe {
        illuminance: a.illuminance,
        line: a.photometry.then_some((a.elevation, a.azimuth)),
        samples: a.samples,
    };
    let r = probe_photometry(scene, &what);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r).expect("serialises"));
        return Ok(());
    }
    if let Some(e) = &r.illuminance {
        let (t, d, s) = (e.horizontal_illuminance, e.from_light_disk, e.from_sky);
        println!("scene        {}", r.scene);
        println!(
            "illuminance  {:.6e} ± {:.2e} lx (horizontal, at the camera)",
            t.lux, t.stderr
        );
        println!(
            "  light      {:.6e} ± {:.2e} lx (the lights' disks, attenuated)",
            d.lux, d.stderr
        );
        println!("  sky        {:.6e} ± {:.2e} lx", s.lux, s.stderr);
        if let Some(m) = e.multiply_scattered_share_of_sky {
            println!("  ms share   {:.4} ± {:.4} of the sky's", m.mean, m.stderr);
        }
    }
    if let Some(p) = &r.line {
        let l = p.luminance_cd_m2;
        println!("scene        {}", r.scene);
        println!(
            "view         elevation {}°, azimuth {}° from the star, visible spectrum",
            p.elevation_deg, p.azimuth_deg
        );
        println!("luminance    {:.6e} ± {:.2e} cd/m²", l.mean, l.stderr);
        if let Some(m) = p.v_mag_arcsec2 {
            println!(
                "V            {:.3} ± {:.3} mag/arcsec² (Bessell V, Vega zero point)",
                m.mean, m.stderr
            );
        }
        if let Some((x, y)) = p.chromaticity_xy {
            println!("colour       {} (x, y) = ({x:.4}, {y:.4})", p.colour);
        }
        match (p.cct_k, p.duv) {
            (Some(t), Some(duv)) => println!("CCT          {t:.0} K (Duv {duv:+.4})"),
            _ => println!("CCT          none (too far from the Planckian locus, or beyond 1000 K–1e6 K)"),
        }
        if let Some(m) = p.multiply_scattered_share {
            println!("ms share     {:.4} ± {:.4}", m.mean, m.stderr);
        }
    }
    println!("samples      {} in {:.3} s", r.samples, r.seconds);
    Ok(())
}

/// `probe --spectrum CSV`: the spectral radiance of the line of sight every 10 nm.
fn spectrum(scene: &Scene, a: &ProbeArgs, path: &std::path::Path) -> Result<(), CliError> {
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
