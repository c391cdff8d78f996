//! Generates the KR500's model into `OUT_DIR`, as any controller crate would: dynsimp-codegen
//! is a build-dependency, and `src/model.rs` includes the result.

fn main() {
    let generated = dynsimp_codegen::Builder::new("../../robots/kuka_kr500_2mt.toml")
        .kt(0.03)
        .kp(0.01)
        // what a controller compiles: neither the full harmonic model nor single precision
        .full_model(false)
        .single_precision(false)
        .generate();
    if let Err(e) = generated {
        // the file, the field and what is wrong with it; cargo shows it and stops
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
