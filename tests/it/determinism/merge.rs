//! Renders split by sample indices and merged: bit-identical to the render done in one process
//! (at the library's f64 level, where a regrouped sum would show, and end to end through the
//! binary's EXR and PNG), for single and multiple scattering and uneven splits; and every way a
//! merge can be wrong — parts of other scenes, seeds, sizes or versions, overlapping or missing
//! ranges — is refused with exit status 2, the offending file named, and nothing written.

use dusk::film::exr_io::{read_exr_all_channels, read_exr_metadata};
use dusk::film::partial::{read_partial_exr, write_partial_exr};
use dusk::film::sums::{SampleSums, fold};
use dusk::film::{Film, PixelStats};
use dusk::render::parts::{render_part, write_part};
use dusk::render::render;
use dusk::scene::Scene;
use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::{dusk, stderr};

fn scene(extra: &[&str]) -> Scene {
    let mut o: Vec<String> = ["camera.width=12", "camera.height=6", "render.spp=64"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    o.extend(extra.iter().map(|s| s.to_string()));
    Scene::load(Some(Path::new("scenes/fig5.toml")), &o).unwrap()
}

fn stats_bits(p: &PixelStats) -> Vec<u64> {
    let mut v = vec![p.n as u64];
    v.extend(p.mean.iter().chain(&p.m2).map(|x| x.to_bits()));
    v
}

fn film_bits(f: &Film) -> Vec<u64> {
    let mut v: Vec<u64> = f.pixels.iter().flat_map(stats_bits).collect();
    if let Some(l) = &f.layers {
        v.extend(l.iter().flatten().flat_map(stats_bits));
    }
    v
}

/// Renders the parts `bounds[i]..bounds[i+1]` apart, writes and reads back their partial EXRs,
/// and merges them (given in reverse order).
fn merged_from_parts(s: &Scene, bounds: &[u32], dir: &Path) -> (Film, Vec<SampleSums>) {
    let mut parts = Vec::new();
    for (i, w) in bounds.windows(2).enumerate() {
        let film = render_part(s, w[0], w[1], None);
        let path = dir.join(format!("part{i}.exr"));
        write_part(s, &film, &path, (w[0], w[1]), None, 0.0).unwrap();
        parts.push(read_partial_exr(&path).unwrap().sums);
    }
    let refs: Vec<&SampleSums> = parts.iter().rev().collect();
    let mut film = s.film();
    film.sums = SampleSums::union(&refs, film.pixels.len());
    film.resolve();
    (film, parts)
}

/// The naive merge a per-part accumulator would give: each part's total folded on its own, the
/// parts' totals added in order. Returns the mean of channel 0 of every pixel.
fn naive_means(parts: &[SampleSums], pixels: usize, n: f64) -> Vec<f64> {
    (0..pixels)
        .map(|i| {
            parts.iter().fold(0.0, |acc, p| {
                let mut t = vec![0.0; p.k];
                fold(p.pixel(i), p.k, &mut t);
                acc + t[0]
            }) / n
        })
        .collect()
}

#[test]
fn parts_merge_to_the_single_render_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    for extra in [&[][..], &["render.integrator=multiple", "render.max_depth=4"][..]] {
        let s = scene(extra);
        let whole = render(&s, None);
        assert!(
            whole.pixels.iter().any(|p| p.mean[1] > 0.0 && p.m2[1] > 0.0),
            "{extra:?}: a flat image"
        );
        assert_eq!(whole.layers.is_some(), !extra.is_empty());
        let mut naive_differs = false;
        // Four equal parts, uneven ones, and one sample on its own.
        for bounds in [&[0, 16, 32, 48, 64][..], &[0, 7, 40, 64], &[0, 24, 64], &[0, 63, 64]] {
            let (merged, parts) = merged_from_parts(&s, bounds, dir.path());
            assert_eq!(film_bits(&merged), film_bits(&whole), "{extra:?}: split {bounds:?}");
            let naive = naive_means(&parts, merged.pixels.len(), 64.0);
            naive_differs |= naive
                .iter()
                .zip(&whole.pixels)
                .any(|(a, p)| a.to_bits() != p.mean[0].to_bits());
        }
        // Power: merging per-part totals would not give these bits.
        assert!(naive_differs, "{extra:?}: no split shows a regrouped sum");
    }
}

/// Renders `args` (plus the small image) with the binary.
fn run(args: &[&str], out: &Path) -> Output {
    let mut a: Vec<&str> = vec!["render", "scenes/fig5.toml"];
    if !args.contains(&"--width") {
        a.extend(["--width", "24", "--height", "12"]);
    }
    a.extend_from_slice(args);
    a.extend(["--out", out.to_str().unwrap()]);
    let o = dusk(&a);
    assert!(o.status.success(), "{a:?}: {}", stderr(&o));
    o
}

