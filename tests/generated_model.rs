//! The emitted modules of the root package, as a user calls them (`dynsimp::<robot>::…`):
//!
//! - the full model (`full`, harmonic form) and the exact recursive one (`exact`) equal the
//!   independent numeric reference (CRBA, RNEA with nalgebra);
//! - the simplified model (top level, whichever form the emitter chose, and `harmonic`)
//!   stays within its emitted bounds over the box, in `f64` and, with the `f32` rounding
//!   included in its own bounds, in `f32`;
//! - `torque` is `mass_matrix · q̈ + h_vector`, and `M` is symmetric;
//! - `with_params` is the exact model, at the file's values and at others (`W χ`).

mod common;

use std::path::Path;

use common::reference;
use common::relative_difference;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const N: usize = 6;

type Vector = [f64; N];
type Matrix = [[f64; N]; N];
type Vector32 = [f32; N];
type Matrix32 = [[f32; N]; N];

/// The three functions of one form of the model.
#[derive(Clone, Copy)]
struct Functions {
    mass_matrix: fn(&Vector) -> Matrix,
    h_vector: fn(&Vector, &Vector) -> Vector,
    torque: fn(&Vector, &Vector, &Vector) -> Vector,
    mass_matrix_and_h_vector: fn(&Vector, &Vector) -> (Matrix, Vector),
}

/// The same in single precision.
#[derive(Clone, Copy)]
struct Functions32 {
    mass_matrix: fn(&Vector32) -> Matrix32,
    h_vector: fn(&Vector32, &Vector32) -> Vector32,
    torque: fn(&Vector32, &Vector32, &Vector32) -> Vector32,
    mass_matrix_and_h_vector: fn(&Vector32, &Vector32) -> (Matrix32, Vector32),
}

/// The emitted bounds of a simplified form.
#[derive(Clone, Copy)]
struct Bounds {
    m: Matrix,
    h: Vector,
    tau: Vector,
}

/// One generated module, seen through function pointers so that every check is written once.
struct Module {
    file: &'static str,
    box_position: [[f64; 2]; N],
    box_velocity: [[f64; 2]; N],
    box_acceleration: [[f64; 2]; N],
    /// The top-level functions: the simplified model in the form the emitter chose.
    top: Functions,
    top_bounds: Bounds,
    harmonic: Functions,
    harmonic_bounds: Bounds,
    exact: Functions,
    full: Functions,
    single: Functions32,
    single_bounds: Bounds,
}

macro_rules! functions {
    ($path:path) => {{
        use $path as f;
        Functions {
            mass_matrix: f::mass_matrix,
            h_vector: f::h_vector,
            torque: f::torque,
            mass_matrix_and_h_vector: f::mass_matrix_and_h_vector,
        }
    }};
}

macro_rules! bounds {
    ($path:path) => {{
        use $path as b;
        Bounds {
            m: b::MASS_MATRIX_ERROR_BOUND,
            h: b::H_VECTOR_ERROR_BOUND,
            tau: b::TORQUE_ERROR_BOUND,
        }
    }};
}

macro_rules! module {
    ($m:ident) => {{
        use dynsimp::$m as g;
        assert_eq!(g::DOF, N);
        Module {
            file: concat!("robots/", stringify!($m), ".toml"),
            box_position: g::BOX_POSITION,
            box_velocity: g::BOX_VELOCITY,
            box_acceleration: g::BOX_ACCELERATION,
            top: functions!(dynsimp::$m),
            top_bounds: bounds!(dynsimp::$m),
            harmonic: functions!(dynsimp::$m::harmonic),
            harmonic_bounds: bounds!(dynsimp::$m::harmonic),
            exact: functions!(dynsimp::$m::exact),
            full: functions!(dynsimp::$m::full),
            single: Functions32 {
                mass_matrix: g::f32::mass_matrix,
                h_vector: g::f32::h_vector,
                torque: g::f32::torque,
                mass_matrix_and_h_vector: g::f32::mass_matrix_and_h_vector,
            },
            single_bounds: bounds!(dynsimp::$m::f32),
        }
    }};
}

fn kr500() -> Module {
    module!(kuka_kr500_2mt)
}

fn puma560() -> Module {
    module!(puma560)
}

/// Sample points of the box: 1 in 8 on a vertex, 1 in 8 with some coordinates on a face,
/// the rest uniform inside.
#[derive(Clone, Copy)]
enum Where {
    Inside,
    Faces,
    Vertex,
}

fn where_at(k: usize) -> Where {
    match k % 8 {
        0 => Where::Vertex,
        1 => Where::Faces,
        _ => Where::Inside,
    }
}

fn draw<R: Rng>(rng: &mut R, ranges: &[[f64; 2]; N], at: Where) -> Vector {
    std::array::from_fn(|i| {
        let [lo, hi] = ranges[i];
        let on_face = match at {
            Where::Vertex => true,
            Where::Faces => rng.gen_bool(0.4),
            Where::Inside => false,
        };
        if on_face {
            if rng.gen_bool(0.5) {
                lo
            } else {
                hi
            }
        } else if lo < hi {
            rng.gen_range(lo..=hi)
        } else {
            lo
        }
    })
}

/// The f32 nearest to `x` that lies in `[lo, hi]` (the box's edges are f64 numbers: rounding
/// them to f32 may step outside, where the bounds do not hold).
fn inside_f32(x: f64, lo: f64, hi: f64) -> f32 {
    let mut y = x as f32;
    while f64::from(y) > hi {
        y = next_down(y);
    }
    while f64::from(y) < lo {
        y = next_up(y);
    }
    y
}

fn next_up(y: f32) -> f32 {
    if y == 0.0 {
        f32::from_bits(1)
    } else if y > 0.0 {
        f32::from_bits(y.to_bits() + 1)
    } else {
        f32::from_bits(y.to_bits() - 1)
    }
}

fn next_down(y: f32) -> f32 {
    -next_up(-y)
}

