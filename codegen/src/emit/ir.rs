//! A tiny straight-line expression language: what the emitter builds, counts and renders.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

mod schedule;

/// Floating-point type of the emitted code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Float {
    /// Double precision.
    F64,
    /// Single precision.
    F32,
}

impl Float {
    /// The Rust type.
    pub fn ty(self) -> TokenStream {
        match self {
            Float::F64 => quote!(f64),
            Float::F32 => quote!(f32),
        }
    }

    /// `x` as a literal of this type.
    pub fn lit(self, x: f64) -> TokenStream {
        // `Display` of a float is the shortest string that reads back to the same value
        let l = match self {
            Float::F64 => Literal::f64_unsuffixed(x),
            Float::F32 => Literal::f32_unsuffixed(x as f32),
        };
        quote!(#l)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    Lit(f64),
    Var(String),
    /// `Σ ± e`, the bool true for a subtracted item.
    Sum(Vec<(bool, Expr)>),
    Prod(Vec<Expr>),
    /// `±a·b ± c` as one fused multiply-add (the kernel's `mul_add`, imported by every file that uses it); the signs cost nothing
    /// (x86 has all four forms).
    MulAdd {
        abc: Box<[Expr; 3]>,
        negate_product: bool,
        negate_addend: bool,
    },
}

/// Operation counts of emitted code.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Ops {
    /// Multiplications.
    pub mul: usize,
    /// Additions and subtractions (a negation counts as one).
    pub add: usize,
    /// Sine–cosine pairs.
    pub trig: usize,
    /// Of the multiplications and additions, pairs written as one fused multiply-add.
    pub fma: usize,
}

impl std::ops::AddAssign for Ops {
    fn add_assign(&mut self, o: Ops) {
        self.mul += o.mul;
        self.add += o.add;
        self.trig += o.trig;
        self.fma += o.fma;
    }
}

impl Ops {
    /// Multiplications and additions.
    pub fn total(&self) -> usize {
        self.mul + self.add
    }
}

pub fn var(name: &str) -> Expr {
    Expr::Var(name.to_string())
}

/// `coef · e`, folding ±1 and 0 away; `None` when zero.
pub fn scaled(coef: f64, e: Expr) -> Option<(bool, Expr)> {
    if coef == 0.0 {
        None
    } else if coef.abs() == 1.0 {
        Some((coef < 0.0, e))
    } else {
        Some((coef < 0.0, Expr::Prod(vec![Expr::Lit(coef.abs()), e])))
    }
}

/// Adds the names `e` reads to `into`.
pub fn collect_vars(e: &Expr, into: &mut std::collections::BTreeSet<String>) {
    match e {
        Expr::Lit(_) => {}
        Expr::Var(v) => {
            into.insert(v.clone());
        }
        Expr::Sum(items) => items.iter().for_each(|(_, x)| collect_vars(x, into)),
        Expr::Prod(items) => items.iter().for_each(|x| collect_vars(x, into)),
        Expr::MulAdd { abc, .. } => abc.iter().for_each(|x| collect_vars(x, into)),
    }
}

impl Expr {
    pub fn ops(&self) -> Ops {
        match self {
            Expr::Lit(_) | Expr::Var(_) => Ops::default(),
            Expr::Sum(items) => {
                let mut o = Ops {
                    add: items.len().saturating_sub(1),
                    ..Ops::default()
                };
                // a leading subtraction is a negation
                if items.first().is_some_and(|(neg, _)| *neg) {
                    o.add += 1;
                }
                for (_, e) in items {
                    o += e.ops();
                }
                o
            }
            Expr::Prod(items) => {
                let mut o = Ops {
                    mul: items.len().saturating_sub(1),
                    ..Ops::default()
                };
                for e in items {
                    o += e.ops();
                }
                o
            }
            Expr::MulAdd { abc, .. } => {
                let mut o = Ops {
                    mul: 1,
                    add: 1,
                    fma: 1,
                    ..Ops::default()
                };
                for e in abc.iter() {
                    o += e.ops();
                }
                o
            }
        }
    }

