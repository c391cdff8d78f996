//! A scalar expression graph with constant folding and hash-consing (common subexpressions
//! shared), for the customised recursive form; lowered to the emitter's [`Block`].
//!
//! A reference ([`Id`]) is a node together with a sign, so a negation costs nothing: it
//! travels with the reference until an addition absorbs it (`a + (−b)` is `a − b`) or a
//! product multiplies it in. Nodes are stored sign-free (`Sub` oriented by node index,
//! constants by magnitude), which is what lets `x − y` and `y − x` share one node.

mod affine;
mod derivative;
mod identity;
mod prune;
mod reassociate;
mod tape;

pub use tape::Tape;

use std::collections::HashMap;

use super::ir::{var, Block, Expr, Float, Stmt};
use crate::interval::Interval;

/// A signed reference to a node: `node << 1 | negated`.
pub type Id = usize;

fn node_of(id: Id) -> usize {
    id >> 1
}

fn is_negated(id: Id) -> bool {
    id & 1 == 1
}

fn reference(node: usize, negated: bool) -> Id {
    node << 1 | usize::from(negated)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Node {
    /// The bits of a non-negative f64 constant.
    Const(u64),
    /// A named constant (a parameter, a length) or a combination of constants: entry `.0`
    /// of `Graph::consts`. The code refers to it by name (see `emit::constants`).
    Named(usize),
    Input(usize),
    /// `sin`/`cos` of node `.0`, computed together.
    Sin(usize),
    Cos(usize),
    /// Node + node, ordered.
    Add(usize, usize),
    /// Node − node, the smaller index first.
    Sub(usize, usize),
    /// Node · node, ordered.
    Mul(usize, usize),
}

/// What a named constant is: a value with a name, or the sum or product of two constants
/// (signed references to `Const` or `Named` nodes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum ConstDef {
    Leaf(usize),
    Add(Id, Id),
    Mul(Id, Id),
}

#[derive(Debug, Clone, Copy)]
struct NamedConst {
    def: ConstDef,
    value: f64,
}

/// The expression graph of one or more outputs (see the module's docs).
#[derive(Debug, Default, Clone)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, usize>,
    inputs: Vec<String>,
    consts: Vec<NamedConst>,
    const_index: HashMap<ConstDef, usize>,
    const_names: Vec<String>,
    /// What a node is, for the names of the emitted code (`w3_z`, `tau2`).
    labels: HashMap<usize, String>,
}

// Guards compare floats with `==` on purpose: a float literal pattern reads as a typo.
#[allow(clippy::redundant_guards)]
impl Graph {
    fn intern(&mut self, n: Node) -> usize {
        if let Some(&id) = self.index.get(&n) {
            return id;
        }
        self.nodes.push(n);
        self.index.insert(n, self.nodes.len() - 1);
        self.nodes.len() - 1
    }

    /// The input variable `name` (`q3`, `qd1`).
    pub fn input(&mut self, name: &str) -> Id {
        let k = match self.inputs.iter().position(|n| n == name) {
            Some(k) => k,
            None => {
                self.inputs.push(name.to_string());
                self.inputs.len() - 1
            }
        };
        reference(self.intern(Node::Input(k)), false)
    }

    /// The literal `x`.
    pub fn constant(&mut self, x: f64) -> Id {
        // −0 and 0 are one constant
        let x = if x == 0.0 { 0.0 } else { x };
        let n = self.intern(Node::Const(x.abs().to_bits()));
        reference(n, x < 0.0)
    }

    /// The value of a literal constant (not of a named one: those fold only into other
    /// named constants, so that the code keeps their names).
    pub fn value(&self, id: Id) -> Option<f64> {
        match self.nodes[node_of(id)] {
            Node::Const(b) if is_negated(id) => Some(-f64::from_bits(b)),
            Node::Const(b) => Some(f64::from_bits(b)),
            _ => None,
        }
    }

    /// A named value (a parameter, a length); zero is the literal zero, which folds (a
    /// parameter set to zero is structurally absent).
    pub fn named(&mut self, name: &str, value: f64) -> Id {
        if value == 0.0 {
            return self.zero();
        }
        let k = match self.const_names.iter().position(|n| n == name) {
            Some(k) => k,
            None => {
                self.const_names.push(name.to_string());
                self.const_names.len() - 1
            }
        };
        self.named_node(ConstDef::Leaf(k), value)
    }

