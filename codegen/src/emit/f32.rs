//! `mod f32`: the simplified model in single precision, with bounds that add the rounding
//! of `f32` evaluation.

use quote::quote;

use super::assemble::Module;
use super::derivatives;
use super::functions::magnitude;
use super::harmonic_fns::Variant;
use super::ir::Float;
use super::literals::{f64_array, f64_matrix};
use super::plan::F32Plan;
use super::submodules::Shared;
use super::wrench;
use crate::harmonic::HarmonicForm;
use crate::params::BaseModel;
use crate::robot::StateBox;
use crate::symbolic::Mono;

/// Single-precision rounding allowance of each component: `γ(n)·Σ|term|` with `n` the
/// longest chain of roundings (trigonometric recurrences, the sum, the factor products).
pub(super) fn f32_allowance(base: &BaseModel, bx: &StateBox, forms: &[HarmonicForm]) -> Vec<f64> {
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

/// `mod f32`: the simplified model in single precision in the forms `plan` chose, with
/// the top level's `gravity` form (`recursive_g`, of bound `g_bound`).
pub(super) fn f32_module(
    sh: &Shared,
    plan: &F32Plan,
    recursive_g: bool,
    g_bound: &[f64],
) -> Module {
    let (robot, base, s, state_box, options) = (sh.robot, sh.base, sh.s, sh.state_box, sh.options);
    let (dof, fr, simplified) = (sh.dof, &sh.fr, sh.simplified);
    let c_bound = &sh.c_bound;
    let (g_s, c_s, with_c) = (&sh.g_s, &sh.c_s, sh.with_c);
    let christoffel =
        |v: &Variant, g: &[HarmonicForm], c: &[HarmonicForm], float, docs: [&str; 2]| {
            sh.christoffel(v, g, c, float, docs)
        };
    let fd = |float, runtime| sh.forward_dynamics(float, runtime);
    let (chosen32, fused32, reduced32) = (&plan.chosen, &plan.fused, &plan.reduced);
    {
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
        let (td, gd) = (&reduced32.torque_derivatives, &reduced32.gravity_derivative);
        let derivative_bounds = derivatives::bound_items(td, gd, dof, " (f32 evaluation)");
        let (td_code, gd_code) = (&td.code, &gd.code);
        let fdd32 = derivatives::forward_dynamics_derivatives_fn(
            dof,
            Float::F32,
            fr.is_modelled(),
            "`(∂q̈_s/∂q, ∂q̈_s/∂q̇, M_s⁻¹)` of this module's forward dynamics, in single precision: `q̈` and `M_s⁻¹` from the LDLᵀ factorisation of `M_s`, then `∂q̈/∂x = −M_s⁻¹ ∂Γ_s/∂x` at that `q̈` (`Γ` held fixed), from `torque_derivatives`. Like `forward_dynamics`, it states no bound. Entry `[i][j]` is the derivative of `q̈_i` with respect to input `j`. `None` where `forward_dynamics` is `None`.",
        );
        let fns = quote!(#c0 #c1 #c2 #c3 #f32_friction #jacobian32 #solver32 #wrench32
            #derivative_bounds #td_code #gd_code #fdd32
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
        let box32 = super::f32_box::items(
            state_box,
            &m32,
            &h32,
            &t32,
            &g32,
            with_c.then_some(&c32[..]),
            fr.is_modelled().then_some(&fr32[..]),
        );
        let (mb, hb, tb) = (f64_matrix(&m32), f64_array(&h32), f64_array(&t32));
        Module {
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
                #box32
            },
        }
    }
}
