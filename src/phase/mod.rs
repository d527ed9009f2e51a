//! Phase functions of atmospheric scattering.
//!
//! **Convention.** `mu` is the cosine of the scattering angle between the propagation direction
//! before and after scattering, so `mu = +1` is forward scattering. For a camera path travelling
//! along `d` that scatters into the new travel direction `d'`, `mu = d·d'`; for next-event
//! estimation of a star in direction `ω` seen along a camera ray `d`, light travels along `−ω`
//! and then `−d`, so again `mu = ω·d`. Densities are per steradian and integrate to 1 over the
//! sphere; every sampler here is exact, so the pdf of a sample is `eval(mu)`.
//!
//! | function | density | mean cosine ⟨μ⟩ |
//! |---|---|---|
//! | isotropic | 1/(4π) | 0 |
//! | Rayleigh | 3(1+μ²)/(16π) | 0 |
//! | Henyey-Greenstein | (1−g²)/(4π(1+g²−2gμ)^{3/2}) | g |
//! | Cornette-Shanks | 3(1−g²)(1+μ²)/(8π(2+g²)(1+g²−2gμ)^{3/2}) | 3g(4+g²)/(5(2+g²)) |
//! | Liu (simplified) | (a+1)(1+μ)^a/(2^{a+1}·2π), a = 2g/(1−g) | g |

mod cornette_shanks;
mod henyey_greenstein;
mod liu;
mod rayleigh;

use crate::sampling::warp::direction_about;
use crate::spectral::{SampledSpectrum, SampledWavelengths};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A scattered direction with its density.
#[derive(Clone, Copy, Debug)]
pub struct PhaseSample {
    /// New propagation direction (unit).
    pub dir: DVec3,
    /// Cosine between the old and new propagation directions.
    pub mu: f64,
    /// Density of `dir` w.r.t. solid angle (equals the phase function value).
    pub pdf: f64,
}

/// The phase functions dusk supports; the TOML names them by `type`.
///
/// Read through [`PhaseTable`]: serde's internally tagged enums accept any extra key next to
/// a variant without fields (`{ type = "rayleigh", g = 0.9 }`), which must be an error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", try_from = "PhaseTable")]
pub enum PhaseFunction {
    Isotropic,
    Rayleigh,
    HenyeyGreenstein { g: f64 },
    CornetteShanks { g: f64 },
    Liu { g: f64 },
}

/// A phase function as written in a scene: its `type` and the parameters present.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseTable {
    #[serde(rename = "type")]
    kind: String,
    g: Option<f64>,
}

impl TryFrom<PhaseTable> for PhaseFunction {
    type Error = String;
    fn try_from(t: PhaseTable) -> Result<Self, String> {
        const ALLOWED: &str = "isotropic, rayleigh, henyey-greenstein, cornette-shanks, liu";
        let with_g = |make: fn(f64) -> PhaseFunction| {
            t.g.map(make)
                .ok_or_else(|| format!("phase type \"{}\" needs the key g (the asymmetry parameter)", t.kind))
        };
        let without_g = |f: PhaseFunction| match t.g {
            None => Ok(f),
            Some(g) => Err(format!(
                "phase type \"{}\" takes no parameters, but g = {g} was given (henyey-greenstein, \
                 cornette-shanks and liu take g)",
                t.kind
            )),
        };
        match t.kind.as_str() {
            "isotropic" => without_g(PhaseFunction::Isotropic),
            "rayleigh" => without_g(PhaseFunction::Rayleigh),
            "henyey-greenstein" => with_g(|g| PhaseFunction::HenyeyGreenstein { g }),
            "cornette-shanks" => with_g(|g| PhaseFunction::CornetteShanks { g }),
            "liu" => with_g(|g| PhaseFunction::Liu { g }),
            other => Err(format!("unknown phase type \"{other}\" (allowed are {ALLOWED})")),
        }
    }
}

