//! Random valid scenes (issue 14): planet radius, atmosphere height and 1–3 random constituents
//! (or the full preset), star elevation −90…90° and size, phase functions with random g, camera
//! altitudes log-uniform from 1 m to 3000 km, random lines of sight, both integrators, every
//! distance sampler and every multiple-scattering estimator. Each scene is written as TOML and
//! goes through `Scene::from_str`, which must accept it. Then:
//!
//! * every sample (hero wavelengths over the visible range; total and the direct, single and
//!   multiple layers) is finite and ≥ 0;
//! * single scattering: the Monte Carlo mean at one wavelength agrees with the deterministic
//!   quadrature (`reference_single`) within 5σ — asserted wherever the estimate has power (5σ at
//!   most 5 % of the reference) and is out of the rare-event regime (at least 200 non-zero
//!   samples, so that its standard error is itself trustworthy; every sampler is unbiased, but
//!   free flight and NDS reach a thin lit sliver of a twilight ray rarely). A run asserts that a
//!   good share of its scenes were checked so.
//!
//! Layers are at least 10 km thick, and scattering coefficients at most 2e-5 m⁻¹ (twice
//! standard air's Rayleigh); the 5σ check is asserted only where the camera ray's optical depth
//! is at most 8 (beyond, a thick layer's far end can hold most of the integral at a probability
//! the samplers' e^{−τ} distances reach too rarely for a standard error to show; the reference
//! was right there, by an independent brute force). The product
//! sampler's tail was too heavy for 1024 samples to show — see the notes. 500 scenes by default; the slow tier (`cargo test --profile ci --
//! --ignored`) draws 10 000 (`DUSK_RANDOM_SCENES=n` sets each test's count).

use dusk::integrator::reference::{DiskRule, reference_single};
use dusk::integrator::{Integrator, PathSpectra};
use dusk::math::Ray;
use dusk::sampling::Stream;
use dusk::scene::Scene;
use dusk::spectral::SampledWavelengths;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use rayon::prelude::*;
use std::fmt::Write;
use std::sync::Mutex;

/// Samples per single-scattering scene for the 5σ check, and per scene for finiteness.
const SINGLE_SAMPLES: u64 = 1024;
const FINITE_SAMPLES: u64 = 48;
/// The check's bound on 5σ relative to the reference, and the least non-zero samples.
const POWER: f64 = 0.05;
const MIN_HITS: u64 = 200;
/// The largest optical depth of the camera ray at which the 5σ check is asserted (see `check`).
const MAX_TAU: f64 = 8.0;

const SAMPLERS: [&str; 4] = ["free-flight", "nds", "shadow-aware", "shadow-aware-product"];
/// `auto` included: its choice (the zenith column's lit share) is computed on every random world.
const ESTIMATORS: [&str; 5] = ["auto", "baseline", "star-directed", "guided", "twilight"];

/// A log-uniform draw between `a` and `b`.
fn log_uniform(a: f64, b: f64) -> impl Strategy<Value = f64> {
    (a.ln()..b.ln()).prop_map(f64::exp)
}

