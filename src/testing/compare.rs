//! Two independent estimates of one quantity compared by Welch's test:
//! `t = (a − b) / √(σa² + σb²)`, with `|t| < 4` for agreement, and a power bound so that a
//! comparison too noisy to see a bias cannot pass.

use crate::probe::ProbeResult;

/// How much of a statistical validation's full run a test tier does. The fast tier (the
/// README's test command) takes `1/divisor` of the paths under bounds `√divisor` times as wide
/// (4σ grows by as much), so a comparison keeps its power relative to its noise; the slow tier
/// (`#[ignore = "slow: …"]`, run by `.ci/run`) takes all of them under the full bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Power {
    /// The share of the full run's paths taken is `1/divisor` (≥ 1).
    pub divisor: u64,
}

/// The fast tier: a quarter of the paths, bounds twice as wide.
pub const FAST: Power = Power { divisor: 4 };
/// The slow tier: the full run.
pub const FULL: Power = Power { divisor: 1 };

impl Power {
    /// The paths of a run of `n` at full power (at least 1).
    pub fn paths(self, n: u64) -> u64 {
        (n / self.divisor).max(1)
    }

    /// A bound `most` at full power (on 4σ relative to the value), widened by `√divisor`.
    pub fn bound(self, most: f64) -> f64 {
        most * (self.divisor as f64).sqrt()
    }
}

/// Welch's t of two independent estimates: `(a − b) / √(σa² + σb²)`.
pub fn welch(a: &ProbeResult, b: &ProbeResult) -> f64 {
    (a.radiance - b.radiance) / (a.stderr.powi(2) + b.stderr.powi(2)).sqrt()
}

/// A technique's estimate `g` (named `name`) against a reference estimate `base` (named
/// `base_name`) on the line `line`: printed, and a failure's message where Welch's |t| ≥ 4 or
/// 4σ of the difference is more than `most` of the reference's value (or that is not positive).
pub fn against(
    line: &str,
    name: &str,
    g: &ProbeResult,
    base_name: &str,
    base: &ProbeResult,
    most: f64,
) -> Option<String> {
    against_values(
        line,
        name,
        (g.radiance, g.stderr),
        base_name,
        (base.radiance, base.stderr),
        most,
    )
}

/// [`against`] for two (mean, standard error) pairs.
pub fn against_values(
    line: &str,
    name: &str,
    (g, sg): (f64, f64),
    base_name: &str,
    (b, sb): (f64, f64),
    most: f64,
) -> Option<String> {
    let t = (g - b) / (sg * sg + sb * sb).sqrt();
    let resolution = 4.0 * (sg * sg + sb * sb).sqrt() / b;
    let msg = format!(
        "{line}: {name} {g:.4e} ± {sg:.1e}, {base_name} {b:.4e} ± {sb:.1e} (t = {t:.2}, 4σ {:.1} %)",
        100.0 * resolution
    );
    println!("{msg}");
    (t.abs() >= 4.0 || !(b > 0.0 && resolution <= most)).then_some(msg)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Testing the test: equal means agree, a bias of 5σ of the difference fails, and so does
    /// a comparison whose 4σ is above the bound asked for (it could not have seen a bias).
    #[test]
    fn power_scales_paths_and_bounds_together() {
        assert_eq!((FULL.paths(400_000), FULL.bound(0.03)), (400_000, 0.03));
        assert_eq!((FAST.paths(400_000), FAST.bound(0.03)), (100_000, 0.06));
        assert_eq!(FAST.paths(3), 1);
    }

    #[test]
    fn against_fails_on_a_bias_and_on_too_little_power() {
        let base = (1.0, 0.003);
        assert_eq!(against_values("l", "a", (1.001, 0.003), "b", base, 0.03), None);
        let s = (2.0f64 * 0.003 * 0.003).sqrt();
        assert!(against_values("l", "a", (1.0 + 5.0 * s, 0.003), "b", base, 0.03).is_some());
        assert!(against_values("l", "a", (1.0, 0.01), "b", (1.0, 0.01), 0.03).is_some());
        assert!(against_values("l", "a", (0.0, 0.0), "b", (0.0, 0.0), 0.03).is_some());
    }
}
