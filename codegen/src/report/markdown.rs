//! `report.md`: what a user reads before putting a simplified model into a controller. Term
//! counts before → after, the negligible parameters (Table V), the RMS errors along a
//! trajectory in the paper's layout, the largest errors next to the guaranteed bounds, the
//! `k_t, k_p` trade-off with its Pareto front, links to the plots and the formulas.
//!
//! The markdown is rendered from a [`Report`], which is also written as `report.json`: every
//! number in both comes from [`crate::report::summary`] and [`crate::validate`], none is
//! computed here.

use serde::Serialize;

use super::forms::FormValidation;

use super::layout::{rows_of, short, side_by_side, triangle};
use super::summary::Summary;
use crate::validate::{ComponentErrors, Sweep, Validation};

/// Where the trajectory came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrajectoryInfo {
    /// One line for a person: the CSV file, or how the motion was synthesized.
    pub description: String,
    /// The CSV file, if read from one.
    pub file: Option<String>,
    /// The box a synthesized motion stays in.
    #[serde(rename = "box")]
    pub box_label: Option<String>,
    /// Number of samples.
    pub samples: usize,
    /// Duration (s).
    pub duration: f64,
    /// Mean sampling period (s).
    pub sample_period: f64,
}

/// A plot written beside the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlotLink {
    /// Plot title.
    pub title: String,
    /// File name relative to the report.
    pub file: String,
}

/// The paper's Section IV results for the KR500 at `k_t = 3 %, k_p = 1 %` (on its own
/// friction-stir-welding trajectory and its own, unpublished, inertial parameters).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperFigures {
    /// `k_t` (a fraction).
    pub kt: f64,
    /// `k_p` (a fraction).
    pub kp: f64,
    /// Terms of `M_s` per entry, lower triangle by rows.
    pub terms_m_after: Vec<Vec<usize>>,
    /// Terms of `H_s` per entry.
    pub terms_h_after: Vec<usize>,
    /// Total terms of `M_s`.
    pub terms_m_total: usize,
    /// Total terms of `H_s`.
    pub terms_h_total: usize,
    /// `e_RMS` (%) of every `M_ij`, lower triangle by rows.
    pub rms_m: Vec<Vec<f64>>,
    /// `e_RMS` (%) of every `H_i`.
    pub rms_h: Vec<f64>,
    /// `e_RMS` (%) of every `Γ_i`.
    pub rms_tau: Vec<f64>,
    /// Global `e_RMS(M)` (%).
    pub global_m: f64,
    /// Global `e_RMS(H)` (%).
    pub global_h: f64,
    /// Global `e_RMS(Γ)` (%).
    pub global_tau: f64,
}

/// The paper's figures when `robot` (its name and number of joints) is the 6-axis KR500 it
/// studies.
pub fn paper_figures(robot: &str, dof: usize) -> Option<PaperFigures> {
    if !robot.starts_with("kuka_kr500_2mt") || dof != 6 {
        return None;
    }
    let m: Vec<Vec<usize>> = vec![
        vec![14],
        vec![12, 26],
        vec![61, 39, 24],
        vec![27, 37, 19, 8],
        vec![52, 32, 14, 3, 3],
        vec![40, 26, 10, 3, 1, 1],
    ];
    let h = vec![147, 46, 66, 153, 116, 170];
    Some(PaperFigures {
        kt: 0.03,
        kp: 0.01,
        terms_m_total: m.iter().flatten().sum(),
        terms_h_total: h.iter().sum(),
        terms_m_after: m,
        terms_h_after: h,
        rms_m: vec![
            vec![1.08],
            vec![4.46, 0.77],
            vec![3.07, 2.48, 0.83],
            vec![9.68, 1.57, 0.55, 0.38],
            vec![0.91, 1.60, 1.56, 1.29, 0.0],
            vec![3.64, 0.0, 0.0, 0.0, 0.0, 0.0],
        ],
        rms_h: vec![5.89, 4.41, 4.11, 8.38, 4.99, 2.83],
        rms_tau: vec![1.07, 3.44, 4.07, 7.5, 5.6, 2.77],
        global_m: 0.95,
        global_h: 4.41,
        global_tau: 2.61,
    })
}

