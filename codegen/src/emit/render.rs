//! Rendering a planned module: the top level's items, the submodules, the header, and the
//! files assembled with their constants table. Nothing here chooses a form or a bound: it
//! reads them from the [`ModulePlan`].

use proc_macro2::TokenStream;
use quote::quote;

use super::assemble;
use super::budget::ErrorBudget;
use super::constants::Collect;
use super::context::Context;
use super::derivatives;
use super::emitted::{Emitted, OpReport};
use super::f32::f32_module;
use super::forward_bound;
use super::header::{header, Header};
use super::ir::{ident, Float, Ops};
use super::literals::{f64_array, f64_matrix, ranges, usize_lit};
use super::plan::{self, ModulePlan};
use super::regressor::{self, RegressorOps};
use super::submodules::{exact_module, full_module, harmonic_module, with_params_module, Shared};
use super::wrench;
use super::EmitOptions;
use crate::harmonic::HarmonicForm;

/// The module `plan` describes, its constants gathered by `collect`.
pub(super) fn render(
    ctx: &Context,
    options: EmitOptions,
    budget: Option<&ErrorBudget>,
    plan: &ModulePlan,
    collect: Collect,
) -> Emitted {
    let sh = Shared::new(ctx, options, &plan.simplified);
    let top = top_functions(&sh, plan);
    let harmonic_mod = harmonic_module(&sh, &plan.harmonic, harmonic_gravity_items(&sh, plan));
    let exact_mod = exact_module(&sh, &plan.exact);
    let (full_mod, full_ops) = full_module(&sh, top.exact_christoffel.clone());
    let (params_mod, with_params_header) = with_params_module(&sh, &plan.with_params);
    let g = &plan.gravity;
    let f32_mod = plan
        .f32
        .as_ref()
        .map(|f| f32_module(&sh, f, g.recursive, &g.bound));
    let names = ctx.base.all_parameter_names();
    let friction_consts = sh.fr.constants();
    let simplified_fns = &top.functions;
    let description = top_description(ctx, plan);
    let items = quote! {
        #description
        #friction_consts
        #simplified_fns
    };
    let mut modules = vec![harmonic_mod, exact_mod];
    modules.extend(full_mod);
    modules.push(params_mod);
    modules.extend(f32_mod);
    modules.extend(super::lanes::lanes_module(&sh, plan));
    let simplified_ops = top_ops(plan);
    let exact_ops = set_ops(&plan.exact);
    let f32_ops = plan.f32.as_ref().map(|f| (f.ops(), f.forms()));
    let header = header(&Header {
        robot: ctx.robot,
        options: &options,
        budget,
        base: ctx.base,
        s: ctx.simplified,
        ops: &simplified_ops,
        forms: plan.forms(),
        exact_ops: &exact_ops,
        full_ops: full_ops.as_ref(),
        f32: f32_ops.as_ref().map(|(o, f)| (o, *f)),
        with_params: &with_params_header,
        regressor: &top.regressor_ops,
        budgets: plan.budget(),
        derivatives: &derivatives::header_lines(plan),
    });
    let files = assemble::assemble(collect, &header, items, modules, options.fma, &names);
    emitted(plan, files, full_ops, top)
}

/// The top level's functions, and what was counted of those that are not in the plan.
struct TopFunctions {
    functions: TokenStream,
    /// `mod full`'s `G` and `C`, rendered with the top level's.
    exact_christoffel: TokenStream,
    jacobian_ops: Ops,
    regressor_ops: RegressorOps,
}

