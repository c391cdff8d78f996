//! The submodules of a generated module that follow from the top level's choices:
//! `harmonic`, `exact`, `full` and `with_params`.

use proc_macro2::{Ident, TokenStream};
use quote::quote;

use super::assemble::Module;
use super::context::Context;
use super::derivatives;
use super::emitted::OpReport;
use super::forms::Function;
use super::forward;
use super::friction::Friction;
use super::harmonic_fns::{fused_by_calls, Variant};
use super::header::fmt_ops;
use super::ir::{ident, Float};
use super::literals::{f64_array, f64_matrix, usize_lit};
use super::plan::{self, WithParamsPlan};
use super::recursive_set::RecursiveSet;
use super::runtime;
use super::wrench;
use super::EmitOptions;
use crate::harmonic::HarmonicForm;
use crate::params::BaseModel;
use crate::robot::{Robot, StateBox};
use crate::simplify::Simplified;

/// What every part of the rendering reads: the inputs, the options, the friction, the
/// simplified model's harmonic variant, the harmonic bounds and the `G`, `C` forms.
pub(super) struct Shared<'a> {
    pub(super) robot: &'a Robot,
    pub(super) base: &'a BaseModel,
    pub(super) s: &'a Simplified,
    pub(super) state_box: &'a StateBox,
    pub(super) options: EmitOptions,
    pub(super) dof: usize,
    pub(super) fr: Friction<'a>,
    pub(super) simplified: &'a Variant<'a>,
    pub(super) m_bound: Vec<Vec<f64>>,
    pub(super) h_bound: Vec<f64>,
    pub(super) c_bound: Vec<Vec<f64>>,
    pub(super) g_s: Vec<HarmonicForm>,
    pub(super) c_s: Vec<HarmonicForm>,
    /// Whether `C` is emitted (it grows with the model: only with `mod full`).
    pub(super) with_c: bool,
}

impl<'a> Shared<'a> {
    /// The rendering of `ctx`'s module, its harmonic variant `simplified`.
    pub(super) fn new(
        ctx: &Context<'a>,
        options: EmitOptions,
        simplified: &'a Variant<'a>,
    ) -> Shared<'a> {
        let s = ctx.simplified;
        Shared {
            robot: ctx.robot,
            base: ctx.base,
            s,
            state_box: ctx.state_box(),
            options,
            dof: s.dof,
            fr: Friction::new(ctx.base, s),
            simplified,
            m_bound: plan::harmonic_m_bound(ctx),
            h_bound: s.h.iter().map(|c| c.error_bound()).collect(),
            c_bound: s
                .coriolis
                .chunks(s.dof)
                .map(|r| r.iter().map(|c| c.error_bound()).collect())
                .collect(),
            g_s: s.gravity.iter().map(|c| c.simplified.clone()).collect(),
            c_s: s.coriolis.iter().map(|c| c.simplified.clone()).collect(),
            // C's harmonic form grows with the model: for a model too large for `mod full`
            // it is left out (G, which holds no velocity, stays small)
            with_c: options.coriolis,
        }
    }
}

impl Shared<'_> {
    /// `gravity` and (with `C`) `coriolis_matrix` of `g`, `c` in variant `v`.
    pub(super) fn christoffel(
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
    pub(super) fn forward_dynamics(&self, float: Float, runtime: bool) -> TokenStream {
        let doc = "Forward dynamics `q̈_s = M_s⁻¹ (Γ − H_s − F_fr,s)` of this module's model by a straight-line LDLᵀ factorisation; `None` when a pivot is not positive (`M_s` not numerically positive definite, or NaN input). `forward_dynamics_with_bound` (top level) adds a guaranteed bound on `|q̈ − q̈_s|` at the state.";
        forward::forward_dynamics_fn(self.dof, float, runtime, self.fr.is_modelled(), doc)
    }

    /// `forward_dynamics` of `with_params` where its `M` and `H` are exact for any values.
    fn exact_forward_dynamics(&self) -> TokenStream {
        let doc = "Forward dynamics `q̈ = M⁻¹ (Γ − H − F_fr)` of the exact model at the parameters `p` (its `mass_matrix_and_h_vector` is the recursive form), by a straight-line LDLᵀ factorisation; only rounding separates it from the true `q̈`. `None` when a pivot is not positive (`M` not numerically positive definite, or NaN input).";
        forward::forward_dynamics_fn(self.dof, Float::F64, true, self.fr.is_modelled(), doc)
    }

    /// `wrench_torque`, `torque_with_wrench` and `external_wrench` of an f64 submodule, with
    /// its own torque bound `bound`.
    pub(super) fn wrench_in(&self, runtime: bool, bound: TokenStream) -> TokenStream {
        let (jac, estimate) = (quote!(super::), quote!(super::WrenchEstimate));
        wrench::module_fns(self.dof, Float::F64, runtime, jac, estimate, bound)
    }
}

