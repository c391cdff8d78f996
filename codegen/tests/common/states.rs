//! States drawn from a robot's workspace box.

use dynsimp_codegen::robot::{Range, Robot};
use rand::Rng;

/// Joint positions, velocities and accelerations.
pub type State = (Vec<f64>, Vec<f64>, Vec<f64>);

/// A state drawn uniformly from the robot's workspace box.
pub fn random_state<R: Rng>(robot: &Robot, rng: &mut R) -> State {
    let mut draw = |ranges: &[Range]| -> Vec<f64> {
        ranges
            .iter()
            .map(|r| {
                if r.lo < r.hi {
                    rng.gen_range(r.lo..=r.hi)
                } else {
                    r.lo
                }
            })
            .collect()
    };
    let ws = &robot.workspace;
    (
        draw(&ws.position),
        draw(&ws.velocity),
        draw(&ws.acceleration),
    )
}
