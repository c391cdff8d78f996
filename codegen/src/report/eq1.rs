//! The rest of Eq. (1) along the validation trajectory, as the top level computes it:
//! gravity, forward dynamics with its bound, and the external-wrench estimate of a motion
//! without contact (the true wrench is zero, so the estimate is all error).
//!
//! `M_s`, `H_s`, `Γ_s` are the top level's values along the trajectory (their graphs where
//! they took the recursive form); the exact ones are the full model's. Forward dynamics and
//! the wrench estimate are computed here in f64 the way the emitted functions compute them
//! (LDLᵀ solves; the same bound formulas), since they combine those values only.

use serde::Serialize;

use crate::emit::{Emitted, ToolJacobian};
use crate::harmonic::HarmonicForm;
use crate::params::BaseModel;
use crate::robot::Robot;
use crate::simplify::Simplified;
use crate::trajectory::Trajectory;
use crate::triangle::packed_index;
use crate::validate::{eval_forms, Evaluation};

/// Largest errors and bounds along the trajectory, per joint (wrench: per component).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Eq1Validation {
    /// Number of samples.
    pub samples: usize,
    /// `recursive` or `harmonic`.
    pub gravity_form: &'static str,
    /// Operations (mul + add) of the emitted `gravity`.
    pub gravity_ops: usize,
    /// `max_t |G_i − G_s,i|` (N·m or N).
    pub gravity_max_error: Vec<f64>,
    /// The guaranteed bound on `|G_i − G_s,i|` the emitted `gravity` states.
    pub gravity_bound: Vec<f64>,
    /// `max_t |q̈(t) − q̈_s(t)|` under the exact model's torques, and the largest bound
    /// `forward_dynamics_with_bound` states along the way.
    pub forward_max_error: Vec<f64>,
    /// The largest finite bound on `|q̈ − q̈_s|`.
    pub forward_max_bound: Vec<f64>,
    /// Samples where that bound is finite.
    pub forward_proven: usize,
    /// The wrench estimated from the exact model's torques (no contact: all error), and the
    /// largest bound `external_wrench` states, at the samples solved without damping.
    pub wrench_max_error: Vec<f64>,
    /// The largest bound, per component (N, N·m).
    pub wrench_max_bound: Vec<f64>,
    /// Samples solved without damping.
    pub wrench_regular: usize,
    /// Operations (mul + add) of the emitted `jacobian`.
    pub jacobian_ops: usize,
}

