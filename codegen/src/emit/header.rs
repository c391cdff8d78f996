//! The comment block at the head of a generated module: inputs and their digests, options,
//! term counts, operations, bounds and the command that writes the module again.

use super::*;

/// Per function with a budget: the budget, the bound reached and the operations.
fn budget_header(results: &[BudgetResult]) -> String {
    let list = |v: &[f64]| {
        let items: Vec<String> = v.iter().map(|x| format!("{x:.4e}")).collect();
        format!("[{}]", items.join(", "))
    };
    results
        .iter()
        .map(|b| {
            format!(
                "// budget:     {} within {}: budget {}\n//             bound reached {}\n//             {} ops (exact {}), {} parameters dropped, {} nodes removed\n",
                b.function,
                b.asked,
                list(&b.budget),
                list(&b.bound),
                b.operations,
                b.exact_operations,
                b.parameters_dropped,
                b.removed
            )
        })
        .collect()
}

/// An operation count as the header writes it.
pub(super) fn fmt_ops(o: &Ops) -> String {
    let fused = if o.fma > 0 {
        format!(" ({} pairs as fma)", o.fma)
    } else {
        String::new()
    };
    format!("{} mul, {} add{fused}, {} sincos", o.mul, o.add, o.trig)
}

/// What the header of a module reports: the inputs, the options, and the operations, forms
/// and bounds of what was emitted.
pub(super) struct Header<'a> {
    pub robot: &'a Robot,
    pub options: &'a EmitOptions,
    pub budget: Option<&'a ErrorBudget>,
    pub base: &'a BaseModel,
    pub s: &'a Simplified,
    /// The top level's functions, and the form each was emitted in.
    pub ops: &'a OpReport,
    pub forms: [FunctionForm; 3],
    pub exact_ops: &'a OpReport,
    pub full_ops: Option<&'a OpReport>,
    pub f32: Option<(&'a OpReport, [FunctionForm; 3])>,
    /// The `with_params` module's line(s), as written by its emitter.
    pub with_params: &'a str,
    pub regressor: &'a super::regressor::RegressorOps,
    pub budgets: &'a [BudgetResult],
    /// The derivatives' lines, as written by their emitter.
    pub derivatives: &'a [String],
}

/// The header: `//` lines (inputs, options, the command that writes the module again,
/// operations, bounds, the legend of the names), then the top level's `//!` doc.
pub(super) fn header(h: &Header) -> String {
    let mut text = summary(h);
    text.push_str(h.with_params);
    text.push_str(&format!(
        "// regressor ops: regressor {}, regressor_reduced {}\n",
        fmt_ops(&h.regressor.full),
        fmt_ops(&h.regressor.reduced)
    ));
    text.push_str(&budget_header(h.budgets));
    text.push_str(&legend(h.robot));
    text.push_str(&top_doc(h));
    text
}

/// The `//!` doc of `mod.rs`: what the module is and what it holds.
fn top_doc(h: &Header) -> String {
    let mut subs = vec![
        "`harmonic` (the simplified model in the paper's harmonic form)",
        "`exact` (the exact model, customised recursive code)",
    ];
    if h.options.full {
        subs.push("`full` (the exact model in harmonic form)");
    }
    subs.push("`with_params` (the parameters given at run time)");
    if h.options.f32 {
        subs.push("`f32` (the simplified model in single precision)");
    }
    subs.push("`constants` (the values the functions read by name)");
    let text = format!(
        "The dynamic model `M(q) q̈ + H(q, q̇) = Γ` of `{}`, simplified over the box `{}` with \
         guaranteed bounds on what the simplification drops: `mass_matrix`, `h_vector`, `torque` \
         and the other functions of the top level, their `…_ERROR_BOUND` constants, and the \
         submodules {}.",
        comment_text(&h.robot.name),
        h.s.box_name,
        subs.join(", ")
    );
    wrap(&text, "//! ", "//! ")
}

