//! `dynsimp model ROBOT`: the model in base parameters, as text or JSON.

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

use crate::model::standard;
use crate::params::{BaseModel, BaseParameter};
use crate::pipeline::load_base_model;
use crate::robot::{Inertials, Robot};
use crate::symbolic::{Coef, ParamId, Poly};
use crate::Error;
use serde::ser::{Serialize, SerializeMap, Serializer};

use super::{emit, emit_json};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot description (TOML; see docs/robot-format.md).
    pub robot: PathBuf,
    /// Print one component's expanded expression instead: M44 (or M4,4; M45 is M54) or H3.
    #[arg(long, value_name = "NAME")]
    pub component: Option<String>,
    /// Print everything as JSON (with --component, the component too).
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    let (robot, base) = load_base_model(&args.robot)?;
    super::print_warnings(&args.robot, &robot.notes);
    let component = match &args.component {
        Some(name) => Some(find_component(&robot, &base, name)?),
        None => None,
    };
    if args.json {
        return emit_json(out, &model_json(&robot, &base, component.as_ref()));
    }
    match &component {
        Some(c) => emit(
            out,
            &format!("{} = {}\n", c.name, expression(&base, c.poly)),
        ),
        None => emit(out, &summary_text(&robot, &base)),
    }
}

// ---------------------------------------------------------------------------------------
// Components by name.

/// A component picked by name: `name` as the user meant it (`M45`), `poly` the entry.
pub struct Component<'a> {
    pub name: String,
    pub poly: &'a Poly,
}

/// `M44`, `M4,4`, `m44`, `M45` (the symmetric entry), `H3`; `None` if not a component of a
/// robot with `dof` joints. Without a comma the digits must split into two indices in
/// exactly one way (`M1011` of a 12-joint robot is M10,11; `M111` is ambiguous).
pub fn parse_component(name: &str, dof: usize) -> Option<ComponentIndex> {
    let name = name.trim();
    let mut chars = name.chars();
    let letter = chars.next()?.to_ascii_uppercase();
    let rest = chars.as_str();
    let index = |s: &str| -> Option<usize> {
        let ok = !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) && !s.starts_with('0');
        let i: usize = if ok { s.parse().ok()? } else { return None };
        (1..=dof).contains(&i).then_some(i - 1)
    };
    match letter {
        'H' => index(rest).map(ComponentIndex::H),
        'M' => {
            if let Some((a, b)) = rest.split_once(',') {
                return Some(ComponentIndex::M(index(a.trim())?, index(b.trim())?));
            }
            if !rest.is_ascii() {
                return None;
            }
            let splits: Vec<(usize, usize)> = (1..rest.len())
                .filter_map(|k| Some((index(&rest[..k])?, index(&rest[k..])?)))
                .collect();
            match splits.as_slice() {
                [(i, j)] => Some(ComponentIndex::M(*i, *j)),
                _ => None,
            }
        }
        _ => None,
    }
}

/// 0-based indices of a component.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ComponentIndex {
    M(usize, usize),
    H(usize),
}

fn find_component<'a>(
    robot: &Robot,
    base: &'a BaseModel,
    name: &str,
) -> Result<Component<'a>, Error> {
    let dof = base.model.dof();
    let label = |i: usize, j: usize| {
        if dof < 10 {
            format!("M{}{}", i + 1, j + 1)
        } else {
            format!("M{},{}", i + 1, j + 1)
        }
    };
    match parse_component(name, dof) {
        Some(ComponentIndex::M(i, j)) => Ok(Component {
            name: label(i, j),
            poly: &base.model.m[i][j],
        }),
        Some(ComponentIndex::H(i)) => Ok(Component {
            name: format!("H{}", i + 1),
            poly: &base.model.h[i],
        }),
        None => {
            let mut valid: Vec<String> = Vec::new();
            for i in 0..dof {
                for j in 0..=i {
                    valid.push(label(i, j));
                }
            }
            valid.extend((1..=dof).map(|i| format!("H{i}")));
            Err(Error::UnknownComponent {
                robot: robot.source.display().to_string(),
                name: name.to_string(),
                valid,
            })
        }
    }
}

// ---------------------------------------------------------------------------------------
// Text.

/// A value for people: at most 12 significant digits, so `-16.800000000000004` reads
/// `-16.8` (the JSON output keeps every digit).
fn short(x: f64) -> String {
    match format!("{x:.11e}").parse::<f64>() {
        Ok(v) if x.is_finite() => format!("{v}"),
        _ => format!("{x}"),
    }
}

/// `p` with every coefficient's value rounded as [`short`] does (fingerprints unchanged), so
/// that `0.235² M6` prints as `0.055225*M6`, not `0.055224999999999996*M6`.
fn for_display(p: &Poly) -> Poly {
    let terms = p
        .terms()
        .iter()
        .map(|(m, c)| {
            let v = short(c.value).parse().unwrap_or(c.value);
            (*m, Coef::new(v, c.image))
        })
        .collect();
    Poly::from_terms(terms)
}

/// A component's expanded expression, coefficients to 12 significant digits.
fn expression(base: &BaseModel, p: &Poly) -> String {
    base.format(&for_display(p))
}

