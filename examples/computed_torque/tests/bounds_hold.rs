//! The example run as its users run it, built with the rest of the workspace: it checks every
//! printed torque against the exact model and exits with 1 if a guaranteed bound does not hold.

use std::process::Command;

#[test]
fn every_bound_holds_at_the_demonstrated_states() {
    let out = Command::new(env!("CARGO_BIN_EXE_computed-torque"))
        .output()
        .expect("the example runs");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stdout}\n{stderr}");
    // it compared at least one state against the exact model
    assert!(stdout.contains("actual |τ − τ_s|"), "{stdout}");
}
