//! The logic of the two fuzz targets (`fuzz/fuzz_targets/scene.rs`, `exr.rs`), shared with the
//! normal test suite (`tests/it/robustness/fuzz_smoke.rs`, `fuzz_replay.rs`), which replays the
//! corpus and the minimised crashes through it without a nightly toolchain.
//!
//! Each function panics exactly when it finds a bug: a panic inside dusk, a multi-line error
//! message, or a non-finite or negative radiance from a scene that validation accepted.

#![allow(dead_code)]

use dusk::scene::Scene;
use std::path::{Path, PathBuf};

/// The largest image side, sample count, maximum depth and guide grid a valid scene keeps for
/// the probe (larger values are lowered, so one input stays cheap; smaller, even invalid, values
/// are kept, so that validation still sees them).
const MAX_SIDE: i64 = 2;
const MAX_DEPTH: i64 = 6;
const MAX_GUIDE: i64 = 4;

/// Lowers the expensive integers of a parsed scene (`camera.width`, `camera.height`,
/// `render.spp`, `render.max_depth`, `render.guide_max_depth`, `render.guide_resolution`);
/// missing ones are set to the small values.
pub fn shrink(table: &mut toml::Table) {
    // A missing key gets the small value (the defaults are large); a present integer is lowered.
    fn lower(t: &mut toml::Table, key: &str, max: i64) {
        match t.get_mut(key) {
            Some(toml::Value::Integer(v)) => *v = (*v).min(max),
            Some(_) => {}
            None => {
                t.insert(key.to_string(), toml::Value::Integer(max));
            }
        }
    }
    for (section, keys) in [
        ("camera", &[("width", MAX_SIDE), ("height", MAX_SIDE)][..]),
        (
            "render",
            &[("spp", 1), ("max_depth", MAX_DEPTH), ("guide_max_depth", MAX_DEPTH)][..],
        ),
    ] {
        let entry = table
            .entry(section)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if let toml::Value::Table(t) = entry {
            for &(k, max) in keys {
                lower(t, k, max);
            }
        }
    }
    if let Some(toml::Value::Table(r)) = table.get_mut("render") {
        match r.get_mut("guide_resolution") {
            Some(toml::Value::Array(a)) => {
                for x in a.iter_mut() {
                    if let toml::Value::Integer(v) = x {
                        *v = (*v).min(MAX_GUIDE);
                    }
                }
            }
            Some(_) => {}
            None => {
                let small = [MAX_GUIDE, MAX_GUIDE, MAX_GUIDE, 2].map(toml::Value::Integer);
                r.insert("guide_resolution".to_string(), toml::Value::Array(small.to_vec()));
            }
        }
    }
}

/// The outcome of one scene input, for the smoke tests' counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneOutcome {
    /// Not UTF-8, or not a TOML table (dusk reports these too; not checked further).
    NotToml,
    /// Rejected with a one-line message.
    Rejected,
    /// Accepted; the probe and a one-sample render were finite and non-negative.
    Probed,
}

/// The scene target: bytes → UTF-8 → TOML → (shrunk) → `Scene::from_str` (parse, overrides,
/// validation, build) → a one-sample probe along three lines of sight and a one-sample render
/// of the (at most 2×2) image. Panics on a bug.
pub fn scene_input(data: &[u8]) -> SceneOutcome {
    let Ok(text) = std::str::from_utf8(data) else {
        return SceneOutcome::NotToml;
    };
    // The whole text through the real entry point first (without building: a huge guide grid
    // or image in an otherwise valid file would take minutes); its parse errors must be one line.
    let mut table: toml::Table = match toml::from_str(text) {
        Ok(t) => t,
        Err(_) => {
            let e = Scene::from_str("fuzz.toml", text, &[]).expect_err("toml rejected it, dusk must too");
            assert_one_line(&e.0);
            return SceneOutcome::NotToml;
        }
    };
    shrink(&mut table);
    let Ok(shrunk) = toml::to_string(&table) else {
        return SceneOutcome::NotToml;
    };
    let scene = match Scene::from_str("fuzz.toml", &shrunk, &[]) {
        Ok(s) => s,
        Err(e) => {
            assert_one_line(&e.0);
            return SceneOutcome::Rejected;
        }
    };
    for (el, az) in [(5.0, 0.0), (-30.0, 90.0), (80.0, 180.0)] {
        let r = dusk::probe::probe(&scene, el, az, 550.0, 1);
        assert!(
            r.radiance.is_finite() && r.radiance >= 0.0 && r.stderr.is_finite(),
            "probe ({el}°, {az}°) of a valid scene: {r:?}\n{shrunk}"
        );
        if let Some(v) = r.reference {
            assert!(
                v.is_finite() && v >= 0.0,
                "reference ({el}°, {az}°) of a valid scene: {v}\n{shrunk}"
            );
        }
    }
    let film = dusk::render::render(&scene, None);
    // Linear sRGB may leave the gamut (a negative channel); its luminance may not be negative.
    for p in film.rgb() {
        let y = dusk::film::tonemap::luminance(p);
        let scale = p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(
            p.iter().all(|x| x.is_finite()) && y >= -1e-9 * scale,
            "render of a valid scene: pixel {p:?} (luminance {y:e})\n{shrunk}"
        );
    }
    SceneOutcome::Probed
}