    fn named_node(&mut self, def: ConstDef, value: f64) -> Id {
        let k = match self.const_index.get(&def) {
            Some(&k) => k,
            None => {
                self.consts.push(NamedConst { def, value });
                self.const_index.insert(def, self.consts.len() - 1);
                self.consts.len() - 1
            }
        };
        reference(self.intern(Node::Named(k)), false)
    }

    /// The value of a node that is a constant, literal or named.
    fn node_constant(&self, n: usize) -> Option<f64> {
        match self.nodes[n] {
            Node::Const(b) => Some(f64::from_bits(b)),
            Node::Named(k) => Some(self.consts[k].value),
            _ => None,
        }
    }

    fn is_constant(&self, n: usize) -> bool {
        matches!(self.nodes[n], Node::Const(_) | Node::Named(_))
    }

    /// The value of a reference to a constant, literal or named.
    pub fn constant_value(&self, id: Id) -> Option<f64> {
        let v = self.node_constant(node_of(id))?;
        Some(if is_negated(id) { -v } else { v })
    }

    /// `a + b` of two constants, one of them named: a named combination.
    fn constant_sum(&mut self, a: Id, b: Id) -> Id {
        let (va, vb) = (self.constant_value(a), self.constant_value(b));
        let (Some(va), Some(vb)) = (va, vb) else {
            unreachable!("only constants are combined")
        };
        if a == b ^ 1 {
            return self.zero();
        }
        // x + x is 2x, as it was when the values were numbers (shared with 2x elsewhere)
        if a == b {
            let two = self.constant(2.0);
            return self.constant_product(two, a);
        }
        // −x − y is −(x + y): one combination for both signs
        if is_negated(a) && is_negated(b) {
            let s = self.constant_sum(a ^ 1, b ^ 1);
            return s ^ 1;
        }
        let (x, y) = (a.min(b), a.max(b));
        self.named_node(ConstDef::Add(x, y), va + vb)
    }

    /// `a · b` of two constants, one of them named: a named combination.
    fn constant_product(&mut self, a: Id, b: Id) -> Id {
        let negated = is_negated(a) != is_negated(b);
        let (na, nb) = (node_of(a), node_of(b));
        let (Some(va), Some(vb)) = (self.node_constant(na), self.node_constant(nb)) else {
            unreachable!("only constants are combined")
        };
        let (x, y) = (na.min(nb), na.max(nb));
        let p = self.named_node(
            ConstDef::Mul(reference(x, false), reference(y, false)),
            va * vb,
        );
        if negated {
            p ^ 1
        } else {
            p
        }
    }

    /// Names the node `id` refers to (`w3_z`): the emitted code calls it that. An input, a
    /// constant or a node named already keeps its name.
    pub fn label(&mut self, id: Id, name: &str) {
        let n = node_of(id);
        if matches!(self.nodes[n], Node::Add(..) | Node::Sub(..) | Node::Mul(..)) {
            self.labels.entry(n).or_insert_with(|| name.to_string());
        }
    }

    /// Labels `v` component-wise: `{name}_x`, `_y`, `_z`.
    pub fn label3(&mut self, v: &[Id; 3], name: &str) {
        for (x, axis) in v.iter().zip(["x", "y", "z"]) {
            self.label(*x, &format!("{name}_{axis}"));
        }
    }

    /// The label of node `n` of `self`, given to `to` in `target` (copies of a graph keep
    /// the names).
    fn carry_label(&self, n: usize, target: &mut Graph, to: Id) {
        if let Some(name) = self.labels.get(&n) {
            target.label(to, name);
        }
    }

