//! Multiple scattering: agreement with single scattering at max depth 1, the light MIS at the
//! depth cut, and the ozone-blue twilight zenith (DISORT's plane-parallel check is in
//! `validation::disort`).

use dusk::probe::probe;
use dusk::scene::Scene;
use dusk::testing::{FAST, FULL, LINES, Power, against, against_values, welch};

/// The lines of [`LINES`] the depth-one check runs (all lit): by day, at dusk from the ground,
/// 10 km and 400 km (two through the limb), and at −12°.
const DEPTH_ONE_LINES: [usize; 8] = [1, 2, 3, 4, 6, 8, 14, 11];

/// The multiple-scattering integrator stopped after one event is the single-scattering
/// estimator, sample for sample (the baseline with `shadow-aware`, the guided estimator with
/// `shadow-aware-product`): the same random numbers give the same bits (a regression
/// check on the path tracer's first segment). Both also match the quadrature reference, to a
/// tolerance (4σ) of at most 3 % of the value.
#[test]
fn depth_one_equals_single_scattering() {
    for (i, &k) in DEPTH_ONE_LINES.iter().enumerate() {
        let (star, alt, el, az) = LINES[k];
        let base = vec![
            format!("star.elevation_deg={star}"),
            format!("camera.altitude_m={alt}"),
            "star.irradiance=unit".to_string(),
            format!("render.seed={i}"),
        ];
        let single = Scene::load(None, &base).unwrap();
        let mut m = base.clone();
        m.extend([
            "render.integrator=multiple".to_string(),
            "render.max_depth=1".to_string(),
            "render.estimator=baseline".to_string(),
        ]);
        let multiple = Scene::load(None, &m).unwrap();
        let a = probe(&single, el, az, 550.0, 200_000);
        let b = probe(&multiple, el, az, 550.0, 200_000);
        // The guided estimator stopped after one event is single scattering with
        // the product sampler, which its first segment's NEE uses.
        let mut g = base.clone();
        g.extend([
            "render.integrator=multiple".to_string(),
            "render.max_depth=1".to_string(),
            "render.estimator=guided".to_string(),
            "render.guide.resolution=[4, 6, 8, 3]".to_string(),
        ]);
        let mut p = base.clone();
        p.push("render.distance=shadow-aware-product".to_string());
        let (c, d) = (
            probe(&Scene::load(None, &p).unwrap(), el, az, 550.0, 20_000),
            probe(&Scene::load(None, &g).unwrap(), el, az, 550.0, 20_000),
        );
        assert_eq!(
            (c.radiance.to_bits(), c.stderr.to_bits()),
            (d.radiance.to_bits(), d.stderr.to_bits()),
            "line {i}: product single {:.6e}, guided at depth 1 {:.6e}",
            c.radiance,
            d.radiance
        );
        assert_eq!(
            (a.radiance.to_bits(), a.stderr.to_bits()),
            (b.radiance.to_bits(), b.stderr.to_bits()),
            "line {i}: single {:.6e} ± {:.1e}, multiple at depth 1 {:.6e} ± {:.1e}",
            a.radiance,
            a.stderr,
            b.radiance,
            b.stderr
        );
        let r = a.reference.unwrap();
        assert!(
            r > 0.0 && 4.0 * b.stderr <= 0.03 * r,
            "line {i}: {r:e} ± {:e}",
            b.stderr
        );
        assert!(
            (b.radiance - r).abs() <= 4.0 * b.stderr + 1e-4 * r,
            "line {i}: {} ± {} vs reference {r}",
            b.radiance,
            b.stderr
        );
    }
}

