//! The last term of the paper's Eq. (1), `Γ = M q̈ + H + F_fr + Jᵀ(q) F`: the tool Jacobian
//! `J(q)`, the joint torques `Jᵀ F` of a wrench `F` that the robot applies to its environment,
//! and the estimate of `F` from measured torques (the paper's Eq. 18, an observer of the
//! welding force), all as straight-line code.
//!
//! The estimate solves `Jᵀ F = r` for the torque residual `r = Γ_measured − Γ_s(q, q̇, q̈)`
//! through an unrolled LDLᵀ of a k × k symmetric matrix, k = min(n, 6): `J Jᵀ` when the robot
//! has six axes or more (for six, `F = J⁻ᵀ r` exactly; for seven, the least-squares wrench),
//! `Jᵀ J` when it has fewer (the smallest wrench that explains `r`, `F = J (JᵀJ)⁻¹ r`). Near a
//! singular configuration the factorisation is retried with a damping `λ² = DAMPING · tr/k`
//! added to the diagonal (damped least squares) and the status says so; NaN input gives
//! `Invalid`. Nothing panics.
//!
//! The estimate is a linear map `P` of the residual, `F = P r`, so the simplification's torque
//! error `|Γ − Γ_s| ≤ b` (`TORQUE_ERROR_BOUND`, valid inside the box) moves `F` by at most
//! `|P| b`, row by row: that is the bound returned with the estimate.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use super::forms;
use super::forward::{ldlt_factor, ldlt_solve};
use super::graph::Graph;
use super::ir::{Float, Ops};
use super::literals::usize_lit;
use super::lower;
use super::recursive::Recursive;
use crate::robot::{Robot, StateBox};

/// Relative size below which a pivot of `J Jᵀ` (or `Jᵀ J`) counts as singular: the pivot
/// over the trace. For f64 it admits `cond(J)` up to about 10⁶.
fn min_pivot(float: Float) -> f64 {
    match float {
        Float::F64 => 1e-12,
        Float::F32 => 1e-6,
    }
}

/// The damping added, relative to the mean diagonal entry, when the undamped factorisation
/// fails.
fn damping(float: Float) -> f64 {
    match float {
        Float::F64 => 1e-6,
        Float::F32 => 1e-4,
    }
}

fn idx(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

/// `WrenchStatus` and `WrenchEstimate`, once per generated file (the f32 module uses them).
pub(super) fn types() -> TokenStream {
    quote! {
        /// How `external_wrench` solved `Jᵀ F = r`.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum WrenchStatus {
            /// `J Jᵀ` (or `Jᵀ J` below six axes) was factorised as it is: the estimate is the
            /// exact (six axes), least-squares (more) or least-norm (fewer) solution.
            Regular,
            /// Close to a singular configuration (a pivot below `WRENCH_MIN_PIVOT` times the
            /// trace): the estimate is damped least squares, biased along the singular
            /// directions; `bound` covers only the simplification's share of the error.
            Damped,
            /// No estimate (NaN or infinite input): `wrench` is zero and `bound` infinite.
            Invalid,
        }

        /// The wrench `F = [force; moment]` (base frame, at the tool frame's origin) that the
        /// robot applies to its environment, estimated from measured joint torques.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct WrenchEstimate<F> {
            /// The estimate: force (N) first, then moment (N·m).
            pub wrench: [F; 6],
            /// Bound on each component's error caused by the simplified model (the torque
            /// bound of the module that estimated it, through the estimator's linear map);
            /// valid where that torque bound is, inside the box (`in_box`).
            pub bound: [f64; 6],
            /// Regular, damped near a singularity, or invalid.
            pub status: WrenchStatus,
        }
    }
}

