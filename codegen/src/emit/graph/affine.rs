//! Affine arithmetic over the graph: each node as `x₀ + Σ xᵢ εᵢ ± r` with one noise symbol
//! `εᵢ ∈ [−1, 1]` per velocity, acceleration and joint sine or cosine, so that a difference of
//! two values that depend on the same inputs in the same way cancels (the dependency problem
//! of plain intervals). What is not affine (a product's quadratic part) and every rounding
//! error go into the independent radius `r`, rounded upward, so the enclosure is sound. The
//! sine and cosine of a joint are independent symbols (`s² + c² = 1` is not used).

use super::{Graph, Node};
use crate::interval::{add_up, mul_up, Interval};

/// Unit roundoff with margin: every coefficient below is one to three roundings away from
/// exact.
const U: f64 = f64::EPSILON;

#[derive(Clone)]
struct Affine {
    x0: f64,
    xs: Vec<f64>,
    r: f64,
}

impl Affine {
    fn radius(&self) -> f64 {
        self.xs.iter().fold(self.r, |acc, x| add_up(acc, x.abs()))
    }

    fn interval(&self) -> Interval {
        let rad = add_up(self.radius(), mul_up(self.x0.abs(), U));
        Interval::new(self.x0 - rad, self.x0 + rad)
            .map(|i| Interval::new(next_down(i.lo()), next_up(i.hi())).unwrap_or(i))
            .unwrap_or(Interval::ENTIRE)
    }

    fn symbol(range: Interval, k: usize, n: usize) -> Affine {
        let mut xs = vec![0.0; n];
        // the half width rounded upward on both sides of the (rounded) midpoint
        let x0 = range.mid();
        let half = add_up(range.hi(), -x0).max(add_up(x0, -range.lo()));
        xs[k] = half;
        Affine {
            x0,
            xs,
            r: mul_up(half.abs() + x0.abs(), U),
        }
    }

    fn constant(x: f64, n: usize) -> Affine {
        Affine {
            x0: x,
            xs: vec![0.0; n],
            r: 0.0,
        }
    }

    fn add(&self, o: &Affine, sign: f64) -> Affine {
        let mut r = add_up(self.r, o.r);
        let x0 = self.x0 + sign * o.x0;
        r = add_up(r, mul_up(x0.abs(), U));
        let xs = self
            .xs
            .iter()
            .zip(&o.xs)
            .map(|(a, b)| {
                let c = a + sign * b;
                r = add_up(r, mul_up(c.abs(), U));
                c
            })
            .collect();
        Affine { x0, xs, r }
    }

    fn mul(&self, o: &Affine) -> Affine {
        let x0 = self.x0 * o.x0;
        // the quadratic part and the radii's cross terms
        let mut r = add_up(
            add_up(mul_up(self.x0.abs(), o.r), mul_up(o.x0.abs(), self.r)),
            mul_up(self.radius(), o.radius()),
        );
        r = add_up(r, mul_up(x0.abs(), U));
        let xs = self
            .xs
            .iter()
            .zip(&o.xs)
            .map(|(a, b)| {
                let c = self.x0 * b + o.x0 * a;
                let size = add_up((self.x0 * b).abs(), (o.x0 * a).abs());
                r = add_up(r, mul_up(size, 3.0 * U));
                c
            })
            .collect();
        Affine {
            x0,
            xs,
            r: add_up(r, f64::MIN_POSITIVE),
        }
    }
}

fn next_up(x: f64) -> f64 {
    x + x.abs() * U + f64::MIN_POSITIVE
}

fn next_down(x: f64) -> f64 {
    x - x.abs() * U - f64::MIN_POSITIVE
}

impl Graph {
    /// The enclosure of every node by affine arithmetic, intersected with the interval
    /// enclosure `ranges` (both hold, so their intersection does).
    pub fn affine_ranges(&self, ranges: &[Interval]) -> Vec<Interval> {
        // one symbol per non-constant input and per sine or cosine
        let mut symbol = vec![None; self.nodes.len()];
        let mut count = 0;
        for (id, n) in self.nodes.iter().enumerate() {
            if matches!(n, Node::Input(_) | Node::Sin(_) | Node::Cos(_)) && !ranges[id].is_point() {
                symbol[id] = Some(count);
                count += 1;
            }
        }
        let mut forms: Vec<Affine> = Vec::with_capacity(self.nodes.len());
        let mut out = Vec::with_capacity(self.nodes.len());
        for (id, n) in self.nodes.iter().enumerate() {
            let f = match (*n, symbol[id]) {
                (_, Some(k)) => Affine::symbol(ranges[id], k, count),
                (Node::Const(_) | Node::Named(_), _) => {
                    Affine::constant(self.node_constant(id).unwrap_or(0.0), count)
                }
                (Node::Add(a, b), _) => forms[a].add(&forms[b], 1.0),
                (Node::Sub(a, b), _) => forms[a].add(&forms[b], -1.0),
                (Node::Mul(a, b), _) => forms[a].mul(&forms[b]),
                // a point input, or the sine of a constant: its interval
                _ => Affine::constant(ranges[id].mid(), count),
            };
            let i = f.interval();
            let both = Interval::new(i.lo().max(ranges[id].lo()), i.hi().min(ranges[id].hi()))
                .unwrap_or(ranges[id]);
            out.push(both);
            forms.push(f);
        }
        out
    }
}
