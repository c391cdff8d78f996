//! Does the simplified model hold on a real motion (Section IV of the paper)? The full and
//! simplified `M`, `H` and `Γ = M q̈ + H` along a trajectory, their RMS errors, the largest
//! error seen next to the guaranteed bound, and a sweep over `k_t, k_p` with its Pareto front.
//!
//! # Formulas
//! For a component `x` (an entry `M_ij`, `H_i` or `Γ_i`) sampled at `t_1 … t_N`, full `x` and
//! simplified `x_s`:
//!
//! ```text
//! e_RMS(x) = 100 % · sqrt( Σ_t (x(t) − x_s(t))² ) / sqrt( Σ_t x(t)² )
//! ```
//!
//! (0 when `x` is identically zero along the trajectory). The global error of `M` is the same
//! ratio with both sums also running over all entries of the matrix, `Σ_t ‖M − M_s‖_F² /
//! Σ_t ‖M‖_F²` under the root (Frobenius norm: an off-diagonal entry counts twice, as it
//! appears twice in `M`); the global errors of `H` and `Γ` sum over their `n` entries. The
//! largest error of a component is `max_t |x(t) − x_s(t)|`; the guaranteed bound is the
//! interval enclosure of `x − x_s` over the simplification box, so it holds at every sample
//! that lies inside that box (positions for `M`; positions and velocities for `H`;
//! positions, velocities and accelerations for `Γ`).

use serde::Serialize;

use crate::emit::{emit, Context, EmitOptions, Form};
use crate::harmonic::{HarmonicForm, Split};
use crate::params::BaseModel;
use crate::robot::{Robot, StateBox};
use crate::simplify::{simplify, Reference, Simplified, Thresholds};
use crate::trajectory::{Inclusion, Trajectory};
use crate::triangle::packed_index;

/// Running sums `Σ w (x − x_s)²` and `Σ w x²` of an RMS error.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ErrorSums {
    /// `Σ w (x − x_s)²`.
    pub error: f64,
    /// `Σ w x²`.
    pub reference: f64,
}

impl ErrorSums {
    /// The sums of one series pair.
    pub fn of(full: &[f64], simplified: &[f64]) -> ErrorSums {
        let mut s = ErrorSums::default();
        s.add(full, simplified, 1.0);
        s
    }

    /// Adds a series pair with weight `w` (2 for an off-diagonal entry of a symmetric
    /// matrix).
    pub fn add(&mut self, full: &[f64], simplified: &[f64], w: f64) {
        for (x, y) in full.iter().zip(simplified) {
            self.error += w * (x - y) * (x - y);
            self.reference += w * x * x;
        }
    }

    /// `100 · sqrt(error / reference)`: 0 for an identically zero component with no error,
    /// infinite if a zero component has an error.
    pub fn percent(&self) -> f64 {
        if self.reference > 0.0 {
            100.0 * (self.error / self.reference).sqrt()
        } else if self.error == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    }
}

/// `e_RMS` in percent of one component (see the module's formulas).
pub fn rms_error_percent(full: &[f64], simplified: &[f64]) -> f64 {
    ErrorSums::of(full, simplified).percent()
}

/// One component along the trajectory, full and simplified.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Component name (`M21`, `H3`, `tau1`).
    pub name: String,
    /// Full model's value at every sample.
    pub full: Vec<f64>,
    /// Simplified model's value at every sample.
    pub simplified: Vec<f64>,
}

/// `M` (lower triangle, `M11, M21, M22, …`), `H` and `Γ` along a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Number of joints.
    pub dof: usize,
    /// `M` lower triangle, row by row.
    pub m: Vec<Series>,
    /// `H_1 … H_n`.
    pub h: Vec<Series>,
    /// `Γ_1 … Γ_n`, friction included.
    pub tau: Vec<Series>,
}

/// Harmonic forms flattened for fast evaluation at many states: the distinct frequencies
/// `k` and velocity monomials of all forms are evaluated once per state, and each form is a
/// list of `(frequency, monomial, A, B)` with `A = Σ value_p · cos-coefficient_p` and
/// `B = Σ value_p · sin-coefficient_p` over the pieces sharing that frequency and monomial,
/// so that the form's value is `Σ monomial · (A cos(k·q) + B sin(k·q))`. It is the same sum
/// as [`HarmonicForm::eval`], regrouped.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CompiledForms {
    /// Sparse `k` of every distinct frequency: `(joint, k_joint)`.
    freqs: Vec<Vec<(usize, f64)>>,
    /// Sparse exponents of every distinct monomial: `(slot, exponent)`.
    monos: Vec<Vec<(usize, i32)>>,
    forms: Vec<Vec<(u32, u32, f64, f64)>>,
}

