//! `[atmosphere]` and its `[[atmosphere.constituent]]` tables; the `"full"` preset's keys.

use super::check::{Range::*, check, check_rows};
use crate::atmosphere::{DensityProfile, SpectralCoefficient};
use crate::phase::PhaseFunction;
use serde::{Deserialize, Serialize};

/// `[atmosphere]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AtmosphereSection {
    /// Altitude of the top of the atmosphere (m). Default: 100 km, or 2000 km with the full preset.
    #[serde(default)]
    pub top_altitude_m: Option<f64>,
    /// `"full"`: the paper's full model (see `atmosphere::models`); its constituents come first and
    /// any `[[atmosphere.constituent]]` tables are added to them.
    #[serde(default)]
    pub preset: Option<Preset>,
    /// Full preset: total ozone column (Dobson units). Default 300.
    #[serde(default)]
    pub ozone_du: Option<f64>,
    /// Full preset: aerosol optical depth at 550 nm (vertical, from the ground). Default 0.1.
    #[serde(default)]
    pub aerosol_optical_depth: Option<f64>,
    /// Full preset: aerosol Ångström exponent. Default 1.3.
    #[serde(default)]
    pub aerosol_angstrom_exponent: Option<f64>,
    /// Full preset: aerosol single-scattering albedo. Default 0.9.
    #[serde(default)]
    pub aerosol_single_scattering_albedo: Option<f64>,
    /// Full preset: aerosol scale height (m). Default 1200.
    #[serde(default)]
    pub aerosol_scale_height_m: Option<f64>,
    /// Full preset: Cornette-Shanks asymmetry of the aerosols. Default 0.76.
    #[serde(default)]
    pub aerosol_g: Option<f64>,
    /// The constituents, as `[[atmosphere.constituent]]` tables.
    #[serde(default)]
    pub constituent: Vec<ConstituentSection>,
}

/// Atmosphere presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// US Standard Atmosphere 1976 air in three exponential layers, ozone, aerosols.
    Full,
}

/// `[[atmosphere.constituent]]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstituentSection {
    pub name: String,
    /// Density profile: `{ type = "exponential" | "constant" | "tent", ... }`.
    pub density: DensityProfile,
    /// Scattering coefficient at reference density: `{ type = "rayleigh" | "angstrom" | "ozone", ... }`.
    #[serde(default)]
    pub scattering: Option<SpectralCoefficient>,
    /// Absorption coefficient at reference density.
    #[serde(default)]
    pub absorption: Option<SpectralCoefficient>,
    /// Phase function: `{ type = "rayleigh" | "isotropic" | "henyey-greenstein" | "cornette-shanks" | "liu", g = … }`.
    #[serde(default = "isotropic")]
    pub phase: PhaseFunction,
    /// Volume emission: `{ lines = [{ wavelength_nm, rayleigh, width_nm }], continuum_rayleigh_per_nm }`
    /// in zenith column intensities (see `crate::atmosphere::emission`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emission: Option<crate::atmosphere::emission::EmissionSection>,
}
fn isotropic() -> PhaseFunction {
    PhaseFunction::Isotropic
}

/// The highest top of the atmosphere (m).
pub const MAX_TOP_ALTITUDE_M: f64 = 1e7;

impl AtmosphereSection {
    /// Range checks of `[atmosphere]` and its constituents, whose top is `top` (m, with the
    /// preset's default).
    pub fn validate(&self, top: f64) -> Result<(), String> {
        check(
            top > 0.0 && top <= MAX_TOP_ALTITUDE_M,
            "atmosphere.top_altitude_m",
            top,
            "must be a positive number of metres, at most 1e7 m",
        )?;
        check(
            !self.constituent.is_empty() || self.preset.is_some(),
            "atmosphere.constituent",
            "[]",
            "needs at least one [[atmosphere.constituent]] (or atmosphere.preset = \"full\")",
        )?;
        for (i, c) in self.constituent.iter().enumerate() {
            c.validate(i, top)?;
        }
        self.validate_preset()
    }

    /// The `"full"` preset's keys: in range, and given only with the preset.
    fn validate_preset(&self) -> Result<(), String> {
        let rows: [super::check::Row<'_>; 6] = [
            (
                "atmosphere.ozone_du",
                self.ozone_du,
                ClosedOpen(0.0, 1e4),
                "must be in [0, 10000) Dobson units",
            ),
            (
                "atmosphere.aerosol_optical_depth",
                self.aerosol_optical_depth,
                ClosedOpen(0.0, 100.0),
                "must be in [0, 100)",
            ),
            (
                "atmosphere.aerosol_angstrom_exponent",
                self.aerosol_angstrom_exponent,
                Open(-10.0, 10.0),
                "must be in (-10, 10)",
            ),
            (
                "atmosphere.aerosol_single_scattering_albedo",
                self.aerosol_single_scattering_albedo,
                Closed(0.0, 1.0),
                "must be between 0 and 1",
            ),
            (
                "atmosphere.aerosol_scale_height_m",
                self.aerosol_scale_height_m,
                Open(0.0, 1e6),
                "must be positive (m)",
            ),
            (
                "atmosphere.aerosol_g",
                self.aerosol_g,
                Open(-1.0, 1.0),
                "must be in (-1, 1)",
            ),
        ];
        check_rows(&rows)?;
        if self.preset.is_none() {
            for (key, v, _, _) in rows {
                check(
                    v.is_none(),
                    key,
                    v.unwrap_or(0.0),
                    "applies only with atmosphere.preset = \"full\"",
                )?;
            }
        }
        Ok(())
    }
}

impl ConstituentSection {
    /// Checks constituent `i` of an atmosphere whose top is `top` (m).
    fn validate(&self, i: usize, top: f64) -> Result<(), String> {
        // Each part's `validate` says `field = value: allowed`; the path makes it the key.
        let at = |part: &'static str| move |e: String| format!("atmosphere.constituent.{i}.{part}.{e}");
        self.density.validate().map_err(at("density"))?;
        let (bottom, top_of_layer) = self.density.altitude_range();
        let key = |field: &str| format!("atmosphere.constituent.{i}.density.{field}");
        check(
            bottom < top,
            &key("bottom_altitude_m"),
            bottom,
            &format!("must be below atmosphere.top_altitude_m = {top} m, or the layer is empty"),
        )?;
        check(
            top_of_layer > 0.0,
            &key("top_altitude_m"),
            top_of_layer,
            "must be above the ground (> 0 m), or the layer is empty",
        )?;
        if let Some(s) = &self.scattering {
            s.validate().map_err(at("scattering"))?;
        }
        if let Some(s) = &self.absorption {
            s.validate().map_err(at("absorption"))?;
        }
        self.phase.validate().map_err(at("phase"))?;
        if let Some(e) = &self.emission {
            e.validate().map_err(|e| format!("atmosphere.constituent.{i}.{e}"))?;
        }
        Ok(())
    }
}
