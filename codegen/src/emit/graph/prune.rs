//! Interval pruning of the recursive computation: nodes of the graph whose proven effect on
//! the outputs fits in an error budget are replaced by zero, and what then folds away (a sum
//! with a zero term is its other term, a product with a zero factor is zero, operands read
//! by nothing else) is not computed.
//!
//! Soundness. Let `x_n` be a node's exact value and `x̃_n` the value the pruned program
//! computes (in exact arithmetic; the folding `x + 0 = x`, `0 · x = 0` and the re-association
//! of sums are exact there). A forward pass bounds `e_n ≥ |x̃_n − x_n|` for every node over
//! the box, by the triangle inequality at each operation: a removed node has `x̃_n = 0`, so
//! `e_n = mag [x_n]`; a sum has `e ≤ e_a + e_b`; a product `x̃_a x̃_b − x_a x_b = x_a δ_b +
//! x_b δ_a + δ_a δ_b` has `e ≤ mag[x_a] e_b + mag[x_b] e_a + e_a e_b`; `sin`, `cos` are
//! 1-Lipschitz. `[x_n]` is the node's interval enclosure over the box, and every bound is
//! rounded upward. A node the pruned program computes as identically zero also has `e_n ≤
//! mag [x_n]`, the smaller of the two is kept. The pass runs over the original graph with the
//! whole set of removed nodes at once, so the way one removal travels through later nodes,
//! and removals meeting in one product (the `e_a e_b` term), are accounted for; the bound of
//! an output is its `e`.
//!
//! The greedy step ranks candidates by the operations their removal saves per unit of bound
//! it costs, with the cost linearised (the node's magnitude times the sensitivity of each
//! output to it, from a reverse pass over the same magnitudes), and accepts a candidate only
//! when the forward pass of the enlarged set stays within the budget: the ranking is a
//! heuristic, the acceptance is the proof.

use super::{node_of, Graph, Id, Node};
use crate::interval::{add_up, mul_up, Interval};

/// What pruning to a budget chose: the nodes replaced by zero and the proven bound per output.
#[derive(Debug, Clone, PartialEq)]
pub struct Pruning {
    pub removed: Vec<bool>,
    pub bounds: Vec<f64>,
}

impl Graph {
    /// The interval enclosure of every node over the input ranges.
    pub fn ranges(&self, inputs: &dyn Fn(&str) -> Interval) -> Vec<Interval> {
        let mut r = vec![Interval::ZERO; self.nodes.len()];
        for (id, n) in self.nodes.iter().enumerate() {
            r[id] = match *n {
                Node::Const(b) => Interval::point(f64::from_bits(b)),
                Node::Named(k) => Interval::point(self.consts[k].value),
                Node::Input(k) => inputs(&self.inputs[k]),
                Node::Sin(x) => r[x].sin(),
                Node::Cos(x) => r[x].cos(),
                Node::Add(a, b) => r[a] + r[b],
                Node::Sub(a, b) => r[a] - r[b],
                Node::Mul(a, b) if a == b => r[a].sqr(),
                Node::Mul(a, b) => r[a] * r[b],
            };
        }
        r
    }

    /// Which nodes the pruned program computes as identically zero: the removed ones, products
    /// with a zero factor, sums of two zeros.
    pub(super) fn zeros(&self, removed: &[bool]) -> Vec<bool> {
        let mut z = removed.to_vec();
        for (id, n) in self.nodes.iter().enumerate() {
            z[id] = z[id]
                || match *n {
                    Node::Const(b) => f64::from_bits(b) == 0.0,
                    Node::Mul(a, b) => z[a] || z[b],
                    Node::Add(a, b) | Node::Sub(a, b) => z[a] && z[b],
                    _ => false,
                };
        }
        z
    }