fn draw_f32<R: Rng>(rng: &mut R, ranges: &[[f64; 2]; N], at: Where) -> Vector32 {
    let x = draw(rng, ranges, at);
    std::array::from_fn(|i| inside_f32(x[i], ranges[i][0], ranges[i][1]))
}

fn widen(x: &Vector32) -> Vector {
    x.map(f64::from)
}

fn widen_matrix(m: &Matrix32) -> Matrix {
    m.map(|row| row.map(f64::from))
}

// ------------------------------------------------------------------------------------------
// (a) the full model against the numeric reference
// ------------------------------------------------------------------------------------------

fn matches_reference(module: &Module, form: &str, f: Functions, seed: u64) {
    let robot = dynsimp_codegen::robot::load(Path::new(module.file)).expect("the robot loads");
    let mut rng = StdRng::seed_from_u64(seed);
    let mut worst: f64 = 0.0;
    for k in 0..1000 {
        let at = if k < 100 { where_at(k) } else { Where::Inside };
        let q = draw(&mut rng, &module.box_position, at);
        let qd = draw(&mut rng, &module.box_velocity, at);
        let qdd = draw(&mut rng, &module.box_acceleration, at);
        let m = (f.mass_matrix)(&q);
        let h = (f.h_vector)(&q, &qd);
        let tau = (f.torque)(&q, &qd, &qdd);
        let m_ref = reference::crba(&robot, &q);
        let h_ref = reference::h_vector(&robot, &q, &qd);
        let tau_ref = reference::torque(&robot, &q, &qd, &qdd);
        let m_flat: Vec<f64> = m.iter().flatten().copied().collect();
        let m_ref_flat: Vec<f64> = (0..N)
            .flat_map(|i| (0..N).map(move |j| (i, j)))
            .map(|(i, j)| m_ref[(i, j)])
            .collect();
        let errors = [
            relative_difference(&m_flat, &m_ref_flat),
            relative_difference(&h, h_ref.as_slice()),
            relative_difference(&tau, tau_ref.as_slice()),
        ];
        for (what, e) in ["M", "H", "tau"].iter().zip(errors) {
            assert!(
                e <= 1e-9,
                "{}: {form} {what} differs from the reference by {e:e} (relative) at q = {q:?}, \
                 qd = {qd:?}, qdd = {qdd:?}",
                module.file
            );
            worst = worst.max(e);
        }
    }
    eprintln!(
        "{}: {form} model vs reference, worst relative difference {worst:e}",
        module.file
    );
}

#[test]
fn kr500_full_model_matches_reference() {
    let m = kr500();
    matches_reference(&m, "full", m.full, 1);
}

#[test]
fn kr500_exact_model_matches_reference() {
    let m = kr500();
    matches_reference(&m, "exact", m.exact, 11);
}

#[test]
fn puma560_full_model_matches_reference() {
    let m = puma560();
    matches_reference(&m, "full", m.full, 2);
}

#[test]
fn puma560_exact_model_matches_reference() {
    let m = puma560();
    matches_reference(&m, "exact", m.exact, 12);
}

// ------------------------------------------------------------------------------------------
// (b), (c) the simplified model within its bounds
// ------------------------------------------------------------------------------------------

/// The largest `error / bound` seen for each output, and where.
#[derive(Default)]
struct Worst {
    ratio: f64,
    at: String,
}

impl Worst {
    fn see(&mut self, ratio: f64, at: impl FnOnce() -> String) {
        if ratio > self.ratio {
            self.ratio = ratio;
            self.at = at();
        }
    }
}

/// Checks `|exact − approx| ≤ bound + 1e-12 (|exact| + |approx| + 1)` (the allowance covers
/// the f64 rounding of evaluating both sides) and records `|exact − approx| / bound`.
#[track_caller]
fn within(
    what: &dyn Fn() -> String,
    exact: f64,
    approx: f64,
    bound: f64,
    worst: &mut Worst,
    at: &dyn Fn() -> String,
) {
    let error = (exact - approx).abs();
    let allowance = 1e-12 * (exact.abs() + approx.abs() + 1.0);
    assert!(
        error <= bound + allowance,
        "{}: |{exact} − {approx}| = {error:e} exceeds the bound {bound:e} at {}",
        what(),
        at()
    );
    if bound > 0.0 {
        worst.see(error / bound, || format!("{} at {}", what(), at()));
    }
}

const POINTS: usize = 100_000;

fn within_bounds(module: &Module, form: &str, f: Functions, bounds: &Bounds, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let (mut wm, mut wh, mut wt) = (Worst::default(), Worst::default(), Worst::default());
    let full = module.full;
    for k in 0..POINTS {
        let at = where_at(k);
        let q = draw(&mut rng, &module.box_position, at);
        let qd = draw(&mut rng, &module.box_velocity, at);
        let qdd = draw(&mut rng, &module.box_acceleration, at);
        let state = || format!("q = {q:?}, qd = {qd:?}, qdd = {qdd:?}");
        let (m, m_s) = ((full.mass_matrix)(&q), (f.mass_matrix)(&q));
        let (h, h_s) = ((full.h_vector)(&q, &qd), (f.h_vector)(&q, &qd));
        let (t, t_s) = ((full.torque)(&q, &qd, &qdd), (f.torque)(&q, &qd, &qdd));
        check(
            module.file,
            form,
            bounds,
            (&m, &h, &t),
            (&m_s, &h_s, &t_s),
            [&mut wm, &mut wh, &mut wt],
            &state,
        );
    }
    report(module.file, form, [wm, wh, wt]);
}

/// Checks one state's three outputs against the full model's.
fn check(
    file: &str,
    form: &str,
    bounds: &Bounds,
    (m, h, t): (&Matrix, &Vector, &Vector),
    (m_s, h_s, t_s): (&Matrix, &Vector, &Vector),
    [wm, wh, wt]: [&mut Worst; 3],
    state: &dyn Fn() -> String,
) {
    for i in 0..N {
        for j in 0..N {
            let what = || format!("{file}: {form} M[{i}][{j}]");
            within(&what, m[i][j], m_s[i][j], bounds.m[i][j], wm, state);
        }
        let what = || format!("{file}: {form} H[{i}]");
        within(&what, h[i], h_s[i], bounds.h[i], wh, state);
        let what = || format!("{file}: {form} tau[{i}]");
        within(&what, t[i], t_s[i], bounds.tau[i], wt, state);
    }
}

