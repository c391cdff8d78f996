//! Work the outputs never see: a node whose replacement by zero leaves every output the same
//! function is not computed. Newton–Euler has such nodes. For example, when a link's previous
//! axes are the ones they are on the KR500, the part of `ω × (I ω)` along the link's own axis
//! projects to zero on every earlier joint's axis, yet the recursion computes it and carries
//! it back.
//!
//! The test is exact: the outputs, with and without the node, are evaluated in the prime field
//! `F_p` (`symbolic::modp`) at random points. Every constant is the field image of its `f64`
//! value, every input a random element, and the sine and cosine of each angle a random point
//! of the circle `s² + c² = 1`. Treating different angles, and an input and its sine, as
//! independent can only miss identities, never invent one. Each output is a polynomial in
//! those values. A non-zero difference of degree `d` vanishes at a random point with
//! probability at most `d/p` (Schwartz–Zippel). With `p = 2⁶¹ − 1`, degrees in the tens and
//! [`POINTS`] independent points, a false identity has probability below 10⁻⁶⁰. The points are
//! seeded, so the answer is the same on every run.

use super::{node_of, Graph, Id, Node};
use crate::symbolic::modp::{self, Rng};

/// Independent random points every identity is checked at.
const POINTS: usize = 4;

/// The seed of the points.
const SEED: u64 = 0x6964_656e_7469_7479;

impl Graph {
    /// The values in `F_p` of the nodes from `from` on, at a point whose leaves are `leaves`,
    /// the `removed` nodes as zero; `v[..from]` already holds the earlier nodes' values (an
    /// operation reads only earlier nodes).
    fn modular_values_from(&self, leaves: &[u64], removed: &[bool], from: usize, v: &mut [u64]) {
        for id in from..self.nodes.len() {
            v[id] = if removed[id] {
                0
            } else {
                match self.nodes[id] {
                    Node::Add(a, b) => modp::add(v[a], v[b]),
                    Node::Sub(a, b) => modp::sub(v[a], v[b]),
                    Node::Mul(a, b) => modp::mul(v[a], v[b]),
                    Node::Const(_)
                    | Node::Named(_)
                    | Node::Input(_)
                    | Node::Sin(_)
                    | Node::Cos(_) => leaves[id],
                }
            };
        }
    }

    /// The outputs with every node removed that no output depends on as a function (see the
    /// module's docs), rebuilt into a new graph: the same functions, computed with fewer
    /// operations. Nodes are tried from the outputs back, so that a removal takes its operands
    /// with it; one is kept removed only if it saves operations and every output stays the
    /// same at every point.
    pub fn without_identities(&self, outputs: &[Id]) -> (Graph, Vec<Id>) {
        let nodes = self.nodes.len();
        let points = self.points(POINTS);
        let mut removed = vec![false; nodes];
        // each point's node values with the removals accepted so far
        let mut current: Vec<Vec<u64>> = points
            .iter()
            .map(|leaves| {
                let mut v = vec![0; nodes];
                self.modular_values_from(leaves, &removed, 0, &mut v);
                v
            })
            .collect();
        let outputs_at =
            |v: &[u64]| -> Vec<u64> { outputs.iter().map(|&o| v[node_of(o)]).collect() };
        let exact: Vec<Vec<u64>> = current.iter().map(|v| outputs_at(v)).collect();
        let mut scratch = vec![0u64; nodes];
        let (mut seen, mut after_seen) = (Vec::new(), Vec::new());
        let mut live = self.live_ops(outputs, &self.zeros(&removed), &mut seen);
        for n in (0..nodes).rev() {
            if !seen.get(n).copied().unwrap_or(false) || !self.candidate(n) {
                continue;
            }
            removed[n] = true;
            let after = self.live_ops(outputs, &self.zeros(&removed), &mut after_seen);
            // nodes before `n` keep their values; most candidates fail at the first point
            let same = after < live
                && points
                    .iter()
                    .zip(&current)
                    .zip(&exact)
                    .all(|((leaves, v), want)| {
                        scratch[..n].copy_from_slice(&v[..n]);
                        self.modular_values_from(leaves, &removed, n, &mut scratch);
                        outputs
                            .iter()
                            .zip(want)
                            .all(|(&o, &w)| scratch[node_of(o)] == w)
                    });
            if same {
                live = after;
                std::mem::swap(&mut seen, &mut after_seen);
                for (leaves, v) in points.iter().zip(&mut current) {
                    self.modular_values_from(leaves, &removed, n, v);
                }
            } else {
                removed[n] = false;
            }
        }
        let mut target = Graph::default();
        let outs = self.pruned_into(&mut target, outputs, &removed);
        (target, outs)
    }

