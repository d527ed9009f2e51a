//! The direction mixture at a medium vertex of the path tracer: the phase function, the star
//! lobe and the radiance guide, drawn by one-sample MIS and weighted by the mixture's density.

use super::StarLobe;
use crate::atmosphere::{Atmosphere, Coefficients, Columns, MAX_CONSTITUENTS};
use crate::guide::RadianceGuide;
use crate::math::DVec3;
use crate::phase::PhaseFunction;
use crate::sampling::discrete::sample_discrete;
use crate::spectral::SampledSpectrum;
use crate::world::World;

impl StarLobe {
    /// The lobe's density (sr⁻¹) at direction `dir`: `Σ_l P_l p_HG(g; s_l·dir)` over the lights'
    /// centre directions `s_l`. Independent of wavelength and of the path.
    #[inline]
    pub fn pdf(&self, world: &World, dir: DVec3) -> f64 {
        let hg = PhaseFunction::HenyeyGreenstein { g: self.g };
        let mut p = 0.0;
        for (li, light) in world.lights().iter().enumerate() {
            p += world.light_pmf(li) * hg.eval_at(light.direction().dot(dir).clamp(-1.0, 1.0), 0.0);
        }
        p
    }
}

/// The direction mixture at a medium vertex: the phase function, with optionally the star
/// lobe (share α_s) and the radiance guide (share α_g),
/// `q(ω) = (1 − α_s − α_g)·p_phase,mix(ω_in·ω) + α_s·p_lobe(ω) + α_g·p_guide(x, ω)`.
/// Without either it is the phase function itself.
#[derive(Clone, Copy)]
pub struct DirectionMixture<'a> {
    pub lobe: Option<StarLobe>,
    /// The guide and its share `α_g` (where the phase functions are peaked; see `broad`).
    pub guide: Option<(&'a RadianceGuide, f64)>,
    /// With the guide: its share where the phase functions are broad.
    pub broad: Option<BroadAir>,
}

/// The guide's share of a medium vertex's direction mixture where the air scatters broadly
/// ([`super::Guided::fraction_broad`]): `α_g(x) = α_g + (α_b − α_g)·s(x)`, with `s(x)` the share
/// of the scattering at `x` (lanes' mean) weighted by `1 − |⟨μ⟩|` of each constituent's phase
/// function — 1 in air that scatters by Rayleigh alone, about a quarter in aerosols with
/// `⟨μ⟩ ≈ 0.75`. A broad phase function knows little of where the light comes from, and the
/// guide's share can be large; a forward peak is where the phase function's own share pays.
/// The share depends on `x` only, so it is the same for every wavelength as hero.
#[derive(Clone, Copy, Debug)]
pub struct BroadAir {
    /// `α_b`.
    pub fraction: f64,
    /// Per constituent: the lanes' mean scattering cross-section, and it times `1 − |⟨μ⟩|`.
    sigma_s: [f64; MAX_CONSTITUENTS],
    broad: [f64; MAX_CONSTITUENTS],
    count: usize,
}

impl BroadAir {
    pub fn new(atm: &Atmosphere, k: &Coefficients, fraction: f64) -> BroadAir {
        let sigma_s: [f64; MAX_CONSTITUENTS] =
            std::array::from_fn(|c| if c < k.count { k.sigma_s[c].mean() } else { 0.0 });
        let broad = std::array::from_fn(|c| {
            if c < k.count {
                sigma_s[c] * (1.0 - atm.constituents[c].phase.mean_cosine().abs())
            } else {
                0.0
            }
        });
        BroadAir {
            fraction,
            sigma_s,
            broad,
            count: k.count,
        }
    }

    /// The guide's share at a point with the densities `d` (asked for only when they matter),
    /// given its share `a_g` in peaked air (0 stays 0: no guided directions anywhere).
    #[inline]
    fn share(&self, d: impl FnOnce() -> Columns, a_g: f64) -> f64 {
        if a_g <= 0.0 || self.fraction == a_g {
            return a_g;
        }
        let d = d();
        let (mut all, mut broad) = (0.0, 0.0);
        for c in 0..self.count {
            all += self.sigma_s[c] * d[c];
            broad += self.broad[c] * d[c];
        }
        let s = if all > 0.0 { (broad / all).clamp(0.0, 1.0) } else { 0.0 };
        a_g + (self.fraction - a_g) * s
    }
}

