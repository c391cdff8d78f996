//! Code emission: the simplified (and optionally the full) model as a `no_std` Rust module
//! of flat, straight-line functions, rendered with syn/quote/prettyplease.

mod assemble;
pub mod budget;
mod christoffel;
pub mod constants;
mod forms;
mod forward;
mod forward_bound;
mod friction;
mod functions;
pub(crate) mod graph;
mod header;
pub(crate) mod ir;
pub(crate) mod recursive;
pub mod regressor;
mod runtime;
mod trig;
mod wrench;

use proc_macro2::{Ident, TokenStream};
use quote::{quote, ToTokens};

use crate::harmonic::HarmonicForm;
use crate::params::BaseModel;
use crate::robot::{Robot, StateBox};
use crate::simplify::Simplified;
use crate::symbolic::Mono;
use crate::triangle::packed_index;
use assemble::Module;
pub use budget::{Amount, BudgetResult, ErrorBudget};
pub use forms::{Form, FunctionForm, GraphFn, F32_SINCOS_ERROR};

pub use assemble::Files;
use friction::Friction;
use functions::{body, eliminate_dead, magnitude, Params, Wanted};
use header::{fmt_ops, header, Header};
use ir::ident;
pub use ir::{Float, Ops};
pub use wrench::ToolJacobian;

/// Which optional parts to emit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EmitOptions {
    /// Also emit the exact model in harmonic form in `mod full` (and `coriolis_matrix`, whose
    /// harmonic form is as large); off by default.
    pub full: bool,
    /// Also emit single-precision versions in `mod f32`.
    pub f32: bool,
    /// The form of the top-level functions.
    pub form: forms::Form,
    /// Write a product that only one sum reads as `kernel::mul_add` (one fused multiply-add
    /// where the build targets FMA, `a * b + c` elsewhere), and emit the kernel's FMA and
    /// AVX2 code; off, the kernel's portable code only.
    pub fma: bool,
}

impl Default for EmitOptions {
    fn default() -> Self {
        EmitOptions {
            full: false,
            f32: true,
            form: forms::Form::Auto,
            fma: true,
        }
    }
}

/// Operation counts of the emitted functions.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct OpReport {
    /// Of `mass_matrix`.
    pub mass_matrix: Ops,
    /// Of `h_vector`.
    pub h_vector: Ops,
    /// Of `torque`.
    pub torque: Ops,
    /// Of `mass_matrix_and_h_vector`.
    pub mass_matrix_and_h_vector: Ops,
}

/// `mass_matrix_and_h_vector` as the pair of the module's own two functions, for forms with
/// nothing to share between them.
fn fused_by_calls(float: Float, dof: usize, with_params: bool) -> TokenStream {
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

/// The emitted module and what was counted while emitting it.
#[derive(Debug, Clone)]
pub struct Emitted {
    /// The module in one file, for `include!`.
    pub code: String,
    /// The same as files (`generated/<robot>/`), each text as it appears in `code`.
    pub files: assemble::Files,
    /// Operations of the top-level (simplified) functions, in the chosen forms.
    pub simplified_ops: OpReport,
    /// The form of `mass_matrix`, `h_vector`, `torque`: `harmonic` or `recursive`.
    pub forms: [FunctionForm; 3],
    /// Operations of the exact recursive functions (`mod exact`).
    pub exact_ops: OpReport,
    /// Bounds of the top-level functions (M row-major, H, Γ) and of the harmonic form's,
    /// which `k_t`, `k_p` asked for.
    pub bounds: [Vec<f64>; 3],
    /// The same of `mod harmonic`.
    pub harmonic_bounds: [Vec<f64>; 3],
    /// Operations of the simplified harmonic functions (`mod harmonic`).
    pub harmonic_ops: OpReport,
    /// Operations of the full harmonic functions (`mod full`).
    pub full_ops: Option<OpReport>,
    /// Forms and operations of `mod f32`, when emitted.
    pub f32_forms: [FunctionForm; 3],
    /// Operations of `mod f32`'s functions, when emitted.
    pub f32_ops: Option<OpReport>,
    /// What the top-level `mass_matrix`, `h_vector`, `torque` compute, where they took the
    /// recursive form (`None`: the harmonic form, the simplified model's own), and the same
    /// of `mod exact`: for validation without compiling.
    pub top_graphs: [Option<std::sync::Arc<GraphFn>>; 3],
    /// The same of `mod exact`.
    pub exact_graphs: [Option<std::sync::Arc<GraphFn>>; 3],
    /// What the functions with an error budget reached (empty without a budget).
    pub budget: Vec<BudgetResult>,
    /// The top-level `gravity`: its graph where it took the recursive form (`None`: the
    /// simplified harmonic form), its bound and operations.
    pub gravity_graph: Option<std::sync::Arc<GraphFn>>,
    /// The top-level `gravity`'s bound per joint.
    pub gravity_bound: Vec<f64>,
    /// The top-level `gravity`'s operations.
    pub gravity_ops: Ops,
    /// Operations of `jacobian` (base frame).
    pub jacobian_ops: Ops,
    /// Operations of `regressor` and `regressor_reduced`.
    pub regressor_ops: regressor::RegressorOps,
}

struct Variant<'a> {
    m: Vec<HarmonicForm>,
    h: Vec<HarmonicForm>,
    base: &'a BaseModel,
    dof: usize,
    /// `Some(names)`: parameters read at run time from `p: &Params`.
    runtime: Option<Vec<Option<String>>>,
    /// Every standard parameter's name, for the constants table.
    names: Vec<String>,
}

fn usize_lit(n: usize) -> proc_macro2::Literal {
    proc_macro2::Literal::usize_unsuffixed(n)
}

fn arg_names(prefix: &str, n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("{prefix}{i}")).collect()
}

