//! Tests of the atmosphere: optical depth against quadrature, inversion round trips, and
//! property tests over random geometry.

use super::*;
use crate::atmosphere::chapman::tests::acceptance_rays;
use crate::math::DVec3;
use crate::math::quadrature::integrate;
use proptest::prelude::*;

const R: f64 = 6_371_000.0;

/// Air (8.5 km) and aerosol (1.2 km) layers, plus ozone in a tent, 100 km top.
pub(crate) fn earthlike(top: f64) -> Atmosphere {
    Atmosphere {
        planet_radius: R,
        top_radius: R + top,
        constituents: vec![
            Constituent {
                name: "air".into(),
                profile: DensityProfile::exponential(8_500.0),
                scattering: Some(SpectralCoefficient::Rayleigh {
                    number_density_m3: coefficient::STANDARD_AIR_NUMBER_DENSITY,
                }),
                absorption: None,
                phase: PhaseFunction::Rayleigh,
                emission: None,
            },
            Constituent {
                name: "aerosol".into(),
                profile: DensityProfile::exponential(1_200.0),
                scattering: Some(SpectralCoefficient::Angstrom {
                    coefficient_per_m: 2e-5,
                    reference_nm: 550.0,
                    exponent: 0.0,
                }),
                absorption: Some(SpectralCoefficient::Angstrom {
                    coefficient_per_m: 2.2e-6,
                    reference_nm: 550.0,
                    exponent: 0.0,
                }),
                phase: PhaseFunction::CornetteShanks { g: 0.76 },
                emission: None,
            },
            Constituent {
                name: "ozone".into(),
                profile: DensityProfile::Tent {
                    bottom_altitude_m: 10_000.0,
                    peak_altitude_m: 25_000.0,
                    top_altitude_m: 40_000.0,
                },
                scattering: None,
                absorption: Some(SpectralCoefficient::Ozone {
                    number_density_m3: 5.374e18,
                }),
                phase: PhaseFunction::Isotropic,
                emission: None,
            },
        ],
        column_table: Default::default(),
    }
}

/// Reference optical depth by adaptive quadrature of σ_t along the ray.
fn reference_tau(atm: &Atmosphere, r0: f64, mu0: f64, len: f64, w: &[f64; MAX_CONSTITUENTS]) -> f64 {
    let f = |t: f64| {
        let (r, _) = radius_mu(r0, mu0, t);
        let d = atm.densities(r);
        (0..atm.constituents.len()).map(|i| w[i] * d[i]).sum::<f64>()
    };
    // Split into many pieces so the tent's kinks and the periapsis are resolved.
    let n = 64;
    (0..n)
        .map(|i| {
            integrate(
                f,
                len * i as f64 / n as f64,
                len * (i + 1) as f64 / n as f64,
                1e-12,
                0.0,
            )
        })
        .sum()
}

fn hero_weights(atm: &Atmosphere, lambda: f64) -> [f64; MAX_CONSTITUENTS] {
    let k = atm.coefficients(&SampledWavelengths::monochromatic(lambda));
    std::array::from_fn(|i| k.sigma_t[i][0])
}

#[test]
fn optical_depth_matches_quadrature_on_acceptance_rays() {
    let atm = earthlike(100_000.0);
    let wl = SampledWavelengths::sample_visible(0.37);
    let k = atm.coefficients(&wl);
    for (name, r0, mu0, len) in acceptance_rays(100_000.0) {
        let ray = Ray::new(DVec3::new(0.0, 0.0, r0), DVec3::new((1.0 - mu0 * mu0).sqrt(), 0.0, mu0));
        let tau = atm.optical_depth(&ray, 0.0, len, &k);
        for j in 0..4 {
            let w: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|i| k.sigma_t[i][j]);
            let want = reference_tau(&atm, r0, mu0, len, &w);
            let err = (tau[j] - want).abs();
            assert!(
                err < 1e-5 * want || err < 1e-9,
                "{name}, λ = {:.1}: τ = {} vs {want} (rel {:.1e})",
                wl.lambda[j],
                tau[j],
                err / want
            );
        }
    }
}