/// The light MIS (NEE weighted against phase-sampled escapes into the star) is unbiased also
/// when the path is cut at its maximum depth: it agrees with NEE alone (different seeds,
/// Welch's t-test) at max depth 2 and 3, for a star of 10° angular radius seen through
/// forward-peaked scattering, where the escapes carry about a sixth of the light. (Before the
/// escape on the last segment was counted, MIS was 18 % low at depth 2 and 2 % at depth 3.)
#[test]
fn light_mis_agrees_with_nee_alone_at_the_last_depth() {
    for depth in [2, 3] {
        let scene = |mis: bool, seed: u64| {
            Scene::load(
                Some(std::path::Path::new("scenes/fig9.toml")),
                &[
                    "star.angular_radius_deg=10".into(),
                    "star.elevation_deg=30".into(),
                    "star.irradiance=unit".into(),
                    r#"atmosphere.constituent.0.phase={type="henyey-greenstein",g=0.9}"#.into(),
                    "render.distance=free-flight".into(),
                    format!("render.max_depth={depth}"),
                    format!("render.experimental.light_mis={mis}"),
                    format!("render.seed={seed}"),
                ],
            )
            .unwrap()
        };
        let on = probe(&scene(true, 1), 20.0, 10.0, 550.0, 1_000_000);
        let off = probe(&scene(false, 2), 20.0, 10.0, 550.0, 1_000_000);
        let t = welch(&on, &off);
        assert!(
            t.abs() < 4.0 && 4.0 * on.stderr < 0.02 * on.radiance,
            "depth {depth}: light MIS {:.5e} ± {:.1e}, NEE alone {:.5e} ± {:.1e} (t = {t:.1})",
            on.radiance,
            on.stderr,
            off.radiance,
            off.stderr
        );
    }
}

/// The Hulburt effect in the Fig. 8 scene: at dusk ozone's Chappuis band darkens the zenith at
/// 600 nm but not at 450 nm, which keeps the twilight zenith blue; without ozone it turns grey.
#[test]
fn ozone_keeps_the_twilight_zenith_blue() {
    let path = std::path::Path::new("scenes/fig8.toml");
    let ratio = |du: f64| {
        let s = Scene::load(
            Some(path),
            &[format!("atmosphere.ozone_du={du}"), "render.seed=3".into()],
        )
        .unwrap();
        let b = probe(&s, 85.0, 90.0, 450.0, 20_000);
        let r = probe(&s, 85.0, 90.0, 600.0, 20_000);
        (b.radiance / r.radiance, b.stderr / b.radiance + r.stderr / r.radiance)
    };
    let (with, e1) = ratio(300.0);
    let (without, e2) = ratio(0.0);
    assert!(
        with > 2.0 * without,
        "450/600 nm zenith ratio: {with:.2} (± {e1:.2} rel) with ozone, {without:.2} (± {e2:.2} rel) without"
    );
    // And the band towards the star near the horizon is warm: red above blue.
    let s = Scene::load(Some(path), &["render.seed=4".into()]).unwrap();
    let (b, r) = (probe(&s, 2.0, 0.0, 450.0, 20_000), probe(&s, 2.0, 0.0, 650.0, 20_000));
    assert!(
        r.radiance > 1.3 * b.radiance,
        "horizon towards the star: 650 nm {:.3e}, 450 nm {:.3e}",
        r.radiance,
        b.radiance
    );
}

/// Lines of sight in the full model (`scenes/fig8.toml`): star elevation, camera altitude,
/// view elevation, view azimuth, paths per estimator, and the largest 4σ of the difference
/// (Welch's denominator) relative to the baseline's value that the test accepts, so that it
/// keeps its power (at most 15 %). From the ground in deep twilight the baseline's heavy tail
/// allows no such check in a test's time (4σ ≈ 30 % at −12° towards the star with 200 000
/// paths; the −18° zenith would need ≳ 10⁹ paths for 5 %): those lines wait for the twilight
/// estimator; from 400 km, where the limb is lit, −12° and −18° are pinned to a few per cent.
const TWILIGHT_LINES: [(f64, f64, f64, f64, u64, f64); 4] = [
    (-5.711, 1.0, 90.0, 0.0, 400_000, 0.15),
    (-5.711, 1.0, 5.0, 0.0, 100_000, 0.08),
    (-12.0, 400_000.0, -19.0, 0.0, 50_000, 0.04),
    (-18.0, 400_000.0, -19.0, 0.0, 50_000, 0.04),
];

/// The star-directed direction mixture (one-sample MIS of the phase function with a lobe about
/// the star) is unbiased: it agrees with the baseline (different seeds, Welch's t-test) on four
/// lines of sight at dusk and in deep twilight, with the default α = 0.3, g = 0.9, and with a
/// wide, frequent lobe (α = 0.6, g = 0.5) towards the star at dusk. (A quarter of the paths,
/// bounds twice as wide: the full run is the slow tier's.)
#[test]
fn star_directed_agrees_with_the_baseline() {
    star_directed_against_the_baseline(FAST);
}