/// `L` with `a = L Lᵀ` (Cholesky), or `None` when a pivot `L_jj²` (the LDLᵀ pivot) is not
/// above `min_pivot` (NaN included).
pub(crate) fn cholesky(a: &[Vec<f64>], min_pivot: f64) -> Option<Vec<Vec<f64>>> {
    let n = a.len();
    let mut l = vec![vec![0.0; n]; n];
    for j in 0..n {
        let d = a[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        if d.is_nan() || d <= min_pivot {
            return None;
        }
        l[j][j] = d.sqrt();
        for i in j + 1..n {
            let s = a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            l[i][j] = s / l[j][j];
        }
    }
    Some(l)
}

/// `L Lᵀ x = b`.
pub(crate) fn solve_factored(l: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut y = vec![0.0; n];
    for i in 0..n {
        y[i] = (b[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        x[i] = (y[i] - (i + 1..n).map(|k| l[k][i] * x[k]).sum::<f64>()) / l[i][i];
    }
    x
}

/// `a x = b` for a symmetric positive definite `a`; `None` if it is not.
pub fn solve_spd(a: &[Vec<f64>], b: &[f64]) -> Option<Vec<f64>> {
    cholesky(a, 0.0).map(|l| solve_factored(&l, b))
}

/// The inverse of a factored matrix, column by column (symmetric, so also row by row).
pub(crate) fn inverse_factored(l: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = l.len();
    (0..n)
        .map(|c| {
            let e: Vec<f64> = (0..n).map(|i| f64::from(u8::from(i == c))).collect();
            solve_factored(l, &e)
        })
        .collect()
}

/// The bound of `forward_dynamics_with_bound` at one state (`m_bound` row-major).
fn forward_bound(x: &[Vec<f64>], qdd_s: &[f64], m_bound: &[f64], rhs_bound: &[f64]) -> Vec<f64> {
    let n = qdd_s.len();
    let e: Vec<f64> = (0..n)
        .map(|j| {
            rhs_bound[j]
                + (0..n)
                    .map(|k| m_bound[j * n + k] * qdd_s[k].abs())
                    .sum::<f64>()
        })
        .collect();
    let u: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|j| x[i][j].abs() * e[j]).sum())
        .collect();
    let g: Vec<f64> = (0..n)
        .map(|i| {
            (0..n)
                .map(|k| x[i][k].abs() * (0..n).map(|j| m_bound[k * n + j]).sum::<f64>())
                .sum()
        })
        .collect();
    let g_max = g.iter().copied().fold(0.0, f64::max);
    if g_max >= 1.0 {
        return vec![f64::INFINITY; n];
    }
    let d_max = u.iter().copied().fold(0.0, f64::max) / (1.0 - g_max);
    (0..n).map(|i| u[i] + g[i] * d_max).collect()
}

/// The estimator's map `P` (6 × n, `F = P r`) at a Jacobian, as `external_wrench` builds it
/// without damping: `A⁻¹ J` with `A = J Jᵀ` from six axes up, `J A⁻¹` with `A = Jᵀ J` below;
/// `None` where a pivot of `A` is below 1e-12 of its trace (`WRENCH_MIN_PIVOT`: it would damp).
fn wrench_map(j: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = j.first().map_or(0, Vec::len);
    let by_rows = n >= 6;
    let k = n.min(6);
    // entry (r, s) of A: rows r, s of J (six axes up) or its columns r, s (below)
    let entry = |r: usize, s: usize| -> f64 {
        if by_rows {
            (0..n).map(|c| j[r][c] * j[s][c]).sum()
        } else {
            (0..6).map(|m| j[m][r] * j[m][s]).sum()
        }
    };
    let a: Vec<Vec<f64>> = (0..k)
        .map(|r| (0..k).map(|s| entry(r, s)).collect())
        .collect();
    let trace: f64 = (0..k).map(|i| a[i][i]).sum();
    let inv = inverse_factored(&cholesky(&a, 1e-12 * trace)?);
    Some(
        (0..6)
            .map(|r| {
                (0..n)
                    .map(|c| {
                        if by_rows {
                            (0..6).map(|m| inv[r][m] * j[m][c]).sum()
                        } else {
                            (0..k).map(|m| j[r][m] * inv[m][c]).sum()
                        }
                    })
                    .collect()
            })
            .collect(),
    )
}

fn max_into(acc: &mut [f64], values: impl Iterator<Item = f64>) {
    for (a, v) in acc.iter_mut().zip(values) {
        *a = a.max(v);
    }
}

/// Gravity, forward dynamics and the wrench estimate of the top level along `traj`; `top`
/// is [`crate::report::forms::top_level_evaluation`]'s.
pub fn validate_eq1(
    robot: &Robot,
    base: &BaseModel,
    s: &Simplified,
    emitted: &Emitted,
    top: &Evaluation,
    traj: &Trajectory,
) -> Eq1Validation {
    let n = s.dof;
    let samples = traj.len();
    // G: exact (all terms) and the top level's
    let exact_g: Vec<&HarmonicForm> = s.gravity.iter().map(|c| &c.compressed).collect();
    let exact_g = eval_forms(base, &exact_g, traj);
    let top_g: Vec<Vec<f64>> = match &emitted.gravity_graph {
        Some(g) => {
            let values: Vec<Vec<f64>> =
                (0..samples).map(|t| g.eval(&traj.q[t], &[], &[])).collect();
            (0..n)
                .map(|i| values.iter().map(|v| v[i]).collect())
                .collect()
        }
        None => {
            let forms: Vec<&HarmonicForm> = s.gravity.iter().map(|c| &c.simplified).collect();
            eval_forms(base, &forms, traj)
        }
    };
    let mut gravity_max_error = vec![0.0; n];
    for i in 0..n {
        gravity_max_error[i] = (0..samples)
            .map(|t| (exact_g[i][t] - top_g[i][t]).abs())
            .fold(0.0, f64::max);
    }

    let [m_bound, h_bound, tau_bound] = &emitted.bounds;
    let friction_bound: Vec<f64> = (0..n)
        .map(|i| s.friction.get(i).map_or(0.0, |f| f.error.norm()))
        .collect();
    let rhs_bound: Vec<f64> = (0..n).map(|i| h_bound[i] + friction_bound[i]).collect();
    let mut forward_max_error = vec![0.0; n];
    let mut forward_max_bound = vec![0.0; n];
    let mut forward_proven = 0;
    let mut wrench_max_error = vec![0.0; 6];
    let mut wrench_max_bound = vec![0.0; 6];
    let mut wrench_regular = 0;
    let jacobian = ToolJacobian::new(robot);
    for t in 0..samples {
        let matrix = |series: &dyn Fn(usize) -> f64| -> Vec<Vec<f64>> {
            (0..n)
                .map(|i| (0..n).map(|j| series(packed_index(i, j))).collect())
                .collect()
        };
        let m_s = matrix(&|k| top.m[k].simplified[t]);
        let friction = base.friction_torque(&traj.qd[t]);
        // the exact model's torque at the trajectory's acceleration: its forward dynamics
        // is that acceleration
        let rhs: Vec<f64> = (0..n)
            .map(|i| top.tau[i].full[t] - top.h[i].simplified[t] - friction[i])
            .collect();
        if let Some(l) = cholesky(&m_s, 0.0) {
            let (qdd_s, x) = (solve_factored(&l, &rhs), inverse_factored(&l));
            max_into(
                &mut forward_max_error,
                (0..n).map(|i| (traj.qdd[t][i] - qdd_s[i]).abs()),
            );
            let bound = forward_bound(&x, &qdd_s, m_bound, &rhs_bound);
            if bound.iter().all(|b| b.is_finite()) {
                forward_proven += 1;
                max_into(&mut forward_max_bound, bound.into_iter());
            }
        }
        // no contact: the residual is the simplification's torque error alone
        let jac = jacobian.at(&traj.q[t], false);
        if let Some(p) = wrench_map(&jac) {
            wrench_regular += 1;
            let r: Vec<f64> = (0..n)
                .map(|i| top.tau[i].full[t] - top.tau[i].simplified[t])
                .collect();
            max_into(
                &mut wrench_max_error,
                (0..6).map(|k| (0..n).map(|c| p[k][c] * r[c]).sum::<f64>().abs()),
            );
            max_into(
                &mut wrench_max_bound,
                (0..6).map(|k| (0..n).map(|c| p[k][c].abs() * tau_bound[c]).sum::<f64>()),
            );
        }
    }
    Eq1Validation {
        samples,
        gravity_form: if emitted.gravity_graph.is_some() {
            "recursive"
        } else {
            "harmonic"
        },
        gravity_ops: emitted.gravity_ops.total(),
        gravity_max_error,
        gravity_bound: emitted.gravity_bound.clone(),
        forward_max_error,
        forward_max_bound,
        forward_proven,
        wrench_max_error,
        wrench_max_bound,
        wrench_regular,
        jacobian_ops: emitted.jacobian_ops.total(),
    }
}

fn cells(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.3e}"))
        .collect::<Vec<_>>()
        .join(" | ")
}

