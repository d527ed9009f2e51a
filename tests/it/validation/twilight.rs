//! Twilight photometry of the full atmosphere (scenes/fig8.toml: U.S. Standard Atmosphere,
//! ozone, aerosols, multiple scattering) against published clear-sky measurements, and the
//! shape of twilight: monotone darkening and a multiply scattered share that rises towards 1.
//!
//! Sources (README "Twilight photometry"):
//! - Horizontal illuminance: the AMS Glossary of Meteorology (R. L. Lee Jr.), entries "civil
//!   twilight", "nautical twilight", "astronomical twilight": ∼3.5–2 lx at −6°, ∼0.008 lx at
//!   −12°; at 0° the polynomial fit of the Explanatory Supplement to the Astronomical Almanac
//!   (Urban & Seidelmann 2013, p. 518; log₁₀E = 2.88 + 22.26x − 207.64x² + 1034.3x³ with
//!   x = h/90° on (−0.8°, 5°]) gives 759 lx.
//! - Zenith luminance: Koomen, Lock, Packer, Scolnik, Tousey & Hulburt 1952, JOSA 42, 353,
//!   Tables I–II, Maryland (30 m): 15, 0.06 and 1.2×10⁻⁴ candles/ft² at 0°, −6°, −12°
//!   (161, 0.646 and 1.29×10⁻³ cd/m²).
//! - Zenith V surface brightness: Patat, Ugolnikov & Postylyakov 2006, A&A 455, 385, Table 1
//!   fit at Paranal (2635 m), 11.84 + 1.518(ζ−95) − 0.057(ζ−95)²: 13.30 mag/arcsec² at −6°,
//!   19.67 at −12° (a sea-level sky is about 30 % brighter, their Sect. 5).
//!
//! "Within a factor of 2" holds with the Monte Carlo error: |ln(dusk / published)| + 4σ/dusk
//! < ln 2 for every figure.

use dusk::photometry::estimate::{Budget, horizontal_illuminance, sky_along};
use dusk::scene::Scene;

struct Point {
    elevation: f64,
    illuminance: (f64, f64),
    zenith: (f64, f64),
    zenith_mag: (f64, f64),
    ms_share: (f64, f64),
}

fn measure(elevation: f64, budget: Budget) -> Point {
    let scene = Scene::load(
        Some(std::path::Path::new("scenes/fig8.toml")),
        // The estimator `dusk twilight` uses (unbiased against the baseline: validation::multiple).
        &[
            format!("star.elevation_deg={elevation}"),
            "render.experimental.estimator=\"twilight\"".to_string(),
        ],
    )
    .unwrap();
    let e = horizontal_illuminance(&scene, budget);
    let z = sky_along(&scene, scene.view_direction(90.0, 0.0), 1, budget);
    let (t, l, m, s) = (
        e.total(),
        z.luminance(),
        z.v_magnitude().unwrap(),
        e.multiple_share().unwrap(),
    );
    Point {
        elevation,
        illuminance: (t.mean, t.stderr),
        zenith: (l.mean, l.stderr),
        zenith_mag: (m.mean, m.stderr),
        ms_share: (s.mean, s.stderr),
    }
}

fn within_factor_2(what: &str, (v, se): (f64, f64), published: f64) {
    let slack = (v / published).ln().abs() + 4.0 * se / v;
    assert!(
        slack < std::f64::consts::LN_2,
        "{what}: dusk {v:.4e} ± {se:.2e}, published {published:.4e}: ratio {:.3}",
        v / published
    );
}

