//! The KR500's `torque` pruned to error budgets (0.1 %, 1 %, 5 % of each joint's largest
//! |Γ_i| over the workspace), compiled as a user compiles it: at a million states of the box
//! per budget (one in eight a vertex, one in eight on faces), its distance to the exact model
//! stays within its emitted `TORQUE_ERROR_BOUND`; the exact model (`mod exact`, budget 0) is
//! tied to the independent numeric reference first.

/// The independent numeric reference the generator's own tests use.
#[path = "../../../codegen/tests/common/reference.rs"]
mod reference;

use dynsimp_budget_variants::{kr500_0_1pct, kr500_1pct, kr500_5pct};
// every variant holds the same exact model and box; the first one's are used
use dynsimp_budget_variants::kr500_0_1pct as kr500;

const N: usize = 6;
const STATES: usize = 1_000_000;

type Vector = [f64; N];
type Torque = fn(&Vector, &Vector, &Vector) -> Vector;

/// A million states must be drawn in milliseconds, not in the time of a cryptographic
/// generator: a xorshift (the one the generator samples magnitudes with).
struct Fast(u64);

impl Fast {
    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn coin(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

fn draw(rng: &mut Fast, ranges: &[[f64; 2]; N], k: usize) -> Vector {
    std::array::from_fn(|i| {
        let [lo, hi] = ranges[i];
        let on_face = match k % 8 {
            0 => true,
            1 => rng.coin(0.4),
            _ => false,
        };
        if on_face {
            if rng.coin(0.5) {
                lo
            } else {
                hi
            }
        } else {
            lo + (hi - lo) * rng.unit()
        }
    })
}

/// The largest `|Γ_i − Γ_s,i| / bound_i` over `STATES` states, checking each against the
/// bound (plus the rounding of two f64 evaluations).
fn worst_ratio(name: &str, torque: Torque, bound: &Vector, seed: u64) -> f64 {
    let mut rng = Fast(0x9e37_79b9_7f4a_7c15 ^ seed);
    let mut worst: f64 = 0.0;
    for k in 0..STATES {
        let q = draw(&mut rng, &kr500::BOX_POSITION, k);
        let qd = draw(&mut rng, &kr500::BOX_VELOCITY, k);
        let qdd = draw(&mut rng, &kr500::BOX_ACCELERATION, k);
        let exact = kr500::exact::torque(&q, &qd, &qdd);
        let pruned = torque(&q, &qd, &qdd);
        for i in 0..N {
            let e = (pruned[i] - exact[i]).abs();
            let rounding = 1e-11 * (exact[i].abs() + 1.0);
            assert!(
                e <= bound[i] + rounding,
                "{name}: joint {}: |Γ − Γ_s| = {e} > bound {} at q {q:?} qd {qd:?} qdd {qdd:?}",
                i + 1,
                bound[i]
            );
            if bound[i] > 0.0 {
                worst = worst.max(e / bound[i]);
            }
        }
    }
    worst
}

#[test]
fn exact_torque_is_the_reference() {
    let robot =
        dynsimp_codegen::robot::load(std::path::Path::new("../../robots/kuka_kr500_2mt.toml"))
            .unwrap();
    let mut rng = Fast(15);
    for k in 0..1000 {
        let q = draw(&mut rng, &kr500::BOX_POSITION, k);
        let qd = draw(&mut rng, &kr500::BOX_VELOCITY, k);
        let qdd = draw(&mut rng, &kr500::BOX_ACCELERATION, k);
        let r = reference::rnea(&robot, &q, &qd, &qdd);
        let t = kr500::exact::torque(&q, &qd, &qdd);
        for i in 0..N {
            assert!(
                (t[i] - r[i]).abs() <= 1e-9 * (r[i].abs() + 1.0),
                "joint {}",
                i + 1
            );
        }
    }
}

#[test]
fn pruned_torques_stay_within_their_bounds_at_a_million_states() {
    let variants: [(&str, Torque, Vector); 3] = [
        (
            "0.1 %",
            kr500_0_1pct::torque,
            kr500_0_1pct::TORQUE_ERROR_BOUND,
        ),
        ("1 %", kr500_1pct::torque, kr500_1pct::TORQUE_ERROR_BOUND),
        ("5 %", kr500_5pct::torque, kr500_5pct::TORQUE_ERROR_BOUND),
    ];
    for (k, (name, torque, bound)) in variants.into_iter().enumerate() {
        let start = std::time::Instant::now();
        let worst = worst_ratio(name, torque, &bound, 100 + k as u64);
        eprintln!(
            "budget {name}: largest error / bound {worst:.3} at {STATES} states ({:.0} ms)",
            start.elapsed().as_secs_f64() * 1e3
        );
        // the pruning removed something: the bounds are not vacuous
        assert!(bound.iter().any(|&b| b > 0.0), "{name}: nothing pruned");
    }
}