/// A base parameter's relation in standard parameters, coefficients to 12 significant digits.
fn relation(base: &BaseModel, p: &BaseParameter) -> String {
    let shown = BaseParameter {
        relation: for_display(&p.relation),
        ..p.clone()
    };
    base.format_relation(&shown)
}

fn summary_text(robot: &Robot, base: &BaseModel) -> String {
    let mut s = String::new();
    let dof = base.model.dof();
    let g = robot.gravity;
    // writing to a String cannot fail
    let _ = writeln!(s, "robot: {} ({})", robot.name, robot.source.display());
    let _ = writeln!(s, "degrees of freedom: {dof}");
    let _ = writeln!(
        s,
        "gravity: [{}, {}, {}] m/s^2",
        short(g[0]),
        short(g[1]),
        short(g[2])
    );
    if !robot.notes.is_empty() {
        let _ = writeln!(
            s,
            "\nnotes (values the loader changed or supplied, content it ignored, values it finds \
             implausible):"
        );
        for n in &robot.notes {
            let _ = writeln!(s, "  {n}");
        }
    }
    let source = match robot.inertials {
        Inertials::Standard(_) => "computed from the standard parameters",
        Inertials::Base(_) => "as given in [base_parameters]",
    };
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "base parameters ({}; values {source}):",
        base.params.len()
    );
    let rows: Vec<[String; 3]> = base
        .params
        .iter()
        .map(|p| {
            [
                p.name.clone(),
                short(p.value),
                format!("{} = {}", p.name, relation(base, p)),
            ]
        })
        .collect();
    let header = [
        "name".to_string(),
        "value".to_string(),
        "relation".to_string(),
    ];
    let w0 = rows.iter().chain([&header]).map(|r| r[0].len()).max();
    let w1 = rows.iter().chain([&header]).map(|r| r[1].len()).max();
    let (w0, w1) = (w0.unwrap_or(0), w1.unwrap_or(0));
    for r in std::iter::once(&header).chain(&rows) {
        let _ = writeln!(s, "  {:<w0$}  {:>w1$}  {}", r[0], r[1], r[2]);
    }
    if !base.friction.is_empty() {
        let _ = writeln!(
            s,
            "\nfriction parameters ({}; FV, FS, OFF of each joint, SI): they join the {} base \
             parameters, so the regressor has {} columns",
            base.friction.len(),
            base.params.len(),
            base.params.len() + base.friction.len()
        );
        let values: Vec<String> = base
            .friction
            .iter()
            .map(|p| format!("{} = {}", p.name, short(p.value)))
            .collect();
        for line in values.chunks(6) {
            let _ = writeln!(s, "  {}", line.join(", "));
        }
    }

    let counts = term_counts(base);
    let total_m: usize = counts.m.iter().flatten().sum();
    let total_h: usize = counts.h.iter().sum();
    let width = counts
        .m
        .iter()
        .flatten()
        .chain(&counts.h)
        .map(|c| c.to_string().len())
        .max()
        .unwrap_or(1)
        .max(dof.to_string().len());
    let label_width = dof.to_string().len();
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "number of terms of each component (expanded canonical form in base parameters):"
    );
    let _ = writeln!(s);
    let _ = writeln!(s, "M_ij, lower triangle (row i, column j): {total_m} terms");
    let mut head = format!("  {:>label_width$} ", "");
    for j in 1..=dof {
        let _ = write!(head, " {j:>width$}");
    }
    let _ = writeln!(s, "{}", head.trim_end());
    for (i, row) in counts.m.iter().enumerate() {
        let mut line = format!("  {:>label_width$} ", i + 1);
        for c in row {
            let _ = write!(line, " {c:>width$}");
        }
        let _ = writeln!(s, "{line}");
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "H_i: {total_h} terms");
    for (i, c) in counts.h.iter().enumerate() {
        let _ = writeln!(s, "  {:>label_width$}  {c:>width$}", i + 1);
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "total: {} terms (M {total_m}, H {total_h})",
        total_m + total_h
    );
    s
}

// ---------------------------------------------------------------------------------------
// Term counts and JSON.

#[derive(serde::Serialize)]
struct TermCounts {
    /// Lower triangle, row by row: `[[M11], [M21, M22], …]`.
    #[serde(rename = "M")]
    m: Vec<Vec<usize>>,
    #[serde(rename = "H")]
    h: Vec<usize>,
    total_m: usize,
    total_h: usize,
}

fn term_counts(base: &BaseModel) -> TermCounts {
    let m: Vec<Vec<usize>> = base
        .model
        .m
        .iter()
        .enumerate()
        .map(|(i, row)| row[..=i].iter().map(Poly::len).collect())
        .collect();
    let h: Vec<usize> = base.model.h.iter().map(Poly::len).collect();
    TermCounts {
        total_m: m.iter().flatten().sum(),
        total_h: h.iter().sum(),
        m,
        h,
    }
}

/// A JSON object whose keys keep the order given (serialized directly, not through
/// `serde_json::Value`, whose maps are sorted).
struct Ordered(Vec<(String, f64)>);