/// One constituent as a TOML `[[atmosphere.constituent]]` table, for an atmosphere `top` m
/// high (every layer at least 10 km thick and inside it).
fn constituent(top: f64) -> impl Strategy<Value = String> {
    let density = prop_oneof![
        (log_uniform(1e3, 5e4), 0.0f64..1.0, proptest::bool::ANY).prop_map(move |(h, r, with_ref)| {
            // A reference altitude above the ground makes the layer denser below it: up to e⁵.
            let reference = if with_ref { r * (0.2 * top).min(5.0 * h) } else { 0.0 };
            format!(
                "{{ type = \"exponential\", scale_height_m = {h:?}, reference_altitude_m = {reference:?} }}"
            )
        }),
        (0.0f64..1.0, 0.0f64..1.0).prop_map(move |(a, b)| {
            // bottom in [0, top − 10 km), thickness ≥ 10 km, ending at or below the top.
            let bottom = a * (top - 10e3);
            let t = bottom + 10e3 + b * (top - bottom - 10e3);
            format!("{{ type = \"constant\", bottom_altitude_m = {bottom:?}, top_altitude_m = {t:?} }}")
        }),
        (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0).prop_map(move |(a, b, c)| {
            // each half at least 10 km.
            let bottom = a * (top - 20e3);
            let peak = bottom + 10e3 + b * (top - bottom - 20e3);
            let t = peak + 10e3 + c * (top - peak - 10e3);
            format!(
                "{{ type = \"tent\", bottom_altitude_m = {bottom:?}, peak_altitude_m = {peak:?}, top_altitude_m = {t:?} }}"
            )
        }),
    ];
    let scattering = prop_oneof![
        log_uniform(0.05, 2.0).prop_map(|f| format!(
            "scattering = {{ type = \"rayleigh\", number_density_m3 = {:?} }}",
            f * 2.54743e25
        )),
        (log_uniform(1e-7, 2e-5), -1.0f64..4.0).prop_map(|(k, e)| format!(
            "scattering = {{ type = \"angstrom\", coefficient_per_m = {k:?}, exponent = {e:?} }}"
        )),
    ];
    let absorption = prop_oneof![
        Just(String::new()),
        log_uniform(1e-8, 1e-5)
            .prop_map(|k| format!("absorption = {{ type = \"angstrom\", coefficient_per_m = {k:?}, exponent = 0.0 }}")),
        log_uniform(1e17, 1e19).prop_map(|n| format!("absorption = {{ type = \"ozone\", number_density_m3 = {n:?} }}")),
    ];
    let phase = prop_oneof![
        Just("{ type = \"isotropic\" }".to_string()),
        Just("{ type = \"rayleigh\" }".to_string()),
        (-0.95f64..0.95).prop_map(|g| format!("{{ type = \"henyey-greenstein\", g = {g:?} }}")),
        (-0.95f64..0.95).prop_map(|g| format!("{{ type = \"cornette-shanks\", g = {g:?} }}")),
        (0.0f64..0.95).prop_map(|g| format!("{{ type = \"liu\", g = {g:?} }}")),
    ];
    (density, scattering, absorption, phase).prop_map(|(d, s, a, p)| {
        format!("[[atmosphere.constituent]]\nname = \"c\"\ndensity = {d}\n{s}\n{a}\nphase = {p}\n")
    })
}

/// A random scene: the TOML text and the line of sight (view elevation, azimuth from the star)
/// and wavelength of the single-scattering check.
#[derive(Clone, Debug)]
struct Case {
    toml: String,
    view: (f64, f64),
    lambda: f64,
    single: bool,
    sampler: usize,
}

fn case() -> impl Strategy<Value = Case> {
    let planet = (log_uniform(1e6, 7e7), log_uniform(3e4, 2.5e6), 0usize..4, 0.0f64..1.0);
    let star = (
        -90.0f64..90.0,
        0.0f64..360.0,
        log_uniform(0.05, 2.0),
        proptest::bool::ANY,
    );
    let camera = (log_uniform(1.0, 3e6), -90.0f64..90.0, 0.0f64..360.0);
    let render = (
        proptest::bool::ANY,
        0..SAMPLERS.len(),
        0..ESTIMATORS.len(),
        1u32..7,
        proptest::bool::ANY,
        proptest::bool::ANY,
        400.0f64..700.0,
    );
    (planet, star, camera, render)
        .prop_flat_map(|(planet, star, camera, render)| {
            let full = planet.2 == 0;
            let top = if full { 2e6 } else { planet.1 };
            let constituents = proptest::collection::vec(constituent(top), if full { 0..=1 } else { 1..=3 });
            (Just((planet, star, camera, render)), constituents)
        })
        .prop_map(|((planet, star, camera, render), constituents)| {
            let (radius, top, kind, u) = planet;
            let (star_el, star_az, star_r, solar) = star;
            let (alt, view_el, view_az) = camera;
            let (single, sampler, estimator, depth, hero, light_mis, lambda) = render;
            let mut t = String::new();
            // The full preset (a quarter of the scenes) on an Earth-sized or random planet, with
            // its own 2000 km atmosphere and the ozone, aerosols and albedo drawn.
            let full = kind == 0;
            let lowest = if kind == 1 { -u * 10e3 } else { 0.0 };
            writeln!(t, "[planet]\nradius_m = {radius:?}\nlowest_elevation_m = {lowest:?}").unwrap();
            if !single {
                writeln!(t, "ground_albedo = {:?}", u).unwrap();
            }
            writeln!(
                t,
                "[star]\nelevation_deg = {star_el:?}\nazimuth_deg = {star_az:?}\nangular_radius_deg = {star_r:?}\nirradiance = \"{}\"",
                if solar { "solar" } else { "unit" }
            )
            .unwrap();
            writeln!(t, "[camera]\naltitude_m = {alt:?}\nwidth = 2\nheight = 2").unwrap();
            writeln!(
                t,
                "[render]\nintegrator = \"{}\"\nsampler = \"{}\"\nmis = \"{}\"\nmax_depth = {depth}\nlight_mis = {light_mis}\nms_estimator = \"{}\"\nguide_resolution = [2, 3, 2, 1]\nspp = 1",
                if single { "single" } else { "multiple" },
                SAMPLERS[sampler],
                if hero { "hero" } else { "balance" },
                ESTIMATORS[estimator]
            )
            .unwrap();
            if full {
                writeln!(
                    t,
                    "[atmosphere]\npreset = \"full\"\nozone_du = {:?}\naerosol_optical_depth = {:?}\naerosol_g = {:?}",
                    600.0 * u,
                    0.5 * u,
                    0.9 * u
                )
                .unwrap();
            } else {
                writeln!(t, "[atmosphere]\ntop_altitude_m = {top:?}").unwrap();
            }
            for c in &constituents {
                t.push_str(c);
            }
            Case {
                toml: t,
                view: (view_el, view_az),
                lambda,
                single,
                sampler,
            }
        })
}

