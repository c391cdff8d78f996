//! Generates the models the image measures, with `dynsimp_codegen::Builder` as a firmware
//! crate would: the KR500 and the Panda with the defaults, the KR500 at the error budgets
//! 0.1 %, 1 % and 5 %, and the KR500 unsimplified (`k_t = k_p = 0`, recursive form: its
//! `f32` module is the exact model in single precision, which the default has no `f32` of).
//! Each goes to `OUT_DIR/<module>.rs` under the module name the image gives it, and the
//! linker script is passed to the link.

use std::path::{Path, PathBuf};

use dynsimp_codegen::{Builder, Form};

fn variants(robots: &Path) -> Vec<(&'static str, Builder)> {
    let kr500 = robots.join("kuka_kr500_2mt.toml");
    let panda = robots.join("franka_panda.toml");
    let base = |file: &Path| Builder::new(file).full_model(false).cargo_metadata(false);
    let budget =
        |b: &str| base(&kr500).error_budget(b.parse::<dynsimp_codegen::ErrorBudget>().unwrap());
    vec![
        ("kr500", base(&kr500)),
        ("panda", base(&panda)),
        ("kr500_budget_0_1", budget("0.1%")),
        ("kr500_budget_1", budget("1%")),
        ("kr500_budget_5", budget("5%")),
        (
            "kr500_unsimplified",
            base(&kr500).kt(0.0).kp(0.0).form(Form::Recursive),
        ),
    ]
}

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap());
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap());
    let robots = manifest.join("../../../robots");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=../link.x");
    println!("cargo:rerun-if-changed=../start.S");
    println!("cargo:rerun-if-changed={}", robots.display());
    println!(
        "cargo:rustc-link-arg-bins=-T{}",
        manifest.join("../link.x").display()
    );
    let variants = variants(&robots);
    let results = dynsimp_codegen::parallel::map_in_order(&variants, |(_, b)| b.generate_code());
    for ((module, _), generated) in variants.iter().zip(results) {
        let generated = generated.unwrap_or_else(|e| {
            eprintln!("error: {module}: {e}");
            std::process::exit(1)
        });
        let path = out.join(format!("{module}.rs"));
        dynsimp_codegen::output::write_file(&path, generated.emitted.code.as_bytes())
            .unwrap_or_else(|e| {
                eprintln!("error: {}: {e}", path.display());
                std::process::exit(1)
            });
    }
}