/// Everything in `report.md` (and `report.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// Robot name.
    pub robot: String,
    /// What one term of `H` holds (`paper` or `velocity`).
    pub split: String,
    /// The command that reproduces the report, if known.
    pub command: Option<String>,
    /// Term counts, negligible parameters and bounds (`dynsimp simplify`'s result).
    pub summary: Summary,
    /// Where the trajectory came from.
    pub trajectory: TrajectoryInfo,
    /// The simplified model's errors along the trajectory, in harmonic form.
    pub validation: Validation,
    /// The `k_t, k_p` sweep, if run.
    pub sweep: Option<Sweep>,
    /// The plots written beside the report.
    pub plots: Vec<PlotLink>,
    /// The paper's figures, when the robot is the KR500 it studies.
    pub paper: Option<PaperFigures>,
    /// Every emitted form validated along the same trajectory, the top level first (empty:
    /// only the harmonic form's `validation`).
    pub forms: Vec<FormValidation>,
    /// Gravity, forward dynamics and the wrench estimate of the top level along the same
    /// trajectory.
    pub eq1: Option<super::eq1::Eq1Validation>,
    /// The top level's `torque` at a series of error budgets, validated along the same
    /// trajectory (the top level's trade-off), if run.
    pub budget_sweep: Option<super::budget_sweep::BudgetSweep>,
}

/// A percentage as the paper prints it: two decimals, `0` for an exact zero.
pub fn percent(x: f64) -> String {
    if x == 0.0 {
        "0".to_string()
    } else if !x.is_finite() {
        "∞".to_string()
    } else if x < 0.005 {
        // below the paper's resolution (and often just rounding)
        "0.00".to_string()
    } else {
        format!("{x:.2}")
    }
}

fn code_block(lines: &[String]) -> String {
    let mut s = String::from("```text\n");
    for l in lines {
        s.push_str(l.trim_end());
        s.push('\n');
    }
    s.push_str("```\n");
    s
}

fn strings<T: ToString>(rows: &[Vec<T>]) -> Vec<Vec<String>> {
    rows.iter()
        .map(|r| r.iter().map(ToString::to_string).collect())
        .collect()
}

fn column(v: &[String]) -> Vec<Vec<String>> {
    v.iter().map(|x| vec![x.clone()]).collect()
}