#[test]
#[ignore = "slow: star-directed against the baseline at full power"]
fn star_directed_agrees_with_the_baseline_at_full_power() {
    star_directed_against_the_baseline(FULL);
}

fn star_directed_against_the_baseline(power: Power) {
    let path = std::path::Path::new("scenes/fig8.toml");
    let scene = |star: f64, alt: f64, seed: usize, extra: &[&str]| {
        let mut o = vec![
            format!("star.elevation_deg={star}"),
            format!("camera.altitude_m={alt}"),
            format!("render.seed={seed}"),
        ];
        o.extend(extra.iter().map(|s| s.to_string()));
        Scene::load(Some(path), &o).unwrap()
    };
    let mut cases: Vec<(usize, &[&str])> = (0..TWILIGHT_LINES.len())
        .map(|i| (i, &["render.experimental.estimator=star-directed"][..]))
        .collect();
    cases.push((
        1,
        &[
            "render.experimental.estimator=star-directed",
            "render.experimental.star_directed_fraction=0.6",
            "render.experimental.star_directed_g=0.5",
        ],
    ));
    let mut failures = Vec::new();
    for (k, &(i, extra)) in cases.iter().enumerate() {
        let (star, alt, el, az, n, max_rel4) = TWILIGHT_LINES[i];
        let (n, max_rel4) = (power.paths(n), power.bound(max_rel4));
        let base = probe(&scene(star, alt, 100 + k, &[]), el, az, 550.0, n);
        let sd = probe(&scene(star, alt, 200 + k, extra), el, az, 550.0, n);
        let t = welch(&sd, &base);
        let msg = format!(
            "star {star}°, camera {alt} m, view ({el}°, {az}°) {extra:?}: star-directed {:.4e} ± {:.1e}, baseline {:.4e} ± {:.1e} (t = {t:.2})",
            sd.radiance, sd.stderr, base.radiance, base.stderr
        );
        let resolution = 4.0 * (sd.stderr.powi(2) + base.stderr.powi(2)).sqrt() / base.radiance;
        println!("{msg}: 4σ of the difference {:.1} % of the value", 100.0 * resolution);
        if t.abs() >= 4.0 || !(base.radiance > 0.0 && resolution <= max_rel4) {
            failures.push(msg);
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Lines for the guided estimators against the baseline: star elevation, camera altitude, view
/// elevation, view azimuth, and paths for the guided estimator and for the baseline (enough that
/// 4σ of the difference is at most 3 % of the value: the baseline's noise dominates). By day, at
/// sunset, at dusk, and at −12° and −18° the lines from orbit through the limb, which the
/// baseline can converge in CI time; and the ground seen from 1 m by day and at dusk.
const GUIDED_LINES: [(f64, f64, f64, f64, u64, u64); 14] = [
    (20.0, 1.0, 90.0, 0.0, 120_000, 120_000),
    (20.0, 1.0, 10.0, 180.0, 250_000, 250_000),
    (-2.0, 1.0, 30.0, 90.0, 120_000, 120_000),
    (-5.711, 1.0, 5.0, 0.0, 400_000, 400_000),
    (-5.711, 10_000.0, 2.0, 0.0, 300_000, 300_000),
    (-5.711, 10_000.0, 5.0, 0.0, 300_000, 300_000),
    (-12.0, 400_000.0, -19.0, 0.0, 60_000, 60_000),
    (-12.0, 100_000.0, 0.0, 0.0, 100_000, 100_000),
    (-12.0, 400_000.0, -19.5, 45.0, 100_000, 100_000),
    (-18.0, 400_000.0, -19.0, 0.0, 60_000, 60_000),
    (-18.0, 400_000.0, -18.5, 0.0, 100_000, 100_000),
    (-18.0, 200_000.0, -5.0, 0.0, 100_000, 100_000),
    // The ground at dusk, lit by the sky alone: all its light comes through the bounce, which
    // the guide draws towards the bright sky (per path the baseline's relative std is about
    // 14, heavy-tailed, the guided one's 2).
    (-5.711, 1.0, -20.0, 0.0, 800_000, 5_000_000),
    // The sunlit ground seen from 1 m: the camera segment's guided share gives way to the
    // ground's light (the guide's estimate of it).
    (20.0, 1.0, -20.0, 180.0, 100_000, 100_000),
];

/// Each technique alone and the combinations, as overrides: the default guided estimator (guided
/// directions, guided collisions, product NEE, orders 1–3, splitting), the twilight mixture (the
/// same with the star lobe), directions alone, collisions alone, product NEE alone, the guide of
/// single scattering only, and splitting alone (its pixel estimate then the guide's lookup where
/// the camera ray enters the air, which from orbit through the limb makes most paths split).
const TECHNIQUES: [(&str, &[&str]); 7] = [
    ("guided", &["render.estimator=guided"]),
    ("twilight", &["render.experimental.estimator=twilight"]),
    (
        "directions",
        &[
            "render.estimator=guided",
            "render.guide.distance_fraction=0",
            "render.guide.product_nee=false",
            "render.guide.split=0",
        ],
    ),
    (
        "collisions",
        &[
            "render.estimator=guided",
            "render.guide.fraction=0",
            "render.guide.product_nee=false",
            "render.guide.split=0",
        ],
    ),
    (
        "product-nee",
        &[
            "render.estimator=guided",
            "render.guide.fraction=0",
            "render.guide.distance_fraction=0",
            "render.guide.split=0",
        ],
    ),
    ("orders-1", &["render.estimator=guided", "render.guide.orders=1"]),
    (
        "splitting",
        &[
            "render.estimator=guided",
            "render.guide.fraction=0",
            "render.guide.distance_fraction=0",
            "render.guide.product_nee=false",
            "render.guide.split=16",
        ],
    ),
];

/// A scene on fig8 with the star at `star`°, the camera at `alt` m, a seed, and overrides; the
/// radiance guide on a small grid so that each scene builds its table in about a second.
fn guided_scene(star: f64, alt: f64, seed: usize, extra: &[&str]) -> Scene {
    let mut o = vec![
        format!("star.elevation_deg={star}"),
        format!("camera.altitude_m={alt}"),
        format!("render.seed={seed}"),
        "render.guide.resolution=[10, 24, 16, 8]".to_string(),
    ];
    o.extend(extra.iter().map(|s| s.to_string()));
    Scene::load(Some(std::path::Path::new("scenes/fig8.toml")), &o).unwrap()
}

/// The guided estimators are unbiased: each technique alone and their combinations agree with
/// the baseline (different seeds, Welch's t-test) on fourteen lines by day, at dusk and in deep
/// twilight (two of them the ground), each technique on two lines or more, each line with enough
/// paths that 4σ of the difference is at most 3 % of the value. (In the fast tier a quarter of
/// the paths and at most 6 %.)
#[test]
fn guided_agrees_with_the_baseline() {
    guided_against_the_baseline(FAST);
}

#[test]
#[ignore = "slow: the guided estimators against the baseline at full power"]
fn guided_agrees_with_the_baseline_at_full_power() {
    guided_against_the_baseline(FULL);
}

fn guided_against_the_baseline(power: Power) {
    let mut failures = Vec::new();
    for (k, &(star, alt, el, az, n, n_base)) in GUIDED_LINES.iter().enumerate() {
        let (n, n_base) = (power.paths(n), power.paths(n_base));
        let base = probe(
            &guided_scene(star, alt, 300 + k, &["render.estimator=baseline"]),
            el,
            az,
            550.0,
            n_base,
        );
        let (name, sets) = TECHNIQUES[k % TECHNIQUES.len()];
        let g = probe(&guided_scene(star, alt, 400 + k, sets), el, az, 550.0, n);
        let line = format!("star {star}°, camera {alt} m, view ({el}°, {az}°)");
        failures.extend(against(&line, name, &g, "baseline", &base, power.bound(0.03)));
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The green value, its single and multiple scattering, and the red and blue values that a
/// render gives the line of sight (elevation, azimuth from the star) — hero wavelengths over the
/// visible, as in any image — as `[(mean, stderr); 5]`: eight pixels of a pinhole camera 0.001°
/// wide looking along it (the render's rows run in parallel), `spp` samples each, independent
/// draws (so that each pixel's standard error is honest), pooled.
fn rendered_line(scene: &Scene, el: f64, az: f64, spp: u32) -> [(f64, f64); 5] {
    let camera = [
        "camera.type=pinhole".to_string(),
        "camera.fov_deg=0.001".into(),
        format!("camera.pitch_deg={el}"),
        format!("camera.heading_deg={}", scene.star_azimuth_deg() + az),
        "camera.width=1".into(),
        "camera.height=8".into(),
        format!("render.spp={spp}"),
        "render.experimental.random_numbers=independent".into(),
    ];
    let film = dusk::render::render(&scene.with_changes(&[], &camera).unwrap(), None);
    let layers = film.layers.as_ref().expect("the multiple integrator keeps its layers");
    let rows = film.pixels.len() as f64;
    // Per pixel: (statistics, channel) of each of the five values.
    let parts = |i: usize| -> [(dusk::film::PixelStats, usize); 5] {
        let (p, l) = (film.pixels[i], layers[i]);
        [(p, 1), (l[1], 1), (l[2], 1), (p, 0), (p, 2)]
    };
    std::array::from_fn(|k| {
        let (m, v) = (0..film.pixels.len())
            .map(|i| parts(i)[k])
            .fold((0.0f64, 0.0f64), |(m, v), (p, c)| {
                (m + p.mean[c], v + p.stderr()[c].powi(2))
            });
        (m / rows, v.sqrt() / rows)
    })
}

/// Splitting's branches carry the state of the path: on the limb seen from orbit at −12°, where
/// splitting alone (the guide's lookup for its pixel estimate) splits most paths, with hero
/// wavelengths as a render draws them and the paths cut at three events (a branch restarted at
/// an earlier depth files its light under fewer events and goes deeper: t = 78 on the single
/// scattering, checked), splitting agrees with the same estimator without it (different seeds,
/// Welch) on the pixel's green value, its single and multiple scattering, and its red and blue
/// values, each with 4σ of the difference at most 3 % of the value. (A branch that restarts its
/// spectral MIS ratios at 1 is not caught, and need not be: its weights are then the balance
/// heuristic over the rest of the path, which still sum to 1 over the hero wavelengths.) In the
/// fast tier a quarter of the paths and at most 6 % (the restarted branch's t halves, to about
/// 39).
#[test]
fn split_branches_carry_the_state_of_the_path() {
    split_against_without(FAST);
}

#[test]
#[ignore = "slow: splitting against no splitting at full power"]
fn split_branches_carry_the_state_of_the_path_at_full_power() {
    split_against_without(FULL);
}

fn split_against_without(power: Power) {
    let (star, alt, el, az) = (-12.0, 400_000.0, -19.5, 45.0);
    let alone = TECHNIQUES[6].1;
    assert_eq!(TECHNIQUES[6].0, "splitting");
    let with = |split: u32, seed: usize| {
        let mut sets: Vec<String> = alone.iter().map(|s| s.to_string()).collect();
        sets.push("render.max_depth=3".into());
        sets.push(format!("render.guide.split={split}"));
        let refs: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
        guided_scene(star, alt, seed, &refs)
    };
    let spp = power.paths(300_000) as u32 / 8;
    let split = rendered_line(&with(16, 1), el, az, spp);
    let plain = rendered_line(&with(0, 2), el, az, spp);
    let failures: Vec<String> = ["green", "single (green)", "multiple (green)", "red", "blue"]
        .iter()
        .enumerate()
        .filter_map(|(k, part)| against_values(part, "split", split[k], "without", plain[k], power.bound(0.03)))
        .collect();
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A deliberately wrong guide costs variance, not bias: with the table flipped in `μ` (light
/// expected from below the horizon; at −5.711° from 10 km, 2° above the horizon towards the
/// star, and on the ground seen from 1 m, where the ground's bounce then draws every guided
/// direction into the ground) or with half of its azimuths zeroed (at −12° from the ground, 10°
/// above the horizon towards the star), the guided estimate agrees with the correct guide's (Welch, different
/// seeds, 4σ of the difference at most 4 % of the value: measured 0.4 %, 2.2 % and, on the
/// ground, where the flipped table's tail needs a million paths, 2.5 %; 6 % with the 200 000 of
/// before, under a bound of 12 %). (The flipped table at −12°, 10°
/// towards the star, had 6.6× the correct guide's standard error: too noisy for a test with
/// power at CI cost, hence the two lines above.)
#[test]
fn a_wrong_guide_changes_the_variance_not_the_mean() {
    use dusk::guide::Corruption;
    use dusk::integrator::{Guided, Integrator};
    // The corruption, the star, the camera's altitude, the view's elevation, the paths, and the
    // least ratio of the wrong guide's relative variance to the correct one's (on the ground the
    // flipped table sends every guided bounce into the ground: measured 17×; elsewhere the
    // phase function's share keeps it near 1, measured 1.3× and 1.0×).
    let cases = [
        (Corruption::FlipCosine, -5.711, 10_000.0, 2.0, 200_000, 0.0),
        (Corruption::ZeroHalf, -12.0, 1.0, 10.0, 400_000, 0.0),
        (Corruption::FlipCosine, -5.711, 1.0, -20.0, 1_000_000, 4.0),
    ];
    for (k, &(how, star, alt, el, n, least)) in cases.iter().enumerate() {
        // Every vertex guided (the default), so that the table matters as much as it can.
        let guided = ["render.estimator=guided"];
        let good = guided_scene(star, alt, 500 + k, &guided);
        let reference = probe(&good, el, 0.0, 550.0, n);
        let mut bad = guided_scene(star, alt, 600 + k, &guided);
        let Integrator::Multiple(m) = &mut bad.integrator else {
            unreachable!()
        };
        let g = m.guide.as_ref().unwrap();
        let table = g.table.get(&good.world).corrupted(how);
        m.guide = Some(Guided {
            table: std::sync::Arc::new(dusk::guide::LazyGuide::built(table)),
            ..g.clone()
        });
        let b = probe(&bad, el, 0.0, 550.0, n);
        let line = format!("{how:?} at {star}°");
        if let Some(msg) = against(&line, "wrong guide", &b, "correct guide", &reference, 0.04) {
            panic!("{msg}");
        }
        // The wrong table reached the paths: their variance moved.
        let rel_var = |p: &dusk::probe::ProbeResult| (p.stderr / p.radiance).powi(2);
        let ratio = rel_var(&b) / rel_var(&reference);
        println!("{line}: the wrong guide's relative variance {ratio:.2}× the correct one's");
        assert!(
            ratio >= least,
            "{line}: the wrong guide's variance {ratio:.2}×, at least {least}× expected"
        );
    }
}

/// The guided estimators stay unbiased with two lights, where the guide weighs its lights'
/// tables by their irradiance, draws a direction's light by its share of the table's light at
/// the vertex, and picks each segment's NEE light half by the table's light along the segment
/// (the escape into a disk weighted with that segment's pmf): fig8 at dusk with a second star
/// 10° up on the other side, 1 % of the Sun and 5° in radius (so that phase-sampled escapes
/// into its disk carry a share of the light), against the baseline (different seeds, Welch's
/// t-test, 4σ of the difference at most 3 % of the value) towards the twilight star, in the
/// sky between them, towards the second star and at the ground; and two large stars through
/// forward-peaked scattering, where escapes into their disks matter (4σ at most 1.5 %). In the
/// fast tier a quarter of the paths under bounds twice as wide (6 % and 3 %).
#[test]
fn guided_agrees_with_the_baseline_under_two_lights() {
    two_lights_against_the_baseline(FAST);
}

#[test]
#[ignore = "slow: two lights against the baseline at full power"]
fn guided_agrees_with_the_baseline_under_two_lights_at_full_power() {
    two_lights_against_the_baseline(FULL);
}

fn two_lights_against_the_baseline(power: Power) {
    // View elevation and azimuth, the technique and its paths, the baseline's paths (whose
    // heavy tail towards the twilight star needs ten times as many as its error suggests).
    let lines: [(f64, f64, &str, u64, u64); 4] = [
        (5.0, 0.0, "guided", 200_000, 1_200_000),
        (10.0, 90.0, "twilight", 150_000, 300_000),
        (20.0, 180.0, "guided", 100_000, 100_000),
        (-20.0, 180.0, "guided", 100_000, 150_000),
    ];
    let mut failures = Vec::new();
    for (k, &(el, az, est, n, n_base)) in lines.iter().enumerate() {
        let scene = |seed: usize, est: &str| {
            let o = [
                "light=[{elevation_deg=10.0,azimuth_deg=180.0,angular_radius_deg=5.0,irradiance_scale=0.01}]"
                    .to_string(),
                format!("render.seed={seed}"),
                format!("render.ms_estimator={est}"),
                "render.guide.resolution=[10, 24, 16, 8]".to_string(),
            ];
            Scene::load(Some(std::path::Path::new("scenes/fig8.toml")), &o).unwrap()
        };
        let base = probe(&scene(700 + k, "baseline"), el, az, 550.0, power.paths(n_base));
        let g = probe(&scene(800 + k, est), el, az, 550.0, power.paths(n));
        let line = format!("two lights, view ({el}°, {az}°)");
        failures.extend(against(&line, est, &g, "baseline", &base, power.bound(0.03)));
    }
    // Two stars of 10° radius seen through forward-peaked scattering (fig9's slab, g = 0.9,
    // free-flight NEE, two events), where the phase-sampled escapes into the disks carry a
    // share of the light: an escape weighted with the world's pmf instead of its segment's
    // moved the guided estimate by 2.9 %.
    let scene = |seed: usize, est: &str| {
        let o = [
            "light=[{elevation_deg=20.0,azimuth_deg=150.0,angular_radius_deg=10.0}]".to_string(),
            "star.angular_radius_deg=10".to_string(),
            "star.elevation_deg=30".to_string(),
            r#"atmosphere.constituent.0.phase={type="henyey-greenstein",g=0.9}"#.to_string(),
            "render.distance=free-flight".to_string(),
            "render.max_depth=2".to_string(),
            format!("render.seed={seed}"),
            format!("render.ms_estimator={est}"),
            "render.guide.resolution=[10, 24, 16, 8]".to_string(),
        ];
        Scene::load(Some(std::path::Path::new("scenes/fig9.toml")), &o).unwrap()
    };
    let base = probe(&scene(710, "baseline"), 20.0, 10.0, 550.0, power.paths(4_000_000));
    let g = probe(&scene(810, "guided"), 20.0, 10.0, 550.0, power.paths(1_000_000));
    failures.extend(against(
        "two disks, view (20°, 10°)",
        "guided",
        &g,
        "baseline",
        &base,
        power.bound(0.015),
    ));
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The guide's nodes start at the ground's surface, not at the declared lowest terrain (which
/// only lowers the shadow cylinder's radius, and so changes no radiance): under
/// `planet.lowest_elevation_m = −8848` (the Everest cylinder) the guided estimate of the dusk
/// ground seen from 1 m (20° down towards the star, where the guide's lowest nodes draw the
/// ground's bounce) agrees with the guided estimate without declared terrain (Welch, different
/// seeds, 4σ of the difference at most 3 % of the value; on this line that one agrees with the
/// baseline in `guided_agrees_with_the_baseline`), and its relative variance is within 4× of
/// it (the conservative cylinder costs some; with the nodes from 8.8 km below the surface, as
/// before, far more).
#[test]
fn the_guide_stands_on_the_surface_under_a_conservative_cylinder() {
    let (el, az, n) = (-20.0, 0.0, 250_000);
    let guided = ["render.estimator=guided"];
    let everest = ["planet.lowest_elevation_m=-8848", "render.estimator=guided"];
    let g = probe(&guided_scene(-5.711, 1.0, 901, &everest), el, az, 550.0, n);
    let plain = probe(&guided_scene(-5.711, 1.0, 902, &guided), el, az, 550.0, n);
    let rel_var = |p: &dusk::probe::ProbeResult| (p.stderr / p.radiance).powi(2) * p.samples as f64;
    let ratio = rel_var(&g) / rel_var(&plain);
    println!(
        "relative variance per path: {:.3} under the Everest cylinder, {:.3} without ({ratio:.2}×)",
        rel_var(&g),
        rel_var(&plain)
    );
    assert!(
        ratio < 4.0,
        "the guide lost the lower air under the Everest cylinder: {ratio:.2}× the variance"
    );
    let line = "the dusk ground";
    if let Some(msg) = against(line, "under the Everest cylinder", &g, "without", &plain, 0.03) {
        panic!("{msg}");
    }
}
