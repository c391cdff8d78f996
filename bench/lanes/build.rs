//! Generates the KR500 of `robots/` with `mod lanes` (4 lanes) into `OUT_DIR/kr500.rs`,
//! without the full harmonic model and single precision (the benchmark reads the top level
//! and `lanes`).

use std::path::{Path, PathBuf};

use dynsimp_codegen::output::write_file;
use dynsimp_codegen::Builder;

fn generate(out_dir: &Path) -> Result<(), String> {
    let kr500 = Path::new("../../robots/kuka_kr500_2mt.toml");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed={}", kr500.display());
    let generated = Builder::new(kr500)
        .cargo_metadata(false)
        .full_model(false)
        .single_precision(false)
        .lanes(4)
        .generate_code()
        .map_err(|e| e.to_string())?;
    write_file(&out_dir.join("kr500.rs"), generated.emitted.code.as_bytes())
        .map_err(|e| e.to_string())
}

fn main() {
    let Some(out_dir) = std::env::var_os("OUT_DIR").map(PathBuf::from) else {
        eprintln!("error: OUT_DIR is not set: this is cargo's build script of dynsimp-lanes-bench");
        std::process::exit(1);
    };
    if let Err(e) = generate(&out_dir) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
