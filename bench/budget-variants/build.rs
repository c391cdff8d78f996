//! Generates the KR500 of `robots/` pruned to each error budget of [`BUDGETS`] (fractions of
//! each joint's largest |Γ_i| over the workspace) into `OUT_DIR/kr500_<tag>.rs`, without the
//! full harmonic model and single precision (what the tests and benchmarks read is `torque`,
//! `exact::torque` and the box).

use std::path::{Path, PathBuf};

use dynsimp_codegen::output::write_file;
use dynsimp_codegen::parallel::map_in_order;
use dynsimp_codegen::{Builder, ErrorBudget};

/// `(module tag, budget)`: `src/lib.rs` declares one module per entry.
const BUDGETS: [(&str, &str); 3] = [("0_1pct", "0.1%"), ("1pct", "1%"), ("5pct", "5%")];

fn generate(out_dir: &Path) -> Result<(), String> {
    let kr500 = Path::new("../../robots/kuka_kr500_2mt.toml");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed={}", kr500.display());
    let results = map_in_order(&BUDGETS, |(_, budget)| {
        let budget: ErrorBudget = budget.parse()?;
        Builder::new(kr500)
            .cargo_metadata(false)
            .full_model(false)
            .single_precision(false)
            .error_budget(budget)
            .generate_code()
            .map_err(|e| e.to_string())
    });
    for ((tag, _), generated) in BUDGETS.iter().zip(results) {
        let code = generated?.emitted.code;
        let path = out_dir.join(format!("kr500_{tag}.rs"));
        write_file(&path, code.as_bytes()).map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn main() {
    let Some(out_dir) = std::env::var_os("OUT_DIR").map(PathBuf::from) else {
        eprintln!(
            "error: OUT_DIR is not set: this is cargo's build script of dynsimp-budget-variants"
        );
        std::process::exit(1);
    };
    if let Err(e) = generate(&out_dir) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