#[test]
fn full_model_twilight_matches_published_clear_sky_values() {
    let budget = |max| Budget {
        min: 1 << 15,
        max,
        rel_error: 0.04,
    };
    let p = [
        measure(0.0, budget(1 << 18)),
        measure(-6.0, budget(1 << 19)),
        measure(-12.0, budget(1 << 20)),
    ];
    for q in &p {
        eprintln!(
            "star {:+}°: E = {:.4e} ± {:.1e} lx, zenith {:.4e} ± {:.1e} cd/m², {:.2} ± {:.2} mag/arcsec², ms share {:.3} ± {:.3}",
            q.elevation,
            q.illuminance.0,
            q.illuminance.1,
            q.zenith.0,
            q.zenith.1,
            q.zenith_mag.0,
            q.zenith_mag.1,
            q.ms_share.0,
            q.ms_share.1
        );
    }
    within_factor_2("illuminance at 0°", p[0].illuminance, 759.0);
    within_factor_2("illuminance at −6°", p[1].illuminance, 0.5 * (3.5 + 2.0));
    within_factor_2("illuminance at −12°", p[2].illuminance, 0.008);
    within_factor_2("zenith luminance at 0°", p[0].zenith, 161.0);
    within_factor_2("zenith luminance at −6°", p[1].zenith, 0.646);
    within_factor_2("zenith luminance at −12°", p[2].zenith, 1.29e-3);
    // A factor of 2 is 0.75 mag.
    for (q, published) in [(&p[1], 13.30), (&p[2], 19.67)] {
        let (m, se) = q.zenith_mag;
        assert!(
            (m - published).abs() + 4.0 * se < 2.5 * 2f64.log10(),
            "zenith V at {}°: {m:.2} ± {se:.2} vs {published}",
            q.elevation
        );
    }
    // Darker at every step, by far more than the errors; and the share of multiply scattered
    // light in the sky's illuminance rises, past 0.9 beyond −10°.
    for w in p.windows(2) {
        for (a, b) in [(w[0].illuminance, w[1].illuminance), (w[0].zenith, w[1].zenith)] {
            assert!(a.0 - b.0 > 4.0 * (a.1 * a.1 + b.1 * b.1).sqrt(), "{a:?} then {b:?}");
        }
        let (a, b) = (w[0].ms_share, w[1].ms_share);
        assert!(
            b.0 - a.0 > 4.0 * (a.1 * a.1 + b.1 * b.1).sqrt(),
            "ms share {a:?} then {b:?}"
        );
    }
    assert!(p[2].ms_share.0 - 4.0 * p[2].ms_share.1 > 0.9, "{:?}", p[2].ms_share);
}

/// The EXR's `Y` layer is luminance in cd/m²: a one-pixel render of a tiny cone about the
/// zenith against the photometry estimator's zenith luminance (ȳ-weighted directly, without
/// the film's XYZ → RGB → Y), different seeds, Welch's test at 4σ.
#[test]
fn the_exr_luminance_layer_matches_the_photometry_estimator() {
    use dusk::photometry::estimate::Budget;
    let n: u32 = 1 << 15;
    let scene = Scene::load(
        None,
        &[
            "camera.type=\"pinhole\"".into(),
            "camera.pitch_deg=90".into(),
            "camera.fov_deg=0.01".into(),
            "camera.width=1".into(),
            "camera.height=1".into(),
            format!("render.spp={n}"),
            "render.seed=11".into(),
        ],
    )
    .unwrap();
    let film = dusk::render::render(&scene, None);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("y.exr");
    dusk::film::exr_io::write_exr(&film, &path, &[]).unwrap();
    let y = dusk::film::exr_io::read_exr_channels(&path, &["Y"]).unwrap()[0][0] as f64;
    // The Y row of the colour matrix bounds Y's error by the channels' errors.
    let se_rgb = film.pixels[0].stderr();
    let k = dusk::photometry::luminance_per_film_y();
    let se_y = k * (0.2127 * se_rgb[0] + 0.7152 * se_rgb[1] + 0.0722 * se_rgb[2]);

    let other = Scene::load(None, &["render.seed=12".into()]).unwrap();
    let p = sky_along(&other, other.view_direction(90.0, 0.0), 1, Budget::fixed(n as u64)).luminance();
    eprintln!(
        "EXR Y {y:.5e} ± {se_y:.2e}, estimator {:.5e} ± {:.2e} cd/m²",
        p.mean, p.stderr
    );
    // Enough samples that 4σ is a few per cent.
    assert!(4.0 * se_y < 0.05 * y && 4.0 * p.stderr < 0.05 * p.mean);
    assert!(
        (y - p.mean).abs() < 4.0 * (se_y * se_y + p.stderr * p.stderr).sqrt(),
        "{y} vs {}",
        p.mean
    );
}