fn report(file: &str, form: &str, worst: [Worst; 3]) {
    for (name, w) in ["mass_matrix", "h_vector", "torque"].iter().zip(worst) {
        eprintln!(
            "{file}: {form} {name}: largest error/bound over {POINTS} points {:.4} ({})",
            w.ratio, w.at
        );
    }
}

fn f32_within_bounds(module: &Module, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let (mut wm, mut wh, mut wt) = (Worst::default(), Worst::default(), Worst::default());
    let (full, single) = (module.full, module.single);
    for k in 0..POINTS {
        let at = where_at(k);
        let q32 = draw_f32(&mut rng, &module.box_position, at);
        let qd32 = draw_f32(&mut rng, &module.box_velocity, at);
        let qdd32 = draw_f32(&mut rng, &module.box_acceleration, at);
        let (q, qd, qdd) = (widen(&q32), widen(&qd32), widen(&qdd32));
        let state = || format!("q = {q32:?}, qd = {qd32:?}, qdd = {qdd32:?} (f32)");
        let m = (full.mass_matrix)(&q);
        let m_s = widen_matrix(&(single.mass_matrix)(&q32));
        let h = (full.h_vector)(&q, &qd);
        let h_s = widen(&(single.h_vector)(&q32, &qd32));
        let t = (full.torque)(&q, &qd, &qdd);
        let t_s = widen(&(single.torque)(&q32, &qd32, &qdd32));
        check(
            module.file,
            "f32",
            &module.single_bounds,
            (&m, &h, &t),
            (&m_s, &h_s, &t_s),
            [&mut wm, &mut wh, &mut wt],
            &state,
        );
    }
    report(module.file, "f32", [wm, wh, wt]);
}

#[test]
fn kr500_simplified_within_bounds() {
    let m = kr500();
    within_bounds(&m, "top-level", m.top, &m.top_bounds, 3);
}

#[test]
fn kr500_harmonic_within_bounds() {
    let m = kr500();
    within_bounds(&m, "harmonic", m.harmonic, &m.harmonic_bounds, 13);
}

#[test]
fn puma560_simplified_within_bounds() {
    let m = puma560();
    within_bounds(&m, "top-level", m.top, &m.top_bounds, 4);
}

#[test]
fn puma560_harmonic_within_bounds() {
    let m = puma560();
    within_bounds(&m, "harmonic", m.harmonic, &m.harmonic_bounds, 14);
}

#[test]
fn kr500_f32_within_bounds() {
    f32_within_bounds(&kr500(), 5);
}

#[test]
fn puma560_f32_within_bounds() {
    f32_within_bounds(&puma560(), 6);
}

#[test]
fn f32_inputs_stay_in_the_box() {
    let [lo, hi] = kr500().box_position[0];
    for x in [lo, hi, 0.0, 1.0 / 3.0] {
        let y = f64::from(inside_f32(x, lo, hi));
        assert!((lo..=hi).contains(&y) && (y - x).abs() < 1e-6, "{x} -> {y}");
    }
    assert_eq!(next_up(0.0), f32::from_bits(1));
    assert_eq!(next_down(1.0), f32::from_bits(1.0f32.to_bits() - 1));
    assert_eq!(next_up(-1.0), f32::from_bits((-1.0f32).to_bits() - 1));
}

// ------------------------------------------------------------------------------------------
// (d) the three functions agree with each other
// ------------------------------------------------------------------------------------------

/// `|τ_i − (M q̈ + H + F_fr)_i| ≤ tol · (Σ_j |M_ij q̈_j| + |H_i|)`: relative to the size of what is
/// summed, so that a torque near zero by cancellation is not held to an impossible 1e-12.
fn check_consistent(
    what: &str,
    m: &Matrix,
    h: &Vector,
    tau: &Vector,
    qdd: &Vector,
    friction: &[f64],
    tol: f64,
) {
    for i in 0..N {
        assert_eq!(
            m[i],
            std::array::from_fn::<f64, N, _>(|j| m[j][i]),
            "{what}: M not symmetric"
        );
        let sum: f64 = h[i] + friction[i] + (0..N).map(|j| m[i][j] * qdd[j]).sum::<f64>();
        let scale: f64 =
            h[i].abs() + friction[i].abs() + (0..N).map(|j| (m[i][j] * qdd[j]).abs()).sum::<f64>();
        assert!(
            (tau[i] - sum).abs() <= tol * scale.max(f64::MIN_POSITIVE),
            "{what}: tau[{i}] = {} but (M qdd + H)[{i}] = {sum}",
            tau[i]
        );
    }
}

/// The robot file's friction at `qd` (every term: the robots tested keep all their friction
/// terms, `NEGLIGIBLE_PARAMETERS_FRICTION` is empty).
fn file_friction(module: &Module, qd: &[f64]) -> Vec<f64> {
    let robot = dynsimp_codegen::robot::load(Path::new(module.file)).expect("the robot loads");
    reference::friction(&robot, qd).as_slice().to_vec()
}

fn consistent(module: &Module, form: &str, f: Functions, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    for k in 0..2000 {
        let at = where_at(k);
        let q = draw(&mut rng, &module.box_position, at);
        let qd = draw(&mut rng, &module.box_velocity, at);
        let qdd = draw(&mut rng, &module.box_acceleration, at);
        let name = format!(
            "{}: {form} at q = {q:?}, qd = {qd:?}, qdd = {qdd:?}",
            module.file
        );
        check_consistent(
            &name,
            &(f.mass_matrix)(&q),
            &(f.h_vector)(&q, &qd),
            &(f.torque)(&q, &qd, &qdd),
            &qdd,
            &file_friction(module, &qd),
            1e-12,
        );
    }
}

