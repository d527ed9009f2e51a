//! A twilight sweep as one value: its plan (elevations, or the clock times of an evening at a
//! place) and options; [`Sweep::prepare`] checks everything and places the star at each step
//! before any work, [`PreparedSweep::run`] measures the steps and returns a [`SweepReport`]
//! whose [`Summary`] serialises as `summary.json`.

use super::{MAX_STEPS, Options, Step, elevations, light_level_ends, measure, rfc3339, scene_at};
use crate::astro::Site;
use crate::progress::Progress;
use crate::scene::Scene;
use chrono::{DateTime, NaiveDate, Utc};
use serde::Serialize;
use std::collections::BTreeMap;

/// Where the star goes in a sweep.
#[derive(Clone, Debug, PartialEq)]
pub enum Plan {
    /// Star elevations from `from` towards `to` every `step` degrees (the scene's azimuth).
    Elevations { from: f64, to: f64, step: f64 },
    /// The Sun over the evening of `date` at `site`, every `minutes`, refracted or not.
    Evening {
        date: NaiveDate,
        site: Site,
        minutes: f64,
        refraction: bool,
    },
}

/// A sweep: its plan and what each step measures; `night_sky` adds the night sky's own light
/// to a scene without a `[night]` table.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub plan: Plan,
    pub options: Options,
    pub night_sky: bool,
}

/// One step of a plan: the star's elevation and azimuth (degrees), and the clock time of a date
/// sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StarAt {
    pub elevation_deg: f64,
    pub azimuth_deg: f64,
    pub utc: Option<DateTime<Utc>>,
}

/// Why a sweep did not give its report.
#[derive(Clone, Debug, PartialEq)]
pub enum SweepError {
    /// A bad plan, option or scene, found before any work (the message names the flag or key).
    Input(String),
    /// A failure while working.
    Failure(String),
    /// Stopped by this signal ([`crate::interrupt`]); the steps done are dropped.
    Interrupted(i32),
}

impl std::fmt::Display for SweepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SweepError::Input(m) | SweepError::Failure(m) => f.write_str(m),
            SweepError::Interrupted(s) => write!(f, "{}: stopped", crate::interrupt::signal_name(*s)),
        }
    }
}

impl std::error::Error for SweepError {}

/// The geometric ends of an evening's twilights (almanac definitions): RFC 3339 times, or why
/// there is none.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GeometricEnds {
    pub sunset: String,
    pub civil: String,
    pub nautical: String,
    pub astronomical: String,
}

impl GeometricEnds {
    /// The end of the twilight named as in [`super::END_LUX`] (or "sunset").
    pub fn get(&self, name: &str) -> Option<&str> {
        Some(match name {
            "sunset" => &self.sunset,
            "civil" => &self.civil,
            "nautical" => &self.nautical,
            "astronomical" => &self.astronomical,
            _ => return None,
        })
    }
}

/// What `summary.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub scene: String,
    /// The command line that ran the sweep (set by the front end; empty otherwise).
    pub command: String,
    pub steps: usize,
    pub seconds: f64,
    pub rel_error_target: f64,
    /// The fewest and most samples of each figure.
    pub samples_per_figure: [u64; 2],
    /// [`light_level_ends`] by twilight.
    pub ends_by_light_level: BTreeMap<String, String>,
    /// The geometric ends of a date sweep; `null` for an elevation sweep.
    pub ends_geometric: Option<GeometricEnds>,
    pub light_levels_lux: BTreeMap<String, f64>,
}

/// The steps of a sweep and its summary.
#[derive(Clone, Debug)]
pub struct SweepReport {
    pub steps: Vec<Step>,
    pub summary: Summary,
}

/// A sweep checked and planned: the scene it measures and the star's positions.
#[derive(Clone, Debug)]
pub struct PreparedSweep {
    pub scene: Scene,
    pub positions: Vec<StarAt>,
    pub options: Options,
    pub ends_geometric: Option<GeometricEnds>,
}

impl Sweep {
    /// Checks the options and the scene, adds the night sky, and places the star at every step;
    /// all before any work. Errors are [`SweepError::Input`].
    pub fn prepare(&self, base: &Scene) -> Result<PreparedSweep, SweepError> {
        let input = SweepError::Input;
        let scene = if self.night_sky {
            super::with_night_sky(base).map_err(input)?
        } else {
            base.clone()
        };
        crate::photometry::check_photometric(&scene).map_err(|e| {
            input(format!(
                "{}: {}{}",
                scene.source,
                e.explain(),
                match e {
                    crate::photometry::NotPhotometric::Monochromatic => " (remove it for dusk twilight)",
                    crate::photometry::NotPhotometric::UnitIrradiance => "",
                }
            ))
        })?;
        let o = &self.options;
        if !(0.0..90.0).contains(&o.horizon_elevation_deg) {
            return Err(input(format!(
                "--horizon-elevation {}: must be in [0, 90) degrees",
                o.horizon_elevation_deg
            )));
        }
        if o.budget.min > o.budget.max {
            return Err(input(format!(
                "--min-samples {} --max-samples {}: the minimum exceeds the maximum",
                o.budget.min, o.budget.max
            )));
        }
        let (positions, ends_geometric) = match &self.plan {
            Plan::Elevations { from, to, step } => {
                let azimuth_deg = scene.star_azimuth_deg();
                let at = elevations(*from, *to, *step).map_err(input)?;
                let at = at.into_iter().map(|elevation_deg| StarAt {
                    elevation_deg,
                    azimuth_deg,
                    utc: None,
                });
                (at.collect(), None)
            }
            Plan::Evening {
                date,
                site,
                minutes,
                refraction,
            } => (
                evening_plan(*date, site, *minutes, *refraction).map_err(input)?,
                Some(geometric_ends(*date, site)),
            ),
        };
        Ok(PreparedSweep {
            scene,
            positions,
            options: *o,
            ends_geometric,
        })
    }

