//! Renders split by sample indices: `dusk render --part I/N` (or a sample range) renders every
//! pixel's samples `[a, b)` and writes a partial EXR ([`crate::film::partial`]); `dusk merge`
//! checks that the parts belong to one render and cover it, and writes the same EXR and PNG as
//! the render done in one process — bit for bit, for any split, since every sum is a node of one
//! fixed tree of sample indices ([`crate::film::sums`]).

use super::{image_metadata, render_samples, write_images_with};
use crate::film::Film;
use crate::film::partial::{Partial, read_partial_exr, write_partial_exr};
use crate::film::sums::SampleSums;
use crate::progress::Progress;
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// The dusk version written into parts; parts of different versions are not merged.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The build written into parts: a hash of the sources the crate was built from (`build.rs`);
/// parts of different builds are not merged, since their samples need not agree.
pub const BUILD: &str = env!("DUSK_BUILD");

/// A 64-bit FNV-1a hash (hex) of the scene as TOML after overrides — everything that decides the
/// image (spp, seed and size included), not the file's path.
pub fn scene_hash(scene: &Scene) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in scene.to_toml().bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The samples `[a, b)` of part `i` of `n` of a render of `spp` samples per pixel: contiguous,
/// disjoint and covering `[0, spp)`, of nearly equal size; the inner boundaries are rounded down
/// to a multiple of the largest power of two `g ≤ spp/(4n)` (at least 1), which keeps each part
/// to a few tree nodes (one each when `spp/n` is a power of two). Errors name the flag.
pub fn part_range(spp: u32, i: u32, n: u32) -> Result<(u32, u32), String> {
    if n == 0 {
        return Err(format!("--part {i}/{n}: N must be at least 1"));
    }
    if i >= n {
        return Err(format!(
            "--part {i}/{n}: I must be below N (parts are numbered 0 to {})",
            n - 1
        ));
    }
    if n > spp {
        return Err(format!(
            "--part {i}/{n}: {spp} spp cannot be split into {n} parts (at most {spp}, one sample each)"
        ));
    }
    let quarter = (spp / (4 * n)).max(1);
    let g = 1u64 << (31 - quarter.leading_zeros());
    let bound = |j: u32| -> u32 {
        if j == n {
            spp
        } else {
            ((j as u64 * spp as u64 / n as u64) / g * g) as u32
        }
    };
    Ok((bound(i), bound(i + 1)))
}

/// Renders samples `[first, end)` of every pixel into a fresh film; progress is one stage,
/// "render", counting rows.
pub fn render_part(scene: &Scene, first: u32, end: u32, progress: Option<&dyn Progress>) -> Film {
    // An empty film starts wherever its first pass does.
    let mut film = scene.film();
    if let Some(p) = progress {
        p.start("render", super::progress_len(film.width, film.height), "rows");
    }
    render_samples(scene, &mut film, first, end, progress);
    if let Some(p) = progress {
        p.finish();
    }
    film
}

/// Why [`merge`] did not write its output.
#[derive(Clone, Debug, PartialEq)]
pub enum MergeError {
    /// The parts do not make one render (unreadable, mismatched, overlapping, missing samples)
    /// or the output cannot be written: bad input, nothing was done.
    Input(String),
    /// Writing the merged image failed.
    Failure(String),
}

