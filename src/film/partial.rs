//! Partial EXR files: one part of a render split by sample indices (`dusk render --part`),
//! holding what an exact merge needs — each pixel's sums of the value and of its square, of the
//! total and of the `direct`/`single`/`multiple` layers when present, over the part's samples —
//! plus metadata (`dusk.*` text attributes of the first layer: scene hash, seed, sample range,
//! spp of the whole render, dusk version, image size, and the final image's metadata).
//!
//! Layout: one EXR layer per node of the summation tree ([`super::sums`]) the part's range
//! decomposes into, named `samples.<first>-<end>`; in it, for each value, two 32-bit unsigned
//! channels `<layer.>sum.R.hi` / `.lo` (and `sumsq.*`) with the high and low words of the
//! `f64`'s bits, so the sums survive the file exactly. Written to a temporary name and renamed.

use super::sums::{Node, SampleSums, VALUES_LAYERED, VALUES_TOTAL};
use super::{Film, LAYER_NAMES};
use exr::prelude::*;
use std::path::Path;

/// The value of the `dusk.kind` attribute that marks a partial file.
pub const PARTIAL_KIND: &str = "partial";

/// Name of value `j` of a sample (see [`super::sums`]): `sum.R`, `sumsq.G`, `direct.sum.B`, …
fn value_name(j: usize) -> String {
    let group = match j / 6 {
        0 => String::new(),
        l => format!("{}.", LAYER_NAMES[l - 1]),
    };
    let stat = if j % 6 < 3 { "sum" } else { "sumsq" };
    format!("{group}{stat}.{}", ["R", "G", "B"][j % 3])
}

/// Writes the sums of `film` (a part of a render) to `path` atomically, with `metadata` as
/// `dusk.<key>` text attributes (`dusk.kind = partial` is added).
pub fn write_partial_exr(film: &Film, path: &Path, metadata: &[(&str, String)]) -> std::result::Result<(), String> {
    let sums = &film.sums;
    if sums.nodes.is_empty() {
        return Err(format!("cannot write {}: the part holds no samples", path.display()));
    }
    let size = (film.width as usize, film.height as usize);
    let pixels = size.0 * size.1;
    let stride = sums.nodes.len() * sums.k;
    let mut layers = Vec::new();
    for (n, node) in sums.nodes.iter().enumerate() {
        let mut channels = Vec::new();
        for j in 0..sums.k {
            let bits: Vec<u64> = (0..pixels)
                .map(|i| sums.values[i * stride + n * sums.k + j].to_bits())
                .collect();
            let name = value_name(j);
            channels.push(AnyChannel::new(
                format!("{name}.hi").as_str(),
                FlatSamples::U32(bits.iter().map(|b| (b >> 32) as u32).collect()),
            ));
            channels.push(AnyChannel::new(
                format!("{name}.lo").as_str(),
                FlatSamples::U32(bits.iter().map(|b| *b as u32).collect()),
            ));
        }
        let mut attrs = LayerAttributes::named(format!("samples.{}-{}", node.first(), node.end()).as_str());
        if n == 0 {
            attrs.software_name = Some(Text::from(format!("dusk {}", env!("CARGO_PKG_VERSION")).as_str()));
            let kind = [("kind", PARTIAL_KIND.to_string())];
            for (k, v) in metadata
                .iter()
                .map(|(k, v)| (*k, v))
                .chain(kind.iter().map(|(k, v)| (*k, v)))
            {
                attrs.other.insert(
                    Text::from(format!("dusk.{k}").as_str()),
                    AttributeValue::Text(Text::from(v.as_str())),
                );
            }
        }
        layers.push(Layer::new(
            size,
            attrs,
            Encoding::SMALL_LOSSLESS,
            AnyChannels::sort(SmallVec::from_vec(channels)),
        ));
    }
    let image = Image::from_layers(ImageAttributes::new(IntegerBounds::from_dimensions(size)), layers);
    super::png_io::write_atomically(path, |tmp| image.write().to_file(tmp).map_err(|e| e.to_string()))
}

/// A partial file read back.
#[derive(Clone, Debug)]
pub struct Partial {
    pub width: u32,
    pub height: u32,
    /// The `dusk.<key>` attributes, keys without the prefix, sorted.
    pub metadata: Vec<(String, String)>,
    /// The sums, `VALUES_LAYERED` per sample when `layered`.
    pub sums: SampleSums,
    pub layered: bool,
}