    /// [`Sweep::prepare`], then [`PreparedSweep::run`].
    pub fn run(&self, base: &Scene, progress: &dyn Progress) -> Result<SweepReport, SweepError> {
        self.prepare(base)?.run(progress)
    }
}

impl PreparedSweep {
    /// Measures every step; progress is one stage, "twilight", counting steps (with the star's
    /// position as its message). An interruption ends the sweep with
    /// [`SweepError::Interrupted`] after the step in progress.
    pub fn run(&self, progress: &dyn Progress) -> Result<SweepReport, SweepError> {
        let start = std::time::Instant::now();
        progress.start("twilight", self.positions.len() as u64, "steps");
        let mut steps: Vec<Step> = Vec::with_capacity(self.positions.len());
        for p in &self.positions {
            let when = p.utc.map(|u| format!(" at {}", rfc3339(u))).unwrap_or_default();
            progress.message(&format!("star {:+.2}°{when}", p.elevation_deg));
            let scene = scene_at(&self.scene, p.elevation_deg, p.azimuth_deg).map_err(SweepError::Input)?;
            let step = measure(&scene, &self.options, p.utc, p.azimuth_deg).map_err(SweepError::Failure)?;
            if let Some(sig) = crate::interrupt::requested() {
                progress.finish();
                return Err(SweepError::Interrupted(sig));
            }
            steps.push(step);
            progress.advance(1);
        }
        progress.finish();
        let budget = self.options.budget;
        let summary = Summary {
            scene: self.scene.source.clone(),
            command: String::new(),
            steps: steps.len(),
            seconds: start.elapsed().as_secs_f64(),
            rel_error_target: budget.rel_error,
            samples_per_figure: [budget.min, budget.max],
            ends_by_light_level: light_level_ends(&steps)
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
            ends_geometric: self.ends_geometric.clone(),
            light_levels_lux: super::END_LUX.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
        };
        Ok(SweepReport { steps, summary })
    }
}

/// The Sun's positions over the evening of `date` at `site`: (elevation, compass azimuth, UTC)
/// every `minutes`, from SPA (refracted if `refraction`).
pub fn evening_plan(date: NaiveDate, site: &Site, minutes: f64, refraction: bool) -> Result<Vec<StarAt>, String> {
    let (t0, t1) = crate::astro::evening_span(date, site).ok_or_else(|| {
        format!(
            "--date {date} --lat {} --lon {}: the Sun neither sets nor dips below the horizon that evening",
            site.latitude_deg, site.longitude_deg
        )
    })?;
    let step = chrono::Duration::milliseconds((minutes * 60_000.0).round() as i64);
    let mut plan = Vec::new();
    let mut t = t0;
    while t <= t1 {
        if plan.len() >= MAX_STEPS {
            return Err(format!(
                "--minutes {minutes}: more than {MAX_STEPS} steps over the evening ({t0} to {t1}); take a longer step"
            ));
        }
        let p = crate::astro::sun_position(t, site, refraction);
        plan.push(StarAt {
            elevation_deg: p.elevation_deg,
            azimuth_deg: p.azimuth_deg,
            utc: Some(t),
        });
        t += step;
    }
    Ok(plan)
}

/// The geometric ends of the evening's twilights at `site`. Where one has no end that
/// evening, it says why: the Sun stays above its depression all day (white nights), or never
/// climbs to it (polar night).
pub fn geometric_ends(date: NaiveDate, site: &Site) -> GeometricEnds {
    let t = crate::astro::evening_twilight(date, site);
    let highest = highest_elevation_deg(date, site);
    let f = |x: Option<DateTime<Utc>>, depression_deg: f64| match x {
        Some(t) => rfc3339(t),
        None if highest < depression_deg => "none (the Sun does not get that high)".to_string(),
        None => "none (the Sun does not get that low)".to_string(),
    };
    GeometricEnds {
        sunset: f(t.sunset, -0.8333),
        civil: f(t.civil_end, -6.0),
        nautical: f(t.nautical_end, -12.0),
        astronomical: f(t.astronomical_end, -18.0),
    }
}

/// The Sun's highest geometric elevation (degrees) over the 24 hours about local mean noon of
/// `date` at `site`, sampled every 5 minutes (the elevation near its maximum changes by far
/// less than a degree in 5 minutes).
fn highest_elevation_deg(date: NaiveDate, site: &Site) -> f64 {
    let noon = crate::astro::local_noon(date, site);
    (-144..=144)
        .map(|k| noon + chrono::Duration::minutes(5 * k))
        .filter_map(|t| crate::astro::try_sun_position(t, site, false).ok())
        .map(|p| p.elevation_deg)
        .fold(f64::NEG_INFINITY, f64::max)
}
