//! Spectral scattering and absorption coefficients at a constituent's reference density
//! (`ρ = 1`), in m⁻¹.
//!
//! * `rayleigh`: number density × the Rayleigh cross-section of air in the fit of Bucholtz
//!   (Appl. Opt. 34, 2765, 1995), `σ = A λ^{−(B + Cλ + D/λ)}` with λ in µm and σ in m²
//!   (formulas.md §6). The default number density is Loschmidt's at 288.15 K and
//!   1013.25 hPa, 2.54743e25 m⁻³, which gives 28.7e-6, 11.5e-6 and 4.85e-6 m⁻¹ at 440, 550
//!   and 680 nm.
//! * `ozone`: number density × the Serdyuchenko et al. (2014) 233 K cross-section table.
//! * `angstrom`: `β (λ/λ_ref)^{−α}` (aerosols; α = 0 gives a grey coefficient).

use crate::spectral::table::ozone_cross_section;
use crate::spectral::{LAMBDA_MAX, LAMBDA_MIN};
use serde::{Deserialize, Serialize};

/// Number density of standard air at 288.15 K and 1013.25 hPa (m⁻³), Bucholtz's `Ns`.
pub const STANDARD_AIR_NUMBER_DENSITY: f64 = 2.547_43e25;

fn standard_air() -> f64 {
    STANDARD_AIR_NUMBER_DENSITY
}
fn reference_550() -> f64 {
    550.0
}

/// A spectral coefficient at reference density.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SpectralCoefficient {
    Rayleigh {
        #[serde(default = "standard_air")]
        number_density_m3: f64,
    },
    Ozone {
        number_density_m3: f64,
    },
    Angstrom {
        coefficient_per_m: f64,
        #[serde(default = "reference_550")]
        reference_nm: f64,
        #[serde(default)]
        exponent: f64,
    },
}

impl SpectralCoefficient {
    /// Coefficient (m⁻¹) at `lambda_nm`.
    #[inline]
    pub fn eval(&self, lambda_nm: f64) -> f64 {
        match *self {
            SpectralCoefficient::Rayleigh { number_density_m3 } => {
                number_density_m3 * rayleigh_cross_section(lambda_nm)
            }
            SpectralCoefficient::Ozone { number_density_m3 } => number_density_m3 * ozone_cross_section(lambda_nm),
            SpectralCoefficient::Angstrom {
                coefficient_per_m,
                reference_nm,
                exponent,
            } => coefficient_per_m * (lambda_nm / reference_nm).powf(-exponent),
        }
    }

    /// Checks the parameters: every one finite, densities and coefficients ≥ 0, the
    /// reference wavelength positive, and the coefficient finite over the visible range. The
    /// message starts with `field = value`, so that the caller can prefix the field's path.
    pub fn validate(&self) -> Result<(), String> {
        let check = |ok: bool, key: &str, value: f64, allowed: &str| {
            if ok {
                Ok(())
            } else {
                Err(format!("{key} = {}: {allowed}", crate::names::shown(value)))
            }
        };
        match *self {
            SpectralCoefficient::Rayleigh { number_density_m3 } | SpectralCoefficient::Ozone { number_density_m3 } => {
                check(
                    number_density_m3 >= 0.0 && number_density_m3.is_finite(),
                    "number_density_m3",
                    number_density_m3,
                    "must be a finite number ≥ 0 (m⁻³)",
                )
            }
            SpectralCoefficient::Angstrom {
                coefficient_per_m,
                reference_nm,
                exponent,
            } => {
                check(
                    coefficient_per_m >= 0.0 && coefficient_per_m.is_finite(),
                    "coefficient_per_m",
                    coefficient_per_m,
                    "must be a finite number ≥ 0 (m⁻¹)",
                )?;
                check(
                    reference_nm > 0.0 && reference_nm.is_finite(),
                    "reference_nm",
                    reference_nm,
                    "must be a positive finite wavelength in nm",
                )?;
                check(exponent.is_finite(), "exponent", exponent, "must be a finite number")?;
                // (λ/λ_ref)^−α is monotone in λ: the ends of the range bound it.
                for l in [LAMBDA_MIN, LAMBDA_MAX] {
                    check(
                        self.eval(l).is_finite(),
                        "exponent",
                        exponent,
                        &format!(
                            "with coefficient_per_m = {coefficient_per_m} and reference_nm = {reference_nm} the coefficient overflows at {l} nm"
                        ),
                    )?;
                }
                Ok(())
            }
        }
    }
}