impl CompiledForms {
    /// Compiles `forms` with the parameter values `values` (indexed by parameter id).
    pub fn new(forms: &[&HarmonicForm], values: &[f64]) -> CompiledForms {
        use std::collections::BTreeMap;
        let mut freq_ids: BTreeMap<Vec<i32>, u32> = BTreeMap::new();
        let mut mono_ids: BTreeMap<Vec<(usize, i32)>, u32> = BTreeMap::new();
        let mut compiled = Vec::with_capacity(forms.len());
        for form in forms {
            let mut acc: BTreeMap<(u32, u32), (f64, f64)> = BTreeMap::new();
            for term in &form.terms {
                let next = freq_ids.len() as u32;
                let f = *freq_ids.entry(term.k.clone()).or_insert(next);
                for p in &term.pieces {
                    let exps: Vec<(usize, i32)> = p
                        .factor
                        .exps
                        .iter()
                        .enumerate()
                        .filter(|(_, &e)| e > 0)
                        .map(|(s, &e)| (s, i32::from(e)))
                        .collect();
                    let next = mono_ids.len() as u32;
                    let m = *mono_ids.entry(exps).or_insert(next);
                    let v = values[usize::from(p.param)];
                    let e = acc.entry((f, m)).or_insert((0.0, 0.0));
                    e.0 += v * p.cos.value;
                    e.1 += v * p.sin.value;
                }
            }
            compiled.push(
                acc.into_iter()
                    .map(|((f, m), (a, b))| (f, m, a, b))
                    .collect(),
            );
        }
        let mut freqs = vec![Vec::new(); freq_ids.len()];
        for (k, id) in freq_ids {
            freqs[id as usize] = k
                .iter()
                .enumerate()
                .filter(|(_, &x)| x != 0)
                .map(|(j, &x)| (j, f64::from(x)))
                .collect();
        }
        let mut monos = vec![Vec::new(); mono_ids.len()];
        for (m, id) in mono_ids {
            monos[id as usize] = m;
        }
        CompiledForms {
            freqs,
            monos,
            forms: compiled,
        }
    }

    /// The forms' values at positions `q` and slot values `slots`
    /// ([`crate::model::Chain::slot_values`]), into `out`; `scratch` is reused between calls.
    pub fn eval_into(&self, q: &[f64], slots: &[f64], scratch: &mut Scratch, out: &mut [f64]) {
        scratch.sin.clear();
        scratch.cos.clear();
        for k in &self.freqs {
            let a: f64 = k.iter().map(|&(j, x)| x * q[j]).sum();
            let (s, c) = a.sin_cos();
            scratch.sin.push(s);
            scratch.cos.push(c);
        }
        scratch.mono.clear();
        for m in &self.monos {
            scratch
                .mono
                .push(m.iter().map(|&(s, e)| slots[s].powi(e)).product());
        }
        for (o, form) in out.iter_mut().zip(&self.forms) {
            let mut x = 0.0;
            for &(f, m, a, b) in form {
                let (f, m) = (f as usize, m as usize);
                x += scratch.mono[m] * (a * scratch.cos[f] + b * scratch.sin[f]);
            }
            *o = x;
        }
    }
}

/// Per-thread work space of [`CompiledForms::eval_into`].
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    sin: Vec<f64>,
    cos: Vec<f64>,
    mono: Vec<f64>,
}

