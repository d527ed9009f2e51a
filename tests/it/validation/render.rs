//! Library-level render tests: every scene in `scenes/` renders; pixel means agree with the
//! deterministic reference; EXR round trip.

use dusk::film::exr_io::{read_exr_channels, write_exr};
use dusk::integrator::reference::{DiskRule, reference_single};
use dusk::math::quadrature::gauss_legendre;
use dusk::render::render;
use dusk::scene::Scene;

/// The number of scene files shipped in `scenes/` (update it with the files).
const SHIPPED_SCENES: usize = 19;

/// Each shipped scene renders at 8 × 4 px and 4 spp: every pixel has its 4 samples and finite
/// values, and no image is black.
#[test]
fn every_scene_file_renders() {
    let mut n = 0;
    for entry in std::fs::read_dir("scenes").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = Scene::load(
                Some(&path),
                &["camera.width=8".into(), "camera.height=4".into(), "render.spp=4".into()],
            )
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let film = render(&s, None);
            assert!(
                film.pixels
                    .iter()
                    .all(|p| p.n == 4 && p.mean.iter().all(|v| v.is_finite())),
                "{}",
                path.display()
            );
            assert!(
                film.pixels.iter().any(|p| p.mean[1] > 0.0),
                "{}: black image",
                path.display()
            );
            n += 1;
        }
    }
    // Every shipped scene, not some: a scene added, removed or skipped changes the count.
    assert_eq!(n, SHIPPED_SCENES, "scenes/*.toml rendered");
}

/// The 4 × 3 monochromatic pinhole scene of the pixel tests (narrow field of view, fig5's
/// atmosphere, single scattering at 500 nm) with `extra` overrides.
fn pinhole(extra: &[&str]) -> Scene {
    let base = [
        "camera.type=pinhole",
        "camera.fov_deg=20",
        "camera.pitch_deg=8",
        "camera.heading_deg=60",
        "camera.width=4",
        "camera.height=3",
        "render.wavelength_nm=500",
        "star.irradiance=unit",
    ];
    load_with(Some("scenes/fig5.toml"), &base, extra)
}

/// Scene `path` (the built-in default without one) with the overrides `base`, then `extra`.
fn load_with(path: Option<&str>, base: &[&str], extra: &[&str]) -> Scene {
    let o: Vec<String> = base.iter().chain(extra).map(|s| s.to_string()).collect();
    Scene::load(path.map(std::path::Path::new), &o).unwrap()
}

/// The single-scattering reference of pixel `(px, py)`, integrated over the pixel (`n` × `n`
/// Gauss-Legendre).
fn pixel_reference(s: &Scene, px: u32, py: u32, n: usize) -> f64 {
    let (x, w) = gauss_legendre(n);
    let mut reference = 0.0;
    for i in 0..n {
        for j in 0..n {
            let ray = s
                .camera
                .generate_ray(px, py, [0.5 * (x[i] + 1.0), 0.5 * (x[j] + 1.0)])
                .unwrap();
            reference += 0.25 * w[i] * w[j] * reference_single(&s.world, &ray, 500.0, DiskRule::default());
        }
    }
    reference
}

/// A monochromatic pinhole render with a narrow field of view and independent draws: each
/// pixel's mean is compared with the reference integrated over the pixel, by its z-score.
#[test]
fn pixel_means_agree_with_the_reference() {
    let s = pinhole(&["render.spp=3000", "render.experimental.random_numbers=independent"]);
    let film = render(&s, None);
    let mut z2 = 0.0;
    for py in 0..3 {
        for px in 0..4 {
            let reference = pixel_reference(&s, px, py, 2);
            let p = film.pixels[(py * 4 + px) as usize];
            let z = (p.mean[1] - reference) / p.stderr()[1];
            assert!(
                z.abs() < 4.5,
                "pixel ({px}, {py}): mean {} ± {}, reference {reference}",
                p.mean[1],
                p.stderr()[1]
            );
            z2 += z * z;
        }
    }
    // Σz² over 12 pixels is chi-square with 12 degrees of freedom: below 32.9 with p = 0.999.
    // (The 2×2 pixel rule leaves a small quadrature error, so the bound is one-sided.)
    assert!(z2 < 32.9, "Σz² = {z2}");
}

