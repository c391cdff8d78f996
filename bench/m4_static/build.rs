//! Writes the parent module the generated `f32.rs` expects (`super::kernel`, `super::DOF`,
//! the wrench types, `super::super::constants`), pointing at the robot folder `ROBOT_DIR`
//! (default: the KR500's checked-in folder).
use std::path::PathBuf;

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let dir = std::env::var("ROBOT_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| manifest.join("../../generated/kuka_kr500_2mt"));
    let dir = dir.canonicalize().expect("ROBOT_DIR exists");
    let kernel = dir.join("../kernel.rs").canonicalize().expect("kernel.rs");
    let mod_rs = std::fs::read_to_string(dir.join("mod.rs")).expect("mod.rs");
    let dof = mod_rs
        .lines()
        .find_map(|l| l.strip_prefix("pub const DOF: usize = ")?.strip_suffix(';'))
        .expect("DOF in mod.rs");
    let shim = format!(
        "pub mod robot {{\n\
         pub const DOF: usize = {dof};\n\
         #[derive(Debug, Clone, Copy, PartialEq, Eq)]\n\
         pub enum WrenchStatus {{ Regular, Damped, Invalid }}\n\
         #[derive(Debug, Clone, Copy, PartialEq)]\n\
         pub struct WrenchEstimate<F> {{ pub wrench: [F; 6], pub bound: [f64; 6], pub status: WrenchStatus }}\n\
         #[path = {kernel:?}] mod kernel;\n\
         #[path = {constants:?}] pub mod constants;\n\
         #[path = {f32:?}] pub mod f32;\n\
         }}\n",
        constants = dir.join("constants.rs"),
        f32 = dir.join("f32.rs"),
    );
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    std::fs::write(out.join("shim.rs"), shim).unwrap();
    println!("cargo:rerun-if-env-changed=ROBOT_DIR");
    for f in ["mod.rs", "f32.rs", "constants.rs", "../kernel.rs"] {
        println!("cargo:rerun-if-changed={}", dir.join(f).display());
    }
}
