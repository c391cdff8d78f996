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

#[test]
fn generated_dir_is_up_to_date() {
    let mut stale = Vec::new();
    for name in modules() {
        let path = root().join("generated").join(format!("{name}.rs"));
        match std::fs::read_to_string(&path) {
            Ok(checked_in) if checked_in == built(&name) => {}
            _ => stale.push(format!(
                "generated/{name}.rs is not up to date, run `{REFRESH}`"
            )),
        }
    }
    assert!(stale.is_empty(), "{}", stale.join("\n"));
}

#[test]
fn generated_dir_has_no_stray_file() {
    let modules = modules();
    let mut stray = Vec::new();
    for entry in std::fs::read_dir(root().join("generated")).expect("generated/ is readable") {
        let path = entry.expect("generated/ entry").path();
        let name = path.file_stem().unwrap_or_default().to_string_lossy();
        let known =
            path.extension().is_some_and(|x| x == "rs") && modules.iter().any(|n| *n == name);
        if !known {
            stray.push(path.display().to_string());
        }
    }
    assert!(
        stray.is_empty(),
        "{}: no robot of robots/ generates it; remove it and run `{REFRESH}`",
        stray.join(", ")
    );
}

#[test]
fn generation_is_deterministic() {
    for file in robot_files() {
        let first = Builder::new(&file)
            .cargo_metadata(false)
            .generate_code()
            .unwrap();
        let second = Builder::new(&file)
            .cargo_metadata(false)
            .generate_code()
            .unwrap();
        assert_eq!(
            first.emitted.code,
            second.emitted.code,
            "{}: two runs gave different bytes",
            file.display()
        );
        // and the build script's output is those bytes too
        assert!(
            built(&first.name) == first.emitted.code,
            "{}: OUT_DIR/{}.rs differs from Builder::generate_code()",
            file.display(),
            first.name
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
        assert!(
            !code.contains("#!["),
            "{name}: an inner attribute breaks include!"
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
        let kernel_end = code.find("pub const ROBOT").unwrap_or(0);
        let kernel = &code[..kernel_end];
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
        for forbidden in ["for ", "while ", "loop ", "unsafe"] {
            assert!(
                !code[kernel_end..].contains(forbidden),
                "{name}: `{forbidden}` in straight-line code"
            );
        }
    }
}
