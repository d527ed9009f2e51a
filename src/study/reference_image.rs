//! The deterministic reference image of a single-scattering scene.
//!
//! Each pixel is the box-filtered mean of the reference radiance over its footprint (2×2
//! Gauss-Legendre points), turned into linear sRGB exactly as the film does, but by quadrature
//! over wavelength: the radiance per unit irradiance `G(λ)` is computed at 10 nm nodes
//! (360–830 nm), interpolated log-linearly (G is smooth: its wavelength dependence is that of
//! Rayleigh optical depth), and `∫ E(λ) G(λ) cmf(λ) dλ / ∫ȳ` is summed on a 0.5 nm grid so the
//! solar spectrum's structure is resolved. Monochromatic scenes store the radiance in all
//! three channels. The star's disk uses a 1×4 rule (exact for quadratic variation across the
//! disk). Computed once per scene and cached as `reference.exr` in the study directory, keyed
//! by the physical part of the scene.

use super::super::film::exr_io::{read_exr_channels, read_exr_metadata, write_exr};
use crate::film::{Film, PixelStats};
use crate::integrator::reference::{DiskRule, reference_single_spectrum};
use crate::math::quadrature::gauss_legendre;
use crate::scene::Scene;
use crate::spectral::color::xyz_to_linear_srgb;
use crate::spectral::table::{cie_xyz, cie_y_integral};
use rayon::prelude::*;
use std::path::Path;

const DISK: DiskRule = DiskRule::Disk {
    radial: 1,
    azimuthal: 4,
};

/// The reference image (row-major linear sRGB).
pub fn reference_image(scene: &Scene) -> Vec<[f64; 3]> {
    let cam = &scene.camera;
    let (w, h) = cam.resolution();
    let mono = scene.render.wavelength_nm;
    let nodes: Vec<f64> = match mono {
        Some(l) => vec![l],
        None => (0..48).map(|i| 360.0 + 10.0 * i as f64).collect(),
    };
    let (gx, gw) = gauss_legendre(2);
    (0..w * h)
        .into_par_iter()
        .map(|i| {
            let (px, py) = (i % w, i / w);
            let mut g = vec![0.0; nodes.len()];
            for a in 0..2 {
                for b in 0..2 {
                    let u = [0.5 * (gx[a] + 1.0), 0.5 * (gx[b] + 1.0)];
                    if let Some(ray) = cam.generate_ray(px, py, u) {
                        let v = reference_single_spectrum(&scene.world, scene.star(), &ray, &nodes, DISK);
                        for k in 0..nodes.len() {
                            g[k] += 0.25 * gw[a] * gw[b] * v[k];
                        }
                    }
                }
            }
            match mono {
                Some(l) => {
                    let v = g[0] * scene.star().irradiance(l);
                    [v, v, v]
                }
                None => spectrum_to_rgb(scene, &nodes, &g),
            }
        })
        .collect()
}

/// `∫ E G cmf dλ / ∫ȳ` on a 0.5 nm grid with log-linear interpolation of `G` between nodes
/// (linear where a node is zero), then linear sRGB.
fn spectrum_to_rgb(scene: &Scene, nodes: &[f64], g: &[f64]) -> [f64; 3] {
    let mut xyz = [0.0; 3];
    let step = 0.5;
    let n = ((830.0 - 360.0) / step) as usize;
    for i in 0..=n {
        let l = 360.0 + i as f64 * step;
        let k = (((l - nodes[0]) / 10.0) as usize).min(nodes.len() - 2);
        let f = (l - nodes[k]) / 10.0;
        let (a, b) = (g[k], g[k + 1]);
        let gl = if a > 0.0 && b > 0.0 {
            (a.ln() * (1.0 - f) + b.ln() * f).exp()
        } else {
            a * (1.0 - f) + b * f
        };
        let w = if i == 0 || i == n { 0.5 * step } else { step };
        let e = scene.star().irradiance(l);
        let cmf = cie_xyz(l);
        for c in 0..3 {
            xyz[c] += w * e * gl * cmf[c];
        }
    }
    xyz_to_linear_srgb(xyz.map(|v| v / cie_y_integral()))
}

/// A long shadow-aware render with a seed independent of the studied renders'.
pub fn long_render(scene: &Scene, spp: u32) -> Vec<[f64; 3]> {
    let s = scene
        .with_sampler(crate::distance::DistanceSamplerKind::ShadowAware)
        .with_seed_and_spp(scene.render.seed.wrapping_add(0x0005_eed0_f4ef), spp);
    crate::render::render(&s, None).rgb()
}

/// Reads a reference image (`--reference`, or the cached `reference.exr`): the `R, G, B`
/// channels of the first layer of any EXR, which must hold `w × h` pixels each.
pub fn read_reference_exr(p: &Path, w: u32, h: u32) -> Result<Vec<[f64; 3]>, String> {
    let ch = read_exr_channels(p, &["R", "G", "B"])?;
    let pixels = w as usize * h as usize;
    if let Some(c) = ch.iter().find(|c| c.len() != pixels) {
        return Err(format!(
            "{}: reference has {} pixels, the scene renders {w}x{h}",
            p.display(),
            c.len()
        ));
    }
    Ok((0..pixels)
        .map(|i| [ch[0][i] as f64, ch[1][i] as f64, ch[2][i] as f64])
        .collect())
}

/// Loads the reference from `explicit` (any EXR of the right size with R, G, B), or from
/// `dir/reference.exr` if its key matches, or computes and caches it there.
///
/// Multiple-scattering scenes have no quadrature reference: theirs is a long render
/// (`long_render_spp` samples per pixel with `shadow-aware` NEE and an independent seed), whose
/// own noise sets a floor under the errors measured against it.
pub fn load_or_compute(
    scene: &Scene,
    dir: &Path,
    explicit: Option<&Path>,
    long_render_spp: u32,
) -> Result<(Vec<[f64; 3]>, bool), String> {
    let (w, h) = scene.camera.resolution();
    let read = |p: &Path| read_reference_exr(p, w, h);
    if let Some(p) = explicit {
        return Ok((read(p)?, false));
    }
    let cached = dir.join("reference.exr");
    let multiple = matches!(scene.integrator, crate::integrator::Integrator::Multiple(_));
    let mut key = scene.reference_key();
    if multiple {
        key.push_str(&format!("\n# long render, {long_render_spp} spp"));
    }
    if cached.exists()
        && let Ok(meta) = read_exr_metadata(&cached)
        && meta.iter().any(|(k, v)| k == "dusk.reference_key" && *v == key)
        && let Ok(img) = read(&cached)
    {
        return Ok((img, false));
    }
    let img = if multiple {
        long_render(scene, long_render_spp)
    } else {
        reference_image(scene)
    };
    let mut film = Film::new(w, h);
    for (p, v) in film.pixels.iter_mut().zip(&img) {
        *p = PixelStats {
            n: 1,
            mean: *v,
            m2: [0.0; 3],
        };
    }
    write_exr(
        &film,
        &cached,
        &[("reference_key", key), ("scene", scene.source.clone())],
    )?;
    Ok((img, true))
}
