//! The README against the code: the names its snippets use exist, its table of a generated
//! module's items lists every item of `generated/` in the modules that have it, its robot
//! TOML loads, its features are the crate's, and its command-line table and commands match
//! `dynsimp --help`.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use common::*;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn readme() -> String {
    std::fs::read_to_string(root().join("README.md")).expect("README.md")
}

/// The fenced blocks of `lang`, each dedented by its fence's indentation.
fn blocks(text: &str, lang: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut current: Option<(usize, String)> = None;
    for line in text.lines() {
        let indent = line.len() - line.trim_start().len();
        let trimmed = line.trim_start();
        match &mut current {
            None if trimmed == format!("```{lang}") => current = Some((indent, String::new())),
            Some(_) if trimmed == "```" => out.push(current.take().unwrap().1),
            Some((n, body)) => {
                body.push_str(line.get(*n..).unwrap_or(trimmed));
                body.push('\n');
            }
            None => {}
        }
    }
    out
}

/// The lines of the section whose heading starts with `heading`, up to the next heading.
fn section<'a>(text: &'a str, heading: &str) -> Vec<&'a str> {
    text.lines()
        .skip_while(|l| !l.starts_with(&format!("## {heading}")))
        .skip(1)
        .take_while(|l| !l.starts_with("## "))
        .collect()
}

