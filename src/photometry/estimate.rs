//! Monte Carlo photometry of a scene, with the scene's own integrator and hero-wavelength
//! sampling over the visible spectrum:
//!
//! - [`sky_along`]: luminance, CIE XYZ, V-band radiance and the luminance of each layer
//!   (direct, single, multiple) of one line of sight from the camera;
//! - [`horizontal_illuminance`]: the illuminance of a horizontal surface facing up at the
//!   camera, `E_v = K_m ∫ dλ ȳ ∫_{H⁺} L cos θ dω`. The sky is sampled by cosine-weighted
//!   directions (pdf `cos θ / π`, so each sample is `π · L`) with the directly seen light left
//!   out; the light itself by next-event estimation on its disk (a uniform direction in the
//!   disk, `E_★ · T(ω) · cos θ`, 0 when the planet blocks it), so the sun's disk costs no
//!   variance.
//!
//! The sums are [`crate::sampling::estimate`]'s: the same for any thread count, grown to a
//! precision target by [`sum_until`].

use super::{KM, v_band, v_band_integral, weighted_sample};
use crate::integrator::PathSpectra;
use crate::math::frame::Frame;
use crate::math::{DVec3, Ray};
use crate::sampling::Stream;
pub use crate::sampling::estimate::{Measure, Sums, sum_samples, sum_until};
use crate::scene::Scene;
use crate::spectral::table::cie_xyz;
use crate::spectral::{SampledSpectrum, SampledWavelengths};

/// What [`sky_along`] measures per sample, in order.
pub mod sky {
    /// CIE X, Y, Z (`∫ L x̄ dλ` …, W m⁻² sr⁻¹).
    pub const X: usize = 0;
    pub const Y: usize = 1;
    pub const Z: usize = 2;
    /// Passband-mean V radiance `⟨L⟩_V` (W m⁻² sr⁻¹ nm⁻¹).
    pub const V: usize = 3;
    /// CIE Y of the directly seen light, of light scattered once, and more than once.
    pub const DIRECT: usize = 4;
    pub const SINGLE: usize = 5;
    pub const MULTIPLE: usize = 6;
    /// `Y_single · Y_multiple` per sample (for the covariance of the multiply scattered share).
    pub const CROSS: usize = 7;
    pub const COUNT: usize = 8;
}

/// The photometry of a line of sight.
#[derive(Clone, Copy, Debug)]
pub struct SkyPhotometry {
    pub sums: Sums<{ sky::COUNT }>,
}

impl SkyPhotometry {
    /// Luminance (cd/m²).
    pub fn luminance(&self) -> Measure {
        let m = self.sums.measure(sky::Y);
        Measure {
            mean: KM * m.mean,
            stderr: KM * m.stderr,
        }
    }
    /// Mean CIE XYZ (W m⁻² sr⁻¹).
    pub fn xyz(&self) -> [f64; 3] {
        [sky::X, sky::Y, sky::Z].map(|k| self.sums.measure(k).mean)
    }
    /// Passband-mean V radiance.
    pub fn v_mean(&self) -> Measure {
        self.sums.measure(sky::V)
    }
    /// V surface brightness (mag/arcsec²) and its standard error; `None` for a black sky.
    pub fn v_magnitude(&self) -> Option<Measure> {
        let v = self.v_mean();
        Some(Measure {
            mean: super::v_surface_brightness(v.mean)?,
            stderr: super::magnitude_stderr(v.mean, v.stderr)?,
        })
    }
    /// The share of the scattered luminance that was scattered more than once.
    pub fn multiple_share(&self) -> Option<Measure> {
        self.sums.share(sky::MULTIPLE, sky::SINGLE, sky::CROSS)
    }
}

/// One path's wavelengths: visible hero wavelengths, or the scene's one wavelength.
fn wavelengths(scene: &Scene, u: f64) -> SampledWavelengths {
    match scene.render.wavelength_nm {
        Some(l) => SampledWavelengths::monochromatic(l),
        None => SampledWavelengths::sample_visible(u),
    }
}

/// Streams of different measurements of one run are kept apart by this key.
fn stream(kind: u64, i: u64, seed: u64) -> Stream {
    Stream::new(i, kind, seed)
}

/// One sample of the photometry of the line of sight `dir` (unit, world frame) from the camera.
pub fn sky_sample(scene: &Scene, dir: DVec3, stream_key: u64, i: u64) -> [f64; sky::COUNT] {
    let mut st = stream(stream_key, i, scene.render.seed);
    let wl = wavelengths(scene, st.uniform());
    let ray = Ray::new(scene.camera_position(), dir);
    let ps = PathSpectra::new(&scene.world, wl);
    let l = scene.integrator.radiance(&scene.world, &ray, &ps, &mut st);
    // The colour-matching functions at the path's wavelengths, looked up once.
    let cmf = wl.lambda.map(cie_xyz);
    let [x, y, z] = [0, 1, 2].map(|c| SampledSpectrum(cmf.map(|v| v[c])));
    let y_of = |s| weighted_sample(&wl, s, &y);
    let (ys, ym) = (y_of(l.layers.single), y_of(l.layers.multiple));
    let v = [
        weighted_sample(&wl, l.total, &x),
        y_of(l.total),
        weighted_sample(&wl, l.total, &z),
        weighted_sample(&wl, l.total, &wl.eval(v_band)) / v_band_integral(),
        y_of(l.layers.direct),
        ys,
        ym,
        ys * ym,
    ];
    debug_assert!(v.iter().all(|x| x.is_finite()), "non-finite photometry sample {v:?}");
    v
}

