//! The library's structure, checked from its source: the module graph (who names whom with
//! `crate::…` outside test code) has no cycle and names modules only; nothing outside
//! `src/scene/` touches the scene file's schema (`.file.`); the command line (clap, indicatif,
//! signal-hook) lives in the binary only, behind the `cli` feature.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The top-level module a source file belongs to (`src/atmosphere/chapman.rs` → `atmosphere`).
fn module_of(path: &Path) -> String {
    let rel = path.strip_prefix("src").unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy()
        .into_owned();
    first.trim_end_matches(".rs").to_string()
}

/// The file's text without its test code: `tests.rs` files and the files of a `tests/` folder
/// of test modules are skipped, and a file's text ends at its first `#[cfg(test)]`.
fn library_code(path: &Path) -> Option<String> {
    if path.file_name().is_some_and(|n| n == "tests.rs") || path.components().any(|c| c.as_os_str() == "tests") {
        return None;
    }
    let text = std::fs::read_to_string(path).unwrap();
    Some(match text.find("#[cfg(test)]") {
        Some(i) => text[..i].to_string(),
        None => text,
    })
}

/// Items named as `crate::name` in `code` (a comment's mention counts too: also a dependency),
/// macros (`crate::name!`) left out.
fn named_modules(code: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + 7..];
        let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        if !name.is_empty() && !rest[name.len()..].starts_with('!') {
            out.insert(name);
        }
    }
    out
}

/// The modules `src/lib.rs` declares.
fn declared_modules() -> BTreeSet<String> {
    std::fs::read_to_string("src/lib.rs")
        .unwrap()
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod ")?.strip_suffix(';'))
        .map(str::to_string)
        .collect()
}

/// Whether `path` is the binary's (`main.rs`, `cli.rs`, `src/cli/`).
fn is_binary(path: &Path) -> bool {
    ["main", "cli"].contains(&module_of(path).as_str())
}

fn files() -> Vec<PathBuf> {
    let mut f = Vec::new();
    rust_files(Path::new("src"), &mut f);
    f.sort();
    f
}

/// The library's module graph, without the binary (`main.rs`, `cli.rs`, `src/cli/`) and the
/// crate root.
fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in files() {
        let m = module_of(&f);
        if is_binary(&f) || m == "lib" {
            continue;
        }
        let Some(code) = library_code(&f) else { continue };
        let deps = graph.entry(m.clone()).or_default();
        for d in named_modules(&code) {
            if d != m {
                deps.insert(d);
            }
        }
    }
    graph
}

/// A cycle of the graph, if it has one (depth-first search with colours).
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for d in g.get(n).into_iter().flatten() {
            match state.get(d.as_str()).copied().unwrap_or(0) {
                1 => {
                    let i = stack.iter().position(|s| s == d).unwrap();
                    let mut c = stack[i..].to_vec();
                    c.push(d.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(d, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = visit(n, graph, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

/// The modules below `scene`, bottom to top.
const LOWER: [&str; 10] = [
    "math",
    "atmosphere",
    "light",
    "ground",
    "world",
    "distance",
    "guide",
    "integrator",
    "camera",
    "film",
];

#[test]
fn the_module_graph_has_no_cycle() {
    let graph = module_graph();
    // The layers the README describes, bottom to top.
    for m in LOWER.iter().chain(&["scene", "render"]) {
        assert!(graph.contains_key(*m), "no module {m}: {:?}", graph.keys());
    }
    assert!(graph["integrator"].contains("world") && graph["scene"].contains("world"));
    assert!(graph["integrator"].contains("guide") && graph["guide"].contains("world"));
    // Every `crate::x` is a module: the crate root holds no items of its own.
    let declared = declared_modules();
    for (m, deps) in &graph {
        assert!(declared.contains(m), "src/{m} is not a module of src/lib.rs");
        for d in deps {
            assert!(declared.contains(d), "{m} names crate::{d}, which is not a module");
        }
    }
    if let Some(c) = find_cycle(&graph) {
        panic!("module cycle: {}", c.join(" → "));
    }
    // Below the scene nothing imports it; the integrators know only the world.
    for m in LOWER {
        assert!(!graph[m].contains("scene"), "{m} imports scene");
    }
    // The search itself sees a cycle when there is one.
    let mut g = graph.clone();
    g.get_mut("math").unwrap().insert("render".into());
    assert!(find_cycle(&g).is_some());
}

#[test]
fn nothing_outside_scene_touches_the_scene_file() {
    for f in files() {
        if f.starts_with("src/scene") {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        for (i, line) in text.lines().enumerate() {
            // As `grep "scene.file\|\.file\."`: any one character between "scene" and "file".
            let scene_any_file = line.match_indices("scene").any(|(j, _)| {
                let rest = &line[j + 5..];
                rest.chars()
                    .next()
                    .is_some_and(|c| rest[c.len_utf8()..].starts_with("file"))
            });
            assert!(
                !line.contains(".file.") && !scene_any_file,
                "{}:{}: {line}",
                f.display(),
                i + 1
            );
        }
    }
}

/// The strings of a TOML array.
fn strings(v: &toml::Value) -> Vec<&str> {
    v.as_array().unwrap().iter().filter_map(|v| v.as_str()).collect()
}

/// The crates of the command line, as Cargo.toml and Rust spell them.
const CLI_CRATES: [(&str, &str); 3] = [
    ("clap", "clap"),
    ("indicatif", "indicatif"),
    ("signal-hook", "signal_hook"),
];

#[test]
fn the_library_does_not_use_the_command_line_crates() {
    // No library file names them (the binary's files do).
    for f in files() {
        if is_binary(&f) {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        for (_, krate) in CLI_CRATES {
            assert!(!text.contains(krate), "{} mentions {krate}", f.display());
        }
        assert!(!text.contains("crate::cli"), "{} imports the CLI", f.display());
    }
    assert!(!std::fs::read_to_string("src/lib.rs").unwrap().contains("mod cli"));

    // Cargo.toml: each is optional and pulled in by the `cli` feature only, which the binary
    // requires, so `--no-default-features` builds the library without them.
    let manifest: toml::Table = std::fs::read_to_string("Cargo.toml").unwrap().parse().unwrap();
    let deps = manifest["dependencies"].as_table().unwrap();
    let features = manifest["features"].as_table().expect("Cargo.toml has [features]");
    for (name, _) in CLI_CRATES {
        let optional = deps[name].get("optional").and_then(|v| v.as_bool()) == Some(true);
        assert!(optional, "Cargo.toml: {name} is not optional");
        for (feature, enables) in features {
            let enables = strings(enables);
            let pulls = enables.iter().any(|e| *e == name || *e == format!("dep:{name}"));
            assert!(!pulls || feature == "cli", "feature {feature} pulls in {name}");
            if feature == "cli" {
                assert!(pulls, "the cli feature does not enable {name}");
            }
        }
    }
    let bins = manifest["bin"].as_array().expect("Cargo.toml declares [[bin]] dusk");
    let dusk = bins.iter().find(|b| b["name"].as_str() == Some("dusk")).unwrap();
    assert_eq!(strings(&dusk["required-features"]), ["cli"]);
    let default = strings(&features["default"]);
    assert!(
        default.contains(&"cli"),
        "the cli feature is not on by default (cargo run would not build dusk)"
    );
}
