//! Library-level render tests: every scene in `scenes/` renders; pixel means agree with the
//! deterministic reference; EXR round trip.

use dusk::film::exr_io::{read_exr_channels, write_exr};
use dusk::integrator::reference::{DiskRule, reference_single};
use dusk::math::quadrature::gauss_legendre;
use dusk::render::render;
use dusk::scene::Scene;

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
    assert!(n >= 5, "only {n} scenes");
}

/// A monochromatic pinhole render with a narrow field of view: each pixel's mean is compared
/// with the reference integrated over the pixel (2×2 Gauss-Legendre), by its z-score.
#[test]
fn pixel_means_agree_with_the_reference() {
    let s = Scene::load(
        Some(std::path::Path::new("scenes/fig5.toml")),
        &[
            "camera.type=pinhole".into(),
            "camera.fov_deg=20".into(),
            "camera.pitch_deg=8".into(),
            "camera.heading_deg=60".into(),
            "camera.width=4".into(),
            "camera.height=3".into(),
            "render.spp=3000".into(),
            "render.wavelength_nm=500".into(),
            "star.irradiance=unit".into(),
        ],
    )
    .unwrap();
    let film = render(&s, None);
    let cam = s.camera;
    let (x, w) = gauss_legendre(2);
    let mut z2 = 0.0;
    for py in 0..3 {
        for px in 0..4 {
            let mut reference = 0.0;
            for i in 0..2 {
                for j in 0..2 {
                    let ray = cam
                        .generate_ray(px, py, [0.5 * (x[i] + 1.0), 0.5 * (x[j] + 1.0)])
                        .unwrap();
                    reference += 0.25 * w[i] * w[j] * reference_single(&s.world, &ray, 500.0, DiskRule::default());
                }
            }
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