/// The top level's functions: `M`, `H`, `Γ` and the fused pair in the forms chosen,
/// friction, `G` and `C`, forward dynamics, kinematics and the regressor.
fn top_functions(sh: &Shared, plan: &ModulePlan) -> TopFunctions {
    let (robot, base, s, state_box, options, dof) =
        (sh.robot, sh.base, sh.s, sh.state_box, sh.options, sh.dof);
    let (chosen, fused, fr) = (&plan.chosen, &plan.fused, &sh.fr);
    let (c0, c1, c2, c3) = (
        &chosen[0].code,
        &chosen[1].code,
        &chosen[2].code,
        &fused.code,
    );
    // friction: `friction(qd)` in every module, which `torque` adds to the rigid-body torque
    let c2 = &fr.wrap(c2, dof, Float::F64, false);
    let friction_fn = fr.function(dof, Float::F64, false, true);
    let box_doc = plan::box_doc(&Context::new(robot, base, s));
    let coriolis_doc = format!("The simplified Coriolis/centrifugal matrix `C_s(q, q̇)` of Christoffel symbols (`C q̇ + G = H`, `Ṁ − 2C` skew-symmetric for the exact model). Over {box_doc}, `|C_ij − C_s,ij| ≤ CORIOLIS_ERROR_BOUND[i][j]`.");
    let g = &plan.gravity;
    let top_g = if g.recursive {
        plan.reduced.gravity.code.clone()
    } else {
        g.harmonic.0.clone()
    };
    let top_c = if sh.with_c {
        sh.simplified.coriolis(&sh.c_s, Float::F64, &coriolis_doc).0
    } else {
        quote!()
    };
    let top_gc = quote!(#top_g #top_c);
    let exact_christoffel = exact_christoffel(sh);
    let gc_consts = gravity_coriolis_bounds(sh, &g.bound);
    let top_fd = sh.forward_dynamics(Float::F64, false);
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
    let (td, gd) = (
        &plan.reduced.torque_derivatives,
        &plan.reduced.gravity_derivative,
    );
    let (td_code, gd_code) = (&td.code, &gd.code);
    let derivative_bounds = derivatives::bound_items(td, gd, dof, "");
    let top_fdd = derivatives::top_forward_dynamics_derivatives(dof);
    let top_derivatives = quote!(#derivative_bounds #td_code #gd_code #top_fdd);
    let (regressor_items, regressor_ops) =
        regressor::regressor_items(robot, base, s, options.fma, state_box);
    TopFunctions {
        functions: quote!(#c0 #c1 #c2 #c3 #friction_fn #gc_consts #top_gc #top_fd #top_fd_bound
            #top_derivatives #wrench_types #jacobian_fns #solver #top_wrench #regressor_items),
        exact_christoffel,
        jacobian_ops: jacobian_ops[0],
        regressor_ops,
    }
}

/// The top level's `GRAVITY_ERROR_BOUND` (of the form `gravity` took) and, with `C`,
/// `CORIOLIS_ERROR_BOUND`.
fn gravity_coriolis_bounds(sh: &Shared, g_bound: &[f64]) -> TokenStream {
    let dof_l0 = usize_lit(sh.dof);
    let (gb, cb) = (f64_array(g_bound), f64_matrix(&sh.c_bound));
    let gc_consts = quote! {
        /// Guaranteed bound on `|G_i − G_s,i|` over the box.
        pub const GRAVITY_ERROR_BOUND: [f64; #dof_l0] = #gb;
    };
    if sh.with_c {
        quote! {
            #gc_consts
            /// Guaranteed bound on `|C_ij − C_s,ij|` over the box.
            pub const CORIOLIS_ERROR_BOUND: [[f64; #dof_l0]; #dof_l0] = #cb;
        }
    } else {
        gc_consts
    }
}

/// The harmonic `G` and its bound, which stay in `mod harmonic` whatever the top level took.
fn harmonic_gravity_items(sh: &Shared, plan: &ModulePlan) -> TokenStream {
    let dof_l0 = usize_lit(sh.dof);
    let b = f64_array(&plan.gravity.harmonic_bound);
    let harmonic_g = &plan.gravity.harmonic.0;
    quote! {
        /// Bound on `|G_i − G_s,i|` over the box for this form.
        pub const GRAVITY_ERROR_BOUND: [f64; #dof_l0] = #b;
        #harmonic_g
    }
}

/// The exact `G` and `C` in harmonic form (`mod full`'s).
fn exact_christoffel(sh: &Shared) -> TokenStream {
    let s = sh.s;
    let g_full: Vec<HarmonicForm> = s.gravity.iter().map(|c| c.compressed.clone()).collect();
    let c_full: Vec<HarmonicForm> = s.coriolis.iter().map(|c| c.compressed.clone()).collect();
    sh.christoffel(
        sh.simplified,
        &g_full,
        &c_full,
        Float::F64,
        [
            "The exact gravity torques `G(q) = H(q, 0)`.",
            "The exact Coriolis/centrifugal matrix `C(q, q̇)`: `C_ij = Σ_k ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) q̇_k`, so that `C q̇ + G = H` and `Ṁ − 2C` is skew-symmetric.",
        ],
    )
}

/// The top level's description of the model: names, parameters, thresholds, the box, the
/// bounds of the forms chosen and the box tests.
fn top_description(ctx: &Context, plan: &ModulePlan) -> TokenStream {
    let (robot, base, s, state_box) = (ctx.robot, ctx.base, ctx.simplified, ctx.state_box());
    let dof = s.dof;
    let names = base.all_parameter_names();
    let np = usize_lit(names.len());
    let dof_l = usize_lit(dof);
    let box_tests = super::box_tests::box_tests(
        &quote!(f64),
        &quote!(#dof_l),
        [
            &[
                " Whether `q` lies in `BOX_POSITION`, where `MASS_MATRIX_ERROR_BOUND` holds (false",
                " for a NaN). Outside the box no bound holds: at twice its velocities the error of",
                " `H` can be several times its bound.",
            ],
            &[
                " Whether `q`, `qd` lie in `BOX_POSITION`, `BOX_VELOCITY`, where",
                " `H_VECTOR_ERROR_BOUND` holds.",
            ],
            &[
                " Whether the state lies in the box (`BOX_POSITION`, `BOX_VELOCITY`,",
                " `BOX_ACCELERATION`), where every bound, `TORQUE_ERROR_BOUND` included, holds.",
            ],
        ],
    );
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
    let chosen = &plan.chosen;
    let chosen_m_bound: Vec<Vec<f64>> = chosen[0].bounds.chunks(dof).map(|r| r.to_vec()).collect();
    let (mb, hb, tb) = (
        f64_matrix(&chosen_m_bound),
        f64_array(&chosen[1].bounds),
        f64_array(&chosen[2].bounds),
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
    quote! {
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
        #[allow(clippy::approx_constant)] // ranges such as ±π/4 and ±2π, as numbers
        pub const BOX_POSITION: [[f64; 2]; #dof_l] = #bp;
        /// Joint velocity range of the box.
        #[allow(clippy::approx_constant)] // ranges such as ±π/4 and ±2π, as numbers
        pub const BOX_VELOCITY: [[f64; 2]; #dof_l] = #bv;
        /// Joint acceleration range of the box.
        #[allow(clippy::approx_constant)] // ranges such as ±π/4 and ±2π, as numbers
        pub const BOX_ACCELERATION: [[f64; 2]; #dof_l] = #ba;
        /// Guaranteed bound on `|M_ij − M_s,ij|` over the box (exact arithmetic; evaluating in
        /// f64 adds rounding of order 1e-16 relative): it holds where `in_box_q(q)`.
        pub const MASS_MATRIX_ERROR_BOUND: [[f64; #dof_l]; #dof_l] = #mb;
        /// Guaranteed bound on `|H_i − H_s,i|` over the box: it holds where `in_box_q_qd(q, qd)`.
        pub const H_VECTOR_ERROR_BOUND: [f64; #dof_l] = #hb;
        /// Guaranteed bound on `|Γ_i − Γ_s,i|` over the box, accelerations included: it holds
        /// where `in_box(q, qd, qdd)`.
        pub const TORQUE_ERROR_BOUND: [f64; #dof_l] = #tb;
        #box_tests
    }
}

/// Operations of the top-level functions in the forms chosen.
fn top_ops(plan: &ModulePlan) -> OpReport {
    OpReport {
        mass_matrix: plan.chosen[0].ops,
        h_vector: plan.chosen[1].ops,
        torque: plan.chosen[2].ops,
        mass_matrix_and_h_vector: plan.fused.ops,
    }
}

/// Operations of a recursive set's four functions.
fn set_ops(set: &super::recursive_set::RecursiveSet) -> OpReport {
    OpReport {
        mass_matrix: set.mass_matrix.ops,
        h_vector: set.h_vector.ops,
        torque: set.torque.ops,
        mass_matrix_and_h_vector: set.mass_matrix_and_h_vector.ops,
    }
}

/// What the module's emission returns: its files, and what the plan and the rendering
/// counted.
fn emitted(
    plan: &ModulePlan,
    files: assemble::Files,
    full_ops: Option<OpReport>,
    top: TopFunctions,
) -> Emitted {
    let (chosen, harmonic, exact) = (&plan.chosen, &plan.harmonic, &plan.exact);
    let g = &plan.gravity;
    let mut harmonic_fused = harmonic[0].ops;
    harmonic_fused += harmonic[1].ops;
    Emitted {
        code: files.single.clone(),
        files,
        simplified_ops: top_ops(plan),
        forms: plan.forms(),
        exact_ops: set_ops(exact),
        bounds: std::array::from_fn(|k| chosen[k].bounds.clone()),
        harmonic_bounds: std::array::from_fn(|k| harmonic[k].bounds.clone()),
        harmonic_ops: OpReport {
            mass_matrix: harmonic[0].ops,
            h_vector: harmonic[1].ops,
            torque: harmonic[2].ops,
            mass_matrix_and_h_vector: harmonic_fused,
        },
        full_ops,
        f32_forms: plan
            .f32
            .as_ref()
            .map_or([super::FunctionForm::Harmonic; 3], |f| f.forms()),
        f32_ops: plan.f32.as_ref().map(|f| f.ops()),
        top_graphs: std::array::from_fn(|k| chosen[k].graph.clone()),
        exact_graphs: [
            exact.mass_matrix.graph.clone(),
            exact.h_vector.graph.clone(),
            exact.torque.graph.clone(),
        ],
        budget: plan.budget().to_vec(),
        derivatives: plan.derivatives.clone(),
        derivative_graphs: [&plan.reduced, exact].map(|s| {
            [
                s.torque_derivatives.graph.clone(),
                s.gravity_derivative.graph.clone(),
            ]
        }),
        gravity_graph: if g.recursive {
            plan.reduced.gravity.graph.clone()
        } else {
            None
        },
        gravity_bound: g.bound.clone(),
        gravity_ops: if g.recursive {
            plan.reduced.gravity.ops
        } else {
            g.harmonic.1
        },
        jacobian_ops: top.jacobian_ops,
        regressor_ops: top.regressor_ops,
    }
}