/// `RENDERS` renders of the pinhole scene at `spp` with seeds of their own (so their pixel means
/// are independent), under `pixel_sampler`, pooled per pixel and compared with the reference by
/// the spread of the means (a t-score with `RENDERS − 1` degrees of freedom; 4σ under 3 % of
/// the value; the reference integrated over the pixel by a 6 × 6 rule, as the 2 × 2 rule is 1 %
/// off in the lowest row). Returns Σt² over the 12 pixels, the summed variance of a render's
/// pixel means over the seeds, and the summed variance a render's own sample variance claims;
/// and asserts that neighbouring pixels draw their own numbers: the correlation over the seeds
/// of two horizontal neighbours' means, averaged over the 9 pairs, is below 0.4 (independent:
/// 0 ± 0.07; pixels sharing their draws, nearly alike in this narrow view, near 1).
fn pooled_over_seeds(pixel_sampler: &str, spp: u32) -> (f64, f64, f64) {
    const RENDERS: usize = 24;
    let films: Vec<_> = (0..RENDERS)
        .map(|seed| {
            render(
                &pinhole(&[
                    &format!("render.spp={spp}"),
                    &format!("render.seed={}", 100 + seed),
                    &format!("render.experimental.random_numbers={pixel_sampler}"),
                ]),
                None,
            )
        })
        .collect();
    let s = pinhole(&[]);
    let (mut t2, mut claimed, mut seen) = (0.0, 0.0, 0.0);
    for py in 0..3 {
        for px in 0..4 {
            let i = (py * 4 + px) as usize;
            let reference = pixel_reference(&s, px, py, 6);
            let means: Vec<f64> = films.iter().map(|f| f.pixels[i].mean[1]).collect();
            let mean = means.iter().sum::<f64>() / RENDERS as f64;
            let var = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (RENDERS - 1) as f64;
            let stderr = (var / RENDERS as f64).sqrt();
            let t = (mean - reference) / stderr;
            assert!(
                4.0 * stderr < 0.03 * reference,
                "{pixel_sampler}, pixel ({px}, {py}): 4σ = {:.2e} of {reference:.4e}",
                4.0 * stderr
            );
            // t with 23 degrees of freedom: |t| > 4.1 has p ≈ 4e-4 (12 pixels: 0.5 %).
            assert!(
                t.abs() < 4.1,
                "{pixel_sampler}, pixel ({px}, {py}): {mean:.6e} ± {stderr:.1e}, reference {reference:.6e} (t = {t:.2})"
            );
            t2 += t * t;
            seen += var;
            claimed += films.iter().map(|f| f.pixels[i].stderr()[1].powi(2)).sum::<f64>() / RENDERS as f64;
        }
    }
    let centred = |i: usize| -> Vec<f64> {
        let m = films.iter().map(|f| f.pixels[i].mean[1]).sum::<f64>() / RENDERS as f64;
        films.iter().map(|f| f.pixels[i].mean[1] - m).collect()
    };
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut correlation = 0.0;
    for py in 0..3 {
        for px in 0..3 {
            let (a, b) = (centred(py * 4 + px), centred(py * 4 + px + 1));
            correlation += dot(&a, &b) / (dot(&a, &a) * dot(&b, &b)).sqrt() / 9.0;
        }
    }
    eprintln!(
        "{pixel_sampler}: variance of a render's pixel mean {seen:.3e}, its sample variance claims {claimed:.3e} ({:.2}×); neighbours' correlation {correlation:.3}",
        claimed / seen
    );
    assert!(
        correlation < 0.4,
        "{pixel_sampler}: neighbouring pixels' means correlate ({correlation:.3}) over the seeds"
    );
    (t2, seen, claimed)
}

