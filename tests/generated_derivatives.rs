//! The emitted derivatives (`torque_derivatives`, `gravity_derivative`,
//! `forward_dynamics_derivatives`) of every robot of `robots/`, against the numeric reference
//! differentiated by dual numbers (`tests/common/reference.rs`, which shares no code with the
//! generator), at random states of each robot's workspace box:
//!
//! - `exact::…` equals the reference to 1e-12 relative (the largest difference over a
//!   matrix divided by its largest entry; for the forward dynamics, `1e-15 κ(M)` where that
//!   is larger: the inverse multiplies rounding by up to the condition number of `M`);
//! - the top level stays within `TORQUE_DERIVATIVES_ERROR_BOUND` and
//!   `GRAVITY_DERIVATIVE_ERROR_BOUND`, plus the f64 rounding of both evaluations;
//! - `f32::…` stays within its own `TORQUE_DERIVATIVES_ERROR_BOUND` and
//!   `GRAVITY_DERIVATIVE_ERROR_BOUND` (the top level's plus the forward error analysis of its
//!   single-precision rounding); its forward dynamics, which states no bound, within
//!   [`F32_ROUNDING`] of the matrix's largest entry;
//! - in `exact` and `f32`, `∂q̈/∂(q, q̇) = −M⁻¹ ∂Γ/∂(q, q̇)` at the module's own forward
//!   dynamics (`Γ` fixed), and the `M⁻¹` returned is the inverse of the module's
//!   `mass_matrix`, to the module's rounding times `κ(M)` (`f32`'s `M_s` is simplified, so its
//!   `M⁻¹` is checked through this identity, not against the reference); the top level's
//!   `forward_dynamics_derivatives` is `exact`'s, bit for bit.

mod common;

use std::path::Path;

use common::reference;
use common::{random_state, relative_difference};
use dynsimp_codegen::robot::Robot;
use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::SeedableRng;

type Mat<const N: usize> = [[f64; N]; N];
type Mat32<const N: usize> = [[f32; N]; N];
type Vector<const N: usize> = [f64; N];
type Vector32<const N: usize> = [f32; N];

/// `(∂q̈/∂q, ∂q̈/∂q̇, M⁻¹)`, what `forward_dynamics_derivatives` returns where it solves.
type ForwardDerivatives<M> = Option<(M, M, M)>;

/// The f64 functions of one module (top level or `exact`).
#[derive(Clone, Copy)]
struct Functions<const N: usize> {
    torque_derivatives: fn(&Vector<N>, &Vector<N>, &Vector<N>) -> (Mat<N>, Mat<N>),
    gravity_derivative: fn(&Vector<N>) -> Mat<N>,
    forward_dynamics: fn(&Vector<N>, &Vector<N>, &Vector<N>) -> Option<Vector<N>>,
    forward_dynamics_derivatives:
        fn(&Vector<N>, &Vector<N>, &Vector<N>) -> ForwardDerivatives<Mat<N>>,
    mass_matrix: fn(&Vector<N>) -> Mat<N>,
}

/// The same in single precision (`f32::…`).
#[derive(Clone, Copy)]
struct Functions32<const N: usize> {
    torque_derivatives: fn(&Vector32<N>, &Vector32<N>, &Vector32<N>) -> (Mat32<N>, Mat32<N>),
    gravity_derivative: fn(&Vector32<N>) -> Mat32<N>,
    forward_dynamics: fn(&Vector32<N>, &Vector32<N>, &Vector32<N>) -> Option<Vector32<N>>,
    forward_dynamics_derivatives:
        fn(&Vector32<N>, &Vector32<N>, &Vector32<N>) -> ForwardDerivatives<Mat32<N>>,
    mass_matrix: fn(&Vector32<N>) -> Mat32<N>,
}

/// The emitted bounds of the top level's simplified derivatives.
#[derive(Clone, Copy)]
struct Bounds<const N: usize> {
    torque_q: Mat<N>,
    torque_qd: Mat<N>,
    gravity: Mat<N>,
}

struct Module<const N: usize> {
    file: &'static str,
    top: Functions<N>,
    exact: Functions<N>,
    single: Functions32<N>,
    bounds: Bounds<N>,
    /// `f32`'s own, its rounding included.
    bounds32: Bounds<N>,
}