/// `text` broken into lines of at most about 100 characters, the first starting with
/// `first`, the others with `rest`.
fn wrap(text: &str, first: &str, rest: &str) -> String {
    let mut out = String::new();
    let mut line = first.to_string();
    let mut empty = true;
    for word in text.split(' ') {
        if !empty && line.len() + 1 + word.len() > 100 {
            out.push_str(line.trim_end());
            out.push('\n');
            line = rest.to_string();
            empty = true;
        }
        if !empty {
            line.push(' ');
        }
        line.push_str(word);
        empty = false;
    }
    out.push_str(line.trim_end());
    out.push('\n');
    out
}

/// What the names in the bodies mean, and the frames' tags ↔ the description's names.
fn legend(robot: &Robot) -> String {
    const NAMES: &str = "\
// legend:     names in the bodies; <k> is a frame's tag (below), x|y|z the axis of its frame:
//             q<j>, qd<j>, qdd<j>: joint j's position, velocity, acceleration; s<j>, c<j>: sin, cos
//             w<k>, wd<k>, vd<k>: angular velocity, angular acceleration and linear acceleration
//               of frame <k>'s origin, in frame <k> (Newton-Euler forward pass)
//             u<k>_ab: entry (a, b) of U = S(wd) + S(w) S(w) of frame <k>
//             fi<k>, ni<k>: the inertial force and moment of link <k> about its frame's origin
//             f<k>, n<k>: the force and moment the previous link exerts on link <k> (backward pass)
//             jc<k>_ab, msc<k>, mc<k>: inertia tensor, first moments and mass of the composite
//               body of link <k> and all after it (mass matrix)
//             fm<i>_<k>, nm<i>_<k>: force and moment, in frame <k>, of a unit acceleration of
//               joint i (column i of the mass matrix)
//             m<i>_<j>, h<i>, tau<i>: the outputs; a suffix _1, _2, ... a partial result of
//               the name it extends
//             XX<j> ... ZZ<j>, MX<j>, MY<j>, MZ<j>, M<j>, IA<j>: inertia, first moments, mass and
//               rotor inertia of link j (base parameters; R: regrouped with others)
//             lengths (constants.rs): the robot file's names (D<j>, R<j>: DH d and r of frame j);
//               from a URDF <JOINT>_X|Y|Z, the origin of that joint (equal lengths: the first)
//             K<n>: a constant combined from named values, numbered per file in order of first
//               use (mod.rs's in constants.rs, a submodule's in its own file), its doc line
//               what it combines; coefficients within 2 ulps (rounding) make one constant
";
    let mut text = NAMES.to_string();
    let links: Vec<String> = robot
        .frames
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let tag = super::recursive::frame_tag(robot, k);
            let what = match (&f.link, f.kind) {
                (Some(link), crate::robot::JointKind::Fixed) => {
                    format!("link `{}` (fixed)", comment_text(link))
                }
                (Some(link), _) => format!(
                    "joint `{}`, link `{}`",
                    comment_text(&f.name),
                    comment_text(link)
                ),
                // a DH file's frame: link j is frame j, tagged by its name
                (None, _) if tag == f.name.to_ascii_lowercase() => return tag,
                (None, _) => format!("frame `{}`", comment_text(&f.name)),
            };
            format!("{tag} = {what}")
        })
        .collect();
    text.push_str(&wrap(
        &if robot.frames.iter().all(|f| f.link.is_none()) {
            format!(
                "frames:     the file's, base outwards (link k moves with frame k): {}",
                links.join(", ")
            )
        } else {
            format!(
                "frames:     base outwards (link k moves with frame k): {}",
                links.join("; ")
            )
        },
        "// ",
        "//             ",
    ));
    text
}