impl Partial {
    /// The metadata value of `key` (without the `dusk.` prefix).
    pub fn get(&self, key: &str) -> Option<&str> {
        self.metadata.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }
}

/// Reads a partial file; any other EXR, or a damaged one, is an error naming the file.
pub fn read_partial_exr(path: &Path) -> std::result::Result<Partial, String> {
    let name = path.display();
    super::exr_io::check_decoded_size(path)?;
    let image =
        read_all_flat_layers_from_file(path).map_err(|e| format!("{name}: cannot read it as an EXR file: {e}"))?;
    let first = image
        .layer_data
        .first()
        .ok_or_else(|| format!("{name}: no image layer"))?;
    let mut metadata: Vec<(String, String)> = first
        .attributes
        .other
        .iter()
        .filter_map(|(k, v)| match v {
            AttributeValue::Text(t) => Some((k.to_string().strip_prefix("dusk.")?.to_string(), t.to_string())),
            _ => None,
        })
        .collect();
    metadata.sort();
    if !metadata.iter().any(|(k, v)| k == "kind" && v == PARTIAL_KIND) {
        return Err(format!(
            "{name}: not a partial render (dusk merge reads the parts written by `dusk render --part I/N` \
             or `--samples-from A --samples-to B`)"
        ));
    }
    let (w, h) = (first.size.width(), first.size.height());
    let pixels = w * h;
    let layered = first
        .channel_data
        .list
        .iter()
        .any(|c| c.name.to_string() == format!("{}.hi", value_name(VALUES_TOTAL)));
    let k = if layered { VALUES_LAYERED } else { VALUES_TOTAL };

    // Each layer is one node, named by its sample range.
    let mut nodes: Vec<(Node, &Layer<AnyChannels<FlatSamples>>)> = Vec::new();
    for layer in &image.layer_data {
        let lname = layer
            .attributes
            .layer_name
            .as_ref()
            .map(|t| t.to_string())
            .unwrap_or_default();
        let node = lname
            .strip_prefix("samples.")
            .and_then(|r| r.split_once('-'))
            .and_then(|(a, b)| Some((a.parse::<u64>().ok()?, b.parse::<u64>().ok()?)))
            .and_then(|(a, b)| Node::covering(a, b))
            .ok_or_else(|| format!("{name}: layer {lname:?} is not a range of samples of the summation tree"))?;
        if (layer.size.width(), layer.size.height()) != (w, h) {
            return Err(format!("{name}: layer {lname:?} has another size"));
        }
        nodes.push((node, layer));
    }
    nodes.sort_by_key(|(n, _)| n.first());
    let stride = nodes.len() * k;
    let mut values = vec![0.0; pixels * stride];
    for (n, (_, layer)) in nodes.iter().enumerate() {
        for j in 0..k {
            let word = |suffix: &str| -> std::result::Result<Vec<u32>, String> {
                let cname = format!("{}.{suffix}", value_name(j));
                let ch = layer
                    .channel_data
                    .list
                    .iter()
                    .find(|c| c.name.to_string() == cname)
                    .ok_or_else(|| format!("{name}: no channel {cname}"))?;
                match &ch.sample_data {
                    FlatSamples::U32(v) => Ok(v.clone()),
                    _ => Err(format!("{name}: channel {cname} is not 32-bit unsigned")),
                }
            };
            let (hi, lo) = (word("hi")?, word("lo")?);
            if hi.len() != pixels || lo.len() != pixels {
                return Err(format!(
                    "{name}: channel {}.hi/.lo holds {} and {} samples, not one per pixel ({w}x{h})",
                    value_name(j),
                    hi.len(),
                    lo.len()
                ));
            }
            for i in 0..pixels {
                values[i * stride + n * k + j] = f64::from_bits((hi[i] as u64) << 32 | lo[i] as u64);
            }
        }
    }
    let nodes: Vec<Node> = nodes.into_iter().map(|(n, _)| n).collect();
    for pair in nodes.windows(2) {
        if pair[0].end() > pair[1].first() {
            return Err(format!("{name}: its layers overlap"));
        }
    }
    Ok(Partial {
        width: w as u32,
        height: h as u32,
        metadata,
        sums: SampleSums { nodes, values, k },
        layered,
    })
}
