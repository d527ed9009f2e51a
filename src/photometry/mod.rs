//! Photometry: what a spectral radiance means to an eye or a photometer.
//!
//! - **Luminance** (cd/m²) `L_v = K_m ∫ L_λ(λ) ȳ(λ) dλ`, with `K_m` = [`KM`] lm/W and the CIE
//!   1931 2° ȳ of `data/cie1931_2deg_5nm.csv`; **illuminance** (lux) the same weighting of an
//!   irradiance (W m⁻² nm⁻¹).
//! - **V-band surface brightness** (mag/arcsec²): the Johnson-Cousins V passband `S_V` of
//!   Bessell (1990) (`data/bessell1990_v.csv`, an energy-weighted response) gives the
//!   passband-mean radiance `⟨L⟩_V = ∫ L_λ S_V dλ / ∫ S_V dλ`; one square arcsecond
//!   ([`ARCSEC2_SR`] sr) of it is a flux density, compared with the Vega-system zero point
//!   [`V_ZERO_POINT`] (Bessell, Castelli & Plez 1998, Table A2: V = 0 is 363.1×10⁻¹¹ erg cm⁻²
//!   s⁻¹ Å⁻¹): `μ_V = −2.5 log₁₀(⟨L⟩_V · ARCSEC2_SR / f₀)`.
//! - **Correlated colour temperature** (K): the temperature of the Planckian radiator whose
//!   chromaticity is nearest in the CIE 1960 (u, v) diagram (CIE 15:2004), found by search on the
//!   Planckian locus computed from the same colour-matching functions — no fitted formula, so
//!   it holds from 1000 K to 10⁶ K (the twilight zenith is bluer than any daylight).
//!
//! Monte Carlo estimates of these integrals from hero-wavelength samples use the film's
//! contract: a path's radiances `L_j` at wavelengths `λ_j` drawn with pdfs `p_j` estimate
//! `∫ L w dλ` by `(1/N) Σ_j L_j w(λ_j) / p_j` ([`weighted_sample`]).

pub mod estimate;
pub mod report;

pub use report::{NotPhotometric, check_photometric};

use crate::spectral::table::{Table, cie_xyz, column_integral, parse_csv};
use crate::spectral::{LAMBDA_MAX, LAMBDA_MIN, N_LAMBDA, SampledSpectrum, SampledWavelengths};
use std::sync::OnceLock;

pub use crate::spectral::{KM, luminance_per_film_y};

/// Flux density of a V = 0 star (W m⁻² nm⁻¹): 363.1×10⁻¹¹ erg cm⁻² s⁻¹ Å⁻¹ (Bessell, Castelli &
/// Plez 1998, A&A 333, 231, Table A2); 1 erg cm⁻² s⁻¹ Å⁻¹ = 10⁻² W m⁻² nm⁻¹.
pub const V_ZERO_POINT: f64 = 363.1e-11 * 1e-2;

/// One square arcsecond in steradians, `(π / 648 000)²`.
pub use crate::math::ARCSEC2_SR;

/// Planck's constant (J s), the speed of light (m/s) and Boltzmann's constant (J/K), SI 2019.
const PLANCK_H: f64 = 6.626_070_15e-34;
const LIGHT_C: f64 = 299_792_458.0;
const BOLTZMANN_K: f64 = 1.380_649e-23;

const BESSELL_V_CSV: &str = include_str!("../../data/bessell1990_v.csv");

/// The Bessell (1990) V passband response at `lambda_nm` (0 outside 470–700 nm).
pub fn v_band(lambda_nm: f64) -> f64 {
    static T: OnceLock<Table> = OnceLock::new();
    let t = T.get_or_init(|| {
        let rows = parse_csv(BESSELL_V_CSV);
        Table::new(rows.iter().map(|r| r[0]).collect(), rows.iter().map(|r| r[1]).collect())
    });
    t.eval(lambda_nm)
}

/// `∫ S_V dλ` (nm) of the tabulated passband (trapezoid rule: exact for the interpolated table).
pub fn v_band_integral() -> f64 {
    static V: OnceLock<f64> = OnceLock::new();
    *V.get_or_init(|| column_integral(BESSELL_V_CSV, 1))
}

