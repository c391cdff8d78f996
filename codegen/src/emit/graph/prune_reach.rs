//! How far node removal can go at all (an opt-in probe, `--ignored`): the greedy of
//! [`Graph::prune`] with each set judged by its largest error at sampled states of the box
//! instead of its proven bound. Sampling only bounds the true error from below, so no proof
//! could let the pruning do better than this with the same moves. It measures how much the
//! proof costs, and whether a target is within reach of the moves at all. The set the
//! samples let through is checked at 10⁵ other states (a sampled set that fails there was
//! judged on too few states), and the longest dependency chain of each program is printed,
//! since that chain, not the operation count, bounds the time of one call.
//!
//! `cargo test --release -p dynsimp-codegen --lib what_node_removal_can_reach -- --ignored --nocapture`
//! (`DYNSIMP_REACH_STATES=N` for another number of judging states, 3000 by default;
//! `DYNSIMP_REACH_RESTARTS=N` for N more greedy runs with the ranking perturbed at random)

use super::{node_of, Graph, Id, Node};
use crate::interval::Interval;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Every node's value at one state with the `removed` nodes as zero.
fn values_without(g: &Graph, inputs: &[f64], removed: &[bool], v: &mut Vec<f64>) {
    v.clear();
    for (id, n) in g.nodes.iter().enumerate() {
        let x = if removed[id] {
            0.0
        } else {
            match *n {
                Node::Const(b) => f64::from_bits(b),
                Node::Named(k) => g.consts[k].value,
                Node::Input(k) => inputs[k],
                Node::Sin(x) => v[x].sin(),
                Node::Cos(x) => v[x].cos(),
                Node::Add(a, b) => v[a] + v[b],
                Node::Sub(a, b) => v[a] - v[b],
                Node::Mul(a, b) => v[a] * v[b],
            }
        };
        v.push(x);
    }
}

fn output(v: &[f64], o: Id) -> f64 {
    if o & 1 == 1 {
        -v[node_of(o)]
    } else {
        v[node_of(o)]
    }
}

/// The outputs at each state, nothing removed.
fn exact_outputs(g: &Graph, outs: &[Id], states: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let none = vec![false; g.nodes.len()];
    let mut v = Vec::new();
    states
        .iter()
        .map(|s| {
            values_without(g, s, &none, &mut v);
            outs.iter().map(|&o| output(&v, o)).collect()
        })
        .collect()
}

/// The largest error of each output over `states` with `removed` taken out.
fn sampled_errors(
    g: &Graph,
    outs: &[Id],
    states: &[Vec<f64>],
    exact: &[Vec<f64>],
    removed: &[bool],
) -> Vec<f64> {
    let mut v = Vec::new();
    let mut e = vec![0.0f64; outs.len()];
    for (s, x) in states.iter().zip(exact) {
        values_without(g, s, removed, &mut v);
        for (i, &o) in outs.iter().enumerate() {
            e[i] = e[i].max((output(&v, o) - x[i]).abs());
        }
    }
    e
}

/// `count` states of the box in the order of `g`'s inputs: with `rate_vertices`, the rates at
/// vertices and the positions uniform (at a vertex one time in four); otherwise every input
/// uniform, at a vertex one time in two.
fn draw_states(
    g: &Graph,
    range_of: &dyn Fn(&str) -> Interval,
    rng: &mut StdRng,
    count: usize,
    rate_vertices: bool,
) -> Vec<Vec<f64>> {
    (0..count)
        .map(|s| {
            g.inputs
                .iter()
                .map(|name| {
                    let r = range_of(name);
                    let vertex = match rate_vertices {
                        true => name.starts_with("qd") || s % 4 == 0,
                        false => s % 2 == 0,
                    };
                    match (vertex, rng.gen_bool(0.5)) {
                        (true, true) => r.lo(),
                        (true, false) => r.hi(),
                        _ => rng.gen_range(r.lo()..=r.hi()),
                    }
                })
                .collect()
        })
        .collect()
}