    /// `count` seeded random points, as the value of every leaf node (0 at operations): the
    /// constants' field images, a field element per input, a circle point per sine/cosine pair
    /// (keyed by the angle node the `Sin` and `Cos` nodes share).
    fn points(&self, count: usize) -> Vec<Vec<u64>> {
        let constants: Vec<u64> = self
            .nodes
            .iter()
            .map(|n| match *n {
                Node::Const(b) => modp::from_f64(f64::from_bits(b)),
                Node::Named(k) => modp::from_f64(self.consts[k].value),
                _ => 0,
            })
            .collect();
        let mut rng = Rng::new(SEED);
        (0..count)
            .map(|_| {
                let inputs: Vec<u64> = self.inputs.iter().map(|_| rng.element()).collect();
                let mut by_angle = std::collections::HashMap::new();
                self.nodes
                    .iter()
                    .enumerate()
                    .map(|(id, n)| match *n {
                        Node::Input(k) => inputs[k],
                        Node::Sin(x) | Node::Cos(x) => {
                            let (sin, cos) = *by_angle
                                .entry(x)
                                .or_insert_with(|| modp::circle_point(&mut rng));
                            if matches!(n, Node::Sin(_)) {
                                sin
                            } else {
                                cos
                            }
                        }
                        _ => constants[id],
                    })
                    .collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `(a + b)·x·y − (a + b)·y·x + z` is `z`: the difference is removed with what only it
    /// reads. The factor `(a + b)·x`, which a second output needs, stays.
    #[test]
    fn a_factor_that_cancels_is_removed_and_nothing_else() {
        let mut g = Graph::default();
        let (a, b, x, y, z) = (
            g.input("a"),
            g.input("b"),
            g.input("x"),
            g.input("y"),
            g.input("z"),
        );
        let l = g.add(a, b);
        let lx = g.mul(l, x);
        let ly = g.mul(l, y);
        let p1 = g.mul(lx, y);
        let p2 = g.mul(ly, x);
        let d = g.sub(p1, p2);
        let out = g.add(d, z);
        // a second output that does depend on `l`
        let kept = g.mul(lx, z);
        let (h, outs) = g.without_identities(&[out, kept]);
        let at = |name: &str| match name {
            "a" => 0.3,
            "b" => -1.7,
            "x" => 2.5,
            "y" => 0.9,
            _ => 4.0,
        };
        let (before, after) = (g.eval(&at, &[out, kept]), h.eval(&at, &outs));
        assert_eq!(after[0], 4.0, "the first output is z alone");
        assert!((after[1] - before[1]).abs() <= 1e-12 * before[1].abs());
        let mut seen = Vec::new();
        let ops = |g: &Graph, o: &[Id], seen: &mut Vec<bool>| {
            g.live_ops(o, &vec![false; g.nodes.len()], seen)
        };
        // l, l·x and l·x·z remain; l·y, both triple products, the difference and the sum go
        assert_eq!(ops(&g, &[out, kept], &mut seen), 8);
        assert_eq!(ops(&h, &outs, &mut seen), 3);
    }

    /// `s² + c² − 1` of one angle is an identity on the circle; `s² − c²` is not.
    #[test]
    fn the_circle_is_used_and_distinct_functions_are_kept() {
        let mut g = Graph::default();
        let q = g.input("q1");
        let w = g.input("w");
        let (s, c) = g.sin_cos(q);
        let s2 = g.mul(s, s);
        let c2 = g.mul(c, c);
        let sum = g.add(s2, c2);
        let one = g.constant(1.0);
        let zero_fn = g.sub(sum, one);
        let t = g.mul(zero_fn, w);
        let out = g.add(t, w);
        let diff = g.sub(s2, c2);
        let other = g.mul(diff, w);
        let (h, outs) = g.without_identities(&[out, other]);
        for q in [0.0, 0.4, 2.0, -3.0] {
            let at = |name: &str| if name == "q1" { q } else { 1.5 };
            let (x, y) = (g.eval(&at, &[out, other]), h.eval(&at, &outs));
            assert!((x[0] - y[0]).abs() <= 1e-12 && (x[1] - y[1]).abs() <= 1e-12);
        }
        let mut seen = Vec::new();
        let live = h.live_ops(&outs, &vec![false; h.nodes.len()], &mut seen);
        // only s², c², s² − c² and its product with w remain
        assert_eq!(live, 4);
    }
}