/// The lines of the header up to the negligible parameters and the loader's notes.
fn summary(h: &Header) -> String {
    let (robot, options, budget, base, s) = (h.robot, h.options, h.budget, h.base, h.s);
    let names = |ids: &[u16]| -> String {
        if ids.is_empty() {
            "none".into()
        } else {
            ids.iter()
                .map(|&id| base.param_name(id))
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    let mut lines = vec![
        "// @generated by dynsimp-codegen: do not edit; regenerate instead.".to_string(),
        format!("// robot:      {}", robot.name),
    ];
    for (k, input) in robot.inputs.iter().enumerate() {
        lines.push(format!(
            "// {}{} sha256 {}",
            if k == 0 {
                "inputs:     "
            } else {
                "            "
            },
            comment_text(&shown_path(&input.path)),
            input.sha256
        ));
    }
    let budget_text = match budget {
        None => "none".to_string(),
        Some(b) => {
            let mut t = format!("torque {}", b.torque);
            if let Some(m) = &b.mass_matrix {
                t.push_str(&format!(", mass_matrix {m}"));
            }
            if let Some(h) = &b.h_vector {
                t.push_str(&format!(", h_vector {h}"));
            }
            t
        }
    };
    let on = |x: bool| if x { "on" } else { "off" };
    lines.extend([
        format!(
            "// generator:  dynsimp-codegen {}",
            env!("CARGO_PKG_VERSION")
        ),
        format!(
            "// options:    k_t = {}, k_p = {}, g = {}, split = {}, box = {}, form = {}, fma = {}, full = {}, f32 = {}, budget = {}",
            s.thresholds.kt,
            s.thresholds.kp,
            s.thresholds.g,
            s.thresholds.split,
            s.box_name,
            options.form,
            on(options.fma),
            on(options.full),
            on(options.f32),
            budget_text
        ) + &options.lanes.map_or(String::new(), |l| format!(", lanes = {l}")),
        format!("// regenerate: {}", regenerate_command(robot, options, budget, s)),
        "//             (from the folder the robot file's path is relative to; it writes generated/<robot>/;
//             a build script: dynsimp_codegen::Builder::new(<that path>) with these options)".to_string(),

    ]);
    lines.extend(ops_lines(h));
    lines.extend(h.derivatives.iter().cloned());
    lines.push(format!(
        "// negligible parameters: M: {}; H: {}",
        names(&s.negligible_m),
        names(&s.negligible_h)
    ));
    // what the loader changed on the user's behalf, and its warnings (robot::Note)
    lines.extend(
        robot
            .notes
            .iter()
            .map(|n| format!("// {}", comment_text(&n.to_string()))),
    );
    if !base.friction.is_empty() {
        let dropped = if s.negligible_friction.is_empty() {
            "none".to_string()
        } else {
            s.negligible_friction.join(", ")
        };
        lines.push(format!("// negligible friction parameters: {dropped}"));
    }
    lines.join("\n") + "\n"
}

/// The term counts and the operations of every function the module emits.
fn ops_lines(h: &Header) -> Vec<String> {
    let (s, ops, forms, exact_ops) = (h.s, h.ops, h.forms, h.exact_ops);
    let (full_ops, f32) = (h.full_ops, h.f32);
    let count = |cs: &[crate::simplify::Component], simplified: bool| -> usize {
        cs.iter()
            .map(|c| {
                if simplified {
                    c.simplified.len()
                } else {
                    c.compressed.len()
                }
            })
            .sum()
    };
    let mut lines = vec![
        format!(
            "// terms:      M {} -> {}, H {} -> {} (full -> simplified, harmonic form)",
            count(&s.m, false),
            count(&s.m, true),
            count(&s.h, false),
            count(&s.h, true)
        ),
        format!(
            "// ops:        mass_matrix {} ({} form)",
            fmt_ops(&ops.mass_matrix),
            forms[0]
        ),
        format!(
            "//             h_vector    {} ({} form)",
            fmt_ops(&ops.h_vector),
            forms[1]
        ),
        format!(
            "//             torque      {} ({} form)",
            fmt_ops(&ops.torque),
            forms[2]
        ),
        format!(
            "//             mass_matrix_and_h_vector {}",
            fmt_ops(&ops.mass_matrix_and_h_vector)
        ),
    ];
    lines.push(format!(
        "// exact ops:  mass_matrix {} (recursive, mod exact)",
        fmt_ops(&exact_ops.mass_matrix)
    ));
    lines.push(format!(
        "//             h_vector    {}",
        fmt_ops(&exact_ops.h_vector)
    ));
    lines.push(format!(
        "//             torque      {}",
        fmt_ops(&exact_ops.torque)
    ));
    lines.push(format!(
        "//             mass_matrix_and_h_vector {}",
        fmt_ops(&exact_ops.mass_matrix_and_h_vector)
    ));
    if let Some(f) = full_ops {
        lines.push(format!(
            "// full ops:   mass_matrix {}",
            fmt_ops(&f.mass_matrix)
        ));
        lines.push(format!(
            "//             h_vector    {}",
            fmt_ops(&f.h_vector)
        ));
        lines.push(format!("//             torque      {}", fmt_ops(&f.torque)));
    }
    if let Some((o, forms)) = f32 {
        lines.push(format!(
            "// f32 ops:    mass_matrix {} ({} form)",
            fmt_ops(&o.mass_matrix),
            forms[0]
        ));
        lines.push(format!(
            "//             h_vector    {} ({} form)",
            fmt_ops(&o.h_vector),
            forms[1]
        ));
        lines.push(format!(
            "//             torque      {} ({} form)",
            fmt_ops(&o.torque),
            forms[2]
        ));
        lines.push(format!(
            "//             mass_matrix_and_h_vector {}",
            fmt_ops(&o.mass_matrix_and_h_vector)
        ));
    }
    lines
}

/// Input text made safe for a `//` comment: control characters (a newline would end the
/// comment and let the text become code) written as escapes.
/// `path` relative to the working directory where it is under it (build scripts run in
/// their package's folder), so that the header does not name the machine's folders.
pub(super) fn shown_path(path: &std::path::Path) -> String {
    let relative = std::env::current_dir()
        .ok()
        .and_then(|cwd| path.strip_prefix(cwd).ok().map(|p| p.to_path_buf()));
    relative
        .unwrap_or_else(|| path.to_path_buf())
        .display()
        .to_string()
}

/// The `dynsimp generate` command that writes this module again, every option spelled out,
/// into `generated/` (beside the robot files' folder when run from the repository root).
pub(super) fn regenerate_command(
    robot: &Robot,
    options: &EmitOptions,
    budget: Option<&ErrorBudget>,
    s: &Simplified,
) -> String {
    let file = robot
        .inputs
        .first()
        .map(|i| i.path.as_path())
        .unwrap_or(&robot.source);
    let mut cmd = format!(
        "dynsimp generate {} --kt {} --kp {} --g {} --split {}",
        comment_text(&shown_path(file)),
        s.thresholds.kt,
        s.thresholds.kp,
        s.thresholds.g,
        s.thresholds.split
    );
    if s.box_name != "workspace" {
        cmd.push_str(&format!(" --box {}", s.box_name));
    }
    if options.form != Form::Auto {
        cmd.push_str(&format!(" --form {}", options.form));
    }
    if let Some(b) = budget {
        cmd.push_str(&format!(" --budget {}", b.torque));
        if let Some(m) = &b.mass_matrix {
            cmd.push_str(&format!(" --budget-m {m}"));
        }
        if let Some(h) = &b.h_vector {
            cmd.push_str(&format!(" --budget-h {h}"));
        }
    }
    for (given, flag) in [
        (options.full, " --full"),
        (!options.f32, " --no-f32"),
        (!options.fma, " --no-fma"),
    ] {
        if given {
            cmd.push_str(flag);
        }
    }
    if let Some(l) = options.lanes {
        cmd.push_str(&format!(" --lanes {l}"));
    }
    cmd.push_str(" --out-dir generated");
    cmd
}

fn comment_text(text: &str) -> String {
    text.chars()
        .flat_map(|c| {
            let escaped: Vec<char> = if c.is_control() {
                c.escape_default().collect()
            } else {
                vec![c]
            };
            escaped
        })
        .collect()
}
