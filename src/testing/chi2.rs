//! The shared chi-square goodness-of-fit helper for every sampler in the crate.
//!
//! Method as in Mitsuba 3's `chi2.py` and pbrt-v4's `bsdfs_test.cpp` (formulas.md §7):
//! histogram the samples on a rectangular grid over the sampler's domain, integrate the
//! claimed density over every cell (nested adaptive Gauss-Kronrod) for the expected counts,
//! pool the cells whose expected count is below 5, and compute Pearson's statistic with
//! `cells − 1` degrees of freedom; the p-value comes from the regularised upper incomplete
//! gamma function of `statrs`. A sample in a cell of zero expected count fails outright.

use crate::math::quadrature::integrate;
use statrs::function::gamma::gamma_ur;

/// Šidák-corrected significance for one of `tests` tests at family-wise level `alpha`.
pub fn sidak_alpha(alpha: f64, tests: usize) -> f64 {
    1.0 - (1.0 - alpha).powf(1.0 / tests as f64)
}

/// A rectangular histogram domain `[x0, x1] × [y0, y1]` with `nx × ny` cells (use odd counts).
/// One-dimensional samplers use `ny = 1` and ignore `y`.
pub struct Chi2 {
    x: [f64; 2],
    y: [f64; 2],
    nx: usize,
    ny: usize,
}

impl Chi2 {
    pub fn new(x: [f64; 2], y: [f64; 2], nx: usize, ny: usize) -> Self {
        Chi2 { x, y, nx, ny }
    }

    /// One-dimensional domain `[x0, x1]` with `nx` bins.
    pub fn line(x: [f64; 2], nx: usize) -> Self {
        Chi2::new(x, [0.0, 1.0], nx, 1)
    }

    /// The p-value of the samples under `density(x, y)` (a density over the domain's
    /// coordinates; for `ny = 1`, over `x` alone). Returns 0 for a sample outside the domain
    /// or in a cell whose expected count is (near) zero.
    pub fn p_value(&self, samples: &[[f64; 2]], density: impl Fn(f64, f64) -> f64) -> f64 {
        self.p_value_trials(samples, samples.len(), density)
    }

    /// [`Chi2::p_value`] for a sampler that may fail (e.g. a free-flight escape): `trials`
    /// draws produced `samples`, and `density` integrates to the success probability.
    pub fn p_value_trials(&self, samples: &[[f64; 2]], trials: usize, density: impl Fn(f64, f64) -> f64) -> f64 {
        let n = trials as f64;
        let (nx, ny) = (self.nx, self.ny);
        let dx = (self.x[1] - self.x[0]) / nx as f64;
        let dy = (self.y[1] - self.y[0]) / ny as f64;

        // Histogram the samples.
        let mut observed = vec![0.0f64; nx * ny];
        for s in samples {
            if !(s[0] >= self.x[0] && s[0] <= self.x[1]) {
                return 0.0;
            }
            let i = (((s[0] - self.x[0]) / dx) as usize).min(nx - 1);
            let j = if ny == 1 {
                0
            } else {
                if !(s[1] >= self.y[0] && s[1] <= self.y[1]) {
                    return 0.0;
                }
                (((s[1] - self.y[0]) / dy) as usize).min(ny - 1)
            };
            observed[i * ny + j] += 1.0;
        }

        // Expected counts from the integrated density.
        let mut expected = vec![0.0f64; nx * ny];
        for i in 0..nx {
            let (xa, xb) = (self.x[0] + i as f64 * dx, self.x[0] + (i + 1) as f64 * dx);
            for j in 0..ny {
                expected[i * ny + j] = n * if ny == 1 {
                    integrate(|x| density(x, 0.0), xa, xb, 1e-8, 0.0)
                } else {
                    let (ya, yb) = (self.y[0] + j as f64 * dy, self.y[0] + (j + 1) as f64 * dy);
                    integrate(|x| integrate(|y| density(x, y), ya, yb, 1e-7, 0.0), xa, xb, 1e-6, 0.0)
                };
            }
        }

        // Pool the cells with small expected counts, in increasing order of expectation.
        let mut order: Vec<usize> = (0..nx * ny).collect();
        order.sort_by(|&a, &b| expected[a].total_cmp(&expected[b]));
        let (mut chi2, mut cells) = (0.0, 0usize);
        let (mut pool_e, mut pool_o) = (0.0, 0.0);
        for k in order {
            let (e, o) = (expected[k], observed[k]);
            // pbrt-v4's rule: a cell expected to be empty that holds more than 1e-5 N samples.
            if e < 1e-12 * n && o > 1e-5 * n {
                return 0.0;
            }
            if e < 5.0 {
                pool_e += e;
                pool_o += o;
                if pool_e >= 5.0 {
                    chi2 += (pool_o - pool_e).powi(2) / pool_e;
                    cells += 1;
                    pool_e = 0.0;
                    pool_o = 0.0;
                }
            } else {
                chi2 += (o - e).powi(2) / e;
                cells += 1;
            }
        }
        if pool_e > 0.0 {
            chi2 += (pool_o - pool_e).powi(2) / pool_e;
            cells += 1;
        } else if pool_o > 0.0 {
            return 0.0;
        }
        if cells < 2 {
            return 1.0;
        }
        gamma_ur((cells - 1) as f64 / 2.0, chi2 / 2.0)
    }

    /// Panics with the sampler's name and the p-value unless `p >= alpha`.
    pub fn assert_fits(&self, samples: &[[f64; 2]], density: impl Fn(f64, f64) -> f64, alpha: f64, name: &str) {
        let p = self.p_value(samples, density);
        assert!(
            p >= alpha,
            "{name}: chi-square rejects the sampler (p = {p:.3e} < {alpha:.3e})"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Stream;

    /// Testing the test: samples of a triangle density pass against their own density, and
    /// fail against a slightly wrong one.
    #[test]
    fn helper_rejects_a_wrong_pdf() {
        let mut s = Stream::new(1, 1, 1);
        // Density 2x on [0, 1], sampled as sqrt(u).
        let samples: Vec<[f64; 2]> = (0..100_000).map(|_| [s.uniform().sqrt(), 0.0]).collect();
        let chi = Chi2::line([0.0, 1.0], 25);
        let p_right = chi.p_value(&samples, |x, _| 2.0 * x);
        assert!(p_right > 0.01, "{p_right}");
        // Wrong by 5 % in shape: (1.9 x + 0.05), still normalised.
        let p_wrong = chi.p_value(&samples, |x, _| 1.9 * x + 0.05);
        assert!(p_wrong < 1e-6, "{p_wrong}");
        // Samples outside the support fail.
        assert_eq!(chi.p_value(&[[1.5, 0.0]], |x, _| 2.0 * x), 0.0);
    }
}