/// In single precision the forms may differ per function (see the header), so `Γ_s` is held
/// to `M_s q̈ + H_s` within the sum of their f32 bounds.
fn consistent_f32(module: &Module, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let f = module.single;
    let b = &module.single_bounds;
    for k in 0..2000 {
        let at = where_at(k);
        let q = draw_f32(&mut rng, &module.box_position, at);
        let qd = draw_f32(&mut rng, &module.box_velocity, at);
        let qdd = draw_f32(&mut rng, &module.box_acceleration, at);
        let m = widen_matrix(&(f.mass_matrix)(&q));
        let h = widen(&(f.h_vector)(&q, &qd));
        let t = widen(&(f.torque)(&q, &qd, &qdd));
        let fr = file_friction(module, &widen(&qd));
        let qdd = widen(&qdd);
        for i in 0..N {
            let sum = h[i] + fr[i] + (0..N).map(|j| m[i][j] * qdd[j]).sum::<f64>();
            let allowed = b.tau[i]
                + b.h[i]
                + (0..N).map(|j| b.m[i][j] * qdd[j].abs()).sum::<f64>()
                + 1e-12 * (sum.abs() + t[i].abs() + 1.0);
            assert!(
                (t[i] - sum).abs() <= allowed,
                "{}: f32 tau{} = {} vs M q̈ + H = {sum}, allowed {allowed}",
                module.file,
                i + 1,
                t[i]
            );
        }
    }
}

/// `mass_matrix_and_h_vector` is `(mass_matrix, h_vector)`: the fused body shares nodes, so
/// the two may round differently, by no more than `tol` relative to the largest entry.
/// `values(k)` gives the fused and the separate results at the k-th state, flattened.
fn fused_is_the_pair(what: &str, tol: f64, values: impl Fn(usize) -> (Vec<f64>, Vec<f64>)) {
    for k in 0..1000 {
        let (fused, separate) = values(k);
        assert_eq!(fused.len(), separate.len());
        let scale = separate.iter().fold(1.0f64, |a, x| a.max(x.abs()));
        for (a, b) in fused.iter().zip(&separate) {
            assert!(
                (a - b).abs() <= tol * scale,
                "{what}: fused {a} vs separate {b} at state {k}"
            );
        }
    }
}

fn flat(m: &Matrix, h: &Vector) -> Vec<f64> {
    m.iter().flatten().chain(h).copied().collect()
}

fn fused_f64(module: &Module, form: &str, f: Functions, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let states: Vec<(Vector, Vector)> = (0..1000)
        .map(|k| {
            let at = where_at(k);
            let q = draw(&mut rng, &module.box_position, at);
            (q, draw(&mut rng, &module.box_velocity, at))
        })
        .collect();
    fused_is_the_pair(&format!("{} {form}", module.file), 1e-12, |k| {
        let (q, qd) = &states[k];
        let (m, h) = (f.mass_matrix_and_h_vector)(q, qd);
        (
            flat(&m, &h),
            flat(&(f.mass_matrix)(q), &(f.h_vector)(q, qd)),
        )
    });
}

fn fused_f32(module: &Module, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let f = module.single;
    let states: Vec<(Vector32, Vector32)> = (0..1000)
        .map(|k| {
            let at = where_at(k);
            let q = draw_f32(&mut rng, &module.box_position, at);
            (q, draw_f32(&mut rng, &module.box_velocity, at))
        })
        .collect();
    fused_is_the_pair(&format!("{} f32", module.file), 1e-5, |k| {
        let (q, qd) = &states[k];
        let (m, h) = (f.mass_matrix_and_h_vector)(q, qd);
        let separate = (
            widen_matrix(&(f.mass_matrix)(q)),
            widen(&(f.h_vector)(q, qd)),
        );
        (
            flat(&widen_matrix(&m), &widen(&h)),
            flat(&separate.0, &separate.1),
        )
    });
}

#[test]
fn fused_mass_matrix_and_h_vector_is_the_pair() {
    for (m, seed) in [(kr500(), 100), (puma560(), 200)] {
        fused_f64(&m, "top-level", m.top, seed);
        fused_f64(&m, "harmonic", m.harmonic, seed + 1);
        fused_f64(&m, "exact", m.exact, seed + 2);
        fused_f64(&m, "full", m.full, seed + 3);
        fused_f32(&m, seed + 4);
    }
}

/// The top-level `torque` may be one Newton–Euler pass with its own parameter set (the
/// parameters negligible for both M and H removed), so it need not equal `M_s q̈ + H_s`
/// exactly; both are within their bounds of the full model, hence of each other.
#[test]
fn kr500_torque_agrees_with_m_qdd_plus_h_within_the_bounds() {
    let m = kr500();
    consistent_within_bounds(&m, m.top, &m.top_bounds, 7);
}

fn consistent_within_bounds(module: &Module, f: Functions, b: &Bounds, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    for k in 0..2000 {
        let at = where_at(k);
        let q = draw(&mut rng, &module.box_position, at);
        let qd = draw(&mut rng, &module.box_velocity, at);
        let qdd = draw(&mut rng, &module.box_acceleration, at);
        let m = (f.mass_matrix)(&q);
        let h = (f.h_vector)(&q, &qd);
        let t = (f.torque)(&q, &qd, &qdd);
        let fr = file_friction(module, &qd);
        for i in 0..m.len() {
            let sum = h[i] + fr[i] + (0..m.len()).map(|j| m[i][j] * qdd[j]).sum::<f64>();
            let allowed = b.tau[i]
                + b.h[i]
                + (0..m.len()).map(|j| b.m[i][j] * qdd[j].abs()).sum::<f64>()
                + 1e-12 * (sum.abs() + t[i].abs() + 1.0);
            assert!(
                (t[i] - sum).abs() <= allowed,
                "{}: tau{} = {} vs M q̈ + H = {sum}, allowed {allowed}",
                module.file,
                i + 1,
                t[i]
            );
        }
    }
}