fn merge(parts: &[PathBuf], out: &Path, extra: &[&str]) -> Output {
    let mut a: Vec<String> = vec!["merge".into()];
    a.extend(parts.iter().map(|p| p.to_string_lossy().into_owned()));
    a.extend(["--out".into(), out.to_string_lossy().into_owned()]);
    a.extend(extra.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = a.iter().map(String::as_str).collect();
    dusk(&refs)
}

fn assert_same_images(a: &Path, b: &Path) {
    let (ca, cb) = (
        read_exr_all_channels(&a.with_extension("exr")).unwrap(),
        read_exr_all_channels(&b.with_extension("exr")).unwrap(),
    );
    let names: Vec<&str> = ca.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, cb.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>());
    for ((n, x), (_, y)) in ca.iter().zip(&cb) {
        let bits = |v: &Vec<f32>| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(x), bits(y), "channel {n} of {} and {}", a.display(), b.display());
    }
    let png = |p: &Path| std::fs::read(p.with_extension("png")).unwrap();
    assert_eq!(png(a), png(b), "PNGs differ");
}

#[test]
fn merged_parts_write_the_same_exr_and_png_as_one_render() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (tag, extra) in [
        ("ss", &[][..]),
        ("ms", &["--integrator", "multiple", "--max-depth", "4"][..]),
    ] {
        let mut args = vec!["--spp", "64"];
        args.extend_from_slice(extra);
        let single = d.join(format!("{tag}-single"));
        run(&args, &single);
        // --part I/N, one of them on one thread.
        let mut parts = Vec::new();
        for i in 0..4 {
            let p = d.join(format!("{tag}-part{i}"));
            let part = format!("{i}/4");
            let mut a = args.clone();
            a.extend(["--part", part.as_str()]);
            if i == 2 {
                a.extend(["--threads", "1"]);
            }
            let o = run(&a, &p);
            assert!(String::from_utf8_lossy(&o.stdout).contains("partial"));
            parts.push(p.with_extension("exr"));
        }
        let merged = d.join(format!("{tag}-merged"));
        let o = merge(&parts, &merged, &[]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_same_images(&single, &merged);
        let meta = read_exr_metadata(&merged.with_extension("exr")).unwrap();
        assert!(meta.iter().any(|(k, v)| k == "dusk.spp" && v == "64"), "{meta:?}");
        if tag == "ms" {
            let ch = read_exr_all_channels(&merged.with_extension("exr")).unwrap();
            assert!(ch.iter().any(|(n, v)| n == "multiple.G" && v.iter().any(|&x| x > 0.0)));
        }
        // An uneven split by explicit ranges.
        let mut ranges = Vec::new();
        for (a0, b0) in [("0", "5"), ("5", "37"), ("37", "64")] {
            let p = d.join(format!("{tag}-r{a0}"));
            let mut a = args.clone();
            a.extend(["--samples-from", a0, "--samples-to", b0]);
            run(&a, &p);
            ranges.push(p.with_extension("exr"));
        }
        let merged_r = d.join(format!("{tag}-merged-r"));
        let o = merge(&ranges, &merged_r, &[]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_same_images(&single, &merged_r);
    }
}

/// Parts of another scene, seed, size or version, and overlapping parts: exit 2, the file named.
#[test]
fn mismatched_or_overlapping_parts_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let part = |name: &str, args: &[&str]| -> PathBuf {
        let p = d.join(name);
        let mut a = vec!["--spp", "16"];
        a.extend_from_slice(args);
        run(&a, &p);
        p.with_extension("exr")
    };
    let p0 = part("p0", &["--part", "0/2"]);
    let p1 = part("p1", &["--part", "1/2"]);
    let other_seed = part("seed7", &["--part", "1/2", "--seed", "7"]);
    let other_scene = part("star", &["--part", "1/2", "--set", "star.elevation_deg=-4"]);
    let other_size = part("wide", &["--part", "1/2", "--width", "25", "--height", "12"]);
    let overlap = part("overlap", &["--samples-from", "4", "--samples-to", "16"]);
    // Another dusk version: the same part, written with another version string.
    let other_version = d.join("old.exr");
    {
        let s = Scene::load(
            Some(Path::new("scenes/fig5.toml")),
            &[
                "camera.width=24".into(),
                "camera.height=12".into(),
                "render.spp=16".into(),
            ],
        )
        .unwrap();
        let film = render_part(&s, 8, 16, None);
        let mut meta: Vec<(String, String)> = read_partial_exr(&p1).unwrap().metadata;
        for (k, v) in meta.iter_mut() {
            if k == "version" {
                *v = "0.0.1".into();
            }
        }
        meta.retain(|(k, _)| k != "kind");
        let meta: Vec<(&str, String)> = meta.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
        write_partial_exr(&film, &other_version, &meta).unwrap();
    }
    // The genuine pair merges.
    let ok = merge(&[p0.clone(), p1.clone()], &d.join("ok"), &[]);
    assert!(ok.status.success(), "{}", stderr(&ok));
    let cases: [(&PathBuf, &[&str]); 5] = [
        (&other_seed, &["seed 7", "seed 0"]),
        (&other_scene, &["scene hash"]),
        (&other_size, &["image size 25x12", "24x12"]),
        (&other_version, &["dusk version 0.0.1"]),
        (&overlap, &["samples 4..16 overlap samples 0..8"]),
    ];
    for (bad, wants) in cases {
        let out = d.join("final");
        let o = merge(&[p0.clone(), bad.clone()], &out, &[]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{}: {e}", bad.display());
        assert!(
            e.contains(&bad.display().to_string()),
            "{e} does not name {}",
            bad.display()
        );
        for w in wants {
            assert!(e.contains(w), "{e:?} lacks {w:?}");
        }
        assert!(!out.with_extension("exr").exists() && !out.with_extension("png").exists());
    }
    // A final image is not a part; a part given twice overlaps itself.
    let o = merge(&[p0.clone(), d.join("ok.exr")], &d.join("final"), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("ok.exr") && stderr(&o).contains("not a partial render"),
        "{}",
        stderr(&o)
    );
    let o = merge(&[p0.clone(), p0.clone(), p1], &d.join("final"), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("overlap"), "{}", stderr(&o));
    // Leftover temporary files: none.
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
}

/// A missing part is an error naming it; `--allow-partial` merges the rest with a warning, and a
/// merged prefix of the samples is the render of that many spp.
#[test]
fn missing_parts_are_named_or_merged_with_allow_partial() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let parts: Vec<PathBuf> = (0..4)
        .map(|i| {
            let p = d.join(format!("p{i}"));
            let part = format!("{i}/4");
            run(&["--spp", "64", "--part", part.as_str()], &p);
            p.with_extension("exr")
        })
        .collect();
    let without_2 = [parts[0].clone(), parts[1].clone(), parts[3].clone()];
    let out = d.join("final");
    let o = merge(&without_2, &out, &[]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("part 2/4") && e.contains("samples 32..48") && e.contains("--allow-partial"),
        "{e}"
    );
    assert!(!out.with_extension("exr").exists());

    let o = merge(&without_2, &out, &["--allow-partial"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning") && stderr(&o).contains("merged 48 spp"),
        "{}",
        stderr(&o)
    );
    let ch = read_exr_all_channels(&out.with_extension("exr")).unwrap();
    let spp = &ch.iter().find(|(n, _)| n == "spp").unwrap().1;
    assert!(spp.iter().all(|&v| v == 48.0));
    let meta = read_exr_metadata(&out.with_extension("exr")).unwrap();
    assert!(meta.iter().any(|(k, v)| k == "dusk.spp" && v == "48"), "{meta:?}");

    // Parts 0 and 1 of 64 spp are samples 0..32: the render of 32 spp, bit for bit.
    let prefix = d.join("prefix");
    let o = merge(&parts[..2], &prefix, &["--allow-partial"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let single32 = d.join("single32");
    run(&["--spp", "32"], &single32);
    assert_same_images(&single32, &prefix);
}

#[test]
fn bad_part_flags_are_refused_before_rendering() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let o_s = out.to_str().unwrap();
    let cases: [(&[&str], &[&str]); 6] = [
        (&["--part", "4/4"], &["--part 4/4", "below N"]),
        (&["--part", "0/0"], &["--part 0/0", "at least 1"]),
        (&["--part", "two"], &["--part", "I/N"]),
        (&["--part", "0/20"], &["16 spp", "at most 16"]),
        (&["--samples-to", "17"], &["--samples-to 17", "16"]),
        (
            &["--samples-from", "9", "--samples-to", "9"],
            &["empty", "0 ≤ A < B ≤ 16"],
        ),
    ];
    for (args, wants) in cases {
        let mut a = vec!["render", "scenes/fig5.toml", "--spp", "16", "--out", o_s];
        a.extend_from_slice(args);
        let o = dusk(&a);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        for w in wants {
            assert!(e.contains(w), "{args:?}: {e:?} lacks {w:?}");
        }
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "{args:?} wrote files"
        );
    }
}
