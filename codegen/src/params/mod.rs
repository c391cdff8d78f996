//! Base inertial parameters: Khalil's regrouping rules, checked and completed by an exact
//! rank analysis, and the model rewritten in them.
//!
//! The regrouping only moves values: the column of the model that belongs to a kept
//! parameter is unchanged, and the column of an eliminated one is a combination of kept
//! columns. So the model in base parameters is the standard model with the eliminated
//! parameters' terms deleted, evaluated at the base values.

mod dependency;
mod grouping;

use std::collections::{BTreeMap, BTreeSet};

use crate::model::{standard, Model};
use crate::robot::{Inertials, Robot, RobotError};
use crate::symbolic::{format_poly, modp, ParamId, Poly};

/// One base parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseParameter {
    /// SYMORO+ naming: the standard name, with suffix `R` if it absorbed others.
    pub name: String,
    /// The standard parameter whose column it keeps.
    pub id: ParamId,
    /// Its definition as a linear form in standard parameters (geometric coefficients).
    pub relation: Poly,
    /// Its value (SI).
    pub value: f64,
}

/// One friction parameter of Eq. (1)'s `F_fr`: joint `joint`'s `FV`, `FS` or `OFF`. The
/// friction is linear in them with regressors `q̇_j`, `sign(q̇_j)` and 1, which no rigid-body
/// column has, so each is a base parameter of its own (SYMORO's `FVj`, `FSj`, `OFFj`).
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionParameter {
    /// `FV3`, `FS3`, `OFF3`.
    pub name: String,
    /// 0-based joint.
    pub joint: usize,
    /// Which coefficient.
    pub kind: FrictionKind,
    /// Its value (SI).
    pub value: f64,
}

/// Which coefficient of `FV q̇ + FS sign(q̇) + OFF`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrictionKind {
    /// `FV`, the coefficient of `q̇`.
    Viscous,
    /// `FS`, the coefficient of `sign(q̇)`.
    Coulomb,
    /// `OFF`, the constant term.
    Offset,
}

impl FrictionKind {
    /// The three kinds, in the order `FV, FS, OFF`.
    pub const ALL: [FrictionKind; 3] = [
        FrictionKind::Viscous,
        FrictionKind::Coulomb,
        FrictionKind::Offset,
    ];
}

/// `sign(x)` as the model reads it: `0` at `x = 0` (a joint at rest carries no Coulomb
/// torque in the model; the true static friction anywhere in `[−FS, FS]` is not a
/// function of `q̇`), and 0 for NaN.
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl FrictionParameter {
    /// The term `value · regressor(q̇_j)`.
    pub fn torque(&self, qd: &[f64]) -> f64 {
        let v = qd[self.joint];
        self.value
            * match self.kind {
                FrictionKind::Viscous => v,
                FrictionKind::Coulomb => sign(v),
                FrictionKind::Offset => 1.0,
            }
    }
}

/// The model in base parameters.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct BaseModel {
    /// The standard model with the eliminated parameters' terms deleted (see the module's doc).
    pub model: Model,
    /// The base parameters.
    pub params: Vec<BaseParameter>,
    /// Friction parameters, `FV1 FS1 OFF1 FV2 …`, when the robot file gives friction (empty
    /// otherwise).
    pub friction: Vec<FrictionParameter>,
    /// Value of every parameter id for evaluating `model` (zero for eliminated ones).
    pub values: Vec<f64>,
    /// Standard values by id when the robot file gave them.
    pub standard_values: Option<Vec<f64>>,
}

/// Why the base parameters cannot be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParamsError {
    /// The robot file's base-parameter values do not match the base parameters.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The rank analysis found dependencies the regrouping rules do not cover.
    #[error("{robot}: the rank analysis found dependencies the regrouping rules do not cover, among {params:?}; this structure is not supported yet")]
    Ungrouped {
        /// The robot's name.
        robot: String,
        /// The standard parameters involved (names).
        params: Vec<String>,
    },
}

impl BaseModel {
    /// `F_fr(q̇)` per joint (zeros without friction).
    pub fn friction_torque(&self, qd: &[f64]) -> Vec<f64> {
        let mut f = vec![0.0; self.model.dof()];
        for p in &self.friction {
            f[p.joint] += p.torque(qd);
        }
        f
    }

    /// Names of all base parameters: the inertial ones, then the friction ones.
    pub fn all_parameter_names(&self) -> Vec<String> {
        let inertial = self.params.iter().map(|p| p.name.clone());
        inertial
            .chain(self.friction.iter().map(|p| p.name.clone()))
            .collect()
    }

    /// Their values, in the same order.
    pub fn all_parameter_values(&self) -> Vec<f64> {
        let inertial = self.params.iter().map(|p| p.value);
        inertial
            .chain(self.friction.iter().map(|p| p.value))
            .collect()
    }

    /// The name of parameter `id`: its base name if it is one, else its standard name.
    pub fn param_name(&self, id: ParamId) -> String {
        self.params
            .iter()
            .find(|p| p.id == id)
            .map(|p| p.name.clone())
            .unwrap_or_else(|| standard::name(id))
    }