#[test]
fn inversion_round_trips_from_1e_minus_8_to_50() {
    let atm = earthlike(100_000.0);
    // Hero weights scaled up so that horizontal rays reach τ = 50.
    for scale in [1.0, 300.0] {
        let w = hero_weights(&atm, 440.0).map(|v| v * scale);
        for (name, r0, mu0, len) in acceptance_rays(100_000.0) {
            let total: f64 = atm.columns_r_mu(r0, mu0, len).iter().zip(&w).map(|(c, w)| c * w).sum();
            for e in 0..=20 {
                let target = 1e-8 * (50.0f64 / 1e-8).powf(e as f64 / 20.0);
                match atm.invert_r_mu(r0, mu0, len, target, &w) {
                    Some(s) => {
                        assert!(
                            target <= total,
                            "{name}: inverted τ {target} beyond the segment's {total}"
                        );
                        assert!((0.0..=len).contains(&s));
                        let back: f64 = atm.columns_r_mu(r0, mu0, s).iter().zip(&w).map(|(c, w)| c * w).sum();
                        assert!(
                            (back - target).abs() <= 1e-9 * target,
                            "{name}: τ(t(τ)) = {back} for τ = {target}"
                        );
                    }
                    None => assert!(target > total, "{name}: inversion of {target} failed within {total}"),
                }
            }
            // A depth beyond the segment's fails cleanly.
            assert_eq!(atm.invert_r_mu(r0, mu0, len, total * 1.001 + 1e-12, &w), None, "{name}");
        }
    }
}

#[test]
fn interval_clips_to_ground_and_top() {
    let atm = earthlike(100_000.0);
    let up = Ray::new(DVec3::new(0.0, 0.0, R + 10.0), DVec3::Z);
    let iv = interval(&atm, &up).unwrap();
    assert!((iv.t0 - 0.0).abs() < 1e-9 && (iv.t1 - 99_990.0).abs() < 1e-6 && !iv.hits_ground);
    let down = Ray::new(DVec3::new(0.0, 0.0, R + 10.0), -DVec3::Z);
    let iv = interval(&atm, &down).unwrap();
    assert!((iv.t1 - 10.0).abs() < 1e-6 && iv.hits_ground);
    let space = Ray::new(DVec3::new(0.0, 0.0, R + 400_000.0), -DVec3::Z);
    let iv = interval(&atm, &space).unwrap();
    assert!((iv.t0 - 300_000.0).abs() < 1e-6 && (iv.t1 - 400_000.0).abs() < 1e-6 && iv.hits_ground);
    let away = Ray::new(DVec3::new(0.0, 0.0, R + 400_000.0), DVec3::Z);
    assert!(interval(&atm, &away).is_none());
}

fn random_ray() -> impl Strategy<Value = (f64, DVec3)> {
    (0.0f64..3_000_000.0, -1.0f64..1.0, 0.0f64..std::f64::consts::TAU).prop_map(|(h, mu, phi)| {
        let s = (1.0 - mu * mu).sqrt();
        (R + h, DVec3::new(s * phi.cos(), s * phi.sin(), mu))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn optical_depth_is_finite_nonnegative_and_additive((r0, dir) in random_ray(), split in 0.0f64..1.0, u in 0.0f64..1.0) {
        let atm = earthlike(3_000_000.0);
        let ray = Ray::new(DVec3::new(0.0, 0.0, r0), dir);
        let k = atm.coefficients(&SampledWavelengths::sample_visible(u));
        if let Some(iv) = interval(&atm, &ray) {
            let tm = iv.t0 + split * (iv.t1 - iv.t0);
            let whole = atm.optical_depth(&ray, iv.t0, iv.t1, &k);
            let a = atm.optical_depth(&ray, iv.t0, tm, &k);
            let b = atm.optical_depth(&ray, tm, iv.t1, &k);
            for j in 0..4 {
                prop_assert!(whole[j].is_finite() && whole[j] >= 0.0 && a[j] >= 0.0 && b[j] >= 0.0);
                let sum = a[j] + b[j];
                prop_assert!((sum - whole[j]).abs() <= 1e-5 * whole[j] + 1e-12, "{} + {} vs {}", a[j], b[j], whole[j]);
            }
            // Inversion of half the segment's hero depth lands inside it and round-trips.
            let w: [f64; MAX_CONSTITUENTS] = std::array::from_fn(|i| k.sigma_t[i][0]);
            let target = 0.5 * whole[0];
            if target > 0.0 {
                let t = atm.invert(&ray, iv.t0, iv.t1, target, &w).unwrap();
                prop_assert!(t >= iv.t0 && t <= iv.t1 && t.is_finite());
                let back = atm.optical_depth(&ray, iv.t0, t, &k)[0];
                prop_assert!((back - target).abs() <= 1e-9 * target, "{back} vs {target}");
            }
        }
    }
}

/// The interval of `ray` in a world of this atmosphere over a spherical ground at its datum.
fn interval(atm: &Atmosphere, ray: &Ray) -> Option<AtmosphereInterval> {
    use crate::ground::{Ground, SphereGround};
    use crate::light::{Irradiance, Light, Star};
    let ground = Ground::Sphere(SphereGround {
        radius: atm.planet_radius,
        lowest_elevation: 0.0,
        albedo: 0.0,
    });
    let light = Light::DistantDisk(Star::new(0.0, 0.0, 0.01, Irradiance::Unit));
    crate::world::World::new(atm.clone(), ground, vec![light])
        .unwrap()
        .interval(ray)
}
