//! The order of a block's statements for an in-order core (a Cortex-M4F: 32 single-precision
//! registers, no reordering in hardware): register pressure first. The `f32` functions are
//! emitted in this order (see `Block::tokens_with`).
//!
//! A list scheduler: among the statements whose operands are computed, the one that ends the
//! life of the most values the block defines, less the one it defines itself, goes next; ties
//! go to the earlier statement of the given order, which keeps a chain together. The joints'
//! sines and cosines go first (their call is at the top anyway). Arguments and constants do
//! not count as live values: the compiler reloads them from memory rather than spilling
//! them. Only independent statements trade places and every statement keeps its
//! expression, so the values are bit-identical to the given order.

use std::collections::{BTreeSet, HashMap};

use super::{collect_vars, Block, Stmt};

/// The names a statement defines and the ones it reads.
fn defines_reads(s: &Stmt) -> (Vec<&str>, BTreeSet<String>) {
    match s {
        Stmt::Let { name, expr } => {
            let mut reads = BTreeSet::new();
            collect_vars(expr, &mut reads);
            (vec![name.as_str()], reads)
        }
        Stmt::SinCos { sin, cos, angle } => (
            vec![sin.as_str(), cos.as_str()],
            BTreeSet::from([angle.clone()]),
        ),
    }
}

