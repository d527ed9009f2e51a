//! `render.estimator`: the scene's choice of multiple-scattering estimator, and what `auto`
//! resolves to for a world and camera ([`auto_estimator`]).

use super::Estimator;
use serde::{Deserialize, Serialize};

/// The multiple-scattering estimator a scene asks for (`render.estimator`): `auto`, resolved
/// when the scene is built, or a fixed one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum EstimatorChoice {
    /// `guided` where the planet's shadow covers the camera's sky, else `baseline`
    /// ([`auto_estimator`]).
    #[default]
    Auto,
    /// This estimator.
    Fixed(Estimator),
}

/// The old name of [`EstimatorChoice`] (the `--ms-estimator` flag parses it).
pub type MsEstimator = EstimatorChoice;

impl EstimatorChoice {
    /// Every choice, in documentation order.
    pub const ALL: [EstimatorChoice; 5] = [
        EstimatorChoice::Fixed(Estimator::Baseline),
        EstimatorChoice::Fixed(Estimator::StarDirected),
        EstimatorChoice::Fixed(Estimator::Guided),
        EstimatorChoice::Fixed(Estimator::Twilight),
        EstimatorChoice::Auto,
    ];

    /// The name used in the TOML and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            EstimatorChoice::Auto => "auto",
            EstimatorChoice::Fixed(e) => e.name(),
        }
    }

    /// The allowed names, quoted and comma-separated.
    pub fn allowed() -> String {
        Self::ALL
            .iter()
            .map(|k| format!("\"{}\"", k.name()))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Parses a name; the error lists the allowed ones.
    pub fn parse(name: &str) -> Result<Self, String> {
        Self::ALL.into_iter().find(|k| k.name() == name).ok_or_else(|| {
            format!(
                "unknown multiple-scattering estimator {name:?}: allowed are {}",
                Self::allowed()
            )
        })
    }

    /// The estimator for `world` seen from `camera` (`auto` resolved by [`auto_estimator`]).
    pub fn resolve(self, world: &crate::world::World, camera: crate::math::DVec3) -> Estimator {
        match self {
            EstimatorChoice::Auto => auto_estimator(world, camera),
            EstimatorChoice::Fixed(e) => e,
        }
    }
}

impl std::fmt::Display for EstimatorChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl TryFrom<String> for EstimatorChoice {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        Self::parse(&s)
    }
}

impl From<EstimatorChoice> for String {
    fn from(e: EstimatorChoice) -> String {
        e.name().to_string()
    }
}

/// The lit share of the zenith column's scattering (at 550 nm) below which `auto` takes the
/// guided estimator: where more of the column is lit, a phase-sampled random walk finds the
/// light and the guide's extra cost per path buys nothing (the measurements behind the value
/// are in the book's results pages).
pub const AUTO_LIT_SHARE: f64 = 0.2;

/// How far below the horizon (degrees) the brightest light may be for `auto` to guide where the
/// night sky's own light (airglow, the background) is present: beyond astronomical twilight
/// the night sky outshines the twilight, and the guide knows nothing of it.
pub const AUTO_NIGHT_DEPRESSION_DEG: f64 = 18.0;

/// What `auto` means for `world` seen from `camera` (a point, relative to the planet's centre):
/// `guided` where the brightest light (its irradiance at 550 nm) lights less than
/// [`AUTO_LIT_SHARE`] of the scattering in the zenith column above the camera — its planet's
/// shadow covers the camera's sky — unless the night sky's own light is present and that light
/// is more than [`AUTO_NIGHT_DEPRESSION_DEG`] below the horizon; else `baseline`.
pub fn auto_estimator(world: &crate::world::World, camera: crate::math::DVec3) -> Estimator {
    let Some((li, _)) = world
        .lights()
        .iter()
        .map(|l| l.irradiance(550.0))
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1))
    else {
        return Estimator::Baseline;
    };
    let dir = world.lights()[li].direction();
    let up = camera.normalize();
    let depression = -dir.dot(up).clamp(-1.0, 1.0).asin().to_degrees();
    if world.has_night_light() && depression > AUTO_NIGHT_DEPRESSION_DEG {
        return Estimator::Baseline;
    }
    if lit_share_of_zenith(world, camera, dir) < AUTO_LIT_SHARE {
        Estimator::Guided
    } else {
        Estimator::Baseline
    }
}

/// The share of the scattering optical depth (550 nm) of the zenith column above `camera` that
/// a light along `dir` reaches (outside the planet's exact shadow cylinder, the ground's own
/// radius: a declared lowest terrain is a bound for the samplers, not more shadow); 1 without a
/// column.
pub fn lit_share_of_zenith(world: &crate::world::World, camera: crate::math::DVec3, dir: crate::math::DVec3) -> f64 {
    let atm = &world.atmosphere;
    let zenith = crate::math::Ray::new(camera, camera.normalize());
    let Some(iv) = world.interval(&zenith) else {
        return 1.0;
    };
    let k = atm.coefficients(&crate::spectral::SampledWavelengths::monochromatic(550.0));
    let scattering = |a: f64, b: f64| -> f64 {
        let col = atm.columns(&zenith, a, b);
        (0..k.count).map(|c| k.sigma_s[c][0] * col[c]).sum()
    };
    let total = scattering(iv.t0, iv.t1);
    if !(total > 0.0) {
        return 1.0;
    }
    let lit = crate::distance::shadow::lit_intervals(&zenith, iv.t0, iv.t1, dir, world.ground.exact_shadow_radius());
    let lit_part: f64 = lit.intervals[..lit.count].iter().map(|&(a, b)| scattering(a, b)).sum();
    (lit_part / total).clamp(0.0, 1.0)
}