/// `jacobian(q)` and `jacobian_tool_frame(q)`: exact (kinematics has no inertial parameter),
/// in the recursive form, with their operation counts.
pub(super) fn jacobian_fns(
    robot: &Robot,
    float: Float,
    fma: bool,
    state_box: &StateBox,
) -> (TokenStream, [Ops; 2]) {
    let dof = robot.dof();
    let f = float.ty();
    let n = usize_lit(dof);
    // kinematics only: the lengths by name, no parameter
    let recursive = Recursive::named(robot, Vec::new(), Vec::new());
    let mut code = TokenStream::new();
    let mut ops = [Ops::default(); 2];
    let kinds = [
        ("jacobian", false, "The geometric Jacobian `J(q)` of the tool frame (the last frame of the chain), in the base frame: `[v; ω] = J q̇`, the linear velocity of the tool frame's origin in rows 0–2, the angular velocity in rows 3–5 (Pinocchio's `LOCAL_WORLD_ALIGNED`). Exact."),
        ("jacobian_tool_frame", true, "The geometric Jacobian of the tool frame with both parts in the tool frame's own axes (Pinocchio's `LOCAL`): `[R 0; 0 R]ᵀ J(q)`, `R` the tool frame's orientation. Exact."),
    ];
    for (k, (name, in_tool_frame, doc)) in kinds.into_iter().enumerate() {
        let mut g = Graph::default();
        let outputs = recursive.jacobian(&mut g, in_tool_frame);
        let l = lower::lower(&g, &outputs, &["q"], float, fma, state_box);
        let rows = l.outs.chunks(dof).map(|row| quote!([#(#row),*]));
        let (sig, destructure, stmts) = (&l.sig, &l.destructure, &l.stmts);
        let name = format_ident!("{name}");
        let doc = format!(" {doc}");
        code.extend(quote! {
            #[doc = #doc]
            #[inline]
            pub fn #name(#sig) -> [[#f; #n]; 6] {
                #destructure
                #stmts
                [#(#rows),*]
            }
        });
        ops[k] = l.ops;
    }
    (code, ops)
}

/// `wrench_torque(q, f) = Jᵀ f` and `wrench_from_residual`, next to `jacobian`.
pub(super) fn solver_fns(dof: usize, float: Float) -> TokenStream {
    let f = float.ty();
    let n = usize_lit(dof);
    let sums = (0..dof).map(|c| {
        let c = idx(c);
        let terms = (0..6).map(|r| {
            let r = idx(r);
            quote!(j[#r][#c] * f[#r])
        });
        quote!(#(#terms)+*)
    });
    let (min_lit, damping_lit) = (float.lit(min_pivot(float)), float.lit(damping(float)));
    let zero = float.lit(0.0);
    let k = dof.min(6);
    let k_float = float.lit(k as f64);
    let kl = usize_lit(k);
    let by_rows = dof >= 6;
    // A = J Jᵀ (k = 6) or Jᵀ J (k = n), lower triangle
    let a = |i: usize, m: usize| format_ident!("a{}_{}", i + 1, m + 1);
    let mut gram = Vec::new();
    for i in 0..k {
        for m in 0..=i {
            let ai = a(i, m);
            let (ii, mm) = (idx(i), idx(m));
            let terms: Vec<TokenStream> = if by_rows {
                (0..dof)
                    .map(|c| {
                        let c = idx(c);
                        quote!(j[#ii][#c] * j[#mm][#c])
                    })
                    .collect()
            } else {
                (0..6)
                    .map(|r| {
                        let r = idx(r);
                        quote!(j[#r][#ii] * j[#r][#mm])
                    })
                    .collect()
            };
            gram.push(quote!(let #ai = #(#terms)+*;));
        }
    }
    let rows_a = (0..k).map(|i| {
        let cols = (0..k).map(|m| a(i.max(m), i.min(m)));
        quote!([#(#cols),*])
    });
    let trace = (0..k).map(|i| a(i, i));
    let map_body = wrench_map_body(dof, k, float, by_rows);
    let fr = (0..6).map(|r| {
        let r = idx(r);
        let terms = (0..dof).map(|c| {
            let c = idx(c);
            quote!(p[#r][#c] * r[#c])
        });
        quote!(#(#terms)+*)
    });
    let widen = match float {
        Float::F64 => quote!(),
        Float::F32 => quote!(as f64),
    };
    let bound = (0..6).map(|r| {
        let r = idx(r);
        let terms = (0..dof).map(|c| {
            let c = idx(c);
            quote!(abs(p[#r][#c] #widen) * model_bound[#c])
        });
        quote!(#(#terms)+*)
    });
    let (estimate, status) = match float {
        Float::F64 => (quote!(WrenchEstimate), quote!(WrenchStatus)),
        Float::F32 => (quote!(super::WrenchEstimate), quote!(super::WrenchStatus)),
    };
    let min_doc = format!(
        " Relative pivot of `J Jᵀ` (`Jᵀ J` below six axes) under which the estimate is damped: pivot / trace < {}.",
        min_pivot(float)
    );
    let damp_doc = format!(
        " The damping of a near-singular estimate: `λ² = {} · trace / k` added to the diagonal.",
        damping(float)
    );
    quote! {
        /// `Jᵀ(q) f`: the joint torques with which the robot applies the wrench `f` =
        /// [force; moment] (base frame, at the tool frame's origin) to its environment, the
        /// last term of `Γ = M q̈ + H + F_fr + Jᵀ F`.
        #[inline]
        pub fn wrench_torque(q: &[#f; #n], f: &[#f; 6]) -> [#f; #n] {
            let j = jacobian(q);
            [#(#sums),*]
        }

        #[doc = #min_doc]
        pub const WRENCH_MIN_PIVOT: #f = #min_lit;
        #[doc = #damp_doc]
        pub const WRENCH_DAMPING: #f = #damping_lit;

        /// The wrench `F` with `Jᵀ F = r` for a torque residual `r` (see `external_wrench`),
        /// with the bound `|P| model_bound` of the error a torque error within `model_bound`
        /// causes (`P` the estimator's linear map) and how it was solved.
        pub fn wrench_from_residual(
            j: &[[#f; #n]; 6],
            r: &[#f; #n],
            model_bound: &[f64; #n],
        ) -> #estimate<#f> {
            #(#gram)*
            let a = [#(#rows_a),*];
            let trace = #(#trace)+*;
            let (p, status) = match wrench_map(&a, j, #zero, WRENCH_MIN_PIVOT * trace) {
                Some(p) => (p, #status::Regular),
                None => match wrench_map(&a, j, WRENCH_DAMPING * trace / #k_float, #zero) {
                    Some(p) => (p, #status::Damped),
                    None => {
                        return #estimate {
                            wrench: [#zero; 6],
                            bound: [f64::INFINITY; 6],
                            status: #status::Invalid,
                        }
                    }
                },
            };
            // `f64::abs` without std: clear the sign bit
            fn abs(x: f64) -> f64 {
                f64::from_bits(x.to_bits() & !(1u64 << 63))
            }
            #estimate {
                wrench: [#(#fr),*],
                bound: [#(#bound),*],
                status,
            }
        }

        /// The estimator's linear map `P` (6 × n, `F = P r`) from `A = a + shift·1`, or
        /// `None` when a pivot of `A` is not above `min_pivot` (NaN included).
        #[inline]
        fn wrench_map(
            a: &[[#f; #kl]; #kl],
            j: &[[#f; #n]; 6],
            shift: #f,
            min_pivot: #f,
        ) -> Option<[[#f; #n]; 6]> {
            #map_body
        }
    }
}

/// The body of `wrench_map`: LDLᵀ of `a + shift·1`, then `P = A⁻¹ J` (six axes or more: one
/// solve per column of `J`) or `P = J A⁻¹` (fewer: `A⁻¹` column by column).
fn wrench_map_body(dof: usize, k: usize, float: Float, by_rows: bool) -> TokenStream {
    let one = float.lit(1.0);
    let mut body = ldlt_factor(k, float, &quote!(a), &quote!(+ shift), &quote!(min_pivot));
    // one solve of A x = rhs per column, `x{c}_{i}`
    let solve = |c: usize, rhs: &dyn Fn(usize) -> TokenStream, body: &mut Vec<TokenStream>| {
        let rhs: Vec<TokenStream> = (0..k).map(rhs).collect();
        ldlt_solve(k, &rhs, &format!("{}_", c + 1), body);
    };
    let x = |c: usize, i: usize| -> Ident { format_ident!("x{}_{}", c + 1, i + 1) };
    let rows: Vec<TokenStream> = if by_rows {
        // P = A⁻¹ J: column c of P solves A x = J[:, c]
        for c in 0..dof {
            let cc = idx(c);
            solve(
                c,
                &|i| {
                    let ii = idx(i);
                    quote!(j[#ii][#cc])
                },
                &mut body,
            );
        }
        (0..6)
            .map(|r| {
                let cols = (0..dof).map(|c| x(c, r));
                quote!([#(#cols),*])
            })
            .collect()
    } else {
        // P = J A⁻¹: column c of A⁻¹ solves A x = e_c
        let zero = float.lit(0.0);
        for c in 0..k {
            let e = |i: usize| if i == c { one.clone() } else { zero.clone() };
            solve(c, &e, &mut body);
        }
        (0..6)
            .map(|r| {
                let rr = idx(r);
                let cols = (0..dof).map(|c| {
                    let terms = (0..k).map(|m| {
                        let (mm, xm) = (idx(m), x(c, m));
                        quote!(j[#rr][#mm] * #xm)
                    });
                    quote!(#(#terms)+*)
                });
                quote!([#(#cols),*])
            })
            .collect()
    };
    quote! {
        #(#body)*
        Some([#(#rows),*])
    }
}

/// `torque_with_wrench` and `external_wrench` of a module whose `torque` they use; `jac` is
/// the path of the module with `jacobian` (empty or `super::`), `estimate` the path of
/// `WrenchEstimate`, `bound` the torque bound that `external_wrench` propagates.
pub(super) fn module_fns(
    dof: usize,
    float: Float,
    runtime: bool,
    jac: TokenStream,
    estimate: TokenStream,
    bound: TokenStream,
) -> TokenStream {
    let f = float.ty();
    let n = usize_lit(dof);
    let (pa, pc) = if runtime {
        (quote!(, p: &Params), quote!(, p))
    } else {
        (quote!(), quote!())
    };
    let sum = (0..dof).map(|i| {
        let i = idx(i);
        quote!(t[#i] + w[#i])
    });
    let residual = (0..dof).map(|i| {
        let i = idx(i);
        quote!(tau_measured[#i] - t[#i])
    });
    quote! {
        /// The whole of Eq. (1): `Γ = M q̈ + H + F_fr + Jᵀ(q) F`, this module's `torque` plus
        /// `wrench_torque(q, f)` for the wrench `f` the robot applies to its environment.
        #[inline]
        pub fn torque_with_wrench(q: &[#f; #n], qd: &[#f; #n], qdd: &[#f; #n], f: &[#f; 6] #pa) -> [#f; #n] {
            let t = torque(q, qd, qdd #pc);
            let w = #jac wrench_torque(q, f);
            [#(#sum),*]
        }

        /// The wrench the robot applies to its environment, from measured joint torques (the
        /// paper's Eq. 18): `F = J⁻ᵀ (Γ_measured − torque(q, q̇, q̈))` for six axes, least
        /// squares for more, least norm for fewer; damped near a singularity (`status`). The
        /// bound is this module's torque bound carried through the estimator.
        #[inline]
        pub fn external_wrench(q: &[#f; #n], qd: &[#f; #n], qdd: &[#f; #n], tau_measured: &[#f; #n] #pa) -> #estimate<#f> {
            let t = torque(q, qd, qdd #pc);
            let r = [#(#residual),*];
            #jac wrench_from_residual(&#jac jacobian(q), &r, &#bound)
        }
    }
}

/// The tool Jacobian's graphs (base frame and tool frame), built once, for numeric
/// evaluation at many states: what `dynsimp eval` prints and the report validates, from the
/// graphs the generated `jacobian` and `jacobian_tool_frame` are emitted from.
pub struct ToolJacobian {
    dof: usize,
    base: forms::GraphFn,
    tool: forms::GraphFn,
}

impl ToolJacobian {
    /// The two Jacobians of `robot`'s tool frame.
    pub fn new(robot: &Robot) -> ToolJacobian {
        let recursive = Recursive::new(robot, Vec::new());
        let graph = |in_tool_frame: bool| {
            let mut g = Graph::default();
            let outputs = recursive.jacobian(&mut g, in_tool_frame);
            forms::GraphFn { graph: g, outputs }
        };
        ToolJacobian {
            dof: robot.dof(),
            base: graph(false),
            tool: graph(true),
        }
    }

    /// `J(q)`, 6 rows, linear first; in the base frame, or in the tool frame's axes.
    pub fn at(&self, q: &[f64], in_tool_frame: bool) -> Vec<Vec<f64>> {
        let f = if in_tool_frame {
            &self.tool
        } else {
            &self.base
        };
        let flat = f.eval(q, &[], &[]);
        flat.chunks(self.dof.max(1)).map(<[f64]>::to_vec).collect()
    }
}
