//! The paper's "full model" of the Earth's atmosphere (§4; `atmosphere.preset = "full"`)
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

use crate::atmosphere::{Constituent, DensityProfile, SpectralCoefficient};
use crate::phase::PhaseFunction;
use crate::spectral::table::parse_csv;

const AFGL_CSV: &str = include_str!("../../../data/afgl_us_standard_1976.csv");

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

/// The full model's parameters (the keys of `atmosphere.preset = "full"`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FullModel {
    /// Total ozone column (Dobson units).
    pub ozone_du: f64,
    /// Aerosol optical depth at 550 nm (vertical, from the ground).
    pub aerosol_optical_depth: f64,
    /// Aerosol Ångström exponent.
    pub aerosol_angstrom_exponent: f64,
    /// Aerosol single-scattering albedo.
    pub aerosol_single_scattering_albedo: f64,
    /// Aerosol scale height (m).
    pub aerosol_scale_height_m: f64,
    /// Cornette-Shanks asymmetry of the aerosols.
    pub aerosol_g: f64,
}

impl Default for FullModel {
    fn default() -> Self {
        FullModel {
            ozone_du: 300.0,
            aerosol_optical_depth: 0.1,
            aerosol_angstrom_exponent: 1.3,
            aerosol_single_scattering_albedo: 0.9,
            aerosol_scale_height_m: 1200.0,
            aerosol_g: 0.76,
        }
    }
}

/// The full model's constituents: three air layers, ozone, aerosols.
pub fn full_constituents(a: &FullModel) -> Vec<Constituent> {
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
            emission: None,
        });
    }
    let du = a.ozone_du;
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
        emission: None,
    });
    let tau = a.aerosol_optical_depth;
    let h = a.aerosol_scale_height_m;
    let ssa = a.aerosol_single_scattering_albedo;
    let alpha = a.aerosol_angstrom_exponent;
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
        phase: PhaseFunction::CornetteShanks { g: a.aerosol_g },
        emission: None,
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
        let atm = &s.world.atmosphere;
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
        assert_eq!(s.world.ground.albedo(), 0.3);
    }

    /// Optical depth through the layer stack (three air layers, ozone tent, aerosols) agrees
    /// with adaptive quadrature to 1e-5 relative across the layer boundaries.
    #[test]
    fn layer_stack_optical_depth_matches_quadrature() {
        use crate::math::quadrature::integrate;
        use crate::math::sphere::intersect_sphere_r_mu;
        use crate::spectral::SampledWavelengths;
        let s = Scene::from_str("full.toml", "[atmosphere]\npreset = \"full\"\n", &[]).unwrap();
        let atm = &s.world.atmosphere;
        let r = atm.planet_radius;
        let k = atm.coefficients(&SampledWavelengths {
            lambda: [400.0, 500.0, 600.0, 700.0],
            pdf: [1.0; 4],
        });
        let top = atm.top_radius;
        let to = |r0: f64, mu0: f64, rad: f64, far: bool| {
            let (a, b) = intersect_sphere_r_mu(r0, mu0, rad).unwrap();
            if far { b } else { a }
        };
        let periapsis_mu = |r0: f64, rp: f64| -(1.0 - (rp / r0).powi(2)).sqrt();
        let rays = [
            ("ground up", r + 1.0, 1.0, to(r + 1.0, 1.0, top, true)),
            ("ground horizon", r + 1.0, 0.0, to(r + 1.0, 0.0, top, true)),
            (
                "from 30 km through 12 km",
                r + 30e3,
                periapsis_mu(r + 30e3, r + 12e3),
                to(r + 30e3, periapsis_mu(r + 30e3, r + 12e3), top, true),
            ),
            (
                "from 100 km through 5 km",
                r + 100e3,
                periapsis_mu(r + 100e3, r + 5e3),
                to(r + 100e3, periapsis_mu(r + 100e3, r + 5e3), top, true),
            ),
            ("from the top to the ground", top, -0.9, to(top, -0.9, r, false)),
            (
                "from 400 km through 50 km",
                r + 400e3,
                periapsis_mu(r + 400e3, r + 50e3),
                to(r + 400e3, periapsis_mu(r + 400e3, r + 50e3), top, true),
            ),
        ];
        for (name, r0, mu0, len) in rays {
            let cols = atm.columns_r_mu(r0, mu0, len);
            let tau = crate::atmosphere::Atmosphere::tau_from_columns(&cols, &k);
            // Break points: every shell crossing and the periapsis.
            let mut cuts = vec![0.0, len, (-r0 * mu0).clamp(0.0, len)];
            for h in [10e3, 11e3, 25e3, 40e3, 60e3] {
                if let Some((a, b)) = intersect_sphere_r_mu(r0, mu0, r + h) {
                    cuts.extend([a, b].into_iter().filter(|t| *t > 0.0 && *t < len));
                }
            }
            cuts.sort_by(f64::total_cmp);
            for j in 0..4 {
                let f = |t: f64| {
                    let (rr, _) = crate::math::ray::radius_mu(r0, mu0, t);
                    let d = atm.densities(rr);
                    (0..k.count).map(|c| k.sigma_t[c][j] * d[c]).sum::<f64>()
                };
                let want: f64 = cuts.windows(2).map(|w| integrate(f, w[0], w[1], 1e-12, 0.0)).sum();
                assert!(
                    (tau[j] - want).abs() <= 1e-5 * want,
                    "{name}, λ{j}: τ = {} vs {want} ({:.1e})",
                    tau[j],
                    tau[j] / want - 1.0
                );
            }
        }
    }

    /// Regression: inverting optical depth through the layer stack round-trips for every target
    /// up to the segment's total (Newton once crawled between the aerosol layer and the ozone,
    /// returning a distance far beyond the root).
    #[test]
    fn layer_stack_inversion_round_trips() {
        use crate::atmosphere::MAX_CONSTITUENTS;
        use crate::spectral::SampledWavelengths;
        let s = Scene::from_str("full.toml", "[atmosphere]\npreset = \"full\"\n", &[]).unwrap();
        let atm = &s.world.atmosphere;
        for lambda in [400.0, 550.0, 700.0] {
            let k = atm.coefficients(&SampledWavelengths::monochromatic(lambda));
            let w: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|c| k.sigma_t[c][0]);
            for (alt, el) in [
                (1.0, 5.0),
                (1.0, 0.5),
                (1.0, 45.0),
                (10_000.0, -2.0),
                (400_000.0, -19.0),
                (1.0, 90.0),
            ] {
                let ray = crate::math::Ray::new(
                    crate::math::DVec3::new(0.0, 0.0, atm.planet_radius + alt),
                    crate::light::star::direction_from_elevation_azimuth(el, 0.0),
                );
                let iv = s.world.interval(&ray).unwrap();
                let total = atm.optical_depth(&ray, iv.t0, iv.t1, &k)[0];
                for i in 1..100 {
                    let target = total * i as f64 / 100.0;
                    let t = atm.invert(&ray, iv.t0, iv.t1, target, &w).unwrap();
                    let back = atm.optical_depth(&ray, iv.t0, t, &k)[0];
                    assert!(
                        (back - target).abs() <= 1e-9 * target,
                        "λ {lambda}, ({alt}, {el}): τ(t(τ)) = {back} for {target}"
                    );
                }
            }
        }
    }
}
