//! The atmosphere presets of a scene: `atmosphere.preset = "full"` is
//! [`crate::atmosphere::models`]' full model with the section's keys (their defaults where not
//! given); the night sky's layers come from the same module.

pub use crate::atmosphere::models::*;

use super::schema::AtmosphereSection;
use crate::atmosphere::Constituent;

/// The full model's parameters from `[atmosphere]` (the preset's defaults where not given).
pub fn full_model(a: &AtmosphereSection) -> FullModel {
    let d = FullModel::default();
    FullModel {
        ozone_du: a.ozone_du.unwrap_or(d.ozone_du),
        aerosol_optical_depth: a.aerosol_optical_depth.unwrap_or(d.aerosol_optical_depth),
        aerosol_angstrom_exponent: a.aerosol_angstrom_exponent.unwrap_or(d.aerosol_angstrom_exponent),
        aerosol_single_scattering_albedo: a
            .aerosol_single_scattering_albedo
            .unwrap_or(d.aerosol_single_scattering_albedo),
        aerosol_scale_height_m: a.aerosol_scale_height_m.unwrap_or(d.aerosol_scale_height_m),
        aerosol_g: a.aerosol_g.unwrap_or(d.aerosol_g),
    }
}

/// The preset's constituents for `[atmosphere]`.
pub fn preset_constituents(a: &AtmosphereSection) -> Vec<Constituent> {
    full_constituents(&full_model(a))
}
