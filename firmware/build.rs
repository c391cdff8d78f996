//! Generates the robots' models into `OUT_DIR` with `dynsimp_codegen::Builder`, as any
//! firmware crate would, and puts the board's `memory.x` where the linker finds it.

use std::path::{Path, PathBuf};

/// The robots this image carries (paths relative to this crate).
const ROBOTS: [&str; 2] = [
    "../robots/kuka_kr500_2mt.toml",
    "../robots/franka_panda.toml",
];

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    for robot in ROBOTS {
        let generated = dynsimp_codegen::Builder::new(robot)
            .kt(0.03)
            .kp(0.01)
            // firmware needs neither the full harmonic model nor its compile time
            .full_model(false)
            .single_precision(true)
            .generate();
        if let Err(e) = generated {
            // the file, the field and what is wrong with it; cargo shows it and stops
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
    if let Some(board) = board() {
        install_memory_x(board, &out);
    }
}

/// The board of the image being built (a cargo feature), or `None` for the host check.
fn board() -> Option<&'static str> {
    let enabled = |feature: &str| std::env::var_os(format!("CARGO_FEATURE_{feature}")).is_some();
    if enabled("MPS2_AN386") {
        Some("mps2-an386")
    } else if enabled("MPS2_AN500") {
        Some("mps2-an500")
    } else {
        None
    }
}

/// cortex-m-rt's `link.x` includes `memory.x` from the linker's search path.
fn install_memory_x(board: &str, out: &Path) {
    let source = format!("memory/{board}.x");
    println!("cargo:rerun-if-changed={source}");
    if let Err(e) = std::fs::copy(&source, out.join("memory.x")) {
        eprintln!("error: {source}: cannot copy to OUT_DIR: {e}");
        std::process::exit(1);
    }
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
}
