//! The top level's `torque_derivatives` and `gravity_derivative` (parameters dropped) stay
//! within their stated bounds against `mod exact`'s at sampled states of the box, vertices
//! among them: the graphs the emitted code is lowered from, evaluated directly (the compiled
//! functions are checked against the numeric reference in the root package's tests).

use dynsimp_codegen::emit::Emitted;
use dynsimp_codegen::robot::{load, Range, StateBox};
use dynsimp_codegen::test_support;
use dynsimp_codegen::Builder;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn generate(robot: &str) -> Emitted {
    Builder::new(robot)
        .cargo_metadata(false)
        .full_model(false)
        .single_precision(false)
        .generate_code()
        .unwrap()
        .emitted
}

fn draw(rng: &mut StdRng, r: &[Range], vertex: bool) -> Vec<f64> {
    r.iter()
        .map(|r| match (vertex, rng.gen_bool(0.5)) {
            (true, true) => r.lo,
            (true, false) => r.hi,
            _ => rng.gen_range(r.lo..=r.hi),
        })
        .collect()
}

/// Largest `|top − exact| / bound` seen over `states` states, per function; panics where an
/// entry leaves its bound.
fn worst_fraction(e: &Emitted, b: &StateBox, states: usize, seed: u64) -> [f64; 2] {
    let graphs = test_support::derivative_graphs(e);
    let d = e.derivatives();
    let bounds = [&d.torque_derivatives.bound, &d.gravity_derivative.bound];
    let mut rng = StdRng::seed_from_u64(seed);
    let mut worst = [0.0f64; 2];
    for k in 0..states {
        let v = k % 4 == 0;
        let (q, qd, qdd) = (
            draw(&mut rng, &b.position, v),
            draw(&mut rng, &b.velocity, v),
            draw(&mut rng, &b.acceleration, v),
        );
        for f in 0..2 {
            let (Some(top), Some(exact)) = (&graphs[0][f], &graphs[1][f]) else {
                panic!("the derivatives take the recursive form");
            };
            let (x, y) = (top.eval(&q, &qd, &qdd), exact.eval(&q, &qd, &qdd));
            assert_eq!(x.len(), bounds[f].len());
            for (o, (a, c)) in x.iter().zip(&y).enumerate() {
                let err = (a - c).abs();
                let bound = bounds[f][o];
                assert!(
                    err <= bound + 1e-10 * (c.abs() + 1.0),
                    "function {f} entry {o}: {err} > {bound} at q {q:?} qd {qd:?} qdd {qdd:?}"
                );
                if bound > 0.0 {
                    worst[f] = worst[f].max(err / bound);
                }
            }
        }
    }
    worst
}

#[test]
fn simplified_derivatives_stay_within_their_bounds() {
    for file in [
        "../robots/kuka_kr500_2mt.toml",
        "../robots/franka_panda.toml",
        "../robots/kuka_kr500_2mt_track.toml",
        "../robots/puma560.toml",
    ] {
        let e = generate(file);
        let robot = load(std::path::Path::new(file)).unwrap();
        let d = e.derivatives();
        assert_eq!(d.forward_dynamics_derivatives, "exact");
        let worst = worst_fraction(&e, &robot.workspace, 4000, 7);
        // a bound of zero everywhere would make the sampling vacuous where parameters go
        if !d.torque_derivatives.parameters_dropped.is_empty() {
            assert!(d.torque_derivatives.largest_bound > 0.0, "{file}");
            assert_eq!(d.torque_derivatives.form, "simplified");
        }
        eprintln!("{file}: worst error / bound {worst:?}");
    }
}
