//! Properties of the model in base parameters: the KR500's M44 is the paper's Eq. (12), the
//! structural zeros are exact, M is symmetric positive definite, the base-parameter model
//! equals the standard-parameter one, and robot files in `[base_parameters]` form work.

mod common;

use std::path::{Path, PathBuf};

use common::chains::random_chain;
use common::{random_state, relative_difference, scratch, write, Scratch};
use dynsimp_codegen::model::{standard, Model};
use dynsimp_codegen::params::{base_model, BaseModel, ParamsError};
use dynsimp_codegen::robot::{self, Inertials, Robot};
use dynsimp_codegen::symbolic::{Coef, Mono, Poly, Ring};
use rand::rngs::StdRng;
use rand::SeedableRng;

/// L5 of Table VI (m).
const L5: f64 = 0.235;

fn robot_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots")
        .join(name)
}

fn kr500() -> Robot {
    robot::load(&robot_file("kuka_kr500_2mt.toml")).expect("the KR500 file loads")
}

fn base_of(robot: &Robot) -> BaseModel {
    let model = Model::derive(robot).expect("model");
    base_model(robot, model).expect("base parameters")
}

fn standard_values(robot: &Robot) -> Vec<f64> {
    let Inertials::Standard(links) = &robot.inertials else {
        panic!("standard parameters needed")
    };
    links.iter().flat_map(|l| l.as_array()).collect()
}

/// `M` flattened row-major, then `H`.
fn flat(m: &[Vec<f64>], h: &[f64]) -> (Vec<f64>, Vec<f64>) {
    (m.iter().flatten().copied().collect(), h.to_vec())
}

// ---------------------------------------------------------------------------------------
// M44 is Eq. (12).

/// The symbols of Eq. (12) as polynomials of the KR500's base model.
struct Symbols<'a> {
    base: &'a BaseModel,
}

impl Symbols<'_> {
    fn ring(&self) -> &Ring {
        &self.base.model.chain.ring
    }
    /// `s_j` (1-based j): the slot of sin(q_j).
    fn s(&self, j: usize) -> Poly {
        Poly::var(self.base.model.chain.joints[j - 1].position_slot)
    }
    /// `c_j`: the slot after the sine.
    fn c(&self, j: usize) -> Poly {
        Poly::var(self.base.model.chain.joints[j - 1].position_slot + 1)
    }
    fn p(&self, name: &str) -> Poly {
        let p = self.base.param(name).unwrap_or_else(|| panic!("no {name}"));
        Poly::param(p.id)
    }
    fn product(&self, factors: &[Poly]) -> Poly {
        factors
            .iter()
            .fold(Poly::constant(1.0), |acc, f| self.ring().mul(&acc, f))
    }
}

/// A number as a coefficient for the expected polynomial: only the value is compared (the
/// model's fingerprint of L5 is a random field element).
fn number(x: f64) -> Poly {
    Poly::coef(Coef::new(x, dynsimp_codegen::test_support::from_f64(x)))
}

/// Eq. (12) term by term, with `s6`, `c6` the given polynomials:
/// `ZZ4R + ZZ6 c5² + 2XY5 c5 s5 + 2L5 MY6 c5 c6 s5 + 2YZ6 c5 c6 s5 + XX5R s5²
///  + 2L5 MX6 c5 s5 s6 + 2XZ6 c5 s5 s6 + 2XY6 c6 s5² s6 + XX6R s5² s6²`.
fn eq12(x: &Symbols, s6: &Poly, c6: &Poly) -> Poly {
    let (s5, c5) = (x.s(5), x.c(5));
    let two = Poly::constant(2.0);
    let two_l5 = number(2.0 * L5);
    let terms = [
        x.p("ZZ4R"),
        x.product(&[x.p("ZZ6"), c5.clone(), c5.clone()]),
        x.product(&[two.clone(), x.p("XY5"), c5.clone(), s5.clone()]),
        x.product(&[
            two_l5.clone(),
            x.p("MY6"),
            c5.clone(),
            c6.clone(),
            s5.clone(),
        ]),
        x.product(&[two.clone(), x.p("YZ6"), c5.clone(), c6.clone(), s5.clone()]),
        x.product(&[x.p("XX5R"), s5.clone(), s5.clone()]),
        x.product(&[two_l5, x.p("MX6"), c5.clone(), s5.clone(), s6.clone()]),
        x.product(&[two.clone(), x.p("XZ6"), c5.clone(), s5.clone(), s6.clone()]),
        x.product(&[
            two,
            x.p("XY6"),
            c6.clone(),
            s5.clone(),
            s5.clone(),
            s6.clone(),
        ]),
        x.product(&[x.p("XX6R"), s5.clone(), s5.clone(), s6.clone(), s6.clone()]),
    ];
    terms.iter().fold(Poly::zero(), |acc, t| acc.add(t))
}

