//! The interval simplification against the paper and against sampling of its bounds.

mod common;

use std::path::Path;

use common::chains::random_chain_with;
use dynsimp_codegen::harmonic::{compress, TermKind};
use dynsimp_codegen::model::Model;
use dynsimp_codegen::params::{base_model, BaseModel};
use dynsimp_codegen::robot::{load, JointKind, Robot, StateBox};
use dynsimp_codegen::simplify::{simplify, Reference, Simplified, Thresholds};
use dynsimp_codegen::test_support::trajectory::Trajectory;
use dynsimp_codegen::test_support::validate::eval_forms;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn kr500() -> (Robot, BaseModel) {
    let robot = load(Path::new("../robots/kuka_kr500_2mt.toml")).unwrap();
    let base = base_model(&robot, Model::derive(&robot).unwrap()).unwrap();
    (robot, base)
}

/// The paper's figures, retyped as the project's test data (each table names its source).
fn paper() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/paper.toml");
    let text = std::fs::read_to_string(path).expect("tests/data/paper.toml");
    toml::from_str(&text).expect("tests/data/paper.toml is TOML")
}

/// A list of numbers of the test data.
fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("{v} is not a list"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// A lower-triangle matrix of the test data, row by row.
fn triangle(v: &serde_json::Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(numbers).collect()
}

/// The KR500 file writes Tables VI (lengths), II (workspace) and VII (`fsw_test`) as the
/// paper gives them (Table II in degrees there, radians here).
#[test]
fn kr500_file_holds_tables_ii_vi_and_vii() {
    let (robot, _) = kr500();
    let figures = paper();
    let lengths = figures["lengths_table_vi"].as_object().unwrap();
    assert_eq!(robot.lengths.len(), lengths.len(), "{:?}", robot.lengths);
    for (name, want) in lengths {
        let got = robot.lengths[name.as_str()];
        assert_eq!(got, want.as_f64().unwrap(), "length {name}");
    }
    let deg = std::f64::consts::PI / 180.0;
    let close = |got: f64, want: f64, what: &str| {
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{what}: {got} vs {want}"
        )
    };
    let table_ii = &figures["workspace_table_ii"];
    let ws = &robot.workspace;
    for (j, row) in table_ii["position_deg"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let r = numbers(row);
        close(ws.position[j].lo, r[0] * deg, &format!("q{} low", j + 1));
        close(ws.position[j].hi, r[1] * deg, &format!("q{} high", j + 1));
    }
    for (key, ranges) in [
        ("velocity_deg_s", &ws.velocity),
        ("acceleration_deg_s2", &ws.acceleration),
    ] {
        for (j, v) in numbers(&table_ii[key]).into_iter().enumerate() {
            close(ranges[j].lo, -v * deg, key);
            close(ranges[j].hi, v * deg, key);
        }
    }
    let table_vii = &figures["fsw_test_table_vii"];
    let fsw = robot.state_box(Some("fsw_test")).expect("box fsw_test");
    for (key, ranges) in [
        ("position_rad", &fsw.position),
        ("velocity_rad_s", &fsw.velocity),
        ("acceleration_rad_s2", &fsw.acceleration),
    ] {
        for (j, row) in table_vii[key].as_array().unwrap().iter().enumerate() {
            let r = numbers(row);
            assert_eq!(
                (ranges[j].lo, ranges[j].hi),
                (r[0], r[1]),
                "{key} of joint {}",
                j + 1
            );
        }
    }
}

