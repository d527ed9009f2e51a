//! Numerical quadrature: fixed Gauss-Legendre rules and adaptive Gauss-Kronrod (7/15).
//!
//! The Gauss-Kronrod nodes and weights are those of QUADPACK (Piessens et al. 1983, `qk15`).
//! Gauss-Legendre rules of any order are computed once by Newton iteration on the Legendre
//! polynomial recurrence (Press et al., Numerical Recipes §4.6).

use std::sync::OnceLock;

/// Kronrod abscissae on [-1, 1] (the positive half, descending; the last is the centre).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// Kronrod weights for `XGK`.
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_18,
    0.140_653_259_715_525_92,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_83,
];
/// Gauss weights of the embedded 7-point rule, at `XGK[1], XGK[3], XGK[5], XGK[7]`.
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_94,
    0.417_959_183_673_469_4,
];

/// One 15-point Kronrod estimate of `∫_a^b f` and its difference to the embedded 7-point Gauss
/// estimate (an error indicator).
pub fn gauss_kronrod_15(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let mut fv = [0.0; 15];
    fv[14] = f(c);
    for j in 0..7 {
        let dx = h * XGK[j];
        fv[2 * j] = f(c - dx);
        fv[2 * j + 1] = f(c + dx);
    }
    let mut k = fv[14] * WGK[7];
    let mut g = fv[14] * WG[3];
    let mut abs = fv[14].abs() * WGK[7];
    for j in 0..7 {
        let s = fv[2 * j] + fv[2 * j + 1];
        k += WGK[j] * s;
        abs += WGK[j] * (fv[2 * j].abs() + fv[2 * j + 1].abs());
        if j % 2 == 1 {
            g += WG[j / 2] * s;
        }
    }
    // QUADPACK's error estimate: |K − G| rescaled by the integrand's variation, which is
    // far closer to the true error of K15 for smooth integrands than |K − G| itself.
    let mean = 0.5 * k;
    let mut asc = WGK[7] * (fv[14] - mean).abs();
    for j in 0..7 {
        asc += WGK[j] * ((fv[2 * j] - mean).abs() + (fv[2 * j + 1] - mean).abs());
    }
    let mut err = ((k - g) * h).abs();
    let (asc, abs) = (asc * h.abs(), abs * h.abs());
    if asc != 0.0 && err != 0.0 {
        err = asc * (200.0 * err / asc).powf(1.5).min(1.0);
    }
    if abs > f64::MIN_POSITIVE / (50.0 * f64::EPSILON) {
        err = err.max(50.0 * f64::EPSILON * abs);
    }
    (k * h, err)
}

/// The 7-point Gauss-Legendre rule (nodes on [-1, 1] and weights), as embedded in `XGK`/`WG`.
pub fn gauss_legendre_7() -> ([f64; 7], [f64; 7]) {
    let x = [-XGK[1], -XGK[3], -XGK[5], 0.0, XGK[5], XGK[3], XGK[1]];
    let w = [WG[0], WG[1], WG[2], WG[3], WG[2], WG[1], WG[0]];
    (x, w)
}

/// Globally adaptive Gauss-Kronrod quadrature of `f` over `[a, b]` (as QUADPACK's `qag`):
/// repeatedly bisects the piece with the largest error indicator until the summed indicator
/// is below `max(abs_tol, rel_tol·|estimate|)` or 4000 pieces have been made. Returns the
/// integral.
pub fn integrate(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, rel_tol: f64, abs_tol: f64) -> f64 {
    if b == a {
        return 0.0;
    }
    let (v, e) = gauss_kronrod_15(&mut f, a, b);
    let mut pieces = vec![(a, b, v, e)];
    let (mut total, mut err) = (v, e);
    while err > abs_tol.max(rel_tol * total.abs()) && pieces.len() < 4000 {
        // The piece with the largest error indicator.
        let (k, _) = pieces
            .iter()
            .enumerate()
            .max_by(|x, y| x.1.3.total_cmp(&y.1.3))
            .expect("at least one piece");
        let (pa, pb, pv, pe) = pieces.swap_remove(k);
        let m = 0.5 * (pa + pb);
        let (v1, e1) = gauss_kronrod_15(&mut f, pa, m);
        let (v2, e2) = gauss_kronrod_15(&mut f, m, pb);
        total += v1 + v2 - pv;
        err += e1 + e2 - pe;
        pieces.push((pa, m, v1, e1));
        pieces.push((m, pb, v2, e2));
    }
    // Re-sum to shed the rounding of the running updates.
    pieces.iter().map(|p| p.2).sum()
}

