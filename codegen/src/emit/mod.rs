//! Code emission: the simplified (and optionally the full) model as a `no_std` Rust module
//! of flat, straight-line functions, rendered with syn/quote/prettyplease.

mod assemble;
pub mod budget;
mod christoffel;
pub mod constants;
mod emitted;
mod f32;
mod forms;
mod forward;
mod forward_bound;
mod friction;
mod functions;
pub(crate) mod graph;
mod harmonic_fns;
mod header;
pub(crate) mod ir;
mod kernel;
mod literals;
mod plan;
pub(crate) mod recursive;
pub mod regressor;
mod runtime;
mod submodules;
mod trig;
mod wrench;

use quote::quote;

use crate::harmonic::HarmonicForm;
use crate::params::BaseModel;
use crate::robot::{Robot, StateBox};
use crate::simplify::Simplified;
pub use budget::{Amount, BudgetResult, ErrorBudget};
pub use emitted::{Emitted, OpReport};
pub use forms::{Form, FunctionForm, GraphFn, F32_SINCOS_ERROR};

pub use assemble::Files;
use f32::f32_module;
use friction::Friction;
use harmonic_fns::Variant;
use header::{budget_header, fmt_ops, header};
use ir::ident;
pub use ir::{Float, Ops};
use literals::{f64_array, f64_matrix, ranges, usize_lit};
use plan::{fused_of, pick_forms};
use submodules::{exact_module, full_module, harmonic_module, with_params_module, Shared};
pub use wrench::ToolJacobian;

/// Which optional parts to emit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EmitOptions {
    /// Also emit the exact model in `mod full`.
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
            full: true,
            f32: true,
            form: forms::Form::Auto,
            fma: true,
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
        /// The thresholds of steps 2 and 3 and the map `g` of Eq. (16).
        pub const KT: f64 = #kt;
        pub const KP: f64 = #kp;
        pub const G: &str = #g;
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
    let mut header = header(
        robot,
        &options,
        budget,
        base,
        s,
        &simplified_ops,
        forms_used,
        &exact_ops,
        full_ops.as_ref(),
        f32_ops.as_ref().map(|o| (o, f32_forms)),
    );
    header.push_str(&with_params_header);
    header.push_str(&format!(
        "// regressor ops: regressor {}, regressor_reduced {}\n",
        fmt_ops(&regressor_ops.full),
        fmt_ops(&regressor_ops.reduced)
    ));
    header.push_str(&budget_header(&reduced.budget));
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