    pub fn tokens(&self, float: Float) -> TokenStream {
        match self {
            Expr::Lit(x) if *x < 0.0 => {
                let l = float.lit(-x);
                quote!(-#l)
            }
            Expr::Lit(x) => float.lit(*x),
            Expr::Var(name) => {
                let id = Ident::new(name, Span::call_site());
                quote!(#id)
            }
            Expr::Sum(items) if items.is_empty() => float.lit(0.0),
            Expr::Sum(items) => {
                let mut out = TokenStream::new();
                for (i, (neg, e)) in items.iter().enumerate() {
                    let t = e.tokens(float);
                    out.extend(match (i, neg) {
                        (0, false) => t,
                        (0, true) => quote!(-#t),
                        (_, false) => quote!(+ #t),
                        (_, true) => quote!(- #t),
                    });
                }
                out
            }
            Expr::MulAdd {
                abc,
                negate_product,
                negate_addend,
            } => {
                let [a, b, c] = [&abc[0], &abc[1], &abc[2]].map(|e| e.tokens(float));
                let f = match float {
                    Float::F64 => quote!(mul_add),
                    Float::F32 => quote!(mul_addf),
                };
                let a = if *negate_product { quote!(-#a) } else { a };
                let c = if *negate_addend { quote!(-#c) } else { c };
                quote!(#f(#a, #b, #c))
            }
            Expr::Prod(items) => {
                let mut out = TokenStream::new();
                for (i, e) in items.iter().enumerate() {
                    let t = match e {
                        Expr::Sum(s) if s.len() > 1 || s.first().is_some_and(|x| x.0) => {
                            let inner = e.tokens(float);
                            quote!((#inner))
                        }
                        _ => e.tokens(float),
                    };
                    if i > 0 {
                        out.extend(quote!(*));
                    }
                    out.extend(t);
                }
                out
            }
        }
    }
}

/// `let name = expr;` statements in order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Block {
    pub stmts: Vec<Stmt>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Stmt {
    /// `let (s, c) = sincos(q);`
    SinCos {
        sin: String,
        cos: String,
        angle: String,
    },
    Let {
        name: String,
        expr: Expr,
    },
}

impl Block {
    pub fn let_(&mut self, name: &str, expr: Expr) {
        // A sum of thousands of terms is a left-deep tree thousands of levels deep, which
        // can overflow the compiler's stack: bind it in chunks of partial sums instead.
        const CHUNK: usize = 32;
        let expr = match expr {
            Expr::Sum(items) if items.len() > CHUNK => {
                let chunks: Vec<Vec<(bool, Expr)>> =
                    items.chunks(CHUNK).map(|c| c.to_vec()).collect();
                let last = chunks.len() - 1;
                let mut acc: Option<String> = None;
                let mut final_expr = Expr::Lit(0.0);
                for (i, chunk) in chunks.into_iter().enumerate() {
                    let mut part = Vec::with_capacity(chunk.len() + 1);
                    if let Some(prev) = &acc {
                        part.push((false, Expr::Var(prev.clone())));
                    }
                    part.extend(chunk);
                    if i == last {
                        final_expr = Expr::Sum(part);
                    } else {
                        let partial = format!("{name}_part{i}");
                        self.stmts.push(Stmt::Let {
                            name: partial.clone(),
                            expr: Expr::Sum(part),
                        });
                        acc = Some(partial);
                    }
                }
                final_expr
            }
            e => e,
        };
        self.stmts.push(Stmt::Let {
            name: name.to_string(),
            expr,
        });
    }

    pub fn ops(&self) -> Ops {
        let mut o = Ops::default();
        for s in &self.stmts {
            match s {
                Stmt::SinCos { .. } => o.trig += 1,
                Stmt::Let { expr, .. } => o += expr.ops(),
            }
        }
        o
    }

    /// Where the joints' sines and cosines can be computed together: the index of the first
    /// `SinCos` and the `Let`s its angles need, moved before it (an angle such as `q + offset`
    /// defined later from inputs only). `None` when some angle depends on other statements.
    fn sincos_group(&self) -> Option<(usize, Vec<usize>)> {
        let at: Vec<usize> = (0..self.stmts.len())
            .filter(|&i| matches!(self.stmts[i], Stmt::SinCos { .. }))
            .collect();
        let first = *at.first()?;
        if at.len() < 2 {
            return None;
        }
        let defined: std::collections::HashMap<&str, usize> = self
            .stmts
            .iter()
            .enumerate()
            .filter_map(|(i, s)| match s {
                Stmt::Let { name, .. } => Some((name.as_str(), i)),
                Stmt::SinCos { .. } => None,
            })
            .collect();
        let mut hoisted = Vec::new();
        for &i in &at {
            let Stmt::SinCos { angle, .. } = &self.stmts[i] else {
                continue;
            };
            match defined.get(angle.as_str()) {
                None => {}
                Some(&d) if d < first => {}
                Some(&d) => {
                    let Stmt::Let { expr, .. } = &self.stmts[d] else {
                        return None;
                    };
                    let mut vars = std::collections::BTreeSet::new();
                    collect_vars(expr, &mut vars);
                    if vars.iter().any(|v| defined.contains_key(v.as_str())) {
                        return None;
                    }
                    hoisted.push(d);
                }
            }
        }
        hoisted.sort_unstable();
        Some((first, hoisted))
    }

    pub fn tokens(&self, float: Float) -> TokenStream {
        self.tokens_with(float, TokenStream::new())
    }

    /// The statements, with `after_trig` placed right after the joints' sines and cosines
    /// (at the start when they are not computed together). In `f32`, in the order for
    /// in-order cores (`schedule`): single precision is for controllers with an `f32` FPU,
    /// in-order cores mostly, while out-of-order cores reorder whatever the source order.
    pub fn tokens_with(&self, float: Float, after_trig: TokenStream) -> TokenStream {
        match float {
            Float::F32 => schedule::in_order(self).tokens_in_order(float, after_trig),
            Float::F64 => self.tokens_in_order(float, after_trig),
        }
    }

    /// `tokens_with`, the statements in the block's order.
    fn tokens_in_order(&self, float: Float, after_trig: TokenStream) -> TokenStream {
        let mut out = TokenStream::new();
        let mut after_trig = Some(after_trig);
        let (single, all) = match float {
            Float::F64 => (quote!(kernel::sincos), quote!(kernel::sincos_all)),
            Float::F32 => (quote!(kernel::sincosf), quote!(kernel::sincosf_all)),
        };
        let let_tokens = |name: &str, expr: &Expr| {
            let n = ident(name);
            let e = expr.tokens(float);
            quote!(let #n = #e;)
        };
        // all joints' sines and cosines in one call: one range check, and a loop the
        // compiler can vectorise
        let group = self.sincos_group();
        if !matches!(group, Some((0, _))) {
            // statements before the trigonometry may read any argument
            out.extend(after_trig.take());
        }
        for (i, s) in self.stmts.iter().enumerate() {
            if let Some((first, hoisted)) = &group {
                if i == *first {
                    for &h in hoisted {
                        if let Stmt::Let { name, expr } = &self.stmts[h] {
                            out.extend(let_tokens(name, expr));
                        }
                    }
                    let (mut sins, mut coss, mut angles) = (Vec::new(), Vec::new(), Vec::new());
                    for s in &self.stmts {
                        if let Stmt::SinCos { sin, cos, angle } = s {
                            sins.push(ident(sin));
                            coss.push(ident(cos));
                            angles.push(ident(angle));
                        }
                    }
                    out.extend(quote!(let ([#(#sins),*], [#(#coss),*]) = #all([#(#angles),*]);));
                    out.extend(after_trig.take());
                }
                if matches!(s, Stmt::SinCos { .. }) || hoisted.contains(&i) {
                    continue;
                }
            }
            out.extend(match s {
                Stmt::SinCos { sin, cos, angle } => {
                    let (s, c, a) = (ident(sin), ident(cos), ident(angle));
                    quote!(let (#s, #c) = #single(#a);)
                }
                Stmt::Let { name, expr } => let_tokens(name, expr),
            });
        }
        out
    }
}

pub fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}