/// Which of the EXR readers accepted an input.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExrOutcome {
    pub rgb: bool,
    pub reference: bool,
    pub partial: bool,
    pub merged: bool,
}

/// A scratch directory for the EXR target's files (one per process and thread).
fn scratch() -> PathBuf {
    let thread = format!("{:?}", std::thread::current().id());
    let thread: String = thread.chars().filter(char::is_ascii_digit).collect();
    let d = std::env::temp_dir().join(format!("dusk-fuzz-exr-{}-{thread}", std::process::id()));
    std::fs::create_dir_all(&d).expect("create the scratch directory");
    d
}

/// The EXR target: bytes → a file → every EXR reader of dusk: `tonemap`'s
/// (`read_exr_rgb`, then the tone mapping itself), `--reference`'s (`read_reference_exr`, at
/// the file's own size and at 4×4), the metadata reader, and `merge`'s (`read_partial_exr`, then
/// `merge` of that one part with `--allow-partial`). Errors must be one line; panics are bugs.
pub fn exr_input(data: &[u8]) -> ExrOutcome {
    let dir = scratch();
    let path = dir.join("input.exr");
    std::fs::write(&path, data).expect("write the input");
    let out = exr_file(&path, &dir);
    let _ = std::fs::remove_file(&path);
    out
}

fn exr_file(path: &Path, dir: &Path) -> ExrOutcome {
    let mut out = ExrOutcome::default();
    let mut size = None;
    match dusk::film::exr_io::read_exr_rgb(path) {
        Ok((w, h, rgb)) => {
            assert_eq!(rgb.len(), w as usize * h as usize, "read_exr_rgb: pixel count");
            let e = dusk::film::tonemap::exposure(&rgb, 0.0);
            let png = dusk::film::tonemap::to_srgb8(&rgb, e);
            assert_eq!(png.len(), 3 * rgb.len(), "to_srgb8: byte count");
            size = Some((w, h));
            out.rgb = true;
        }
        Err(e) => assert_one_line(&e),
    }
    for (w, h) in size.into_iter().chain([(4, 4)]) {
        match dusk::study::reference_image::read_reference_exr(path, w, h) {
            Ok(img) => {
                assert_eq!(img.len(), w as usize * h as usize, "read_reference_exr: pixel count");
                out.reference = true;
            }
            Err(e) => assert_one_line(&e),
        }
    }
    if let Err(e) = dusk::film::exr_io::read_exr_metadata(path) {
        assert_one_line(&e);
    }
    match dusk::film::partial::read_partial_exr(path) {
        Ok(p) => {
            out.partial = true;
            let merged = dir.join("merged");
            match dusk::render::parts::merge(&[path.to_path_buf()], &merged, true) {
                Ok(r) => {
                    assert!(r.spp <= r.render_spp, "merge: {} of {} spp", r.spp, r.render_spp);
                    assert_eq!((r.width, r.height), (p.width, p.height), "merge: image size");
                    out.merged = true;
                }
                Err(e) => assert_one_line(&e.to_string()),
            }
            for ext in ["exr", "png"] {
                let _ = std::fs::remove_file(merged.with_extension(ext));
            }
        }
        Err(e) => assert_one_line(&e),
    }
    out
}

/// An error message must be one line (the CLI prints it after `error: `).
pub fn assert_one_line(msg: &str) {
    assert!(!msg.contains('\n'), "a multi-line error message: {msg:?}");
    assert!(!msg.trim().is_empty(), "an empty error message");
}

/// The files of a corpus or regression directory, sorted.
pub fn inputs(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    v
}
