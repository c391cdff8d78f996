//! The derivatives of the dynamics that optimal control asks for: `torque_derivatives`
//! (`∂Γ/∂q`, `∂Γ/∂q̇`), `gravity_derivative` (`∂G/∂q`) and `forward_dynamics_derivatives`
//! (`∂q̈/∂q`, `∂q̈/∂q̇`, `M⁻¹`).
//!
//! The first two are the recursive graphs of `torque` and `gravity` differentiated in
//! forward mode ([`Graph::jacobian`]), then lowered like the values. The bound of a
//! simplified derivative is exact in its reasoning: Newton–Euler is linear in the inertial
//! parameters, so what dropping the set `D` changes in `Γ` is the recursion run on `D`'s
//! values alone, and what it changes in `∂Γ/∂q` is that recursion's derivative; its
//! enclosure over the box (intervals intersected with affine forms, outward rounded) bounds
//! the error of every entry. The third is straight-line code on top of the module's own
//! functions: the LDLᵀ factorisation of `M` gives `q̈` and `M⁻¹`, and at `Γ` held fixed,
//! `∂q̈/∂x = −M⁻¹ ∂Γ/∂x` evaluated at that `q̈`.

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use super::forms::Function;
use super::forward::acceleration_statements;
use super::graph::{Graph, Id};
use super::header::fmt_ops;
use super::ir::Float;
use super::literals::f64_matrix;
use super::lower::{input_range, recursive_function, Lowered};
use super::plan::ModulePlan;
use super::recursive::Recursive;
use crate::interval::Interval;
use crate::params::{FrictionKind, FrictionParameter};
use crate::robot::StateBox;

/// The names of the inputs `{prefix}1 … {prefix}n`.
fn inputs(prefix: &str, dof: usize) -> Vec<String> {
    (1..=dof).map(|j| format!("{prefix}{j}")).collect()
}

/// `∂Γ/∂q` and then `∂Γ/∂q̇`, each row by row, of the Newton–Euler pass `r`, with the
/// viscous coefficients of `friction` on the diagonal of `∂Γ/∂q̇` (the Coulomb term's
/// `sign(q̇)` has derivative zero away from `q̇ = 0`, and is taken as zero there).
pub(super) fn torque_jacobians(
    g: &mut Graph,
    r: &Recursive,
    dof: usize,
    friction: &[&FrictionParameter],
) -> Vec<Id> {
    let tau = r.newton_euler(g, true);
    let mut out = g.jacobian(&tau, &inputs("q", dof));
    let mut by_qd = g.jacobian(&tau, &inputs("qd", dof));
    for p in friction {
        if p.kind == FrictionKind::Viscous {
            let k = g.named(&p.name, p.value);
            let d = p.joint * dof + p.joint;
            by_qd[d] = g.add(by_qd[d], k);
        }
    }
    out.extend(by_qd);
    let names: Vec<String> = ["q", "qd"]
        .iter()
        .flat_map(|x| {
            (1..=dof).flat_map(move |i| (1..=dof).map(move |j| format!("dtau{i}_d{x}{j}")))
        })
        .collect();
    g.label_outputs(&out, &names);
    out
}

/// `∂G/∂q` row by row, of the Newton–Euler pass at rest `r`.
pub(super) fn gravity_jacobian(g: &mut Graph, r: &Recursive, dof: usize) -> Vec<Id> {
    let gravity = r.gravity(g);
    let out = g.jacobian(&gravity, &inputs("q", dof));
    let names: Vec<String> = (1..=dof)
        .flat_map(|i| (1..=dof).map(move |j| format!("dg{i}_dq{j}")))
        .collect();
    g.label_outputs(&out, &names);
    out
}

/// A guaranteed bound of `|output|` over the box, per output: the interval enclosure
/// intersected with the affine one, both outward rounded.
pub(super) fn magnitudes_over(g: &Graph, outputs: &[Id], state_box: &StateBox) -> Vec<f64> {
    let ranges = g.ranges(&|name: &str| -> Interval { input_range(state_box, name) });
    let ranges = g.affine_ranges(&ranges);
    g.magnitudes(&ranges, outputs)
}