impl PhaseFunction {
    /// Checks the asymmetry parameter's domain (which also rejects NaN and infinities). The
    /// message starts with `g = value`, so that the caller can prefix the field's path.
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            PhaseFunction::HenyeyGreenstein { g } | PhaseFunction::CornetteShanks { g } if !(g > -1.0 && g < 1.0) => {
                Err(format!("g = {g}: must be in (-1, 1)"))
            }
            PhaseFunction::Liu { g } if !(0.0..1.0).contains(&g) => {
                Err(format!("g = {g}: must be in [0, 1) for the Liu phase function"))
            }
            _ => Ok(()),
        }
    }

    /// Density (sr⁻¹) at scattering cosine `mu` for each of the path's wavelengths. Every
    /// integrator evaluates phase functions through this (or [`PhaseFunction::eval_at`]), so a
    /// wavelength-dependent phase function (a Mie `g(λ)`) is a change here alone. Today's
    /// functions do not vary with wavelength: one evaluation serves all four.
    #[inline]
    pub fn eval(&self, mu: f64, wl: &SampledWavelengths) -> SampledSpectrum {
        SampledSpectrum::splat(self.eval_at(mu, wl.lambda[0]))
    }

    /// Density (sr⁻¹) at scattering cosine `mu` and wavelength `lambda_nm`.
    #[inline]
    pub fn eval_at(&self, mu: f64, _lambda_nm: f64) -> f64 {
        match *self {
            PhaseFunction::Isotropic => 0.25 / PI,
            PhaseFunction::Rayleigh => rayleigh::eval(mu),
            PhaseFunction::HenyeyGreenstein { g } => henyey_greenstein::eval(g, mu),
            PhaseFunction::CornetteShanks { g } => cornette_shanks::eval(g, mu),
            PhaseFunction::Liu { g } => liu::eval(g, mu),
        }
    }

    /// Density w.r.t. solid angle of scattering from travel direction `dir_in` into `dir_out`.
    #[inline]
    pub fn pdf(&self, dir_in: DVec3, dir_out: DVec3, lambda_nm: f64) -> f64 {
        self.eval_at(dir_in.dot(dir_out), lambda_nm)
    }

    /// Samples the scattering cosine at wavelength `lambda_nm` from one uniform number: the
    /// inverse CDF, so `mu` increases with `u`.
    #[inline]
    pub fn sample_mu(&self, u: f64, _lambda_nm: f64) -> f64 {
        match *self {
            PhaseFunction::Isotropic => 2.0 * u - 1.0,
            PhaseFunction::Rayleigh => rayleigh::sample(u),
            PhaseFunction::HenyeyGreenstein { g } => henyey_greenstein::sample(g, u),
            PhaseFunction::CornetteShanks { g } => cornette_shanks::sample(g, u),
            PhaseFunction::Liu { g } => liu::sample(g, u),
        }
    }

    /// Samples a new travel direction after scattering from travel direction `dir_in`, with
    /// the density at `lambda_nm` (the path's hero wavelength).
    pub fn sample(&self, dir_in: DVec3, u: [f64; 2], lambda_nm: f64) -> PhaseSample {
        let mu = self.sample_mu(u[0], lambda_nm);
        let dir = direction_about(dir_in, mu, 2.0 * PI * u[1]);
        let pdf = self.eval_at(mu, lambda_nm);
        debug_assert!(pdf > 0.0 && pdf.is_finite(), "phase pdf {pdf} at mu {mu}");
        PhaseSample { dir, mu, pdf }
    }

    /// Mean scattering cosine ⟨μ⟩ (the asymmetry that matters physically; for Cornette-Shanks it
    /// is not `g`).
    pub fn mean_cosine(&self) -> f64 {
        match *self {
            PhaseFunction::Isotropic | PhaseFunction::Rayleigh => 0.0,
            PhaseFunction::HenyeyGreenstein { g } | PhaseFunction::Liu { g } => g,
            PhaseFunction::CornetteShanks { g } => 3.0 * g * (4.0 + g * g) / (5.0 * (2.0 + g * g)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::frame::Frame;
    use crate::math::quadrature::integrate;
    use crate::sampling::Stream;
    use crate::testing::{Chi2, sidak_alpha};

    fn all() -> Vec<PhaseFunction> {
        let mut v = vec![PhaseFunction::Isotropic, PhaseFunction::Rayleigh];
        for g in [-0.7, 0.0, 0.3, 0.76, 0.95] {
            v.push(PhaseFunction::HenyeyGreenstein { g });
            v.push(PhaseFunction::CornetteShanks { g });
        }
        v.push(PhaseFunction::CornetteShanks { g: 0.004 });
        // Tiny asymmetries either side of 0, where the closed forms cancel or (Liu) the
        // exponent a = 2g/(1−g) vanishes.
        for g in [-1e-8, 1e-8] {
            v.push(PhaseFunction::HenyeyGreenstein { g });
            v.push(PhaseFunction::CornetteShanks { g });
        }
        for g in [0.0, 1e-8, 0.3, 0.5, 0.76, 0.9] {
            v.push(PhaseFunction::Liu { g });
        }
        v
    }

    /// Every phase function is finite and non-negative on all of [−1, 1], its endpoints
    /// included, and for cosines rounded just outside it; the sampler's extreme outputs have a
    /// finite pdf (Liu at g = 0 must not form 0·ln 0 at μ = −1).
    #[test]
    fn phase_functions_are_finite_at_the_endpoints() {
        let mut mus: Vec<f64> = (0..=200).map(|i| -1.0 + i as f64 / 100.0).collect();
        mus.extend([
            -1.0,
            1.0,
            -1.0 + f64::EPSILON,
            1.0 - f64::EPSILON,
            -1.0 - f64::EPSILON,
            1.0 + f64::EPSILON,
        ]);
        for p in all() {
            for &mu in &mus {
                let v = p.eval_at(mu, 550.0);
                assert!(v.is_finite() && v >= 0.0, "{p:?} at mu = {mu}: {v}");
            }
            for u in [0.0, 1e-300, 0.5, 1.0 - f64::EPSILON, 1.0] {
                let mu = p.sample_mu(u, 550.0);
                assert!(
                    (-1.0..=1.0).contains(&mu) && p.eval_at(mu, 550.0).is_finite(),
                    "{p:?} at u = {u}: {mu}"
                );
            }
            // Exactly backward and forward directions through the vector interface.
            let d = DVec3::new(0.3, -0.4, 0.5).normalize();
            assert!(
                p.pdf(d, -d, 550.0).is_finite() && p.pdf(d, d, 550.0).is_finite(),
                "{p:?}"
            );
        }
        // g = 0 is the isotropic limit everywhere, μ = −1 included.
        for mu in [-1.0, -0.5, 0.0, 1.0] {
            assert!(
                (PhaseFunction::Liu { g: 0.0 }.eval_at(mu, 550.0) - 0.25 / PI).abs() < 1e-15,
                "{mu}"
            );
        }
        // The limit is continuous: g = 1e-8 differs from isotropic by O(g) away from μ = −1.
        let tiny = PhaseFunction::Liu { g: 1e-8 };
        assert!(
            (tiny.eval_at(-0.999, 550.0) * 4.0 * PI - 1.0).abs() < 1e-6
                && (tiny.eval_at(1.0, 550.0) * 4.0 * PI - 1.0).abs() < 1e-6
        );
    }

    #[test]
    fn phase_functions_are_normalised() {
        for p in all() {
            let total = 2.0 * PI * integrate(|mu| p.eval_at(mu, 550.0), -1.0, 1.0, 1e-12, 0.0);
            assert!((total - 1.0).abs() < 1e-9, "{p:?}: ∫ = {total}");
        }
    }

    #[test]
    fn mean_cosines_match_quadrature() {
        for p in all() {
            let m = 2.0 * PI * integrate(|mu| mu * p.eval_at(mu, 550.0), -1.0, 1.0, 1e-12, 0.0);
            assert!(
                (m - p.mean_cosine()).abs() < 1e-9,
                "{p:?}: <mu> = {m}, documented {}",
                p.mean_cosine()
            );
        }
        // Cornette-Shanks at g = 0.76 has <mu> = 0.810 (formulas.md §4).
        assert!((PhaseFunction::CornetteShanks { g: 0.76 }.mean_cosine() - 0.810).abs() < 1e-3);
    }

    /// Sphere chi-square of every phase sampler, binned in (cos θ, φ) about the incoming
    /// direction recovered from the returned world direction; plus `sample.pdf == eval`.
    #[test]
    fn phase_samplers_pass_chi_square() {
        let ps = all();
        let alpha = sidak_alpha(0.01, ps.len());
        let dir_in = DVec3::new(0.2, -0.7, 0.4).normalize();
        let frame = Frame::from_z(dir_in);
        for (k, p) in ps.iter().enumerate() {
            let mut s = Stream::new(5, k as u64, 17);
            let samples: Vec<[f64; 2]> = (0..200_000)
                .map(|_| {
                    let smp = p.sample(dir_in, s.uniform2(), 550.0);
                    assert!(
                        (smp.pdf - p.pdf(dir_in, smp.dir, 550.0)).abs() <= 1e-9 * smp.pdf,
                        "{p:?}"
                    );
                    let l = frame.to_local(smp.dir);
                    [l.z.clamp(-1.0, 1.0), l.y.atan2(l.x)]
                })
                .collect();
            Chi2::new([-1.0, 1.0], [-PI, PI], 41, 11).assert_fits(
                &samples,
                |mu, _| p.eval_at(mu, 550.0),
                alpha,
                &format!("{p:?}"),
            );
        }
    }

    #[test]
    fn cdf_inversion_is_monotone_and_covers_the_range() {
        for p in all() {
            let mut prev = -1.0;
            for i in 0..=1000 {
                let mu = p.sample_mu(i as f64 / 1000.0 * (1.0 - 1e-12), 550.0);
                assert!((-1.0..=1.0).contains(&mu) && mu >= prev - 1e-12, "{p:?} at {i}: {mu}");
                prev = mu;
            }
        }
    }

    #[test]
    fn validation_names_the_range() {
        assert!(
            PhaseFunction::HenyeyGreenstein { g: 1.0 }
                .validate()
                .unwrap_err()
                .contains("(-1, 1)")
        );
        assert!(PhaseFunction::Liu { g: -0.1 }.validate().is_err());
        assert!(PhaseFunction::Liu { g: -1e-8 }.validate().is_err());
        assert!(PhaseFunction::Liu { g: 0.0 }.validate().is_ok());
        assert!(PhaseFunction::CornetteShanks { g: 0.76 }.validate().is_ok());
        for g in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for p in [
                PhaseFunction::HenyeyGreenstein { g },
                PhaseFunction::CornetteShanks { g },
                PhaseFunction::Liu { g },
            ] {
                let e = p.validate().unwrap_err();
                assert!(e.starts_with(&format!("g = {g}: must be in ")), "{p:?}: {e}");
            }
        }
    }
}
