//! Hero wavelength sampling (Wilkie et al., "Hero Wavelength Spectral Sampling", EGSR 2014).
//!
//! The hero wavelength is drawn from pbrt-v4's visible-wavelength density
//! `p(λ) ∝ 1/cosh²(0.0072 (λ − 538))` on 360–830 nm, renormalised exactly on that range; the
//! other three are its rotations in CDF space, `u_j = frac(u + j/4)`, so each has the same
//! marginal density and its own pdf (formulas.md §5).

use super::{LAMBDA_MAX, LAMBDA_MIN, N_LAMBDA, SampledSpectrum};

const A: f64 = 0.0072;
const CENTRE: f64 = 538.0;

fn tanh_at(lambda: f64) -> f64 {
    (A * (lambda - CENTRE)).tanh()
}

/// `tanh` at the range ends, computed once.
fn range_tanh() -> (f64, f64) {
    static T: std::sync::OnceLock<(f64, f64)> = std::sync::OnceLock::new();
    *T.get_or_init(|| (tanh_at(LAMBDA_MIN), tanh_at(LAMBDA_MAX)))
}

/// Density (nm⁻¹) of the visible-wavelength distribution; 0 outside 360–830 nm.
pub fn visible_pdf(lambda_nm: f64) -> f64 {
    if !(LAMBDA_MIN..=LAMBDA_MAX).contains(&lambda_nm) {
        return 0.0;
    }
    let (t0, t1) = range_tanh();
    let norm = A / (t1 - t0);
    let c = (A * (lambda_nm - CENTRE)).cosh();
    norm / (c * c)
}

/// Inverse CDF of [`visible_pdf`]: maps `u` in [0, 1) to 360–830 nm.
pub fn sample_visible(u: f64) -> f64 {
    let (t0, t1) = range_tanh();
    let l = CENTRE + (t0 + u * (t1 - t0)).atanh() / A;
    l.clamp(LAMBDA_MIN, LAMBDA_MAX)
}

/// CDF of [`visible_pdf`] (inverse of [`sample_visible`]).
pub fn invert_visible(lambda_nm: f64) -> f64 {
    let (t0, t1) = range_tanh();
    ((tanh_at(lambda_nm) - t0) / (t1 - t0)).clamp(0.0, 1.0)
}

/// The wavelengths carried by one path and the density each was drawn with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledWavelengths {
    /// Wavelengths (nm); index 0 is the hero.
    pub lambda: [f64; N_LAMBDA],
    /// Density of each wavelength (nm⁻¹); a secondary with pdf 0 has been terminated.
    pub pdf: [f64; N_LAMBDA],
}

impl SampledWavelengths {
    /// Hero wavelength plus three CDF-space rotations from one uniform number.
    pub fn sample_visible(u: f64) -> Self {
        let mut lambda = [0.0; N_LAMBDA];
        let mut pdf = [0.0; N_LAMBDA];
        // With t = tanh(A(λ − 538)) drawn uniformly in [t0, t1], λ = 538 + atanh(t)/A and the
        // density is A(1 − t²)/(t1 − t0), since 1/cosh² = 1 − tanh²: no cosh, no second tanh.
        let (t0, t1) = range_tanh();
        let norm = A / (t1 - t0);
        for j in 0..N_LAMBDA {
            let uj = (u + j as f64 / N_LAMBDA as f64).fract();
            let t = t0 + uj * (t1 - t0);
            lambda[j] = (CENTRE + t.atanh() / A).clamp(LAMBDA_MIN, LAMBDA_MAX);
            pdf[j] = norm * (1.0 - t * t);
        }
        SampledWavelengths { lambda, pdf }
    }

    /// A single wavelength carried in every slot (monochromatic rendering and probes); pdf 1.
    pub fn monochromatic(lambda_nm: f64) -> Self {
        SampledWavelengths {
            lambda: [lambda_nm; N_LAMBDA],
            pdf: [1.0; N_LAMBDA],
        }
    }

    /// Whether all slots hold the same wavelength.
    pub fn is_monochromatic(&self) -> bool {
        self.lambda.iter().all(|&l| l == self.lambda[0])
    }

    /// Values of `f(λ)` at the sampled wavelengths.
    pub fn eval(&self, f: impl Fn(f64) -> f64) -> SampledSpectrum {
        SampledSpectrum(self.lambda.map(f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::quadrature::integrate;
    use crate::sampling::Stream;
    use crate::testing::{Chi2, sidak_alpha};

    #[test]
    fn visible_pdf_is_normalised_and_inverts() {
        let total = integrate(visible_pdf, LAMBDA_MIN, LAMBDA_MAX, 1e-12, 0.0);
        assert!((total - 1.0).abs() < 1e-10, "{total}");
        for u in [0.0, 0.1, 0.5, 0.93, 0.999_999] {
            assert!((invert_visible(sample_visible(u)) - u).abs() < 1e-9);
        }
        // pbrt-v4's unnormalised constant is within 0.1 % of ours.
        assert!((visible_pdf(538.0) / 0.003_939_804_2 - 1.0).abs() < 1e-3);
    }

    /// Every slot of the hero set (hero and rotations) has the visible density as marginal.
    #[test]
    fn hero_wavelengths_pass_chi_square() {
        let alpha = sidak_alpha(0.01, N_LAMBDA);
        let mut s = Stream::new(3, 0, 9);
        let sets: Vec<SampledWavelengths> = (0..200_000)
            .map(|_| SampledWavelengths::sample_visible(s.uniform()))
            .collect();
        for j in 0..N_LAMBDA {
            let samples: Vec<[f64; 2]> = sets.iter().map(|w| [w.lambda[j], 0.0]).collect();
            for w in sets.iter().take(100) {
                assert!((w.pdf[j] - visible_pdf(w.lambda[j])).abs() < 1e-15);
            }
            Chi2::line([LAMBDA_MIN, LAMBDA_MAX], 47).assert_fits(
                &samples,
                |l, _| visible_pdf(l),
                alpha,
                &format!("hero wavelength slot {j}"),
            );
        }
    }
}