/// Values of `forms` at every sample: `out[c][t]`. Samples are split over the available
/// cores.
pub fn eval_forms(base: &BaseModel, forms: &[&HarmonicForm], traj: &Trajectory) -> Vec<Vec<f64>> {
    let chain = &base.model.chain;
    let compiled = CompiledForms::new(forms, &base.values);
    let compiled = &compiled;
    let n = traj.len();
    let nf = forms.len();
    let threads = std::thread::available_parallelism()
        .map_or(1, |x| x.get())
        .clamp(1, 8)
        .min(n.max(1));
    let chunk = n.div_ceil(threads).max(1);
    // sample-major values, then transposed
    let mut flat = vec![0.0; n * nf];
    std::thread::scope(|scope| {
        for (c, part) in flat.chunks_mut(chunk * nf.max(1)).enumerate() {
            scope.spawn(move || {
                let mut scratch = Scratch::default();
                for (r, row) in part.chunks_mut(nf.max(1)).enumerate() {
                    let i = c * chunk + r;
                    let slots = chain.slot_values(&traj.q[i], &traj.qd[i]);
                    compiled.eval_into(&traj.q[i], &slots, &mut scratch, row);
                }
            });
        }
    });
    (0..nf)
        .map(|c| (0..n).map(|i| flat[i * nf + c]).collect())
        .collect()
}

/// `Γ_i(t) = Σ_j M_ij(t) q̈_j(t) + H_i(t) + F_fr,i(q̇(t))` from `M` (lower triangle) and `H`
/// values and the friction.
fn torque(
    dof: usize,
    m: &[Vec<f64>],
    h: &[Vec<f64>],
    traj: &Trajectory,
    friction: &dyn Fn(&[f64]) -> Vec<f64>,
) -> Vec<Vec<f64>> {
    let fr: Vec<Vec<f64>> = (0..traj.len()).map(|t| friction(&traj.qd[t])).collect();
    (0..dof)
        .map(|i| {
            (0..traj.len())
                .map(|t| {
                    let mut x = h[i][t] + fr[t][i];
                    for j in 0..dof {
                        x += m[packed_index(i, j)][t] * traj.qdd[t][j];
                    }
                    x
                })
                .collect()
        })
        .collect()
}

/// The full model's `M` and `H` values along a trajectory (shared by every point of a sweep).
#[derive(Debug, Clone, PartialEq)]
pub struct FullValues {
    /// Number of joints.
    pub dof: usize,
    /// Component names (`M11, M21, …, H1, …`), in the order of `values`.
    pub names: Vec<String>,
    /// `M` lower triangle then `H`, `values[c][t]`.
    pub values: Vec<Vec<f64>>,
}

impl FullValues {
    /// The full `M` and `H` of `s` (its components' compressed forms) along `traj`.
    pub fn new(base: &BaseModel, s: &Simplified, traj: &Trajectory) -> FullValues {
        let forms: Vec<&HarmonicForm> = s.components().map(|c| &c.compressed).collect();
        FullValues {
            dof: s.dof,
            names: s.components().map(|c| c.name.clone()).collect(),
            values: eval_forms(base, &forms, traj),
        }
    }
}

/// Full and simplified `M`, `H` and `Γ` along `traj`.
pub fn evaluate(base: &BaseModel, s: &Simplified, traj: &Trajectory) -> Evaluation {
    evaluate_with(&FullValues::new(base, s, traj), base, s, traj)
}

/// As [`evaluate`], with the full model's values already computed.
pub fn evaluate_with(
    full: &FullValues,
    base: &BaseModel,
    s: &Simplified,
    traj: &Trajectory,
) -> Evaluation {
    let forms: Vec<&HarmonicForm> = s.components().map(|c| &c.simplified).collect();
    let simp = eval_forms(base, &forms, traj);
    let n = s.dof;
    let nm = n * (n + 1) / 2;
    let (fm, fh) = full.values.split_at(nm);
    let (sm, sh) = simp.split_at(nm);
    let tf = torque(n, fm, fh, traj, &|qd| base.friction_torque(qd));
    let ts = torque(n, sm, sh, traj, &|qd| {
        crate::simplify::friction::simplified_torque(base, s, qd)
    });
    let series = |names: &[String], f: &[Vec<f64>], g: &[Vec<f64>]| -> Vec<Series> {
        names
            .iter()
            .zip(f.iter().zip(g))
            .map(|(name, (a, b))| Series {
                name: name.clone(),
                full: a.clone(),
                simplified: b.clone(),
            })
            .collect()
    };
    let tau_names: Vec<String> = (1..=n).map(|i| format!("tau{i}")).collect();
    Evaluation {
        dof: n,
        m: series(&full.names[..nm], fm, sm),
        h: series(&full.names[nm..], fh, sh),
        tau: series(&tau_names, &tf, &ts),
    }
}

