//! The generated modules, as a firmware crate includes them: `build.rs` wrote them to
//! `OUT_DIR`; a controller uses `kr500::f32::torque` and so on.

#[allow(dead_code, unused_imports, clippy::all)]
pub mod kr500 {
    include!(concat!(env!("OUT_DIR"), "/kuka_kr500_2mt.rs"));
}

#[allow(dead_code, unused_imports, clippy::all)]
pub mod panda {
    include!(concat!(env!("OUT_DIR"), "/franka_panda.rs"));
}
