//! The generated code is diffed in code review: a change of values touches the tables, not
//! the bodies; the same structure prints the same way; the kernel lives in one file.

use std::path::{Path, PathBuf};

use dynsimp_codegen::emit::Files;
use dynsimp_codegen::pipeline::{simplify_file, ThresholdNames};
use dynsimp_codegen::{Builder, Options};

const KR500: &str = "../robots/kuka_kr500_2mt.toml";

mod common;
use common::scratch;

fn files(robot: &Path) -> Files {
    Builder::new(robot)
        .cargo_metadata(false)
        .generate_code()
        .unwrap_or_else(|e| panic!("{e}"))
        .emitted
        .files
}

/// The KR500 file with `text` changes, written as `kuka_kr500_2mt.toml` in `dir`.
fn kr500_with(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(KR500).unwrap();
    let path = dir.join("kuka_kr500_2mt.toml");
    std::fs::write(&path, edit(text)).unwrap();
    path
}

/// Link 6's mass + 5 kg: the `M = ` line of the sixth `[[links]]` table.
fn heavier_tool(text: String) -> String {
    let link6 = text
        .match_indices("\n[[links]]")
        .nth(5)
        .expect("six links")
        .0;
    let at = link6 + text[link6..].find("\nM = ").expect("link 6 has M") + 1;
    let end = at + text[at..].find('\n').unwrap();
    let m: f64 = text[at + 4..end].trim().parse().unwrap();
    format!("{}M = {}{}", &text[..at], m + 5.0, &text[end..])
}

/// What the top-level functions hold of the simplification, values aside: the parameters
/// dropped and the terms kept of `G` and `C` (the harmonic parts of the top level).
fn top_level_structure(robot: &Path) -> Vec<String> {
    // the Builder's defaults, through the same pipeline
    let s = simplify_file(robot, &Options::default(), ThresholdNames::OPTIONS)
        .unwrap()
        .simplified;
    let mut out = vec![
        format!("negligible M {:?}", s.negligible_m),
        format!("negligible H {:?}", s.negligible_h),
        format!("negligible friction {:?}", s.negligible_friction),
    ];
    for c in s.gravity.iter().chain(&s.coriolis) {
        let terms: Vec<String> = c
            .simplified
            .terms
            .iter()
            .map(|t| {
                let pieces: Vec<String> = t
                    .pieces
                    .iter()
                    .map(|p| format!("{}:{:?}", p.param, p.factor))
                    .collect();
                format!("{:?} {}", t.k, pieces.join(","))
            })
            .collect();
        out.push(terms.join(" | "));
    }
    out
}

/// The lines that differ between two texts of the same length, by number (1-based).
fn changed_lines(a: &str, b: &str) -> Vec<usize> {
    let (la, lb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    assert_eq!(
        la.len(),
        lb.len(),
        "the same structure should print the same number of lines"
    );
    (0..la.len())
        .filter(|&k| la[k] != lb[k])
        .map(|k| k + 1)
        .collect()
}

/// The item of `text` that line `n` (1-based) belongs to: the nearest line at or before it
/// that starts at the left margin and is not a closing bracket or an attribute.
fn item_of(text: &str, n: usize) -> &str {
    let lines: Vec<&str> = text.lines().collect();
    (0..n)
        .rev()
        .map(|k| lines[k])
        .find(|l| {
            !l.is_empty()
                && !l.starts_with(char::is_whitespace)
                && !l.starts_with(']')
                && !l.starts_with("#[")
                && !l.starts_with("///")
        })
        .unwrap_or("")
}

#[test]
fn a_heavier_tool_changes_the_tables_of_the_top_level_only() {
    let (a, b) = (scratch("a"), scratch("b"));
    let (ra, rb) = (kr500_with(&a, |t| t), kr500_with(&b, heavier_tool));
    assert_ne!(
        std::fs::read_to_string(&ra).unwrap(),
        std::fs::read_to_string(&rb).unwrap()
    );
    // the precondition: both simplifications drop and keep the same in the top level
    assert_eq!(top_level_structure(&ra), top_level_structure(&rb));
    let (fa, fb) = (files(&ra), files(&rb));
    let text = |f: &Files, name: &str| -> String {
        f.files
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, t)| t.clone())
            .unwrap()
    };
    let mut total = 0;
    // mod.rs: only the header's comment lines and the bound tables
    let (ta, tb) = (text(&fa, "mod.rs"), text(&fb, "mod.rs"));
    let changed = changed_lines(&ta, &tb);
    for &n in &changed {
        let line = tb.lines().nth(n - 1).unwrap();
        let item = item_of(&tb, n);
        assert!(
            line.starts_with("// ") || item.contains("_BOUND") || item.contains("BOUND_"),
            "mod.rs line {n} changed outside the header and the bound tables: `{line}` (in `{item}`)"
        );
    }
    total += changed.len();
    // constants.rs: only the values of named constants (the definitions of combined ones
    // read names, and do not change)
    let (ca, cb) = (text(&fa, "constants.rs"), text(&fb, "constants.rs"));
    let changed = changed_lines(&ca, &cb);
    for &n in &changed {
        let line = cb.lines().nth(n - 1).unwrap();
        assert!(
            line.starts_with("pub const ") && !line.starts_with("pub const K"),
            "constants.rs line {n}: `{line}` is not the value of a named constant"
        );
    }
    total += changed.len();
    assert!(
        total <= 60,
        "{total} lines of the top level changed for 5 kg on link 6 (at most 60)"
    );
    // the exact recursive code holds no value at all
    assert_eq!(text(&fa, "exact.rs"), text(&fb, "exact.rs"));
    eprintln!(
        "5 kg on link 6: {total} top-level lines changed (mod.rs + constants.rs, of {})",
        ta.lines().count() + ca.lines().count()
    );
}