/// The report's comparison column quotes Section IV: its copy in the library and the test
/// data are two transcriptions of the same figures, and they must agree.
#[test]
fn the_reports_paper_column_is_section_iv() {
    let figures = paper();
    let quoted = dynsimp_codegen::test_support::report::paper_figures("kuka_kr500_2mt", 6)
        .expect("the KR500 has the paper's figures");
    assert!(dynsimp_codegen::test_support::report::paper_figures("puma560", 6).is_none());
    assert_eq!((quoted.kt, quoted.kp), (0.03, 0.01));
    let counts = &figures["term_counts"]["simplified_kt3_kp1"];
    let as_usize = |m: Vec<Vec<f64>>| -> Vec<Vec<usize>> {
        m.into_iter()
            .map(|row| row.into_iter().map(|x| x as usize).collect())
            .collect()
    };
    assert_eq!(quoted.terms_m_after, as_usize(triangle(&counts["M"])));
    let h: Vec<usize> = numbers(&counts["H"])
        .into_iter()
        .map(|x| x as usize)
        .collect();
    assert_eq!(quoted.terms_h_after, h);
    assert_eq!(
        quoted.terms_m_total,
        quoted.terms_m_after.iter().flatten().sum::<usize>()
    );
    assert_eq!(quoted.terms_h_total, h.iter().sum::<usize>());
    let rms = &figures["rms_error_percent_section_iv"];
    assert_eq!(quoted.rms_m, triangle(&rms["M"]));
    assert_eq!(quoted.rms_h, numbers(&rms["H"]));
    assert_eq!(quoted.rms_tau, numbers(&rms["torque"]));
    let global = |key: &str| rms["global"][key].as_f64().unwrap();
    assert_eq!(
        (quoted.global_m, quoted.global_h, quoted.global_tau),
        (global("M"), global("H"), global("torque"))
    );
}

fn th(kt: f64, kp: f64) -> Thresholds {
    Thresholds::paper(kt, kp)
}

fn id(base: &BaseModel, name: &str) -> u16 {
    base.param(name)
        .unwrap_or_else(|| panic!("no base parameter {name}"))
        .id
}

#[test]
fn compressed_term_counts_are_the_papers() {
    let (_, base) = kr500();
    let before = &paper()["term_counts"]["harmonic_form"];
    let counts: Vec<usize> = base
        .model
        .components()
        .iter()
        .map(|(_, p)| compress(p, &base.model.chain).len())
        .collect();
    let want_m: Vec<usize> = before["M"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|row| {
            row.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap() as usize)
        })
        .collect();
    let want_h: Vec<usize> = before["H"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect();
    assert_eq!(&counts[..21], &want_m[..], "M term counts");
    assert_eq!(&counts[21..], &want_h[..], "H term counts");
    let total = |key: &str| before[key].as_u64().unwrap() as usize;
    assert_eq!(counts[..21].iter().sum::<usize>(), total("M_total"));
    assert_eq!(counts[21..].iter().sum::<usize>(), total("H_total"));
}

/// Eq. (15): 4 constants and 6 harmonics whose amplitudes are the paper's closed forms, at
/// random parameter values.
#[test]
fn m44_has_the_structure_of_eq_15() {
    let (_, base) = kr500();
    let m44 = compress(&base.model.m[3][3], &base.model.chain);
    let constants: Vec<_> = m44
        .terms
        .iter()
        .filter(|t| t.kind == TermKind::Constant)
        .collect();
    let harmonics: Vec<_> = m44
        .terms
        .iter()
        .filter(|t| t.kind == TermKind::Harmonic)
        .collect();
    assert_eq!((constants.len(), harmonics.len(), m44.len()), (4, 6, 10));
    let mut rng = StdRng::seed_from_u64(15);
    for _ in 0..20 {
        let mut values = base.values.clone();
        for p in &base.params {
            values[usize::from(p.id)] = rng.gen_range(-50.0..50.0);
        }
        let v = |n: &str| values[usize::from(id(&base, n))];
        // constants: ZZ4R + ZZ6/2 + XX5R/2 + XX6R/4
        let constant_sum: f64 = constants
            .iter()
            .map(|t| t.eval(&[0.0; 6], &[0.0; 18], &values))
            .sum();
        let want = v("ZZ4R") + v("ZZ6") / 2.0 + v("XX5R") / 2.0 + v("XX6R") / 4.0;
        assert!((constant_sum - want).abs() < 1e-12 * want.abs().max(1.0));
        let l5 = 0.235;
        let t0 = (v("XX6R").powi(2) + 4.0 * v("XY6").powi(2)).sqrt();
        let t1 = l5 * v("MX6") + v("XZ6");
        let t2 = l5 * v("MY6") + v("YZ6");
        let t3 = 2.0 * v("ZZ6") - 2.0 * v("XX5R") - v("XX6R");
        let t4 = 4.0 * v("XY5");
        let expected = [
            (vec![0, 0, 0, 0, 0, 2], t0 / 4.0),
            (vec![0, 0, 0, 0, 2, -2], t0 / 8.0),
            (vec![0, 0, 0, 0, 2, -1], (t1 * t1 + t2 * t2).sqrt() / 2.0),
            (vec![0, 0, 0, 0, 2, 0], (t3 * t3 + t4 * t4).sqrt() / 4.0),
            (vec![0, 0, 0, 0, 2, 1], (t1 * t1 + t2 * t2).sqrt() / 2.0),
            (vec![0, 0, 0, 0, 2, 2], t0 / 8.0),
        ];
        for (k, amplitude) in expected {
            let t = harmonics
                .iter()
                .find(|t| t.k == k)
                .unwrap_or_else(|| panic!("no harmonic {k:?}"));
            let a: f64 = t
                .pieces
                .iter()
                .map(|p| p.cos.value * values[usize::from(p.param)])
                .sum();
            let b: f64 = t
                .pieces
                .iter()
                .map(|p| p.sin.value * values[usize::from(p.param)])
                .sum();
            let r = a.hypot(b);
            assert!(
                (r - amplitude).abs() < 1e-12 * amplitude.max(1.0),
                "{k:?}: {r} vs {amplitude}"
            );
        }
    }
}

