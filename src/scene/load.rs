//! Reading a scene: the file (with a size cap), `--set` overrides and the old key names
//! applied to the parsed TOML, NaN and infinities rejected, then the schema.

use super::schema::{SceneFile, renamed};
use super::{DEFAULT_SCENE, DEFAULT_SCENE_NAME, Scene, SceneError, apply_override};
use std::path::Path;

impl Scene {
    /// Loads a scene file (or the built-in default when `path` is `None`) and applies
    /// `key=value` overrides.
    pub fn load(path: Option<&Path>, overrides: &[String]) -> Result<Scene, SceneError> {
        Scene::load_edited(path, overrides, |_| {})
    }

    /// [`Scene::load`], then a typed `edit` of the description before it is validated and
    /// built (once): the command line's flags (`--spp`, `--seed`, …) after its `--set` list.
    pub fn load_edited(
        path: Option<&Path>,
        overrides: &[String],
        edit: impl FnOnce(&mut SceneFile),
    ) -> Result<Scene, SceneError> {
        let (source, text) = match path {
            None => (DEFAULT_SCENE_NAME.to_string(), DEFAULT_SCENE.to_string()),
            Some(p) => (p.display().to_string(), read_scene_file(p)?),
        };
        Scene::from_str_edited(&source, &text, overrides, edit)
    }

    /// Parses scene text; `source` names it in messages.
    pub fn from_str(source: &str, text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
        Scene::from_str_edited(source, text, overrides, |_| {})
    }

    /// [`Scene::from_str`] with a typed `edit` applied after the overrides.
    pub fn from_str_edited(
        source: &str,
        text: &str,
        overrides: &[String],
        edit: impl FnOnce(&mut SceneFile),
    ) -> Result<Scene, SceneError> {
        let value: toml::Table =
            toml::from_str(text).map_err(|e| SceneError(format!("{source}: {}", one_line(&e.to_string()))))?;
        let (mut file, deprecated) = file_with_overrides(source, value, overrides)?;
        edit(&mut file);
        let mut scene = Scene::build(source, file)?;
        scene.deprecated = deprecated;
        Ok(scene)
    }
}

/// A parsed scene table with its old key names moved to the new ones and `key=value`
/// overrides applied (as `--set` does), checked for NaN and infinities, and read into the file
/// schema; with the deprecation warnings.
pub(super) fn file_with_overrides(
    source: &str,
    mut value: toml::Table,
    overrides: &[String],
) -> Result<(SceneFile, Vec<String>), SceneError> {
    let mut deprecated = renamed::rename_in_table(&mut value).map_err(|e| SceneError(format!("{source}: {e}")))?;
    for o in overrides {
        let warning = apply_override(&mut value, o).map_err(|e| SceneError(format!("{source}: --set {o}: {e}")))?;
        deprecated.extend(warning);
    }
    // `utc = 2026-12-13T15:30:00Z` without quotes (or `--set time.utc=…`) is a TOML
    // datetime: read it as its text, which `astro::parse_utc` checks.
    if let Some(toml::Value::Table(t)) = value.get_mut("time")
        && let Some(toml::Value::Datetime(d)) = t.get("utc")
    {
        let text = d.to_string();
        t.insert("utc".into(), toml::Value::String(text));
    }
    // No key may be NaN or infinite (TOML can write both); the message names its path.
    if let Some((key, v)) = first_non_finite(&value, "") {
        return Err(SceneError(format!("{source}: {key} = {v}: must be a finite number")));
    }
    let file = toml::Value::Table(value)
        .try_into()
        .map_err(|e: toml::de::Error| SceneError(format!("{source}: {}", one_line(&e.to_string()))))?;
    Ok((file, deprecated))
}

/// The largest scene file read (bytes): scenes are a few kilobytes; this stops `/dev/zero` or a
/// wrong multi-gigabyte file from being read into memory.
pub const MAX_SCENE_FILE_BYTES: u64 = 1 << 20;

/// A scene file's text, read with a size cap; errors name the file.
pub(super) fn read_scene_file(p: &Path) -> Result<String, SceneError> {
    use std::io::Read;
    let err = |e: String| SceneError(format!("{}: cannot read the scene file: {e}", p.display()));
    if p.is_dir() {
        return Err(err("it is a directory".into()));
    }
    let file = std::fs::File::open(p).map_err(|e| err(e.to_string()))?;
    let mut bytes = Vec::new();
    file.take(MAX_SCENE_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| err(e.to_string()))?;
    if bytes.len() as u64 > MAX_SCENE_FILE_BYTES {
        return Err(err(format!(
            "larger than {} MiB; a scene file is TOML text of a few kilobytes",
            MAX_SCENE_FILE_BYTES >> 20
        )));
    }
    String::from_utf8(bytes).map_err(|e| err(format!("not UTF-8 text ({e})")))
}

/// The dotted path (list entries by index, as in `--set`) and value of the first float in the
/// parse tree that is NaN or infinite.
fn first_non_finite(table: &toml::Table, prefix: &str) -> Option<(String, f64)> {
    fn walk(v: &toml::Value, path: String) -> Option<(String, f64)> {
        match v {
            toml::Value::Float(x) if !x.is_finite() => Some((path, *x)),
            toml::Value::Table(t) => first_non_finite(t, &path),
            toml::Value::Array(a) => a.iter().enumerate().find_map(|(i, x)| walk(x, format!("{path}.{i}"))),
            _ => None,
        }
    }
    table.iter().find_map(|(k, v)| {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        walk(v, path)
    })
}

/// toml's messages span several lines (with a source excerpt); keep the essential line(s).
pub(super) fn one_line(msg: &str) -> String {
    msg.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('|') && !l.chars().all(|c| c == '^' || c == ' '))
        .collect::<Vec<_>>()
        .join(" ")
}
