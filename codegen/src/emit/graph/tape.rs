//! A graph compiled for repeated numeric evaluation: only the nodes the outputs need, in
//! order, with the inputs resolved to joint indices once. Identification evaluates the
//! regressor at every sample, and there [`Graph::eval`]'s evaluation of every node, with an
//! input looked up by name and a vector allocated per call, cost more than the arithmetic.

use super::{is_negated, node_of, Graph, Id, Node};

/// Where an input's value comes from at evaluation.
#[derive(Debug, Clone, Copy)]
enum Source {
    Q(usize),
    Qd(usize),
    Qdd(usize),
    /// An input the three state vectors do not give (its value is 0, as in [`Graph::eval`]).
    Zero,
}

#[derive(Debug, Clone, Copy)]
enum Step {
    Const(f64),
    Input(Source),
    Sin(usize),
    Cos(usize),
    Add(usize, usize),
    Sub(usize, usize),
    Mul(usize, usize),
}

/// The compiled graph (see the module's docs).
#[derive(Debug, Clone)]
pub struct Tape {
    steps: Vec<Step>,
    /// Each output's slot and whether it is negated.
    outputs: Vec<(usize, bool)>,
}

/// The state vector and joint of an input named `q3`, `qd3` or `qdd3` (1-based joints).
fn source(name: &str) -> Source {
    let digits = name.trim_start_matches(|c: char| c.is_ascii_alphabetic());
    let joint = digits.parse::<usize>().ok().and_then(|j| j.checked_sub(1));
    match (&name[..name.len() - digits.len()], joint) {
        ("q", Some(j)) => Source::Q(j),
        ("qd", Some(j)) => Source::Qd(j),
        ("qdd", Some(j)) => Source::Qdd(j),
        _ => Source::Zero,
    }
}

impl Graph {
    /// `outputs` compiled for evaluation at many states.
    pub fn tape(&self, outputs: &[Id]) -> Tape {
        let order = self.needed(outputs);
        let mut slot = vec![usize::MAX; self.nodes.len()];
        let mut steps = Vec::with_capacity(order.len());
        for (k, &n) in order.iter().enumerate() {
            slot[n] = k;
            steps.push(match self.nodes[n] {
                Node::Const(b) => Step::Const(f64::from_bits(b)),
                Node::Named(c) => Step::Const(self.consts[c].value),
                Node::Input(i) => Step::Input(source(&self.inputs[i])),
                Node::Sin(x) => Step::Sin(slot[x]),
                Node::Cos(x) => Step::Cos(slot[x]),
                Node::Add(a, b) => Step::Add(slot[a], slot[b]),
                Node::Sub(a, b) => Step::Sub(slot[a], slot[b]),
                Node::Mul(a, b) => Step::Mul(slot[a], slot[b]),
            });
        }
        let outputs = outputs
            .iter()
            .map(|&o| (slot[node_of(o)], is_negated(o)))
            .collect();
        Tape { steps, outputs }
    }
}

impl Tape {
    /// The outputs at one state into `out` (`out` shorter: truncated; `q`, `qd`, `qdd` shorter
    /// than the joints: the missing ones are 0). `scratch` holds the node values between
    /// calls, so that nothing is allocated once it has grown.
    pub fn eval_into(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        scratch: &mut Vec<f64>,
        out: &mut [f64],
    ) {
        scratch.clear();
        let at = |v: &[f64], j: usize| v.get(j).copied().unwrap_or(0.0);
        for step in &self.steps {
            let v = &scratch[..];
            let x = match *step {
                Step::Const(x) => x,
                Step::Input(Source::Q(j)) => at(q, j),
                Step::Input(Source::Qd(j)) => at(qd, j),
                Step::Input(Source::Qdd(j)) => at(qdd, j),
                Step::Input(Source::Zero) => 0.0,
                Step::Sin(a) => v[a].sin(),
                Step::Cos(a) => v[a].cos(),
                Step::Add(a, b) => v[a] + v[b],
                Step::Sub(a, b) => v[a] - v[b],
                Step::Mul(a, b) => v[a] * v[b],
            };
            scratch.push(x);
        }
        for (o, &(k, negated)) in out.iter_mut().zip(&self.outputs) {
            *o = if negated { -scratch[k] } else { scratch[k] };
        }
    }

    /// The number of outputs.
    pub fn outputs(&self) -> usize {
        self.outputs.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tape gives what the graph gives, negated outputs and missing inputs included.
    #[test]
    fn the_tape_evaluates_as_the_graph() {
        let mut g = Graph::default();
        let (q2, qd1, qdd3, p) = (g.input("q2"), g.input("qd1"), g.input("qdd3"), g.input("p"));
        let (s, c) = g.sin_cos(q2);
        let k = g.constant(2.5);
        let a = g.mul(s, qd1);
        let b = g.mul(c, qdd3);
        let d = g.sub(a, b);
        let e = g.mul(d, k);
        let f = g.add(e, p);
        let neg = g.neg(e);
        let outs = [f, neg, d];
        let tape = g.tape(&outs);
        let (q, qd, qdd) = ([0.1, 0.7], [1.3], [0.0, 0.0, -2.0]);
        let named = |name: &str| match name {
            "q2" => 0.7,
            "qd1" => 1.3,
            "qdd3" => -2.0,
            _ => 0.0,
        };
        let want = g.eval(&named, &outs);
        let (mut scratch, mut got) = (Vec::new(), [0.0; 3]);
        tape.eval_into(&q, &qd, &qdd, &mut scratch, &mut got);
        assert_eq!(got.to_vec(), want);
        assert_eq!(tape.outputs(), 3);
    }
}
