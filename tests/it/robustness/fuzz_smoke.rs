//! The fuzz targets' logic in the normal test suite (no nightly needed): the committed corpus
//! (`fuzz/corpus/scene`, `fuzz/corpus/exr`) replayed through both targets, and a bounded
//! property test over hostile mutations of the shipped scenes — values replaced by strings,
//! huge, tiny, negative and non-finite numbers, arrays and tables; keys dropped, duplicated into
//! other sections or added — through parse, validation and (when still valid) a one-sample probe
//! and render. Never a panic; every error is one line; every accepted scene's radiance is finite
//! and non-negative.

use crate::common::fuzz;

use fuzz::{ExrOutcome, SceneOutcome, exr_input, inputs, scene_input};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::path::Path;

#[test]
fn the_scene_corpus_replays_and_every_shipped_scene_is_probed() {
    let mut probed = 0;
    for p in inputs(Path::new("fuzz/corpus/scene")) {
        let outcome = scene_input(&std::fs::read(&p).unwrap());
        // The shipped scenes and the hand-written seeds are all valid.
        assert_eq!(outcome, SceneOutcome::Probed, "{}", p.display());
        probed += 1;
    }
    let shipped = inputs(Path::new("scenes")).len();
    assert!(probed >= shipped, "{probed} corpus scenes, {shipped} shipped ones");
}

#[test]
fn the_exr_corpus_replays_and_dusk_reads_its_own_files() {
    let files = inputs(Path::new("fuzz/corpus/exr"));
    assert!(files.len() >= 8, "{} EXR seeds", files.len());
    for p in files {
        let o = exr_input(&std::fs::read(&p).unwrap());
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        // Partial files (`--part`, `--samples-from`) go to merge; the others are images.
        let partial = name.contains("part") || name.starts_with("range");
        let expected = if partial {
            ExrOutcome {
                rgb: false,
                reference: false,
                partial: true,
                merged: true,
            }
        } else {
            ExrOutcome {
                rgb: true,
                reference: true,
                partial: false,
                merged: false,
            }
        };
        assert_eq!(o, expected, "{name}");
    }
}

/// A hostile TOML value.
fn value() -> impl Strategy<Value = toml::Value> {
    use toml::Value as V;
    let leaf = prop_oneof![
        any::<i64>().prop_map(V::Integer),
        prop_oneof![
            Just(0i64),
            Just(-1),
            Just(1),
            Just(u32::MAX as i64),
            Just(u32::MAX as i64 + 1),
            Just(i64::MAX),
            Just(i64::MIN)
        ]
        .prop_map(V::Integer),
        any::<f64>().prop_map(V::Float),
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(1e308),
            Just(-1e308),
            Just(1e156),
            Just(5e-324),
            Just(-0.0),
            Just(-1e-9),
            Just(0.5),
            Just(89.999999),
            Just(-90.0)
        ]
        .prop_map(V::Float),
        any::<bool>().prop_map(V::Boolean),
        "[a-z-]{0,12}".prop_map(V::String),
        prop_oneof![
            Just("rayleigh"),
            Just("liu"),
            Just("tent"),
            Just("full"),
            Just("multiple"),
            Just("guided"),
            Just("nds"),
            Just("\n"),
            Just("")
        ]
        .prop_map(|s| V::String(s.to_string())),
    ];
    leaf.prop_recursive(2, 8, 4, |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..5).prop_map(V::Array),
            proptest::collection::vec(("[a-z_]{1,8}", inner), 0..4).prop_map(|kv| V::Table(kv.into_iter().collect())),
        ]
    })
}

/// Every value's path in a table (tables and arrays by key and index), depth first.
fn paths(v: &toml::Value, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                prefix.push(k.clone());
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(i.to_string());
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

/// The value at `path`, mutably.
fn at<'a>(root: &'a mut toml::Value, path: &[String]) -> Option<&'a mut toml::Value> {
    path.iter().try_fold(root, |v, k| match v {
        toml::Value::Table(t) => t.get_mut(k),
        toml::Value::Array(a) => a.get_mut(k.parse::<usize>().ok()?),
        _ => None,
    })
}

/// One edit of a scene: replace the value at a path, remove it, copy it under another key
/// (an unknown key, or a known key in another section), or add an unknown key.
#[derive(Clone, Debug)]
enum Edit {
    Replace(usize, toml::Value),
    Remove(usize),
    CopyTo(usize, usize),
    Add(usize, String, toml::Value),
    /// Multiply a number by a factor (most such edits keep the scene valid, so its probe runs).
    Scale(usize, f64),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<usize>(), value()).prop_map(|(i, v)| Edit::Replace(i, v)),
        1 => any::<usize>().prop_map(Edit::Remove),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Edit::CopyTo(i, j)),
        1 => (any::<usize>(), "[a-z_]{1,10}", value()).prop_map(|(i, k, v)| Edit::Add(i, k, v)),
        4 => (any::<usize>(), 0.25f64..4.0).prop_map(|(i, f)| Edit::Scale(i, f)),
    ]
}