/// `[[row]; n]` of the `n × n` entries `items` (row by row).
fn matrix(items: &[TokenStream], dof: usize) -> TokenStream {
    let rows = items.chunks(dof).map(|r| quote!([#(#r),*]));
    quote!([#(#rows),*])
}

/// `torque_derivatives(q, qd, qdd) -> (dtau_dq, dtau_dqd)` of a lowered [`torque_jacobians`].
pub(super) fn torque_derivatives_function(
    l: &Lowered,
    dof: usize,
    float: Float,
    doc: &str,
    bounds: Vec<f64>,
) -> Function {
    let (f, n) = (float.ty(), proc_macro2::Literal::usize_unsuffixed(dof));
    let (by_q, by_qd) = l.outs.split_at(dof * dof);
    let (a, b) = (matrix(by_q, dof), matrix(by_qd, dof));
    recursive_function(
        "torque_derivatives",
        quote!(([[#f; #n]; #n], [[#f; #n]; #n])),
        quote!((#a, #b)),
        l,
        doc,
        bounds,
        l.rounding.clone(),
    )
}

/// `gravity_derivative(q) -> dg_dq` of a lowered [`gravity_jacobian`].
pub(super) fn gravity_derivative_function(
    l: &Lowered,
    dof: usize,
    float: Float,
    doc: &str,
    bounds: Vec<f64>,
) -> Function {
    let (f, n) = (float.ty(), proc_macro2::Literal::usize_unsuffixed(dof));
    let m = matrix(&l.outs, dof);
    recursive_function(
        "gravity_derivative",
        quote!([[#f; #n]; #n]),
        m,
        l,
        doc,
        bounds,
        l.rounding.clone(),
    )
}

/// `forward_dynamics_derivatives(q, qd, tau) -> Option<(dqdd_dq, dqdd_dqd, m_inv)>` calling
/// the module's `mass_matrix_and_h_vector`, `friction` (when modelled) and
/// `torque_derivatives`.
pub(super) fn forward_dynamics_derivatives_fn(
    dof: usize,
    float: Float,
    friction: bool,
    doc: &str,
) -> TokenStream {
    let f = float.ty();
    let n = super::literals::usize_lit(dof);
    let idx = |i: usize| proc_macro2::Literal::usize_unsuffixed(i);
    let (mut body, qdd) = acceleration_statements(dof, float, friction);
    body.push(quote!(let (dtau_dq, dtau_dqd) = torque_derivatives(q, qd, &[#(#qdd),*]);));
    body.extend(inverse_from_ldlt(dof));
    let minv = |i: usize, j: usize| format_ident!("minv{}_{}", i.min(j) + 1, i.max(j) + 1);
    // −M⁻¹ A, entry by entry
    let product = |a: &str| -> Vec<TokenStream> {
        let a = format_ident!("{a}");
        (0..dof)
            .flat_map(|i| {
                let a = a.clone();
                (0..dof).map(move |j| {
                    let jj = idx(j);
                    let terms = (0..dof).map(|k| {
                        let (m, kk) = (minv(i, k), idx(k));
                        quote!(#m * #a[#kk][#jj])
                    });
                    quote!(-(#(#terms)+*))
                })
            })
            .collect()
    };
    let (by_q, by_qd) = (
        matrix(&product("dtau_dq"), dof),
        matrix(&product("dtau_dqd"), dof),
    );
    let inverse: Vec<TokenStream> = (0..dof)
        .flat_map(|i| {
            (0..dof).map(move |j| {
                let m = minv(i, j);
                quote!(#m)
            })
        })
        .collect();
    let inverse = matrix(&inverse, dof);
    let fr_call = if friction {
        quote!(let fr = friction(qd);)
    } else {
        quote!()
    };
    let doc = format!(" {doc}");
    quote! {
        #[doc = #doc]
        #[inline]
        #[allow(clippy::type_complexity)]
        pub fn forward_dynamics_derivatives(
            q: &[#f; #n],
            qd: &[#f; #n],
            tau: &[#f; #n],
        ) -> Option<([[#f; #n]; #n], [[#f; #n]; #n], [[#f; #n]; #n])> {
            let (m, h) = mass_matrix_and_h_vector(q, qd);
            #fr_call
            #(#body)*
            Some((#by_q, #by_qd, #inverse))
        }
    }
}

/// `M⁻¹ = L⁻ᵀ D⁻¹ L⁻¹` after [`ldlt_factor`], as statements binding `minv{i}_{j}` (`i ≤ j`,
/// 1-based): `W = L⁻¹` is unit lower triangular, `w_ij = −(l_ij + Σ_{i>k>j} l_ik w_kj)`, and
/// `M⁻¹_ij = Σ_{k ≥ j} w_ki (w_kj / d_k)`.
fn inverse_from_ldlt(dof: usize) -> Vec<TokenStream> {
    let l = |i: usize, j: usize| format_ident!("l{}_{}", i + 1, j + 1);
    let inv = |j: usize| format_ident!("inv_d{}", j + 1);
    // entry (i, j) of W below the diagonal (its diagonal, one, is never multiplied)
    let w = |i: usize, j: usize| format_ident!("w{}_{}", i + 1, j + 1);
    let v = |k: usize, j: usize| format_ident!("v{}_{}", k + 1, j + 1);
    let mut body = Vec::new();
    for j in 0..dof {
        for i in j + 1..dof {
            let name = w(i, j);
            let lij = l(i, j);
            let rest = (j + 1..i).map(|k| {
                let (lik, wkj) = (l(i, k), w(k, j));
                quote!(+ #lik * #wkj)
            });
            body.push(quote!(let #name = -(#lij #(#rest)*);));
        }
    }
    // v_kj = w_kj / d_k
    for j in 0..dof {
        for k in j..dof {
            let (name, d) = (v(k, j), inv(k));
            if k == j {
                body.push(quote!(let #name = #d;));
            } else {
                let wkj = w(k, j);
                body.push(quote!(let #name = #wkj * #d;));
            }
        }
    }
    for i in 0..dof {
        for j in i..dof {
            let name = format_ident!("minv{}_{}", i + 1, j + 1);
            let terms = (j..dof).map(|k| {
                let vkj = v(k, j);
                if k == i {
                    quote!(#vkj)
                } else {
                    let wki = w(k, i);
                    quote!(#wki * #vkj)
                }
            });
            body.push(quote!(let #name = #(#terms)+*;));
        }
    }
    body
}

/// `TORQUE_DERIVATIVES_ERROR_BOUND` and `GRAVITY_DERIVATIVE_ERROR_BOUND` of a module's two
/// derivatives: what they state (simplification and, in single precision, rounding), in the
/// shapes of their results. `what` says of what evaluation (`""`, `" (f32 evaluation)"`).
pub(super) fn bound_items(
    torque: &Function,
    gravity: &Function,
    dof: usize,
    what: &str,
) -> TokenStream {
    let rows = |v: &[f64]| -> Vec<Vec<f64>> { v.chunks(dof).map(<[f64]>::to_vec).collect() };
    let t = torque.stated_bounds();
    let (by_q, by_qd) = t.split_at(dof * dof);
    let (a, b) = (f64_matrix(&rows(by_q)), f64_matrix(&rows(by_qd)));
    let g = f64_matrix(&rows(&gravity.stated_bounds()));
    let n = super::literals::usize_lit(dof);
    let (doc_t, doc_g) = (
        format!(" Guaranteed bounds on the error of `torque_derivatives`{what} over the box, entry by entry: `.0` of `∂Γ/∂q`, `.1` of `∂Γ/∂q̇`."),
        format!(" Guaranteed bound on the error of `gravity_derivative`{what} over the box, entry by entry."),
    );
    quote! {
        #[doc = #doc_t]
        pub const TORQUE_DERIVATIVES_ERROR_BOUND: ([[f64; #n]; #n], [[f64; #n]; #n]) = (#a, #b);
        #[doc = #doc_g]
        pub const GRAVITY_DERIVATIVE_ERROR_BOUND: [[f64; #n]; #n] = #g;
    }
}

/// The top level's `forward_dynamics_derivatives`: the exact model's, since no bound is
/// proven for the derivatives of a simplified forward dynamics.
pub(super) fn top_forward_dynamics_derivatives(dof: usize) -> TokenStream {
    let n = super::literals::usize_lit(dof);
    quote! {
        /// `(∂q̈/∂q, ∂q̈/∂q̇, M⁻¹)` at the forward dynamics' `q̈` for the torques `tau`, of the
        /// exact model (`exact::forward_dynamics_derivatives`): no bound is proven for the
        /// derivatives of the simplified forward dynamics, so this is the exact one. `∂q̈/∂Γ`
        /// is `M⁻¹`; entry `[i][j]` is the derivative of `q̈_i` with respect to input `j`.
        /// `None` where `exact::forward_dynamics` is `None`.
        #[inline]
        #[allow(clippy::type_complexity)]
        pub fn forward_dynamics_derivatives(
            q: &[f64; #n],
            qd: &[f64; #n],
            tau: &[f64; #n],
        ) -> Option<([[f64; #n]; #n], [[f64; #n]; #n], [[f64; #n]; #n])> {
            exact::forward_dynamics_derivatives(q, qd, tau)
        }
    }
}

/// The header's lines on the derivatives: each module's operations, and what the top
/// level's simplified derivatives leave out and where their bounds are.
pub(super) fn header_lines(plan: &ModulePlan) -> Vec<String> {
    let ops = |t: &Function, g: &Function| {
        format!(
            "torque_derivatives {}; gravity_derivative {}",
            fmt_ops(&t.ops),
            fmt_ops(&g.ops)
        )
    };
    let (top, exact) = (&plan.reduced, &plan.exact);
    let mut lines = vec![
        format!(
            "// derivatives: {} (torque's and gravity's parameters dropped; bounds TORQUE_DERIVATIVES_ERROR_BOUND, GRAVITY_DERIVATIVE_ERROR_BOUND)",
            ops(&top.torque_derivatives, &top.gravity_derivative)
        ),
        format!(
            "//             exact: {} (forward_dynamics_derivatives: the exact model's, at every level)",
            ops(&exact.torque_derivatives, &exact.gravity_derivative)
        ),
    ];
    if let Some(f) = &plan.f32 {
        lines.push(format!(
            "//             f32: {}",
            ops(&f.reduced.torque_derivatives, &f.reduced.gravity_derivative)
        ));
    }
    lines
}

/// What the top level's derivatives are: the form each takes, what it leaves out, its
/// operations and bounds (what `simplify --json` prints and the header says).
#[derive(Debug, Clone, serde::Serialize)]
#[non_exhaustive]
pub struct DerivativeSummary {
    /// `torque_derivatives`: bounds `.0` (by `q`) then `.1` (by `q̇`), each row by row.
    pub torque_derivatives: DerivativeForm,
    /// `gravity_derivative`, its bounds row by row.
    pub gravity_derivative: DerivativeForm,
    /// `forward_dynamics_derivatives`: always `exact` (no bound is proven for the
    /// derivatives of the simplified forward dynamics).
    pub forward_dynamics_derivatives: &'static str,
}

/// One derivative function of the top level.
#[derive(Debug, Clone, serde::Serialize)]
#[non_exhaustive]
pub struct DerivativeForm {
    /// `simplified` (parameters dropped, bounded) or `exact` (nothing dropped).
    pub form: &'static str,
    /// The base parameters left out.
    pub parameters_dropped: Vec<String>,
    /// Operations of the emitted body.
    pub operations: super::ir::Ops,
    /// Guaranteed bound per entry over the box, in the layout of the result.
    pub bound: Vec<f64>,
    /// The largest of them.
    pub largest_bound: f64,
}

impl DerivativeForm {
    fn of(
        f: &Function,
        dropped: &std::collections::BTreeSet<crate::symbolic::ParamId>,
        base: &crate::params::BaseModel,
    ) -> DerivativeForm {
        let bound = f.stated_bounds();
        let largest_bound = bound.iter().fold(0.0f64, |m, x| m.max(*x));
        DerivativeForm {
            form: if dropped.is_empty() {
                "exact"
            } else {
                "simplified"
            },
            parameters_dropped: dropped.iter().map(|&p| base.param_name(p)).collect(),
            operations: f.ops,
            bound,
            largest_bound,
        }
    }
}

impl DerivativeSummary {
    /// Of a module's top level, whose torque and gravity drop `dropped`'s parameters.
    pub(super) fn new(
        set: &super::recursive_set::RecursiveSet,
        dropped: &crate::simplify::drop::Dropped,
        base: &crate::params::BaseModel,
    ) -> DerivativeSummary {
        Self::of(
            &set.torque_derivatives,
            &set.gravity_derivative,
            dropped,
            base,
        )
    }

    /// Of the two functions, which drop `dropped`'s torque and gravity parameters.
    pub(super) fn of(
        torque: &Function,
        gravity: &Function,
        dropped: &crate::simplify::drop::Dropped,
        base: &crate::params::BaseModel,
    ) -> DerivativeSummary {
        DerivativeSummary {
            torque_derivatives: DerivativeForm::of(torque, &dropped.torque, base),
            gravity_derivative: DerivativeForm::of(gravity, &dropped.gravity, base),
            forward_dynamics_derivatives: "exact",
        }
    }

    /// One line per function, for the text reports.
    pub fn text(&self) -> String {
        let line = |name: &str, d: &DerivativeForm| {
            if d.parameters_dropped.is_empty() {
                format!("{name}: exact\n")
            } else {
                format!(
                    "{name}: simplified, {} dropped ({}); largest bound {:.4e}\n",
                    d.parameters_dropped.len(),
                    d.parameters_dropped.join(", "),
                    d.largest_bound
                )
            }
        };
        line("torque_derivatives", &self.torque_derivatives)
            + &line("gravity_derivative", &self.gravity_derivative)
            + "forward_dynamics_derivatives: exact\n"
    }
}