/// Same monomials (parameter and exponents) in the same canonical order, and coefficient
/// values equal to `tol`; `Err` says where they differ.
fn same_terms(a: &Poly, b: &Poly, tol: f64) -> Result<(), String> {
    if a.len() != b.len() {
        return Err(format!("{} terms vs {}", a.len(), b.len()));
    }
    for (k, ((ma, ca), (mb, cb))) in a.terms().iter().zip(b.terms()).enumerate() {
        if ma != mb {
            return Err(format!("term {k}: {ma:?} vs {mb:?}"));
        }
        if (ca.value - cb.value).abs() > tol {
            return Err(format!("term {k}: {} vs {}", ca.value, cb.value));
        }
    }
    Ok(())
}

#[test]
fn kr500_m44_is_eq_12_with_s6_c6_of_the_joint_coordinate() {
    let base = base_of(&kr500());
    let x = Symbols { base: &base };
    let m44 = &base.model.m[3][3];
    // The paper writes s_i, c_i for sin(q_i), cos(q_i), q_i the joint coordinate: Table I's
    // θ6 = −π/2 + q6 offset is already inside the model, and Eq. (12) matches with
    // s6 = sin(q6), c6 = cos(q6). (c5² is 1 − s5² in the canonical form on both sides.)
    let expected = eq12(&x, &x.s(6), &x.c(6));
    assert_eq!(expected.len(), 11, "ZZ6 c5² splits into ZZ6 − ZZ6 s5²");
    if let Err(e) = same_terms(m44, &expected, 1e-14) {
        panic!(
            "M44 is not Eq. (12): {e}\n  model:    {}\n  expected: {}",
            base.format(m44),
            base.format(&expected)
        );
    }
    // Read with s6, c6 of the DH angle θ6 = q6 − π/2 instead (sin θ6 = −c6, cos θ6 = s6 in
    // terms of q6), Eq. (12) is a different function of q6: that convention does NOT match.
    let theta_convention = eq12(&x, &x.c(6).neg(), &x.s(6));
    assert!(
        same_terms(m44, &theta_convention, 1e-14).is_err(),
        "M44 unexpectedly matches the θ convention"
    );
}

// ---------------------------------------------------------------------------------------
// Structure: exact zeros.

#[test]
fn kr500_m_does_not_depend_on_q1() {
    let robot = kr500();
    let standard_model = Model::derive(&robot).unwrap();
    let base = base_of(&robot);
    for model in [&standard_model, &base.model] {
        let s1 = model.chain.joints[0].position_slot;
        for (i, row) in model.m.iter().enumerate() {
            for (j, entry) in row.iter().enumerate() {
                for (mono, _) in entry.terms() {
                    assert!(
                        mono.exps[s1] == 0 && mono.exps[s1 + 1] == 0,
                        "M{}{} has a term in s1 or c1: {mono:?}",
                        i + 1,
                        j + 1
                    );
                }
            }
        }
    }
}

#[test]
fn kr500_m66_is_the_single_term_zz6() {
    let base = base_of(&kr500());
    let m66 = &base.model.m[5][5];
    assert_eq!(m66.len(), 1, "M66 = {}", base.format(m66));
    let (mono, coef) = m66.terms()[0];
    assert_eq!(base.param_name(mono.param), "ZZ6");
    assert_eq!(mono.without_param(), Mono::ONE, "no trigonometric factor");
    assert_eq!(coef.value, 1.0);
    assert_eq!(base.format(m66), "ZZ6");
}

// ---------------------------------------------------------------------------------------
// Numerics.

/// Whether the symmetric matrix `a` is positive definite (Cholesky).
fn positive_definite(a: &[Vec<f64>]) -> bool {
    let n = a.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = a[i][i] - s;
                if d.is_nan() || d <= 0.0 {
                    return false;
                }
                l[i][i] = d.sqrt();
            } else {
                l[i][j] = (a[i][j] - s) / l[j][j];
            }
        }
    }
    true
}

#[test]
fn kr500_m_is_symmetric_positive_definite() {
    let robot = kr500();
    let base = base_of(&robot);
    let evaluator = base.model.evaluator();
    let mut rng = StdRng::seed_from_u64(44);
    for k in 0..1000 {
        let (q, qd, _) = random_state(&robot, &mut rng);
        let (m, _) = evaluator.eval(&q, &qd, &base.values);
        for (i, row) in m.iter().enumerate() {
            for (j, x) in row.iter().enumerate().take(i) {
                assert_eq!(
                    *x,
                    m[j][i],
                    "state {k}: M{}{} ≠ M{}{}",
                    i + 1,
                    j + 1,
                    j + 1,
                    i + 1
                );
            }
        }
        assert!(positive_definite(&m), "state {k} (q = {q:?}): M = {m:?}");
    }
}

