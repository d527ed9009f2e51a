//! Discrete sampling: pick index `i` with probability `p_i` and hand on the rest of the uniform
//! number as a fresh one in `[0, 1)` (pbrt-v4's `SampleDiscrete`), from weights computed on the
//! spot ([`sample_discrete`]) or from a tabulated pmf and its cumulative sums
//! ([`sample_tabulated`]).

/// Picks index `i` with probability `w[i] / total` (`total` = Σ w) from the uniform number
/// `u`, and returns it with `u` rescaled to a fresh uniform number in `[0, 1)`.
#[inline]
pub fn sample_discrete(w: &[f64], total: f64, u: f64) -> (usize, f64) {
    let mut pick = u * total;
    // Should rounding carry `pick` past the end, the last index with any weight.
    let mut chosen = w.iter().rposition(|&x| x > 0.0).unwrap_or(w.len() - 1);
    for (i, &wi) in w.iter().enumerate() {
        if pick < wi {
            chosen = i;
            break;
        }
        pick -= wi;
    }
    let rest = if w[chosen] > 0.0 { pick / w[chosen] } else { 0.5 };
    (chosen, rest.clamp(0.0, 1.0 - f64::EPSILON))
}

/// Picks index `i` of the first `pmf.len()` entries with probability `pmf[i]`, from the uniform
/// number `u` and the cumulative sums `cdf[i] = Σ_{j<i} pmf_j`: the last index whose cumulative
/// start is at or below `u` and that can be picked. Returns it with `u` rescaled to a fresh
/// uniform number in `[0, 1)`.
#[inline]
pub fn sample_tabulated(pmf: &[f64], cdf: &[f64], u: f64) -> (usize, f64) {
    let mut i = pmf.len() - 1;
    while i > 0 && (cdf[i] > u || pmf[i] <= 0.0) {
        i -= 1;
    }
    let rest = ((u - cdf[i]) / pmf[i]).clamp(0.0, 1.0 - f64::EPSILON);
    (i, rest)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Stream;
    use crate::testing::{Chi2, sidak_alpha};

    /// `sample_discrete` picks index `i` with probability `w_i / Σw` and hands on a fresh
    /// uniform number: `x = i + u'` must be distributed with density `w_i / Σw` on `[i, i+1)`.
    /// Weights as in the full model at the ground (air, ozone without scattering, aerosols),
    /// and with a zero weight last, where rounding must not select it.
    #[test]
    fn constituent_selection_passes_chi_square() {
        let cases: [&[f64]; 3] = [&[1.2e-5, 0.0, 7.4e-5], &[0.3, 0.7], &[2.0, 1.0, 0.0]];
        let alpha = sidak_alpha(0.01, cases.len());
        for (k, w) in cases.iter().enumerate() {
            let total: f64 = w.iter().sum();
            let mut s = Stream::new(7, k as u64, 9);
            let samples: Vec<[f64; 2]> = (0..100_000)
                .map(|_| {
                    let (i, rest) = sample_discrete(w, total, s.uniform());
                    assert!(w[i] > 0.0 && (0.0..1.0).contains(&rest), "{w:?}: {i} {rest}");
                    [i as f64 + rest, 0.5]
                })
                .collect();
            let n = w.len() as f64;
            Chi2::line([0.0, n], 10 * w.len() + 1).assert_fits(
                &samples,
                |x, _| w[(x as usize).min(w.len() - 1)] / total,
                alpha,
                &format!("{w:?}"),
            );
        }
        // u → 1 with a zero last weight still picks a constituent that scatters.
        assert_eq!(sample_discrete(&[2.0, 1.0, 0.0], 3.0, 1.0 - 1e-17).0, 1);
    }

    /// `sample_tabulated` against the same density as `sample_discrete`: `x = i + u'` with
    /// density `p_i` on `[i, i+1)`, for pmfs with a zero entry in the middle and at the end
    /// (which must never be picked); the samples must reject a uniform pmf.
    #[test]
    fn tabulated_selection_passes_chi_square() {
        let cases: [&[f64]; 3] = [&[0.25, 0.0, 0.75], &[0.3, 0.7], &[0.5, 0.2, 0.3, 0.0]];
        let alpha = sidak_alpha(0.01, cases.len());
        for (k, pmf) in cases.iter().enumerate() {
            let cdf: Vec<f64> = (0..pmf.len()).map(|i| pmf[..i].iter().sum()).collect();
            let mut s = Stream::new(17, k as u64, 3);
            let samples: Vec<[f64; 2]> = (0..100_000)
                .map(|_| {
                    let (i, rest) = sample_tabulated(pmf, &cdf, s.uniform());
                    assert!(pmf[i] > 0.0 && (0.0..1.0).contains(&rest), "{pmf:?}: {i} {rest}");
                    [i as f64 + rest, 0.5]
                })
                .collect();
            let n = pmf.len();
            let chi2 = Chi2::line([0.0, n as f64], 10 * n + 1);
            chi2.assert_fits(
                &samples,
                |x, _| pmf[(x as usize).min(n - 1)],
                alpha,
                &format!("{pmf:?}"),
            );
            assert!(chi2.p_value(&samples, |_, _| 1.0 / n as f64) < 1e-6, "{pmf:?}");
        }
    }
}