    /// Upper bounds of `|x̃_n − x_n|` for every node (see the module's soundness argument).
    pub fn removal_errors(&self, ranges: &[Interval], removed: &[bool]) -> Vec<f64> {
        let zero = self.zeros(removed);
        let mut e = vec![0.0f64; self.nodes.len()];
        for (id, n) in self.nodes.iter().enumerate() {
            let propagated = match *n {
                Node::Const(_) | Node::Named(_) | Node::Input(_) => 0.0,
                Node::Sin(x) | Node::Cos(x) => e[x],
                Node::Add(a, b) | Node::Sub(a, b) => add_up(e[a], e[b]),
                Node::Mul(a, b) => {
                    let (ma, mb) = (ranges[a].mag(), ranges[b].mag());
                    add_up(
                        add_up(mul_up(ma, e[b]), mul_up(mb, e[a])),
                        mul_up(e[a], e[b]),
                    )
                }
            };
            // x̃ = 0 where removed (the whole value is the error), and where the zeros make
            // the node identically zero the value's magnitude bounds the error too
            e[id] = if removed[id] {
                ranges[id].mag()
            } else if zero[id] {
                propagated.min(ranges[id].mag())
            } else {
                propagated
            };
        }
        e
    }

    /// Operations (additions, subtractions, products) the pruned program computes for
    /// `outputs`: zero nodes are not computed, and a sum with one zero term is its other term.
    pub(super) fn live_ops(&self, outputs: &[Id], zero: &[bool], seen: &mut Vec<bool>) -> usize {
        seen.clear();
        seen.resize(self.nodes.len(), false);
        let mut stack: Vec<usize> = outputs.iter().map(|&o| node_of(o)).collect();
        let mut count = 0;
        while let Some(n) = stack.pop() {
            if zero[n] || seen[n] {
                continue;
            }
            seen[n] = true;
            match self.nodes[n] {
                Node::Sin(x) | Node::Cos(x) => stack.push(x),
                Node::Add(a, b) | Node::Sub(a, b) => {
                    if !zero[a] && !zero[b] {
                        count += 1;
                    }
                    stack.push(a);
                    stack.push(b);
                }
                Node::Mul(a, b) => {
                    count += 1;
                    stack.push(a);
                    stack.push(b);
                }
                Node::Const(_) | Node::Named(_) | Node::Input(_) => {}
            }
        }
        count
    }

    /// Whether removing node `n` is a move: an operation, a constant other than 0 and ±1 (a
    /// parameter value, or a geometric constant, everywhere it occurs), or a velocity or
    /// acceleration input. Joint positions and their sines and cosines stay.
    pub(super) fn candidate(&self, n: usize) -> bool {
        match self.nodes[n] {
            Node::Add(..) | Node::Sub(..) | Node::Mul(..) => true,
            Node::Const(_) | Node::Named(_) => {
                let x = self.node_constant(n).unwrap_or(0.0);
                x != 0.0 && x != 1.0
            }
            Node::Input(k) => self.inputs[k].starts_with("qd"),
            Node::Sin(_) | Node::Cos(_) => false,
        }
    }

    /// Sensitivity of output `o` to each node: `∂|x̃_o|/∂|x̃_n|` in the magnitude model of
    /// `removal_errors` (reverse accumulation), for ranking only.
    fn sensitivities(&self, ranges: &[Interval], err: &[f64], o: Id) -> Vec<f64> {
        let mut s = vec![0.0f64; self.nodes.len()];
        s[node_of(o)] = 1.0;
        for n in (0..self.nodes.len()).rev() {
            let w = s[n];
            if w == 0.0 {
                continue;
            }
            match self.nodes[n] {
                Node::Sin(x) | Node::Cos(x) => s[x] += w,
                Node::Add(a, b) | Node::Sub(a, b) => {
                    s[a] += w;
                    s[b] += w;
                }
                Node::Mul(a, b) => {
                    s[a] += w * (ranges[b].mag() + err[b]);
                    s[b] += w * (ranges[a].mag() + err[a]);
                }
                Node::Const(_) | Node::Named(_) | Node::Input(_) => {}
            }
        }
        s
    }