#[test]
fn kr500_other_forms_torque_is_m_qdd_plus_h() {
    let m = kr500();
    consistent(&m, "harmonic", m.harmonic, 17);
    consistent(&m, "exact", m.exact, 27);
    consistent(&m, "full", m.full, 37);
    consistent_f32(&m, 47);
}

#[test]
fn puma560_torque_is_m_qdd_plus_h() {
    let m = puma560();
    consistent(&m, "top-level", m.top, 8);
}

#[test]
fn puma560_other_forms_torque_is_m_qdd_plus_h() {
    let m = puma560();
    consistent(&m, "harmonic", m.harmonic, 18);
    consistent(&m, "exact", m.exact, 28);
    consistent(&m, "full", m.full, 38);
    consistent_f32(&m, 48);
}

// ------------------------------------------------------------------------------------------
// the run-time parameter variant is the exact model, at the file's values and at others
// ------------------------------------------------------------------------------------------

macro_rules! with_params_is_exact {
    ($test:ident, $m:ident, $seed:expr) => {
        #[test]
        fn $test() {
            use dynsimp::$m as g;
            let module = module!($m);
            let p = g::with_params::Params::from_array(g::BASE_PARAMETER_VALUES);
            assert_eq!(p, g::with_params::Params::FILE);
            let mut rng = StdRng::seed_from_u64($seed);
            for k in 0..2000 {
                let at = where_at(k);
                let q = draw(&mut rng, &module.box_position, at);
                let qd = draw(&mut rng, &module.box_velocity, at);
                let qdd = draw(&mut rng, &module.box_acceleration, at);
                // other values: every parameter scaled by a factor in [0.5, 1.5]
                let scaled: Vec<f64> = g::BASE_PARAMETER_VALUES
                    .iter()
                    .map(|v| v * rng.gen_range(0.5..1.5))
                    .collect();
                let other = g::with_params::Params::from_array(scaled.clone().try_into().unwrap());
                // χ of the regressor by name: the scaled values, zero friction the file lacks
                let chi: Vec<f64> = g::REGRESSOR_PARAMETER_NAMES
                    .iter()
                    .map(|name| {
                        g::BASE_PARAMETER_NAMES
                            .iter()
                            .position(|n| n == name)
                            .map_or(0.0, |i| scaled[i])
                    })
                    .collect();
                let w = g::regressor(&q, &qd, &qdd);
                let w_chi: Vec<f64> = w
                    .iter()
                    .map(|row| row.iter().zip(&chi).map(|(a, b)| a * b).sum())
                    .collect();
                let (m, h) = g::with_params::mass_matrix_and_h_vector(&q, &qd, &other);
                let m_qdd_h: Vec<f64> = (0..N)
                    .map(|i| h[i] + (0..N).map(|j| m[i][j] * qdd[j]).sum::<f64>())
                    .collect();
                let t_other = g::with_params::torque(&q, &qd, &qdd, &other);
                // friction by hand, from the scaled values of FVi, FSi, OFFi (sign(0) = 0)
                let coefficient = |kind: &str, i: usize| -> f64 {
                    let name = format!("{kind}{}", i + 1);
                    g::REGRESSOR_PARAMETER_NAMES
                        .iter()
                        .position(|n| *n == name)
                        .map_or(0.0, |c| chi[c])
                };
                let fr_other: Vec<f64> = (0..N)
                    .map(|i| {
                        let sign = if qd[i] == 0.0 { 0.0 } else { qd[i].signum() };
                        coefficient("FV", i) * qd[i]
                            + coefficient("FS", i) * sign
                            + coefficient("OFF", i)
                    })
                    .collect();
                let rigid: Vec<f64> = (0..N).map(|i| t_other[i] - fr_other[i]).collect();
                let pairs: [(&str, Vec<f64>, Vec<f64>); 6] = [
                    (
                        "mass_matrix",
                        g::with_params::mass_matrix(&q, &p)
                            .iter()
                            .flatten()
                            .copied()
                            .collect(),
                        g::exact::mass_matrix(&q)
                            .iter()
                            .flatten()
                            .copied()
                            .collect(),
                    ),
                    (
                        "h_vector",
                        g::with_params::h_vector(&q, &qd, &p).to_vec(),
                        g::exact::h_vector(&q, &qd).to_vec(),
                    ),
                    (
                        "torque",
                        g::with_params::torque(&q, &qd, &qdd, &p).to_vec(),
                        g::exact::torque(&q, &qd, &qdd).to_vec(),
                    ),
                    (
                        "torque at other values, against W χ",
                        t_other.to_vec(),
                        w_chi,
                    ),
                    (
                        "M q̈ + H at other values, against torque − friction",
                        m_qdd_h,
                        rigid,
                    ),
                    (
                        "h_vector at other values, against the fused function",
                        g::with_params::h_vector(&q, &qd, &other).to_vec(),
                        h.to_vec(),
                    ),
                ];
                for (what, run_time, want) in pairs {
                    let e = relative_difference(&run_time, &want);
                    assert!(
                        e <= 1e-12,
                        "{}: with_params {what}: {e:e} at q = {q:?}, qd = {qd:?}",
                        module.file
                    );
                }
            }
        }
    };
}

with_params_is_exact!(kr500_with_params_is_exact, kuka_kr500_2mt, 9);
with_params_is_exact!(puma560_with_params_is_exact, puma560, 10);