/// Max relative difference between the base-parameter model and the standard-parameter one
/// over `states` random states.
fn base_vs_standard(robot: &Robot, states: usize, seed: u64) -> f64 {
    let model = Model::derive(robot).unwrap();
    let values = standard_values(robot);
    let base = base_model(robot, model.clone()).expect("a full-rank base set");
    let (standard_eval, base_eval) = (model.evaluator(), base.model.evaluator());
    let mut rng = StdRng::seed_from_u64(seed);
    let mut worst: f64 = 0.0;
    for _ in 0..states {
        let (q, qd, _) = random_state(robot, &mut rng);
        let (m_std, h_std) = standard_eval.eval(&q, &qd, &values);
        let (m_base, h_base) = base_eval.eval(&q, &qd, &base.values);
        let (a, b) = (flat(&m_std, &h_std), flat(&m_base, &h_base));
        worst = worst
            .max(relative_difference(&a.0, &b.0))
            .max(relative_difference(&a.1, &b.1));
    }
    worst
}

#[test]
fn kr500_base_model_equals_standard_model() {
    let err = base_vs_standard(&kr500(), 1000, 3);
    assert!(err < 1e-10, "relative difference {err:e}");
}

#[test]
fn puma560_base_model_equals_standard_model() {
    let robot = robot::load(&robot_file("puma560.toml")).unwrap();
    let err = base_vs_standard(&robot, 1000, 4);
    assert!(err < 1e-10, "relative difference {err:e}");
}

/// The chain without rotor inertias (then none is modelled).
fn without_rotors(mut robot: Robot) -> Robot {
    if let Inertials::Standard(links) = &mut robot.inertials {
        for l in links {
            l.ia = 0.0;
        }
    }
    robot
}

#[test]
fn generic_seven_joint_chain_base_model_equals_standard_model() {
    // generic twists and offsets: the rank analysis must still find a full-rank base set
    // (base_model fails otherwise)
    let robot = without_rotors(random_chain(77, 7));
    let err = base_vs_standard(&robot, 200, 5);
    assert!(err < 1e-10, "relative difference {err:e}");
}

#[test]
fn generic_seven_joint_chain_with_rotor_inertias_has_a_base_set() {
    // Ia1 has the same column as ZZ1 (both only multiply q̇1²/2): it must be grouped, not
    // reported as an ungrouped dependency
    let robot = random_chain(77, 7);
    let err = base_vs_standard(&robot, 200, 6);
    assert!(err < 1e-10, "relative difference {err:e}");
}

// ---------------------------------------------------------------------------------------
// The KR500's base parameters.

/// A relation as `standard name → coefficient`; panics if it has a variable factor.
fn relation_terms(base: &BaseModel, name: &str) -> Vec<(String, f64)> {
    let p = base.param(name).unwrap_or_else(|| panic!("no {name}"));
    p.relation
        .terms()
        .iter()
        .map(|(m, c)| {
            assert_eq!(
                m.without_param(),
                Mono::ONE,
                "{name}: geometric factor in {m:?}"
            );
            (standard::name(m.param), c.value)
        })
        .collect()
}

#[track_caller]
fn assert_relation(base: &BaseModel, name: &str, expected: &[(&str, f64)]) {
    let mut got = relation_terms(base, name);
    let mut want: Vec<(String, f64)> = expected.iter().map(|(n, v)| (n.to_string(), *v)).collect();
    got.sort_by(|a, b| a.0.cmp(&b.0));
    want.sort_by(|a, b| a.0.cmp(&b.0));
    let names = |v: &[(String, f64)]| v.iter().map(|t| t.0.clone()).collect::<Vec<_>>();
    assert_eq!(
        names(&got),
        names(&want),
        "{name}: parameters of the relation"
    );
    for ((n, g), (_, w)) in got.iter().zip(&want) {
        assert!(
            (g - w).abs() <= 1e-14,
            "{name}: coefficient of {n}: {g} vs {w}"
        );
    }
}