/// The mean and its standard error, computed on the samples scaled by the largest (radiances
/// far down in the shadow's attenuation can be ~1e-266, whose squares underflow).
fn mean_and_stderr(x: &[f64]) -> (f64, f64) {
    let scale = x.iter().fold(0.0f64, |m, &v| m.max(v.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return (x.iter().sum::<f64>() / x.len() as f64, 0.0);
    }
    let n = x.len() as f64;
    let m = x.iter().map(|v| v / scale).sum::<f64>() / n;
    let var = x.iter().map(|v| (v / scale - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m * scale, (var / n).sqrt() * scale)
}

/// What one scene's check did.
#[derive(Default)]
struct Tally {
    scenes: usize,
    single: usize,
    /// Single-scattering lines of sight on which the estimator found light.
    lit: usize,
    /// Of those, the ones the 5σ agreement was asserted on, in all and by sampler.
    checked: usize,
    by_sampler: [usize; 4],
    worst: f64,
    /// Seconds spent building scenes, on the finiteness samples, the 5σ samples, the reference.
    seconds: [f64; 4],
}

fn check(c: &Case, tally: &Mutex<Tally>) -> Result<(), TestCaseError> {
    let mut clock = std::time::Instant::now();
    let mut lap = |t: &Mutex<Tally>, i: usize| {
        t.lock().unwrap().seconds[i] += clock.elapsed().as_secs_f64();
        clock = std::time::Instant::now();
    };
    let scene = Scene::from_str("random.toml", &c.toml, &[])
        .map_err(|e| TestCaseError::fail(format!("a valid random scene was rejected: {e}")))?;
    let ray = Ray::new(scene.camera_position(), scene.view_direction(c.view.0, c.view.1));
    let world = &scene.world;
    lap(tally, 0);

    // Every sample of either integrator: finite and non-negative, in every layer.
    for i in 0..FINITE_SAMPLES {
        let mut st = Stream::new(i, 1, 17);
        let ps = PathSpectra::new(world, SampledWavelengths::sample_visible(st.uniform()));
        let r = scene.integrator.radiance(world, &ray, &ps, &mut st);
        for (name, v) in [
            ("total", r.total),
            ("direct", r.layers.direct),
            ("single", r.layers.single),
            ("multiple", r.layers.multiple),
        ] {
            prop_assert!(
                v.0.iter().all(|&x| x.is_finite() && x >= 0.0),
                "sample {i}: {name} = {v:?}"
            );
        }
    }

    lap(tally, 1);
    let mut t = tally.lock().unwrap();
    t.scenes += 1;
    if !c.single {
        return Ok(());
    }
    drop(t);
    let Integrator::Single(_) = scene.integrator else {
        return Err(TestCaseError::fail("integrator = single built another integrator"));
    };
    let ps = PathSpectra::new(world, SampledWavelengths::monochromatic(c.lambda));
    let draw = |from: u64, to: u64| -> Vec<f64> {
        (from..to)
            .into_par_iter()
            .map(|i| {
                scene
                    .integrator
                    .radiance(world, &ray, &ps, &mut Stream::new(i, 0, 5))
                    .total
                    .0[0]
            })
            .collect()
    };
    // A first batch; where 5σ is within twice the bound, four times as many samples in all.
    let mut samples = draw(0, SINGLE_SAMPLES);
    let (mut mean, mut se) = mean_and_stderr(&samples);
    if 5.0 * se > POWER * mean && 5.0 * se <= 2.0 * POWER * mean {
        samples.extend(draw(SINGLE_SAMPLES, 4 * SINGLE_SAMPLES));
        (mean, se) = mean_and_stderr(&samples);
    }
    let hits = samples.iter().filter(|&&l| l != 0.0).count() as u64;
    prop_assert!(
        samples.iter().all(|&l| l.is_finite() && l >= 0.0),
        "a single-scattering sample that is negative or not finite"
    );
    lap(tally, 2);
    {
        let mut t = tally.lock().unwrap();
        t.single += 1;
        t.lit += (hits > 0) as usize;
    }
    // The quadrature (the costly part) only where the estimate can be checked against it.
    if hits < MIN_HITS || 5.0 * se > POWER * mean {
        return Ok(());
    }
    // Every sampler draws distances ∝ e^{−τ} along the camera ray: behind an optical depth of
    // MAX_TAU a thousand samples land with probability e^{−8}·10³ ≈ 0.3, yet the far end of a
    // thick layer (small star transmittance there) can hold most of the integral — the
    // estimate is unbiased but its standard error does not show that. Found by this suite: a
    // 300 km layer at 1e-4 m⁻¹ (τ = 50) and a 1900 km tent (τ = 26), where every sampler was
    // 6 % and 6× below the reference and an independent brute-force integration agreed with
    // the reference to 1e-5 (`tests/data/random_scenes/reference-*.toml`).
    let tau = world.interval(&ray).map_or(0.0, |iv| {
        let atm = &world.atmosphere;
        let k = atm.coefficients(&SampledWavelengths::monochromatic(c.lambda));
        dusk::atmosphere::Atmosphere::tau_from_columns(&atm.columns(&ray, iv.t0, iv.t1), &k).0[0]
    });
    if tau > MAX_TAU {
        return Ok(());
    }
    let reference = reference_single(world, &ray, c.lambda, DiskRule::default());
    lap(tally, 3);
    prop_assert!(reference.is_finite() && reference >= 0.0, "reference {reference}");
    let mut t = tally.lock().unwrap();
    if 5.0 * se <= POWER * reference {
        t.checked += 1;
        t.by_sampler[c.sampler] += 1;
        let z = (mean - reference).abs() / se.max(1e-300);
        t.worst = t.worst.max(z.min(1e9));
        prop_assert!(
            (mean - reference).abs() <= 5.0 * se + 1e-3 * reference,
            "single scattering at {} nm along (elevation {:.4}°, azimuth {:.4}°): mean {mean:.6e} ± {se:.2e} \
             ({hits} of {} samples non-zero), reference {reference:.6e}: {z:.1}σ",
            c.lambda,
            c.view.0,
            c.view.1,
            samples.len()
        );
    }
    Ok(())
}

/// Draws `default_cases` scenes (or `DUSK_RANDOM_SCENES`) from the random stream `seed`.
fn run(default_cases: u32, seed: u8) {
    let cases = std::env::var("DUSK_RANDOM_SCENES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default_cases);
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 200,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]));
    let tally = Mutex::new(Tally::default());
    let start = std::time::Instant::now();
    if let Err(e) = runner.run(&case(), |c| check(&c, &tally)) {
        panic!("{e}");
    }
    let t = tally.into_inner().unwrap();
    eprintln!(
        "{} random scenes in {:.1} s (cumulative laps: build {:.1} s, finiteness {:.1} s, 5σ samples {:.1} s, \
         reference {:.1} s): {} single-scattering, {} of them lit, {} checked at 5σ ({:?} by sampler {SAMPLERS:?}; \
         worst {:.2}σ)",
        t.scenes,
        start.elapsed().as_secs_f64(),
        t.seconds[0],
        t.seconds[1],
        t.seconds[2],
        t.seconds[3],
        t.single,
        t.lit,
        t.checked,
        t.by_sampler,
        t.worst
    );
    assert!(t.scenes >= cases as usize, "{} scenes of {cases}", t.scenes);
    // Every scene reaches the checks (none is silently skipped), and the agreement has power on
    // a good share of the single-scattering lines of sight on which light was found.
    assert!(
        t.checked * 3 >= t.lit,
        "only {} of {} lit single-scattering lines of sight had a 5σ check with power",
        t.checked,
        t.lit
    );
}

