//! The checks a robot description must pass, each a small function with one job.
//!
//! Every function returns the reason in plain words; `file.rs` attaches the file and the
//! field. All comparisons are written so that a NaN fails them.

use super::types::LinkInertia;

/// Words Rust reserves (strict and reserved keywords): a robot name becomes a module name.
const RUST_KEYWORDS: &[&str] = &[
    "abstract", "as", "async", "await", "become", "box", "break", "const", "continue", "crate",
    "do", "dyn", "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl",
    "in", "let", "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref",
    "return", "self", "Self", "static", "struct", "super", "trait", "true", "try", "type",
    "typeof", "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

/// `[A-Za-z_][A-Za-z0-9_]*`.
pub(super) fn identifier(s: &str) -> Result<(), String> {
    let mut chars = s.chars();
    let first_ok = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    if first_ok && chars.all(|c| c.is_ascii_alphanumeric() || c == '_') {
        Ok(())
    } else {
        Err(format!(
            "{s:?} is not a name: use letters, digits and '_', not starting with a digit"
        ))
    }
}

/// An identifier that can also be a Rust module name.
pub(super) fn module_name(s: &str) -> Result<(), String> {
    identifier(s)?;
    if s == "_" || RUST_KEYWORDS.contains(&s) {
        return Err(format!(
            "{s:?} cannot be a Rust module name (the generated model is a module of that name)"
        ));
    }
    Ok(())
}

/// `lo <= hi`.
pub(super) fn ordered_range(lo: f64, hi: f64) -> Result<(), String> {
    if lo <= hi {
        Ok(())
    } else {
        Err(format!("range [{lo}, {hi}] has lo > hi"))
    }
}

/// The single-number form `v` of a velocity or acceleration range (`[-v, v]`).
pub(super) fn symmetric_bound(v: f64) -> Result<(), String> {
    if v >= 0.0 {
        Ok(())
    } else {
        Err(format!(
            "a single number v means [-v, v] and must be >= 0, got {v}"
        ))
    }
}

/// A list of numbers that must be `[lo, hi]`.
pub(super) fn pair(values: &[f64]) -> Result<(f64, f64), String> {
    match values {
        [lo, hi] => Ok((*lo, *hi)),
        _ => Err(format!(
            "a range is two numbers [lo, hi], got {} number(s)",
            values.len()
        )),
    }
}

/// As many entries as the description needs.
pub(super) fn count(given: usize, expected: usize, what: &str, per: &str) -> Result<(), String> {
    if given == expected {
        Ok(())
    } else {
        Err(format!(
            "{given} {what} given, expected {expected} (one per {per})"
        ))
    }
}

/// A mass is not negative.
pub(super) fn mass(m: f64) -> Result<(), String> {
    if m >= 0.0 {
        Ok(())
    } else {
        Err(format!("negative mass {m} kg"))
    }
}

/// A rotor inertia is not negative.
pub(super) fn rotor_inertia(ia: f64) -> Result<(), String> {
    if ia >= 0.0 {
        Ok(())
    } else {
        Err(format!("negative rotor inertia {ia} kg m^2"))
    }
}

/// Every parameter of a link is finite and within its limit (after unit conversion or the
/// parallel-axis theorem), naming the first one that is not.
pub(super) fn inertia_magnitudes(l: &LinkInertia) -> Result<(), String> {
    use super::limits::{within, Quantity};
    let names = [
        "XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M", "Ia",
    ];
    for (k, (x, name)) in l.as_array().iter().zip(names).enumerate() {
        let q = match k {
            6..=8 => Quantity::FirstMoment,
            9 => Quantity::Mass,
            _ => Quantity::Inertia,
        };
        within(*x, q).map_err(|reason| format!("{name} (converted): {reason}"))?;
    }
    Ok(())
}

/// A massless link has no first moments.
pub(super) fn first_moments_need_mass(l: &LinkInertia) -> Result<(), String> {
    if l.m == 0.0 && (l.mx != 0.0 || l.my != 0.0 || l.mz != 0.0) {
        Err(format!(
            "M = 0 but the first moments are not zero (MX = {}, MY = {}, MZ = {})",
            l.mx, l.my, l.mz
        ))
    } else {
        Ok(())
    }
}

/// How strictly an inertia tensor is checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum InertiaCheck {
    /// Positive semi-definite about the centre of mass, and the triangle inequality on the
    /// principal moments: the tensor of some rigid body (the default).
    Physical,
    /// Positive semi-definite about the centre of mass only: for identified or fitted values
    /// that no rigid body has (the file says so explicitly).
    Psd,
}

type Mat3 = [[f64; 3]; 3];

/// The inertia tensor about the frame origin, `[[XX, XY, XZ], [XY, YY, YZ], [XZ, YZ, ZZ]]`.
fn tensor_about_origin(l: &LinkInertia) -> Mat3 {
    [[l.xx, l.xy, l.xz], [l.xy, l.yy, l.yz], [l.xz, l.yz, l.zz]]
}

/// `M (|c|² 1 − c cᵀ)` with `c = MS / M`: what the parallel-axis theorem adds at the origin.
fn parallel_axis_shift(l: &LinkInertia) -> Mat3 {
    if l.m <= 0.0 {
        return [[0.0; 3]; 3];
    }
    let c = [l.mx / l.m, l.my / l.m, l.mz / l.m];
    let c2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    let mut s = [[0.0; 3]; 3];
    for (i, row) in s.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            let diag = if i == j { c2 } else { 0.0 };
            *v = l.m * (diag - c[i] * c[j]);
        }
    }
    s
}