macro_rules! functions {
    ($path:path, $kind:ident) => {{
        use $path as f;
        $kind {
            torque_derivatives: f::torque_derivatives,
            gravity_derivative: f::gravity_derivative,
            forward_dynamics: f::forward_dynamics,
            forward_dynamics_derivatives: f::forward_dynamics_derivatives,
            mass_matrix: f::mass_matrix,
        }
    }};
}

macro_rules! module {
    ($m:ident) => {{
        use dynsimp::$m as g;
        Module::<{ g::DOF }> {
            file: concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/robots/",
                stringify!($m),
                ".toml"
            ),
            top: functions!(dynsimp::$m, Functions),
            exact: functions!(dynsimp::$m::exact, Functions),
            single: functions!(dynsimp::$m::f32, Functions32),
            bounds: Bounds {
                torque_q: g::TORQUE_DERIVATIVES_ERROR_BOUND.0,
                torque_qd: g::TORQUE_DERIVATIVES_ERROR_BOUND.1,
                gravity: g::GRAVITY_DERIVATIVE_ERROR_BOUND,
            },
            bounds32: Bounds {
                torque_q: g::f32::TORQUE_DERIVATIVES_ERROR_BOUND.0,
                torque_qd: g::f32::TORQUE_DERIVATIVES_ERROR_BOUND.1,
                gravity: g::f32::GRAVITY_DERIVATIVE_ERROR_BOUND,
            },
        }
    }};
}

/// The forward dynamics' derivatives of `exact` against the reference: 1e-12 relative, or
/// `1e-15 κ(M)` where `M` is so ill-conditioned that the inverse's rounding exceeds it.
const FORWARD_TOLERANCE: f64 = 1e-12;

/// States per robot and module.
const STATES: usize = 300;

/// The allowance for the f32 forward dynamics' rounding, relative to the largest entry of
/// the matrix compared
/// (about 1700 units in the last place of f32: the straight-line code sums products of
/// up to a few hundred terms, with cancellation).
const F32_ROUNDING: f64 = 1e-4;

fn to_matrix<const N: usize>(m: &Mat<N>) -> DMatrix<f64> {
    DMatrix::from_fn(N, N, |i, j| m[i][j])
}

fn widen<const N: usize>(x: &Vector32<N>) -> Vector<N> {
    x.map(f64::from)
}

fn widen_matrix<const N: usize>(m: &Mat32<N>) -> Mat<N> {
    m.map(|row| row.map(f64::from))
}

fn array<const N: usize>(x: &[f64]) -> Vector<N> {
    std::array::from_fn(|i| x[i])
}

/// The f32 number nearest to `x` inside `[lo, hi]` (rounding may step outside the box).
fn inside_f32(x: f64, lo: f64, hi: f64) -> f32 {
    let mut y = x as f32;
    if f64::from(y) > hi {
        y = f32::from_bits(if y > 0.0 {
            y.to_bits() - 1
        } else {
            y.to_bits() + 1
        });
    }
    if f64::from(y) < lo {
        y = f32::from_bits(if y > 0.0 {
            y.to_bits() + 1
        } else {
            y.to_bits() - 1
        });
    }
    y
}

/// Random states of the robot's box, with the torque that gives their `q̈` back.
fn states<const N: usize>(robot: &Robot, seed: u64) -> Vec<[Vector<N>; 4]> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..STATES)
        .map(|_| {
            let (q, qd, qdd) = random_state(robot, &mut rng);
            let tau = reference::torque(robot, &q, &qd, &qdd);
            [array(&q), array(&qd), array(&qdd), array(tau.as_slice())]
        })
        .collect()
}

/// The same states rounded to f32 inside the box; the torque is recomputed there.
fn states_f32<const N: usize>(robot: &Robot, seed: u64) -> Vec<[Vector32<N>; 4]> {
    let ws = &robot.workspace;
    states::<N>(robot, seed)
        .into_iter()
        .map(|[q, qd, qdd, _]| {
            let round = |x: &Vector<N>, ranges: &[dynsimp_codegen::robot::Range]| {
                std::array::from_fn(|i| inside_f32(x[i], ranges[i].lo, ranges[i].hi))
            };
            let (q, qd, qdd): (Vector32<N>, Vector32<N>, Vector32<N>) = (
                round(&q, &ws.position),
                round(&qd, &ws.velocity),
                round(&qdd, &ws.acceleration),
            );
            let tau = reference::torque(robot, &widen(&q), &widen(&qd), &widen(&qdd));
            [q, qd, qdd, std::array::from_fn(|i| tau[i] as f32)]
        })
        .collect()
}

