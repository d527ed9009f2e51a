//! OpenEXR output (and input, for round trips) via the `exr` crate: 32-bit float channels
//! `R, G, B` (linear sRGB / Rec. 709 primaries, the radiometric units of the scene) and the
//! per-pixel standard error of the mean as `stderr.R, stderr.G, stderr.B` (from the sample
//! variance: with the Sobol pixel sampler an overstatement, see `Stream::pixel`), plus a sample-count
//! channel `spp` and, for spectral renders, the luminance `Y` in cd/m² (`K_m ∫ L ȳ dλ`, CIE 1931;
//! absolute for a star with the solar spectrum); multiple-scattering renders add the layers `direct.R/G/B` (a light seen
//! directly), `single.R/G/B` (light scattered once) and `multiple.R/G/B` (more often), each
//! accumulated on its own; they sum to `R G B` (to float rounding). Metadata go into the header as text attributes (`dusk.*`).
//! Written to a temporary file in the same directory, then renamed, so no half-written image
//! is ever left under the final name.

use super::Film;
use exr::prelude::*;
use std::path::Path;

/// Writes `film` to `path` atomically, with `metadata` as `dusk.<key>` text attributes.
pub fn write_exr(film: &Film, path: &Path, metadata: &[(&str, String)]) -> std::result::Result<(), String> {
    let size = (film.width as usize, film.height as usize);
    let channel = |name: &str, f: &dyn Fn(&super::PixelStats) -> f32| {
        AnyChannel::new(name, FlatSamples::F32(film.pixels.iter().map(f).collect()))
    };
    let mut channels = vec![
        channel("R", &|p| p.mean[0] as f32),
        channel("G", &|p| p.mean[1] as f32),
        channel("B", &|p| p.mean[2] as f32),
        channel("stderr.R", &|p| p.stderr()[0] as f32),
        channel("stderr.G", &|p| p.stderr()[1] as f32),
        channel("stderr.B", &|p| p.stderr()[2] as f32),
        channel("spp", &|p| p.n as f32),
    ];
    // Luminance (cd/m² for a star with the solar spectrum): K_m ∫ L ȳ dλ, from the film's
    // normalised Y; not for a one-wavelength film, which has no luminance.
    if film.wavelength_nm.is_none() {
        let k = crate::spectral::luminance_per_film_y();
        channels.push(channel("Y", &|p| {
            (k * crate::spectral::color::y_of_linear_srgb(p.mean)) as f32
        }));
    }
    if let Some(layers) = &film.layers {
        for (l, layer) in super::LAYER_NAMES.iter().enumerate() {
            for (c, name) in ["R", "G", "B"].iter().enumerate() {
                channels.push(AnyChannel::new(
                    format!("{layer}.{name}").as_str(),
                    FlatSamples::F32(layers.iter().map(|p| p[l].mean[c] as f32).collect()),
                ));
            }
        }
    }
    let mut attrs = LayerAttributes::named("dusk");
    attrs.software_name = Some(Text::from(format!("dusk {}", env!("CARGO_PKG_VERSION")).as_str()));
    for (k, v) in metadata {
        attrs.other.insert(
            Text::from(format!("dusk.{k}").as_str()),
            AttributeValue::Text(Text::from(v.as_str())),
        );
    }
    let layer = Layer::new(
        size,
        attrs,
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(SmallVec::from_vec(channels)),
    );
    let image = Image::from_layer(layer);
    super::png_io::write_atomically(path, |tmp| image.write().to_file(tmp).map_err(|e| e.to_string()))
}

/// The largest ratio of decoded sample bytes to file bytes [`check_decoded_size`] accepts:
/// above every lossless and lossy codec of OpenEXR (ZIP and PXR24 reach about 1400:1 on
/// constant data, RLE 64:1).
pub const MAX_COMPRESSION_RATIO: u64 = 2048;