    /// The constant node `n` of `self` rebuilt in `target`, names and combinations kept.
    fn copy_constant(&self, n: usize, target: &mut Graph) -> Id {
        match self.nodes[n] {
            Node::Const(b) => target.constant(f64::from_bits(b)),
            Node::Named(k) => {
                let c = self.consts[k];
                let signed = |g: &Graph, t: &mut Graph, id: Id| {
                    let r = g.copy_constant(node_of(id), t);
                    if is_negated(id) {
                        t.neg(r)
                    } else {
                        r
                    }
                };
                match c.def {
                    ConstDef::Leaf(i) => target.named(&self.const_names[i], c.value),
                    ConstDef::Add(a, b) => {
                        let (a, b) = (signed(self, target, a), signed(self, target, b));
                        target.add(a, b)
                    }
                    ConstDef::Mul(a, b) => {
                        let (a, b) = (signed(self, target, a), signed(self, target, b));
                        target.mul(a, b)
                    }
                }
            }
            _ => unreachable!("copy_constant of a constant node only"),
        }
    }

    /// The Rust text of named constant `k`: its table placeholder, registering it (and what
    /// it combines); `None` outside a table collection.
    fn constant_symbol(&self, k: usize) -> Option<String> {
        let c = self.consts[k];
        match c.def {
            ConstDef::Leaf(i) => super::constants::leaf(&self.const_names[i], c.value),
            ConstDef::Add(a, b) => {
                let (ta, tb) = (self.constant_term(a)?, self.constant_term(b)?);
                // a sum and a product read the same either way round: one order, so that
                // the same combination from two graphs is one constant
                let (ta, tb) = match (ta.starts_with('-'), tb.starts_with('-')) {
                    (true, false) => (tb, ta),
                    (false, true) => (ta, tb),
                    _ if tb < ta => (tb, ta),
                    _ => (ta, tb),
                };
                let def = match tb.strip_prefix('-') {
                    Some(rest) => format!("{ta} - {rest}"),
                    None => format!("{ta} + {tb}"),
                };
                super::constants::combined(def, c.value)
            }
            ConstDef::Mul(a, b) => {
                let (ta, tb) = (self.constant_term(a)?, self.constant_term(b)?);
                let (ta, tb) = if tb < ta { (tb, ta) } else { (ta, tb) };
                super::constants::combined(format!("{ta} * {tb}"), c.value)
            }
        }
    }

    /// A signed reference to a constant as a term of a definition (`-__K3`, `0.5`).
    fn constant_term(&self, id: Id) -> Option<String> {
        let n = node_of(id);
        let t = match self.nodes[n] {
            Node::Const(b) => super::constants::literal(f64::from_bits(b)),
            Node::Named(k) => self.constant_symbol(k)?,
            _ => return None,
        };
        Some(if is_negated(id) { format!("-{t}") } else { t })
    }

    /// The literal 0.
    pub fn zero(&mut self) -> Id {
        self.constant(0.0)
    }

    /// `−a` (free: the sign travels with the reference).
    pub fn neg(&mut self, a: Id) -> Id {
        match self.value(a) {
            Some(x) => self.constant(-x),
            None => a ^ 1,
        }
    }

