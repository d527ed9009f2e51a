//! `--set dotted.key=value` overrides, applied to the parsed TOML before deserialisation so
//! that every key of the scene can be overridden and is validated like the file itself.
//! Array elements are addressed by index: `atmosphere.constituent.1.phase.g=0.8`.

/// Applies one `key=value` override. The value is read as a TOML value (number, boolean,
/// string in quotes, inline table) and, failing that, as a bare string.
pub fn apply_override(root: &mut toml::Table, assignment: &str) -> Result<(), String> {
    let (key, raw) = assignment
        .split_once('=')
        .ok_or_else(|| "expected key=value, e.g. star.elevation_deg=-12".to_string())?;
    let key = key.trim();
    let raw = raw.trim();
    let value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()));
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
        apply_override(&mut t, "star.elevation_deg=-12").unwrap();
        apply_override(&mut t, "a.c.0.g=0.8").unwrap();
        apply_override(&mut t, "render.sampler=nds").unwrap();
        assert_eq!(t["star"]["elevation_deg"].as_integer(), Some(-12));
        assert_eq!(t["a"]["c"][0]["g"].as_float(), Some(0.8));
        assert_eq!(t["render"]["sampler"].as_str(), Some("nds"));
        assert!(
            apply_override(&mut t, "a.c.3.g=1")
                .unwrap_err()
                .contains("out of range")
        );
        assert!(apply_override(&mut t, "nonsense").is_err());
    }
}
