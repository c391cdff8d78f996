//! The image's values against the exact model in `f64`, within the module's bounds.

use std::collections::BTreeMap;

use dynsimp_firmware::states::State;

use super::Values;

type Vector<const N: usize> = [f64; N];

/// A robot's exact model (`exact`, `f64`) and the top level's box test.
pub struct Exact<const N: usize> {
    pub robot: &'static str,
    pub torque: fn(&Vector<N>, &Vector<N>, &Vector<N>) -> Vector<N>,
    pub mass_matrix: fn(&Vector<N>) -> [Vector<N>; N],
    pub h_vector: fn(&Vector<N>, &Vector<N>) -> Vector<N>,
    pub gravity: fn(&Vector<N>) -> Vector<N>,
    pub forward_dynamics: fn(&Vector<N>, &Vector<N>, &Vector<N>) -> Option<Vector<N>>,
    /// exact (the top level's Jacobian has no simplification)
    pub jacobian: fn(&Vector<N>) -> [Vector<N>; 6],
    pub in_box: fn(&Vector<N>, &Vector<N>, &Vector<N>) -> bool,
    /// the top level's guaranteed bound on `|q̈ − q̈_s|` at a state (exact arithmetic)
    pub forward_dynamics_bound: fn(&Vector<N>, &Vector<N>, &Vector<N>) -> Option<Vector<N>>,
}

/// The bounds of the module the image evaluated.
pub struct Bounds<const N: usize> {
    pub torque: Vector<N>,
    pub mass_matrix: [Vector<N>; N],
    pub h_vector: Vector<N>,
    pub gravity: Vector<N>,
    /// the `f32` module (its Jacobian and forward dynamics have no stated bound)
    pub single: bool,
}

/// The `f32` Jacobian against the exact one: no bound is stated, so a tolerance of 64 units
/// in the last place of the output's largest entry (its entries are sums of a few products
/// of sines and lengths).
const JACOBIAN_F32_ROUNDING: f64 = 64.0 * f32::EPSILON as f64;

/// The top level's bounds are for exact arithmetic ("evaluating in f64 adds rounding of
/// order 1e-16 relative"): both evaluations' rounding, as 64 units in the last place of the
/// output's largest entry, comes on top.
const F64_ROUNDING: f64 = 64.0 * f64::EPSILON;

/// The largest error relative to its bound, per (robot, function), and what failed.
#[derive(Debug, Default)]
pub struct Summary {
    /// (robot, function) -> (largest |error| / bound, values compared)
    pub worst: BTreeMap<(String, String), (f64, usize)>,
    /// (robot, function) -> largest |error| where no bound is asserted
    pub reported: BTreeMap<(String, String), f64>,
    pub states_inside: usize,
    pub states_outside: usize,
    pub failures: Vec<String>,
}

impl Summary {
    fn record(&mut self, robot: &str, function: &str, error: f64, bound: f64) -> bool {
        let ratio = if error == 0.0 { 0.0 } else { error / bound };
        let entry = self
            .worst
            .entry((robot.to_string(), function.to_string()))
            .or_insert((0.0, 0));
        entry.1 += 1;
        if ratio > entry.0 || ratio.is_nan() {
            entry.0 = ratio;
        }
        error <= bound
    }

    pub fn print(&self) {
        println!(
            "states: {} inside the box, {} outside; largest |error| / bound against `exact`:",
            self.states_inside, self.states_outside
        );
        for ((robot, function), (ratio, n)) in &self.worst {
            println!("  {robot:16} {function:26} {ratio:.4}  ({n} values)");
        }
        for ((robot, function), error) in &self.reported {
            println!("  {robot:16} {function:26} largest |error| {error:.3e} (reported, no bound)");
        }
        for f in self.failures.iter().take(30) {
            println!("  FAILED: {f}");
        }
        if self.failures.len() > 30 {
            println!("  ... {} failures in all", self.failures.len());
        }
    }
}

/// Checks one vector (or flattened matrix) of the image against the reference, within
/// `bound` plus `rounding` times the largest |entry| of `exact`.
fn check_values(
    summary: &mut Summary,
    at: (&str, usize, &str),
    image: &[f64],
    exact: &[f64],
    bound: &[f64],
    rounding: f64,
) {
    let (robot, state, function) = at;
    let scale = exact.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if image.len() != exact.len() {
        summary.failures.push(format!(
            "{robot} {state} {function}: {} values, {} expected",
            image.len(),
            exact.len()
        ));
        return;
    }
    for (k, ((x, e), b)) in image.iter().zip(exact).zip(bound).enumerate() {
        let error = (x - e).abs();
        let b = b + rounding * scale;
        if !summary.record(robot, function, error, b) {
            summary.failures.push(format!(
                "{robot} {state} {function}[{k}]: {x:e} against exact {e:e}: |error| {error:e} > {b:e}"
            ));
        }
    }
}

