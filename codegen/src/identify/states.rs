//! Joint positions, velocities and accelerations estimated from the measurements: the
//! positions filtered by the zero-phase low-pass filter and differentiated by five-point
//! differences, or, when the file has velocities, the filtered velocities and their
//! derivative.

use super::data::Measurements;
use super::derivative::{derivative, second_derivative, STENCIL_HALF_WIDTH};
use super::filter::ZeroPhaseLowPass;

/// Estimated joint states over the samples `first .. first + len` of the measurements,
/// stored sample by sample (`q[i * dof + j]` is joint `j` at sample `first + i`).
#[derive(Debug, Clone)]
pub(crate) struct JointStates {
    pub dof: usize,
    pub first: usize,
    pub len: usize,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
}

impl JointStates {
    /// The state vectors at sample `first + i`.
    pub fn at(&self, i: usize) -> (&[f64], &[f64], &[f64]) {
        let r = i * self.dof..(i + 1) * self.dof;
        (&self.q[r.clone()], &self.qd[r.clone()], &self.qdd[r])
    }
}

/// The states of the measurements `m` (with `m.dof()` joints on every sample, as checked by
/// the caller), dropping `edge` samples at each end, where the filter's end effects are
/// (at least the derivative stencil's half-width). Empty when nothing is left.
pub(crate) fn joint_states(
    m: &Measurements,
    filter: &ZeroPhaseLowPass,
    edge: usize,
    h: f64,
) -> JointStates {
    let (n, dof) = (m.len(), m.dof());
    let edge = edge.max(STENCIL_HALF_WIDTH);
    let len = n.saturating_sub(2 * edge);
    let mut states = JointStates {
        dof,
        first: edge,
        len,
        q: vec![0.0; len * dof],
        qd: vec![0.0; len * dof],
        qdd: vec![0.0; len * dof],
    };
    if len == 0 {
        return states;
    }
    // positions, then velocities when measured, as columns filtered in one sweep
    let velocities = m.qd.as_ref().filter(|qd| qd.len() == n);
    let columns = if velocities.is_some() { 2 * dof } else { dof };
    let mut signals = Vec::with_capacity(n * columns);
    for i in 0..n {
        signals.extend_from_slice(&m.q[i]);
        if let Some(qd) = velocities {
            signals.extend_from_slice(&qd[i]);
        }
    }
    filter.filter_columns(&mut signals, columns);
    let column =
        |c: usize| -> Vec<f64> { signals.iter().skip(c).step_by(columns).copied().collect() };
    // the derivatives' output k is sample k + 2: sample `edge + i` is output `edge − 2 + i`
    let offset = edge - STENCIL_HALF_WIDTH;
    for j in 0..dof {
        let q = column(j);
        let (qd, qdd) = if velocities.is_some() {
            let v = column(dof + j);
            let a = derivative(&v, h);
            (v[STENCIL_HALF_WIDTH..].to_vec(), a)
        } else {
            (derivative(&q, h), second_derivative(&q, h))
        };
        for i in 0..len {
            states.q[i * dof + j] = q[edge + i];
            states.qd[i * dof + j] = qd[offset + i];
            states.qdd[i * dof + j] = qdd[offset + i];
        }
    }
    states
}