/// [`integrate`] for a vector-valued integrand: `f(x, out)` fills `out` (length `n`). Bisects
/// the piece with the largest relative error indicator (the maximum over components of the
/// piece's error over the component's running total) until every component meets `rel_tol`
/// (or `abs_tol`), or 2000 pieces.
pub fn integrate_many(
    f: impl FnMut(f64, &mut [f64]),
    n: usize,
    a: f64,
    b: f64,
    rel_tol: f64,
    abs_tol: f64,
) -> Vec<f64> {
    integrate_many_pieces(f, n, &[(a, b)], rel_tol, abs_tol)
}

/// [`integrate_many`] over the union of `pieces` (disjoint intervals `(a, b)`, `a ≤ b`), each
/// a starting piece of the adaptive bisection: the caller puts the integrand's kinks and jumps
/// at piece ends, so that no first 15-point rule steps over a feature narrower than its node
/// spacing (a thin layer the rule never samples has an error indicator of zero). The tolerance
/// applies to the sum over all pieces; the piece limit is `2000 + pieces.len()`.
pub fn integrate_many_pieces(
    mut f: impl FnMut(f64, &mut [f64]),
    n: usize,
    pieces: &[(f64, f64)],
    rel_tol: f64,
    abs_tol: f64,
) -> Vec<f64> {
    let mut total = vec![0.0; n];
    if n == 0 {
        return total;
    }
    let mut buf = vec![0.0; n];
    let mut rule = |pa: f64, pb: f64, buf: &mut [f64]| -> (Vec<f64>, Vec<f64>) {
        let c = 0.5 * (pa + pb);
        let h = 0.5 * (pb - pa);
        let mut k = vec![0.0; n];
        let mut g = vec![0.0; n];
        f(c, buf);
        for i in 0..n {
            k[i] += WGK[7] * buf[i];
            g[i] += WG[3] * buf[i];
        }
        for j in 0..7 {
            for x in [c - h * XGK[j], c + h * XGK[j]] {
                f(x, buf);
                for i in 0..n {
                    k[i] += WGK[j] * buf[i];
                    if j % 2 == 1 {
                        g[i] += WG[j / 2] * buf[i];
                    }
                }
            }
        }
        let err = (0..n).map(|i| ((k[i] - g[i]) * h).abs()).collect();
        (k.iter().map(|v| v * h).collect(), err)
    };
    debug_assert!(
        pieces.iter().all(|p| p.0.is_finite() && p.1.is_finite()),
        "non-finite quadrature piece in {pieces:?}"
    );
    let max_pieces = 2000 + pieces.len();
    let mut pieces: Vec<(f64, f64, Vec<f64>, Vec<f64>)> = pieces
        .iter()
        .filter(|&&(a, b)| b > a)
        .map(|&(a, b)| {
            let (v, e) = rule(a, b, &mut buf);
            (a, b, v, e)
        })
        .collect();
    if pieces.is_empty() {
        return total;
    }
    loop {
        for t in total.iter_mut() {
            *t = 0.0;
        }
        for p in &pieces {
            for i in 0..n {
                total[i] += p.2[i];
            }
        }
        let score = |e: &Vec<f64>| {
            (0..n)
                .map(|i| e[i] / abs_tol.max(rel_tol * total[i].abs()).max(f64::MIN_POSITIVE))
                .fold(0.0, f64::max)
        };
        let worst: f64 = (0..n)
            .map(|i| {
                pieces.iter().map(|p| p.3[i]).sum::<f64>()
                    / abs_tol.max(rel_tol * total[i].abs()).max(f64::MIN_POSITIVE)
            })
            .fold(0.0, f64::max);
        if worst <= 1.0 || pieces.len() >= max_pieces {
            return total;
        }
        let (k, _) = pieces
            .iter()
            .enumerate()
            .map(|(k, p)| (k, score(&p.3)))
            .max_by(|x, y| x.1.total_cmp(&y.1))
            .expect("at least one piece");
        let (pa, pb, _, _) = pieces.swap_remove(k);
        let m = 0.5 * (pa + pb);
        let (v1, e1) = rule(pa, m, &mut buf);
        let (v2, e2) = rule(m, pb, &mut buf);
        pieces.push((pa, m, v1, e1));
        pieces.push((m, pb, v2, e2));
    }
}