/// The report's section on the rest of Eq. (1).
pub fn section(v: &Eq1Validation) -> String {
    let n = v.gravity_max_error.len();
    let head: Vec<String> = (1..=n).map(|i| format!("{i}")).collect();
    let mut md = String::from("## The rest of Eq. (1): gravity, forward dynamics, the wrench\n\n");
    md.push_str(&format!(
        "What the top level computes along the same {} samples. `gravity` takes the {} form \
         ({} operations); `jacobian` has {} operations and is exact.\n\n",
        v.samples, v.gravity_form, v.gravity_ops, v.jacobian_ops
    ));
    md.push_str(&format!(
        "| joint | {} |\n|---|{}\n",
        head.join(" | "),
        "---:|".repeat(n)
    ));
    md.push_str(&format!(
        "| gravity: largest error (N·m) | {} |\n",
        cells(&v.gravity_max_error)
    ));
    md.push_str(&format!(
        "| gravity: guaranteed bound | {} |\n",
        cells(&v.gravity_bound)
    ));
    md.push_str(&format!(
        "| forward dynamics: largest error (rad/s²) | {} |\n",
        cells(&v.forward_max_error)
    ));
    md.push_str(&format!(
        "| forward dynamics: largest stated bound | {} |\n\n",
        cells(&v.forward_max_bound)
    ));
    md.push_str(&format!(
        "Forward dynamics is solved under the exact model's torques, so the exact answer is the \
         trajectory's own acceleration; `forward_dynamics_with_bound`'s bound was finite at {} of \
         {} samples.\n\n",
        v.forward_proven, v.samples
    ));
    md.push_str(
        "| wrench component | Fx | Fy | Fz | Mx | My | Mz |\n|---|---:|---:|---:|---:|---:|---:|\n",
    );
    md.push_str(&format!(
        "| `external_wrench` without contact: largest estimate (N, N·m) | {} |\n",
        cells(&v.wrench_max_error)
    ));
    md.push_str(&format!(
        "| its largest stated bound | {} |\n\n",
        cells(&v.wrench_max_bound)
    ));
    md.push_str(&format!(
        "The motion touches nothing, so every newton of the estimate is the simplification's \
         error, measured from the exact model's torques at {} samples solved without damping \
         (of {}).\n\n",
        v.wrench_regular, v.samples
    ));
    md
}