#[test]
fn in_box_says_where_the_bounds_hold() {
    use dynsimp::kuka_kr500_2mt as kr500;
    let lo = |b: &[[f64; 2]; 6]| -> [f64; 6] { std::array::from_fn(|i| b[i][0]) };
    let hi = |b: &[[f64; 2]; 6]| -> [f64; 6] { std::array::from_fn(|i| b[i][1]) };
    let (q, qd, qdd) = (
        lo(&kr500::BOX_POSITION),
        hi(&kr500::BOX_VELOCITY),
        lo(&kr500::BOX_ACCELERATION),
    );
    // the corners are inside (closed box)
    assert!(kr500::in_box_q(&q) && kr500::in_box_q_qd(&q, &qd) && kr500::in_box(&q, &qd, &qdd));
    // just outside in one coordinate of each
    let mut out = qd;
    out[3] = f64::from_bits(out[3].to_bits() + 1);
    assert!(kr500::in_box_q(&q) && !kr500::in_box_q_qd(&q, &out) && !kr500::in_box(&q, &out, &qdd));
    let mut out = qdd;
    out[5] *= 2.0;
    assert!(kr500::in_box_q_qd(&q, &qd) && !kr500::in_box(&q, &qd, &out));
    let mut out = q;
    out[0] = f64::NAN;
    assert!(!kr500::in_box_q(&out) && !kr500::in_box(&out, &qd, &qdd));
}
// ------------------------------------------------------------------------------------------
// joint friction (PUMA 560: its file gives FV, FS, OFF for every joint)
// ------------------------------------------------------------------------------------------

#[test]
fn puma560_friction_is_the_files_with_sign_of_zero_zero() {
    use dynsimp::puma560 as g;
    let module = puma560();
    let robot = dynsimp_codegen::robot::load(Path::new(module.file)).expect("the robot loads");
    // at rest only the offsets remain: sign(0) = 0, also for −0.0
    let offsets: Vec<f64> = robot.friction.iter().map(|f| f.offset).collect();
    assert_eq!(g::exact::friction(&[0.0; N]).to_vec(), offsets);
    assert_eq!(g::exact::friction(&[-0.0; N]).to_vec(), offsets);
    assert_eq!(g::friction(&[0.0; N]).to_vec(), offsets);
    let mut rng = StdRng::seed_from_u64(31);
    let p = g::with_params::Params::FILE;
    for k in 0..2000 {
        let qd = draw(&mut rng, &module.box_velocity, where_at(k));
        let reference = reference::friction(&robot, &qd);
        let exact = g::exact::friction(&qd);
        assert!(relative_difference(&exact, reference.as_slice()) <= 1e-15);
        for (i, b) in g::FRICTION_ERROR_BOUND.iter().enumerate() {
            let top = g::friction(&qd);
            assert!((top[i] - reference[i]).abs() <= b + 1e-12 * (1.0 + reference[i].abs()));
        }
        let run_time = g::with_params::friction(&qd, &p);
        assert!(relative_difference(&run_time, &g::friction(&qd)) <= 1e-15);
        let qd32 = qd.map(|x| x as f32);
        let single = widen(&g::f32::friction(&qd32));
        let reference32 = reference::friction(&robot, &widen(&qd32));
        for i in 0..N {
            let e = (single[i] - reference32[i]).abs();
            assert!(
                e <= g::f32::FRICTION_ERROR_BOUND[i],
                "f32 friction {i}: error {e:e} above its bound {:e}",
                g::f32::FRICTION_ERROR_BOUND[i]
            );
        }
    }
    // the Coulomb term flips with the velocity's sign
    let up = g::exact::friction(&[1e-9; N]);
    let down = g::exact::friction(&[-1e-9; N]);
    for (i, f) in robot.friction.iter().enumerate() {
        assert!((up[i] - down[i] - 2.0 * f.coulomb).abs() <= 1e-6);
    }
}

#[test]
fn puma560_torque_includes_friction() {
    use dynsimp::puma560 as g;
    let mut rng = StdRng::seed_from_u64(32);
    let module = puma560();
    for k in 0..500 {
        let at = where_at(k);
        let q = draw(&mut rng, &module.box_position, at);
        let qd = draw(&mut rng, &module.box_velocity, at);
        let qdd = draw(&mut rng, &module.box_acceleration, at);
        let rigid = g::exact::rigid_body_torque(&q, &qd, &qdd);
        let fr = g::exact::friction(&qd);
        let tau = g::exact::torque(&q, &qd, &qdd);
        for i in 0..N {
            assert_eq!(tau[i], rigid[i] + fr[i]);
        }
    }
}

// ------------------------------------------------------------------------------------------
// gravity G(q) and the Coriolis matrix C(q, q̇)
// ------------------------------------------------------------------------------------------

/// `M(q + t q̇)`'s derivative in t at 0 by the five-point central difference of the numeric
/// reference's CRBA: `Ṁ` along the motion, independent of the symbolic engine.
fn m_dot(robot: &dynsimp_codegen::robot::Robot, q: &Vector, qd: &Vector) -> Matrix {
    let h = 1e-3;
    let at = |t: f64| {
        reference::crba(
            robot,
            &std::array::from_fn::<f64, N, _>(|i| q[i] + t * qd[i]),
        )
    };
    let (a, b, c, d) = (at(2.0 * h), at(h), at(-h), at(-2.0 * h));
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            (-a[(i, j)] + 8.0 * b[(i, j)] - 8.0 * c[(i, j)] + d[(i, j)]) / (12.0 * h)
        })
    })
}

