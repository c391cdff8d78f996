//! The result of `dynsimp simplify`: term counts before → after, negligible parameters and
//! guaranteed error bounds, as a serialisable structure.

use serde::Serialize;

use super::layout::{rows_of, short, side_by_side, triangle};
use crate::params::BaseModel;
use crate::simplify::Simplified;

/// A count before and after the simplification.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Counts<T> {
    /// In the compressed (harmonic) form.
    pub before: T,
    /// In the simplified form.
    pub after: T,
}

/// Term counts of `M` and `H`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Terms {
    /// Per entry of `M`, lower triangle by rows.
    #[serde(rename = "M")]
    pub m: Counts<Vec<Vec<usize>>>,
    /// Per entry of `H`.
    #[serde(rename = "H")]
    pub h: Counts<Vec<usize>>,
    /// Totals over `M` and over `H`.
    pub totals: TermTotals,
}

/// Term totals of `M` and `H`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TermTotals {
    /// Total over `M` (lower triangle).
    #[serde(rename = "M")]
    pub m: Counts<usize>,
    /// Total over `H`.
    #[serde(rename = "H")]
    pub h: Counts<usize>,
}

/// One value for `M` and one for `H`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ByPart<M, H> {
    /// For `M`.
    #[serde(rename = "M")]
    pub m: M,
    /// For `H`.
    #[serde(rename = "H")]
    pub h: H,
}

/// Guaranteed error bounds over the box.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Bounds {
    /// On `|M_ij − M_s,ij|`, lower triangle by rows.
    #[serde(rename = "M")]
    pub m: Vec<Vec<f64>>,
    /// On `|H_i − H_s,i|`.
    #[serde(rename = "H")]
    pub h: Vec<f64>,
    /// On `|Γ_i − Γ_s,i|`, with the box's accelerations, friction included.
    pub tau: Vec<f64>,
}

/// Everything `dynsimp simplify` reports.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    /// Robot name.
    pub robot: String,
    /// Name of the box.
    #[serde(rename = "box")]
    pub box_name: String,
    /// `k_t` (a fraction: 0.01 is 1 %).
    pub kt: f64,
    /// `k_p` (a fraction).
    pub kp: f64,
    /// The map `g` (`max`, `sum` or `rms`).
    pub g: String,
    /// Term counts before → after.
    pub terms: Terms,
    /// Negligible parameters of `M` and of `H` (names).
    pub negligible_parameters: ByPart<Vec<String>, Vec<String>>,
    /// Guaranteed error bounds over the box.
    pub error_bounds: Bounds,
}

/// The summary of `s`, the simplified model of the robot named `robot`.
pub fn summary(robot: &str, base: &BaseModel, s: &Simplified) -> Summary {
    let n = s.dof;
    let m_before: Vec<usize> = s.m.iter().map(|c| c.compressed.len()).collect();
    let m_after: Vec<usize> = s.m.iter().map(|c| c.simplified.len()).collect();
    let h_before: Vec<usize> = s.h.iter().map(|c| c.compressed.len()).collect();
    let h_after: Vec<usize> = s.h.iter().map(|c| c.simplified.len()).collect();
    let names = |ids: &[u16]| {
        ids.iter()
            .map(|&id| base.param_name(id))
            .collect::<Vec<_>>()
    };
    let m_bounds: Vec<f64> = s.m.iter().map(|c| c.error_bound()).collect();
    Summary {
        robot: robot.to_string(),
        box_name: s.box_name.clone(),
        kt: s.thresholds.kt,
        kp: s.thresholds.kp,
        g: s.thresholds.g.to_string(),
        terms: Terms {
            totals: TermTotals {
                m: Counts {
                    before: m_before.iter().sum(),
                    after: m_after.iter().sum(),
                },
                h: Counts {
                    before: h_before.iter().sum(),
                    after: h_after.iter().sum(),
                },
            },
            m: Counts {
                before: rows_of(&m_before, n),
                after: rows_of(&m_after, n),
            },
            h: Counts {
                before: h_before,
                after: h_after,
            },
        },
        negligible_parameters: ByPart {
            m: names(&s.negligible_m),
            h: names(&s.negligible_h),
        },
        error_bounds: Bounds {
            m: rows_of(&m_bounds, n),
            h: s.h.iter().map(|c| c.error_bound()).collect(),
            tau: s.tau_bounds.clone(),
        },
    }
}

fn strings<T: ToString>(rows: &[Vec<T>]) -> Vec<Vec<String>> {
    rows.iter()
        .map(|r| r.iter().map(|x| x.to_string()).collect())
        .collect()
}

fn column<T: ToString>(v: &[T]) -> Vec<Vec<String>> {
    v.iter().map(|x| vec![x.to_string()]).collect()
}

impl Summary {
    /// The text `dynsimp simplify` prints: the paper's matrices and the bounds.
    pub fn text(&self) -> String {
        let mut out = Vec::new();
        out.push(format!(
            "{}: box {}, k_t = {} %, k_p = {} %, g = {}",
            self.robot,
            self.box_name,
            self.kt * 100.0,
            self.kp * 100.0,
            self.g
        ));
        out.push(String::new());
        let t = &self.terms;
        out.push(format!(
            "Terms of M (before => after): {} => {}",
            t.totals.m.before, t.totals.m.after
        ));
        out.extend(side_by_side(
            &triangle(&strings(&t.m.before)),
            &triangle(&strings(&t.m.after)),
            "=>",
        ));
        out.push(String::new());
        out.push(format!(
            "Terms of H (before => after): {} => {}",
            t.totals.h.before, t.totals.h.after
        ));
        out.extend(side_by_side(
            &triangle(&column(&t.h.before)),
            &triangle(&column(&t.h.after)),
            "=>",
        ));
        out.push(String::new());
        let list = |v: &[String]| {
            if v.is_empty() {
                "none".to_string()
            } else {
                v.join(", ")
            }
        };
        out.push(format!(
            "Negligible parameters of M: {}",
            list(&self.negligible_parameters.m)
        ));
        out.push(format!(
            "Negligible parameters of H: {}",
            list(&self.negligible_parameters.h)
        ));
        out.push(String::new());
        out.push("Guaranteed bound on |M_ij - M_s,ij| over the box:".to_string());
        let shorts = |rows: &[Vec<f64>]| -> Vec<Vec<String>> {
            rows.iter()
                .map(|r| r.iter().map(|&x| short(x)).collect())
                .collect()
        };
        out.extend(triangle(&shorts(&self.error_bounds.m)));
        out.push(String::new());
        let line = |v: &[f64]| v.iter().map(|&x| short(x)).collect::<Vec<_>>().join("  ");
        out.push(format!(
            "Bound on |H_i - H_s,i|:   {}",
            line(&self.error_bounds.h)
        ));
        out.push(format!(
            "Bound on |tau_i - tau_s,i|: {}",
            line(&self.error_bounds.tau)
        ));
        out.push(String::new());
        out.join("\n")
    }
}
