//! Volume emission: a constituent that glows (the night sky's airglow).
//!
//! A constituent's emission is given as what a ground observer would see at the zenith
//! through no atmosphere: the *zenith column intensity* of each line and of a continuum, in
//! rayleigh (1 R = 10¹⁰ photons m⁻² s⁻¹ emitted into 4π from the vertical column; Hunten,
//! Roach & Chamberlain 1956). The volume emission coefficient at relative density `ρ(h)` is
//!
//! `j(h, λ) = ρ(h) / N · (10¹⁰ / 4π) · [Σ_i I_i · (hc/λ_i) · g_i(λ) + I_c(λ) · hc/λ]`
//! (W m⁻³ sr⁻¹ nm⁻¹),
//!
//! with `N = ∫ρ dh` the profile's vertical column from the datum to the top of the atmosphere,
//! so that `∫ j dh` over the vertical is exactly the stated intensity whatever the profile. Lines
//! are Gaussians `g_i` of full width at half maximum `width_nm` — a rendering width, far wider
//! than the lines' real (Doppler, ~0.003 nm) widths, chosen so that hero-wavelength sampling
//! finds them; band integrals (V magnitudes, luminance) are unaffected by the width.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Most lines of one emission spectrum (a fixed array keeps [`Emission`] `Copy`).
pub const MAX_LINES: usize = 16;

/// Planck constant times the speed of light, J·nm (CODATA 2018: 6.626 070 15e-34 J s ×
/// 299 792 458 m/s).
pub const HC_J_NM: f64 = 6.626_070_15e-34 * 299_792_458.0 * 1e9;

/// Photons per rayleigh: 10¹⁰ photons m⁻² s⁻¹ (column, into 4π).
pub const RAYLEIGH_PHOTONS_M2_S: f64 = 1e10;

/// One emission line as a scene gives it: `{ wavelength_nm, rayleigh, width_nm }`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmissionLine {
    /// Centre wavelength (nm, 360 … 830: the spectral range dusk renders).
    pub wavelength_nm: f64,
    /// Zenith column intensity (rayleigh, 0 … 1e7).
    pub rayleigh: f64,
    /// Rendering FWHM (nm, 0.1 … 50). Default 2 nm.
    #[serde(default = "default_width")]
    pub width_nm: f64,
}
fn default_width() -> f64 {
    2.0
}

/// A constituent's emission (`emission = { … }` in a scene's TOML).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmissionSection {
    #[serde(default)]
    pub lines: Vec<EmissionLine>,
    /// Zenith column intensity of a flat continuum (rayleigh per nm, 0 … 1e5) over
    /// `continuum_range_nm`.
    #[serde(default)]
    pub continuum_rayleigh_per_nm: f64,
    /// Where the continuum is (nm). Default 360 … 830, the visible range dusk renders.
    #[serde(default = "default_range")]
    pub continuum_range_nm: [f64; 2],
}
fn default_range() -> [f64; 2] {
    [360.0, 830.0]
}

impl EmissionSection {
    /// Checks the values; messages name the field (relative to the constituent).
    pub fn validate(&self) -> Result<(), String> {
        let check = |ok: bool, key: String, v: f64, allowed: &str| {
            if ok {
                Ok(())
            } else {
                Err(format!("{key} = {}: {allowed}", crate::names::shown(v)))
            }
        };
        if self.lines.len() > MAX_LINES {
            return Err(format!(
                "emission.lines: {} lines, at most {MAX_LINES} are allowed",
                self.lines.len()
            ));
        }
        for (i, l) in self.lines.iter().enumerate() {
            let k = |f: &str| format!("emission.lines[{i}].{f}");
            check(
                (crate::spectral::LAMBDA_MIN..=crate::spectral::LAMBDA_MAX).contains(&l.wavelength_nm),
                k("wavelength_nm"),
                l.wavelength_nm,
                "must be in [360, 830] nm, the spectral range rendered",
            )?;
            check(
                (0.0..=1e7).contains(&l.rayleigh),
                k("rayleigh"),
                l.rayleigh,
                "must be in [0, 1e7] R",
            )?;
            check(
                (0.1..=50.0).contains(&l.width_nm),
                k("width_nm"),
                l.width_nm,
                "must be in [0.1, 50] nm",
            )?;
        }
        check(
            (0.0..=1e5).contains(&self.continuum_rayleigh_per_nm),
            "emission.continuum_rayleigh_per_nm".into(),
            self.continuum_rayleigh_per_nm,
            "must be in [0, 1e5] R/nm",
        )?;
        let [a, b] = self.continuum_range_nm;
        check(
            (200.0..=2500.0).contains(&a) && (200.0..=2500.0).contains(&b) && a < b,
            "emission.continuum_range_nm".into(),
            if (200.0..=2500.0).contains(&a) { b } else { a },
            "must be two wavelengths in [200, 2500] nm, the first below the second",
        )?;
        Ok(())
    }
}

/// The runtime emission of a constituent at unit relative density: a `Copy` table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Emission {
    /// Per line: centre (nm), Gaussian σ (nm), and the line's peak coefficient
    /// `10¹⁰/(4π N) · I · hc/λ / (σ√2π)` (W m⁻² sr⁻¹ nm⁻¹ per metre of column).
    lines: [(f64, f64, f64); MAX_LINES],
    count: usize,
    /// `10¹⁰/(4π N) · I_c` (photons … per nm per metre of column) and its range.
    continuum: f64,
    range: [f64; 2],
}