/// Relative rounding allowed when checking a largest error against its bound: the bound is
/// exact arithmetic's, the two models are evaluated in `f64` with their sums in different
/// orders (a component whose dropped parameters are all zero has a bound of 0 and an error of
/// a few ulps).
pub const ROUNDING: f64 = 1e-9;

/// One component's errors along the trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComponentErrors {
    /// Component name.
    pub name: String,
    /// `e_RMS` (%).
    pub rms_error_percent: f64,
    /// `max_t |x − x_s|`.
    pub max_error: f64,
    /// Time of the largest error (s).
    pub max_error_t: f64,
    /// The guaranteed bound on `|x − x_s|` over the simplification box.
    pub bound: f64,
    /// Whether the trajectory stays where the bound holds (see the module's doc).
    pub bound_applies: bool,
    /// `max_error ≤ bound` up to the rounding of evaluating both models in floating point
    /// ([`ROUNDING`] relative to the component's size); `None` where the bound does not
    /// apply.
    pub within_bound: Option<bool>,
    /// `sqrt(mean x²)`, the component's size along the trajectory.
    pub rms_value: f64,
    /// `max_t |x|`.
    pub max_value: f64,
}

/// The global RMS errors (%) of `M`, `H` and `Γ`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Global {
    /// `e_RMS` of `M` (Frobenius).
    #[serde(rename = "M")]
    pub m: f64,
    /// `e_RMS` of `H`.
    #[serde(rename = "H")]
    pub h: f64,
    /// `e_RMS` of `Γ`.
    pub tau: f64,
}

/// Everything measured along one trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Validation {
    /// Number of samples.
    pub samples: usize,
    /// Duration of the trajectory (s).
    pub duration: f64,
    /// `M` lower triangle (`M11, M21, M22, …`).
    #[serde(rename = "M")]
    pub m: Vec<ComponentErrors>,
    /// `H_1 … H_n`.
    #[serde(rename = "H")]
    pub h: Vec<ComponentErrors>,
    /// `Γ_1 … Γ_n`.
    pub tau: Vec<ComponentErrors>,
    /// Global RMS errors of `M`, `H` and `Γ`.
    pub global: Global,
    /// Where the trajectory leaves the simplification box, if it does.
    pub inside_box: Inclusion,
}

fn component_errors(s: &Series, t: &[f64], bound: f64, bound_applies: bool) -> ComponentErrors {
    let mut max_error: f64 = 0.0;
    let mut at = 0;
    let mut max_value: f64 = 0.0;
    let mut sq = 0.0;
    for (k, (x, y)) in s.full.iter().zip(&s.simplified).enumerate() {
        let e = (x - y).abs();
        if e > max_error {
            max_error = e;
            at = k;
        }
        max_value = max_value.max(x.abs());
        sq += x * x;
    }
    let within_bound = bound_applies.then_some(max_error <= bound + ROUNDING * max_value);
    ComponentErrors {
        within_bound,
        name: s.name.clone(),
        rms_error_percent: rms_error_percent(&s.full, &s.simplified),
        max_error,
        max_error_t: t.get(at).copied().unwrap_or(0.0),
        bound,
        bound_applies,
        rms_value: if s.full.is_empty() {
            0.0
        } else {
            (sq / s.full.len() as f64).sqrt()
        },
        max_value,
    }
}

/// Global RMS errors of an evaluation (Frobenius for `M`).
pub fn global_errors(e: &Evaluation) -> Global {
    let mut m = ErrorSums::default();
    for i in 0..e.dof {
        for j in 0..=i {
            let c = &e.m[packed_index(i, j)];
            m.add(&c.full, &c.simplified, if i == j { 1.0 } else { 2.0 });
        }
    }
    let sum = |v: &[Series]| {
        let mut s = ErrorSums::default();
        for c in v {
            s.add(&c.full, &c.simplified, 1.0);
        }
        s.percent()
    };
    Global {
        m: m.percent(),
        h: sum(&e.h),
        tau: sum(&e.tau),
    }
}

