//! `generated/` is the checked-in copy of what `build.rs` writes into `OUT_DIR`, byte for
//! byte, and generation is deterministic.

use std::path::{Path, PathBuf};

use dynsimp_codegen::Builder;

const REFRESH: &str =
    "cargo run --release -p dynsimp-codegen --bin dynsimp -- generate robots/*.toml --out-dir generated";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The build script's output for this very build.
fn out_dir() -> &'static Path {
    Path::new(env!("OUT_DIR"))
}

/// The modules the build script generated: the `pub mod NAME {` lines of its `robots.rs`.
fn modules() -> Vec<String> {
    let index = std::fs::read_to_string(out_dir().join("robots.rs")).expect("OUT_DIR/robots.rs");
    index
        .lines()
        .filter_map(|l| l.strip_prefix("pub mod ")?.strip_suffix(" {"))
        .map(str::to_string)
        .collect()
}

/// What the build script wrote for `name`.
fn built(name: &str) -> String {
    let path = out_dir().join(format!("{name}.rs"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn robot_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("robots"))
        .expect("robots/ is readable")
        .map(|e| e.expect("robots/ entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_robot_has_a_module() {
    let modules = modules();
    assert_eq!(
        modules.len(),
        robot_files().len(),
        "robots/: {:?}, modules: {modules:?}",
        robot_files()
    );
    let mut sorted = modules.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(
        sorted.len(),
        modules.len(),
        "two robots share a name: {modules:?}"
    );
}

/// What the generator writes for each robot of `robots/`: its files under
/// `generated/<name>/` and the kernel beside them.
/// Generated once for all the tests of this file (it takes seconds per robot).
fn expected() -> &'static [(String, dynsimp_codegen::emit::Files, String)] {
    static EXPECTED: std::sync::OnceLock<Vec<(String, dynsimp_codegen::emit::Files, String)>> =
        std::sync::OnceLock::new();
    EXPECTED.get_or_init(|| {
        // side by side, as build.rs generates them
        dynsimp_codegen::parallel::map_in_order(&robot_files(), |file| {
            let g = Builder::new(file)
                .cargo_metadata(false)
                .generate_code()
                .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
            (g.name, g.emitted.files, g.emitted.code)
        })
    })
}

#[test]
fn generated_dir_is_up_to_date() {
    let generated = root().join("generated");
    let mut stale = Vec::new();
    let mut known: Vec<PathBuf> = Vec::new();
    for (name, files, _) in expected() {
        let dir = generated.join(name);
        known.push(dir.clone());
        for (file, text) in &files.files {
            let path = dir.join(file);
            if std::fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
                stale.push(format!("generated/{name}/{file}"));
            }
        }
        // nothing else in the robot's folder
        for entry in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
            let file = entry.file_name().to_string_lossy().into_owned();
            if !files.files.iter().any(|(f, _)| *f == file) {
                stale.push(format!("generated/{name}/{file} (no module writes it)"));
            }
        }
        let kernel = generated.join(&files.kernel.0);
        if std::fs::read_to_string(&kernel).ok().as_deref() != Some(files.kernel.1.as_str()) {
            stale.push(format!("generated/{}", files.kernel.0));
        }
        known.push(kernel);
    }
    for entry in std::fs::read_dir(&generated).expect("generated/ is readable") {
        let path = entry.expect("generated/ entry").path();
        if !known.contains(&path) {
            stale.push(format!(
                "{} (no robot of robots/ generates it)",
                path.display()
            ));
        }
    }
    assert!(
        stale.is_empty(),
        "not up to date, run `{REFRESH}`:\n{}",
        stale.join("\n")
    );
}

#[test]
fn the_single_file_holds_every_file_byte_for_byte() {
    for (name, files, _) in expected() {
        let single = built(name);
        for (file, text) in &files.files[1..] {
            let module = file.trim_end_matches(".rs");
            assert!(
                single.contains(&format!("pub mod {module} {{\n{text}}}\n")),
                "{name}: OUT_DIR/{name}.rs does not hold generated/{name}/{file} as `pub mod {module}`"
            );
        }
        assert!(
            single.contains(&format!("mod kernel {{\n{}}}\n", files.kernel.1)),
            "{name}: OUT_DIR/{name}.rs does not hold the kernel"
        );
        // the top level: mod.rs up to its declarations of the files
        let top = &files.files[0].1;
        let top = &top[..top.find("#[path = ").expect("mod.rs declares the kernel")];
        assert!(single.starts_with(top), "{name}: the top level differs");
    }
}

