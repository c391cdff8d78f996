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

/// What a run of operations computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Op {
    Sin,
    Cos,
    Add,
    Sub,
    Mul,
}

/// Operations of one kind, one after the other: `len` entries of the operands list.
#[derive(Debug, Clone, Copy)]
struct Run {
    op: Op,
    len: usize,
}

/// The compiled graph (see the module's docs).
///
/// The slots hold the constants, then the inputs, then one operation's value after another.
/// The operations are ordered by depth (an operation comes after every operation it reads)
/// and, within one depth, by kind: so the evaluation loops over runs of one kind instead of
/// choosing the kind at every operation, and the operations of a run do not wait for each
/// other. On the KR500's `M`, `H` and `τ` that makes the evaluation about three times as fast
/// as one operation after the other in the graph's order.
#[derive(Debug, Clone)]
pub struct Tape {
    constants: Vec<f64>,
    inputs: Vec<Source>,
    runs: Vec<Run>,
    /// Each operation's operand slots (the second is unused by `sin` and `cos`).
    operands: Vec<(u32, u32)>,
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
        let mut slot = vec![u32::MAX; self.nodes.len()];
        let mut depth = vec![0u32; self.nodes.len()];
        let mut constants = Vec::new();
        let mut inputs = Vec::new();
        // (depth, kind, node, operands as nodes)
        let mut ops: Vec<(u32, Op, usize, usize, usize)> = Vec::new();
        for &n in &order {
            let (op, a, b) = match self.nodes[n] {
                Node::Const(b) => {
                    constants.push(f64::from_bits(b));
                    continue;
                }
                Node::Named(c) => {
                    constants.push(self.consts[c].value);
                    continue;
                }
                Node::Input(i) => {
                    inputs.push((n, source(&self.inputs[i])));
                    continue;
                }
                Node::Sin(x) => (Op::Sin, x, x),
                Node::Cos(x) => (Op::Cos, x, x),
                Node::Add(a, b) => (Op::Add, a, b),
                Node::Sub(a, b) => (Op::Sub, a, b),
                Node::Mul(a, b) => (Op::Mul, a, b),
            };
            depth[n] = 1 + depth[a].max(depth[b]);
            ops.push((depth[n], op, n, a, b));
        }
        // constants first, then inputs, then the operations: the slots in that order
        let mut next = 0u32;
        for &n in &order {
            if matches!(self.nodes[n], Node::Const(_) | Node::Named(_)) {
                slot[n] = next;
                next += 1;
            }
        }
        for &(n, _) in &inputs {
            slot[n] = next;
            next += 1;
        }
        ops.sort_by_key(|&(d, op, ..)| (d, op));
        let mut runs: Vec<Run> = Vec::new();
        let mut operands = Vec::with_capacity(ops.len());
        for &(_, op, n, a, b) in &ops {
            operands.push((slot[a], slot[b]));
            slot[n] = next;
            next += 1;
            match runs.last_mut() {
                Some(r) if r.op == op => r.len += 1,
                _ => runs.push(Run { op, len: 1 }),
            }
        }
        let outputs = outputs
            .iter()
            .map(|&o| (slot[node_of(o)] as usize, is_negated(o)))
            .collect();
        Tape {
            constants,
            inputs: inputs.into_iter().map(|(_, s)| s).collect(),
            runs,
            operands,
            outputs,
        }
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
        scratch.extend_from_slice(&self.constants);
        let at = |v: &[f64], j: usize| v.get(j).copied().unwrap_or(0.0);
        scratch.extend(self.inputs.iter().map(|s| match *s {
            Source::Q(j) => at(q, j),
            Source::Qd(j) => at(qd, j),
            Source::Qdd(j) => at(qdd, j),
            Source::Zero => 0.0,
        }));
        let mut operands = self.operands.iter();
        for run in &self.runs {
            let args = operands.by_ref().take(run.len);
            match run.op {
                Op::Sin => run_of(scratch, args, |v, a, _| v[a].sin()),
                Op::Cos => run_of(scratch, args, |v, a, _| v[a].cos()),
                Op::Add => run_of(scratch, args, |v, a, b| v[a] + v[b]),
                Op::Sub => run_of(scratch, args, |v, a, b| v[a] - v[b]),
                Op::Mul => run_of(scratch, args, |v, a, b| v[a] * v[b]),
            }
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

/// Appends `f(values, a, b)` for each operand pair of a run.
#[inline(always)]
fn run_of<'a>(
    scratch: &mut Vec<f64>,
    args: impl Iterator<Item = &'a (u32, u32)>,
    f: impl Fn(&[f64], usize, usize) -> f64,
) {
    for &(a, b) in args {
        let x = f(scratch, a as usize, b as usize);
        scratch.push(x);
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