impl Emission {
    /// The runtime table from the scene's section and the profile's vertical column `column_m`
    /// (m, > 0).
    pub fn new(section: &EmissionSection, column_m: f64) -> Emission {
        debug_assert!(column_m > 0.0 && column_m.is_finite(), "vertical column {column_m}");
        let per = RAYLEIGH_PHOTONS_M2_S / (4.0 * PI * column_m);
        let mut lines = [(0.0, 1.0, 0.0); MAX_LINES];
        for (slot, l) in lines.iter_mut().zip(&section.lines) {
            let sigma = l.width_nm / (8.0 * 2f64.ln()).sqrt();
            // The Gaussian's 1/(σ√2π) folded into the amplitude.
            *slot = (
                l.wavelength_nm,
                sigma,
                per * l.rayleigh * HC_J_NM / l.wavelength_nm / (sigma * (2.0 * PI).sqrt()),
            );
        }
        Emission {
            lines,
            count: section.lines.len(),
            continuum: per * section.continuum_rayleigh_per_nm,
            range: section.continuum_range_nm,
        }
    }

    /// Volume emission coefficient at unit relative density (W m⁻³ sr⁻¹ nm⁻¹ per unit density)
    /// at `lambda_nm`.
    #[inline]
    pub fn eval(&self, lambda_nm: f64) -> f64 {
        let mut j = 0.0;
        for &(c, s, a) in &self.lines[..self.count] {
            let x = (lambda_nm - c) / s;
            if x.abs() < 8.0 {
                j += a * (-0.5 * x * x).exp();
            }
        }
        if (self.range[0]..=self.range[1]).contains(&lambda_nm) {
            j += self.continuum * HC_J_NM / lambda_nm;
        }
        j
    }

    /// A wavelength-independent weight for choosing where to sample emission: the emitted
    /// photon rate per unit density (the lines' and the continuum's in-range share summed).
    pub fn weight(&self) -> f64 {
        let lines: f64 = self.lines[..self.count]
            .iter()
            .map(|&(c, s, a)| a * s * (2.0 * PI).sqrt() * c / HC_J_NM)
            .sum();
        lines + self.continuum * (self.range[1] - self.range[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::quadrature::integrate;

    /// The coefficient integrates, over wavelength and a vertical column `N`, to the stated
    /// intensities: a line of `I` rayleigh carries `10¹⁰ I hc/λ / 4π` W m⁻² sr⁻¹ whatever its
    /// width, the continuum `10¹⁰ I_c ∫ hc/λ dλ / 4π`.
    #[test]
    fn emission_integrates_to_the_stated_rayleighs() {
        let section = EmissionSection {
            lines: vec![
                EmissionLine {
                    wavelength_nm: 557.7,
                    rayleigh: 250.0,
                    width_nm: 2.0,
                },
                EmissionLine {
                    wavelength_nm: 630.0,
                    rayleigh: 80.0,
                    width_nm: 7.0,
                },
            ],
            continuum_rayleigh_per_nm: 1.5,
            continuum_range_nm: [400.0, 700.0],
        };
        section.validate().unwrap();
        let n = 9000.0;
        let e = Emission::new(&section, n);
        let per_r = |lambda: f64| 1e10 * HC_J_NM / lambda / (4.0 * PI);
        // Each line alone (far from the other; the continuum removed by subtraction).
        let cont = |l: f64| 1.5 * per_r(l) / n;
        let around = |c: f64, w: f64| integrate(|l| (e.eval(l) - cont(l)) * n, c - 6.0 * w, c + 6.0 * w, 1e-10, 0.0);
        let l1 = around(557.7, 2.0);
        assert!((l1 / (250.0 * per_r(557.7)) - 1.0).abs() < 1e-6, "{l1}");
        let l2 = around(630.0, 7.0);
        assert!((l2 / (80.0 * per_r(630.0)) - 1.0).abs() < 1e-6, "{l2}");
        // The continuum between the lines, and nothing outside its range.
        assert!((e.eval(480.0) * n / (1.5 * per_r(480.0)) - 1.0).abs() < 1e-9);
        assert_eq!(e.eval(750.0), 0.0);
        // The sampling weight is the photon rate: 250 + 80 + 1.5 × 300 rayleigh, over 4πN.
        let w = e.weight() * 4.0 * PI * n / 1e10;
        assert!((w / (250.0 + 80.0 + 450.0) - 1.0).abs() < 1e-12, "{w}");
    }

    #[test]
    fn bad_emission_names_the_field() {
        let mut s = EmissionSection {
            lines: vec![EmissionLine {
                wavelength_nm: 557.7,
                rayleigh: -1.0,
                width_nm: 2.0,
            }],
            continuum_rayleigh_per_nm: 0.0,
            continuum_range_nm: [360.0, 830.0],
        };
        assert!(s.validate().unwrap_err().starts_with("emission.lines[0].rayleigh = -1"));
        s.lines[0].rayleigh = 1.0;
        s.lines[0].width_nm = 0.0;
        assert!(s.validate().unwrap_err().contains("width_nm = 0"));
        s.lines[0].width_nm = 1.0;
        s.continuum_range_nm = [700.0, 400.0];
        assert!(s.validate().unwrap_err().contains("continuum_range_nm"));
    }
}
