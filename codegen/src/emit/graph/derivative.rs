//! Forward-mode differentiation of the graph: the derivative of each output with respect to
//! one input, built as nodes of the same graph.
//!
//! The tangent of every node is formed by the chain rule in node order (operands come before
//! the nodes that read them), through the graph's own `add` and `mul`, so the derivative gets
//! the values' folding and sharing for free: a tangent that is structurally zero (a link's
//! quantities before the joint that moves, a gravity term differentiated by a velocity)
//! folds away, and the products `x · dy` that two directions or two outputs share are one
//! node. Each sine reuses its cosine (`d sin x = cos x · dx`), which the graph already
//! computes with it.

use super::{is_negated, node_of, reference, Graph, Id, Node};
use crate::interval::Interval;

impl Graph {
    /// `∂ outputs / ∂ input`, one tangent per output, for the input named `input` (an input
    /// the graph does not read gives zeros).
    pub fn derivative(&mut self, outputs: &[Id], input: &str) -> Vec<Id> {
        let zero = self.zero();
        let Some(k) = self.inputs.iter().position(|n| n == input) else {
            return vec![zero; outputs.len()];
        };
        let last = outputs.iter().map(|&o| node_of(o)).max().unwrap_or(0);
        let first_new = self.nodes.len();
        // the tangent of each node (sign-free: a reference's tangent carries its sign)
        let mut tangent: Vec<Id> = Vec::with_capacity(last + 1);
        for n in 0..=last {
            let t = match self.nodes[n] {
                Node::Const(_) | Node::Named(_) => zero,
                Node::Input(i) if i == k => self.constant(1.0),
                Node::Input(_) => zero,
                Node::Sin(x) => {
                    let cos = reference(self.intern(Node::Cos(x)), false);
                    self.mul(cos, tangent[x])
                }
                Node::Cos(x) => {
                    let sin = reference(self.intern(Node::Sin(x)), false);
                    let p = self.mul(sin, tangent[x]);
                    self.neg(p)
                }
                Node::Add(a, b) => self.add(tangent[a], tangent[b]),
                Node::Sub(a, b) => self.sub(tangent[a], tangent[b]),
                // d(a²) = (2a)·da: `2a` is one node, shared by every direction
                Node::Mul(a, b) if a == b => {
                    let two = self.constant(2.0);
                    let twice = self.mul(two, reference(a, false));
                    self.mul(twice, tangent[a])
                }
                Node::Mul(a, b) => {
                    let (ra, rb) = (reference(a, false), reference(b, false));
                    let p = self.mul(ra, tangent[b]);
                    let q = self.mul(tangent[a], rb);
                    self.add(p, q)
                }
            };
            // `w3_z_dq2` reads as what it is: ∂ w3_z / ∂ q2 (a tangent that is an existing
            // node keeps that node's name)
            if let (Some(name), true) = (self.labels.get(&n), node_of(t) >= first_new) {
                let name = format!("{name}_d{input}");
                self.label(t, &name);
            }
            tangent.push(t);
        }
        outputs
            .iter()
            .map(|&o| {
                let t = tangent[node_of(o)];
                if is_negated(o) {
                    self.neg(t)
                } else {
                    t
                }
            })
            .collect()
    }

    /// The Jacobian of `outputs` with respect to `inputs`, row by row: entry `i · inputs.len()
    /// + j` is `∂ outputs[i] / ∂ inputs[j]` (row = output, column = input).
    pub fn jacobian(&mut self, outputs: &[Id], inputs: &[String]) -> Vec<Id> {
        let columns: Vec<Vec<Id>> = inputs.iter().map(|x| self.derivative(outputs, x)).collect();
        (0..outputs.len())
            .flat_map(|i| columns.iter().map(move |c| c[i]))
            .collect()
    }
}

impl Graph {
    /// `max |x|` of each output over its node's enclosure in `ranges` (one per node).
    pub fn magnitudes(&self, ranges: &[Interval], outputs: &[Id]) -> Vec<f64> {
        outputs.iter().map(|&o| ranges[node_of(o)].mag()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The central difference of `outputs` in `input` at `at`, step `h`.
    fn central(g: &Graph, outputs: &[Id], at: &[(&str, f64)], input: &str, h: f64) -> Vec<f64> {
        let value = |shift: f64| {
            let f = |name: &str| {
                at.iter()
                    .find(|(n, _)| *n == name)
                    .map(|(n, v)| if *n == input { v + shift } else { *v })
                    .unwrap_or(0.0)
            };
            g.eval(&f, outputs)
        };
        let (up, down) = (value(h), value(-h));
        up.iter()
            .zip(&down)
            .map(|(u, d)| (u - d) / (2.0 * h))
            .collect()
    }

    #[test]
    fn tangents_match_central_differences_through_every_kind_of_node() {
        let mut g = Graph::default();
        let (x, y) = (g.input("q1"), g.input("qd1"));
        let k = g.named("K", 0.7);
        let (s, c) = g.sin_cos(x);
        // y · sin x − k · cos x · x², and (sin x)² + (cos x)² (its derivative folds to
        // nothing only numerically: the pass does not know the identity)
        let xx = g.mul(x, x);
        let cx = g.mul(c, xx);
        let kc = g.mul(k, cx);
        let ys = g.mul(y, s);
        let f = g.sub(ys, kc);
        let ss = g.mul(s, s);
        let cc = g.mul(c, c);
        let one = g.add(ss, cc);
        let minus_f = g.neg(f);
        let outputs = [f, one, minus_f];
        let at = [("q1", 0.83), ("qd1", -1.7)];
        for input in ["q1", "qd1"] {
            let d = g.derivative(&outputs, input);
            let lookup = |name: &str| at.iter().find(|(n, _)| *n == name).map_or(0.0, |p| p.1);
            let exact = g.eval(&lookup, &d);
            let numeric = central(&g, &outputs, &at, input, 1e-6);
            for (e, n) in exact.iter().zip(&numeric) {
                assert!((e - n).abs() < 1e-8, "{input}: {e} against {n}");
            }
        }
    }

    #[test]
    fn a_quantity_that_does_not_depend_on_the_input_has_a_structural_zero() {
        let mut g = Graph::default();
        let (x, y) = (g.input("q1"), g.input("q2"));
        let (s, _) = g.sin_cos(x);
        let p = g.mul(s, y);
        let d = g.derivative(&[s, p], "q2");
        assert_eq!(g.value(d[0]), Some(0.0));
        assert_eq!(d[1], s, "∂(y sin x)/∂y is sin x itself, no new node");
        let none = g.derivative(&[p], "qdd1");
        assert_eq!(g.value(none[0]), Some(0.0));
    }

    #[test]
    fn the_jacobian_is_laid_out_row_by_output() {
        let mut g = Graph::default();
        let (x, y) = (g.input("q1"), g.input("q2"));
        let p = g.mul(x, y);
        let s = g.add(x, y);
        let j = g.jacobian(&[p, s], &["q1".to_string(), "q2".to_string()]);
        let at = |n: &str| if n == "q1" { 2.0 } else { 5.0 };
        assert_eq!(g.eval(&at, &j), vec![5.0, 2.0, 1.0, 1.0]);
    }
}
