//! The old names of `[render]` keys, still accepted: each is moved to its new place in the
//! parsed TOML before the schema reads it, with a one-line deprecation warning naming both.

/// `(old key, new key)`. `render.ms_estimator` is special: its ablation-only values go to
/// `render.experimental.estimator` (see [`new_key`]).
pub const RENAMED: &[(&str, &str)] = &[
    ("render.sampler", "render.distance"),
    ("render.ms_estimator", "render.estimator"),
    ("render.mis", "render.experimental.hero_mis"),
    ("render.pixel_sampler", "render.experimental.random_numbers"),
    ("render.light_mis", "render.experimental.light_mis"),
    (
        "render.star_directed_fraction",
        "render.experimental.star_directed_fraction",
    ),
    ("render.star_directed_g", "render.experimental.star_directed_g"),
    ("render.guide_fraction", "render.guide.fraction"),
    ("render.guide_fraction_broad", "render.guide.fraction_broad"),
    ("render.guide_distance_fraction", "render.guide.distance_fraction"),
    ("render.guide_orders", "render.guide.orders"),
    ("render.guide_resolution", "render.guide.resolution"),
    ("render.guide_split", "render.guide.split"),
    ("render.guide_roulette", "render.guide.roulette"),
    ("render.guide_product_nee", "render.guide.product_nee"),
    ("render.guide_max_depth", "render.guide.max_depth"),
];

/// The estimators that only ablations use, set by `render.experimental.estimator`.
const EXPERIMENTAL_ESTIMATORS: [&str; 2] = ["star-directed", "twilight"];

/// The new key of the old `key` set to `value` (`None` when `key` has not been renamed), and
/// whether the old key's meaning also clears `render.experimental.estimator` (the old
/// `render.ms_estimator` chose every estimator in one key).
pub fn new_key(key: &str, value: &toml::Value) -> Option<(&'static str, bool)> {
    let &(_, new) = RENAMED.iter().find(|(old, _)| *old == key)?;
    if key == "render.ms_estimator" {
        return Some(match value.as_str() {
            Some(v) if EXPERIMENTAL_ESTIMATORS.contains(&v) => ("render.experimental.estimator", false),
            _ => (new, true),
        });
    }
    Some((new, false))
}

/// The warning for the old key `old` now spelled `new`.
pub fn warning(old: &str, new: &str) -> String {
    format!("{old} is deprecated; use {new}")
}

/// Moves every old `[render]` key of the parsed file `root` to its new place; returns the
/// warnings. Errors: an old key given beside its new one.
pub fn rename_in_table(root: &mut toml::Table) -> Result<Vec<String>, String> {
    let mut warnings = Vec::new();
    for &(old, _) in RENAMED {
        let field = &old["render.".len()..];
        let Some(toml::Value::Table(render)) = root.get_mut("render") else {
            return Ok(warnings);
        };
        let Some(value) = render.remove(field) else {
            continue;
        };
        let (new, clears) = new_key(old, &value).expect("a renamed key");
        if get(root, new).is_some() {
            return Err(format!(
                "{old} and {new}: give one ({old} is the deprecated name of {new})"
            ));
        }
        if clears {
            remove(root, "render.experimental.estimator");
        }
        set(root, new, value);
        warnings.push(warning(old, new));
    }
    Ok(warnings)
}

/// The value at the dotted table path `key` (tables only).
fn get<'a>(root: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let (head, last) = key.rsplit_once('.')?;
    let mut t = root;
    for part in head.split('.') {
        t = t.get(part)?.as_table()?;
    }
    t.get(last)
}

/// Removes the value at the dotted table path `key`, if any.
pub fn remove(root: &mut toml::Table, key: &str) {
    let Some((head, last)) = key.rsplit_once('.') else {
        root.remove(key);
        return;
    };
    let mut t = root;
    for part in head.split('.') {
        match t.get_mut(part).and_then(toml::Value::as_table_mut) {
            Some(next) => t = next,
            None => return,
        }
    }
    t.remove(last);
}

/// Sets the dotted table path `key` (making the tables on the way) to `value`.
fn set(root: &mut toml::Table, key: &str, value: toml::Value) {
    let (head, last) = key.rsplit_once('.').expect("a dotted key");
    let mut t = root;
    for part in head.split('.') {
        let slot = t
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if !slot.is_table() {
            *slot = toml::Value::Table(toml::Table::new());
        }
        t = slot.as_table_mut().expect("a table");
    }
    t.insert(last.to_string(), value);
}