#[test]
#[ignore = "a probe of about ten seconds; see the module's docs"]
fn what_node_removal_can_reach() {
    use crate::emit::budget::largest_magnitudes;
    let robot = crate::robot::load(std::path::Path::new("../robots/kuka_kr500_2mt.toml")).unwrap();
    let model = crate::model::Model::derive(&robot).unwrap();
    let base = crate::params::base_model(&robot, model).unwrap();
    let rec = crate::emit::recursive::Recursive::new(&robot, base.values.clone());
    let mut g0 = Graph::default();
    let outs0 = rec.newton_euler(&mut g0, true);
    let (g, outs) = g0.without_identities(&outs0);
    let b = &robot.workspace;
    let interval = |name: &str| crate::emit::forms::input_range(b, name);
    let ranges = g.affine_ranges(&g.ranges(&interval));
    let budget: Vec<f64> = largest_magnitudes(&g, &outs, b)
        .iter()
        .map(|m| 0.01 * m)
        .collect();
    let mut rng = StdRng::seed_from_u64(1);
    // States in the order of the graph's inputs. The errors are linear in q̈ and quadratic in
    // q̇, so the greedy judges at states with the rates at vertices (the positions uniform,
    // at a vertex one time in four): 600 uniform states, one in four a vertex, let through
    // sets whose errors at other states reached 1.56 times the budget.
    let count: usize = std::env::var("DYNSIMP_REACH_STATES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000);
    let states = draw_states(&g, &interval, &mut rng, count, true);
    let none = vec![false; g.nodes.len()];
    let exact = exact_outputs(&g, &outs, &states);
    let mut seen = Vec::new();
    let exact_ops = g.live_ops(&outs, &g.zeros(&none), &mut seen);

    // the proven pruning, and its errors at the samples (which its bounds must cover)
    let proven = g.prune(&outs, &ranges, &budget);
    let proven_ops = g.live_ops(&outs, &g.zeros(&proven.removed), &mut seen);
    let proven_seen = sampled_errors(&g, &outs, &states, &exact, &proven.removed);
    for (s, bound) in proven_seen.iter().zip(&proven.bounds) {
        assert!(
            s <= bound,
            "sampled error {s} over the proven bound {bound}"
        );
    }

    // the same greedy, each step judged by the sampled errors; then restarts with the ranking
    // perturbed, since one greedy order need not be the best
    let judge = Judge {
        g: &g,
        outs: &outs,
        states: &states,
        exact: &exact,
        budget: &budget,
    };
    let (removed, live) = judge.greedy(exact_ops, None);
    let restarts: usize = std::env::var("DYNSIMP_REACH_RESTARTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let mut noise = StdRng::seed_from_u64(3);
    let best_restart = (0..restarts)
        .map(|_| judge.greedy(exact_ops, Some(&mut noise)).1)
        .min();
    let ratio = |a: &[f64], b: &[f64]| -> Vec<String> {
        a.iter()
            .zip(b)
            .map(|(x, y)| match *y {
                0.0 => format!("{x}/0"),
                _ => format!("{:.2}", x / y),
            })
            .collect()
    };
    let sampled_set_bounds = g.removal_errors(&ranges, &removed);
    // the set the samples let through, checked at states it was not chosen on
    let other = draw_states(&g, &interval, &mut StdRng::seed_from_u64(2), 100_000, false);
    let other_exact = exact_outputs(&g, &outs, &other);
    let other_seen = sampled_errors(&g, &outs, &other, &other_exact, &removed);
    // the longest dependency chain (what bounds the time of one call), lowered as emitted
    let latency = |set: &[bool]| {
        let mut t = Graph::default();
        let o = g.pruned_into(&mut t, &outs, set);
        let (r, ro) = t.reassociated(&o);
        r.latency(&ro)
    };
    eprintln!("KR500 torque at a budget of 1 % (graph operations, before lowering):");
    eprintln!(
        "  exact, identities removed: {exact_ops}; latency {} cycles",
        latency(&none)
    );
    eprintln!(
        "  proven pruning: {proven_ops}; latency {} cycles; its errors seen / its bounds: {:?}",
        latency(&proven.removed),
        ratio(&proven_seen, &proven.bounds)
    );
    eprintln!(
        "  judged by {count} states: {live}; latency {} cycles; its errors at 10⁵ other \
         states / the budget: {:?}; its proven bounds / the budget: {:?}",
        latency(&removed),
        ratio(&other_seen, &budget),
        ratio(
            &outs
                .iter()
                .map(|&o| sampled_set_bounds[node_of(o)])
                .collect::<Vec<_>>(),
            &budget
        )
    );
    if let Some(best) = best_restart {
        eprintln!("  best of {restarts} greedy runs with the ranking perturbed: {best}");
    }
    assert!(proven_ops < exact_ops);
}

/// What the sampled greedy judges with.
struct Judge<'a> {
    g: &'a Graph,
    outs: &'a [Id],
    states: &'a [Vec<f64>],
    exact: &'a [Vec<f64>],
    budget: &'a [f64],
}

impl Judge<'_> {
    fn errors(&self, removed: &[bool]) -> Vec<f64> {
        sampled_errors(self.g, self.outs, self.states, self.exact, removed)
    }

    fn fits(&self, e: &[f64]) -> bool {
        e.iter().zip(self.budget).all(|(x, y)| x <= y)
    }

    /// The greedy of [`Graph::prune`] with each set judged by its errors at the states; with
    /// `noise`, each candidate's rank multiplied by a random factor in `[e⁻¹, e]`. The set
    /// removed and its operations.
    fn greedy(&self, exact_ops: usize, mut noise: Option<&mut StdRng>) -> (Vec<bool>, usize) {
        let g = self.g;
        let mut seen = Vec::new();
        let mut removed = vec![false; g.nodes.len()];
        let mut live = exact_ops;
        loop {
            let zero = g.zeros(&removed);
            g.live_ops(self.outs, &zero, &mut seen);
            let computed = seen.clone();
            let current = self.errors(&removed);
            let mut ranked: Vec<(f64, usize)> = Vec::new();
            for n in 0..g.nodes.len() {
                if !computed[n] || zero[n] || !g.candidate(n) {
                    continue;
                }
                removed[n] = true;
                let after = g.live_ops(self.outs, &g.zeros(&removed), &mut seen);
                let e = self.errors(&removed);
                removed[n] = false;
                if after < live && self.fits(&e) {
                    let cost = e
                        .iter()
                        .zip(&current)
                        .zip(self.budget)
                        .map(|((x, c), y)| (x - c).max(0.0) / (y - c).max(f64::MIN_POSITIVE))
                        .fold(0.0, f64::max);
                    let factor = noise
                        .as_deref_mut()
                        .map_or(1.0, |r| r.gen_range(-1.0f64..=1.0).exp());
                    ranked.push(((live - after) as f64 / cost.max(1e-12) * factor, n));
                }
            }
            ranked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            let mut accepted = 0;
            for &(_, n) in &ranked {
                removed[n] = true;
                let after = g.live_ops(self.outs, &g.zeros(&removed), &mut seen);
                if after < live && self.fits(&self.errors(&removed)) {
                    live = after;
                    accepted += 1;
                } else {
                    removed[n] = false;
                }
            }
            if accepted == 0 {
                return (removed, live);
            }
        }
    }
}