/// The Sobol pixel sampler (the default) is unbiased and stratifies: 24 renders of 1024 spp
/// agree with the reference pixel by pixel ([`pooled_over_seeds`]), and the spread of their
/// means is below what the renders' own sample variance claims (which assumes independent
/// draws): stratification reached the render loop.
#[test]
fn sobol_pixel_means_agree_with_the_reference() {
    let (t2, seen, claimed) = pooled_over_seeds("sobol", 1024);
    // Σt² over 12 pixels, each t² nearly chi-square with 1 degree of freedom (F(1, 23)):
    // mean 12 × 23/21 ≈ 13, below 45 but for p ≈ 1e-4.
    assert!(t2 < 45.0, "Σt² = {t2}");
    assert!(
        seen < claimed / 1.5,
        "no stratification: the means' variance {seen:.3e}, claimed {claimed:.3e}"
    );
}

/// `render.pixel_sampler = "independent"` reaches the render loop with independent draws: 24
/// renders of 4096 spp agree with the reference ([`pooled_over_seeds`]) and the spread of their
/// means is what each render's sample variance claims, within 0.6–1.6× (12 pixels × 23 degrees
/// of freedom, the pixels' variances unequal: the ratio's standard deviation is about 10 %;
/// measured 1.18×). A render loop that handed
/// `"independent"` the Sobol streams fails at 23.7× (checked); one that shared draws between
/// samples would show a spread above the claim; one that shared them between pixels, the
/// neighbours' correlation of 1 (checked; the helper asserts it below 0.4, measured −0.05).
#[test]
fn independent_pixel_samples_are_independent() {
    let (t2, seen, claimed) = pooled_over_seeds("independent", 4096);
    assert!(t2 < 45.0, "Σt² = {t2}");
    let ratio = claimed / seen;
    assert!(
        (0.6..1.6).contains(&ratio),
        "independent draws: the means' variance {seen:.3e}, their sample variance claims {claimed:.3e} ({ratio:.2}×)"
    );
}

#[test]
fn exr_round_trips() {
    let s = Scene::load(
        None,
        &["camera.width=6".into(), "camera.height=3".into(), "render.spp=5".into()],
    )
    .unwrap();
    let film = render(&s, None);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.exr");
    write_exr(&film, &path, &[("sampler", "shadow-aware".into())]).unwrap();
    let ch = read_exr_channels(&path, &["R", "G", "B", "stderr.G", "spp"]).unwrap();
    for (i, p) in film.pixels.iter().enumerate() {
        for (c, channel) in ch.iter().take(3).enumerate() {
            assert_eq!(channel[i], p.mean[c] as f32);
        }
        assert_eq!(ch[3][i], p.stderr()[1] as f32);
        assert_eq!(ch[4][i], 5.0);
    }
}

/// z-scores of two films' pixel means, per pixel and channel, from independent renders.
fn z_scores(a: &[dusk::film::PixelStats], b: &[dusk::film::PixelStats]) -> Vec<f64> {
    let mut z = Vec::new();
    for (p, q) in a.iter().zip(b) {
        for c in 0..3 {
            let se = (p.stderr()[c].powi(2) + q.stderr()[c].powi(2)).sqrt();
            if se > 0.0 {
                z.push((p.mean[c] - q.mean[c]) / se);
            }
        }
    }
    z
}