/// `block` reordered for register pressure (see the module's docs).
/// A value no statement reads is an output: it is live to the end either way.
pub(super) fn in_order(block: &Block) -> Block {
    let stmts = &block.stmts;
    let n = stmts.len();
    let parts: Vec<(Vec<&str>, BTreeSet<String>)> = stmts.iter().map(defines_reads).collect();
    let mut definer: HashMap<&str, usize> = HashMap::new();
    for (i, (defines, _)) in parts.iter().enumerate() {
        for &d in defines {
            if definer.insert(d, i).is_some() {
                // a name bound twice: the order is the meaning, keep it
                return block.clone();
            }
        }
    }
    // the statements each reads from (deduplicated), the values by their defining statement:
    // a `SinCos` defines two, counted as one value here, as they are computed together
    let reads: Vec<Vec<usize>> = parts
        .iter()
        .map(|(_, read)| {
            let mut r: Vec<usize> = read
                .iter()
                .filter_map(|v| definer.get(v.as_str()).copied())
                .collect();
            r.sort_unstable();
            r.dedup();
            r
        })
        .collect();
    let mut readers: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut uses_left = vec![0u32; n];
    for (i, r) in reads.iter().enumerate() {
        for &d in r {
            readers[d].push(i);
            uses_left[d] += 1;
        }
    }
    let trig = |i: usize| matches!(stmts[i], Stmt::SinCos { .. });
    let score = |i: usize, uses_left: &[u32]| -> i64 {
        if trig(i) {
            return i64::MAX / 2;
        }
        reads[i].iter().filter(|&&d| uses_left[d] == 1).count() as i64 - 1
    };
    let mut waiting: Vec<usize> = reads.iter().map(Vec::len).collect();
    let mut done = vec![false; n];
    let mut current = vec![0i64; n];
    // (−score, position): the first element is the next statement
    let mut ready: BTreeSet<(i64, usize)> = BTreeSet::new();
    for i in 0..n {
        if waiting[i] == 0 {
            current[i] = score(i, &uses_left);
            ready.insert((-current[i], i));
        }
    }
    let mut order = Vec::with_capacity(n);
    while let Some((key, i)) = ready.pop_first() {
        debug_assert_eq!(key, -current[i]);
        done[i] = true;
        order.push(i);
        for &d in &reads[i] {
            uses_left[d] -= 1;
            if uses_left[d] == 1 {
                // its one reader left now ends its life, if that reader is ready
                for &j in &readers[d] {
                    if !done[j] && waiting[j] == 0 {
                        ready.remove(&(-current[j], j));
                        current[j] = score(j, &uses_left);
                        ready.insert((-current[j], j));
                    }
                }
            }
        }
        for &j in &readers[i] {
            waiting[j] -= 1;
            if waiting[j] == 0 {
                current[j] = score(j, &uses_left);
                ready.insert((-current[j], j));
            }
        }
    }
    // every statement reads only earlier ones, so each becomes ready
    debug_assert_eq!(order.len(), n);
    Block {
        stmts: order.into_iter().map(|i| stmts[i].clone()).collect(),
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::super::super::graph::{Graph, Id};
    use super::super::Expr;
    use super::*;

    /// The block's outputs, evaluated statement by statement in f64 (`mul_add` as `a·b + c`,
    /// rounded twice, as on a core without fusion), and the most values the block defines
    /// that are live at once (defined, and read later or an output).
    fn run(block: &Block, outs: &[Expr], inputs: &HashMap<String, f64>) -> (Vec<u64>, usize) {
        fn eval(e: &Expr, env: &HashMap<String, f64>) -> f64 {
            match e {
                Expr::Lit(x) => *x,
                Expr::Var(v) => env[v],
                Expr::Sum(items) => items.iter().fold(0.0, |s, (neg, e)| {
                    if *neg {
                        s - eval(e, env)
                    } else {
                        s + eval(e, env)
                    }
                }),
                Expr::Prod(items) => items.iter().fold(1.0, |p, e| p * eval(e, env)),
                Expr::MulAdd {
                    abc,
                    negate_product,
                    negate_addend,
                } => {
                    let p = eval(&abc[0], env) * eval(&abc[1], env);
                    let c = eval(&abc[2], env);
                    let p = if *negate_product { -p } else { p };
                    p + if *negate_addend { -c } else { c }
                }
            }
        }
        let mut last_read: HashMap<String, usize> = HashMap::new();
        for (i, s) in block.stmts.iter().enumerate() {
            for v in defines_reads(s).1 {
                last_read.insert(v, i);
            }
        }
        for e in outs {
            let mut read = BTreeSet::new();
            collect_vars(e, &mut read);
            for v in read {
                last_read.insert(v, usize::MAX);
            }
        }
        let mut env = inputs.clone();
        let (mut live, mut most) = (0usize, 0usize);
        for (i, s) in block.stmts.iter().enumerate() {
            match s {
                Stmt::Let { name, expr } => {
                    let v = eval(expr, &env);
                    env.insert(name.clone(), v);
                }
                Stmt::SinCos { sin, cos, angle } => {
                    let x = env[angle];
                    env.insert(sin.clone(), x.sin());
                    env.insert(cos.clone(), x.cos());
                }
            }
            live += defines_reads(s)
                .0
                .iter()
                .filter(|d| last_read.contains_key(**d))
                .count();
            most = most.max(live);
            live -= last_read
                .iter()
                .filter(|(v, &l)| l == i && !inputs.contains_key(*v))
                .count();
        }
        (outs.iter().map(|e| eval(e, &env).to_bits()).collect(), most)
    }

    /// Six outputs built from many chains over four joints, which meet late: where the order
    /// decides how many values are live.
    fn chains(g: &mut Graph) -> Vec<Id> {
        let q: Vec<Id> = (1..=4).map(|i| g.input(&format!("q{i}"))).collect();
        let v: Vec<Id> = (1..=4).map(|i| g.input(&format!("qd{i}"))).collect();
        let trig: Vec<(Id, Id)> = q.iter().map(|&x| g.sin_cos(x)).collect();
        let mut outs = Vec::new();
        for k in 0..6 {
            let mut acc = g.constant(0.5 + k as f64);
            for (j, &(s, c)) in trig.iter().enumerate() {
                let a = g.mul(s, v[(j + k) % 4]);
                let b = g.mul(c, v[(j + 2 * k) % 4]);
                let t = g.add(a, b);
                let w = g.constant(1.25 * (k + j) as f64 + 0.75);
                let t = g.mul(t, w);
                acc = g.add(acc, t);
                acc = g.mul(acc, c);
            }
            outs.push(acc);
        }
        outs
    }

    #[test]
    fn keeps_the_values_with_no_more_live_values() {
        let mut g = Graph::default();
        let outs = chains(&mut g);
        let inputs: HashMap<String, f64> = (1..=4)
            .flat_map(|i| {
                [
                    (format!("q{i}"), 0.3 * i as f64 - 0.7),
                    (format!("qd{i}"), 1.1 - 0.4 * i as f64),
                ]
            })
            .collect();
        for fma in [false, true] {
            let (block, o) = g.lower(&outs, fma);
            let scheduled = in_order(&block);
            assert_eq!(block.stmts.len(), scheduled.stmts.len());
            let (v1, live1) = run(&block, &o, &inputs);
            let (v2, live2) = run(&scheduled, &o, &inputs);
            assert_eq!(v1, v2, "fma = {fma}");
            assert!(
                live2 <= live1,
                "fma = {fma}: {live2} live values against {live1}"
            );
            eprintln!("fma = {fma}: at most {live1} live values, scheduled {live2}");
        }
    }
}