#[test]
fn generation_is_deterministic() {
    // two runs in two processes: the build script's (its robots generated side by side, in
    // whatever order the threads took them) and this test's
    for (file, (name, _, first)) in robot_files().iter().zip(expected()) {
        assert!(
            built(name) == *first,
            "{}: OUT_DIR/{name}.rs differs from Builder::generate_code() run again",
            file.display()
        );
    }
}

#[test]
fn generated_code_is_self_describing() {
    for name in modules() {
        let code = built(&name);
        assert!(
            code.starts_with("// @generated"),
            "{name}: no @generated header"
        );
        // inner attributes are fine inside `pub mod x { … }`, not at the top of the file
        let top_level = &code[..code.find("\nmod kernel {").unwrap_or(code.len())];
        assert!(
            !top_level.contains("#!["),
            "{name}: an inner attribute at the top level breaks include!"
        );
        for item in [
            "pub fn mass_matrix(",
            "pub fn h_vector(",
            "pub fn torque(",
            "pub fn mass_matrix_and_h_vector(",
            "mod kernel",
            "pub mod exact",
            "pub mod harmonic",
            "pub mod f32",
            "pub const TORQUE_ERROR_BOUND",
        ] {
            assert!(code.contains(item), "{name}: no `{item}`");
        }
        // the code itself, comments aside
        let code: String = built(&name)
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n");
        for forbidden in [
            "std::", "alloc::", "Vec<", "Box<", "panic!", ".unwrap(", ".expect(",
        ] {
            assert!(
                !code.contains(forbidden),
                "{name}: `{forbidden}` in no_std code"
            );
        }
        // the model functions are straight-line and safe; only the kernel loops (over the
        // joints, with iterators) and calls the FMA intrinsic (where the build targets FMA)
        let kernel_start = code.find("\nmod kernel {").expect("the kernel module");
        let kernel_end = kernel_start
            + code[kernel_start..]
                .find("\npub mod constants {")
                .expect("the constants after the kernel");
        let kernel = &code[kernel_start..kernel_end];
        // every `unsafe` is under a `cfg` that compiles it only where the CPU has what its
        // intrinsics need: the nearest `cfg` before it, on its function or on its block
        for (at, _) in kernel.match_indices("unsafe") {
            let cfg = kernel[..at].rfind("#[cfg(").unwrap_or(0);
            assert!(
                kernel[cfg..]
                    .starts_with(r#"#[cfg(all(target_arch = "x86_64", target_feature = "fma""#)
                    && kernel[cfg..at].matches(" fn ").count() <= 1,
                "{name}: an `unsafe` in the kernel outside the FMA code under its cfg"
            );
        }
        // the stacked regressors loop over the samples they are given, with iterators that
        // cannot index out of bounds; they are cut out of the straight-line check
        let mut straight = format!("{}{}", &code[..kernel_start], &code[kernel_end..]);
        for stacked in ["fn regressor_stacked(", "fn regressor_reduced_stacked("] {
            let start = straight
                .find(stacked)
                .unwrap_or_else(|| panic!("{name}: no `{stacked}`"));
            let end = start + straight[start..].find("\n}\n").expect("the function's end");
            let body = straight[start..end].to_string();
            assert_eq!(
                body.matches("for ").count(),
                1,
                "{name}: {stacked} loops once"
            );
            assert!(
                body.contains(".iter_mut().zip("),
                "{name}: {stacked} by iterators"
            );
            let after_signature = &body[body.find(") -> usize {").expect("signature")..];
            assert!(!after_signature.contains('['), "{name}: {stacked} indexes");
            straight.replace_range(start..end, "");
        }
        for forbidden in ["for ", "while ", "loop ", "unsafe"] {
            assert!(
                !straight.contains(forbidden),
                "{name}: `{forbidden}` in straight-line code"
            );
        }
    }
}