fn vector<const N: usize>(x: &[f64]) -> Option<Vector<N>> {
    x.try_into().ok()
}

/// Checks one robot's values in `values` at `states` (in `f64`, exactly the image's inputs).
pub fn check_robot<const N: usize>(
    values: &Values,
    states: &[State<f64, N>],
    exact: &Exact<N>,
    bounds: &Bounds<N>,
    summary: &mut Summary,
) {
    let robot = exact.robot;
    let get = |state: usize, function: &str| {
        values.get(&(robot.to_string(), state, function.to_string()))
    };
    for (i, s) in states.iter().enumerate() {
        let (q, qd, qdd) = (&s.q, &s.qd, &s.qdd);
        // in_box, at every state
        let expected = if s.inside { 1.0 } else { 0.0 };
        match get(i, "in_box") {
            Some(Some(v)) if v.as_slice() == [expected] => {}
            other => summary.failures.push(format!(
                "{robot} {i} in_box: {other:?} from the image, {} expected",
                s.inside
            )),
        }
        if (exact.in_box)(q, qd, qdd) != s.inside {
            summary.failures.push(format!(
                "{robot} {i}: built {} the box, but the host's in_box says {}",
                if s.inside { "inside" } else { "outside" },
                !s.inside
            ));
        }
        if !s.inside {
            summary.states_outside += 1;
            continue;
        }
        summary.states_inside += 1;
        let mut value = |function: &str| match get(i, function) {
            Some(Some(v)) => Some(v.clone()),
            _ => {
                summary
                    .failures
                    .push(format!("{robot} {i} {function}: no values from the image"));
                None
            }
        };
        let (torque, m, h, mh, g, j, fd) = (
            value("torque"),
            value("mass_matrix"),
            value("h_vector"),
            value("mass_matrix_and_h_vector"),
            value("gravity"),
            value("jacobian"),
            value("forward_dynamics"),
        );
        let exact_m = (exact.mass_matrix)(q);
        let exact_h = (exact.h_vector)(q, qd);
        let m_bound = bounds.mass_matrix.as_flattened();
        let rounding = if bounds.single { 0.0 } else { F64_ROUNDING };
        if let Some(t) = &torque {
            check_values(summary, (robot, i, "torque"), t, &(exact.torque)(q, qd, qdd), &bounds.torque, rounding);
        }
        if let Some(m) = &m {
            check_values(summary, (robot, i, "mass_matrix"), m, exact_m.as_flattened(), m_bound, rounding);
        }
        if let Some(h) = &h {
            check_values(summary, (robot, i, "h_vector"), h, &exact_h, &bounds.h_vector, rounding);
        }
        if let Some(mh) = &mh {
            let (m_part, h_part) = mh.split_at(mh.len().min(N * N));
            check_values(summary, (robot, i, "mass_matrix_and_h_vector"), m_part, exact_m.as_flattened(), m_bound, rounding);
            check_values(summary, (robot, i, "mass_matrix_and_h_vector"), h_part, &exact_h, &bounds.h_vector, rounding);
        }
        if let Some(g) = &g {
            check_values(summary, (robot, i, "gravity"), g, &(exact.gravity)(q), &bounds.gravity, rounding);
        }
        if let Some(j) = &j {
            let exact_j = (exact.jacobian)(q);
            let exact_j = exact_j.as_flattened();
            // the f64 Jacobian is the exact one itself: it must come out equal
            let tolerance = if bounds.single { JACOBIAN_F32_ROUNDING } else { 0.0 };
            let zero = vec![0.0; j.len()];
            check_values(summary, (robot, i, "jacobian"), j, exact_j, &zero, tolerance);
        }
        // forward dynamics at the image's own torques
        if let (Some(t), Some(fd)) = (torque.as_ref().and_then(|t| vector::<N>(t)), &fd) {
            let Some(exact_fd) = (exact.forward_dynamics)(q, qd, &t) else {
                summary.failures.push(format!("{robot} {i} forward_dynamics: exact has no solution"));
                continue;
            };
            let bound = (exact.forward_dynamics_bound)(q, qd, &t).unwrap_or([f64::INFINITY; N]);
            if bounds.single {
                let key = (robot.to_string(), "forward_dynamics".to_string());
                let worst = fd
                    .iter()
                    .zip(&exact_fd)
                    .fold(0.0f64, |a, (x, e)| a.max((x - e).abs()));
                let entry = summary.reported.entry(key).or_insert(0.0);
                *entry = entry.max(worst);
            } else {
                // the bound is for exact arithmetic; the solves' own rounding is of order
                // cond(M)·1e-16 relative: 1e-9 of the largest |q̈| covers cond(M) < 1e6
                check_values(summary, (robot, i, "forward_dynamics"), fd, &exact_fd, &bound, 1e-9);
            }
        }
    }
}