impl Validation {
    /// The errors of `e` (an evaluation of `s` along `traj`); `state_box` is the box `s` was
    /// simplified over.
    pub fn new(
        e: &Evaluation,
        s: &Simplified,
        state_box: &StateBox,
        traj: &Trajectory,
    ) -> Validation {
        let m: Vec<f64> = s.m.iter().map(|c| c.error_bound()).collect();
        let h: Vec<f64> = s.h.iter().map(|c| c.error_bound()).collect();
        Validation::with_bounds(e, [&m, &h, &s.tau_bounds], state_box, traj)
    }

    /// The errors of `e` against the bounds of the form it evaluated (`M` lower triangle,
    /// `H`, `Γ`), guaranteed over `state_box`.
    pub fn with_bounds(
        e: &Evaluation,
        bounds: [&[f64]; 3],
        state_box: &StateBox,
        traj: &Trajectory,
    ) -> Validation {
        let inside = traj.inclusion(state_box);
        let (pm, ph, pt) = (
            inside.positions_inside(),
            inside.velocities_inside(),
            inside.all_inside(),
        );
        let errors = |series: &[Series], bounds: &[f64], applies: bool| -> Vec<ComponentErrors> {
            series
                .iter()
                .zip(bounds)
                .map(|(x, &b)| component_errors(x, &traj.t, b, applies))
                .collect()
        };
        Validation {
            samples: traj.len(),
            duration: traj.duration(),
            m: errors(&e.m, bounds[0], pm),
            h: errors(&e.h, bounds[1], ph),
            tau: errors(&e.tau, bounds[2], pt),
            global: global_errors(e),
            inside_box: inside,
        }
    }
}

/// Evaluates `s` along `traj` and measures its errors.
pub fn validate(
    base: &BaseModel,
    s: &Simplified,
    state_box: &StateBox,
    traj: &Trajectory,
) -> (Evaluation, Validation) {
    let e = evaluate(base, s, traj);
    let v = Validation::new(&e, s, state_box, traj);
    (e, v)
}

/// Operation counts of the simplified functions emitted in harmonic form (the paper's form,
/// whose cost the thresholds change): `mul + add`, and the sines and cosines of `Γ_s`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct OpCounts {
    /// `M_s`.
    pub mass_matrix: usize,
    /// `H_s`.
    pub h_vector: usize,
    /// `Γ_s`.
    pub torque: usize,
    /// Sines and cosines evaluated by `Γ_s`.
    pub torque_trig: usize,
}

/// Term totals of a simplified model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct TermTotals {
    /// Terms of `M_s` (lower triangle).
    #[serde(rename = "M")]
    pub m: usize,
    /// Terms of `H_s`.
    #[serde(rename = "H")]
    pub h: usize,
    /// `m + h`.
    pub total: usize,
}

/// One `(k_t, k_p)` of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// `k_t` (a fraction: 0.01 is 1 %).
    pub kt: f64,
    /// `k_p` (a fraction).
    pub kp: f64,
    /// Term totals of the simplified model.
    pub terms: TermTotals,
    /// Operation counts of the emitted code, when the sweep counted them.
    pub ops: Option<OpCounts>,
    /// Global RMS errors (%) along the trajectory.
    pub global: Global,
    /// The largest guaranteed bound on `|Γ_i − Γ_s,i|`.
    pub max_tau_bound: f64,
    /// Parameters of `M` that no kept term of `M_s` holds (names).
    pub negligible_m: Vec<String>,
    /// Parameters of `H` that no kept term of `H_s` holds (names).
    pub negligible_h: Vec<String>,
    /// On the Pareto front of (cost, global `e_RMS(Γ)`).
    pub pareto: bool,
}

impl SweepPoint {
    /// The cost the front is taken over: the operations of `Γ_s` emitted in harmonic form if
    /// counted, else the term total.
    pub fn cost(&self) -> usize {
        self.ops.map_or(self.terms.total, |o| o.torque)
    }
}

/// What a sweep runs over.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// The `k_t` values (fractions).
    pub kt: Vec<f64>,
    /// The `k_p` values (fractions).
    pub kp: Vec<f64>,
    /// The reference `g` of Eq. (16).
    pub g: Reference,
    /// What one term of `H` holds.
    pub split: Split,
    /// Also emit each simplified model and count its operations.
    pub ops: bool,
}