/// `κ(M) = σ_max / σ_min` of the reference's mass matrix.
fn condition(robot: &Robot, q: &[f64]) -> f64 {
    let s = reference::crba(robot, q).singular_values();
    s.max() / s.min()
}

/// `|a − b| ≤ tol · max |entry|` over the matrix, with the state in the message.
#[track_caller]
fn relative_within(
    what: &str,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    tol: f64,
    at: &dyn Fn() -> String,
) -> f64 {
    let e = relative_difference(a.as_slice(), b.as_slice());
    assert!(
        e <= tol,
        "{what}: differs by {e:e} relative (tolerance {tol:e}) at {}\n{a}\n{b}",
        at()
    );
    e
}

/// `|approx − reference| ≤ bound + allowance · (max |entry| + 1)`, entry by entry.
#[track_caller]
fn within_bound<const N: usize>(
    what: &str,
    approx: &DMatrix<f64>,
    reference: &DMatrix<f64>,
    bound: &Mat<N>,
    allowance: f64,
    at: &dyn Fn() -> String,
) {
    let scale = reference.amax().max(approx.amax()) + 1.0;
    for i in 0..N {
        for j in 0..N {
            let error = (approx[(i, j)] - reference[(i, j)]).abs();
            let allowed = bound[i][j] + allowance * scale;
            assert!(
                error <= allowed,
                "{what}[{i}][{j}]: |{} − {}| = {error:e} exceeds {:e} + {:e} at {}",
                approx[(i, j)],
                reference[(i, j)],
                bound[i][j],
                allowance * scale,
                at()
            );
        }
    }
}