/// Tables III and IV with the KR500 file's parameters, which were chosen to reproduce them.
#[test]
fn tables_iii_and_iv_as_relations() {
    let (robot, base) = kr500();
    let figures = paper();
    let m44 = &figures["m44"];
    let s = simplify(&base, &robot.workspace, "workspace", th(0.05, 0.15));
    let c = s.component("M44").unwrap();
    let harmonic = |k: &[i32]| c.outcomes.iter().find(|o| o.term.k == k).unwrap();
    // Table III: ratios to the largest harmonic
    let t8 = harmonic(&[0, 0, 0, 0, 2, -1]);
    let t6 = harmonic(&[0, 0, 0, 0, 2, 2]);
    let t10 = harmonic(&[0, 0, 0, 0, 2, 0]);
    assert!(
        (t8.ratio * 100.0 - m44["ratio_percent_table_iii"]["T8"].as_f64().unwrap()).abs() < 0.01
    );
    assert!(
        (t6.ratio * 100.0 - m44["ratio_percent_table_iii"]["T6"].as_f64().unwrap()).abs() < 0.05
    );
    assert_eq!(t10.ratio, 1.0);
    assert!(!t8.kept, "a term at 2.3 % is removed at k_t = 5 %");
    assert!(t6.kept, "a term at 16.8 % is kept at k_t = 5 %");
    // Table IV: the norms of T10 with one parameter zeroed, and e_p
    let table = &m44["t10_norm_without_table_iv"];
    assert!((t10.norm - table["none"].as_f64().unwrap()).abs() < 1e-3);
    for test in &t10.parameter_tests {
        let name = base.param_name(test.param);
        let want = table[name.as_str()].as_f64().unwrap();
        assert!(
            (test.norm_without - want).abs() < 1e-3,
            "{name}: {} vs {want}",
            test.norm_without
        );
        let e = m44["e_p_percent_table_iv"][name.as_str()].as_f64().unwrap();
        assert!((test.e_p * 100.0 - e).abs() < 0.01, "{name}: e_p");
    }
    let xy5 = t10
        .parameter_tests
        .iter()
        .find(|t| base.param_name(t.param) == "XY5")
        .unwrap();
    assert!(xy5.removed, "e_p = 12.96 % is removed at k_p = 15 %");
    let s5 = simplify(&base, &robot.workspace, "workspace", th(0.05, 0.05));
    let t10_5 = s5
        .component("M44")
        .unwrap()
        .outcomes
        .iter()
        .find(|o| o.term.k == [0, 0, 0, 0, 2, 0])
        .unwrap();
    let xy5_5 = t10_5
        .parameter_tests
        .iter()
        .find(|t| base.param_name(t.param) == "XY5")
        .unwrap();
    assert!(!xy5_5.removed, "e_p = 12.96 % is kept at k_p = 5 %");
    // the intervals of Section III.B
    let interval = |v: &serde_json::Value| (v[0].as_f64().unwrap(), v[1].as_f64().unwrap());
    let (lo, hi) = interval(&m44["harmonic_interval"]);
    let ci = s5.component("M44").unwrap().compressed_interval;
    assert!(
        (ci.lo() - lo).abs() < 0.01 && (ci.hi() - hi).abs() < 0.01,
        "compressed {ci}"
    );
    let (lo, hi) = interval(&m44["simplified_interval_kt5"]);
    let si = s5.component("M44").unwrap().simplified_interval;
    assert!(
        (si.lo() - lo).abs() < 0.01 && (si.hi() - hi).abs() < 0.01,
        "simplified {si}"
    );
}