/// Link 6's mass times `factor`.
fn tool_mass_times(factor: f64) -> impl Fn(String) -> String {
    move |text: String| {
        let link6 = text
            .match_indices("\n[[links]]")
            .nth(5)
            .expect("six links")
            .0;
        let at = link6 + text[link6..].find("\nM = ").expect("link 6 has M") + 1;
        let end = at + text[at..].find('\n').unwrap();
        let m: f64 = text[at + 4..end].trim().parse().unwrap();
        format!("{}M = {}{}", &text[..at], m * factor, &text[end..])
    }
}

/// A generated file without its `coriolis_matrix` function (doc comment and body).
fn without_coriolis(text: &str) -> String {
    let mut kept = Vec::new();
    let mut skipping = false;
    for line in text.lines() {
        if line.starts_with("pub fn coriolis_matrix") {
            skipping = true;
            // its doc comment lines came just before
            while kept.last().is_some_and(|l: &&str| l.starts_with("///")) {
                kept.pop();
            }
        }
        if !skipping {
            kept.push(line);
        }
        if skipping && line == "}" {
            skipping = false;
        }
    }
    kept.join("\n")
}

#[test]
fn a_new_negligible_set_renames_nothing_outside_the_top_level() {
    let (a, b) = (scratch("flip_a"), scratch("flip_b"));
    // link 6 half as heavy again: the mass matrix drops parameters of link 4 it kept
    let (ra, rb) = (kr500_with(&a, |t| t), kr500_with(&b, tool_mass_times(1.5)));
    assert_ne!(top_level_structure(&ra), top_level_structure(&rb));
    let (fa, fb) = (files(&ra), files(&rb));
    let text = |f: &Files, name: &str| -> String {
        f.files
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, t)| t.clone())
            .unwrap()
    };
    // the exact model reads the same names in the same order: not one line changes
    assert!(
        text(&fa, "exact.rs") == text(&fb, "exact.rs"),
        "exact.rs changed with the top level's negligible set"
    );
    // `with_params` keeps the simplified `C_s` (its `coriolis_matrix` follows the negligible
    // set, as the top level's does); nothing else of it changes
    assert!(
        without_coriolis(&text(&fa, "with_params.rs"))
            == without_coriolis(&text(&fb, "with_params.rs")),
        "with_params.rs changed outside coriolis_matrix with the top level's negligible set"
    );
    // the top level's combined constants are defined in constants.rs alone: no submodule
    // reads another file's numbers
    for (name, t) in &fb.files {
        if name != "mod.rs" && name != "constants.rs" {
            assert!(
                !t.contains("constants::K"),
                "{name} reads a combined constant of constants.rs"
            );
        }
    }
}

#[test]
fn comments_and_key_order_change_the_input_digest_only() {
    // one path for both, so that the header names the same file
    let dir = scratch("c");
    let ra = kr500_with(&dir, |t| t);
    let fa = files(&ra);
    let text_a = std::fs::read_to_string(&ra).unwrap();
    let rb = kr500_with(&dir, |t| {
        // a comment added, and two keys of a table swapped
        let t = t.replace(
            "[workspace] #",
            "# the box of the paper's Table II\n[workspace] #",
        );
        let v = t.find("\nvelocity = ").unwrap() + 1;
        let v_end = v + t[v..].find('\n').unwrap() + 1;
        let velocity = t[v..v_end].to_string();
        let without = format!("{}{}", &t[..v], &t[v_end..]);
        let p = without.find("\nposition = [[-185").unwrap() + 1;
        format!("{}{velocity}{}", &without[..p], &without[p..])
    });
    assert_ne!(text_a, std::fs::read_to_string(&rb).unwrap());
    let fb = files(&rb);
    assert_eq!(fa.files.len(), fb.files.len());
    for ((na, ta), (nb, tb)) in fa.files.iter().zip(&fb.files) {
        assert_eq!(na, nb);
        let changed = changed_lines(ta, tb);
        for n in changed {
            let line = tb.lines().nth(n - 1).unwrap();
            assert!(
                line.starts_with("// inputs:") && line.contains("sha256"),
                "{nb} line {n} changed: `{line}`"
            );
        }
    }
    // and twice the same input is the same bytes
    assert_eq!(fb.single, files(&rb).single);
}

#[test]
fn the_kernel_is_one_file_that_no_robot_repeats() {
    let robots = [
        "../robots/kuka_kr500_2mt.toml",
        "../robots/puma560.toml",
        "../robots/ur5.toml",
    ];
    let all: Vec<Files> = robots.iter().map(|r| files(Path::new(r))).collect();
    let kernel = &all[0].kernel;
    // a change of the kernel is a change of this one file, whatever the robots
    for f in &all {
        assert_eq!(&f.kernel, kernel);
        for (name, text) in &f.files {
            for marker in ["fn sincos_inline", "fn sincos_all", "fn mul_add"] {
                assert!(
                    !text.contains(marker),
                    "{name} repeats the kernel's `{marker}`"
                );
            }
        }
    }
    assert!(kernel.1.contains("fn sincos_all"));
    // the portable kernel is its own file, which the FMA robots do not read
    let portable = Builder::new(robots[1])
        .cargo_metadata(false)
        .fma(false)
        .generate_code()
        .unwrap()
        .emitted
        .files;
    assert_ne!(portable.kernel.0, kernel.0);
    assert!(!portable.kernel.1.contains("unsafe"));
    let top = &portable.files[0].1;
    assert!(top.contains(&format!("#[path = \"../{}\"]", portable.kernel.0)));
}
