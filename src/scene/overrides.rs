//! `--set dotted.key=value` overrides, applied to the parsed TOML before deserialisation so
//! that every key of the scene can be overridden and is validated like the file itself.
//! Array elements are addressed by index: `atmosphere.constituent.1.phase.g=0.8`. A key's old
//! name (see [`super::schema::renamed`]) is written to its new one, with a warning.

use super::schema::renamed;

/// Applies one `key=value` override; returns the deprecation warning when `key` is an old
/// name. The value is read as a TOML value (number, boolean, string in quotes, inline table)
/// and, failing that, as a bare string — but for a number TOML cannot hold (`1e400`, an
/// integer beyond 64 bits), which is an error.
pub fn apply_override(root: &mut toml::Table, assignment: &str) -> Result<Option<String>, String> {
    let (key, raw) = assignment
        .split_once('=')
        .ok_or_else(|| "expected key=value, e.g. star.elevation_deg=-12".to_string())?;
    let key = key.trim();
    let raw = raw.trim();
    let value = parse_value(raw)?;
    let (key, warning) = match renamed_key(key, &value) {
        Some((new, clears)) => {
            if clears {
                renamed::remove(root, "render.experimental.estimator");
            }
            let w = renamed::warning(key, &new);
            (new, Some(w))
        }
        None => (key.to_string(), None),
    };
    set_path(root, &key, value)?;
    Ok(warning)
}

/// The new spelling of `key` (an old name, or a path below one) and whether it clears
/// `render.experimental.estimator`.
fn renamed_key(key: &str, value: &toml::Value) -> Option<(String, bool)> {
    if let Some((new, clears)) = renamed::new_key(key, value) {
        return Some((new.to_string(), clears));
    }
    renamed::RENAMED.iter().find_map(|(old, new)| {
        let rest = key.strip_prefix(old)?.strip_prefix('.')?;
        Some((format!("{new}.{rest}"), false))
    })
}

/// A `--set` value: TOML, else a bare string; a number TOML cannot hold is an error.
fn parse_value(raw: &str) -> Result<toml::Value, String> {
    if let Some(v) = toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
    {
        return Ok(v);
    }
    match raw.parse::<f64>() {
        Ok(x) if !x.is_finite() => Err(format!(
            "{raw} is out of range: not a finite number (a float is at most ±1.8e308)"
        )),
        Ok(_) => Err(format!(
            "{raw} is not a number TOML reads (integers within ±2^63, floats such as 0.5 or 1e-3)"
        )),
        Err(_) => Ok(toml::Value::String(raw.to_string())),
    }
}

/// Sets the dotted `key` of `root` (tables made on the way, list entries by index) to `value`.
fn set_path(root: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!("malformed key {key:?}"));
    }
    if parts.len() == 1 {
        root.insert(parts[0].to_string(), value);
        return Ok(());
    }
    let mut cur = root
        .entry(parts[0].to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    for (i, part) in parts.iter().enumerate().skip(1) {
        let last = i + 1 == parts.len();
        let here = parts[..i].join(".");
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let len = a.len();
                let idx: usize = part
                    .parse()
                    .map_err(|_| format!("{here:?} is a list: index it by number"))?;
                let slot = a
                    .get_mut(idx)
                    .ok_or_else(|| format!("index {idx} is out of range for {here:?} (it has {len} entries)"))?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => return Err(format!("{here:?} is not a table")),
        };
    }
    unreachable!("the loop returns on the last part")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_reach_nested_tables_and_lists() {
        let mut t: toml::Table = toml::from_str("[star]\nelevation_deg = 1.0\n[[a.c]]\ng = 0.1\n").unwrap();
        assert_eq!(apply_override(&mut t, "star.elevation_deg=-12"), Ok(None));
        apply_override(&mut t, "a.c.0.g=0.8").unwrap();
        apply_override(&mut t, "render.distance=nds").unwrap();
        assert_eq!(t["star"]["elevation_deg"].as_integer(), Some(-12));
        assert_eq!(t["a"]["c"][0]["g"].as_float(), Some(0.8));
        assert_eq!(t["render"]["distance"].as_str(), Some("nds"));
        assert!(
            apply_override(&mut t, "a.c.3.g=1")
                .unwrap_err()
                .contains("out of range")
        );
        assert!(apply_override(&mut t, "nonsense").is_err());
    }

    /// An old key is written to its new place with a warning naming both; the old
    /// `ms_estimator`'s ablation values go to `render.experimental.estimator`, and its other
    /// values clear that key (one key chose every estimator).
    #[test]
    fn old_names_move_to_the_new_keys_with_a_warning() {
        let mut t = toml::Table::new();
        let w = apply_override(&mut t, "render.sampler=nds").unwrap();
        assert_eq!(w.as_deref(), Some("render.sampler is deprecated; use render.distance"));
        assert_eq!(t["render"]["distance"].as_str(), Some("nds"));
        assert!(t["render"].get("sampler").is_none());
        apply_override(&mut t, "render.guide_resolution=[4, 6, 8, 3]").unwrap();
        apply_override(&mut t, "render.guide_resolution.1=7").unwrap();
        assert_eq!(t["render"]["guide"]["resolution"][1].as_integer(), Some(7));
        apply_override(&mut t, "render.ms_estimator=twilight").unwrap();
        assert_eq!(t["render"]["experimental"]["estimator"].as_str(), Some("twilight"));
        let w = apply_override(&mut t, "render.ms_estimator=baseline").unwrap();
        assert_eq!(
            w.as_deref(),
            Some("render.ms_estimator is deprecated; use render.estimator")
        );
        assert_eq!(t["render"]["estimator"].as_str(), Some("baseline"));
        assert!(t["render"]["experimental"].get("estimator").is_none());
    }

    /// A number beyond f64 (or a 64-bit integer) is reported as out of range, not taken as a
    /// string.
    #[test]
    fn numbers_toml_cannot_hold_are_errors() {
        let mut t = toml::Table::new();
        let e = apply_override(&mut t, "star.elevation_deg=1e400").unwrap_err();
        assert!(
            e.contains("1e400") && e.contains("out of range") && e.contains("finite"),
            "{e}"
        );
        let e = apply_override(&mut t, "render.seed=99999999999999999999").unwrap_err();
        assert!(e.contains("2^63"), "{e}");
        apply_override(&mut t, "render.distance=free-flight").unwrap();
        assert_eq!(t["render"]["distance"].as_str(), Some("free-flight"));
    }
}