fn trace(a: &Mat3) -> f64 {
    a[0][0] + a[1][1] + a[2][2]
}

fn sub(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut r = *a;
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v -= b[i][j];
        }
    }
    r
}

fn max_abs(a: &Mat3) -> f64 {
    a.iter().flatten().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// The eigenvalues of a symmetric 3×3 matrix, ascending (trigonometric method, Smith 1961).
///
/// Used for the messages; the decisions use [`positive_semidefinite`], which is not
/// sensitive to the `√ε` error this method has for nearly equal eigenvalues.
pub(super) fn symmetric_eigenvalues(a: &Mat3) -> [f64; 3] {
    let s = max_abs(a);
    if s == 0.0 {
        return [0.0; 3];
    }
    if !s.is_finite() {
        return [f64::NAN; 3];
    }
    let b = a.map(|row| row.map(|x| x / s));
    let p1 = b[0][1] * b[0][1] + b[0][2] * b[0][2] + b[1][2] * b[1][2];
    let q = (b[0][0] + b[1][1] + b[2][2]) / 3.0;
    let p2 = (b[0][0] - q).powi(2) + (b[1][1] - q).powi(2) + (b[2][2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if p == 0.0 {
        return [q * s; 3];
    }
    let c = |i: usize, j: usize| (b[i][j] - if i == j { q } else { 0.0 }) / p;
    let det = c(0, 0) * (c(1, 1) * c(2, 2) - c(1, 2) * c(2, 1))
        - c(0, 1) * (c(1, 0) * c(2, 2) - c(1, 2) * c(2, 0))
        + c(0, 2) * (c(1, 0) * c(2, 1) - c(1, 1) * c(2, 0));
    let r = (det / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let largest = q + 2.0 * p * phi.cos();
    let smallest = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    let middle = 3.0 * q - largest - smallest;
    let mut e = [smallest * s, middle * s, largest * s];
    e.sort_by(f64::total_cmp);
    e
}

/// Whether `a + tol·1` admits a Cholesky (LDLᵀ) factorisation, i.e. `a` is positive
/// semi-definite up to `tol`. Backward stable, so exact to rounding for `tol ≫ ε‖a‖`.
pub(super) fn positive_semidefinite(a: &Mat3, tol: f64) -> bool {
    let s = max_abs(a).max(tol);
    if s == 0.0 {
        return true;
    }
    if !s.is_finite() {
        return false;
    }
    let m = |i: usize, j: usize| a[i][j] / s + if i == j { tol / s } else { 0.0 };
    let d0 = m(0, 0);
    if !positive(d0) {
        return false;
    }
    let l10 = m(1, 0) / d0;
    let l20 = m(2, 0) / d0;
    let d1 = m(1, 1) - l10 * l10 * d0;
    if !positive(d1) {
        return false;
    }
    let l21 = (m(2, 1) - l20 * l10 * d0) / d1;
    let d2 = m(2, 2) - l20 * l20 * d0 - l21 * l21 * d1;
    positive(d2)
}

/// `x > 0`, false for NaN.
fn positive(x: f64) -> bool {
    x > 0.0
}

/// About six significant digits, plainly written where that is short.
fn num(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 {
        "0".to_string()
    } else if (1e-3..1e6).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.5e}")
    }
}

fn fmt3(e: &[f64; 3]) -> String {
    format!("{}, {}, {}", num(e[0]), num(e[1]), num(e[2]))
}

/// The inertia tensor moved to the centre of mass is that of a rigid body: positive
/// semi-definite, and (for [`InertiaCheck::Physical`]) its principal moments satisfy the
/// triangle inequality `λ_i ≤ λ_j + λ_k`. Tolerance: `1e-9 × trace + 1e-12` (kg m²).
pub(super) fn inertia_tensor(l: &LinkInertia, check: InertiaCheck) -> Result<(), String> {
    let origin = tensor_about_origin(l);
    let shift = parallel_axis_shift(l);
    let com = sub(&origin, &shift);
    if !com.iter().flatten().all(|x| x.is_finite()) {
        return Err(
            "inertial values out of range: the tensor about the centre of mass overflows"
                .to_string(),
        );
    }
    let tol = 1e-9 * (trace(&origin).abs() + trace(&shift).abs()) + 1e-12;
    if !positive_semidefinite(&com, tol) {
        let e = symmetric_eigenvalues(&com);
        return Err(format!(
            "inertia tensor about the centre of mass is not positive semi-definite: \
             eigenvalues {} kg m^2 (tolerance {tol:.1e})",
            fmt3(&e)
        ));
    }
    if check == InertiaCheck::Physical {
        // Triangle inequality on the principal moments ⟺ the second-moment matrix
        // Σ = (tr I / 2)·1 − I is positive semi-definite (its eigenvalues are
        // (λ_j + λ_k − λ_i) / 2).
        let half = trace(&com) / 2.0;
        let mut sigma = com;
        for (i, row) in sigma.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = if i == j { half - *v } else { -*v };
            }
        }
        if !positive_semidefinite(&sigma, tol / 2.0) {
            let e = symmetric_eigenvalues(&com);
            return Err(format!(
                "principal moments about the centre of mass {} kg m^2 violate the triangle \
                 inequality: {} > {} + {} (no rigid body has this tensor; if the \
                 values are identified rather than physical, say so with \
                 inertia_check = \"psd\")",
                fmt3(&e),
                num(e[2]),
                num(e[0]),
                num(e[1])
            ));
        }
    }
    Ok(())
}