/// Planck's law: spectral radiance of a blackbody at `kelvin` (W m⁻² sr⁻¹ nm⁻¹).
pub fn blackbody(lambda_nm: f64, kelvin: f64) -> f64 {
    let l = lambda_nm * 1e-9;
    let x = PLANCK_H * LIGHT_C / (l * BOLTZMANN_K * kelvin);
    // W m⁻² sr⁻¹ m⁻¹ → per nm.
    2.0 * PLANCK_H * LIGHT_C * LIGHT_C / l.powi(5) / x.exp_m1() * 1e-9
}

/// `∫ f(λ) w(λ) dλ` over 360–830 nm by the trapezoid rule on a 0.5 nm grid (the tables are
/// piecewise linear on 5 and 10 nm grids; 0.5 nm keeps the error of a smooth `f` below 10⁻⁵).
pub fn integrate_visible(f: impl Fn(f64) -> f64) -> f64 {
    let h = 0.5;
    let n = ((LAMBDA_MAX - LAMBDA_MIN) / h).round() as usize;
    let mut s = 0.5 * (f(LAMBDA_MIN) + f(LAMBDA_MAX));
    for i in 1..n {
        s += f(LAMBDA_MIN + i as f64 * h);
    }
    s * h
}

/// CIE 1931 XYZ (unnormalised: `∫ L x̄ dλ` etc., W m⁻² sr⁻¹ for a radiance) of a spectrum.
pub fn xyz_of(spectrum: impl Fn(f64) -> f64) -> [f64; 3] {
    let mut xyz = [0.0; 3];
    for (c, v) in xyz.iter_mut().enumerate() {
        *v = integrate_visible(|l| spectrum(l) * cie_xyz(l)[c]);
    }
    xyz
}

/// Luminance (cd/m²) of a spectral radiance (W m⁻² sr⁻¹ nm⁻¹), or illuminance (lux) of a
/// spectral irradiance (W m⁻² nm⁻¹).
pub fn luminance_of(spectrum: impl Fn(f64) -> f64) -> f64 {
    KM * integrate_visible(|l| spectrum(l) * cie_xyz(l)[1])
}

/// Passband-mean V radiance `⟨L⟩_V` (W m⁻² sr⁻¹ nm⁻¹) of a spectral radiance.
pub fn v_mean_of(spectrum: impl Fn(f64) -> f64) -> f64 {
    integrate_visible(|l| spectrum(l) * v_band(l)) / v_band_integral()
}

/// V-band surface brightness (mag/arcsec²) of a passband-mean radiance `⟨L⟩_V`
/// (W m⁻² sr⁻¹ nm⁻¹); `None` unless positive.
pub fn v_surface_brightness(v_mean_radiance: f64) -> Option<f64> {
    (v_mean_radiance > 0.0).then(|| -2.5 * (v_mean_radiance * ARCSEC2_SR / V_ZERO_POINT).log10())
}

/// The passband-mean V radiance of a surface brightness (inverse of [`v_surface_brightness`]).
pub fn v_mean_of_surface_brightness(mag_per_arcsec2: f64) -> f64 {
    10f64.powf(-0.4 * mag_per_arcsec2) * V_ZERO_POINT / ARCSEC2_SR
}

/// The standard error of a magnitude from that of the flux: `2.5/ln 10 · σ/F` (first order).
pub fn magnitude_stderr(value: f64, stderr: f64) -> Option<f64> {
    (value > 0.0).then(|| 2.5 / std::f64::consts::LN_10 * stderr / value)
}

/// CIE 1960 UCS (u, v) of XYZ; `None` for black.
pub fn uv_1960(xyz: [f64; 3]) -> Option<(f64, f64)> {
    let d = xyz[0] + 15.0 * xyz[1] + 3.0 * xyz[2];
    (d > 0.0).then(|| (4.0 * xyz[0] / d, 6.0 * xyz[1] / d))
}