impl DirectionMixture<'_> {
    /// `(α_s, α_g)` at a vertex with the constituents' densities `d` (called only where the
    /// guide's share depends on them), 0 for an absent part; a vertex's [`Self::sample`] and
    /// [`Self::density`] take them, computed once.
    #[inline]
    pub fn shares(&self, d: impl FnOnce() -> Columns) -> (f64, f64) {
        let a_g = self.guide.map_or(0.0, |g| g.1);
        let a_g = match self.broad {
            Some(b) if self.guide.is_some() => b.share(d, a_g),
            _ => a_g,
        };
        (self.lobe.map_or(0.0, |l| l.fraction), a_g)
    }

    /// The mixture's density at `x` towards `dir` per wavelength, with the shares at `x`
    /// ([`Self::shares`]), from the phase density `p_phase` there: `p_phase` itself without lobe and guide, else `q_k`, 0 where the mixture
    /// does not scatter (a path with that hero would have stopped).
    #[inline]
    pub fn density(
        &self,
        world: &World,
        x: DVec3,
        dir: DVec3,
        (a_s, a_g): (f64, f64),
        p_phase: SampledSpectrum,
        sigma_s: SampledSpectrum,
    ) -> SampledSpectrum {
        if self.lobe.is_none() && self.guide.is_none() {
            return p_phase;
        }
        let mut rest = 0.0;
        if let Some(l) = self.lobe {
            rest += a_s * l.pdf(world, dir);
        }
        if let Some((table, _)) = self.guide {
            rest += a_g * table.pdf(world, x, dir);
        }
        let a_p = 1.0 - a_s - a_g;
        SampledSpectrum::from_fn(|k| if sigma_s[k] > 0.0 { a_p * p_phase[k] + rest } else { 0.0 })
    }

    /// Draws a direction at `x` after travel direction `dir_in`, with the shares at `x`
    /// ([`Self::shares`]): with probability `α_s` the
    /// lobe (a light by its pmf, then Henyey-Greenstein about its centre), with `α_g` the
    /// guide, else a constituent in proportion to its hero scattering `w` (`total` = Σ w) and
    /// its phase function. Returns the direction and its scattering cosine `dir_in·dir`. Without
    /// lobe and guide (or with zero shares) the phase function is drawn from `u` directly.
    #[allow(clippy::too_many_arguments)]
    pub fn sample(
        &self,
        world: &World,
        x: DVec3,
        dir_in: DVec3,
        (a_s, a_g): (f64, f64),
        w: &[f64],
        total: f64,
        lambda_nm: f64,
        u: [f64; 2],
    ) -> (DVec3, f64) {
        let phase = |u0: f64| {
            let (chosen, u0) = sample_discrete(w, total, u0);
            let smp = world.atmosphere.constituents[chosen]
                .phase
                .sample(dir_in, [u0, u[1]], lambda_nm);
            (smp.dir, smp.mu)
        };
        if self.lobe.is_none() && self.guide.is_none() {
            return phase(u[0]);
        }
        if u[0] < a_s {
            let l = self.lobe.expect("α_s > 0 only with a lobe");
            let (li, _, u0) = world.select_light((u[0] / a_s).min(1.0 - f64::EPSILON));
            let s = world.lights()[li].direction();
            let smp = PhaseFunction::HenyeyGreenstein { g: l.g }.sample(s, [u0, u[1]], lambda_nm);
            return (smp.dir, dir_in.dot(smp.dir).clamp(-1.0, 1.0));
        }
        if let Some((table, _)) = self.guide
            && u[0] < a_s + a_g
        {
            let u0 = ((u[0] - a_s) / a_g).clamp(0.0, 1.0 - f64::EPSILON);
            let dir = table.sample(world, x, [u0, u[1]]);
            return (dir, dir_in.dot(dir).clamp(-1.0, 1.0));
        }
        phase(((u[0] - a_s - a_g) / (1.0 - a_s - a_g)).clamp(0.0, 1.0 - f64::EPSILON))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrator::PathSpectra;
    use crate::integrator::tests::fig8;
    use crate::math::frame::Frame;
    use crate::sampling::Stream;
    use crate::spectral::SampledWavelengths;
    use crate::testing::{Chi2, sidak_alpha};
    use std::f64::consts::PI;

    /// The star-directed mixture sampler against its claimed density
    /// `q = (1 − α) Σ w_c p_c(ω_in·ω)/Σw + α p_HG(g; s·ω)` on the sphere, binned in `(cos θ, φ)`
    /// about the star's centre `s`, at 500 m in the full model (air and aerosols), for two
    /// `(α, g)`; the returned cosine is `ω_in·ω`. The same samples must reject the phase
    /// function alone (α = 0) as their density.
    #[test]
    fn star_directed_sampler_passes_chi_square() {
        let scene = fig8(-12.0);
        let world = &scene.world;
        let atm = &world.atmosphere;
        let ps = PathSpectra::new(world, SampledWavelengths::monochromatic(550.0));
        let d = atm.densities(world.ground.surface_radius() + 500.0);
        let w: Vec<f64> = (0..ps.k.count).map(|i| ps.k.sigma_s[i][0] * d[i]).collect();
        let total: f64 = w.iter().sum();
        assert!(w.iter().filter(|&&x| x > 0.0).count() >= 2, "{w:?}");
        let s_dir = world.lights()[0].direction();
        let frame = Frame::from_z(s_dir);
        let dir_in = DVec3::new(0.3, -0.5, 0.8).normalize();
        let density = |a: f64, g: f64, c: f64, phi: f64| {
            let st = (1.0 - c * c).max(0.0).sqrt();
            let omega = frame.to_world(DVec3::new(st * phi.cos(), st * phi.sin(), c));
            let mu = dir_in.dot(omega).clamp(-1.0, 1.0);
            let phase: f64 = (0..w.len())
                .map(|i| w[i] * atm.constituents[i].phase.eval_at(mu, 550.0))
                .sum::<f64>()
                / total;
            (1.0 - a) * phase + a * PhaseFunction::HenyeyGreenstein { g }.eval_at(c, 550.0)
        };
        let cases = [(0.3, 0.9), (0.5, 0.6)];
        let alpha = sidak_alpha(0.01, cases.len());
        let chi2 = Chi2::new([-1.0, 1.0], [-PI, PI], 41, 13);
        for (k, &(a, g)) in cases.iter().enumerate() {
            let lobe = StarLobe { fraction: a, g };
            let mut st = Stream::new(11, k as u64, 5);
            let samples: Vec<[f64; 2]> = (0..200_000)
                .map(|_| {
                    let mixture = DirectionMixture {
                        lobe: Some(lobe),
                        guide: None,
                        broad: None,
                    };
                    let x = DVec3::new(0.0, 0.0, world.ground.surface_radius() + 500.0);
                    let shares = mixture.shares(|| atm.densities(x.length()));
                    let (dir, mu) = mixture.sample(world, x, dir_in, shares, &w, total, 550.0, st.uniform2());
                    assert!((dir.length() - 1.0).abs() < 1e-12 && (mu - dir_in.dot(dir)).abs() < 1e-12);
                    let l = frame.to_local(dir);
                    [l.z.clamp(-1.0, 1.0), l.y.atan2(l.x)]
                })
                .collect();
            chi2.assert_fits(
                &samples,
                |c, phi| density(a, g, c, phi),
                alpha,
                &format!("α = {a}, g = {g}"),
            );
            assert!(chi2.p_value(&samples, |c, phi| density(0.0, g, c, phi)) < 1e-6);
        }
    }

    /// The guided mixture with the broad air's share against its density, binned in
    /// `(cos θ, φ)` about the local zenith at −12°: `(1 − a) p_phase,mix + a p_guide` with
    /// `a = 0.6 + (0.9 − 0.6)·s(x)`, `s` the scattering's share weighted by `1 − |⟨μ⟩|` — at
    /// 500 m (aerosols and air; the test asserts `s` well below 1) and at 25 km (air alone,
    /// `s ≈ 1`). The integrator's density (`DirectionMixture::density`) must be this one, and the
    /// samples at 25 km must reject the mixture at the peaked air's share 0.6.
    #[test]
    fn guided_mixture_with_the_broad_share_passes_chi_square() {
        use crate::guide::{GuideResolution, RadianceGuide};
        let scene = fig8(-12.0);
        let world = &scene.world;
        let atm = &world.atmosphere;
        let res = GuideResolution {
            altitudes: 10,
            star_angles: 24,
            cosines: 16,
            azimuths: 8,
        };
        let guide = RadianceGuide::build(world, [550.0; 4], res);
        let ps = PathSpectra::new(world, SampledWavelengths::monochromatic(550.0));
        let dir_in = DVec3::new(0.3, -0.5, 0.8).normalize();
        let places = [(500.0, 0.2, 0.8), (25_000.0, 0.97, 1.0)];
        let alpha = sidak_alpha(0.01, places.len());
        let chi2 = Chi2::new([-1.0, 1.0], [-PI, PI], 31, 15);
        for (k, &(h, s_min, s_max)) in places.iter().enumerate() {
            let x = DVec3::new(0.0, 0.0, world.ground.surface_radius() + h);
            let d = atm.densities(x.length());
            let w: Vec<f64> = (0..ps.k.count).map(|i| ps.k.sigma_s[i][0] * d[i]).collect();
            let total: f64 = w.iter().sum();
            let broad: f64 = (0..w.len())
                .map(|i| w[i] * (1.0 - atm.constituents[i].phase.mean_cosine().abs()))
                .sum::<f64>()
                / total;
            assert!((s_min..=s_max).contains(&broad), "broad share {broad} at {h} m");
            let a = 0.6 + 0.3 * broad;
            let frame = Frame::from_z(x.normalize());
            let dir_at = |c: f64, phi: f64| {
                let st = (1.0 - c * c).max(0.0).sqrt();
                frame.to_world(DVec3::new(st * phi.cos(), st * phi.sin(), c))
            };
            let phase = |omega: DVec3| {
                let mu = dir_in.dot(omega).clamp(-1.0, 1.0);
                (0..w.len())
                    .map(|i| w[i] * atm.constituents[i].phase.eval_at(mu, 550.0))
                    .sum::<f64>()
                    / total
            };
            let density = |a: f64, c: f64, phi: f64| {
                let omega = dir_at(c, phi);
                (1.0 - a) * phase(omega) + a * guide.pdf(world, x, omega)
            };
            let mixture = DirectionMixture {
                lobe: None,
                guide: Some((&guide, 0.6)),
                broad: Some(BroadAir::new(atm, &ps.k, 0.9)),
            };
            for (c, phi) in [(0.9, 0.3), (0.05, -2.0), (-0.4, 1.2)] {
                let omega = dir_at(c, phi);
                let sigma_s = SampledSpectrum::splat(total);
                let shares = mixture.shares(|| d);
                let q = mixture.density(world, x, omega, shares, SampledSpectrum::splat(phase(omega)), sigma_s)[0];
                assert!((q / density(a, c, phi) - 1.0).abs() < 1e-9, "{q} at {h} m");
            }
            let mut st = Stream::new(13, k as u64, 7);
            let samples: Vec<[f64; 2]> = (0..200_000)
                .map(|_| {
                    let (dir, _) =
                        mixture.sample(world, x, dir_in, mixture.shares(|| d), &w, total, 550.0, st.uniform2());
                    let l = frame.to_local(dir);
                    [l.z.clamp(-1.0, 1.0), l.y.atan2(l.x)]
                })
                .collect();
            chi2.assert_fits(&samples, |c, phi| density(a, c, phi), alpha, &format!("{h} m"));
            if h > 10_000.0 {
                assert!(chi2.p_value(&samples, |c, phi| density(0.6, c, phi)) < 1e-6);
            }
        }
    }
}