impl std::fmt::Display for MergeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MergeError::Input(m) | MergeError::Failure(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for MergeError {}

/// Writes a part's partial EXR with the render's metadata, the scene hash, version, size,
/// sample range and `part` (`I/N`, or empty for an explicit range).
pub fn write_part(
    scene: &Scene,
    film: &Film,
    path: &Path,
    (first, end): (u32, u32),
    part: Option<(u32, u32)>,
    seconds: f64,
) -> Result<(), String> {
    let mut meta = image_metadata(scene, seconds);
    meta.extend([
        ("version", VERSION.to_string()),
        ("build", BUILD.to_string()),
        ("scene_hash", scene_hash(scene)),
        ("samples_from", first.to_string()),
        ("samples_to", end.to_string()),
        ("part", part.map_or(String::new(), |(i, n)| format!("{i}/{n}"))),
        ("width", film.width.to_string()),
        ("height", film.height.to_string()),
        ("exposure_ev", scene.render.exposure_ev.to_string()),
    ]);
    write_partial_exr(film, path, &meta)
}

/// What `dusk merge` did.
#[derive(Clone, Debug)]
pub struct MergeReport {
    pub exr: PathBuf,
    pub png: PathBuf,
    pub width: u32,
    pub height: u32,
    /// Samples per pixel merged, and of the whole render.
    pub spp: u64,
    pub render_spp: u64,
    /// Sample ranges no part held (empty unless `allow_partial`).
    pub missing: Vec<(u64, u64)>,
    pub parts: usize,
    /// Seconds the parts took to render, summed, and the merge itself took.
    pub render_seconds: f64,
    pub merge_seconds: f64,
}

/// Describes missing ranges, with the part `I/N` each would be when the parts came from `--part`.
fn describe_missing(missing: &[(u64, u64)], spp: u64, n: Option<u32>) -> String {
    missing
        .iter()
        .map(|&(a, b)| {
            let part = n.and_then(|n| {
                (0..n)
                    .find(|&i| part_range(spp as u32, i, n).ok() == Some((a as u32, b as u32)))
                    .map(|i| format!("part {i}/{n}, "))
            });
            format!("{}samples {a}..{b}", part.unwrap_or_default())
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// Checks that every part agrees with the first on what makes one render: dusk version and
/// build, image size, seed, spp, scene hash and layers; the error names the file that differs.
fn check_one_render(paths: &[PathBuf], parts: &[Partial]) -> Result<(), MergeError> {
    let first = &parts[0];
    let name = |i: usize| paths[i].display().to_string();
    let field = |p: &Partial, k: &str| p.get(k).unwrap_or("(none)").to_string();
    for (i, p) in parts.iter().enumerate().skip(1) {
        let checks: [(&str, String, String); 7] = [
            ("dusk version", field(p, "version"), field(first, "version")),
            ("dusk build", field(p, "build"), field(first, "build")),
            (
                "image size",
                format!("{}x{}", p.width, p.height),
                format!("{}x{}", first.width, first.height),
            ),
            ("seed", field(p, "seed"), field(first, "seed")),
            ("spp", field(p, "spp"), field(first, "spp")),
            ("scene hash", field(p, "scene_hash"), field(first, "scene_hash")),
            (
                "layers",
                if p.layered { "direct/single/multiple" } else { "none" }.to_string(),
                if first.layered {
                    "direct/single/multiple"
                } else {
                    "none"
                }
                .to_string(),
            ),
        ];
        for (what, mine, theirs) in checks {
            if mine != theirs {
                return Err(MergeError::Input(format!(
                    "{}: {what} {mine} differs from {}'s {what} {theirs} (the parts of one render share the scene, seed, \
                     image size, spp and dusk build)",
                    name(i),
                    name(0)
                )));
            }
        }
    }
    Ok(())
}

/// Merges partial EXRs into `out` (`PATH.exr`, `PATH.png`). Parts must come from one render
/// (same dusk version and build, image size, seed, spp and scene hash) and be disjoint, and
/// the output must not be one of them; a part that is
/// missing is an error naming its range unless `allow_partial`, which merges what is there
/// (reported in [`MergeReport::missing`]). Input errors name the offending file; the
/// output is written to temporary names and renamed, so nothing half-written is left.
pub fn merge(paths: &[PathBuf], out: &Path, allow_partial: bool) -> Result<MergeReport, MergeError> {
    let start = std::time::Instant::now();
    if paths.is_empty() {
        return Err(MergeError::Input(
            "dusk merge: name at least one part (a partial EXR)".to_string(),
        ));
    }
    let parts: Vec<Partial> = paths
        .iter()
        .map(|p| read_partial_exr(p))
        .collect::<Result<_, _>>()
        .map_err(MergeError::Input)?;

    // One render: every part agrees with the first.
    check_one_render(paths, &parts)?;
    let first = &parts[0];
    let name = |i: usize| paths[i].display().to_string();
    let field = |p: &Partial, k: &str| p.get(k).unwrap_or("(none)").to_string();
    let render_spp: u64 = field(first, "spp").parse().map_err(|_| {
        MergeError::Input(format!(
            "{}: dusk.spp {:?} is not a sample count",
            name(0),
            field(first, "spp")
        ))
    })?;

    // Disjoint, and inside [0, spp): sorted by first sample, each starts after the previous ends.
    let mut order: Vec<(u64, u64, usize)> = Vec::new();
    for (i, p) in parts.iter().enumerate() {
        let ranges = p.sums.ranges();
        let declared = (field(p, "samples_from"), field(p, "samples_to"));
        let (a, b) = match ranges.as_slice() {
            [(a, b)] if (a.to_string(), b.to_string()) == declared => (*a, *b),
            _ => {
                return Err(MergeError::Input(format!(
                    "{}: its sums cover {ranges:?}, not samples {}..{} as its metadata says",
                    name(i),
                    declared.0,
                    declared.1
                )));
            }
        };
        if b > render_spp {
            return Err(MergeError::Input(format!(
                "{}: samples {a}..{b} go past the render's {render_spp} spp",
                name(i)
            )));
        }
        order.push((a, b, i));
    }
    order.sort();
    for w in order.windows(2) {
        let ((a0, b0, i0), (a1, b1, i1)) = (w[0], w[1]);
        if a1 < b0 {
            return Err(MergeError::Input(format!(
                "{}: samples {a1}..{b1} overlap samples {a0}..{b0} of {} (parts must be disjoint)",
                name(i1),
                name(i0)
            )));
        }
    }

    // Complete, or what is missing.
    let mut missing = Vec::new();
    let mut at = 0;
    for &(a, b, _) in &order {
        if a > at {
            missing.push((at, a));
        }
        at = b;
    }
    if at < render_spp {
        missing.push((at, render_spp));
    }
    let n_parts = first
        .get("part")
        .and_then(|p| p.split_once('/'))
        .and_then(|(_, n)| n.parse().ok());
    if !missing.is_empty() && !allow_partial {
        return Err(MergeError::Input(format!(
            "missing {} of the render's {render_spp} spp: no part holds them (merge them in when rendered, or \
             pass --allow-partial to merge the {} spp that are here)",
            describe_missing(&missing, render_spp, n_parts),
            order.iter().map(|(a, b, _)| b - a).sum::<u64>()
        )));
    }

    // Merge: the union of the parts' nodes, resolved, never written over a part.
    let (exr, png) = super::output_paths(out);
    for p in [&exr, &png] {
        if let Some(i) = paths.iter().position(|q| same_file(p, q)) {
            return Err(MergeError::Input(format!(
                "--out {}: would write {} over the part {} (name another output)",
                out.display(),
                p.display(),
                name(i)
            )));
        }
        crate::film::png_io::check_writable(p).map_err(MergeError::Input)?;
    }
    let sums: Vec<&SampleSums> = parts.iter().map(|p| &p.sums).collect();
    let pixels = first.width as usize * first.height as usize;
    let mut film = Film::new(first.width, first.height).with_layers(first.layered);
    film.sums = SampleSums::union(&sums, pixels);
    film.resolve();
    let spp = film.sums.samples();
    let render_seconds: f64 = parts
        .iter()
        .filter_map(|p| p.get("render_seconds")?.parse::<f64>().ok())
        .sum();
    let mut meta: Vec<(&str, String)> = ["scene", "scene_toml", "sampler", "integrator", "max_depth"]
        .iter()
        .map(|&k| (k, field(first, k)))
        .collect();
    meta.extend([
        ("spp", spp.to_string()),
        ("seed", field(first, "seed")),
        ("render_seconds", format!("{render_seconds:.3}")),
        ("units", field(first, "units")),
        ("merged_parts", parts.len().to_string()),
    ]);
    let exposure_ev = first.get("exposure_ev").and_then(|v| v.parse().ok()).unwrap_or(0.0);
    write_images_with(&film, out, &meta, exposure_ev).map_err(MergeError::Failure)?;
    Ok(MergeReport {
        exr,
        png,
        width: first.width,
        height: first.height,
        spp,
        render_spp,
        missing,
        parts: parts.len(),
        render_seconds,
        merge_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Whether `a` and `b` name one file (the same path, or the same file once resolved).
fn same_file(a: &Path, b: &Path) -> bool {
    a == b || matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}

/// Describes ranges for a warning: `samples 16..32; samples 48..64`.
pub fn describe_ranges(ranges: &[(u64, u64)]) -> String {
    describe_missing(ranges, 0, None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_cover_the_render_disjointly_and_evenly() {
        for spp in [1, 2, 7, 16, 64, 100, 1000, 4096, 65535] {
            for n in 1..=9.min(spp) {
                let mut at = 0;
                for i in 0..n {
                    let (a, b) = part_range(spp, i, n).unwrap();
                    assert_eq!(a, at, "spp {spp}, part {i}/{n}");
                    assert!(b > a, "spp {spp}, part {i}/{n} empty");
                    let ideal = spp as f64 / n as f64;
                    assert!(
                        ((b - a) as f64 - ideal).abs() <= ideal / 4.0 + 1.0,
                        "spp {spp} {i}/{n}: {a}..{b}"
                    );
                    at = b;
                }
                assert_eq!(at, spp);
            }
        }
        // A power-of-two share is one tree node.
        assert_eq!(part_range(64, 1, 4).unwrap(), (16, 32));
        assert!(part_range(4, 0, 5).unwrap_err().contains("at most 4"));
        assert!(part_range(64, 4, 4).unwrap_err().contains("I must be below N"));
        assert!(part_range(64, 0, 0).unwrap_err().contains("at least 1"));
    }
}