impl Default for SweepOptions {
    /// `k_t ∈ {1, 2, 3, 5, 8 %}`, `k_p ∈ {1, 3, 5 %}`, the paper's `g` and split, ops counted.
    fn default() -> Self {
        SweepOptions {
            kt: vec![0.01, 0.02, 0.03, 0.05, 0.08],
            kp: vec![0.01, 0.03, 0.05],
            g: Reference::Max,
            split: Split::Paper,
            ops: true,
        }
    }
}

/// The result of a sweep: its points, row-major in `k_t` then `k_p`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sweep {
    /// `"ops"` (operations of `Γ_s` emitted in harmonic form) or `"terms"` (term total of `M`
    /// and `H`).
    pub cost: &'static str,
    /// One per `(k_t, k_p)`.
    pub points: Vec<SweepPoint>,
}

/// `true` for the points `(cost, error)` that no other point dominates (no worse in both,
/// better in one). Both are minimised.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<bool> {
    points
        .iter()
        .map(|&(c, e)| {
            !points
                .iter()
                .any(|&(c2, e2)| c2 <= c && e2 <= e && (c2 < c || e2 < e))
        })
        .collect()
}

/// What every point of a sweep is simplified and measured with.
pub struct SweepInput<'a> {
    /// The robot.
    pub robot: &'a Robot,
    /// Its model in base parameters.
    pub base: &'a BaseModel,
    /// The box the model is simplified over.
    pub state_box: &'a StateBox,
    /// The box's name (`workspace`, …).
    pub box_name: &'a str,
    /// The motion the errors are measured along.
    pub traj: &'a Trajectory,
    /// The full model's values along `traj`.
    pub full: &'a FullValues,
}

/// Simplifies the base model over the box for every `(k_t, k_p)` of `options`, measures each
/// along the motion against the full values, and marks the Pareto front. The pairs run in
/// parallel on the available cores; `progress` is called with `(done, total)` after each.
pub fn sweep(
    input: &SweepInput,
    options: &SweepOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Sweep {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let pairs: Vec<(f64, f64)> = options
        .kt
        .iter()
        .flat_map(|&kt| options.kp.iter().map(move |&kp| (kt, kp)))
        .collect();
    let total = pairs.len();
    let done = AtomicUsize::new(0);
    let mut points = crate::parallel::map_in_order(&pairs, |&(kt, kp)| {
        let point = sweep_point(input, options, kt, kp);
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
        point
    });
    let xy: Vec<(f64, f64)> = points
        .iter()
        .map(|p| (p.cost() as f64, p.global.tau))
        .collect();
    for (p, on) in points.iter_mut().zip(pareto_front(&xy)) {
        p.pareto = on;
    }
    Sweep {
        cost: if options.ops { "ops" } else { "terms" },
        points,
    }
}

fn sweep_point(input: &SweepInput, options: &SweepOptions, kt: f64, kp: f64) -> SweepPoint {
    let SweepInput {
        robot,
        base,
        state_box,
        box_name,
        traj,
        full,
    } = *input;
    let th = Thresholds {
        kt,
        kp,
        g: options.g,
        split: options.split,
    };
    let s = simplify(base, state_box, box_name, th);
    let e = evaluate_with(full, base, &s, traj);
    let ops = options.ops.then(|| {
        let emitted = emit(
            &Context::new(robot, base, &s),
            EmitOptions {
                full: false,
                coriolis: false,
                f32: false,
                form: Form::Harmonic,
                fma: false,
                lanes: None,
            },
        );
        let o = &emitted.simplified_ops;
        OpCounts {
            mass_matrix: o.mass_matrix.total(),
            h_vector: o.h_vector.total(),
            torque: o.torque.total(),
            torque_trig: o.torque.trig,
        }
    });
    let m: usize = s.m.iter().map(|c| c.simplified.len()).sum();
    let h: usize = s.h.iter().map(|c| c.simplified.len()).sum();
    let names = |ids: &[u16]| ids.iter().map(|&id| base.param_name(id)).collect();
    SweepPoint {
        kt,
        kp,
        terms: TermTotals { m, h, total: m + h },
        ops,
        global: global_errors(&e),
        max_tau_bound: s.tau_bounds.iter().copied().fold(0.0, f64::max),
        negligible_m: names(&s.negligible_m),
        negligible_h: names(&s.negligible_h),
        pareto: false,
    }
}