/// Rayleigh scattering cross-section of air (m²), Bucholtz (1995) fit. Inside 350–850 nm it is
/// read from a 0.05 nm table of the fit (linear interpolation, relative error below 1e-7),
/// which saves a `powf` per wavelength on the hot path.
pub fn rayleigh_cross_section(lambda_nm: f64) -> f64 {
    static T: std::sync::OnceLock<crate::spectral::table::Table> = std::sync::OnceLock::new();
    if (350.0..=850.0).contains(&lambda_nm) {
        return T
            .get_or_init(|| {
                let x: Vec<f64> = (0..=10_000).map(|i| 350.0 + 0.05 * i as f64).collect();
                let y = x.iter().map(|&l| bucholtz(l)).collect();
                crate::spectral::table::Table::new(x, y)
            })
            .eval(lambda_nm);
    }
    bucholtz(lambda_nm)
}

/// The Bucholtz (1995) fit itself.
fn bucholtz(lambda_nm: f64) -> f64 {
    let l = lambda_nm * 1e-3;
    let (a, b, c, d) = if l < 0.5 {
        (3.01577e-32, 3.55212, 1.35579, 0.11563)
    } else {
        (4.01061e-32, 3.99668, 1.10298e-3, 2.71393e-2)
    };
    a * l.powf(-(b + c * l + d / l))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rayleigh_sea_level_matches_bucholtz() {
        let air = SpectralCoefficient::Rayleigh {
            number_density_m3: STANDARD_AIR_NUMBER_DENSITY,
        };
        for (l, want) in [(440.0, 28.7e-6), (550.0, 11.5e-6), (680.0, 4.85e-6)] {
            let got = air.eval(l);
            assert!((got / want - 1.0).abs() < 0.01, "β({l}) = {got:e}, Bucholtz {want:e}");
        }
    }

    #[test]
    fn tabulated_cross_section_matches_the_fit() {
        for i in 0..5000 {
            let l = 350.0 + 0.0997 * i as f64;
            assert!((rayleigh_cross_section(l) / bucholtz(l) - 1.0).abs() < 1e-7, "{l}");
        }
    }

    #[test]
    fn angstrom_and_ozone() {
        let a = SpectralCoefficient::Angstrom {
            coefficient_per_m: 2e-5,
            reference_nm: 550.0,
            exponent: 1.0,
        };
        assert!((a.eval(275.0 * 2.0) - 2e-5).abs() < 1e-20);
        assert!((a.eval(1100.0) - 1e-5).abs() < 1e-18);
        // Bruneton 2017: 5.374e18 m⁻³ × σ(550) ≈ 1.881e-6 m⁻¹ (formulas.md §6).
        let o = SpectralCoefficient::Ozone {
            number_density_m3: 5.374e18,
        };
        assert!((o.eval(555.0) / 1.881e-6 - 1.0).abs() < 0.05, "{}", o.eval(555.0));
        assert!(
            SpectralCoefficient::Ozone {
                number_density_m3: -1.0
            }
            .validate()
            .unwrap_err()
            .contains("number_density_m3")
        );
    }

    /// Every field rejects NaN and ±inf with a message that starts `field = value:`.
    #[test]
    fn every_field_rejects_non_finite_values() {
        let ang = |c: f64, r: f64, e: f64| SpectralCoefficient::Angstrom {
            coefficient_per_m: c,
            reference_nm: r,
            exponent: e,
        };
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for (field, c) in [
                (
                    "number_density_m3",
                    SpectralCoefficient::Rayleigh { number_density_m3: x },
                ),
                ("number_density_m3", SpectralCoefficient::Ozone { number_density_m3: x }),
                ("coefficient_per_m", ang(x, 550.0, 1.0)),
                ("reference_nm", ang(1e-5, x, 1.0)),
                ("exponent", ang(1e-5, 550.0, x)),
            ] {
                let e = c.validate().unwrap_err();
                assert!(e.starts_with(&format!("{field} = {x}: ")), "{c:?}: {e}");
            }
        }
        // Finite parameters whose coefficient overflows in the visible range.
        let e = ang(1e-5, 550.0, 5000.0).validate().unwrap_err();
        assert!(e.starts_with("exponent = 5000: ") && e.contains("overflows"), "{e}");
        assert!(ang(1e-5, 550.0, -4.0).validate().is_ok() && ang(0.0, 1e-3, 0.0).validate().is_ok());
    }
}