fn random_in(b: &StateBox, rng: &mut StdRng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    // a tenth of the coordinates on a face of the box, where enclosures are tight
    let mut draw = |rs: &[dynsimp_codegen::robot::Range]| -> Vec<f64> {
        rs.iter()
            .map(|r| match rng.gen_range(0..20) {
                0 => r.lo,
                1 => r.hi,
                _ => rng.gen_range(r.lo..=r.hi),
            })
            .collect()
    };
    (draw(&b.position), draw(&b.velocity), draw(&b.acceleration))
}

#[test]
fn harmonic_form_equals_expanded_form() {
    let (robot, base) = kr500();
    let prismatic = random_chain_with(
        3,
        &[
            JointKind::Prismatic,
            JointKind::Revolute,
            JointKind::Revolute,
            JointKind::Prismatic,
        ],
    );
    let prismatic_base = base_model(&prismatic, Model::derive(&prismatic).unwrap()).unwrap();
    for (robot, base) in [(&robot, &base), (&prismatic, &prismatic_base)] {
        let chain = &base.model.chain;
        let forms: Vec<_> = base
            .model
            .components()
            .iter()
            .map(|(_, p)| compress(p, chain))
            .collect();
        let mut rng = StdRng::seed_from_u64(1);
        for _ in 0..300 {
            let (q, qd, _) = random_in(&robot.workspace, &mut rng);
            let slots = chain.slot_values(&q, &qd);
            for ((name, poly), form) in base.model.components().iter().zip(&forms) {
                let want = poly.eval(&slots, &base.values);
                let got = form.eval(&q, &slots, &base.values);
                let scale: f64 = poly
                    .terms()
                    .iter()
                    .map(|(m, c)| (c.value * base.values[usize::from(m.param)]).abs())
                    .sum();
                assert!(
                    (got - want).abs() <= 1e-12 * scale.max(1e-300),
                    "{name}: {got} vs {want}"
                );
            }
        }
    }
}