macro_rules! gravity_and_coriolis {
    ($test:ident, $bounds_test:ident, $m:ident, $seed:expr) => {
        #[test]
        fn $test() {
            use dynsimp::$m as g;
            let module = module!($m);
            let robot = dynsimp_codegen::robot::load(Path::new(module.file)).expect("loads");
            let mut rng = StdRng::seed_from_u64($seed);
            let (mut worst_g, mut worst_h, mut worst_skew): (f64, f64, f64) = (0.0, 0.0, 0.0);
            for k in 0..300 {
                let at = where_at(k);
                let q = draw(&mut rng, &module.box_position, at);
                let qd = draw(&mut rng, &module.box_velocity, at);
                let grav = g::full::gravity(&q);
                let e = relative_difference(&grav, reference::gravity_vector(&robot, &q).as_slice());
                assert!(e <= 1e-9, "{}: G vs reference {e:e} at {q:?}", module.file);
                worst_g = worst_g.max(e);
                // C q̇ + G = H
                let c = g::full::coriolis_matrix(&q, &qd);
                let h: Vec<f64> = (0..N)
                    .map(|i| grav[i] + (0..N).map(|j| c[i][j] * qd[j]).sum::<f64>())
                    .collect();
                let e = relative_difference(&h, reference::h_vector(&robot, &q, &qd).as_slice());
                assert!(e <= 1e-9, "{}: C qd + G vs reference H {e:e}", module.file);
                worst_h = worst_h.max(e);
                // Ṁ − 2C skew-symmetric
                let md = m_dot(&robot, &q, &qd);
                let scale = (0..N)
                    .flat_map(|i| (0..N).map(move |j| (i, j)))
                    .map(|(i, j)| md[i][j].abs().max(2.0 * c[i][j].abs()))
                    .fold(0.0, f64::max);
                for i in 0..N {
                    for j in 0..N {
                        let s = (md[i][j] - 2.0 * c[i][j]) + (md[j][i] - 2.0 * c[j][i]);
                        let e = s.abs() / scale.max(f64::MIN_POSITIVE);
                        assert!(e <= 1e-9, "{}: (Ṁ − 2C) not skew at ({i},{j}): {e:e}", module.file);
                        worst_skew = worst_skew.max(e);
                    }
                }
            }
            eprintln!(
                "{}: G vs reference {worst_g:e}, C qd + G vs H {worst_h:e}, skew(Ṁ − 2C) {worst_skew:e}",
                module.file
            );
        }

        /// The simplified G and C (top level, f32, with_params) within their bounds at 10^5
        /// states of the box.
        #[test]
        fn $bounds_test() {
            use dynsimp::$m as g;
            let module = module!($m);
            let mut rng = StdRng::seed_from_u64($seed + 100);
            let p = g::with_params::Params::FILE;
            let (mut worst_g, mut worst_c, mut worst_g32): (f64, f64, f64) = (0.0, 0.0, 0.0);
            let ratio = |e: f64, b: f64| if b > 0.0 { e / b } else { 0.0 };
            for k in 0..100_000 {
                let at = where_at(k);
                let q = draw(&mut rng, &module.box_position, at);
                let qd = draw(&mut rng, &module.box_velocity, at);
                let (gf, gs) = (g::full::gravity(&q), g::gravity(&q));
                let (cf, cs) = (g::full::coriolis_matrix(&q, &qd), g::coriolis_matrix(&q, &qd));
                let q32 = q.map(|x| x as f32);
                let g32 = widen(&g::f32::gravity(&q32));
                let gf32 = g::full::gravity(&widen(&q32));
                for i in 0..N {
                    let e = (gf[i] - gs[i]).abs();
                    let b = g::GRAVITY_ERROR_BOUND[i];
                    assert!(e <= b + 1e-12 * (1.0 + gf[i].abs()), "{}: G{} error {e} > {b}", module.file, i + 1);
                    worst_g = worst_g.max(ratio(e, b));
                    let e32 = (gf32[i] - g32[i]).abs();
                    let b32 = g::f32::GRAVITY_ERROR_BOUND[i];
                    assert!(e32 <= b32 + 1e-12 * (1.0 + gf32[i].abs()), "{}: f32 G{} error {e32} > {b32}", module.file, i + 1);
                    worst_g32 = worst_g32.max(ratio(e32, b32));
                    for j in 0..N {
                        let e = (cf[i][j] - cs[i][j]).abs();
                        let b = g::CORIOLIS_ERROR_BOUND[i][j];
                        assert!(e <= b + 1e-12 * (1.0 + cf[i][j].abs()), "{}: C{}{} error {e} > {b}", module.file, i + 1, j + 1);
                        worst_c = worst_c.max(ratio(e, b));
                    }
                }
                if k % 100 == 0 {
                    // with_params is the harmonic form with run-time parameters
                    let gh = g::harmonic::gravity(&q);
                    assert!(relative_difference(&g::with_params::gravity(&q, &p), &gh) <= 1e-12);
                    for i in 0..N {
                        let b = g::harmonic::GRAVITY_ERROR_BOUND[i];
                        assert!((gf[i] - gh[i]).abs() <= b + 1e-12 * (1.0 + gf[i].abs()));
                    }
                    let cp = g::with_params::coriolis_matrix(&q, &qd, &p);
                    let flat = |m: &Matrix| m.iter().flatten().copied().collect::<Vec<f64>>();
                    assert!(relative_difference(&flat(&cp), &flat(&cs)) <= 1e-12);
                }
            }
            eprintln!(
                "{}: worst error / bound over 1e5 states: G {worst_g:.3}, C {worst_c:.3}, f32 G {worst_g32:.3}",
                module.file
            );
        }
    };
}

gravity_and_coriolis!(
    kr500_gravity_and_coriolis_match_reference,
    kr500_gravity_and_coriolis_within_bounds,
    kuka_kr500_2mt,
    40
);
gravity_and_coriolis!(
    puma560_gravity_and_coriolis_match_reference,
    puma560_gravity_and_coriolis_within_bounds,
    puma560,
    41
);

// ------------------------------------------------------------------------------------------
// forward dynamics
// ------------------------------------------------------------------------------------------

/// `M⁻¹ (Γ − H − F_fr)` by nalgebra's Cholesky of the numeric reference's `M`.
fn reference_forward(
    robot: &dynsimp_codegen::robot::Robot,
    q: &Vector,
    qd: &Vector,
    tau: &Vector,
) -> Vec<f64> {
    let m = reference::crba(robot, q);
    let rhs = nalgebra::DVector::from_column_slice(tau)
        - reference::h_vector(robot, q, qd)
        - reference::friction(robot, qd);
    m.cholesky()
        .expect("M is positive definite")
        .solve(&rhs)
        .as_slice()
        .to_vec()
}