/// The reference's derivatives at one state: `∂Γ/∂q`, `∂Γ/∂q̇`, `∂G/∂q`, and the forward
/// dynamics' `∂q̈/∂q`, `∂q̈/∂q̇`, `M⁻¹` at the state's torque.
struct Expected {
    torque: (DMatrix<f64>, DMatrix<f64>),
    gravity: DMatrix<f64>,
    forward: (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
    condition: f64,
}

fn expected(robot: &Robot, q: &[f64], qd: &[f64], qdd: &[f64], tau: &[f64]) -> Expected {
    Expected {
        torque: reference::torque_derivatives(robot, q, qd, qdd),
        gravity: reference::gravity_derivative(robot, q),
        forward: reference::forward_dynamics_derivatives(robot, q, qd, tau)
            .expect("the reference's M is invertible in the box"),
        condition: condition(robot, q),
    }
}

/// What one module returned at one state, widened to f64 matrices.
struct Computed {
    torque: (DMatrix<f64>, DMatrix<f64>),
    gravity: DMatrix<f64>,
    forward: (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
    /// the module's own `M` at that state, for the identity
    mass: DMatrix<f64>,
    /// the module's `∂Γ/∂(q, q̇)` at its own `q̈`
    torque_at_qdd: (DMatrix<f64>, DMatrix<f64>),
}

fn computed<const N: usize>(f: &Functions<N>, [q, qd, qdd, tau]: &[Vector<N>; 4]) -> Computed {
    let (dq, dqd) = (f.torque_derivatives)(q, qd, qdd);
    let own_qdd = (f.forward_dynamics)(q, qd, tau).expect("the forward dynamics solves in the box");
    let (fq, fqd, m_inv) = (f.forward_dynamics_derivatives)(q, qd, tau)
        .expect("its derivatives exist where it solves");
    let (aq, aqd) = (f.torque_derivatives)(q, qd, &own_qdd);
    Computed {
        torque: (to_matrix(&dq), to_matrix(&dqd)),
        gravity: to_matrix(&(f.gravity_derivative)(q)),
        forward: (to_matrix(&fq), to_matrix(&fqd), to_matrix(&m_inv)),
        mass: to_matrix(&(f.mass_matrix)(q)),
        torque_at_qdd: (to_matrix(&aq), to_matrix(&aqd)),
    }
}

fn computed_f32<const N: usize>(
    f: &Functions32<N>,
    [q, qd, qdd, tau]: &[Vector32<N>; 4],
) -> Computed {
    let m = |x: &Mat32<N>| to_matrix(&widen_matrix(x));
    let (dq, dqd) = (f.torque_derivatives)(q, qd, qdd);
    let own_qdd = (f.forward_dynamics)(q, qd, tau).expect("the forward dynamics solves in the box");
    let (fq, fqd, m_inv) = (f.forward_dynamics_derivatives)(q, qd, tau)
        .expect("its derivatives exist where it solves");
    let (aq, aqd) = (f.torque_derivatives)(q, qd, &own_qdd);
    Computed {
        torque: (m(&dq), m(&dqd)),
        gravity: m(&(f.gravity_derivative)(q)),
        forward: (m(&fq), m(&fqd), m(&m_inv)),
        mass: m(&(f.mass_matrix)(q)),
        torque_at_qdd: (m(&aq), m(&aqd)),
    }
}

/// `∂q̈/∂x = −M⁻¹ ∂Γ/∂x` with the module's own `M⁻¹`, `∂Γ/∂x` and `q̈`, and `M⁻¹ M = 1`,
/// to `tol` relative (times `κ(M)`).
fn identity_holds(what: &str, c: &Computed, kappa: f64, tol: f64, at: &dyn Fn() -> String) {
    let (fq, fqd, m_inv) = &c.forward;
    let n = m_inv.nrows();
    let (aq, aqd) = &c.torque_at_qdd;
    let tol = tol * kappa;
    relative_within(
        &format!("{what}: ∂q̈/∂q and −M⁻¹ ∂Γ/∂q"),
        fq,
        &-(m_inv * aq),
        tol,
        at,
    );
    relative_within(
        &format!("{what}: ∂q̈/∂q̇ and −M⁻¹ ∂Γ/∂q̇"),
        fqd,
        &-(m_inv * aqd),
        tol,
        at,
    );
    relative_within(
        &format!("{what}: M⁻¹ M and 1"),
        &(m_inv * &c.mass),
        &DMatrix::identity(n, n),
        tol,
        at,
    );
}

fn robot_of<const N: usize>(module: &Module<N>) -> Robot {
    let robot = dynsimp_codegen::robot::load(Path::new(module.file)).expect("the robot loads");
    assert_eq!(robot.dof(), N, "{}", module.file);
    robot
}

/// `exact::…` against the reference, to 1e-12 relative, and its identity.
fn exact_matches_reference<const N: usize>(module: Module<N>, seed: u64) {
    let robot = robot_of(&module);
    let mut worst = [0.0f64; 3];
    for state in states::<N>(&robot, seed) {
        let [q, qd, qdd, tau] = &state;
        let at = || format!("q = {q:?}, qd = {qd:?}, qdd = {qdd:?}, tau = {tau:?}");
        let want = expected(&robot, q, qd, qdd, tau);
        let got = computed(&module.exact, &state);
        let what = |s: &str| format!("{}: exact {s}", robot.name);
        let e = [
            relative_within(&what("∂Γ/∂q"), &got.torque.0, &want.torque.0, 1e-12, &at),
            relative_within(&what("∂Γ/∂q̇"), &got.torque.1, &want.torque.1, 1e-12, &at),
            relative_within(&what("∂G/∂q"), &got.gravity, &want.gravity, 1e-12, &at),
        ];
        worst[0] = e.into_iter().fold(worst[0], f64::max);
        let tol = FORWARD_TOLERANCE.max(1e-15 * want.condition);
        let f = [
            relative_within(&what("∂q̈/∂q"), &got.forward.0, &want.forward.0, tol, &at),
            relative_within(&what("∂q̈/∂q̇"), &got.forward.1, &want.forward.1, tol, &at),
            relative_within(&what("M⁻¹"), &got.forward.2, &want.forward.2, tol, &at),
        ];
        worst[1] = f.into_iter().fold(worst[1], f64::max);
        worst[2] = worst[2].max(want.condition);
        identity_holds(&what("forward dynamics"), &got, want.condition, 1e-14, &at);
    }
    eprintln!(
        "{}: exact vs reference over {STATES} states: ∂Γ, ∂G worst {:e}; ∂q̈, M⁻¹ worst {:e} \
         (largest κ(M) {:.3e})",
        robot.name, worst[0], worst[1], worst[2]
    );
}

/// The top level within its emitted bounds (the reference standing for the exact model),
/// and its identity with its own `M_s` and `q̈_s`.
fn top_level_within_bounds<const N: usize>(module: Module<N>, seed: u64) {
    let robot = robot_of(&module);
    let b = &module.bounds;
    for state in states::<N>(&robot, seed) {
        let [q, qd, qdd, tau] = &state;
        let at = || format!("q = {q:?}, qd = {qd:?}, qdd = {qdd:?}, tau = {tau:?}");
        let want = expected(&robot, q, qd, qdd, tau);
        let got = computed(&module.top, &state);
        let what = |s: &str| format!("{}: top-level {s}", robot.name);
        within_bound(
            &what("∂Γ/∂q"),
            &got.torque.0,
            &want.torque.0,
            &b.torque_q,
            1e-12,
            &at,
        );
        within_bound(
            &what("∂Γ/∂q̇"),
            &got.torque.1,
            &want.torque.1,
            &b.torque_qd,
            1e-12,
            &at,
        );
        within_bound(
            &what("∂G/∂q"),
            &got.gravity,
            &want.gravity,
            &b.gravity,
            1e-12,
            &at,
        );
        // no bound is proven for a simplified forward dynamics' derivatives: the top level's
        // are the exact model's, bit for bit
        assert_eq!(
            (module.top.forward_dynamics_derivatives)(q, qd, tau),
            (module.exact.forward_dynamics_derivatives)(q, qd, tau),
            "{} at {}",
            what("forward_dynamics_derivatives against exact::forward_dynamics_derivatives"),
            at()
        );
    }
}

/// `f32::…` within its own stated bounds (the top level's plus its rounding analysis), and
/// its identity in f32.
fn f32_within_rounding<const N: usize>(module: Module<N>, seed: u64) {
    let robot = robot_of(&module);
    let b = &module.bounds32;
    for state in states_f32::<N>(&robot, seed) {
        let [q, qd, qdd, tau] = state.map(|x| widen(&x));
        let at = || format!("q = {q:?}, qd = {qd:?}, qdd = {qdd:?}, tau = {tau:?} (f32)");
        let want = expected(&robot, &q, &qd, &qdd, &tau);
        let got = computed_f32(&module.single, &state);
        let what = |s: &str| format!("{}: f32 {s}", robot.name);
        within_bound(
            &what("∂Γ/∂q"),
            &got.torque.0,
            &want.torque.0,
            &b.torque_q,
            1e-12,
            &at,
        );
        within_bound(
            &what("∂Γ/∂q̇"),
            &got.torque.1,
            &want.torque.1,
            &b.torque_qd,
            1e-12,
            &at,
        );
        within_bound(
            &what("∂G/∂q"),
            &got.gravity,
            &want.gravity,
            &b.gravity,
            1e-12,
            &at,
        );
        identity_holds(
            &what("forward dynamics"),
            &got,
            want.condition,
            F32_ROUNDING,
            &at,
        );
    }
}

macro_rules! robot_tests {
    ($($m:ident: $seed:expr),* $(,)?) => {
        mod exact_matches_reference {
            use super::*;
            $(#[test] fn $m() { super::exact_matches_reference(module!($m), $seed); })*
        }
        mod top_level_within_bounds {
            use super::*;
            $(#[test] fn $m() { super::top_level_within_bounds(module!($m), $seed + 100); })*
        }
        mod f32_within_rounding {
            use super::*;
            $(#[test] fn $m() { super::f32_within_rounding(module!($m), $seed + 200); })*
        }
        /// Every robot of `robots/` is tested.
        #[test]
        fn every_bundled_robot_is_listed() {
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
            let mut files: Vec<String> = std::fs::read_dir(&dir)
                .expect("robots/")
                .map(|e| e.expect("entry").path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .map(|p| p.file_stem().expect("stem").to_string_lossy().into_owned())
                .collect();
            files.sort();
            let mut listed = vec![$(stringify!($m).to_string()),*];
            listed.sort();
            assert_eq!(files, listed);
        }
    };
}

robot_tests! {
    franka_panda: 1,
    kuka_kr500_2mt: 2,
    kuka_kr500_2mt_track: 3,
    kuka_kr500_2mt_urdf: 4,
    puma560: 5,
    ur5: 6,
}
