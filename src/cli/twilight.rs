//! `dusk twilight`: the flags become a library [`Sweep`]; this checks the outputs, runs it and
//! prints its table.

use crate::cli::TwilightArgs;
use crate::cli::progress::Shown;
use crate::{CliError, load};
use dusk::photometry::estimate::Budget;
use dusk::twilight::{Options, Plan, Sweep, SweepError};

impl From<SweepError> for CliError {
    fn from(e: SweepError) -> Self {
        match e {
            SweepError::Input(m) => CliError::input(m),
            SweepError::Failure(m) => CliError::failure(m),
            SweepError::Interrupted(sig) => CliError {
                message: format!("{}: stopped; no output written", dusk::interrupt::signal_name(sig)),
                code: (128 + sig) as u8,
            },
        }
    }
}

/// The sweep the flags ask for.
fn sweep(a: &TwilightArgs) -> Result<Sweep, CliError> {
    let plan = match &a.date {
        // clap lets --lat and --lon through together without --date.
        None if a.lat.is_some() || a.lon.is_some() => {
            return Err(CliError::input(
                "--lat/--lon without --date: a place is swept only over the clock times of an evening \
                 (--date YYYY-MM-DD); without --date the sweep goes over star elevations (--from, --to, --step)"
                    .to_string(),
            ));
        }
        None => Plan::Elevations {
            from: a.from,
            to: a.to,
            step: a.step,
        },
        Some(date) => {
            let date = dusk::astro::parse_date(date).map_err(|e| CliError::input(format!("--date: {e}")))?;
            let site = dusk::astro::Site::new(a.lat.unwrap_or(f64::NAN), a.lon.unwrap_or(f64::NAN), a.alt)
                .map_err(|e| CliError::input(flag_names(&e)))?;
            Plan::Evening {
                date,
                site,
                minutes: a.minutes,
                refraction: !a.no_refraction,
            }
        }
    };
    let options = Options {
        budget: Budget {
            min: a.min_samples,
            max: a.max_samples,
            rel_error: a.rel_error,
        },
        horizon_elevation_deg: a.horizon_elevation,
        frame_size: a.frame_size,
        frame_spp: a.frame_spp,
    };
    Ok(Sweep {
        plan,
        options,
        night_sky: !a.no_night,
    })
}

/// A site error names the scene key; on the command line it is the flag.
fn flag_names(e: &str) -> String {
    e.replace("site.latitude_deg", "--lat")
        .replace("site.longitude_deg", "--lon")
        .replace("site.altitude_m", "--alt")
}

/// The `dusk twilight` command: a sweep of elevations (or of clock times at a place).
pub fn run_twilight(a: TwilightArgs) -> Result<(), CliError> {
    let base = load(&a.scene)?
        .edit(|d| d.render.set_estimator(a.ms_estimator))
        .map_err(|e| CliError::input(e.0))?;
    let prepared = sweep(&a)?.prepare(&base)?;
    dusk::twilight::check_outputs(&a.out, a.frame_size > 0).map_err(CliError::input)?;
    let mut report = prepared.run(&Shown::on_stderr()).inspect_err(|e| {
        if matches!(e, SweepError::Interrupted(_)) {
            dusk::output::abandon_all();
        }
    })?;
    report.summary.command = std::env::args().collect::<Vec<_>>().join(" ");
    let (steps, summary) = (&report.steps, &report.summary);
    let written = dusk::twilight::write_outputs(&a.out, steps, summary).map_err(CliError::failure)?;
    println!(
        "{:>9} {:>12} {:>7} {:>12} {:>7} {:>8} {:>8} {:>7}",
        "star (°)", "illum (lx)", "±%", "zenith cd/m²", "±%", "V mag", "colour", "ms"
    );
    for s in steps {
        let (e, z) = (s.illuminance.total(), s.zenith.luminance());
        println!(
            "{:>9.2} {:>12.4e} {:>7.2} {:>12.4e} {:>7.2} {:>8} {:>8} {:>7}",
            s.elevation_deg,
            e.mean,
            100.0 * e.relative(),
            z.mean,
            100.0 * z.relative(),
            s.zenith.v_magnitude().map_or("-".into(), |m| format!("{:.2}", m.mean)),
            dusk::photometry::hex_colour(s.zenith.xyz()),
            s.illuminance
                .multiple_share()
                .map_or("-".into(), |m| format!("{:.3}", m.mean)),
        );
    }
    for (name, lux) in dusk::twilight::END_LUX {
        let by_light = summary.ends_by_light_level.get(name).map_or("-", String::as_str);
        match summary.ends_geometric.as_ref().and_then(|g| g.get(name)) {
            Some(g) => println!("{name} twilight ends: {by_light} by dusk's light level ({lux} lx), {g} geometric"),
            None => println!("{name} twilight ends: {by_light} by dusk's light level ({lux} lx)"),
        }
    }
    println!(
        "{} steps in {:.1} s; wrote {} files under {}",
        steps.len(),
        summary.seconds,
        written.len(),
        a.out.display()
    );
    Ok(())
}