    /// `a + b`, folded and shared.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.value(a), self.value(b)) {
            (Some(x), Some(y)) => return self.constant(x + y),
            (Some(x), _) if x == 0.0 => return b,
            (_, Some(y)) if y == 0.0 => return a,
            _ => {}
        }
        if self.is_constant(node_of(a)) && self.is_constant(node_of(b)) {
            return self.constant_sum(a, b);
        }
        if let Some(r) = self.cancel(a, b) {
            return r;
        }
        let (na, nb) = (node_of(a), node_of(b));
        match (is_negated(a), is_negated(b)) {
            (false, false) => reference(self.intern(Node::Add(na.min(nb), na.max(nb))), false),
            (true, true) => reference(self.intern(Node::Add(na.min(nb), na.max(nb))), true),
            (false, true) => self.difference(na, nb),
            (true, false) => self.difference(nb, na),
        }
    }

    /// `a − b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        let nb = self.neg(b);
        self.add(a, nb)
    }

    /// Node `x` − node `y`.
    fn difference(&mut self, x: usize, y: usize) -> Id {
        if x == y {
            return self.zero();
        }
        if x < y {
            reference(self.intern(Node::Sub(x, y)), false)
        } else {
            reference(self.intern(Node::Sub(y, x)), true)
        }
    }

    /// `coef · node` read off a reference: a product by a constant (literal or named) is
    /// its coefficient and factor, anything else has coefficient ±1. The coefficient is a
    /// signed reference to a constant node.
    fn scaled(&mut self, node: usize, negated: bool) -> (Id, usize) {
        if let Node::Mul(u, v) = self.nodes[node] {
            if self.is_constant(u) {
                return (reference(u, negated), v);
            }
            if self.is_constant(v) {
                return (reference(v, negated), u);
            }
        }
        let one = self.constant(1.0);
        (if negated { one ^ 1 } else { one }, node)
    }

    /// The scaled nodes a reference sums, one level deep.
    fn summands(&mut self, id: Id) -> Vec<(Id, usize)> {
        let neg = is_negated(id);
        match self.nodes[node_of(id)] {
            Node::Add(x, y) => vec![self.scaled(x, neg), self.scaled(y, neg)],
            Node::Sub(x, y) => vec![self.scaled(x, neg), self.scaled(y, !neg)],
            _ => vec![self.scaled(node_of(id), neg)],
        }
    }

    /// `coef · node` without creating anything: `Some` if it is free (±1) or already a node.
    fn existing_scaled(&self, coef: Id, node: usize) -> Option<Id> {
        if self.value(coef).is_some_and(|c| c.abs() == 1.0) {
            return Some(reference(node, is_negated(coef)));
        }
        let k = node_of(coef);
        let p = *self.index.get(&Node::Mul(k.min(node), k.max(node)))?;
        Some(reference(p, is_negated(coef)))
    }

    /// `a + b` when summands of the two combine (`x − (x + y)` is `−y`, `2x + 3x` is `5x`),
    /// rebuilt from what is left if that costs no more than the one addition it replaces;
    /// `None` otherwise.
    fn cancel(&mut self, a: Id, b: Id) -> Option<Id> {
        let mut left = self.summands(a);
        let mut combined = false;
        for (k, n) in self.summands(b) {
            match left.iter().position(|&(_, m)| m == n) {
                Some(i) => {
                    left[i].0 = self.add(left[i].0, k);
                    if self.value(left[i].0) == Some(0.0) {
                        left.remove(i);
                    }
                    combined = true;
                }
                None => left.push((k, n)),
            }
        }
        if !combined || left.len() > 2 {
            return None;
        }
        let new_products = left
            .iter()
            .filter(|&&(k, n)| self.existing_scaled(k, n).is_none())
            .count();
        if left.len().saturating_sub(1) + new_products > 1 {
            return None;
        }
        let mut sum = self.zero();
        for (k, n) in left {
            let term = self.mul(k, reference(n, false));
            sum = self.add(sum, term);
        }
        Some(sum)
    }

    /// `a · b`, folded and shared.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        match (self.value(a), self.value(b)) {
            (Some(x), Some(y)) => return self.constant(x * y),
            (Some(x), _) | (_, Some(x)) if x == 0.0 => return self.zero(),
            (Some(x), _) if x == 1.0 => return b,
            (_, Some(y)) if y == 1.0 => return a,
            (Some(x), _) if x == -1.0 => return self.neg(b),
            (_, Some(y)) if y == -1.0 => return self.neg(a),
            _ => {}
        }
        let (na, nb) = (node_of(a), node_of(b));
        if self.is_constant(na) && self.is_constant(nb) {
            return self.constant_product(a, b);
        }
        let negated = is_negated(a) != is_negated(b);
        // k·(k'·x) is (k k')·x: one product, not two
        let folded = match (self.is_constant(na), self.is_constant(nb)) {
            (true, false) => Some((na, nb)),
            (false, true) => Some((nb, na)),
            _ => None,
        }
        .and_then(|(k, other)| match self.nodes[other] {
            Node::Mul(u, v) if self.is_constant(u) => Some((k, u, v)),
            Node::Mul(u, v) if self.is_constant(v) => Some((k, v, u)),
            _ => None,
        });
        if let Some((k, k2, x)) = folded {
            let kk = self.mul(reference(k, false), reference(k2, false));
            if self.value(kk) == Some(0.0) {
                return self.zero();
            }
            let kn = node_of(kk);
            let p = self.intern(Node::Mul(kn.min(x), kn.max(x)));
            return reference(p, negated != is_negated(kk));
        }
        reference(self.intern(Node::Mul(na.min(nb), na.max(nb))), negated)
    }

    /// `(sin x, cos x)`.
    pub fn sin_cos(&mut self, x: Id) -> (Id, Id) {
        if let Some(v) = self.constant_value(x) {
            return (self.constant(v.sin()), self.constant(v.cos()));
        }
        let n = node_of(x);
        let (s, c) = (self.intern(Node::Sin(n)), self.intern(Node::Cos(n)));
        // sin(−x) = −sin x, cos(−x) = cos x
        (reference(s, is_negated(x)), reference(c, false))
    }

    /// Every node's value with the inputs given by name (for tests of the enclosures).
    pub fn node_values(&self, inputs: &dyn Fn(&str) -> f64) -> Vec<f64> {
        let mut v = vec![0.0; self.nodes.len()];
        for (id, n) in self.nodes.iter().enumerate() {
            v[id] = match *n {
                Node::Const(b) => f64::from_bits(b),
                Node::Named(k) => self.consts[k].value,
                Node::Input(k) => inputs(&self.inputs[k]),
                Node::Sin(x) => v[x].sin(),
                Node::Cos(x) => v[x].cos(),
                Node::Add(a, b) => v[a] + v[b],
                Node::Sub(a, b) => v[a] - v[b],
                Node::Mul(a, b) => v[a] * v[b],
            };
        }
        v
    }

    /// Evaluates `outputs` numerically with the inputs given by name (missing ones are 0):
    /// how tests check the recursion before any code is compiled.
    pub fn eval(&self, inputs: &dyn Fn(&str) -> f64, outputs: &[Id]) -> Vec<f64> {
        let v = self.node_values(inputs);
        outputs
            .iter()
            .map(|&o| {
                let x = v[node_of(o)];
                if is_negated(o) {
                    -x
                } else {
                    x
                }
            })
            .collect()
    }

    /// Which product each sum fuses (`fma`), and which products are still computed on their
    /// own. A product read only by sums is fused into every one of them (recomputing `a·b`
    /// inside each fused multiply-add costs nothing, and drops the multiplication); a sum of
    /// two such products fuses the one ready later (the other is computed meanwhile).
    fn fusable_products(
        &self,
        order: &[usize],
        outputs: &[Id],
        memo: &mut Vec<Option<u32>>,
    ) -> (Vec<Option<usize>>, Vec<bool>) {
        let n_nodes = self.nodes.len();
        // uses other than as a term of a sum
        let mut other_uses = vec![0u32; n_nodes];
        for &o in outputs {
            other_uses[node_of(o)] += 1;
        }
        for &n in order {
            match self.nodes[n] {
                Node::Sin(x) | Node::Cos(x) => other_uses[x] += 1,
                Node::Mul(a, b) => {
                    other_uses[a] += 1;
                    other_uses[b] += 1;
                }
                Node::Add(a, b) | Node::Sub(a, b) if a == b => other_uses[a] += 2,
                _ => {}
            }
        }
        let product_of_sums =
            |m: usize| matches!(self.nodes[m], Node::Mul(..)) && other_uses[m] == 0;
        let mut fuse = vec![None; n_nodes];
        let mut computed = vec![true; n_nodes];
        for &m in order {
            if product_of_sums(m) {
                computed[m] = false;
            }
        }
        for &n in order {
            let (Node::Add(a, b) | Node::Sub(a, b)) = self.nodes[n] else {
                continue;
            };
            if a == b {
                continue;
            }
            let pick = match (product_of_sums(a), product_of_sums(b)) {
                (true, true) => {
                    if self.ready_time(memo, a) > self.ready_time(memo, b) {
                        Some(a)
                    } else {
                        Some(b)
                    }
                }
                (true, false) => Some(a),
                (false, true) => Some(b),
                (false, false) => None,
            };
            fuse[n] = pick;
            // the term not fused is read as a value
            for t in [a, b] {
                if Some(t) != pick {
                    computed[t] = true;
                }
            }
        }
        (fuse, computed)
    }

    /// Lowers the nodes the outputs need to statements; returns the block and the output
    /// expressions (a constant output is a literal). With `fma`, products are fused into the
    /// sums that read them (see `fusable_products`).
    pub fn lower(&self, outputs: &[Id], fma: bool) -> (Block, Vec<Expr>) {
        // Depth-first post-order from the outputs: each value is computed close to its first
        // use, which keeps fewer values live at once than the order of construction does
        // (fewer register spills in the compiled code).
        let mut order: Vec<usize> = Vec::new();
        let mut visited = vec![false; self.nodes.len()];
        let mut memo = Vec::new();
        // the outputs at the end of the longest chains first, so that the rest fills in
        let mut roots: Vec<usize> = outputs.iter().map(|&o| node_of(o)).collect();
        roots.sort_by_key(|&r| std::cmp::Reverse(self.ready_time(&mut memo, r)));
        for &root in &roots {
            let mut stack: Vec<(usize, bool)> = vec![(root, false)];
            while let Some((id, expanded)) = stack.pop() {
                if expanded {
                    order.push(id);
                    continue;
                }
                if visited[id] {
                    continue;
                }
                visited[id] = true;
                stack.push((id, true));
                match self.nodes[id] {
                    Node::Sin(x) | Node::Cos(x) => stack.push((x, false)),
                    Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) => {
                        // the deeper operand first (Sethi–Ullman): the shallow one is then
                        // computed just before the operation, not held across the other
                        let (first, second) =
                            if self.ready_time(&mut memo, a) >= self.ready_time(&mut memo, b) {
                                (a, b)
                            } else {
                                (b, a)
                            };
                        stack.push((second, false));
                        stack.push((first, false));
                    }
                    Node::Const(_) | Node::Named(_) | Node::Input(_) => {}
                }
            }
        }
        let (fuse, computed) = if fma {
            self.fusable_products(&order, outputs, &mut memo)
        } else {
            (vec![None; self.nodes.len()], vec![true; self.nodes.len()])
        };
        let names = self.statement_names(&order, &computed);
        let name = |id: usize| -> String {
            match self.nodes[id] {
                Node::Input(k) => self.inputs[k].clone(),
                Node::Sin(x) => self.sin_cos_names(x, &names).0,
                Node::Cos(x) => self.sin_cos_names(x, &names).1,
                _ => names.get(&id).cloned().unwrap_or_else(|| format!("t{id}")),
            }
        };
        let operand = |id: usize| -> Expr {
            match self.nodes[id] {
                Node::Const(b) => Expr::Lit(f64::from_bits(b)),
                Node::Named(k) => match self.constant_symbol(k) {
                    Some(symbol) => var(&symbol),
                    None => Expr::Lit(self.consts[k].value),
                },
                _ => var(&name(id)),
            }
        };
        // `x ± a·b` or `a·b − x` as one fused multiply-add
        let fused = |p: usize, other: usize, product_first: bool, subtract: bool| -> Expr {
            let Node::Mul(x, y) = self.nodes[p] else {
                unreachable!("only products are absorbed")
            };
            Expr::MulAdd {
                abc: Box::new([operand(x), operand(y), operand(other)]),
                negate_product: subtract && !product_first,
                negate_addend: subtract && product_first,
            }
        };
        let mut block = Block::default();
        let mut sincos_done = vec![false; self.nodes.len()];
        for &id in &order {
            if !computed[id] {
                continue;
            }
            match self.nodes[id] {
                Node::Add(a, b) | Node::Sub(a, b) if fuse[id].is_some() => {
                    let subtract = matches!(self.nodes[id], Node::Sub(..));
                    let e = if fuse[id] == Some(b) {
                        fused(b, a, false, subtract)
                    } else {
                        fused(a, b, true, subtract)
                    };
                    block.let_(&name(id), e);
                }
                Node::Const(_) | Node::Named(_) | Node::Input(_) => {}
                Node::Sin(x) | Node::Cos(x) => {
                    if !sincos_done[x] {
                        sincos_done[x] = true;
                        // an angle that is a sum (q + offset) was bound earlier
                        let (sin, cos) = self.sin_cos_names(x, &names);
                        block.stmts.push(Stmt::SinCos {
                            sin,
                            cos,
                            angle: name(x),
                        });
                    }
                }
                Node::Add(a, b) => block.let_(
                    &name(id),
                    Expr::Sum(vec![(false, operand(a)), (false, operand(b))]),
                ),
                Node::Sub(a, b) => block.let_(
                    &name(id),
                    Expr::Sum(vec![(false, operand(a)), (true, operand(b))]),
                ),
                Node::Mul(a, b) => block.let_(&name(id), Expr::Prod(vec![operand(a), operand(b)])),
            }
        }
        let outs = outputs
            .iter()
            .map(|&o| match (self.value(o), is_negated(o)) {
                (Some(x), _) => Expr::Lit(x),
                (None, true) => Expr::Sum(vec![(true, operand(node_of(o)))]),
                (None, false) => operand(node_of(o)),
            })
            .collect();
        (block, outs)
    }

    /// The joint whose angle node `x` is (`q6`, or `q6 + offset`): `"6"`.
    fn joint_of_angle(&self, x: usize) -> Option<String> {
        let joint = |n: usize| match self.nodes[n] {
            Node::Input(k) => self.inputs[k].strip_prefix('q').map(str::to_string),
            _ => None,
        };
        match self.nodes[x] {
            Node::Input(_) => joint(x),
            Node::Add(a, b) | Node::Sub(a, b) if self.is_constant(a) => joint(b),
            Node::Add(a, b) | Node::Sub(a, b) if self.is_constant(b) => joint(a),
            _ => None,
        }
    }

    /// `s6`, `c6` for joint 6's angle, as the harmonic form calls them.
    fn sin_cos_names(&self, x: usize, names: &HashMap<usize, String>) -> (String, String) {
        match self.joint_of_angle(x) {
            Some(j) => (format!("s{j}"), format!("c{j}")),
            None => {
                let base = names.get(&x).cloned().unwrap_or_else(|| format!("a{x}"));
                (format!("sin_{base}"), format!("cos_{base}"))
            }
        }
    }

    /// The names of the statements `order` computes: a labelled node by its label (`w3_z`),
    /// any other by the labelled statement it leads to and its rank there (`w3_z_2`). Both
    /// depend only on the structure of the computation, so an added or folded node renames
    /// nothing outside its own group.
    fn statement_names(&self, order: &[usize], computed: &[bool]) -> HashMap<usize, String> {
        let mut names = HashMap::new();
        let mut taken = std::collections::HashSet::new();
        // sines and cosines keep their joint's names
        for &n in order {
            if let Node::Sin(x) | Node::Cos(x) = self.nodes[n] {
                if let Some(j) = self.joint_of_angle(x) {
                    taken.insert(format!("s{j}"));
                    taken.insert(format!("c{j}"));
                }
            }
        }
        let mut unique = |base: String| -> String {
            let mut name = base.clone();
            let mut k = 2;
            while !taken.insert(name.clone()) {
                name = format!("{base}_v{k}");
                k += 1;
            }
            name
        };
        let statements: Vec<usize> = order
            .iter()
            .copied()
            .filter(|&n| {
                computed[n]
                    && matches!(self.nodes[n], Node::Add(..) | Node::Sub(..) | Node::Mul(..))
            })
            .collect();
        let mut waiting: Vec<usize> = Vec::new();
        for &n in &statements {
            match self.labels.get(&n) {
                Some(label) => {
                    let label = unique(label.clone());
                    for (k, &w) in waiting.iter().enumerate() {
                        names.insert(w, unique(format!("{label}_{}", k + 1)));
                    }
                    waiting.clear();
                    names.insert(n, label);
                }
                None => waiting.push(n),
            }
        }
        for (k, &w) in waiting.iter().enumerate() {
            names.insert(w, unique(format!("tail_{}", k + 1)));
        }
        names
    }

    /// Names the outputs (`tau3`, `m4_2`), over any label they had: what the emitted code
    /// returns reads as what it is.
    pub fn label_outputs(&mut self, outputs: &[Id], names: &[String]) {
        for (&o, name) in outputs.iter().zip(names) {
            let n = node_of(o);
            if matches!(self.nodes[n], Node::Add(..) | Node::Sub(..) | Node::Mul(..)) {
                self.labels.insert(n, name.clone());
            }
        }
    }
}