    /// A base parameter by name.
    pub fn param(&self, name: &str) -> Option<&BaseParameter> {
        self.params.iter().find(|p| p.name == name)
    }

    /// A component's expanded expression in base parameters.
    pub fn format(&self, poly: &Poly) -> String {
        format_poly(poly, &self.model.chain.vars, &|id| self.param_name(id))
    }

    /// A relation `XX5R = XX5 − YY5 + …` rendered in standard names.
    pub fn format_relation(&self, p: &BaseParameter) -> String {
        format_poly(&p.relation, &self.model.chain.vars, &standard::name)
    }
}

/// Whether the robot models rotor inertias at all: only if the file gives one.
fn models_rotors(robot: &Robot) -> bool {
    match &robot.inertials {
        Inertials::Standard(links) => links.iter().any(|l| l.ia != 0.0),
        Inertials::Base(map) => map.keys().any(|k| k.starts_with("Ia")),
    }
}

fn standard_values(robot: &Robot, n_ids: usize) -> Option<Vec<f64>> {
    match &robot.inertials {
        Inertials::Standard(links) => {
            let mut v = vec![0.0; n_ids];
            for (j, l) in links.iter().enumerate() {
                for (k, x) in l.as_array().iter().enumerate() {
                    v[j * standard::PER_LINK + k] = *x;
                }
            }
            Some(v)
        }
        Inertials::Base(_) => None,
    }
}

/// How [`base_model_with`] finds the base parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Grouping {
    /// Khalil's direct regrouping rules for the revolute joints of DH frames (exact
    /// relations in the geometric constants), then the exact rank analysis for what they
    /// leave (the default, and what [`base_model`] does). Frames without a DH row (URDF
    /// chains) get no rule, so for them this is [`Grouping::RankOnly`].
    #[default]
    KhalilThenRank,
    /// The exact rank analysis alone: the columns independent of the ones before them (link
    /// order, Khalil's order inside a link) are kept, and every other column is folded into
    /// them with coefficients found numerically. Works for any chain.
    RankOnly,
}

/// Finds the base parameters of `model` and rewrites it in them (Khalil's rules, then the
/// exact rank analysis).
pub fn base_model(robot: &Robot, model: Model) -> Result<BaseModel, ParamsError> {
    base_model_with(robot, model, Grouping::KhalilThenRank)
}

/// [`base_model`] with a choice of method.
pub fn base_model_with(
    robot: &Robot,
    model: Model,
    grouping: Grouping,
) -> Result<BaseModel, ParamsError> {
    let n = model.dof();
    let n_ids = n * standard::PER_LINK;
    let rotors = models_rotors(robot);
    let modelled: Vec<ParamId> = (0..n_ids as ParamId)
        .filter(|&id| rotors || standard::kind_index(id) != standard::Kind::Ia as usize)
        .collect();

    let mut grouped = match grouping {
        Grouping::KhalilThenRank => grouping::khalil_rules(&model, n),
        Grouping::RankOnly => grouping::no_rules(n),
    };
    let kept_by_rules: Vec<ParamId> = modelled
        .iter()
        .copied()
        .filter(|id| !grouped.eliminated.contains(id))
        .collect();

    // Exact rank analysis: which of the rule-kept columns are independent of the ones
    // before them (link order, so that a dependent parameter is folded into an earlier one).
    let rows = evaluation_rows(&model, 4);
    let order: Vec<usize> = kept_by_rules.iter().map(|&id| usize::from(id)).collect();
    let independent = modp::ColumnEchelon::independent_columns(&rows, &order);
    let all_order: Vec<usize> = modelled.iter().map(|&id| usize::from(id)).collect();
    let full_rank = modp::ColumnEchelon::independent_columns(&rows, &all_order)
        .iter()
        .filter(|&&b| b)
        .count();
    let kept: Vec<ParamId> = kept_by_rules
        .iter()
        .zip(&independent)
        .filter(|(_, &ind)| ind)
        .map(|(&id, _)| id)
        .collect();
    if kept.len() != full_rank {
        return Err(ParamsError::Ungrouped {
            robot: robot.name.clone(),
            params: kept.iter().map(|&id| standard::name(id)).collect(),
        });
    }
    let appearing = appearing_params(&model);
    let dependent: Vec<ParamId> = kept_by_rules
        .iter()
        .zip(&independent)
        .filter(|(id, &ind)| !ind && appearing.contains(id))
        .map(|(&id, _)| id)
        .collect();
    if !dependent.is_empty() {
        fold_dependencies(robot, &model, n_ids, &kept, &dependent, &mut grouped)?;
    }

    let std_values = standard_values(robot, n_ids);
    let geometry = model.chain.slot_values(&vec![0.0; n], &vec![0.0; n]);
    let mut params = Vec::new();
    for &id in &kept {
        let relation = grouped.relations[usize::from(id)].clone();
        let absorbed = relation.terms().iter().any(|(m, _)| m.param != id);
        let name = format!("{}{}", standard::name(id), if absorbed { "R" } else { "" });
        let value = std_values
            .as_ref()
            .map(|v| relation.eval(&geometry, v))
            .unwrap_or(f64::NAN);
        params.push(BaseParameter {
            name,
            id,
            relation,
            value,
        });
    }
    if let Inertials::Base(given) = &robot.inertials {
        assign_given_values(robot, given, &mut params)?;
    }

    let mut values = vec![0.0; n_ids];
    for p in &params {
        values[usize::from(p.id)] = p.value;
    }
    let keep: BTreeSet<ParamId> = kept.iter().copied().collect();
    let restrict = |p: &Poly| p.filter(|m| m.has_param() && keep.contains(&m.param));
    let m = model
        .m
        .iter()
        .map(|row| row.iter().map(restrict).collect())
        .collect();
    let h = model.h.iter().map(restrict).collect();
    Ok(BaseModel {
        model: Model {
            chain: model.chain,
            m,
            h,
        },
        params,
        friction: friction_parameters(robot),
        values,
        standard_values: std_values,
    })
}