macro_rules! forward_dynamics {
    ($test:ident, $m:ident, $seed:expr) => {
        #[test]
        fn $test() {
            use dynsimp::$m as g;
            let module = module!($m);
            let robot = dynsimp_codegen::robot::load(Path::new(module.file)).expect("loads");
            let mut rng = StdRng::seed_from_u64($seed);
            let (mut worst_exact, mut worst_trip, mut worst_simplified): (f64, f64, f64) =
                (0.0, 0.0, 0.0);
            let p = g::with_params::Params::FILE;
            for k in 0..1000 {
                let at = where_at(k);
                let q = draw(&mut rng, &module.box_position, at);
                let qd = draw(&mut rng, &module.box_velocity, at);
                let qdd = draw(&mut rng, &module.box_acceleration, at);
                let tau = g::exact::torque(&q, &qd, &qdd);
                // the exact model's forward dynamics against the reference's M, H, friction
                let fd = g::exact::forward_dynamics(&q, &qd, &tau).expect("M is positive definite");
                let e = relative_difference(&fd, &reference_forward(&robot, &q, &qd, &tau));
                assert!(e <= 1e-9, "{}: exact forward dynamics vs reference {e:e}", module.file);
                worst_exact = worst_exact.max(e);
                // and it inverts the torque
                let e = relative_difference(&fd, &qdd);
                assert!(e <= 1e-9, "{}: forward_dynamics(torque(q̈)) ≠ q̈: {e:e}", module.file);
                worst_trip = worst_trip.max(e);
                // the simplified one solves M_s q̈ = Γ − H_s − F_fr,s of its own module
                let fs = g::forward_dynamics(&q, &qd, &tau).expect("M_s is positive definite");
                let (ms, hs) = g::mass_matrix_and_h_vector(&q, &qd);
                let m = nalgebra::DMatrix::from_fn(N, N, |i, j| ms[i][j]);
                let friction = file_friction(&module, &qd);
                let rhs = nalgebra::DVector::from_fn(N, |i, _| tau[i] - hs[i] - friction[i]);
                let want = m.cholesky().expect("M_s positive definite").solve(&rhs);
                let e = relative_difference(&fs, want.as_slice());
                assert!(e <= 1e-9, "{}: simplified forward dynamics vs its M_s, H_s: {e:e}", module.file);
                worst_simplified = worst_simplified.max(e);
                if k % 10 == 0 {
                    let fp = g::with_params::forward_dynamics(&q, &qd, &tau, &p).expect("PD");
                    let fh = {
                        let (mh, hh) = g::with_params::mass_matrix_and_h_vector(&q, &qd, &p);
                        let m = nalgebra::DMatrix::from_fn(N, N, |i, j| mh[i][j]);
                        let rhs = nalgebra::DVector::from_fn(N, |i, _| tau[i] - hh[i] - friction[i]);
                        m.cholesky().expect("PD").solve(&rhs)
                    };
                    assert!(relative_difference(&fp, fh.as_slice()) <= 1e-9);
                    let f32 = g::f32::forward_dynamics(
                        &q.map(|x| x as f32),
                        &qd.map(|x| x as f32),
                        &tau.map(|x| x as f32),
                    )
                    .expect("PD in f32");
                    let e = relative_difference(&widen(&f32), &fs);
                    assert!(e <= 1e-2, "{}: f32 forward dynamics far off: {e:e}", module.file);
                }
            }
            // NaN input: `None`, no panic
            let mut q = [0.1; N];
            q[1] = f64::NAN;
            assert_eq!(g::forward_dynamics(&q, &[0.0; N], &[0.0; N]), None);
            assert_eq!(g::exact::forward_dynamics(&q, &[0.0; N], &[0.0; N]), None);
            eprintln!(
                "{}: forward dynamics: exact vs reference {worst_exact:e}, round trip {worst_trip:e}, simplified vs its own M_s {worst_simplified:e}",
                module.file
            );
        }
    };
}

forward_dynamics!(kr500_forward_dynamics, kuka_kr500_2mt, 50);
forward_dynamics!(puma560_forward_dynamics, puma560, 51);

/// `forward_dynamics_with_bound`: the same `q̈_s` as `forward_dynamics`, and the exact
/// model's acceleration under the same torques within the bound at 10⁵ states of the box
/// (torques from the exact model at a box acceleration, so of the size a controller sends).
macro_rules! forward_dynamics_bound {
    ($test:ident, $m:ident, $seed:expr) => {
        #[test]
        fn $test() {
            use dynsimp::$m as g;
            let module = module!($m);
            let mut rng = StdRng::seed_from_u64($seed);
            let (mut worst, mut proven) = (0.0_f64, 0);
            let states = 100_000;
            for k in 0..states {
                let at = where_at(k);
                let q = draw(&mut rng, &module.box_position, at);
                let qd = draw(&mut rng, &module.box_velocity, at);
                let qdd = draw(&mut rng, &module.box_acceleration, at);
                let tau = g::exact::torque(&q, &qd, &qdd);
                let (fs, bound) = g::forward_dynamics_with_bound(&q, &qd, &tau).expect("PD");
                assert_eq!(Some(fs), g::forward_dynamics(&q, &qd, &tau));
                if bound.iter().any(|b| b.is_infinite()) {
                    continue;
                }
                proven += 1;
                let exact = g::exact::forward_dynamics(&q, &qd, &tau).expect("PD");
                for i in 0..N {
                    let e = (exact[i] - fs[i]).abs();
                    let slack = 1e-9 * (1.0 + exact[i].abs());
                    assert!(e <= bound[i] + slack, "{}: q̈{} error {e} > bound {} at {q:?}", module.file, i + 1, bound[i]);
                    if bound[i] > slack {
                        worst = worst.max(e / bound[i]);
                    }
                }
            }
            assert!(proven > 0, "{}: no state with a finite bound", module.file);
            eprintln!(
                "{}: forward dynamics bound finite at {proven} of {states} states; worst error / bound {worst:.3}",
                module.file
            );
        }
    };
}

forward_dynamics_bound!(kr500_forward_dynamics_within_bound, kuka_kr500_2mt, 60);
forward_dynamics_bound!(puma560_forward_dynamics_within_bound, puma560, 61);
