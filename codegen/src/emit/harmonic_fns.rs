//! The harmonic form's functions of one model variant (the simplified model, the full model,
//! the simplified structure with parameters read at run time): `mass_matrix`, `h_vector`,
//! `torque` as flat sums of trigonometric terms.

use proc_macro2::TokenStream;
use quote::quote;

use super::emitted::OpReport;
use super::forms::{self, FunctionForm};
use super::functions::{body, eliminate_dead, Params, Wanted};
use super::ir::{self, ident, Float, Ops};
use super::literals::usize_lit;
use crate::harmonic::HarmonicForm;
use crate::params::BaseModel;
use crate::simplify::Simplified;

/// `mass_matrix_and_h_vector` as the pair of the module's own two functions, for forms with
/// nothing to share between them.
pub(super) fn fused_by_calls(float: Float, dof: usize, with_params: bool) -> TokenStream {
    let f = float.ty();
    let n = usize_lit(dof);
    let (pa, pc) = if with_params {
        (quote!(, p: &Params), quote!(, p))
    } else {
        (quote!(), quote!())
    };
    quote! {
        /// `(mass_matrix(q), h_vector(q, qd))`, with their bounds.
        #[inline]
        pub fn mass_matrix_and_h_vector(q: &[#f; #n], qd: &[#f; #n] #pa) -> ([[#f; #n]; #n], [#f; #n]) {
            (mass_matrix(q #pc), h_vector(q, qd #pc))
        }
    }
}

pub(super) struct Variant<'a> {
    pub(super) m: Vec<HarmonicForm>,
    pub(super) h: Vec<HarmonicForm>,
    pub(super) base: &'a BaseModel,
    pub(super) dof: usize,
    /// `Some(names)`: parameters read at run time from `p: &Params`.
    pub(super) runtime: Option<Vec<Option<String>>>,
    /// Every standard parameter's name, for the constants table.
    pub(super) names: Vec<String>,
}

pub(super) fn arg_names(prefix: &str, n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("{prefix}{i}")).collect()
}

/// `let [q1, _, q3] = *q;` keeping only the names the body reads.
pub(super) fn destructure(
    arg: &str,
    names: &[String],
    live: &std::collections::BTreeSet<String>,
) -> TokenStream {
    let arg = ident(arg);
    let pats = names.iter().map(|n| {
        if live.contains(n) {
            let i = ident(n);
            quote!(#i)
        } else {
            quote!(_)
        }
    });
    if names.iter().any(|n| live.contains(n)) {
        quote!(let [#(#pats),*] = *#arg;)
    } else {
        quote!(let _ = #arg;)
    }
}

pub(super) fn entry(name: &Option<String>, float: Float) -> TokenStream {
    match name {
        Some(n) => {
            let i = ident(n);
            quote!(#i)
        }
        None => float.lit(0.0),
    }
}

impl<'a> Variant<'a> {
    /// The simplified model, its parameters named from the constants table.
    pub(super) fn simplified(base: &'a BaseModel, s: &Simplified) -> Variant<'a> {
        Variant {
            m: s.m.iter().map(|c| c.simplified.clone()).collect(),
            h: s.h.iter().map(|c| c.simplified.clone()).collect(),
            base,
            dof: s.dof,
            runtime: None,
            names: forms::parameter_names(base),
        }
    }

    /// The full model (every term kept).
    pub(super) fn full(base: &'a BaseModel, s: &Simplified) -> Variant<'a> {
        Variant {
            m: s.m.iter().map(|c| c.compressed.clone()).collect(),
            h: s.h.iter().map(|c| c.compressed.clone()).collect(),
            base,
            dof: s.dof,
            runtime: None,
            names: forms::parameter_names(base),
        }
    }

    /// The simplified structure with the base parameters read at run time from `p: &Params`.
    pub(super) fn with_params(base: &'a BaseModel, s: &Simplified) -> Variant<'a> {
        let mut runtime = vec![None; base.values.len()];
        for p in &base.params {
            runtime[usize::from(p.id)] = Some(format!("p_{}", p.name.to_lowercase()));
        }
        Variant {
            runtime: Some(runtime),
            ..Variant::simplified(base, s)
        }
    }
}

impl Variant<'_> {
    pub(super) fn params(&self) -> Params<'_> {
        match &self.runtime {
            Some(names) => Params::Runtime(names),
            None => Params::Named {
                values: &self.base.values,
                names: &self.names,
            },
        }
    }

    /// The `p: &Params` argument and its destructuring, when parameters are read at run time.
    pub(super) fn params_arg(
        &self,
        live: &std::collections::BTreeSet<String>,
    ) -> (TokenStream, TokenStream) {
        match &self.runtime {
            None => (quote!(), quote!()),
            Some(names) => {
                // locals are `p_<field>`, so no parameter name can clash with the body's names
                let used = names
                    .iter()
                    .flatten()
                    .filter(|n| live.contains(*n))
                    .map(|n| {
                        let local = ident(n);
                        let field = ident(n.trim_start_matches("p_"));
                        quote!(#field: #local)
                    });
                (
                    quote!(, p: &Params),
                    quote!(let Params { #(#used,)* .. } = *p;),
                )
            }
        }
    }

    pub(super) fn mass_matrix(&self, float: Float, doc: &str) -> (TokenStream, Ops) {
        let n = self.dof;
        let nl = usize_lit(n);
        let mut b = body(
            &self.base.model.chain,
            &self.params(),
            &Wanted {
                m: Some(&self.m),
                h: None,
            },
        );
        let outputs: Vec<String> = b.m_names.iter().flatten().cloned().collect();
        let live = eliminate_dead(&mut b.block, &outputs);
        let ops = b.block.ops();
        let stmts = b.block.tokens(float);
        let f = float.ty();
        let q = destructure("q", &arg_names("q", n), &live);
        let (pa, pd) = self.params_arg(&live);
        let rows = (0..n).map(|i| {
            let cols =
                (0..n).map(|j| entry(&b.m_names[i.max(j) * (i.max(j) + 1) / 2 + i.min(j)], float));
            quote!([#(#cols),*])
        });
        let doc = format!(" {doc}");
        let code = quote! {
            #[doc = #doc]
            #[inline]
            pub fn mass_matrix(q: &[#f; #nl] #pa) -> [[#f; #nl]; #nl] {
                #q
                #pd
                #stmts
                [#(#rows),*]
            }
        };
        (code, ops)
    }

    pub(super) fn h_vector(&self, float: Float, doc: &str) -> (TokenStream, Ops) {
        let n = self.dof;
        let nl = usize_lit(n);
        let mut b = body(
            &self.base.model.chain,
            &self.params(),
            &Wanted {
                m: None,
                h: Some(&self.h),
            },
        );
        let outputs: Vec<String> = b.h_names.iter().flatten().cloned().collect();
        let live = eliminate_dead(&mut b.block, &outputs);
        let ops = b.block.ops();
        let stmts = b.block.tokens(float);
        let f = float.ty();
        let q = destructure("q", &arg_names("q", n), &live);
        let qd = destructure("qd", &arg_names("qd", n), &live);
        let (pa, pd) = self.params_arg(&live);
        let out = b.h_names.iter().map(|h| entry(h, float));
        let doc = format!(" {doc}");
        let code = quote! {
            #[doc = #doc]
            #[inline]
            pub fn h_vector(q: &[#f; #nl], qd: &[#f; #nl] #pa) -> [#f; #nl] {
                #q
                #qd
                #pd
                #stmts
                [#(#out),*]
            }
        };
        (code, ops)
    }

    pub(super) fn torque(&self, float: Float, doc: &str) -> (TokenStream, Ops) {
        let n = self.dof;
        let nl = usize_lit(n);
        let mut b = body(
            &self.base.model.chain,
            &self.params(),
            &Wanted {
                m: Some(&self.m),
                h: Some(&self.h),
            },
        );
        let qdd = arg_names("qdd", n);
        let mut taus = Vec::new();
        for i in 0..n {
            let mut items: Vec<(bool, ir::Expr)> = Vec::new();
            if let Some(h) = &b.h_names[i] {
                items.push((false, ir::var(h)));
            }
            for (j, a) in qdd.iter().enumerate() {
                if let Some(m) = &b.m_names[i.max(j) * (i.max(j) + 1) / 2 + i.min(j)] {
                    items.push((false, ir::Expr::Prod(vec![ir::var(m), ir::var(a)])));
                }
            }
            let name = format!("tau{}", i + 1);
            if items.is_empty() {
                taus.push(None);
            } else {
                b.block.let_(&name, ir::Expr::Sum(items));
                taus.push(Some(name));
            }
        }
        let outputs: Vec<String> = taus.iter().flatten().cloned().collect();
        let live = eliminate_dead(&mut b.block, &outputs);
        let ops = b.block.ops();
        let stmts = b.block.tokens(float);
        let f = float.ty();
        let q = destructure("q", &arg_names("q", n), &live);
        let qd = destructure("qd", &arg_names("qd", n), &live);
        let qdd_d = destructure("qdd", &qdd, &live);
        let (pa, pd) = self.params_arg(&live);
        let out = taus.iter().map(|t| entry(t, float));
        let doc = format!(" {doc}");
        let code = quote! {
            #[doc = #doc]
            #[inline]
            pub fn torque(q: &[#f; #nl], qd: &[#f; #nl], qdd: &[#f; #nl] #pa) -> [#f; #nl] {
                #q
                #qd
                #qdd_d
                #pd
                #stmts
                [#(#out),*]
            }
        };
        (code, ops)
    }

    /// The four functions; `wrap` turns the rigid-body `torque` into the module's (friction
    /// added, when the robot has friction).
    pub(super) fn all(
        &self,
        float: Float,
        docs: [&str; 3],
        wrap: &dyn Fn(&TokenStream) -> TokenStream,
    ) -> (TokenStream, OpReport) {
        let (m, mo) = self.mass_matrix(float, docs[0]);
        let (h, ho) = self.h_vector(float, docs[1]);
        let (t, to) = self.torque(float, docs[2]);
        let t = wrap(&t);
        let fused = fused_by_calls(float, self.dof, self.runtime.is_some());
        let mut mho = mo;
        mho += ho;
        (
            quote!(#m #h #t #fused),
            OpReport {
                mass_matrix: mo,
                h_vector: ho,
                torque: to,
                mass_matrix_and_h_vector: mho,
            },
        )
    }

    /// The three functions as candidates of the harmonic form, with their bounds in exact
    /// arithmetic and what rounding adds.
    pub(super) fn functions(
        &self,
        float: Float,
        docs: [&str; 3],
        bounds: [Vec<f64>; 3],
        rounding: [Vec<f64>; 3],
    ) -> [forms::Function; 3] {
        let (m, mo) = self.mass_matrix(float, docs[0]);
        let (h, ho) = self.h_vector(float, docs[1]);
        let (t, to) = self.torque(float, docs[2]);
        let [bm, bh, bt] = bounds;
        let [rm, rh, rt] = rounding;
        let function = |code, ops, bounds, rounding| forms::Function {
            form: FunctionForm::Harmonic,
            code,
            ops,
            bounds,
            rounding,
            graph: None,
        };
        [
            function(m, mo, bm, rm),
            function(h, ho, bh, rh),
            function(t, to, bt, rt),
        ]
    }
}