impl Graph {
    /// Worst-case absolute error of evaluating `outputs` in `float` arithmetic, over the input
    /// ranges `inputs`: a forward error analysis node by node, with the magnitudes of the
    /// exact intermediate values from interval arithmetic. Each operation rounds once (unit
    /// roundoff `u`), each literal is rounded to `float`, and each sine or cosine carries
    /// `trig_error` absolute on top of its argument's error (both have slope ≤ 1).
    pub fn rounding_bound(
        &self,
        float: Float,
        inputs: &dyn Fn(&str) -> Interval,
        trig_error: f64,
        outputs: &[Id],
    ) -> Vec<f64> {
        let u = match float {
            Float::F64 => f64::EPSILON / 2.0,
            Float::F32 => f64::from(f32::EPSILON) / 2.0,
        };
        let mut range = vec![Interval::ZERO; self.nodes.len()];
        let mut err = vec![0.0f64; self.nodes.len()];
        for (id, n) in self.nodes.iter().enumerate() {
            let (r, e) = match *n {
                Node::Const(_) | Node::Named(_) => {
                    let x = self.node_constant(id).unwrap_or(0.0);
                    let rounded = match float {
                        Float::F64 => x,
                        Float::F32 => f64::from(x as f32),
                    };
                    (Interval::point(x), (x - rounded).abs())
                }
                Node::Input(k) => (inputs(&self.inputs[k]), 0.0),
                Node::Sin(x) => (range[x].sin(), err[x] + trig_error),
                Node::Cos(x) => (range[x].cos(), err[x] + trig_error),
                Node::Add(a, b) | Node::Sub(a, b) => {
                    let r = if matches!(n, Node::Add(..)) {
                        range[a] + range[b]
                    } else {
                        range[a] - range[b]
                    };
                    let e = err[a] + err[b];
                    (r, e + u * (r.mag() + e))
                }
                Node::Mul(a, b) => {
                    let (ma, mb) = (range[a].mag(), range[b].mag());
                    let e = ma * err[b] + mb * err[a] + err[a] * err[b];
                    (range[a] * range[b], e + u * (ma + err[a]) * (mb + err[b]))
                }
            };
            range[id] = r;
            err[id] = e;
        }
        outputs.iter().map(|&o| err[node_of(o)]).collect()
    }
}