/// `mod harmonic`: the simplified model in the paper's form, with its own bounds.
pub(super) fn harmonic_module(
    sh: &Shared,
    harmonic: &[Function; 3],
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
pub(super) fn exact_module(sh: &Shared, exact: &RecursiveSet) -> Module {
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
    let (td, gd) = (
        &exact.torque_derivatives.code,
        &exact.gravity_derivative.code,
    );
    let fdd = derivatives::forward_dynamics_derivatives_fn(
        dof,
        Float::F64,
        fr.is_modelled(),
        "`(∂q̈/∂q, ∂q̈/∂q̇, M⁻¹)` of the exact forward dynamics at the torques `tau`: `q̈` and `M⁻¹` from the LDLᵀ factorisation of `M`, then `∂q̈/∂x = −M⁻¹ ∂Γ/∂x` at that `q̈` (`Γ` held fixed), from `torque_derivatives`. `∂q̈/∂Γ` is `M⁻¹`; entry `[i][j]` is the derivative of `q̈_i` with respect to input `j`. `None` where `forward_dynamics` is `None`.",
    );
    Module::f64(
        "exact",
        "The exact model as customised recursive code: the fastest exact evaluation.",
        quote!(#e0 #e1 #e2 #e3 #ef #exact_fd #exact_gravity #td #gd #fdd #exact_wrench),
    )
}

/// `mod full`: the exact model in harmonic form (when the options ask for it), and its
/// operations.
pub(super) fn full_module(
    sh: &Shared,
    exact_gc: TokenStream,
) -> (Option<Module>, Option<OpReport>) {
    let (s, base, options, dof, fr) = (sh.s, sh.base, sh.options, sh.dof, &sh.fr);
    let n_l = usize_lit(dof);
    if options.full {
        let full = Variant::full(base, s);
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

/// `mod with_params`: the simplified structure with the base parameters given at run time,
/// in the forms `plan` chose, and its header line.
pub(super) fn with_params_module(sh: &Shared, plan: &WithParamsPlan) -> (Module, String) {
    let (base, dof, fr) = (sh.base, sh.dof, &sh.fr);
    let (g_s, c_s) = (&sh.g_s, &sh.c_s);
    let christoffel =
        |v: &Variant, g: &[HarmonicForm], c: &[HarmonicForm], float, docs: [&str; 2]| {
            sh.christoffel(v, g, c, float, docs)
        };
    let fd = |float, runtime| sh.forward_dynamics(float, runtime);
    let wrench_in = |runtime: bool, bound: TokenStream| sh.wrench_in(runtime, bound);
    let variant = &plan.variant;
    let (fns, header) = with_params_model(sh, plan);
    // every friction term: with other values than the file's no term is known to be small
    let pf = fr.function(dof, Float::F64, true, false);
    let pgc = christoffel(
        variant,
        g_s,
        c_s,
        Float::F64,
        [
            "`G_s(q)` with the base parameters read from `p`.",
            "`C_s(q, q̇)` with the base parameters read from `p`.",
        ],
    );
    let [m_rec, h_rec, t_rec] = plan.takes_recursive;
    let pfd = if m_rec && h_rec {
        sh.exact_forward_dynamics()
    } else {
        fd(Float::F64, true)
    };
    // the recursive `torque` is exact for any values: only rounding is left, as in `exact`;
    // the harmonic form's structure carries its bound, for the file's values
    let n_l = usize_lit(dof);
    let pw = if t_rec {
        wrench_in(true, quote!([0.0; #n_l]))
    } else {
        wrench_in(true, quote!(super::harmonic::TORQUE_ERROR_BOUND))
    };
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

/// `with_params`' `M`, `H`, `Γ` and the fused pair in the forms `plan` chose.
fn with_params_model(sh: &Shared, plan: &WithParamsPlan) -> (TokenStream, String) {
    let (dof, fr) = (sh.dof, &sh.fr);
    let r = &plan.recursive;
    let [(hm, hmo), (hh, hho), (ht, hto)] = &plan.harmonic;
    let (hmo, hho, hto) = (*hmo, *hho, *hto);
    let [m_rec, h_rec, t_rec] = plan.takes_recursive;
    let pick = |rec: &runtime::RuntimeFn, h: &TokenStream, takes_recursive: bool| {
        if takes_recursive {
            rec.code.clone()
        } else {
            h.clone()
        }
    };
    let m = pick(&r.mass_matrix, hm, m_rec);
    let h = pick(&r.h_vector, hh, h_rec);
    let t = pick(&r.torque, ht, t_rec);
    let t = fr.wrap(&t, dof, Float::F64, true);
    let (fused, fused_ops) = if m_rec && h_rec {
        (
            r.mass_matrix_and_h_vector.code.clone(),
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