impl Serialize for Ordered {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

#[derive(serde::Serialize)]
struct JointJson {
    /// The frame's label in the file (`"1"`, `"t"`).
    name: String,
    /// Khalil's μ: 1 if actuated.
    mu: u8,
    /// 0 revolute, 1 prismatic, 2 fixed.
    sigma: u8,
    /// The DH row as parsed (radians, metres; θ or r holds the joint offset), `null` for a
    /// frame not given in DH form.
    alpha: Option<f64>,
    d: Option<f64>,
    theta: Option<f64>,
    r: Option<f64>,
}

#[derive(serde::Serialize)]
struct BaseParamJson {
    name: String,
    value: f64,
    relation: String,
}

#[derive(serde::Serialize)]
struct ComponentJson {
    name: String,
    expression: String,
    terms: usize,
}

#[derive(serde::Serialize)]
struct ModelJson {
    robot: String,
    file: String,
    dof: usize,
    /// Every row of the DH table, fixed frames (σ = 2) included, as Table I of the paper.
    joints: Vec<JointJson>,
    gravity: [f64; 3],
    /// Values the loader changed (snapped quarter turns, URDF defaults) and warnings.
    notes: Vec<crate::robot::Note>,
    #[serde(skip_serializing_if = "Option::is_none")]
    standard_parameters: Option<Ordered>,
    base_parameters: Ordered,
    base_parameter_relations: Vec<BaseParamJson>,
    /// `FV1 FS1 OFF1 FV2 …` when the robot gives friction: they join the base parameters as
    /// regressor columns.
    #[serde(skip_serializing_if = "Option::is_none")]
    friction_parameters: Option<Ordered>,
    /// Base parameters plus friction parameters: the columns of the regressor.
    regressor_columns: usize,
    terms: TermCounts,
    #[serde(skip_serializing_if = "Option::is_none")]
    component: Option<ComponentJson>,
}

fn model_json(robot: &Robot, base: &BaseModel, component: Option<&Component>) -> ModelJson {
    let joints = robot
        .frames
        .iter()
        .map(|f| JointJson {
            name: f.name.clone(),
            mu: u8::from(f.actuated),
            sigma: f.kind.sigma(),
            alpha: f.dh.as_ref().map(|d| d.alpha.value),
            d: f.dh.as_ref().map(|d| d.d.value),
            theta: f.dh.as_ref().map(|d| d.theta.value),
            r: f.dh.as_ref().map(|d| d.r.value),
        })
        .collect();
    let standard_parameters = match &robot.inertials {
        Inertials::Standard(links) => {
            // rotor inertias only when the file models them (as the params stage decides)
            let rotors = links.iter().any(|l| l.ia != 0.0);
            let mut entries = Vec::new();
            for (j, link) in links.iter().enumerate() {
                for (k, &v) in link.as_array().iter().enumerate() {
                    let id = (j * standard::PER_LINK + k) as ParamId;
                    if rotors || standard::kind_index(id) != standard::Kind::Ia as usize {
                        entries.push((standard::name(id), v));
                    }
                }
            }
            Some(Ordered(entries))
        }
        Inertials::Base(_) => None,
    };
    ModelJson {
        robot: robot.name.clone(),
        file: robot.source.display().to_string(),
        dof: base.model.dof(),
        joints,
        gravity: robot.gravity,
        notes: robot.notes.clone(),
        standard_parameters,
        base_parameters: Ordered(
            base.params
                .iter()
                .map(|p| (p.name.clone(), p.value))
                .collect(),
        ),
        base_parameter_relations: base
            .params
            .iter()
            .map(|p| BaseParamJson {
                name: p.name.clone(),
                value: p.value,
                relation: relation(base, p),
            })
            .collect(),
        friction_parameters: (!base.friction.is_empty()).then(|| {
            Ordered(
                base.friction
                    .iter()
                    .map(|p| (p.name.clone(), p.value))
                    .collect(),
            )
        }),
        regressor_columns: base.params.len() + base.friction.len(),
        terms: term_counts(base),
        component: component.map(|c| ComponentJson {
            name: c.name.clone(),
            expression: expression(base, c.poly),
            terms: c.poly.len(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::{parse_component, ComponentIndex::*};

    #[test]
    fn component_names() {
        assert_eq!(parse_component("M44", 6), Some(M(3, 3)));
        assert_eq!(parse_component("M4,4", 6), Some(M(3, 3)));
        assert_eq!(parse_component("m4, 5", 6), Some(M(3, 4)));
        assert_eq!(parse_component("M45", 6), Some(M(3, 4)));
        assert_eq!(parse_component("H3", 6), Some(H(2)));
        assert_eq!(parse_component("M1011", 12), Some(M(9, 10)));
        for bad in [
            "", "M", "H", "M4", "M77", "M07", "H0", "H7", "X11", "M111", "M4,", "Hé", "M4é", "H+3",
        ] {
            let dof = if bad == "M111" { 12 } else { 6 };
            assert_eq!(parse_component(bad, dof), None, "{bad}");
        }
    }
}
