//! Sums re-associated for latency: the recursion's sums arrive as nested pairs in the order
//! the formulas are written (`N + (R n + P × R f)`), which can put the term that is ready
//! last deep inside, so that the whole chain of additions waits for it. Rebuilt, each sum
//! adds its terms in the order they become ready, and the one ready last is added last.

use super::{is_negated, node_of, Graph, Id, Node};

impl Graph {
    /// The same values with every sum's terms added in the order they are ready (by the
    /// latency model of `ready_time`), in a new graph; the outputs' references in it.
    ///
    /// The terms of a sum are its operands, and the terms of any operand that is itself a sum
    /// read nowhere else (a sum read twice stays one value). A product read only by this sum
    /// counts as ready when its factors are: it becomes a fused multiply-add on the running
    /// total (see `fusable_products`).
    pub fn reassociated(&self, outputs: &[Id]) -> (Graph, Vec<Id>) {
        let mut uses = vec![0u32; self.nodes.len()];
        for &o in outputs {
            uses[node_of(o)] += 1;
        }
        for n in self.needed(outputs) {
            match self.nodes[n] {
                Node::Sin(x) | Node::Cos(x) => uses[x] += 1,
                Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) => {
                    uses[a] += 1;
                    uses[b] += 1;
                }
                Node::Const(_) | Node::Named(_) | Node::Input(_) => {}
            }
        }
        let mut rebuild = Rebuild {
            old: self,
            uses: &uses,
            new: Graph::default(),
            map: vec![None; self.nodes.len()],
            memo: Vec::new(),
        };
        let outs = outputs
            .iter()
            .map(|&o| {
                let id = rebuild.node(node_of(o));
                rebuild.new.signed(id, is_negated(o))
            })
            .collect();
        (rebuild.new, outs)
    }

    /// The nodes `outputs` depend on, operands before the nodes that read them.
    pub(super) fn needed(&self, outputs: &[Id]) -> Vec<usize> {
        let mut seen = vec![false; self.nodes.len()];
        let mut order = Vec::new();
        let mut stack: Vec<(usize, bool)> = outputs.iter().map(|&o| (node_of(o), false)).collect();
        while let Some((n, done)) = stack.pop() {
            if done {
                order.push(n);
                continue;
            }
            if seen[n] {
                continue;
            }
            seen[n] = true;
            stack.push((n, true));
            match self.nodes[n] {
                Node::Sin(x) | Node::Cos(x) => stack.push((x, false)),
                Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) => {
                    stack.push((a, false));
                    stack.push((b, false));
                }
                Node::Const(_) | Node::Named(_) | Node::Input(_) => {}
            }
        }
        order
    }

    fn signed(&mut self, id: Id, negated: bool) -> Id {
        if negated {
            self.neg(id)
        } else {
            id
        }
    }
}

struct Rebuild<'a> {
    old: &'a Graph,
    uses: &'a [u32],
    new: Graph,
    /// Each old node's reference in the new graph, once built.
    map: Vec<Option<Id>>,
    memo: Vec<Option<u32>>,
}

impl Rebuild<'_> {
    fn node(&mut self, n: usize) -> Id {
        if let Some(id) = self.map[n] {
            return id;
        }
        let id = match self.old.nodes[n] {
            Node::Const(_) | Node::Named(_) => self.old.copy_constant(n, &mut self.new),
            Node::Input(k) => self.new.input(&self.old.inputs[k]),
            Node::Sin(x) | Node::Cos(x) => {
                let angle = self.node(x);
                let (s, c) = self.new.sin_cos(angle);
                if matches!(self.old.nodes[n], Node::Sin(_)) {
                    s
                } else {
                    c
                }
            }
            Node::Mul(a, b) => {
                let (a, b) = (self.node(a), self.node(b));
                self.new.mul(a, b)
            }
            Node::Add(..) | Node::Sub(..) => self.sum(n),
        };
        self.old.carry_label(n, &mut self.new, id);
        self.map[n] = Some(id);
        id
    }

    /// Sum `n` rebuilt from its terms, the earliest first.
    fn sum(&mut self, n: usize) -> Id {
        let mut terms = Vec::new();
        self.terms(n, false, true, &mut terms);
        let mut keyed: Vec<(u32, usize, Id)> = terms
            .into_iter()
            .enumerate()
            .map(|(k, (old, negated))| {
                let id = self.node(old);
                let id = self.new.signed(id, negated);
                (self.arrival(old, id), k, id)
            })
            .collect();
        // ties keep the order of the formula
        keyed.sort_unstable();
        let mut total = keyed[0].2;
        for &(_, _, t) in &keyed[1..] {
            total = self.new.add(total, t);
        }
        total
    }

    /// The signed terms of `n`, expanding operands that are sums read only here.
    fn terms(&self, n: usize, negated: bool, top: bool, out: &mut Vec<(usize, bool)>) {
        let expand = top || self.uses[n] == 1;
        match self.old.nodes[n] {
            Node::Add(a, b) if expand => {
                self.terms(a, negated, false, out);
                self.terms(b, negated, false, out);
            }
            Node::Sub(a, b) if expand => {
                self.terms(a, negated, false, out);
                self.terms(b, !negated, false, out);
            }
            _ => out.push((n, negated)),
        }
    }

    /// When a term can enter the running total: a product read only by the sum when its
    /// factors are ready (it is fused), anything else when it is.
    fn arrival(&mut self, old: usize, id: Id) -> u32 {
        let n = node_of(id);
        match (self.old.nodes[old], self.new.nodes.get(n).copied()) {
            (Node::Mul(..), Some(Node::Mul(a, b))) if self.uses[old] == 1 => self
                .new
                .ready_time(&mut self.memo, a)
                .max(self.new.ready_time(&mut self.memo, b)),
            _ => self.new.ready_time(&mut self.memo, n),
        }
    }
}