/// Gauss-Legendre nodes and weights of order `n` on [-1, 1].
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        // Initial guess (Tricomi), then Newton on P_n.
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, 0.0);
            for j in 0..n {
                let p2 = p1;
                p1 = p0;
                p0 = ((2 * j + 1) as f64 * z * p1 - j as f64 * p2) / (j + 1) as f64;
            }
            dp = n as f64 * (z * p0 - p1) / (z * z - 1.0);
            let dz = p0 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    (x, w)
}

/// A cached Gauss-Legendre rule of order 24, for smooth integrands in the reference integrator.
pub fn gauss_legendre_24() -> &'static (Vec<f64>, Vec<f64>) {
    static RULE: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    RULE.get_or_init(|| gauss_legendre(24))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kronrod_and_gauss_are_exact_for_polynomials() {
        // G7 is exact to degree 13, K15 to degree 22: x^12 over [0, 2] is 2^13/13.
        let mut f = |x: f64| x.powi(12);
        let (k, err) = gauss_kronrod_15(&mut f, 0.0, 2.0);
        let want = 2f64.powi(13) / 13.0;
        assert!((k - want).abs() < 1e-12 * want, "{k} {want}");
        assert!(err < 1e-10 * want, "{err}");
        let mut g = |x: f64| x.powi(22);
        let (k, _) = gauss_kronrod_15(&mut g, -1.0, 1.0);
        assert!((k - 2.0 / 23.0).abs() < 1e-13);
    }

    #[test]
    fn generated_rules_match_the_tabulated_seven_point_rule() {
        let (x, w) = gauss_legendre(7);
        let (x7, w7) = gauss_legendre_7();
        for i in 0..7 {
            assert!((x[i] - x7[i]).abs() < 1e-14 && (w[i] - w7[i]).abs() < 1e-14);
        }
        let (x, w) = gauss_legendre(24);
        let s: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(46)).sum();
        assert!((s - 2.0 / 47.0).abs() < 1e-13, "{s}");
    }

    #[test]
    fn vector_quadrature_matches_scalar() {
        let v = integrate_many(
            |x, out| {
                out[0] = x.exp();
                out[1] = 1.0 / (1e-3 + x * x);
            },
            2,
            0.0,
            1.0,
            1e-10,
            0.0,
        );
        assert!((v[0] - (1f64.exp() - 1.0)).abs() < 1e-12);
        let want = (1.0 / 1e-3f64.sqrt()).atan() / 1e-3f64.sqrt();
        assert!((v[1] - want).abs() < 1e-8 * want, "{} {want}", v[1]);
    }

    #[test]
    fn adaptive_handles_a_peaked_integrand() {
        // ∫_0^1 1/(1e-4 + x²) = atan(1/1e-2)/1e-2.
        let v = integrate(|x| 1.0 / (1e-4 + x * x), 0.0, 1.0, 1e-10, 0.0);
        let want = (1.0f64 / 1e-2).atan() / 1e-2;
        assert!((v - want).abs() < 1e-8 * want, "{v} {want}");
    }
}