/// `FVj FSj OFFj` of every joint when the file gives any friction.
fn friction_parameters(robot: &Robot) -> Vec<FrictionParameter> {
    if !robot.models_friction() {
        return Vec::new();
    }
    let mut out = Vec::new();
    for (j, f) in robot.friction.iter().enumerate() {
        for (k, (kind, value)) in FrictionKind::ALL.iter().zip(f.as_array()).enumerate() {
            out.push(FrictionParameter {
                name: format!("{}{}", crate::robot::friction::SYMBOLS[k], j + 1),
                joint: j,
                kind: *kind,
                value,
            });
        }
    }
    out
}

/// Folds each dependent column into the kept ones it is a combination of.
fn fold_dependencies(
    robot: &Robot,
    model: &Model,
    n_ids: usize,
    kept: &[ParamId],
    dependent: &[ParamId],
    grouped: &mut grouping::Grouped,
) -> Result<(), ParamsError> {
    let columns = dependency::real_columns(model, n_ids, 6);
    let basis: Vec<&Vec<f64>> = kept.iter().map(|&id| &columns[usize::from(id)]).collect();
    let ring = &model.chain.ring;
    for &e in dependent {
        let (beta, residual) = dependency::solve(&basis, &columns[usize::from(e)]);
        if residual > 1e-9 {
            return Err(ParamsError::Ungrouped {
                robot: robot.name.clone(),
                params: vec![standard::name(e)],
            });
        }
        let scale = beta.iter().fold(0.0_f64, |m, b| m.max(b.abs()));
        let rel_e = grouped.relations[usize::from(e)].clone();
        for (&k, &b) in kept.iter().zip(&beta) {
            // coefficients that are zero up to round-off are zero: the support is exact
            if b.abs() > 1e-10 * scale {
                let term = ring.mul(
                    &rel_e,
                    &Poly::coef(crate::symbolic::Coef::new(b, modp::from_f64(b))),
                );
                let i = usize::from(k);
                grouped.relations[i] = grouped.relations[i].add(&term);
            }
        }
        grouped.eliminated.insert(e);
    }
    Ok(())
}

fn appearing_params(model: &Model) -> BTreeSet<ParamId> {
    model
        .components()
        .iter()
        .flat_map(|(_, p)| p.terms().iter().map(|(m, _)| m.param))
        .collect()
}

/// Rows of the evaluation matrix: every component at `samples` random points.
fn evaluation_rows(model: &Model, samples: usize) -> Vec<Vec<u64>> {
    let n_ids = model.dof() * standard::PER_LINK;
    let mut rng = modp::Rng::new(0x5EED_0FBA_5E00);
    let mut rows = Vec::new();
    for _ in 0..samples {
        let point = modp::random_point(&model.chain.vars, &mut rng);
        for (_, poly) in model.components() {
            let mut row = vec![0u64; n_ids];
            modp::accumulate_columns(poly, &point, &mut row);
            rows.push(row);
        }
    }
    rows
}

/// Identified base values from the file: every name must be a base parameter, and every
/// base parameter must have a value.
fn assign_given_values(
    robot: &Robot,
    given: &BTreeMap<String, f64>,
    params: &mut [BaseParameter],
) -> Result<(), RobotError> {
    let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
    for key in given.keys() {
        if !names.contains(&key.as_str()) {
            return Err(RobotError::new(
                &robot.source,
                format!("base_parameters.{key}"),
                format!(
                    "unknown base parameter; the base parameters of this robot are {}",
                    names.join(", ")
                ),
            ));
        }
    }
    for p in params.iter_mut() {
        match given.get(&p.name) {
            Some(v) => p.value = *v,
            None => {
                return Err(RobotError::new(
                    &robot.source,
                    format!("base_parameters.{}", p.name),
                    "parameter has no value (every base parameter must be given)",
                ))
            }
        }
    }
    Ok(())
}