/// CIE 1931 chromaticity (x, y) of XYZ; `None` for black.
pub fn chromaticity(xyz: [f64; 3]) -> Option<(f64, f64)> {
    let s = xyz[0] + xyz[1] + xyz[2];
    (s > 0.0).then(|| (xyz[0] / s, xyz[1] / s))
}

/// (u, v) of a blackbody at `kelvin`.
fn planck_uv(kelvin: f64) -> (f64, f64) {
    uv_1960(xyz_of(|l| blackbody(l, kelvin))).expect("a blackbody has colour")
}

/// Lowest and highest CCT reported (K).
pub const CCT_RANGE: (f64, f64) = (1000.0, 1.0e6);

/// Correlated colour temperature (K) of a colour given as XYZ, with `Duv`, its signed distance
/// from the Planckian locus in (u, v) (positive above it, towards green). `None` for black, or
/// when the nearest point of the locus is an end of [`CCT_RANGE`] (the colour is redder or bluer
/// than any Planckian radiator there), or `|Duv| > 0.05` (the CIE calls a CCT meaningless
/// that far from the locus).
pub fn correlated_colour_temperature(xyz: [f64; 3]) -> Option<(f64, f64)> {
    let (u, v) = uv_1960(xyz)?;
    let dist2 = |mired: f64| {
        let (pu, pv) = planck_uv(1e6 / mired);
        (pu - u).powi(2) + (pv - v).powi(2)
    };
    // The locus is smooth in mired (10⁶/T): a coarse scan, then golden-section search.
    let (lo, hi) = (1e6 / CCT_RANGE.1, 1e6 / CCT_RANGE.0);
    let n = 200;
    let step = (hi - lo) / n as f64;
    let (best, _) = (0..=n)
        .map(|i| {
            let m = lo + i as f64 * step;
            (m, dist2(m))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let m = crate::math::minimize::golden_section(
        |x| Ok::<_, ()>(dist2(x)),
        (best - step).max(lo),
        (best + step).min(hi),
        1e-10,
    )
    .ok()?;
    if m <= lo + 1e-9 * hi || m >= hi * (1.0 - 1e-9) {
        return None;
    }
    let (pu, pv) = planck_uv(1e6 / m);
    // Sign: above the locus (larger v than the nearest point on it) is positive.
    let duv = ((pu - u).powi(2) + (pv - v).powi(2)).sqrt() * (v - pv).signum();
    (duv.abs() <= 0.05).then_some((1e6 / m, duv))
}

/// `(1/N) Σ_j L_j w_j / p_j` with `w_j` = `w(λ_j)` (looked up once per sample with
/// [`SampledWavelengths::eval`] and used for every spectrum of the sample): one hero-wavelength
/// sample's estimate of `∫ L w dλ` (for a monochromatic path, `L · w(λ)`: the integrand at
/// that wavelength, per nm).
#[inline]
pub fn weighted_sample(wl: &SampledWavelengths, l: SampledSpectrum, w: &SampledSpectrum) -> f64 {
    let mut s = 0.0;
    for j in 0..N_LAMBDA {
        if wl.pdf[j] > 0.0 && l[j] != 0.0 {
            s += l[j] * w[j] / wl.pdf[j];
        }
    }
    s / N_LAMBDA as f64
}

/// Hex sRGB (`#rrggbb`) of a colour at unit brightness: the chromaticity of `xyz` scaled so its
/// largest linear sRGB channel is 1 (negative channels, outside the gamut, clipped), then
/// sRGB-encoded. Black gives `#000000`.
pub fn hex_colour(xyz: [f64; 3]) -> String {
    let rgb = crate::spectral::color::xyz_to_linear_srgb(xyz);
    let m = rgb.iter().cloned().fold(0.0, f64::max);
    if m <= 0.0 || !m.is_finite() {
        return "#000000".to_string();
    }
    let c = rgb.map(|v| (crate::spectral::color::srgb_encode((v / m).clamp(0.0, 1.0)) * 255.0).round() as u8);
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

#[cfg(test)]
mod tests;