/// Whole-image agreement of two independent films: no pixel beyond 4.5σ, Σz² below the 0.999
/// quantile of its chi-square distribution, and the image sums within 4σ of each other.
fn assert_films_agree(a: &[dusk::film::PixelStats], b: &[dusk::film::PixelStats], what: &str) {
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    let z = z_scores(a, b);
    assert!(z.len() > 100, "{what}: only {} comparable values", z.len());
    let worst = z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let z2: f64 = z.iter().map(|v| v * v).sum();
    let bound = ChiSquared::new(z.len() as f64).unwrap().inverse_cdf(0.999);
    let sum = |f: &[dusk::film::PixelStats]| {
        let m: f64 = f.iter().map(|p| p.mean[1]).sum();
        let v: f64 = f.iter().map(|p| p.stderr()[1].powi(2)).sum();
        (m, v)
    };
    let ((ma, va), (mb, vb)) = (sum(a), sum(b));
    let t = (ma - mb) / (va + vb).sqrt();
    assert!(
        worst < 4.5 && z2 < bound && t.abs() < 4.0,
        "{what}: worst |z| {worst:.2}, Σz² {z2:.1} (bound {bound:.1} for {} values), image sums {ma:.5e} vs {mb:.5e} (t = {t:.2})",
        z.len()
    );
}

/// A small pinhole view towards a large (10°) star above the horizon: the camera sees its disk,
/// and phase-sampled escapes into it carry much of the once-scattered light.
fn star_view(extra: &[&str]) -> Scene {
    let base = [
        "camera.type=pinhole",
        "camera.fov_deg=60",
        "camera.pitch_deg=12",
        "camera.width=12",
        "camera.height=6",
        "star.elevation_deg=12",
        "star.angular_radius_deg=10",
        "render.max_depth=16",
    ];
    load_with(None, &base, extra)
}

/// The `single.*` layer of a multiple-scattering render (NEE at the first vertex plus
/// phase-sampled escapes from it, each with its light-MIS weight) agrees pixel by pixel with a
/// single-scattering render of the same scene (different seeds); the directly seen star is
/// in `direct.*` alone.
#[test]
fn single_layer_agrees_with_a_single_scattering_render() {
    let ms = render(
        &star_view(&["render.integrator=multiple", "render.spp=4096", "render.seed=1"]),
        None,
    );
    let ss = render(&star_view(&["render.spp=4096", "render.seed=2"]), None);
    let layers = ms.layers.as_ref().expect("a multiple-scattering film has layers");
    let single: Vec<_> = layers.iter().map(|l| l[1]).collect();
    assert_films_agree(&single, &ss.pixels, "single layer vs single scattering");
    // The star's disk fills the middle of the view: there the direct layer carries light, and
    // it is the only layer that does not depend on the sample (the disk is uniform).
    let direct: Vec<_> = layers.iter().map(|l| l[0]).collect();
    assert!(direct.iter().any(|p| p.mean[1] > 0.0), "no direct light");
    let multiple_share: f64 = layers.iter().map(|l| l[2].mean[1]).sum::<f64>()
        / layers.iter().map(|l| l[1].mean[1] + l[2].mean[1]).sum::<f64>();
    assert!(multiple_share > 0.05, "multiply scattered share {multiple_share}");
}

/// `render.mis = "hero"` changes the multiple-scattering estimator (the hero's pdf alone)
/// without changing its mean: against the balance heuristic, with different seeds.
#[test]
fn hero_weighting_works_for_multiple_scattering() {
    let common = [
        "render.integrator=multiple",
        "render.spp=2048",
        "star.angular_radius_deg=2",
    ];
    let scene = |mis: &str, seed: u64| {
        let mut o: Vec<&str> = common.to_vec();
        let m = format!("render.experimental.hero_mis={mis}");
        let s = format!("render.seed={seed}");
        o.push(&m);
        o.push(&s);
        star_view(&o)
    };
    let hero = render(&scene("hero", 3), None);
    let balance = render(&scene("balance", 4), None);
    assert_films_agree(&hero.pixels, &balance.pixels, "hero vs balance");
    // Same seed, other weighting: another estimate, so "hero" is not ignored.
    let balance_3 = render(&scene("balance", 3), None);
    assert_ne!(hero.pixels, balance_3.pixels);
}
