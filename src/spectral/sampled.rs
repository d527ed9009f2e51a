//! A spectrum sampled at the `N_LAMBDA` wavelengths of a [`super::SampledWavelengths`].

use std::ops::{Add, AddAssign, Div, Index, IndexMut, Mul, MulAssign, Sub};

/// Number of wavelengths carried by each path (hero wavelength plus three rotations).
pub const N_LAMBDA: usize = 4;

/// Values of a spectral quantity at the path's wavelengths.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SampledSpectrum(pub [f64; N_LAMBDA]);

impl SampledSpectrum {
    /// All components equal to `v`.
    #[inline]
    pub const fn splat(v: f64) -> Self {
        SampledSpectrum([v; N_LAMBDA])
    }
    /// Zero at every wavelength.
    #[inline]
    pub const fn zero() -> Self {
        Self::splat(0.0)
    }
    /// Applies `f` componentwise.
    #[inline]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        SampledSpectrum(self.0.map(f))
    }
    /// Builds from a function of the component index.
    #[inline]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        SampledSpectrum(std::array::from_fn(f))
    }
    /// `exp(-self)` componentwise (transmittance from optical depth).
    #[inline]
    pub fn exp_neg(self) -> Self {
        self.map(|t| (-t).exp())
    }
    /// Mean of the components.
    #[inline]
    pub fn mean(self) -> f64 {
        self.0.iter().sum::<f64>() / N_LAMBDA as f64
    }
    /// Whether every component is finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
    /// Whether every component is zero.
    #[inline]
    pub fn is_zero(self) -> bool {
        self.0.iter().all(|&v| v == 0.0)
    }
}

impl Index<usize> for SampledSpectrum {
    type Output = f64;
    #[inline]
    fn index(&self, i: usize) -> &f64 {
        &self.0[i]
    }
}
impl IndexMut<usize> for SampledSpectrum {
    #[inline]
    fn index_mut(&mut self, i: usize) -> &mut f64 {
        &mut self.0[i]
    }
}

macro_rules! componentwise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for SampledSpectrum {
            type Output = Self;
            #[inline]
            fn $f(self, o: Self) -> Self {
                SampledSpectrum(std::array::from_fn(|i| self.0[i] $op o.0[i]))
            }
        }
        impl $tr<f64> for SampledSpectrum {
            type Output = Self;
            #[inline]
            fn $f(self, o: f64) -> Self {
                SampledSpectrum(self.0.map(|v| v $op o))
            }
        }
    };
}
componentwise!(Add, add, +);
componentwise!(Sub, sub, -);
componentwise!(Mul, mul, *);
componentwise!(Div, div, /);

impl Mul<SampledSpectrum> for f64 {
    type Output = SampledSpectrum;
    #[inline]
    fn mul(self, s: SampledSpectrum) -> SampledSpectrum {
        s * self
    }
}
impl AddAssign for SampledSpectrum {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl MulAssign for SampledSpectrum {
    #[inline]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}
impl MulAssign<f64> for SampledSpectrum {
    #[inline]
    fn mul_assign(&mut self, o: f64) {
        *self = *self * o;
    }
}
