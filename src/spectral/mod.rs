//! Spectral quantities: sampled wavelengths (hero wavelength sampling), spectra at those
//! wavelengths, tabulated data (CIE 1931, solar irradiance), and colour conversion.
//!
//! Wavelengths are in nanometres; the visible range is 360–830 nm.

pub mod color;
pub mod sampled;
pub mod table;
pub mod wavelengths;

pub use sampled::{N_LAMBDA, SampledSpectrum};
pub use wavelengths::SampledWavelengths;

/// Shortest wavelength rendered (nm).
pub const LAMBDA_MIN: f64 = 360.0;
/// Longest wavelength rendered (nm).
pub const LAMBDA_MAX: f64 = 830.0;