/// Cycles until a node's value is ready, roughly as a current x86-64 core sees it: which of
/// two products to fuse into their sum.
const LATENCY_MUL: u32 = 4;
const LATENCY_ADD: u32 = 3;
const LATENCY_SINCOS: u32 = 40;

impl Graph {
    /// The latest ready time of `outputs` in the latency model of `ready_time`: the length
    /// of the longest dependency chain, in cycles of a typical x86-64 core.
    pub fn latency(&self, outputs: &[Id]) -> u32 {
        let mut memo = Vec::new();
        outputs
            .iter()
            .map(|&o| self.ready_time(&mut memo, node_of(o)))
            .max()
            .unwrap_or(0)
    }

    fn ready_time(&self, memo: &mut Vec<Option<u32>>, n: usize) -> u32 {
        if memo.len() < self.nodes.len() {
            memo.resize(self.nodes.len(), None);
        }
        if let Some(t) = memo[n] {
            return t;
        }
        let t = match self.nodes[n] {
            Node::Const(_) | Node::Named(_) | Node::Input(_) => 0,
            Node::Sin(x) | Node::Cos(x) => self.ready_time(memo, x) + LATENCY_SINCOS,
            Node::Add(a, b) | Node::Sub(a, b) => {
                self.ready_time(memo, a).max(self.ready_time(memo, b)) + LATENCY_ADD
            }
            Node::Mul(a, b) => self.ready_time(memo, a).max(self.ready_time(memo, b)) + LATENCY_MUL,
        };
        memo[n] = Some(t);
        t
    }
}