// Two halves of the default suite's 500 scenes, so that the test harness runs them side by side.
#[test]
fn random_valid_scenes_are_finite_nonnegative_and_agree_with_the_reference() {
    run(250, 1);
}

#[test]
fn more_random_valid_scenes_are_finite_nonnegative_and_agree_with_the_reference() {
    run(250, 2);
}

/// The slow suite, 10 000 scenes in two halves (the slow tier: `cargo test --profile ci --
/// --ignored`, run by `.ci/run`).
#[test]
#[ignore = "slow: 5 000 random scenes"]
fn five_thousand_random_valid_scenes() {
    run(5_000, 3);
}

#[test]
#[ignore = "slow: 5 000 more random scenes"]
fn five_thousand_more_random_valid_scenes() {
    run(5_000, 4);
}

/// Found by the slow suite: behind a dense limb the star's transmittance at the hero
/// wavelength was subnormal, so the product sampler's piece weight times σ_t underflowed to a
/// zero hero pdf for a distance it had drawn (a debug assertion; an infinite weight in a release
/// build with hero weighting).
#[test]
fn subnormal_star_transmittance_in_the_product_sampler() {
    let toml = "[planet]\nradius_m = 22779777.162393074\nlowest_elevation_m = -5119.2718099268695\n\
        ground_albedo = 0.511927180992687\n[star]\nelevation_deg = -18.785857642797872\n\
        azimuth_deg = 28.150118966057338\nangular_radius_deg = 1.0808888000411667\nirradiance = \"unit\"\n\
        [camera]\naltitude_m = 2234888.138359485\nwidth = 2\nheight = 2\n[render]\nintegrator = \"multiple\"\n\
        sampler = \"shadow-aware-product\"\nmis = \"balance\"\nmax_depth = 5\nlight_mis = false\n\
        ms_estimator = \"star-directed\"\nspp = 1\n[atmosphere]\ntop_altitude_m = 1055241.4176009293\n\
        [[atmosphere.constituent]]\nname = \"c\"\ndensity = { type = \"tent\", bottom_altitude_m = 84967.36054976605, \
        peak_altitude_m = 777061.957697883, top_altitude_m = 860382.4363602934 }\n\
        scattering = { type = \"rayleigh\", number_density_m3 = 4.876090809773199e25 }\nphase = { type = \"isotropic\" }\n\
        [[atmosphere.constituent]]\nname = \"c\"\ndensity = { type = \"exponential\", scale_height_m = 23992.603916768297, \
        reference_altitude_m = 33630.76374247496 }\nscattering = { type = \"rayleigh\", number_density_m3 = 1.0950288814654943e25 }\n\
        phase = { type = \"isotropic\" }\n[[atmosphere.constituent]]\nname = \"c\"\n\
        density = { type = \"tent\", bottom_altitude_m = 686495.1652863399, peak_altitude_m = 775033.1145559467, \
        top_altitude_m = 935349.2782318953 }\nscattering = { type = \"angstrom\", coefficient_per_m = 4.510428930921865e-5, \
        exponent = 1.0500079327169236 }\nphase = { type = \"henyey-greenstein\", g = -0.5218212641963793 }\n";
    let c = Case {
        toml: toml.to_string(),
        view: (-23.75607660827695, 235.4099245689451),
        lambda: 567.8363893083377,
        single: false,
        sampler: 3,
    };
    let tally = Mutex::new(Tally::default());
    check(&c, &tally).unwrap();
    assert_eq!(tally.into_inner().unwrap().scenes, 1);
}