fn apply(doc: &mut toml::Value, e: &Edit) {
    let mut all = Vec::new();
    paths(doc, &mut Vec::new(), &mut all);
    if all.is_empty() {
        return;
    }
    let pick = |i: usize| all[i % all.len()].clone();
    match e {
        Edit::Replace(i, v) => {
            if let Some(x) = at(doc, &pick(*i)) {
                *x = v.clone();
            }
        }
        Edit::Remove(i) => {
            let p = pick(*i);
            let (last, parent) = p.split_last().unwrap();
            match at(doc, parent) {
                Some(toml::Value::Table(t)) => {
                    t.remove(last);
                }
                Some(toml::Value::Array(a)) => {
                    if let Ok(k) = last.parse::<usize>() {
                        a.remove(k);
                    }
                }
                _ => {}
            }
        }
        Edit::CopyTo(i, j) => {
            let (from, to) = (pick(*i), pick(*j));
            let (Some(v), Some(key)) = (at(doc, &from).cloned(), from.last().cloned()) else {
                return;
            };
            if let Some(toml::Value::Table(t)) = at(doc, &to[..to.len() - 1]) {
                t.insert(key, v);
            }
        }
        Edit::Scale(i, f) => {
            // The i-th number of the document.
            let numbers: Vec<Vec<String>> = all
                .iter()
                .filter(|p| matches!(at(doc, p), Some(toml::Value::Float(_) | toml::Value::Integer(_))))
                .cloned()
                .collect();
            if numbers.is_empty() {
                return;
            }
            match at(doc, &numbers[i % numbers.len()]) {
                Some(toml::Value::Float(x)) => *x *= f,
                Some(toml::Value::Integer(x)) => *x = (*x as f64 * f).round() as i64,
                _ => {}
            }
        }
        Edit::Add(i, k, v) => {
            let p = pick(*i);
            if let Some(toml::Value::Table(t)) = at(doc, &p[..p.len() - 1]) {
                t.insert(k.clone(), v.clone());
            }
        }
    }
}

/// 400 mutated scenes (1–3 edits each of a random shipped scene); `DUSK_FUZZ_SMOKE_CASES=n`
/// for more. Counts what happened, so that the mix keeps testing both the rejections and the
/// probes of valid scenes.
#[test]
fn mutated_scenes_never_panic_and_errors_are_one_line() {
    let scenes: Vec<toml::Value> = inputs(Path::new("scenes"))
        .iter()
        .map(|p| toml::Value::Table(toml::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()))
        .collect();
    let cases = std::env::var("DUSK_FUZZ_SMOKE_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let counts = std::cell::RefCell::new([0usize; 3]);
    let strategy = (any::<usize>(), proptest::collection::vec(edit(), 1..=3));
    runner
        .run(&strategy, |(s, edits)| {
            let mut doc = scenes[s % scenes.len()].clone();
            for e in &edits {
                apply(&mut doc, e);
            }
            let text = toml::to_string(&doc).unwrap_or_default();
            let outcome = scene_input(text.as_bytes());
            counts.borrow_mut()[outcome as usize] += 1;
            Ok(())
        })
        .unwrap();
    let [not_toml, rejected, probed] = counts.into_inner();
    eprintln!("{cases} mutated scenes: {not_toml} not TOML, {rejected} rejected, {probed} probed");
    assert!(
        rejected >= cases as usize / 5 && probed >= cases as usize / 10,
        "a mix that tests little: {rejected} rejected, {probed} probed of {cases}"
    );
}

/// Random bytes and random edits of dusk's own EXR files through the EXR target: no panic, no
/// absurd allocation, one-line errors.
#[test]
fn mutated_exr_files_never_panic() {
    let seeds: Vec<Vec<u8>> = inputs(Path::new("fuzz/corpus/exr"))
        .iter()
        .map(|p| std::fs::read(p).unwrap())
        .collect();
    let config = Config {
        cases: 300,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let strategy = (
        any::<usize>(),
        proptest::collection::vec((any::<usize>(), any::<u8>()), 1..6),
        any::<usize>(),
    );
    runner
        .run(&strategy, |(s, flips, cut)| {
            let mut bytes = seeds[s % seeds.len()].clone();
            for (i, b) in flips {
                let n = bytes.len();
                bytes[i % n] = b;
            }
            // Sometimes truncated.
            if cut % 3 == 0 {
                bytes.truncate(cut % (bytes.len() + 1));
            }
            exr_input(&bytes);
            Ok(())
        })
        .unwrap();
}