/// The cells of the table rows (not the header or the rule) among `lines`.
fn table_rows(lines: &[&str]) -> Vec<Vec<String>> {
    let rows: Vec<Vec<String>> = lines
        .iter()
        .map(|l| l.trim())
        .filter(|l| l.starts_with('|'))
        .map(|l| {
            l.trim_matches('|')
                .split(" | ")
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect();
    rows.into_iter()
        .skip(1)
        .filter(|r| !r[0].starts_with("---"))
        .collect()
}

/// The text between backticks in `cell`.
fn quoted(cell: &str) -> Vec<&str> {
    cell.split('`').skip(1).step_by(2).collect()
}

fn identifier(text: &str) -> &str {
    let end = text
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(text.len());
    &text[..end]
}

/// The public items (fn, const, struct, enum, mod) a Rust source defines, by name.
fn public_items(source: &str) -> BTreeSet<String> {
    let mut items = BTreeSet::new();
    for line in source.lines() {
        let Some(rest) = line.trim_start().strip_prefix("pub ") else {
            continue;
        };
        for kind in ["const fn ", "fn ", "const ", "struct ", "enum ", "mod "] {
            if let Some(name) = rest.strip_prefix(kind) {
                items.insert(identifier(name).to_string());
                break;
            }
        }
    }
    items
}

const MODULES: [&str; 7] = [
    "mod",
    "exact",
    "harmonic",
    "full",
    "with_params",
    "f32",
    "constants",
];

/// For each module file name, the public items it has in any robot of `generated/`.
fn generated_items() -> BTreeMap<&'static str, BTreeSet<String>> {
    let mut all: BTreeMap<&str, BTreeSet<String>> = BTreeMap::new();
    for robot in std::fs::read_dir(root().join("generated")).unwrap() {
        let dir = robot.unwrap().path();
        for module in MODULES {
            if let Ok(text) = std::fs::read_to_string(dir.join(format!("{module}.rs"))) {
                all.entry(module).or_default().extend(public_items(&text));
            }
        }
    }
    all
}

/// The modules a row of the items table names: `top` is `mod.rs`, `same` the row above's.
fn row_modules(cell: &str, previous: &[&'static str]) -> Vec<&'static str> {
    if cell.starts_with("every module") {
        return MODULES[..6].to_vec();
    }
    if cell == "same" {
        return previous.to_vec();
    }
    cell.split(", ")
        .filter_map(|word| {
            let word = identifier(word.trim());
            match word {
                "top" => Some("mod"),
                _ => MODULES.iter().copied().find(|m| *m == word),
            }
        })
        .collect()
}

#[test]
fn the_items_table_lists_every_generated_item_where_it_is() {
    let text = readme();
    let rows = table_rows(&section(&text, "What a generated module holds"));
    assert!(rows.len() > 20, "the items table: {rows:?}");
    let generated = generated_items();
    let mut listed: BTreeSet<(&str, String)> = BTreeSet::new();
    let mut previous = Vec::new();
    for row in &rows {
        let modules = row_modules(&row[1], &previous);
        assert!(!modules.is_empty(), "no module in {row:?}");
        for item in quoted(&row[0]) {
            // `with_params::Params`, `Params::FILE`: the last name is the item
            let name = identifier(item.rsplit("::").next().unwrap());
            if name.is_empty() {
                continue; // `constants::*`
            }
            // `mod full` is opt-in (`--full`), so generated/ has none to check against
            for m in modules.iter().filter(|m| generated.contains_key(*m)) {
                assert!(
                    generated[m].contains(name),
                    "README lists `{name}` in {m}, which no robot of generated/ has there"
                );
                listed.insert((*m, name.to_string()));
            }
        }
        previous = modules;
    }
    for (m, items) in &generated {
        if *m == "constants" {
            continue; // named after the robot's parameters and lengths
        }
        // `K<n>`: the combined constants a file defines for itself (`constants::*` in the table)
        let combined = |n: &str| {
            n.len() > 1 && n.starts_with('K') && n[1..].bytes().all(|b| b.is_ascii_digit())
        };
        for name in items.iter().filter(|n| !combined(n)) {
            assert!(
                listed.contains(&(*m, name.clone())),
                "`{name}` of {m}.rs is missing from the README's items table"
            );
        }
    }
}

#[test]
fn coriolis_matrix_comes_with_its_bound_in_every_module_that_has_it() {
    for robot in std::fs::read_dir(root().join("generated")).unwrap() {
        let dir = robot.unwrap().path();
        let Ok(top) = std::fs::read_to_string(dir.join("mod.rs")) else {
            continue;
        };
        let has_c = public_items(&top).contains("coriolis_matrix");
        assert_eq!(
            has_c,
            public_items(&top).contains("CORIOLIS_ERROR_BOUND"),
            "{}",
            dir.display()
        );
        for module in ["with_params", "f32"] {
            let text = std::fs::read_to_string(dir.join(format!("{module}.rs"))).unwrap();
            assert_eq!(
                public_items(&text).contains("coriolis_matrix"),
                has_c,
                "{}/{module}.rs",
                dir.display()
            );
        }
    }
}

#[test]
fn the_snippets_use_names_that_exist() {
    let text = readme();
    let builder =
        public_items(&std::fs::read_to_string(root().join("codegen/src/builder.rs")).unwrap());
    let ur5 = public_items(&std::fs::read_to_string(root().join("generated/ur5/mod.rs")).unwrap());
    let rust = blocks(&text, "rust");
    assert!(rust.len() >= 2, "the build.rs and the include snippets");
    let mut methods = 0;
    let mut calls = 0;
    for block in &rust {
        if block.contains("Builder::new") {
            for call in block.split('.').skip(1) {
                let name = identifier(call);
                if call[name.len()..].starts_with('(') {
                    assert!(builder.contains(name), "Builder has no method `{name}`");
                    methods += 1;
                }
            }
        }
        for used in block.split("ur5::").skip(1) {
            let name = identifier(used);
            assert!(ur5.contains(name), "generated/ur5/mod.rs has no `{name}`");
            calls += 1;
        }
    }
    assert!(
        methods >= 3 && calls >= 3,
        "{methods} methods, {calls} calls"
    );
    // the settings named in prose
    let prose: String = text
        .split("Other `Builder` settings:")
        .nth(1)
        .and_then(|rest| rest.split("\n\n").next())
        .expect("the Builder settings paragraph")
        .to_string();
    for name in quoted(&prose).into_iter().filter(|n| !n.contains("::")) {
        assert!(builder.contains(name), "Builder has no method `{name}`");
    }
    for path in text.split("Builder::").skip(1) {
        let name = identifier(path);
        assert!(builder.contains(name), "Builder has no `{name}`");
    }
}

#[test]
fn the_crate_paths_named_exist() {
    let text = readme();
    let src = root().join("codegen/src");
    let mut checked = 0;
    for rest in text.split("dynsimp_codegen::").skip(1) {
        let path: Vec<&str> = rest
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':'))
            .next()
            .unwrap()
            .split("::")
            .collect();
        // a path through a type (`Builder::new`) is checked up to the type
        let end = path
            .iter()
            .position(|s| s.starts_with(|c: char| c.is_ascii_uppercase()))
            .map_or(path.len(), |i| i + 1);
        let path = &path[..end];
        let (name, modules) = path.split_last().unwrap();
        let file = match modules {
            [] => src.join("lib.rs"),
            [m] if src.join(format!("{m}.rs")).exists() => src.join(format!("{m}.rs")),
            [m] => src.join(m).join("mod.rs"),
            _ => panic!("a deeper path than the README uses: {path:?}"),
        };
        let source = std::fs::read_to_string(&file)
            .unwrap_or_else(|_| panic!("dynsimp_codegen::{}: no module", path.join("::")));
        let reexported = source
            .lines()
            .any(|l| l.starts_with("pub use") && l.contains(name));
        assert!(
            public_items(&source).contains(*name) || reexported,
            "dynsimp_codegen::{} is not in {}",
            path.join("::"),
            file.display()
        );
        checked += 1;
    }
    assert!(checked >= 2);
}

#[test]
fn the_robot_toml_loads_and_the_features_are_the_crates() {
    let text = readme();
    let tomls = blocks(&text, "toml");
    for block in &tomls {
        toml::from_str::<toml::Table>(block).unwrap_or_else(|e| panic!("{e}\n{block}"));
    }
    let robot = tomls
        .iter()
        .find(|b| b.contains("[urdf]"))
        .expect("a robot TOML with [urdf]");
    let table: toml::Table = toml::from_str(robot).unwrap();
    let urdf = table["urdf"]["file"].as_str().unwrap();
    let dir = scratch("readme_robot");
    std::fs::copy(root().join("robots").join(urdf), dir.join(urdf)).unwrap();
    let file = write(&dir, "robot.toml", robot);
    let model = ok(&["model", file.to_str().unwrap()]);
    assert!(model.contains("degrees of freedom"), "{model}");

    let manifest: toml::Table =
        toml::from_str(&std::fs::read_to_string(root().join("codegen/Cargo.toml")).unwrap())
            .unwrap();
    let features: BTreeSet<&str> = manifest["features"]
        .as_table()
        .unwrap()
        .keys()
        .map(String::as_str)
        .filter(|f| *f != "default")
        .collect();
    let rows = table_rows(&text.lines().collect::<Vec<_>>());
    let documented: BTreeSet<&str> = rows
        .iter()
        .filter(|r| r.len() == 3 && (r[1] == "on" || r[1].starts_with("with ")))
        .filter_map(|r| quoted(&r[0]).first().copied())
        .collect();
    assert_eq!(documented, features);
}

/// Every `--option` in `text` after the subcommand.
fn options(text: &str) -> Vec<&str> {
    text.split_whitespace()
        .map(|w| w.trim_matches(|c: char| c == '`' || c == ',' || c == '.'))
        .filter(|w| w.starts_with("--") && w.len() > 2)
        .map(|w| w.split('=').next().unwrap())
        .collect()
}

#[track_caller]
fn assert_has_option(subcommand: &str, option: &str) {
    let help = ok(&[subcommand, "--help"]);
    let found = help.match_indices(option).any(|(i, _)| {
        help[i + option.len()..]
            .chars()
            .next()
            .is_none_or(|c| !(c.is_ascii_alphanumeric() || c == '-'))
    });
    assert!(found, "`dynsimp {subcommand}` has no {option}:\n{help}");
}

#[test]
fn the_command_line_table_and_commands_match_the_help() {
    let text = readme();
    let rows = table_rows(&section(&text, "Command line"));
    let listed: BTreeSet<&str> = rows
        .iter()
        .map(|r| quoted(&r[0])[0].split_whitespace().next().unwrap())
        .collect();
    let help = ok(&["--help"]);
    let commands: BTreeSet<&str> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .map(|l| l.split_whitespace().next().unwrap())
        .filter(|c| *c != "help")
        .collect();
    assert_eq!(
        listed, commands,
        "the README's table against `dynsimp --help`"
    );
    for row in &rows {
        let subcommand = quoted(&row[0])[0].split_whitespace().next().unwrap();
        for option in options(&row.join(" ")) {
            assert_has_option(subcommand, option);
        }
    }
    for option in ["--kt", "--kp", "--g", "--split", "--box"] {
        assert!(text.contains(&format!("`{option}`")));
        assert_has_option("simplify", option);
    }
    // the commands of the shell blocks
    let mut commands_run = 0;
    for block in blocks(&text, "sh") {
        for line in block.lines() {
            let Some(rest) = line
                .split_once("--bin dynsimp -- ")
                .or_else(|| line.split_once("$D "))
                .map(|(_, r)| r)
            else {
                continue;
            };
            let subcommand = rest.split_whitespace().next().unwrap();
            for option in options(rest) {
                assert_has_option(subcommand, option);
            }
            commands_run += 1;
        }
    }
    assert!(commands_run >= 5, "{commands_run}");
}