/// Blocks side by side, each with a heading line above it.
fn beside(blocks: &[(&str, Vec<String>)], gap: usize) -> Vec<String> {
    let height = blocks.iter().map(|(_, b)| b.len()).max().unwrap_or(0);
    let widths: Vec<usize> = blocks
        .iter()
        .map(|(h, b)| {
            b.iter()
                .map(|s| s.chars().count())
                .chain([h.chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let pad = |s: &str, w: usize| format!("{s}{}", " ".repeat(w.saturating_sub(s.chars().count())));
    let mut out = Vec::new();
    let sep = " ".repeat(gap);
    out.push(
        blocks
            .iter()
            .zip(&widths)
            .map(|((h, _), &w)| pad(h, w))
            .collect::<Vec<_>>()
            .join(&sep),
    );
    for i in 0..height {
        out.push(
            blocks
                .iter()
                .zip(&widths)
                .map(|((_, b), &w)| pad(b.get(i).map_or("", String::as_str), w))
                .collect::<Vec<_>>()
                .join(&sep),
        );
    }
    out
}

fn list(v: &[String]) -> String {
    if v.is_empty() {
        "none".to_string()
    } else {
        v.join(", ")
    }
}

fn ratio(c: &ComponentErrors) -> String {
    if c.bound > 0.0 {
        format!("{:.3}", c.max_error / c.bound)
    } else if c.max_error == 0.0 {
        "—".to_string()
    } else {
        "∞".to_string()
    }
}

fn holds(c: &ComponentErrors) -> &'static str {
    match c.within_bound {
        None => "n/a",
        Some(true) => "yes",
        Some(false) => "**NO**",
    }
}

impl Report {
    /// The markdown text.
    pub fn markdown(&self) -> String {
        let s = &self.summary;
        let v = &self.validation;
        let n = v.h.len();
        let mut md = String::new();
        md.push_str(&format!(
            "# Validation of the simplified model of `{}`\n\n",
            self.robot
        ));
        md.push_str(&format!(
            "Simplified over the box `{}` with **k_t = {} %**, **k_p = {} %** (g = {}, \
             split = {}), then compared with the full model along a trajectory: {}.\n\n",
            s.box_name,
            pct(s.kt),
            pct(s.kp),
            s.g,
            self.split,
            self.trajectory.description
        ));
        if let Some(c) = &self.command {
            md.push_str(&format!("Reproduce with `{c}`.\n\n"));
        }
        md.push_str(&self.glance());
        md.push_str(&forms_section(&self.forms));
        md.push_str(&self.trajectory_section());
        md.push_str(&self.plots_section());
        md.push_str(&self.terms_section());
        md.push_str(&self.negligible_section());
        md.push_str(&self.rms_section(n));
        md.push_str(&self.bounds_section(n));
        if let Some(e) = &self.eq1 {
            md.push_str(&super::eq1::section(e));
        }
        if let Some(b) = &self.budget_sweep {
            md.push_str(&budget_section(b, &self.plots));
        }
        if let Some(sw) = &self.sweep {
            md.push_str(&tradeoff_section(sw, s.kt, s.kp, &self.plots));
        }
        md.push_str(FORMULAS);
        md
    }

    fn glance(&self) -> String {
        let s = &self.summary;
        let v = &self.validation;
        let t = &s.terms.totals;
        let mut md = String::from("## At a glance\n\n");
        if let Some(top) = self.forms.first() {
            md.push_str(&top_level_glance(top));
        }
        let paper = self.paper.as_ref();
        let same = paper.is_some_and(|p| p.kt == s.kt && p.kp == s.kp);
        if let Some(p) = paper {
            md.push_str(&format!(
                "| | this model | paper (k_t = {} %, k_p = {} %){} |\n| --- | ---: | ---: |\n",
                pct(p.kt),
                pct(p.kp),
                if same { "" } else { ", other thresholds" }
            ));
        } else {
            md.push_str("| | this model |\n| --- | ---: |\n");
        }
        let row = |label: &str, ours: String, theirs: Option<String>| match (paper, theirs) {
            (Some(_), Some(x)) => format!("| {label} | {ours} | {x} |\n"),
            (Some(_), None) => format!("| {label} | {ours} | |\n"),
            _ => format!("| {label} | {ours} |\n"),
        };
        md.push_str(&row(
            "terms of M, before → after",
            format!("{} → {}", t.m.before, t.m.after),
            paper.map(|p| format!("{} → {}", t.m.before, p.terms_m_total)),
        ));
        md.push_str(&row(
            "terms of H, before → after",
            format!("{} → {}", t.h.before, t.h.after),
            paper.map(|p| format!("{} → {}", t.h.before, p.terms_h_total)),
        ));
        md.push_str(&row(
            "global e_RMS of M",
            format!("**{} %**", percent(v.global.m)),
            paper.map(|p| format!("{} %", percent(p.global_m))),
        ));
        md.push_str(&row(
            "global e_RMS of H",
            format!("**{} %**", percent(v.global.h)),
            paper.map(|p| format!("{} %", percent(p.global_h))),
        ));
        md.push_str(&row(
            "global e_RMS of Γ = M q̈ + H",
            format!("**{} %**", percent(v.global.tau)),
            paper.map(|p| format!("{} %", percent(p.global_tau))),
        ));
        let worst =
            v.m.iter()
                .chain(&v.h)
                .chain(&v.tau)
                .filter(|c| c.bound > 0.0)
                .map(|c| c.max_error / c.bound)
                .fold(0.0, f64::max);
        md.push_str(&row(
            "largest error seen / guaranteed bound",
            format!("{worst:.3}"),
            None,
        ));
        md.push('\n');
        if paper.is_some() {
            md.push_str(
                "The paper's numbers come from its own friction-stir-welding trajectory and its \
                 identified inertial parameters, neither of which is published; this model's \
                 inertial parameters are the robot file's, so the figures are comparable in \
                 size, not digit for digit. The term counts before simplification are exact \
                 (the paper's and this model's agree).\n\n",
            );
        }
        md
    }

    fn trajectory_section(&self) -> String {
        let tr = &self.trajectory;
        let inc = &self.validation.inside_box;
        let mut md = String::from("## Trajectory\n\n");
        md.push_str(&format!(
            "{}.\n\n{} samples over {} s (sampling period {} ms).\n\n",
            capitalise(&tr.description),
            tr.samples,
            short(tr.duration),
            short(tr.sample_period * 1000.0)
        ));
        let verdict = |what: &str, x: &Option<crate::trajectory::Violation>| match x {
            None => format!("- {what}: inside the box at every sample\n"),
            Some(w) => format!(
                "- {what}: **leaves the box** first at t = {} s, joint {}: {} outside [{}, {}]\n",
                short(w.t),
                w.joint,
                short(w.value),
                short(w.range[0]),
                short(w.range[1])
            ),
        };
        md.push_str(&format!(
            "Against the simplification box `{}`:\n\n",
            self.summary.box_name
        ));
        md.push_str(&verdict("positions", &inc.position));
        md.push_str(&verdict("velocities", &inc.velocity));
        md.push_str(&verdict("accelerations", &inc.acceleration));
        md.push_str(
            "\nThe guaranteed bounds hold where the trajectory is inside the box: for M the \
             positions must be, for H also the velocities, for Γ also the accelerations.\n\n",
        );
        md
    }

    fn plots_section(&self) -> String {
        if self.plots.is_empty() {
            return String::new();
        }
        let mut md = String::from(
            "## Full and simplified model along the trajectory\n\n\
             Blue: the full model; dashed red: the simplified one (the paper's Figs. 5–7).\n\n",
        );
        for p in self.plots.iter().filter(|p| !p.file.contains("tradeoff")) {
            md.push_str(&format!(
                "### {}\n\n![{}]({})\n\n",
                p.title, p.title, p.file
            ));
        }
        md
    }

    fn terms_section(&self) -> String {
        let t = &self.summary.terms;
        let mut md = String::from("## Terms before ⇒ after simplification\n\n");
        md.push_str(&format!(
            "M (lower triangle, M11 first): {} ⇒ {} terms.\n\n",
            t.totals.m.before, t.totals.m.after
        ));
        let mut blocks = vec![
            ("before", triangle(&strings(&t.m.before))),
            ("after", triangle(&strings(&t.m.after))),
        ];
        if let Some(p) = &self.paper {
            blocks.push(("paper, after", triangle(&strings(&p.terms_m_after))));
        }
        md.push_str(&code_block(&beside(&blocks, 6)));
        md.push_str(&format!(
            "\nH: {} ⇒ {} terms.\n\n",
            t.totals.h.before, t.totals.h.after
        ));
        let col = |v: &[usize]| {
            triangle(&column(
                &v.iter().map(ToString::to_string).collect::<Vec<_>>(),
            ))
        };
        let mut blocks = vec![("before", col(&t.h.before)), ("after", col(&t.h.after))];
        if let Some(p) = &self.paper {
            blocks.push(("paper, after", col(&p.terms_h_after)));
        }
        md.push_str(&code_block(&beside(&blocks, 6)));
        md.push('\n');
        md
    }

    fn negligible_section(&self) -> String {
        let s = &self.summary;
        let mut md = String::from(
            "## Negligible inertial parameters (Table V)\n\n\
             A parameter is negligible for M (or H) when no kept term of M (or H) contains it \
             any more.\n\n| k_t | k_p | M | H |\n| ---: | ---: | --- | --- |\n",
        );
        md.push_str(&format!(
            "| **{} %** | **{} %** | {} | {} |\n",
            pct(s.kt),
            pct(s.kp),
            list(&s.negligible_parameters.m),
            list(&s.negligible_parameters.h)
        ));
        if let Some(sw) = &self.sweep {
            for p in sw.points.iter().filter(|p| !(p.kt == s.kt && p.kp == s.kp)) {
                md.push_str(&format!(
                    "| {} % | {} % | {} | {} |\n",
                    pct(p.kt),
                    pct(p.kp),
                    list(&p.negligible_m),
                    list(&p.negligible_h)
                ));
            }
        }
        md.push('\n');
        md
    }

    fn rms_section(&self, n: usize) -> String {
        let v = &self.validation;
        let mut md = String::from("## RMS errors along the trajectory, e_RMS (%)\n\n");
        let m: Vec<String> = v.m.iter().map(|c| percent(c.rms_error_percent)).collect();
        let mut blocks = vec![("M, this model", triangle(&rows_of(&m, n)))];
        if let Some(p) = &self.paper {
            let pm: Vec<Vec<String>> = p
                .rms_m
                .iter()
                .map(|r| r.iter().map(|&x| percent(x)).collect())
                .collect();
            blocks.push(("M, paper", triangle(&pm)));
        }
        md.push_str(&code_block(&beside(&blocks, 6)));
        md.push('\n');
        let col = |cs: &[ComponentErrors]| -> Vec<String> {
            triangle(&column(
                &cs.iter()
                    .map(|c| percent(c.rms_error_percent))
                    .collect::<Vec<_>>(),
            ))
        };
        let pcol = |xs: &[f64]| -> Vec<String> {
            triangle(&column(&xs.iter().map(|&x| percent(x)).collect::<Vec<_>>()))
        };
        let mut blocks = vec![("H", col(&v.h))];
        if let Some(p) = &self.paper {
            blocks.push(("H, paper", pcol(&p.rms_h)));
        }
        blocks.push(("Γ", col(&v.tau)));
        if let Some(p) = &self.paper {
            blocks.push(("Γ, paper", pcol(&p.rms_tau)));
        }
        md.push_str(&code_block(&beside(&blocks, 6)));
        md.push_str(&format!(
            "\nGlobal: **M {} %, H {} %, Γ {} %**",
            percent(v.global.m),
            percent(v.global.h),
            percent(v.global.tau)
        ));
        if let Some(p) = &self.paper {
            md.push_str(&format!(
                " (paper: M {} %, H {} %, Γ {} %)",
                percent(p.global_m),
                percent(p.global_h),
                percent(p.global_tau)
            ));
        }
        md.push_str(".\n\n");
        md
    }

    fn bounds_section(&self, n: usize) -> String {
        let v = &self.validation;
        let mut md = String::from(
            "## Largest error on the trajectory next to the guaranteed bound\n\n\
             The bound is the interval enclosure of full − simplified over the whole \
             simplification box: it holds for every motion inside the box, so it is larger \
             than what one trajectory shows.\n\n",
        );
        let me: Vec<String> = v.m.iter().map(|c| short(c.max_error)).collect();
        let mb: Vec<String> = v.m.iter().map(|c| short(c.bound)).collect();
        md.push_str(&code_block(&side_by_side(
            &triangle(&rows_of(&me, n)),
            &triangle(&rows_of(&mb, n)),
            "≤",
        )));
        md.push_str(&format!(
            "\nLeft: max |M_ij − M_s,ij| along the trajectory; right: the guaranteed bound \
             (kg·m² for revolute joints). Bound holds along the trajectory: {}.\n\n",
            summarise_holds(&v.m)
        ));
        md.push_str(
            "| i | max \\|H_i − H_s,i\\| | bound | ratio | holds | max \\|Γ_i − Γ_s,i\\| | bound | \
             ratio | holds | max \\|Γ_i\\| |\n| ---: | ---: | ---: | ---: | :---: | ---: | ---: | ---: \
             | :---: | ---: |\n",
        );
        for (i, (h, t)) in v.h.iter().zip(&v.tau).enumerate() {
            md.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                i + 1,
                short(h.max_error),
                short(h.bound),
                ratio(h),
                holds(h),
                short(t.max_error),
                short(t.bound),
                ratio(t),
                holds(t),
                short(t.max_value)
            ));
        }
        md.push_str(
            "\nN·m for revolute joints. *n/a*: the trajectory leaves the box the bound is \
             guaranteed over.\n\n",
        );
        md
    }
}

/// What the generated top-level functions are and how close they are, before the paper's
/// comparison (which is of the harmonic form).
fn top_level_glance(top: &FormValidation) -> String {
    let v = &top.validation;
    let worst = |cs: &[ComponentErrors]| {
        cs.iter()
            .filter(|c| c.bound > 0.0)
            .map(|c| c.max_error / c.bound)
            .fold(0.0, f64::max)
    };
    let mut md = String::from(
        "The generated top-level functions (`mass_matrix`, `h_vector`, `torque`: what a \
         controller compiles):\n\n| | M | H | Γ |\n| --- | ---: | ---: | ---: |\n",
    );
    md.push_str(&format!(
        "| form | {} | {} | {} |\n",
        top.forms[0], top.forms[1], top.forms[2]
    ));
    md.push_str(&format!(
        "| operations (mul + add) | {} | {} | {} |\n",
        top.ops[0], top.ops[1], top.ops[2]
    ));
    md.push_str(&format!(
        "| global e_RMS | **{} %** | **{} %** | **{} %** |\n",
        percent(v.global.m),
        percent(v.global.h),
        percent(v.global.tau)
    ));
    md.push_str(&format!(
        "| largest guaranteed bound | {} | {} | {} |\n",
        short(v.m.iter().map(|c| c.bound).fold(0.0, f64::max)),
        short(v.h.iter().map(|c| c.bound).fold(0.0, f64::max)),
        short(v.tau.iter().map(|c| c.bound).fold(0.0, f64::max))
    ));
    md.push_str(&format!(
        "| largest error seen / bound | {:.3} | {:.3} | {:.3} |\n\n",
        worst(&v.m),
        worst(&v.h),
        worst(&v.tau)
    ));
    md.push_str(
        "The paper's comparison, below, is of the simplified model in the paper's harmonic \
         form (`mod harmonic`):\n\n",
    );
    md
}

/// Every emitted form side by side: operations, global RMS errors, and per joint the largest
/// error of Γ on the trajectory next to its guaranteed bound.
fn forms_section(forms: &[FormValidation]) -> String {
    if forms.is_empty() {
        return String::new();
    }
    let mut md = String::from(
        "## Every emitted form along the trajectory\n\n\
         Each form is evaluated as emitted (the recursive form through the expression graph \
         its code is lowered from) and compared with the full model. `exact` must show zero \
         error up to rounding: it checks the comparison itself.\n\n\
         | form | M, H, Γ in | ops M / H / Γ | e_RMS M | e_RMS H | e_RMS Γ | bounds hold |\n\
         | --- | --- | --- | ---: | ---: | ---: | :---: |\n",
    );
    for f in forms {
        let v = &f.validation;
        let all: Vec<ComponentErrors> = v.m.iter().chain(&v.h).chain(&v.tau).cloned().collect();
        md.push_str(&format!(
            "| {} | {} | {} / {} / {} | {} % | {} % | {} % | {} |\n",
            f.name,
            f.forms.join(", "),
            f.ops[0],
            f.ops[1],
            f.ops[2],
            percent(v.global.m),
            percent(v.global.h),
            percent(v.global.tau),
            summarise_holds(&all)
        ));
    }
    md.push_str("\nLargest |Γ_i − Γ_s,i| on the trajectory ≤ the guaranteed bound (N·m for revolute joints):\n\n| i |");
    for f in forms {
        md.push_str(&format!(" {} | bound |", f.name));
    }
    md.push_str("\n| ---: |");
    for _ in forms {
        md.push_str(" ---: | ---: |");
    }
    md.push('\n');
    let n = forms[0].validation.tau.len();
    for i in 0..n {
        md.push_str(&format!("| {} |", i + 1));
        for f in forms {
            let c = &f.validation.tau[i];
            md.push_str(&format!(" {} | {} |", short(c.max_error), short(c.bound)));
        }
        md.push('\n');
    }
    md.push('\n');
    md
}

fn summarise_holds(cs: &[ComponentErrors]) -> String {
    if cs.iter().any(|c| c.within_bound.is_none()) {
        "n/a (the trajectory leaves the box)".to_string()
    } else if cs.iter().all(|c| c.within_bound == Some(true)) {
        "yes, for every entry".to_string()
    } else {
        let bad: Vec<&str> = cs
            .iter()
            .filter(|c| c.within_bound == Some(false))
            .map(|c| c.name.as_str())
            .collect();
        format!("**NO** for {}", bad.join(", "))
    }
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

fn budget_section(b: &super::budget_sweep::BudgetSweep, plots: &[PlotLink]) -> String {
    let mut md = String::from("## Choosing an error budget: the top level's trade-off\n\n");
    md.push_str(&format!(
        "`torque` pruned to each error budget (`generate --budget B`: a percentage of each \
         joint's largest |Γ_i| over the box), each validated along the same trajectory. The \
         exact recursive `torque` has {} operations. The bound is guaranteed over the box; \
         the largest error along the trajectory over it must stay at or below 1.\n\n",
        b.exact_operations
    ));
    md.push_str(
        "| budget | operations of `torque` | of exact | largest bound (N·m) | global e_RMS(Γ) | \
         largest error / bound |\n| --- | ---: | ---: | ---: | ---: | ---: |\n",
    );
    for p in &b.points {
        let bound = p.bound.iter().fold(0.0f64, |a, &x| a.max(x));
        let ratio = p.error_over_bound.iter().fold(0.0f64, |a, &x| a.max(x));
        md.push_str(&format!(
            "| {} | {} | {:.0} % | {:.4} | {:.3} % | {:.3} |\n",
            p.budget,
            p.operations,
            100.0 * p.operations as f64 / b.exact_operations.max(1) as f64,
            bound,
            p.e_rms_percent,
            ratio
        ));
    }
    md.push('\n');
    for p in plots.iter().filter(|p| p.file.contains("budget_tradeoff")) {
        md.push_str(&format!("![{}]({})\n\n", p.title, p.file));
    }
    md
}

fn tradeoff_section(sw: &Sweep, kt: f64, kp: f64, plots: &[PlotLink]) -> String {
    let ops = sw.cost == "ops";
    let mut md = String::from("## Choosing k_t and k_p: the trade-off\n\n");
    md.push_str(&format!(
        "Each pair simplifies the model over the same box and is measured on the same \
         trajectory. The cost is {}; a pair is on the **Pareto front** (★) when no other pair \
         is both cheaper (or as cheap) and more accurate (or as accurate) in global e_RMS(Γ). \
         This report's pair is in bold.\n\n",
        if ops {
            "the number of multiplications and additions of the `torque` function (`Γ_s`) \
             emitted in the paper's harmonic form, which is what a controller pays for it"
        } else {
            "the number of terms of M and H"
        }
    ));
    md.push_str(
        "| k_t | k_p | terms M | terms H | ops Γ_s | e_RMS M | e_RMS H | e_RMS Γ | max Γ bound \
         | front |\n| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | :---: |\n",
    );
    for p in &sw.points {
        let chosen = p.kt == kt && p.kp == kp;
        let b = |x: String| if chosen { format!("**{x}**") } else { x };
        let o = p.ops.map_or("—".to_string(), |o| o.torque.to_string());
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            b(format!("{} %", pct(p.kt))),
            b(format!("{} %", pct(p.kp))),
            p.terms.m,
            p.terms.h,
            o,
            percent(p.global.m),
            percent(p.global.h),
            b(percent(p.global.tau)),
            short(p.max_tau_bound),
            if p.pareto { "★" } else { "" }
        ));
    }
    let mut front: Vec<_> = sw.points.iter().filter(|p| p.pareto).collect();
    front.sort_by_key(|p| p.cost());
    md.push_str(&format!(
        "\nThe front, cheapest first: {}.\n\n",
        front
            .iter()
            .map(|p| format!(
                "k_t/k_p = {}/{} % ({} {}, Γ {} %)",
                pct(p.kt),
                pct(p.kp),
                p.cost(),
                sw.cost,
                percent(p.global.tau)
            ))
            .collect::<Vec<_>>()
            .join("; ")
    ));
    for p in plots.iter().filter(|p| p.file.contains("tradeoff")) {
        md.push_str(&format!("![{}]({})\n\n", p.title, p.file));
    }
    md
}