/// Checks, from the headers alone, that the samples an EXR file declares (every layer's full
/// size times its channels) could be decoded from a file of its length at
/// [`MAX_COMPRESSION_RATIO`] (at least 1 MiB, at most the film memory budget). The `exr` crate
/// allocates each channel's buffer from the header before it reads any pixel, so without this
/// a damaged or hostile header of a few bytes claiming 2³⁰ pixels would take gigabytes.
pub fn check_decoded_size(path: &Path) -> std::result::Result<(), String> {
    let name = path.display();
    let len = std::fs::metadata(path)
        .map_err(|e| format!("cannot read {name}: {e}"))?
        .len();
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(|e| format!("cannot read {name}: {e}"))?;
    let mut bytes: u64 = 0;
    for h in &meta.headers {
        let pixels = (h.layer_size.0 as u64).saturating_mul(h.layer_size.1 as u64);
        for c in &h.channels.list {
            let per_sample = match c.sample_type {
                SampleType::F16 => 2,
                SampleType::F32 | SampleType::U32 => 4,
            };
            bytes = bytes.saturating_add(pixels.saturating_mul(per_sample));
        }
    }
    let limit = len
        .saturating_mul(MAX_COMPRESSION_RATIO)
        .clamp(1 << 20, super::FILM_MEMORY_BUDGET);
    if bytes > limit {
        return Err(format!(
            "cannot read {name}: its headers declare {bytes} bytes of samples, more than a file of {len} bytes can \
             hold (at most {limit}); the file is damaged or not an image dusk can read"
        ));
    }
    Ok(())
}

/// [`read_all_flat_layers_from_file`] after [`check_decoded_size`].
fn read_flat(path: &Path) -> std::result::Result<exr::image::FlatImage, String> {
    check_decoded_size(path)?;
    read_all_flat_layers_from_file(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// Reads the named float channels of the first layer of an EXR file (row-major).
pub fn read_exr_channels(path: &Path, names: &[&str]) -> std::result::Result<Vec<Vec<f32>>, String> {
    let image = read_flat(path)?;
    let layer = image.layer_data.first().ok_or("no layer")?;
    channels_of(layer, names)
}

/// The named channels of a decoded layer, as f32 (row-major).
fn channels_of(
    layer: &exr::image::Layer<exr::image::AnyChannels<exr::image::FlatSamples>>,
    names: &[&str],
) -> std::result::Result<Vec<Vec<f32>>, String> {
    names
        .iter()
        .map(|n| {
            let ch = layer
                .channel_data
                .list
                .iter()
                .find(|c| c.name.to_string() == *n)
                .ok_or_else(|| format!("no channel {n}"))?;
            Ok(ch.sample_data.values_as_f32().collect())
        })
        .collect()
}

/// Reads an EXR's size and its `R, G, B` channels as linear pixels (row-major).
pub fn read_exr_rgb(path: &Path) -> std::result::Result<(u32, u32, Vec<[f64; 3]>), String> {
    let image = read_flat(path)?;
    let layer = image
        .layer_data
        .first()
        .ok_or_else(|| format!("{}: no image layer", path.display()))?;
    let (w, h) = (layer.size.width(), layer.size.height());
    // From the layer already decoded (the file is read and checked once).
    let ch = channels_of(layer, &["R", "G", "B"])
        .map_err(|e| format!("{}: {e} (dusk reads the R, G and B channels)", path.display()))?;
    // A subsampled channel holds fewer samples than the image has pixels.
    if ch.iter().any(|c| c.len() != w * h) {
        return Err(format!(
            "{}: the R, G and B channels must each hold one sample per pixel ({w}x{h}); subsampled channels are not read",
            path.display()
        ));
    }
    let rgb = (0..w * h)
        .map(|i| [ch[0][i] as f64, ch[1][i] as f64, ch[2][i] as f64])
        .collect();
    Ok((w as u32, h as u32, rgb))
}

/// Reads the `dusk.<key>` text attributes of an EXR file.
pub fn read_exr_metadata(path: &Path) -> std::result::Result<Vec<(String, String)>, String> {
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(|e| e.to_string())?;
    let header = meta.headers.first().ok_or("no header")?;
    let mut out: Vec<(String, String)> = header
        .own_attributes
        .other
        .iter()
        .filter_map(|(k, v)| match v {
            AttributeValue::Text(t) => Some((k.to_string(), t.to_string())),
            _ => None,
        })
        .collect();
    out.sort();
    Ok(out)
}

/// Reads every float channel of the first layer of an EXR file, `(name, values)` sorted by name.
pub fn read_exr_all_channels(path: &Path) -> std::result::Result<Vec<(String, Vec<f32>)>, String> {
    let image = read_flat(path)?;
    let layer = image
        .layer_data
        .first()
        .ok_or_else(|| format!("{}: no image layer", path.display()))?;
    let mut out: Vec<(String, Vec<f32>)> = layer
        .channel_data
        .list
        .iter()
        .map(|c| (c.name.to_string(), c.sample_data.values_as_f32().collect()))
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(out)
}