#[test]
fn kr500_has_36_base_parameters_with_khalil_relations() {
    let base = base_of(&kr500());
    let names: Vec<&str> = base.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names.len(), 36, "{names:?}");
    for n in [
        "ZZ1R", "MX2R", "XY3R", "XZ3", "MX4", "XX5R", "XY5", "XX6R", "ZZ6", "ZZ4R", "XY6", "XZ6",
        "YZ6", "MX6", "MY6",
    ] {
        assert!(names.contains(&n), "{n} missing from {names:?}");
    }
    assert_relation(&base, "ZZ4R", &[("ZZ4", 1.0), ("YY5", 1.0)]);
    assert_relation(
        &base,
        "XX5R",
        &[
            ("XX5", 1.0),
            ("YY5", -1.0),
            ("YY6", 1.0),
            ("MZ6", -2.0 * L5),
            ("M6", L5 * L5),
        ],
    );
    assert_relation(&base, "XX6R", &[("XX6", 1.0), ("YY6", -1.0)]);
    assert_relation(&base, "ZZ6", &[("ZZ6", 1.0)]);
}

// ---------------------------------------------------------------------------------------
// Files in `[base_parameters]` form.

/// A robot file in a scratch directory, removed with it.
struct ScratchFile {
    _dir: Scratch,
    path: PathBuf,
}

/// The KR500 file with its `[[links]]` replaced by a `[base_parameters]` table of `values`.
fn kr500_in_base_form(values: &[(String, f64)], name: &str) -> ScratchFile {
    let text = std::fs::read_to_string(robot_file("kuka_kr500_2mt.toml")).unwrap();
    // the links are the last tables of the file
    let cut = text.find("\n[[links]]").expect("the file has [[links]]");
    let mut out = text[..cut].to_string();
    out.push_str("\n[base_parameters]\n");
    for (n, v) in values {
        // `{:?}` prints an f64 so that it reads back exactly
        out.push_str(&format!("{n} = {v:?}\n"));
    }
    let dir = scratch(&format!("props-{name}"));
    let path = write(&dir, "kr500_base.toml", &out);
    ScratchFile { _dir: dir, path }
}

fn kr500_base_values() -> Vec<(String, f64)> {
    base_of(&kr500())
        .params
        .iter()
        .map(|p| (p.name.clone(), p.value))
        .collect()
}

#[test]
fn base_parameter_file_evaluates_like_the_standard_one() {
    let file = kr500_in_base_form(&kr500_base_values(), "ok");
    let robot = robot::load(&file.path).expect("the base-form file loads");
    assert!(matches!(robot.inertials, Inertials::Base(_)));
    let from_base = base_of(&robot);
    assert!(from_base.standard_values.is_none());
    let reference_robot = kr500();
    let reference = Model::derive(&reference_robot).unwrap();
    let values = standard_values(&reference_robot);
    let (reference_eval, base_eval) = (reference.evaluator(), from_base.model.evaluator());
    let mut rng = StdRng::seed_from_u64(9);
    for _ in 0..300 {
        let (q, qd, _) = random_state(&reference_robot, &mut rng);
        let (m_std, h_std) = reference_eval.eval(&q, &qd, &values);
        let (m, h) = base_eval.eval(&q, &qd, &from_base.values);
        let (a, b) = (flat(&m_std, &h_std), flat(&m, &h));
        let err = relative_difference(&a.0, &b.0).max(relative_difference(&a.1, &b.1));
        assert!(err < 1e-10, "relative difference {err:e}");
    }
}

#[test]
fn base_parameter_file_with_an_unknown_name_is_an_error() {
    let mut values = kr500_base_values();
    values.push(("XX9R".to_string(), 1.0));
    let file = kr500_in_base_form(&values, "unknown");
    let robot = robot::load(&file.path).expect("names are checked by the params stage");
    let model = Model::derive(&robot).unwrap();
    match base_model(&robot, model) {
        Err(ParamsError::Robot(e)) => {
            assert_eq!(e.file, file.path);
            assert_eq!(e.field, "base_parameters.XX9R");
            assert!(
                e.reason.contains("ZZ4R"),
                "lists the valid names: {}",
                e.reason
            );
        }
        other => panic!("expected an unknown-name error, got {:?}", other.err()),
    }
}

#[test]
fn base_parameter_file_with_a_missing_parameter_is_an_error() {
    let values: Vec<(String, f64)> = kr500_base_values()
        .into_iter()
        .filter(|(n, _)| n != "XX5R")
        .collect();
    let file = kr500_in_base_form(&values, "missing");
    let robot = robot::load(&file.path).unwrap();
    let model = Model::derive(&robot).unwrap();
    match base_model(&robot, model) {
        Err(ParamsError::Robot(e)) => {
            assert_eq!(e.file, file.path);
            assert_eq!(e.field, "base_parameters.XX5R");
            assert!(e.reason.contains("no value"), "{}", e.reason);
        }
        other => panic!("expected a missing-value error, got {:?}", other.err()),
    }
}