/// `let [q1, _, q3] = *q;` keeping only the names the body reads.
fn destructure(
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

fn entry(name: &Option<String>, float: Float) -> TokenStream {
    match name {
        Some(n) => {
            let i = ident(n);
            quote!(#i)
        }
        None => float.lit(0.0),
    }
}

impl Variant<'_> {
    fn params(&self) -> Params<'_> {
        match &self.runtime {
            Some(names) => Params::Runtime(names),
            None => Params::Named {
                values: &self.base.values,
                names: &self.names,
            },
        }
    }

    /// The `p: &Params` argument and its destructuring, when parameters are read at run time.
    fn params_arg(&self, live: &std::collections::BTreeSet<String>) -> (TokenStream, TokenStream) {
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

    fn mass_matrix(&self, float: Float, doc: &str) -> (TokenStream, Ops) {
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

    fn h_vector(&self, float: Float, doc: &str) -> (TokenStream, Ops) {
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

    fn torque(&self, float: Float, doc: &str) -> (TokenStream, Ops) {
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
    fn all(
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
    fn functions(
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

fn f64_array(v: &[f64]) -> TokenStream {
    let items = v.iter().map(|&x| Float::F64.lit_signed(x));
    quote!([#(#items),*])
}

fn f64_matrix(rows: &[Vec<f64>]) -> TokenStream {
    let items = rows.iter().map(|r| f64_array(r));
    quote!([#(#items),*])
}

fn ranges(rs: &[crate::robot::Range]) -> TokenStream {
    let items = rs.iter().map(|r| {
        let (a, b) = (Float::F64.lit_signed(r.lo), Float::F64.lit_signed(r.hi));
        quote!([#a, #b])
    });
    quote!([#(#items),*])
}

impl Float {
    fn lit_signed(self, x: f64) -> TokenStream {
        if x < 0.0 {
            let l = self.lit(-x);
            quote!(-#l)
        } else {
            self.lit(x)
        }
    }
}

/// Single-precision rounding allowance of each component: `γ(n)·Σ|term|` with `n` the
/// longest chain of roundings (trigonometric recurrences, the sum, the factor products).
fn f32_allowance(base: &BaseModel, bx: &StateBox, forms: &[HarmonicForm]) -> Vec<f64> {
    let chain = &base.model.chain;
    let factor_max = |m: &Mono| -> f64 {
        let mut v = 1.0;
        for (j, joint) in chain.joints.iter().enumerate() {
            let vmax = bx.velocity[j].lo.abs().max(bx.velocity[j].hi.abs());
            v *= vmax.powi(i32::from(m.exps[joint.velocity_slot]));
            if joint.kind != crate::robot::JointKind::Revolute {
                let p = bx.position[j].lo.abs().max(bx.position[j].hi.abs());
                v *= p.powi(i32::from(m.exps[joint.position_slot]));
            }
        }
        v
    };
    let u = f64::from(f32::EPSILON) / 2.0;
    forms
        .iter()
        .map(|form| {
            let (sum, terms) = magnitude(form, &base.values, &factor_max);
            let depth = form
                .terms
                .iter()
                .map(|t| t.k.iter().map(|x| x.unsigned_abs() as usize).sum::<usize>())
                .max()
                .unwrap_or(0);
            // sincos (2 ulp), 3 roundings per recurrence step, the product by the coefficient
            // and the factor, and a pairwise-or-linear sum of `terms` items
            let n = (2 + 3 * depth + 4 + terms) as f64;
            let gamma = n * u / (1.0 - n * u);
            gamma * sum * 1.01
        })
        .collect()
}

/// The items of the sine/cosine kernel every function calls (`sincos_kernel.rs`, tested on
/// its own by `tests/sincos_kernel.rs`). Without `fma`, only its portable items: no
/// intrinsics and no `unsafe`, the same bits on every target.
fn kernel_items(fma: bool) -> Vec<syn::Item> {
    const KERNEL: &str = include_str!("sincos_kernel.rs");
    let file: syn::File = match syn::parse_file(KERNEL) {
        Ok(f) => f,
        // a source file of this crate, compiled and tested as Rust
        Err(e) => unreachable!("sincos_kernel.rs does not parse: {e}"),
    };
    let mut items = file.items;
    if !fma {
        items.retain(|item| !fma_only(item));
        for item in &mut items {
            if let syn::Item::Fn(f) = item {
                f.attrs.retain(|a| !a.path().is_ident("cfg"));
            }
        }
    }
    items
}

/// Whether a kernel item is compiled only for FMA targets (`cfg(all(target_arch =
/// "x86_64", target_feature = "fma", …))`); its portable counterpart has `cfg(not(…))`.
fn fma_only(item: &syn::Item) -> bool {
    let syn::Item::Fn(f) = item else {
        return false;
    };
    f.attrs.iter().any(|a| {
        let text = a.meta.to_token_stream().to_string();
        a.path().is_ident("cfg")
            && text.contains("target_feature = \"fma\"")
            && !text.contains("not (")
    })
}

/// The top-level candidates by `form`: harmonic, recursive, or per function the cheaper one
/// within the harmonic form's bounds.
fn pick_forms(
    form: forms::Form,
    harmonic: &[forms::Function; 3],
    recursive: &forms::RecursiveSet,
) -> [forms::Function; 3] {
    let r = [
        &recursive.mass_matrix,
        &recursive.h_vector,
        &recursive.torque,
    ];
    std::array::from_fn(|k| match (form, recursive.budget_of(k)) {
        (forms::Form::Harmonic, _) => harmonic[k].clone(),
        (forms::Form::Recursive, _) => r[k].clone(),
        // within a budget: the pruned function (within it by construction), or the harmonic
        // form where it is cheaper and within it too
        (forms::Form::Auto, Some(budget)) => forms::choose(&[r[k], &harmonic[k]], &budget).clone(),
        (forms::Form::Auto, None) => {
            forms::choose(&[&harmonic[k], r[k]], &harmonic[k].bounds).clone()
        }
    })
}

/// The fused `mass_matrix_and_h_vector`: one recursive body when both functions took the
/// recursive form, otherwise the two calls.
fn fused_of(
    chosen: &[forms::Function; 3],
    recursive: &forms::RecursiveSet,
    float: Float,
    dof: usize,
) -> forms::Function {
    if chosen[0].form == FunctionForm::Recursive && chosen[1].form == FunctionForm::Recursive {
        recursive.mass_matrix_and_h_vector.clone()
    } else {
        let mut ops = chosen[0].ops;
        ops += chosen[1].ops;
        let mut bounds = chosen[0].bounds.clone();
        bounds.extend(&chosen[1].bounds);
        let mut rounding = chosen[0].rounding.clone();
        rounding.extend(&chosen[1].rounding);
        forms::Function {
            form: chosen[0].form,
            code: fused_by_calls(float, dof, false),
            ops,
            bounds,
            rounding,
            graph: None,
        }
    }
}

/// Renders the module for `robot`.
pub fn emit(
    robot: &Robot,
    base: &BaseModel,
    s: &Simplified,
    state_box: &StateBox,
    options: EmitOptions,
) -> Emitted {
    emit_with_budget(robot, base, s, state_box, options, None)
}

/// As [`emit`], the recursive form pruned to `budget` (see [`budget`]): the top-level
/// `torque` (and `mass_matrix`, `h_vector` where the budget gives theirs) is the cheapest
/// code found whose bound over the box is proven within it.
pub fn emit_with_budget(
    robot: &Robot,
    base: &BaseModel,
    s: &Simplified,
    state_box: &StateBox,
    options: EmitOptions,
    budget: Option<&ErrorBudget>,
) -> Emitted {
    let dof = s.dof;
    let dof_l0 = usize_lit(dof);
    // every name the code reads is written once, in the module's constants table
    let collect = constants::Collect::start();
    for (name, value) in base
        .all_parameter_names()
        .iter()
        .zip(base.all_parameter_values())
    {
        constants::leaf(name, value);
    }
    let simplified = Variant {
        m: s.m.iter().map(|c| c.simplified.clone()).collect(),
        h: s.h.iter().map(|c| c.simplified.clone()).collect(),
        base,
        dof,
        runtime: None,
        names: forms::parameter_names(base),
    };
    let m_bound: Vec<Vec<f64>> = (0..dof)
        .map(|i| (0..dof).map(|j| s.m_entry(i, j).error_bound()).collect())
        .collect();
    let h_bound: Vec<f64> = s.h.iter().map(|c| c.error_bound()).collect();
    let box_doc = format!(
        "the box `{}` (`BOX_POSITION`, `BOX_VELOCITY`, `BOX_ACCELERATION`)",
        s.box_name
    );
    let docs = [
        format!("The simplified inertia matrix `M_s(q)` (both triangles). Over {box_doc}, `|M_ij − M_s,ij| ≤ MASS_MATRIX_ERROR_BOUND[i][j]`."),
        format!("The simplified centrifugal, Coriolis and gravity torques `H_s(q, q̇)`. Over {box_doc}, `|H_i − H_s,i| ≤ H_VECTOR_ERROR_BOUND[i]`."),
        format!("The simplified joint torques `Γ_s(q, q̇, q̈)` (in the recursive form one Newton–Euler pass, which may differ from `M_s q̈ + H_s` within their bounds). Over {box_doc}, `|Γ_i − Γ_s,i| ≤ TORQUE_ERROR_BOUND[i]`."),
    ];
    // the harmonic form, and the recursive forms (negligible parameters removed, and exact)
    let flat_m: Vec<f64> = m_bound.iter().flatten().copied().collect();
    let zeros = |n: usize| vec![0.0; n];
    let harmonic = simplified.functions(
        Float::F64,
        [&docs[0], &docs[1], &docs[2]],
        [flat_m, h_bound.clone(), s.tau_bounds.clone()],
        [zeros(dof * dof), zeros(dof), zeros(dof)],
    );
    let gravity_doc = format!("The simplified gravity torques `G_s(q)` (`H` at `q̇ = 0`: gravity compensation). Over {box_doc}, `|G_i − G_s,i| ≤ GRAVITY_ERROR_BOUND[i]`.");
    let fused_doc = "`(M_s(q), H_s(q, q̇))` in one body sharing the joints' trigonometry and rotations, with the bounds of `mass_matrix` and `h_vector`.";
    let reduced = forms::recursive_set(
        robot,
        base,
        s,
        state_box,
        true,
        Float::F64,
        options.fma,
        [&docs[0], &docs[1], &docs[2], fused_doc, &gravity_doc],
        budget,
    );
    let exact_docs = [
        "The exact inertia matrix `M(q)`, customised recursive form (composite rigid bodies).",
        "The exact `H(q, q̇)`, customised recursive form (Newton–Euler).",
        "The exact `Γ = M(q) q̈ + H(q, q̇)` in one Newton–Euler pass.",
        "The exact `(M(q), H(q, q̇))` in one body sharing the joints' trigonometry and rotations.",
        "The exact gravity torques `G(q) = Γ(q, 0, 0)`, customised recursive form (Newton–Euler at rest).",
    ];
    let exact = forms::recursive_set(
        robot,
        base,
        s,
        state_box,
        false,
        Float::F64,
        options.fma,
        exact_docs,
        None,
    );
    let chosen = pick_forms(options.form, &harmonic, &reduced);
    let fused = fused_of(&chosen, &reduced, Float::F64, dof);
    let simplified_ops = OpReport {
        mass_matrix: chosen[0].ops,
        h_vector: chosen[1].ops,
        torque: chosen[2].ops,
        mass_matrix_and_h_vector: fused.ops,
    };
    let forms_used = [chosen[0].form, chosen[1].form, chosen[2].form];
    let chosen_m_bound: Vec<Vec<f64>> = chosen[0].bounds.chunks(dof).map(|r| r.to_vec()).collect();
    let chosen_h_bound: Vec<f64> = chosen[1].bounds.clone();
    let chosen_tau_bound: Vec<f64> = chosen[2].bounds.clone();
    let (c0, c1, c2, c3) = (
        &chosen[0].code,
        &chosen[1].code,
        &chosen[2].code,
        &fused.code,
    );
    // friction: `friction(qd)` in every module, which `torque` adds to the rigid-body torque
    let fr = Friction::new(base, s);
    let c2 = &fr.wrap(c2, dof, Float::F64, false);
    let friction_fn = fr.function(dof, Float::F64, false, true);
    // G(q) and C(q, q̇), harmonic form: simplified at the top level, all terms in `exact`
    let g_s: Vec<HarmonicForm> = s.gravity.iter().map(|c| c.simplified.clone()).collect();
    let c_s: Vec<HarmonicForm> = s.coriolis.iter().map(|c| c.simplified.clone()).collect();
    let g_full: Vec<HarmonicForm> = s.gravity.iter().map(|c| c.compressed.clone()).collect();
    let c_full: Vec<HarmonicForm> = s.coriolis.iter().map(|c| c.compressed.clone()).collect();
    let g_bound: Vec<f64> = s.gravity.iter().map(|c| c.error_bound()).collect();
    let c_bound: Vec<Vec<f64>> = s
        .coriolis
        .chunks(dof)
        .map(|r| r.iter().map(|c| c.error_bound()).collect())
        .collect();
    // C's harmonic form grows with the model: for a model too large for `mod full` it is left
    // out (G, which holds no velocity, stays small)
    let with_c = options.full;
    let christoffel =
        |v: &Variant, g: &[HarmonicForm], c: &[HarmonicForm], float, docs: [&str; 2]| {
            let (gf, _) = v.gravity(g, float, docs[0]);
            if !with_c {
                return gf;
            }
            let (cf, _) = v.coriolis(c, float, docs[1]);
            quote!(#gf #cf)
        };
    let coriolis_doc = format!("The simplified Coriolis/centrifugal matrix `C_s(q, q̇)` of Christoffel symbols (`C q̇ + G = H`, `Ṁ − 2C` skew-symmetric for the exact model). Over {box_doc}, `|C_ij − C_s,ij| ≤ CORIOLIS_ERROR_BOUND[i][j]`.");
    // G: the harmonic form or Newton–Euler at rest, chosen like M, H and Γ
    let (harmonic_g, harmonic_g_ops) = simplified.gravity(&g_s, Float::F64, &gravity_doc);
    let recursive_g = match options.form {
        forms::Form::Harmonic => false,
        forms::Form::Recursive => true,
        forms::Form::Auto => {
            let cost = |o: &Ops| o.total() + 10 * o.trig;
            let within = reduced
                .gravity
                .bounds
                .iter()
                .zip(&g_bound)
                .all(|(b, r)| b <= r);
            within && cost(&reduced.gravity.ops) < cost(&harmonic_g_ops)
        }
    };
    // the harmonic G stays in `mod harmonic`, with its own bound
    let harmonic_g_items = {
        let b = f64_array(&g_bound);
        quote! {
            /// Bound on `|G_i − G_s,i|` over the box for this form.
            pub const GRAVITY_ERROR_BOUND: [f64; #dof_l0] = #b;
            #harmonic_g
        }
    };
    let g_bound = if recursive_g {
        reduced.gravity.bounds.clone()
    } else {
        g_bound
    };
    let top_g = if recursive_g {
        reduced.gravity.code.clone()
    } else {
        simplified.gravity(&g_s, Float::F64, &gravity_doc).0
    };
    let top_c = if with_c {
        simplified.coriolis(&c_s, Float::F64, &coriolis_doc).0
    } else {
        quote!()
    };
    let top_gc = quote!(#top_g #top_c);
    let exact_gc = christoffel(
        &simplified,
        &g_full,
        &c_full,
        Float::F64,
        [
            "The exact gravity torques `G(q) = H(q, 0)`.",
            "The exact Coriolis/centrifugal matrix `C(q, q̇)`: `C_ij = Σ_k ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) q̇_k`, so that `C q̇ + G = H` and `Ṁ − 2C` is skew-symmetric.",
        ],
    );
    let (gb, cb) = (f64_array(&g_bound), f64_matrix(&c_bound));
    let gc_consts = quote! {
        /// Guaranteed bound on `|G_i − G_s,i|` over the box.
        pub const GRAVITY_ERROR_BOUND: [f64; #dof_l0] = #gb;
    };
    let gc_consts = if with_c {
        quote! {
            #gc_consts
            /// Guaranteed bound on `|C_ij − C_s,ij|` over the box.
            pub const CORIOLIS_ERROR_BOUND: [[f64; #dof_l0]; #dof_l0] = #cb;
        }
    } else {
        gc_consts
    };
    let fd_doc = "Forward dynamics `q̈_s = M_s⁻¹ (Γ − H_s − F_fr,s)` of this module's model by a straight-line LDLᵀ factorisation; `None` when a pivot is not positive (`M_s` not numerically positive definite, or NaN input). `forward_dynamics_with_bound` (top level) adds a guaranteed bound on `|q̈ − q̈_s|` at the state.";
    let fd = |float, runtime| {
        forward::forward_dynamics_fn(dof, float, runtime, fr.is_modelled(), fd_doc)
    };
    let top_fd = fd(Float::F64, false);
    // J(q), Jᵀ F and the wrench estimate: kinematics, the same in every f64 module
    let (jacobian_fns, jacobian_ops) =
        wrench::jacobian_fns(robot, Float::F64, options.fma, state_box);
    let wrench_types = wrench::types();
    let solver = wrench::solver_fns(dof, Float::F64);
    let top_wrench = wrench::module_fns(
        dof,
        Float::F64,
        false,
        quote!(),
        quote!(WrenchEstimate),
        quote!(TORQUE_ERROR_BOUND),
    );
    let top_fd_bound = forward_bound::forward_dynamics_with_bound_fn(dof, fr.is_modelled());
    let (regressor_items, regressor_ops) =
        regressor::regressor_items(robot, base, s, options.fma, state_box);
    let simplified_fns = quote!(#c0 #c1 #c2 #c3 #friction_fn #gc_consts #top_gc #top_fd #top_fd_bound
        #wrench_types #jacobian_fns #solver #top_wrench #regressor_items);
    let exact_ops = OpReport {
        mass_matrix: exact.mass_matrix.ops,
        h_vector: exact.h_vector.ops,
        torque: exact.torque.ops,
        mass_matrix_and_h_vector: exact.mass_matrix_and_h_vector.ops,
    };
    let sh = Shared {
        robot,
        base,
        s,
        state_box,
        options,
        budget,
        dof,
        fr,
        simplified,
        box_doc,
        m_bound,
        h_bound,
        c_bound,
        g_s,
        c_s,
        with_c,
    };
    let harmonic_mod = harmonic_module(&sh, &harmonic, harmonic_g_items);
    let exact_mod = exact_module(&sh, &exact);
    let (full_mod, full_ops) = full_module(&sh, exact_gc);
    let (params_mod, with_params_header) = with_params_module(&sh);
    let (f32_mod, f32_forms, f32_ops) = f32_module(&sh, recursive_g, &g_bound);
    let names = base.all_parameter_names();
    let friction_consts = sh.fr.constants();
    let np = usize_lit(names.len());
    let dof_l = usize_lit(dof);
    let value_names = names.iter().map(|n| ident(n));
    let value_lits = quote!([#(#value_names),*]);
    let neg_m: Vec<String> = s
        .negligible_m
        .iter()
        .map(|&id| base.param_name(id))
        .collect();
    let neg_h: Vec<String> = s
        .negligible_h
        .iter()
        .map(|&id| base.param_name(id))
        .collect();
    let (nm, nh) = (usize_lit(neg_m.len()), usize_lit(neg_h.len()));
    let (mb, hb, tb) = (
        f64_matrix(&chosen_m_bound),
        f64_array(&chosen_h_bound),
        f64_array(&chosen_tau_bound),
    );
    let (bp, bv, ba) = (
        ranges(&state_box.position),
        ranges(&state_box.velocity),
        ranges(&state_box.acceleration),
    );
    let box_name = &s.box_name;
    let robot_name = &robot.name;
    let kt = s.thresholds.kt;
    let kp = s.thresholds.kp;
    let g = s.thresholds.g.to_string();
    let items = quote! {
        /// Robot name, as in its description file.
        pub const ROBOT: &str = #robot_name;
        /// Number of joints.
        pub const DOF: usize = #dof_l;
        /// Names of the base inertial parameters the model is written in.
        pub const BASE_PARAMETER_NAMES: [&str; #np] = [#(#names),*];
        /// Their values (the constants table `constants` holds them by name).
        pub const BASE_PARAMETER_VALUES: [f64; #np] = #value_lits;
        /// Parameters no kept term of `M_s` holds (step 3).
        pub const NEGLIGIBLE_PARAMETERS_M: [&str; #nm] = [#(#neg_m),*];
        /// Parameters no kept term of `H_s` holds.
        pub const NEGLIGIBLE_PARAMETERS_H: [&str; #nh] = [#(#neg_h),*];
        /// The step-2 threshold `k_t` (Eq. 16): a term is kept when its norm reaches this
        /// fraction of the reference `TERM_NORM_REFERENCE`.
        pub const KT: f64 = #kt;
        /// The step-3 threshold `k_p` (Eq. 17) of the negligible parameters.
        pub const KP: f64 = #kp;
        /// The map `g` of Eq. (16), the reference the term norms are compared with: `max`,
        /// `sum` or `rms` of the varying terms' norms.
        pub const TERM_NORM_REFERENCE: &str = #g;
        /// Name of the box the bounds hold on.
        pub const BOX_NAME: &str = #box_name;
        /// Joint position range `[lo, hi]` of the box (rad, or m for a prismatic joint).
        pub const BOX_POSITION: [[f64; 2]; #dof_l] = #bp;
        /// Joint velocity range of the box.
        pub const BOX_VELOCITY: [[f64; 2]; #dof_l] = #bv;
        /// Joint acceleration range of the box.
        pub const BOX_ACCELERATION: [[f64; 2]; #dof_l] = #ba;
        /// Guaranteed bound on `|M_ij − M_s,ij|` over the box (exact arithmetic; evaluating in
        /// f64 adds rounding of order 1e-16 relative): it holds where `in_box_q(q)`.
        pub const MASS_MATRIX_ERROR_BOUND: [[f64; #dof_l]; #dof_l] = #mb;
        /// Guaranteed bound on `|H_i − H_s,i|` over the box: it holds where `in_box_q_qd(q, qd)`.
        pub const H_VECTOR_ERROR_BOUND: [f64; #dof_l] = #hb;
        /// Guaranteed bound on `|Γ_i − Γ_s,i|` over the box, accelerations included: it holds
        /// where `in_box(q, qd, qdd)`.
        pub const TORQUE_ERROR_BOUND: [f64; #dof_l] = #tb;
        /// Whether `q` lies in `BOX_POSITION`, where `MASS_MATRIX_ERROR_BOUND` holds (false
        /// for a NaN). Outside the box no bound holds: at twice its velocities the error of
        /// `H` can be several times its bound.
        pub fn in_box_q(q: &[f64; #dof_l]) -> bool {
            within(q, &BOX_POSITION)
        }
        /// Whether `q`, `qd` lie in `BOX_POSITION`, `BOX_VELOCITY`, where
        /// `H_VECTOR_ERROR_BOUND` holds.
        pub fn in_box_q_qd(q: &[f64; #dof_l], qd: &[f64; #dof_l]) -> bool {
            within(q, &BOX_POSITION) && within(qd, &BOX_VELOCITY)
        }
        /// Whether the state lies in the box (`BOX_POSITION`, `BOX_VELOCITY`,
        /// `BOX_ACCELERATION`), where every bound, `TORQUE_ERROR_BOUND` included, holds.
        pub fn in_box(q: &[f64; #dof_l], qd: &[f64; #dof_l], qdd: &[f64; #dof_l]) -> bool {
            in_box_q_qd(q, qd) && within(qdd, &BOX_ACCELERATION)
        }
        fn within(x: &[f64; #dof_l], range: &[[f64; 2]; #dof_l]) -> bool {
            x.iter().zip(range).all(|(v, r)| *v >= r[0] && *v <= r[1])
        }
        #friction_consts
        #simplified_fns
    };
    let mut modules = vec![harmonic_mod, exact_mod];
    modules.extend(full_mod);
    modules.push(params_mod);
    modules.extend(f32_mod);
    let header = header(&Header {
        robot,
        options: &options,
        budget,
        base,
        s,
        ops: &simplified_ops,
        forms: forms_used,
        exact_ops: &exact_ops,
        full_ops: full_ops.as_ref(),
        f32: f32_ops.as_ref().map(|o| (o, f32_forms)),
        with_params: &with_params_header,
        regressor: &regressor_ops,
        budgets: &reduced.budget,
    });
    let files = assemble::assemble(collect, &header, items, modules, options.fma, &names);
    Emitted {
        code: files.single.clone(),
        files,
        simplified_ops,
        forms: forms_used,
        exact_ops,
        bounds: [
            chosen[0].bounds.clone(),
            chosen[1].bounds.clone(),
            chosen[2].bounds.clone(),
        ],
        harmonic_bounds: [
            harmonic[0].bounds.clone(),
            harmonic[1].bounds.clone(),
            harmonic[2].bounds.clone(),
        ],
        harmonic_ops: OpReport {
            mass_matrix: harmonic[0].ops,
            h_vector: harmonic[1].ops,
            torque: harmonic[2].ops,
            mass_matrix_and_h_vector: {
                let mut o = harmonic[0].ops;
                o += harmonic[1].ops;
                o
            },
        },
        full_ops,
        f32_forms,
        f32_ops,
        top_graphs: [
            chosen[0].graph.clone(),
            chosen[1].graph.clone(),
            chosen[2].graph.clone(),
        ],
        exact_graphs: [
            exact.mass_matrix.graph.clone(),
            exact.h_vector.graph.clone(),
            exact.torque.graph.clone(),
        ],
        budget: reduced.budget.clone(),
        gravity_graph: if recursive_g {
            reduced.gravity.graph.clone()
        } else {
            None
        },
        gravity_bound: g_bound,
        gravity_ops: if recursive_g {
            reduced.gravity.ops
        } else {
            harmonic_g_ops
        },
        jacobian_ops: jacobian_ops[0],
        regressor_ops,
    }
}

/// What every submodule's emission reads: the inputs, the friction, the simplified model's
/// harmonic variant, the harmonic bounds and the `G`, `C` forms.
struct Shared<'a> {
    robot: &'a Robot,
    base: &'a BaseModel,
    s: &'a Simplified,
    state_box: &'a StateBox,
    options: EmitOptions,
    budget: Option<&'a ErrorBudget>,
    dof: usize,
    fr: Friction<'a>,
    simplified: Variant<'a>,
    box_doc: String,
    m_bound: Vec<Vec<f64>>,
    h_bound: Vec<f64>,
    c_bound: Vec<Vec<f64>>,
    g_s: Vec<HarmonicForm>,
    c_s: Vec<HarmonicForm>,
    /// Whether `C` is emitted (it grows with the model: only with `mod full`).
    with_c: bool,
}

impl Shared<'_> {
    /// `gravity` and (with `C`) `coriolis_matrix` of `g`, `c` in variant `v`.
    fn christoffel(
        &self,
        v: &Variant,
        g: &[HarmonicForm],
        c: &[HarmonicForm],
        float: Float,
        docs: [&str; 2],
    ) -> TokenStream {
        let (gf, _) = v.gravity(g, float, docs[0]);
        if !self.with_c {
            return gf;
        }
        let (cf, _) = v.coriolis(c, float, docs[1]);
        quote!(#gf #cf)
    }

    /// `forward_dynamics` of a module's own model.
    fn forward_dynamics(&self, float: Float, runtime: bool) -> TokenStream {
        let doc = "Forward dynamics `q̈_s = M_s⁻¹ (Γ − H_s − F_fr,s)` of this module's model by a straight-line LDLᵀ factorisation; `None` when a pivot is not positive (`M_s` not numerically positive definite, or NaN input). `forward_dynamics_with_bound` (top level) adds a guaranteed bound on `|q̈ − q̈_s|` at the state.";
        forward::forward_dynamics_fn(self.dof, float, runtime, self.fr.is_modelled(), doc)
    }

    /// `wrench_torque`, `torque_with_wrench` and `external_wrench` of an f64 submodule, with
    /// its own torque bound `bound`.
    fn wrench_in(&self, runtime: bool, bound: TokenStream) -> TokenStream {
        let (jac, estimate) = (quote!(super::), quote!(super::WrenchEstimate));
        wrench::module_fns(self.dof, Float::F64, runtime, jac, estimate, bound)
    }
}

/// `mod harmonic`: the simplified model in the paper's form, with its own bounds.
fn harmonic_module(
    sh: &Shared,
    harmonic: &[forms::Function; 3],
    harmonic_g_items: TokenStream,
) -> Module {
    let (s, dof, fr) = (sh.s, sh.dof, &sh.fr);
    let (m_bound, h_bound) = (&sh.m_bound, &sh.h_bound);
    let wrench_in = |runtime: bool, bound: TokenStream| sh.wrench_in(runtime, bound);
    let harmonic_wrench = wrench_in(false, quote!(TORQUE_ERROR_BOUND));
    let (h0, h1, h2) = (&harmonic[0].code, &harmonic[1].code, &harmonic[2].code);
    let h2 = &fr.wrap(h2, dof, Float::F64, false);
    let hf = fr.function(dof, Float::F64, false, true);
    let h3 = fused_by_calls(Float::F64, dof, false);
    let (mb, hb, tb) = (
        f64_matrix(m_bound),
        f64_array(h_bound),
        f64_array(&s.tau_bounds),
    );
    let n = usize_lit(dof);
    Module::f64(
            "harmonic",
            "The simplified model in the paper's harmonic form, with its own bounds (the\ntop-level functions may take the recursive form instead: see the header).",
            quote! {
                /// Bound on `|M_ij − M_s,ij|` over the box for this form.
                pub const MASS_MATRIX_ERROR_BOUND: [[f64; #n]; #n] = #mb;
                /// Bound on `|H_i − H_s,i|` over the box for this form.
                pub const H_VECTOR_ERROR_BOUND: [f64; #n] = #hb;
                /// Bound on `|Γ_i − Γ_s,i|` over the box for this form.
                pub const TORQUE_ERROR_BOUND: [f64; #n] = #tb;
                #h0 #h1 #h2 #h3 #hf #harmonic_g_items #harmonic_wrench
            },
        )
}

/// `mod exact`: the exact model, customised recursive code.
fn exact_module(sh: &Shared, exact: &forms::RecursiveSet) -> Module {
    let (dof, fr) = (sh.dof, &sh.fr);
    let n_l = usize_lit(dof);
    let (e0, e1, e2, e3) = (
        &exact.mass_matrix.code,
        &exact.h_vector.code,
        &exact.torque.code,
        &exact.mass_matrix_and_h_vector.code,
    );
    let e2 = &fr.wrap(e2, dof, Float::F64, false);
    let ef = fr.function(dof, Float::F64, false, false);
    let exact_fd = forward::forward_dynamics_fn(
        dof,
        Float::F64,
        false,
        fr.is_modelled(),
        "Forward dynamics of the exact model, `q̈ = M⁻¹ (Γ − H − F_fr)`, by a straight-line LDLᵀ factorisation; `None` when a pivot is not positive (NaN input, or `M` not numerically positive definite).",
    );
    // the exact model: no simplification error to carry into the wrench
    let exact_wrench = sh.wrench_in(false, quote!([0.0; #n_l]));
    let exact_gravity = &exact.gravity.code;
    Module::f64(
        "exact",
        "The exact model as customised recursive code: the fastest exact evaluation.",
        quote!(#e0 #e1 #e2 #e3 #ef #exact_fd #exact_gravity #exact_wrench),
    )
}

/// `mod full`: the exact model in harmonic form (when the options ask for it), and its
/// operations.
fn full_module(sh: &Shared, exact_gc: TokenStream) -> (Option<Module>, Option<OpReport>) {
    let (s, base, options, dof, fr) = (sh.s, sh.base, sh.options, sh.dof, &sh.fr);
    let n_l = usize_lit(dof);
    if options.full {
        let full = Variant {
            m: s.m.iter().map(|c| c.compressed.clone()).collect(),
            h: s.h.iter().map(|c| c.compressed.clone()).collect(),
            base,
            dof,
            runtime: None,
            names: forms::parameter_names(base),
        };
        let fdocs = [
            "The full, exact inertia matrix `M(q)` (no term dropped).",
            "The full, exact `H(q, q̇)`.",
            "The full, exact `Γ = M(q) q̈ + H(q, q̇)`.",
        ];
        let (fns, ops) = full.all(Float::F64, fdocs, &|t| fr.wrap(t, dof, Float::F64, false));
        let ff = fr.function(dof, Float::F64, false, false);
        // the exact G and C in harmonic form, as large as the full model: only with it
        let full_wrench = sh.wrench_in(false, quote!([0.0; #n_l]));
        let fns = quote!(#fns #ff #exact_gc #full_wrench);
        (
            Some(Module::f64(
                "full",
                "The exact model in base parameters: the reference for validation and\nfirmware tests.",
                fns,
            )),
            Some(ops),
        )
    } else {
        (None, None)
    }
}

/// `mod with_params`: the simplified structure with the base parameters given at run time.
fn with_params_module(sh: &Shared) -> (Module, String) {
    let (base, dof, fr, simplified) = (sh.base, sh.dof, &sh.fr, &sh.simplified);
    let (g_s, c_s) = (&sh.g_s, &sh.c_s);
    let christoffel =
        |v: &Variant, g: &[HarmonicForm], c: &[HarmonicForm], float, docs: [&str; 2]| {
            sh.christoffel(v, g, c, float, docs)
        };
    let fd = |float, runtime| sh.forward_dynamics(float, runtime);
    let wrench_in = |runtime: bool, bound: TokenStream| sh.wrench_in(runtime, bound);
    let mut runtime = vec![None; base.values.len()];
    for p in &base.params {
        runtime[usize::from(p.id)] = Some(format!("p_{}", p.name.to_lowercase()));
    }
    let variant = Variant {
        m: simplified.m.clone(),
        h: simplified.h.clone(),
        base,
        dof,
        runtime: Some(runtime),
        names: forms::parameter_names(base),
    };
    let pdocs = [
            "`M_s(q)` with the base parameters read from `p` (the structure simplified for the file's values).",
            "`H_s(q, q̇)` with the base parameters read from `p`.",
            "`Γ_s` with the base parameters read from `p`.",
        ];
    let (fns, header) = with_params_model(sh, &variant, pdocs);
    // every friction term: with other values than the file's no term is known to be small
    let pf = fr.function(dof, Float::F64, true, false);
    let pgc = christoffel(
        &variant,
        g_s,
        c_s,
        Float::F64,
        [
            "`G_s(q)` with the base parameters read from `p`.",
            "`C_s(q, q̇)` with the base parameters read from `p`.",
        ],
    );
    let pfd = fd(Float::F64, true);
    // the harmonic form's structure: its bound, for the file's values
    let pw = wrench_in(true, quote!(super::harmonic::TORQUE_ERROR_BOUND));
    let fns = quote!(#fns #pf #pgc #pfd #pw);
    let all_names = base.all_parameter_names();
    let fields: Vec<Ident> = all_names.iter().map(|p| ident(&p.to_lowercase())).collect();
    let docs: Vec<String> = all_names.iter().map(|p| format!(" `{p}`")).collect();
    // the values by name: the constants table holds them
    let vals = all_names.iter().map(|p| {
        let name = ident(p);
        quote!(#name)
    });
    let idx = (0..fields.len()).map(proc_macro2::Literal::usize_unsuffixed);
    let np = usize_lit(fields.len());
    let module = Module::f64(
            "with_params",
            "The model with the base parameters given at run time, for adaptive control and\nidentification. `mass_matrix`, `h_vector`, `torque` and `mass_matrix_and_h_vector`\nin the recursive form are the exact model for any parameter values; in the harmonic\nform (and `gravity`, `coriolis_matrix`) they keep the terms selected for the file's\nvalues, and their error bounds hold for those values only. Each function's doc says\nwhich form it is.",
            quote! {
                /// Base inertial parameters, in the order of `BASE_PARAMETER_NAMES`.
                #[derive(Debug, Clone, Copy, PartialEq)]
                pub struct Params {
                    #(#[doc = #docs] pub #fields: f64,)*
                }
                impl Params {
                    /// The values of the robot file.
                    pub const FILE: Params = Params { #(#fields: #vals,)* };
                    /// From values in the order of `BASE_PARAMETER_NAMES`.
                    pub const fn from_array(v: [f64; #np]) -> Params {
                        Params { #(#fields: v[#idx],)* }
                    }
                }
                #fns
            },
        );
    (module, header)
}

/// `with_params`' `M`, `H`, `Γ` and the fused pair: per function, the recursive form with
/// the parameters read at run time (exact for any values) where it costs no more operations
/// than the harmonic form of the simplified structure (`auto`), else the harmonic form;
/// `form = harmonic` keeps the harmonic form.
fn with_params_model(sh: &Shared, variant: &Variant, pdocs: [&str; 3]) -> (TokenStream, String) {
    let (dof, fr) = (sh.dof, &sh.fr);
    let exact = "Recursive form: the exact model (nothing removed) for any values of `p`.";
    let harmonic = "Harmonic form: the terms selected for the file's values.";
    let rdocs = [
        format!("`M(q)` with the base parameters read from `p`. {exact}"),
        format!("`H(q, q̇)` with the base parameters read from `p`. {exact}"),
        format!("`Γ` with the base parameters read from `p`. {exact}"),
        format!("`(mass_matrix(q, p), h_vector(q, qd, p))` in one body. {exact}"),
    ];
    let r = runtime::runtime_fns(
        sh.robot,
        sh.base,
        sh.options.fma,
        sh.state_box,
        [&rdocs[0], &rdocs[1], &rdocs[2], &rdocs[3]],
    );
    let hdocs: Vec<String> = pdocs.iter().map(|d| format!("{d} {harmonic}")).collect();
    let (hm, hmo) = variant.mass_matrix(Float::F64, &hdocs[0]);
    let (hh, hho) = variant.h_vector(Float::F64, &hdocs[1]);
    let (ht, hto) = variant.torque(Float::F64, &hdocs[2]);
    let cost = |o: &Ops| o.total() + 10 * o.trig;
    let recursive_allowed = sh.options.form != forms::Form::Harmonic;
    let pick = |rec: &runtime::RuntimeFn, h: &TokenStream, ho: &Ops| -> (TokenStream, bool) {
        if recursive_allowed && cost(&rec.ops) <= cost(ho) {
            (rec.code.clone(), true)
        } else {
            (h.clone(), false)
        }
    };
    let (m, m_rec) = pick(&r.mass_matrix, &hm, &hmo);
    let (h, h_rec) = pick(&r.h_vector, &hh, &hho);
    let (t, t_rec) = pick(&r.torque, &ht, &hto);
    let t = fr.wrap(&t, dof, Float::F64, true);
    let (fused, fused_ops) = if m_rec && h_rec {
        (
            r.mass_matrix_and_h_vector.code,
            r.mass_matrix_and_h_vector.ops,
        )
    } else {
        let mut o = if m_rec { r.mass_matrix.ops } else { hmo };
        o += if h_rec { r.h_vector.ops } else { hho };
        (fused_by_calls(Float::F64, dof, true), o)
    };
    let form = |recursive: bool| if recursive { "recursive" } else { "harmonic" };
    let header = format!(
        "// with_params ops: mass_matrix_and_h_vector {} ({} form), torque {} ({} form, \
         friction aside)\n",
        fmt_ops(&fused_ops),
        form(m_rec && h_rec),
        fmt_ops(if t_rec { &r.torque.ops } else { &hto }),
        form(t_rec)
    );
    (quote!(#m #h #t #fused), header)
}

/// `mod f32`: the simplified model in single precision (when the options ask for it), its
/// forms and operations.
fn f32_module(
    sh: &Shared,
    recursive_g: bool,
    g_bound: &[f64],
) -> (Option<Module>, [FunctionForm; 3], Option<OpReport>) {
    let (robot, base, s, state_box, options, budget) =
        (sh.robot, sh.base, sh.s, sh.state_box, sh.options, sh.budget);
    let (dof, fr, simplified) = (sh.dof, &sh.fr, &sh.simplified);
    let (m_bound, h_bound, c_bound) = (&sh.m_bound, &sh.h_bound, &sh.c_bound);
    let (g_s, c_s, with_c, box_doc) = (&sh.g_s, &sh.c_s, sh.with_c, &sh.box_doc);
    let christoffel =
        |v: &Variant, g: &[HarmonicForm], c: &[HarmonicForm], float, docs: [&str; 2]| {
            sh.christoffel(v, g, c, float, docs)
        };
    let fd = |float, runtime| sh.forward_dynamics(float, runtime);
    let mut f32_forms = [FunctionForm::Harmonic; 3];
    let mut f32_ops = None;
    let module = if options.f32 {
        let am = f32_allowance(base, state_box, &simplified.m);
        let ah = f32_allowance(base, state_box, &simplified.h);
        let round_m = crate::triangle::unpacked(&am, dof);
        let round_t: Vec<f64> = (0..dof)
            .map(|i| {
                let qdd_max = |j: usize| {
                    state_box.acceleration[j]
                        .lo
                        .abs()
                        .max(state_box.acceleration[j].hi.abs())
                };
                let extra: f64 = (0..dof).map(|j| am[packed_index(i, j)] * qdd_max(j)).sum();
                ah[i] + extra * 1.01
            })
            .collect();
        let docs32 = [
            format!("`M_s(q)` in single precision; over {box_doc}, `|M_ij − M_s,ij| ≤ MASS_MATRIX_ERROR_BOUND[i][j]`, f32 rounding included."),
            format!("`H_s(q, q̇)` in single precision; over {box_doc}, `|H_i − H_s,i| ≤ H_VECTOR_ERROR_BOUND[i]`, f32 rounding included."),
            format!("`Γ_s` in single precision; over {box_doc}, `|Γ_i − Γ_s,i| ≤ TORQUE_ERROR_BOUND[i]`, f32 rounding included."),
        ];
        let flat_m: Vec<f64> = m_bound.iter().flatten().copied().collect();
        let harmonic32 = simplified.functions(
            Float::F32,
            [&docs32[0], &docs32[1], &docs32[2]],
            [flat_m, h_bound.clone(), s.tau_bounds.clone()],
            [round_m, ah, round_t],
        );
        let fused_doc32 = "`(M_s(q), H_s(q, q̇))` in single precision, with the bounds of `mass_matrix` and `h_vector`.";
        let reduced32 = forms::recursive_set(
            robot,
            base,
            s,
            state_box,
            true,
            Float::F32,
            options.fma,
            [&docs32[0], &docs32[1], &docs32[2], fused_doc32, "`G_s(q)` in single precision; `|G_i − G_s,i| ≤ GRAVITY_ERROR_BOUND[i]` over the box, f32 rounding included."],
            budget,
        );
        let chosen32 = pick_forms(options.form, &harmonic32, &reduced32);
        let fused32 = fused_of(&chosen32, &reduced32, Float::F32, dof);
        let (c0, c1, c2, c3) = (
            &chosen32[0].code,
            &chosen32[1].code,
            &chosen32[2].code,
            &fused32.code,
        );
        let c2 = &fr.wrap(c2, dof, Float::F32, false);
        let f32_friction = fr.function(dof, Float::F32, false, true);
        let gc32 = christoffel(
            simplified,
            g_s,
            c_s,
            Float::F32,
            [
                "`G_s(q)` in single precision; `|G_i − G_s,i| ≤ GRAVITY_ERROR_BOUND[i]` over the box, f32 rounding included.",
                "`C_s(q, q̇)` in single precision; `|C_ij − C_s,ij| ≤ CORIOLIS_ERROR_BOUND[i][j]` over the box, f32 rounding included.",
            ],
        );
        // the top level's G in the recursive form: f32 takes it too, with its rounding
        let gc32 = if recursive_g {
            let g32 = &reduced32.gravity.code;
            let c32 = if with_c {
                simplified.coriolis(c_s, Float::F32, "`C_s(q, q̇)` in single precision; `|C_ij − C_s,ij| ≤ CORIOLIS_ERROR_BOUND[i][j]` over the box, f32 rounding included.").0
            } else {
                quote!()
            };
            quote!(#g32 #c32)
        } else {
            gc32
        };
        let fd32 = fd(Float::F32, false);
        let ag = f32_allowance(base, state_box, g_s);
        let ac = f32_allowance(base, state_box, c_s);
        let g32: Vec<f64> = if recursive_g {
            reduced32.gravity.stated_bounds()
        } else {
            g_bound.iter().zip(&ag).map(|(b, r)| b + r).collect()
        };
        let c32: Vec<Vec<f64>> = c_bound
            .iter()
            .flatten()
            .zip(&ac)
            .map(|(b, r)| b + r)
            .collect::<Vec<f64>>()
            .chunks(dof)
            .map(|r| r.to_vec())
            .collect();
        let (gb32, cb32) = (f64_array(&g32), f64_matrix(&c32));
        let (jacobian32, _) = wrench::jacobian_fns(robot, Float::F32, options.fma, state_box);
        let solver32 = wrench::solver_fns(dof, Float::F32);
        let wrench32 = wrench::module_fns(
            dof,
            Float::F32,
            false,
            quote!(),
            quote!(super::WrenchEstimate),
            quote!(TORQUE_ERROR_BOUND),
        );
        let fns = quote!(#c0 #c1 #c2 #c3 #f32_friction #jacobian32 #solver32 #wrench32
            /// Bound on `|G_i − G_s,i|` (f32 evaluation) over the box.
            pub const GRAVITY_ERROR_BOUND: [f64; super::DOF] = #gb32;
            #gc32 #fd32);
        let fns = if with_c {
            quote!(#fns
                /// Bound on `|C_ij − C_s,ij|` (f32 evaluation) over the box.
                pub const CORIOLIS_ERROR_BOUND: [[f64; super::DOF]; super::DOF] = #cb32;)
        } else {
            fns
        };
        let m32: Vec<Vec<f64>> = chosen32[0]
            .stated_bounds()
            .chunks(dof)
            .map(|r| r.to_vec())
            .collect();
        let (h32, mut t32) = (chosen32[1].stated_bounds(), chosen32[2].stated_bounds());
        let fr32 = fr.f32_bounds(state_box);
        let torque_max = fr.rigid_torque_max(s, state_box);
        if fr.is_modelled() {
            for (i, t) in t32.iter_mut().enumerate() {
                // the friction's bound and rounding, and the rounding of the final sum
                *t += fr32[i] + f64::from(f32::EPSILON) * (torque_max[i] + fr.max(i, state_box));
            }
        }
        let fb32 = f64_array(&fr32);
        let fb32_item = if fr.is_modelled() {
            quote! {
                /// Bound on `|F_fr,i − F_fr,s,i|` (f32 evaluation) over the box.
                pub const FRICTION_ERROR_BOUND: [f64; super::DOF] = #fb32;
            }
        } else {
            quote!()
        };
        f32_forms = [chosen32[0].form, chosen32[1].form, chosen32[2].form];
        f32_ops = Some(OpReport {
            mass_matrix: chosen32[0].ops,
            h_vector: chosen32[1].ops,
            torque: chosen32[2].ops,
            mass_matrix_and_h_vector: fused32.ops,
        });
        let (mb, hb, tb) = (f64_matrix(&m32), f64_array(&h32), f64_array(&t32));
        Some(Module {
            name: "f32",
            doc: "The simplified model in single precision, for controllers with an `f32` FPU.\nIts bounds add the rounding of `f32` evaluation to the simplification's.",
            float: Float::F32,
            items: quote! {
                pub use super::DOF;
                /// Bound on `|M_ij − M_s,ij|` (f32 evaluation) over the box.
                pub const MASS_MATRIX_ERROR_BOUND: [[f64; super::DOF]; super::DOF] = #mb;
                /// Bound on `|H_i − H_s,i|` (f32 evaluation) over the box.
                pub const H_VECTOR_ERROR_BOUND: [f64; super::DOF] = #hb;
                /// Bound on `|Γ_i − Γ_s,i|` (f32 evaluation) over the box.
                pub const TORQUE_ERROR_BOUND: [f64; super::DOF] = #tb;
                #fb32_item
                #fns
            },
        })
    } else {
        None
    };
    (module, f32_forms, f32_ops)
}