/// The photometry of the line of sight `dir`, by [`sum_until`] on its luminance.
pub fn sky_along(scene: &Scene, dir: DVec3, stream_key: u64, budget: Budget) -> SkyPhotometry {
    let f = |i| sky_sample(scene, dir, stream_key, i);
    SkyPhotometry {
        sums: sum_until(budget.min, budget.max, budget.rel_error, sky::Y, &f),
    }
}

/// How many samples an estimate may take: from `min` doubling to at most `max`, stopping at a
/// relative standard error of `rel_error`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    pub min: u64,
    pub max: u64,
    pub rel_error: f64,
}

impl Budget {
    /// Exactly `n` samples.
    pub fn fixed(n: u64) -> Budget {
        Budget {
            min: n,
            max: n,
            rel_error: 0.0,
        }
    }
}

/// What [`horizontal_illuminance`] measures per sample (CIE Y of irradiances, W m⁻²).
pub mod illum {
    /// Everything: the sky plus the light's disk.
    pub const TOTAL: usize = 0;
    /// The light's disk, attenuated.
    pub const DIRECT: usize = 1;
    /// The sky: all of it, light scattered once, and more than once.
    pub const SKY: usize = 2;
    pub const SINGLE: usize = 3;
    pub const MULTIPLE: usize = 4;
    pub const CROSS: usize = 5;
    pub const COUNT: usize = 6;
}

/// The horizontal illuminance at the camera.
#[derive(Clone, Copy, Debug)]
pub struct Illuminance {
    pub sums: Sums<{ illum::COUNT }>,
}

impl Illuminance {
    fn lux(&self, k: usize) -> Measure {
        let m = self.sums.measure(k);
        Measure {
            mean: KM * m.mean,
            stderr: KM * m.stderr,
        }
    }
    /// Total horizontal illuminance (lux).
    pub fn total(&self) -> Measure {
        self.lux(illum::TOTAL)
    }
    /// The part from the light's disk (lux).
    pub fn direct(&self) -> Measure {
        self.lux(illum::DIRECT)
    }
    /// The part from the sky (lux).
    pub fn sky(&self) -> Measure {
        self.lux(illum::SKY)
    }
    /// The share of the sky's illuminance that was scattered more than once.
    pub fn multiple_share(&self) -> Option<Measure> {
        self.sums.share(illum::MULTIPLE, illum::SINGLE, illum::CROSS)
    }
}

/// One sample of the horizontal illuminance at the camera.
pub fn illuminance_sample(scene: &Scene, i: u64) -> [f64; illum::COUNT] {
    let mut st = stream(IRRADIANCE_STREAM, i, scene.render.seed);
    let wl = wavelengths(scene, st.uniform());
    let ps = PathSpectra::new(&scene.world, wl);
    let origin = scene.camera_position();
    let up = origin.normalize();
    let frame = Frame::from_z(up);
    let ybar = wl.eval(|x| cie_xyz(x)[1]);
    let y = |s| weighted_sample(&wl, s, &ybar);

    // The sky: a cosine-weighted direction, pdf cos θ/π; a light seen directly is left to
    // the disk estimate below (the night sky's own light seen unscattered is sky).
    let dir = frame.to_world(crate::sampling::warp::sample_cosine_hemisphere(st.uniform2()));
    let l = scene
        .integrator
        .radiance(&scene.world, &Ray::new(origin, dir), &ps, &mut st);
    let pi = std::f64::consts::PI;
    let (single, multiple) = (pi * y(l.layers.single + l.layers.emitted), pi * y(l.layers.multiple));

    // The light: a uniform direction in its disk carries E★/Ω per unit solid angle.
    let mut direct = 0.0;
    for (k, light) in scene.world.lights().iter().enumerate() {
        let w = light.sample_direction(st.uniform2());
        let cos = w.dot(up);
        let ray = Ray::new(origin, w);
        if cos > 0.0 && !scene.world.ground.occluded(&ray) {
            let tau = scene.world.atmosphere.optical_depth_to_space(&ray, &ps.k);
            let e = ps.irradiance[k] * tau.exp_neg();
            direct += cos * y(e);
        }
    }
    let v = [
        direct + single + multiple,
        direct,
        single + multiple,
        single,
        multiple,
        single * multiple,
    ];
    debug_assert!(v.iter().all(|x| x.is_finite()), "non-finite illuminance sample {v:?}");
    v
}

/// The stream key of illuminance samples (line-of-sight keys are below it).
pub const IRRADIANCE_STREAM: u64 = 1 << 20;

/// The horizontal illuminance at the camera, by [`sum_until`] on the total.
pub fn horizontal_illuminance(scene: &Scene, budget: Budget) -> Illuminance {
    let f = |i| illuminance_sample(scene, i);
    Illuminance {
        sums: sum_until(budget.min, budget.max, budget.rel_error, illum::TOTAL, &f),
    }
}
