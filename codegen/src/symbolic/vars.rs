//! The variables a model's polynomials are written in, and their names.
//!
//! Every variable is one exponent slot of a [`Mono`](super::Mono). A revolute joint's sine
//! and cosine take two adjacent slots and obey `s² + c² = 1`, which the canonical form uses
//! to keep every cosine exponent ≤ 1. Geometric constants are not variables: they are
//! numbers inside the coefficients (see [`Coef`](super::Coef)).

use super::mono::MAX_SLOTS;

/// What a slot stands for.
#[derive(Debug, Clone, PartialEq)]
pub enum VarKind {
    /// `sin(q_j)` of revolute joint `j` (0-based); the next slot is its cosine.
    JointSin(usize),
    /// `cos(q_j)`.
    JointCos(usize),
    /// The position `q_j` of prismatic joint `j`.
    JointPos(usize),
    /// The velocity `q̇_j`.
    JointVel(usize),
}

/// One variable: what it stands for and its printed name.
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    /// What the variable stands for.
    pub kind: VarKind,
    /// Printed name: `s3`, `c3`, `qd2`, `q7`.
    pub name: String,
}

/// Too many variables for the fixed-width monomial.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the model needs more than {MAX_SLOTS} symbolic variables (joint sines, cosines, positions, velocities)")]
pub struct TooManyVariables;

/// The table of variables of one model, in slot order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Vars {
    vars: Vec<Var>,
}

impl Vars {
    /// An empty table.
    pub fn new() -> Self {
        Vars::default()
    }

    /// Number of variables (slots in use).
    pub fn len(&self) -> usize {
        self.vars.len()
    }

    /// Whether there are no variables.
    pub fn is_empty(&self) -> bool {
        self.vars.is_empty()
    }

    /// The variable at `slot`.
    pub fn get(&self, slot: usize) -> &Var {
        &self.vars[slot]
    }

    /// Every variable with its slot, in slot order.
    pub fn iter(&self) -> impl Iterator<Item = (usize, &Var)> {
        self.vars.iter().enumerate()
    }

    fn push(&mut self, var: Var) -> Result<usize, TooManyVariables> {
        if self.vars.len() >= MAX_SLOTS {
            return Err(TooManyVariables);
        }
        self.vars.push(var);
        Ok(self.vars.len() - 1)
    }

    /// Adds the pair `(s_j, c_j)` of revolute joint `j`; returns the sine's slot.
    pub fn add_joint_angle(&mut self, joint: usize) -> Result<usize, TooManyVariables> {
        if self.vars.len() + 2 > MAX_SLOTS {
            return Err(TooManyVariables);
        }
        let n = joint + 1;
        let s = self.push(Var {
            kind: VarKind::JointSin(joint),
            name: format!("s{n}"),
        })?;
        self.push(Var {
            kind: VarKind::JointCos(joint),
            name: format!("c{n}"),
        })?;
        Ok(s)
    }

    /// Adds the position `q_j` of prismatic joint `j` (0-based); returns its slot.
    pub fn add_joint_position(&mut self, joint: usize) -> Result<usize, TooManyVariables> {
        self.push(Var {
            kind: VarKind::JointPos(joint),
            name: format!("q{}", joint + 1),
        })
    }

    /// Adds the velocity `q̇_j` of joint `j` (0-based); returns its slot.
    pub fn add_joint_velocity(&mut self, joint: usize) -> Result<usize, TooManyVariables> {
        self.push(Var {
            kind: VarKind::JointVel(joint),
            name: format!("qd{}", joint + 1),
        })
    }

    /// True if `slot` is the sine of a pair (its cosine is `slot + 1`).
    pub fn is_pair_sine(&self, slot: usize) -> bool {
        matches!(self.vars[slot].kind, VarKind::JointSin(_))
    }

    /// Slots of the sines of all pairs (the canonical reduction works on these).
    pub fn pair_sines(&self) -> Vec<usize> {
        (0..self.vars.len())
            .filter(|&s| self.is_pair_sine(s))
            .collect()
    }
}