    /// The cheapest pruning found whose proven bound stays within `budget` (per output),
    /// greedily by operations saved per unit of (linearised) bound, each step proven by the
    /// forward pass. A budget of zero removes nothing that is not identically zero.
    pub fn prune(&self, outputs: &[Id], ranges: &[Interval], budget: &[f64]) -> Pruning {
        let n_nodes = self.nodes.len();
        let mut removed = vec![false; n_nodes];
        let mut err = self.removal_errors(ranges, &removed);
        let out_err =
            |err: &[f64]| -> Vec<f64> { outputs.iter().map(|&o| err[node_of(o)]).collect() };
        let fits = |b: &[f64]| b.iter().zip(budget).all(|(x, y)| x <= y);
        let mut seen = Vec::new();
        loop {
            let zero = self.zeros(&removed);
            let live = self.live_ops(outputs, &zero, &mut seen);
            let current = out_err(&err);
            let sens: Vec<Vec<f64>> = outputs
                .iter()
                .map(|&o| self.sensitivities(ranges, &err, o))
                .collect();
            // nodes the pruned program still computes
            self.live_ops(outputs, &zero, &mut seen);
            let computed = seen.clone();
            let mut ranked: Vec<(f64, usize)> = Vec::new();
            for n in 0..n_nodes {
                if !computed[n] || zero[n] || !self.candidate(n) {
                    continue;
                }
                let mag = ranges[n].mag();
                // the linearised cost, as a fraction of each output's budget left
                let mut cost = 0.0;
                let mut feasible = true;
                for (i, s) in sens.iter().enumerate() {
                    let c = s[n] * mag;
                    if c == 0.0 {
                        continue;
                    }
                    let left = budget[i] - current[i];
                    if c > left {
                        feasible = false;
                        break;
                    }
                    // the most constrained output decides: its share of what is left
                    cost = f64::max(cost, c / left);
                }
                if !feasible {
                    continue;
                }
                removed[n] = true;
                let saved = live - self.live_ops(outputs, &self.zeros(&removed), &mut seen);
                removed[n] = false;
                if saved > 0 {
                    ranked.push((saved as f64 / cost.max(f64::MIN_POSITIVE), n));
                }
            }
            ranked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            // accept in rank order while each proven bound fits; then rank again
            let mut accepted = 0;
            let mut live_now = live;
            for &(_, n) in &ranked {
                removed[n] = true;
                let zero = self.zeros(&removed);
                let live_after = self.live_ops(outputs, &zero, &mut seen);
                let e = self.removal_errors(ranges, &removed);
                if live_after < live_now && fits(&out_err(&e)) {
                    err = e;
                    live_now = live_after;
                    accepted += 1;
                } else {
                    removed[n] = false;
                }
            }
            if accepted == 0 {
                break;
            }
        }
        let bounds = out_err(&err);
        Pruning { removed, bounds }
    }

    /// The outputs copied into `target` (sharing what it already holds).
    pub fn copied_into(&self, target: &mut Graph, outputs: &[Id]) -> Vec<Id> {
        self.pruned_into(target, outputs, &vec![false; self.nodes.len()])
    }