const FORMULAS: &str = "## Formulas\n\n\
For a component x (an entry M_ij, H_i or Γ_i = Σ_j M_ij q̈_j + H_i) of the full model and \
x_s of the simplified one, sampled at t_1 … t_N:\n\n\
```text\n\
e_RMS(x) = 100 % · sqrt( Σ_t (x(t) − x_s(t))² ) / sqrt( Σ_t x(t)² )      (0 if x ≡ 0)\n\
\n\
global e_RMS(M) = 100 % · sqrt( Σ_t ‖M(t) − M_s(t)‖_F² ) / sqrt( Σ_t ‖M(t)‖_F² )\n\
global e_RMS(H) = 100 % · sqrt( Σ_t Σ_i (H_i − H_s,i)² ) / sqrt( Σ_t Σ_i H_i² )\n\
global e_RMS(Γ) = 100 % · sqrt( Σ_t Σ_i (Γ_i − Γ_s,i)² ) / sqrt( Σ_t Σ_i Γ_i² )\n\
\n\
largest error   = max_t |x(t) − x_s(t)|\n\
guaranteed bound = |[x − x_s]| over the box (interval enclosure, rounded outward)\n\
```\n\n\
‖·‖_F is the Frobenius norm (every entry of the symmetric M, so an off-diagonal entry counts \
twice). The full model is the exact harmonic form of the symbolic model (step 1 of the paper, \
no term dropped); the simplified one is what steps 2 and 3 keep.\n";

/// A fraction as a percentage without float noise (`0.03` → `3`).
pub fn pct(k: f64) -> String {
    let p = (k * 100.0 * 1e6).round() / 1e6;
    format!("{p}")
}
