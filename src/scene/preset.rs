//! The full atmosphere preset (`atmosphere.preset = "full"`): the paper's "full model" (§4)
//! with every number taken from a named source.
//!
//! * **Air.** Number density of the U.S. Standard Atmosphere 1976 (AFGL-TR-86-0110, Anderson et
//!   al. 1986; `data/afgl_us_standard_1976.csv`), as three exponential layers with the paper's
//!   boundaries: troposphere 0–11 km, stratosphere 11–60 km, exosphere 60–2000 km. Each layer's
//!   scale height is fitted to the table's densities at its ends (the exosphere's to 60 and
//!   120 km, where the table stops), and each layer starts at the table's density at its base,
//!   so the profile is continuous. Scattering: the Bucholtz (1995) Rayleigh cross-section times
//!   the table's sea-level number density.
//! * **Ozone.** Absorption with the Serdyuchenko et al. (2014) 233 K cross-sections in a tent
//!   profile 0 at 10 km, peaking at 25 km, 0 at 40 km (Bruneton 2017, after an atmospheric
//!   chemistry lecture note); the peak number density makes the column `ozone_du` Dobson units
//!   (1 DU = 2.687e20 molecules m⁻²): `n_peak = DU · 2.687e20 / 15 000 m`. Default 300 DU.
//! * **Aerosols.** Exponential, scale height 1.2 km (Bruneton & Neyret 2008), extinction at
//!   550 nm `τ_aer / H` with `τ_aer` = 0.1 by default, Ångström exponent 1.3 (Ångström's
//!   typical continental value), single-scattering albedo 0.9 (Bruneton 2017), and a
//!   Cornette-Shanks phase function with g = 0.76 (the paper §4, after Bruneton & Neyret).

use super::file::AtmosphereSection;
use crate::atmosphere::{Constituent, DensityProfile, SpectralCoefficient};
use crate::phase::PhaseFunction;
use crate::spectral::table::parse_csv;

const AFGL_CSV: &str = include_str!("../../data/afgl_us_standard_1976.csv");

/// One Dobson unit in molecules per square metre.
pub const DOBSON_UNIT_M2: f64 = 2.687e20;

/// AFGL air number density (m⁻³) at altitude `km` (linear in log density between rows).
fn afgl_air(km: f64) -> f64 {
    let mut rows: Vec<(f64, f64)> = parse_csv(AFGL_CSV).iter().map(|r| (r[0], r[3] * 1e6)).collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let i = rows.partition_point(|r| r.0 <= km).clamp(1, rows.len() - 1);
    let (a, b) = (rows[i - 1], rows[i]);
    let f = (km - a.0) / (b.0 - a.0);
    (a.1.ln() * (1.0 - f) + b.1.ln() * f).exp()
}

/// The air layers: (name, bottom km, top km, fit-to km).
const LAYERS: [(&str, f64, f64, f64); 3] = [
    ("troposphere", 0.0, 11.0, 11.0),
    ("stratosphere", 11.0, 60.0, 60.0),
    ("exosphere", 60.0, 2000.0, 120.0),
];

/// The preset's constituents.
pub fn full_constituents(a: &AtmosphereSection) -> Vec<Constituent> {
    let n0 = afgl_air(0.0);
    let mut out = Vec::new();
    for (name, bottom, top, fit) in LAYERS {
        let (nb, nf) = (afgl_air(bottom), afgl_air(fit));
        let h = (fit - bottom) * 1000.0 / (nb / nf).ln();
        // ρ = (n_b/n0) exp(−(h − h_b)/H) = exp(−(h − h_ref)/H) with h_ref = h_b + H ln(n_b/n0).
        let reference = bottom * 1000.0 + h * (nb / n0).ln();
        out.push(Constituent {
            name: format!("air ({name})"),
            profile: DensityProfile::Exponential {
                scale_height_m: h,
                reference_altitude_m: reference,
                bottom_altitude_m: bottom * 1000.0,
                top_altitude_m: top * 1000.0,
            },
            scattering: Some(SpectralCoefficient::Rayleigh { number_density_m3: n0 }),
            absorption: None,
            phase: PhaseFunction::Rayleigh,
        });
    }
    let du = a.ozone_du.unwrap_or(300.0);
    out.push(Constituent {
        name: "ozone".into(),
        profile: DensityProfile::Tent {
            bottom_altitude_m: 10_000.0,
            peak_altitude_m: 25_000.0,
            top_altitude_m: 40_000.0,
        },
        scattering: None,
        absorption: Some(SpectralCoefficient::Ozone {
            number_density_m3: du * DOBSON_UNIT_M2 / 15_000.0,
        }),
        phase: PhaseFunction::Isotropic,
    });
    let tau = a.aerosol_optical_depth.unwrap_or(0.1);
    let h = a.aerosol_scale_height_m.unwrap_or(1200.0);
    let ssa = a.aerosol_single_scattering_albedo.unwrap_or(0.9);
    let alpha = a.aerosol_angstrom_exponent.unwrap_or(1.3);
    let beta = tau / h;
    let coefficient = |c: f64| SpectralCoefficient::Angstrom {
        coefficient_per_m: c,
        reference_nm: 550.0,
        exponent: alpha,
    };
    out.push(Constituent {
        name: "aerosol".into(),
        profile: DensityProfile::exponential(h),
        scattering: Some(coefficient(ssa * beta)),
        absorption: Some(coefficient((1.0 - ssa) * beta)),
        phase: PhaseFunction::CornetteShanks {
            g: a.aerosol_g.unwrap_or(0.76),
        },
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    #[test]
    fn full_preset_matches_its_sources() {
        let s = Scene::from_str("full.toml", "[atmosphere]\npreset = \"full\"\n", &[]).unwrap();
        let atm = &s.atmosphere;
        assert_eq!(atm.constituents.len(), 5);
        assert!((atm.top_radius - atm.planet_radius - 2_000_000.0).abs() < 1e-6);
        // Air density follows the table at the layer boundaries and in between (within the
        // error of one exponential per layer).
        let n0 = afgl_air(0.0);
        for km in [0.0, 5.0, 11.0, 30.0, 60.0, 90.0, 120.0] {
            let model: f64 = (0..3)
                .map(|i| atm.constituents[i].profile.density(km * 1000.0))
                .sum::<f64>()
                * n0;
            let table = afgl_air(km);
            let tol = if [0.0, 11.0, 60.0, 120.0].contains(&km) {
                1e-6
            } else {
                0.35
            };
            assert!(
                (model / table - 1.0).abs() < tol,
                "{km} km: model {model:e}, table {table:e}"
            );
        }
        // The ozone column is 300 DU.
        let o3 = &atm.constituents[3];
        let SpectralCoefficient::Ozone { number_density_m3 } = o3.absorption.unwrap() else {
            panic!()
        };
        let column = number_density_m3 * o3.profile.column(atm.planet_radius, 1.0, 100_000.0, atm.planet_radius);
        assert!(
            (column / DOBSON_UNIT_M2 - 300.0).abs() < 1e-6,
            "{}",
            column / DOBSON_UNIT_M2
        );
        // Aerosol vertical optical depth at 550 nm is 0.1.
        let ae = &atm.constituents[4];
        let col = ae
            .profile
            .column(atm.planet_radius, 1.0, 2_000_000.0, atm.planet_radius);
        let tau = (ae.scattering.unwrap().eval(550.0) + ae.absorption.unwrap().eval(550.0)) * col;
        assert!((tau - 0.1).abs() < 1e-9, "{tau}");
        assert_eq!(s.file.ground_albedo(), 0.3);
    }
}
