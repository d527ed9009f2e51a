//! The book's reference pages cannot drift from the binary: every flag of every subcommand's
//! `--help` is in its section of `docs/book/src/cli.md`, and every key of the scene schema (and
//! every value of a named choice) is in `docs/book/src/scene-format.md`.
//!
//! The schema is not listed here: it is walked through the binary, as a user would find it. A
//! stray key `zz` in a table makes the scene parser name the table's keys ("unknown field `zz`,
//! expected one of …"); a key whose value is a table, an array of tables, a tagged table or a
//! named choice answers a probe of that kind with its own keys, tags or values. So a key that
//! is added, renamed or removed in the schema shows here without editing this file.

use std::collections::BTreeSet;
use std::process::Command;

const CLI_PAGE: &str = "docs/book/src/cli.md";
const SCENE_PAGE: &str = "docs/book/src/scene-format.md";

fn read(path: &str) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn help(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_dusk"))
        .args(args)
        .output()
        .expect("run dusk");
    assert!(
        o.status.success(),
        "dusk {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The subcommands `dusk --help` lists (its `Commands:` block), `help` aside.
fn subcommands() -> Vec<String> {
    let text = help(&["--help"]);
    let block = text.split("Commands:").nth(1).expect("dusk --help lists its commands");
    let block = block.split("\n\n").next().unwrap_or("");
    block
        .lines()
        .filter(|l| l.starts_with("  ") && !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(str::to_owned)
        .collect()
}

/// The long flags of an option block: every `--name` that starts an option's line.
fn flags(help_text: &str) -> BTreeSet<String> {
    let options = help_text.split("Options:").nth(1).unwrap_or("");
    options
        .lines()
        .filter_map(|l| {
            let l = l.trim_start();
            let l = l.strip_prefix("-h, ").or_else(|| l.strip_prefix("-V, ")).unwrap_or(l);
            let l = l.split_once(", --").map_or(l, |(_, rest)| rest);
            let name = l.strip_prefix("--")?;
            let name: String = name
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
                .collect();
            (!name.is_empty()).then(|| format!("--{name}"))
        })
        .filter(|f| f != "--help" && f != "--version")
        .collect()
}

/// The text of a page's `## …` section whose heading names `dusk COMMAND`.
fn section<'a>(page: &'a str, command: &str) -> Option<&'a str> {
    let heading = format!("dusk {command}`");
    let start = page
        .lines()
        .position(|l| l.starts_with("## ") && l.contains(&heading))?;
    let offset: usize = page.lines().take(start).map(|l| l.len() + 1).sum();
    let rest = &page[offset..];
    let end = rest[3..].find("\n## ").map_or(rest.len(), |i| i + 3);
    Some(&rest[..end])
}

/// Whether `text` holds `flag` as a whole flag (`--seed` is not found in `--seeds`).
fn holds_flag(text: &str, flag: &str) -> bool {
    text.match_indices(flag).any(|(i, _)| {
        let next = text[i + flag.len()..].chars().next();
        !next.is_some_and(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    })
}

#[test]
fn every_flag_of_every_subcommand_is_in_its_cli_section() {
    let page = read(CLI_PAGE);
    let commands = subcommands();
    assert!(
        commands.len() >= 5,
        "too few subcommands found in `dusk --help`: {commands:?}"
    );
    let mut missing = Vec::new();
    for command in &commands {
        let Some(text) = section(&page, command) else {
            missing.push(format!("no section `## \\`dusk {command}\\`` in {CLI_PAGE}"));
            continue;
        };
        let found = flags(&help(&[command, "--help"]));
        assert!(!found.is_empty() || command == "help", "no flags parsed for {command}");
        for flag in found {
            if !holds_flag(text, &flag) {
                missing.push(format!("dusk {command} {flag}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "{CLI_PAGE} lacks (add them to the command's section):\n{}",
        missing.join("\n")
    );
}

/// One table on the way from the scene's root to a key: the key that holds it, whether the
/// key holds an array of such tables, and the tag that selects its variant (`type = "tent"`).
#[derive(Clone, Debug)]
struct Level {
    key: String,
    array: bool,
    tag: Option<(String, String)>,
}

/// The `--set` argument that puts `entry` (`name=value`) into the innermost table of `path`.
fn set_argument(path: &[Level], entry: &str) -> String {
    fn value(path: &[Level], entry: &str) -> String {
        let level = &path[0];
        let mut entries = Vec::new();
        if let Some((k, v)) = &level.tag {
            entries.push(format!("{k}=\"{v}\""));
        }
        if path.len() == 1 {
            entries.push(entry.to_owned());
        } else {
            entries.push(format!("{}={}", path[1].key, value(&path[1..], entry)));
        }
        let table = format!("{{{}}}", entries.join(","));
        if level.array { format!("[{table}]") } else { table }
    }
    match path.first() {
        None => entry.to_owned(),
        Some(first) => format!("{}={}", first.key, value(path, entry)),
    }
}

/// The scene parser's one-line complaint about the built-in scene with `entry` in `path`.
fn complaint(path: &[Level], entry: &str) -> String {
    let set = set_argument(path, entry);
    let o = Command::new(env!("CARGO_BIN_EXE_dusk"))
        .args(["probe", "--samples", "2", "--set", &set])
        .output()
        .expect("run dusk");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The names a complaint offers: "expected one of `a`, `b`", "expected `a` or `b`",
/// "expected `a`", or "(allowed are a, b)".
fn offered(message: &str) -> Vec<String> {
    if let Some(rest) = message.split("allowed are ").nth(1) {
        let list = rest.split(')').next().unwrap_or("");
        let list = list.rsplit_once(" in `").map_or(list, |(list, _)| list);
        return list
            .split(',')
            .map(|s| s.trim().trim_matches('"').to_owned())
            .filter(|s| !s.is_empty())
            .collect();
    }
    let Some(rest) = message.split("expected ").nth(1) else {
        return Vec::new();
    };
    let list = rest.rsplit_once(" in `").map_or(rest, |(list, _)| list);
    list.split('`').skip(1).step_by(2).map(str::to_owned).collect()
}

/// The schema as the binary shows it: every key as a dotted path (array entries without an
/// index) and, for named choices, the values allowed.
#[derive(Default)]
struct Schema {
    keys: BTreeSet<String>,
    values: BTreeSet<(String, String)>,
}

fn dotted(path: &[Level], key: &str) -> String {
    path.iter()
        .map(|l| l.key.as_str())
        .chain([key])
        .collect::<Vec<_>>()
        .join(".")
}

fn walk(path: &[Level], schema: &mut Schema) {
    let message = complaint(path, "zz=1");
    assert!(
        message.contains("unknown field `zz`"),
        "{}: a stray key was not refused with the table's keys: {message}",
        dotted(path, "")
    );
    for key in offered(&message) {
        let name = dotted(path, &key);
        if !schema.keys.insert(name.clone()) {
            continue;
        }
        let deeper = |array: bool, tag: Option<(String, String)>| {
            let mut p = path.to_vec();
            p.push(Level {
                key: key.clone(),
                array,
                tag,
            });
            p
        };
        let choice = complaint(path, &format!("{key}=\"zz\""));
        if choice.contains("unknown variant `zz`") || choice.contains("allowed are") {
            for v in offered(&choice) {
                schema.values.insert((name.clone(), v));
            }
        }
        for array in [false, true] {
            let entry = if array {
                format!("{key}=[{{zz=1}}]")
            } else {
                format!("{key}={{zz=1}}")
            };
            let inner = complaint(path, &entry);
            if inner.contains("unknown field `zz`") {
                walk(&deeper(array, None), schema);
                break;
            }
            if let Some(tag) = inner.split("missing field `").nth(1).and_then(|r| r.split('`').next()) {
                let probe = format!("{tag}=\"zz\"");
                let variants = complaint(&deeper(array, None), &probe);
                let tag_key = format!("{name}.{tag}");
                schema.keys.insert(tag_key.clone());
                for v in offered(&variants) {
                    schema.values.insert((tag_key.clone(), v.clone()));
                    walk(&deeper(array, Some((tag.to_owned(), v))), schema);
                }
                break;
            }
        }
    }
}

#[test]
fn every_scene_key_and_choice_is_on_the_scene_format_page() {
    let page = read(SCENE_PAGE);
    let mut schema = Schema::default();
    walk(&[], &mut schema);
    // The walk must have found the schema, not a changed message format.
    for known in [
        "render.spp",
        "atmosphere.constituent.density.scale_height_m",
        "light.kind",
    ] {
        assert!(
            schema.keys.contains(known),
            "the walk missed {known}: {:?}",
            schema.keys
        );
    }
    // A top-level table is a section: its keys are checked, not its name.
    let is_section = |k: &str| !k.contains('.') && schema.keys.iter().any(|o| o.starts_with(&format!("{k}.")));
    let mut missing: Vec<String> = schema
        .keys
        .iter()
        .filter(|k| !is_section(k))
        .filter(|k| !holds_key(&page, k))
        .map(|k| format!("key `{k}`"))
        .collect();
    missing.extend(
        schema
            .values
            .iter()
            .filter(|(_, v)| !page.contains(&format!("\"{v}\"")))
            .map(|(k, v)| format!("value \"{v}\" of `{k}`")),
    );
    assert!(
        missing.is_empty(),
        "{SCENE_PAGE} lacks (write each key as its full dotted path, each value quoted):\n{}",
        missing.join("\n")
    );
}

/// Whether the page names `key` as a whole dotted key (`render.seed` is not `render.seeds`).
fn holds_key(page: &str, key: &str) -> bool {
    page.match_indices(key).any(|(i, _)| {
        let before = page[..i].chars().next_back();
        let after = page[i + key.len()..].chars().next();
        let word = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '.';
        !before.is_some_and(word) && !after.is_some_and(word)
    })
}