    /// The same outputs with the `removed` nodes replaced by zero, rebuilt into `target`
    /// (which folds what the zeros make trivial); their references in `target`.
    pub fn pruned_into(&self, target: &mut Graph, outputs: &[Id], removed: &[bool]) -> Vec<Id> {
        let mut map: Vec<Id> = Vec::with_capacity(self.nodes.len());
        for (id, n) in self.nodes.iter().enumerate() {
            let r = if removed[id] {
                target.zero()
            } else {
                match *n {
                    Node::Const(_) | Node::Named(_) => self.copy_constant(id, target),
                    Node::Input(k) => target.input(&self.inputs[k]),
                    Node::Sin(x) => target.sin_cos(map[x]).0,
                    Node::Cos(x) => target.sin_cos(map[x]).1,
                    Node::Add(a, b) => target.add(map[a], map[b]),
                    Node::Sub(a, b) => target.sub(map[a], map[b]),
                    Node::Mul(a, b) => target.mul(map[a], map[b]),
                }
            };
            self.carry_label(id, target, r);
            map.push(r);
        }
        outputs
            .iter()
            .map(|&o| {
                let r = map[node_of(o)];
                if super::is_negated(o) {
                    target.neg(r)
                } else {
                    r
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::Graph;
    use crate::emit::budget::largest_magnitudes;
    use crate::emit::lower::input_range;
    use crate::emit::recursive::Recursive;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};
    use std::collections::HashMap;

    /// The KR500's recursive torque pruned to 1 % of each output's largest magnitude: the
    /// pruned program (rebuilt by `pruned_into`, as the emitter lowers it) stays within the
    /// proven bound of the exact graph at sampled states of the box, the bound within the
    /// budget, and the pruning saves operations. The states have the rates at vertices, one
    /// in four a vertex in every input: the error is linear in `q̈` and quadratic in `q̇`, so
    /// its extremes over the rates lie there.
    #[test]
    fn proven_bounds_cover_the_errors_at_sampled_states() {
        let robot =
            crate::robot::load(std::path::Path::new("../robots/kuka_kr500_2mt.toml")).unwrap();
        let model = crate::model::Model::derive(&robot).unwrap();
        let base = crate::params::base_model(&robot, model).unwrap();
        let rec = Recursive::new(&robot, base.values.clone());
        let mut exact_graph = Graph::default();
        let outputs = rec.newton_euler(&mut exact_graph, true);
        let (g, outs) = exact_graph.without_identities(&outputs);
        let b = &robot.workspace;
        let interval = |name: &str| input_range(b, name);
        let ranges = g.affine_ranges(&g.ranges(&interval));
        let budget: Vec<f64> = largest_magnitudes(&g, &outs, b)
            .iter()
            .map(|m| 0.01 * m)
            .collect();
        let proven = g.prune(&outs, &ranges, &budget);
        for (i, (bound, allowed)) in proven.bounds.iter().zip(&budget).enumerate() {
            assert!(
                bound <= allowed,
                "output {i}: bound {bound} over the budget {allowed}"
            );
        }
        let mut seen = Vec::new();
        let none = vec![false; g.nodes.len()];
        let exact_ops = g.live_ops(&outs, &g.zeros(&none), &mut seen);
        let pruned_ops = g.live_ops(&outs, &g.zeros(&proven.removed), &mut seen);
        assert!(
            pruned_ops < exact_ops,
            "{pruned_ops} of {exact_ops} operations"
        );

        let mut pruned = Graph::default();
        let pruned_outs = g.pruned_into(&mut pruned, &outs, &proven.removed);
        let mut rng = StdRng::seed_from_u64(1);
        let mut largest_ratio = 0.0f64;
        for s in 0..3000 {
            let state: HashMap<&str, f64> = g
                .inputs
                .iter()
                .map(|name| {
                    let r = interval(name);
                    let vertex = name.starts_with("qd") || s % 4 == 0;
                    let x = match (vertex, rng.gen_bool(0.5)) {
                        (true, true) => r.lo(),
                        (true, false) => r.hi(),
                        _ => rng.gen_range(r.lo()..=r.hi()),
                    };
                    (name.as_str(), x)
                })
                .collect();
            let value = |name: &str| state[name];
            let exact = g.eval(&value, &outs);
            let approx = pruned.eval(&value, &pruned_outs);
            for (i, ((x, y), bound)) in exact.iter().zip(&approx).zip(&proven.bounds).enumerate() {
                // the two programs round differently: a few ulps of the output's magnitude
                let rounding = 1e-12 * (budget[i] / 0.01);
                let error = (x - y).abs();
                assert!(
                    error <= bound + rounding,
                    "output {i} at state {s}: error {error} over the proven bound {bound}"
                );
                if *bound > 0.0 {
                    largest_ratio = largest_ratio.max(error / bound);
                }
            }
        }
        // the states reach the pruning's effect: the bound is not met trivially by zero error
        assert!(
            largest_ratio > 0.05,
            "largest error / bound: {largest_ratio}"
        );
    }
}
