//! The KR500 with friction, shared by `tests/identification.rs` and
//! `examples/identification_claim.rs` (which includes this file by path).

use std::path::Path;

use dynsimp_codegen::params::BaseModel;
use dynsimp_codegen::pipeline;
use dynsimp_codegen::robot::{JointFriction, Robot};

/// The KR500 of its file, with friction of the size a 500 kg robot's gearboxes have
/// (ESTIMATED: the file has none).
pub fn kr500_with_friction() -> (Robot, BaseModel) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/kuka_kr500_2mt.toml");
    let mut robot = dynsimp_codegen::robot::load(&file).expect("robot");
    let fv = [40.0, 45.0, 30.0, 12.0, 10.0, 6.0];
    let fs = [90.0, 110.0, 70.0, 25.0, 20.0, 12.0];
    let off = [6.0, -9.0, 4.0, 2.0, -1.5, 1.0];
    robot.friction = (0..6)
        .map(|j| JointFriction {
            viscous: fv[j],
            coulomb: fs[j],
            offset: off[j],
        })
        .collect();
    let base = pipeline::derive_base_model(&robot).expect("base model");
    assert_eq!(
        base.friction.len(),
        18,
        "friction joins the base parameters"
    );
    (robot, base)
}