/// Samples the box: the true error never exceeds the bound, and every value lies in its
/// reported interval (up to the round-off of evaluating in f64). The forms are evaluated by
/// the compiled evaluator the report uses (`validate::eval_forms`, on every core);
/// `harmonic_form_equals_expanded_form` checks the forms themselves against their expansion.
fn check_bounds(
    robot: &Robot,
    base: &BaseModel,
    s: &Simplified,
    state_box: &StateBox,
    samples: usize,
    seed: u64,
) {
    let n = s.dof;
    let mut rng = StdRng::seed_from_u64(seed);
    let mut states = Trajectory {
        t: Vec::with_capacity(samples),
        q: Vec::with_capacity(samples),
        qd: Vec::with_capacity(samples),
        qdd: Vec::with_capacity(samples),
    };
    for k in 0..samples {
        let (q, qd, qdd) = random_in(state_box, &mut rng);
        states.t.push(k as f64);
        states.q.push(q);
        states.qd.push(qd);
        states.qdd.push(qdd);
    }
    let components: Vec<_> = s.components().collect();
    let compressed: Vec<_> = components.iter().map(|c| &c.compressed).collect();
    let simplified: Vec<_> = components.iter().map(|c| &c.simplified).collect();
    let full = eval_forms(base, &compressed, &states);
    let simp = eval_forms(base, &simplified, &states);
    let mut worst_use: f64 = 0.0;
    for (k, c) in components.iter().enumerate() {
        for (&f, &g) in full[k].iter().zip(&simp[k]) {
            let round_off = 1e-12 * (f.abs() + g.abs() + 1.0);
            assert!(
                (f - g).abs() <= c.error_bound() + round_off,
                "{}: error {} > bound {}",
                c.name,
                (f - g).abs(),
                c.error_bound()
            );
            assert!(
                c.compressed_interval.lo() - round_off <= f
                    && f <= c.compressed_interval.hi() + round_off,
                "{}: {f} outside {}",
                c.name,
                c.compressed_interval
            );
            assert!(
                c.simplified_interval.lo() - round_off <= g
                    && g <= c.simplified_interval.hi() + round_off,
                "{}: {g} outside {}",
                c.name,
                c.simplified_interval
            );
            if c.error_bound() > 0.0 {
                worst_use = worst_use.max((f - g).abs() / c.error_bound());
            }
        }
    }
    // components: M's lower triangle row by row, then H
    let m = |v: &[Vec<f64>], t: usize, i: usize, j: usize| {
        v[dynsimp_codegen::test_support::packed_index(i, j)][t]
    };
    for (t, qdd) in states.qdd.iter().enumerate() {
        for i in 0..n {
            let tau = |v: &[Vec<f64>]| {
                v[n * (n + 1) / 2 + i][t] + (0..n).map(|j| m(v, t, i, j) * qdd[j]).sum::<f64>()
            };
            let (tf, ts) = (tau(&full), tau(&simp));
            assert!(
                (tf - ts).abs() <= s.tau_bounds[i] + 1e-12 * (tf.abs() + 1.0),
                "tau{}: {} > {}",
                i + 1,
                (tf - ts).abs(),
                s.tau_bounds[i]
            );
        }
    }
    assert!(
        worst_use > 0.0 && worst_use <= 1.0,
        "{}: sampled error reached {worst_use} of the bounds",
        robot.name
    );
}

fn samples(default: usize) -> usize {
    if std::env::var_os("DYNSIMP_HEAVY_TESTS").is_some() {
        default * 10
    } else {
        default
    }
}

#[test]
fn bounds_hold_on_the_workspace() {
    let (robot, base) = kr500();
    let s = simplify(&base, &robot.workspace, "workspace", th(0.05, 0.05));
    check_bounds(&robot, &base, &s, &robot.workspace, samples(100_000), 5);
}

#[test]
fn bounds_hold_on_the_fsw_test_box() {
    let (robot, base) = kr500();
    let b = robot.state_box(Some("fsw_test")).unwrap().clone();
    let s = simplify(&base, &b, "fsw_test", th(0.03, 0.01));
    check_bounds(&robot, &base, &s, &b, samples(100_000), 6);
}

#[test]
fn bounds_hold_with_every_reference_map_and_prismatic_joints() {
    let robot = random_chain_with(
        9,
        &[
            JointKind::Revolute,
            JointKind::Prismatic,
            JointKind::Revolute,
            JointKind::Revolute,
        ],
    );
    let base = base_model(&robot, Model::derive(&robot).unwrap()).unwrap();
    for g in [Reference::Max, Reference::Sum, Reference::Rms] {
        let s = simplify(
            &base,
            &robot.workspace,
            "workspace",
            Thresholds {
                g,
                ..Thresholds::paper(0.05, 0.05)
            },
        );
        check_bounds(&robot, &base, &s, &robot.workspace, samples(20_000), 7);
    }
}

#[test]
fn negligible_parameters_appear_in_no_kept_term() {
    let (robot, base) = kr500();
    let s = simplify(&base, &robot.workspace, "workspace", th(0.05, 0.05));
    for (neg, comps) in [(&s.negligible_m, &s.m), (&s.negligible_h, &s.h)] {
        for c in comps.iter() {
            for t in &c.simplified.terms {
                for p in t.params() {
                    assert!(
                        !neg.contains(&p),
                        "{} still holds {}",
                        c.name,
                        base.param_name(p)
                    );
                }
            }
        }
        assert!(!neg.is_empty());
    }
    // larger thresholds never keep more
    let looser = simplify(&base, &robot.workspace, "workspace", th(0.10, 0.10));
    let total = |s: &Simplified| s.components().map(|c| c.simplified.len()).sum::<usize>();
    assert!(total(&looser) <= total(&s));
}
