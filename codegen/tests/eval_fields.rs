//! `dynsimp eval`: every field against the independent numeric reference, the three formats
//! carrying the same numbers, and an error in the middle of a long file.

mod common;

use common::reference::{
    crba, forward_dynamics_derivatives, friction, gravity_derivative, gravity_vector, h_vector,
    rnea, tool_jacobian, torque_derivatives,
};
use common::*;
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use serde_json::Value;

fn states_jsonl(robot: &dynsimp_codegen::robot::Robot, count: usize, seed: u64) -> String {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut text = String::new();
    for k in 0..count {
        let (q, qd, qdd) = random_state(robot, &mut rng);
        // every other state with torques, for forward dynamics
        let tau = if k % 2 == 0 {
            format!(
                ",\"tau\":{:?}",
                qdd.iter().map(|x| 100.0 * x).collect::<Vec<_>>()
            )
        } else {
            String::new()
        };
        text.push_str(&format!(
            "{{\"q\":{q:?},\"qd\":{qd:?},\"qdd\":{qdd:?}{tau}}}\n"
        ));
    }
    text
}

fn numbers(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().flat_map(numbers).collect(),
        Value::Number(x) => vec![x.as_f64().unwrap()],
        other => panic!("not a number: {other}"),
    }
}

fn matrix_rows(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
        .collect()
}

/// `C` of Christoffel symbols from central differences of the reference's `M`:
/// `c_ijk = ½ (∂_k M_ij + ∂_j M_ik − ∂_i M_jk)`, `C_ij = Σ_k c_ijk q̇_k`.
fn christoffel(robot: &dynsimp_codegen::robot::Robot, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
    let n = q.len();
    let h = 1e-5;
    let dm: Vec<DMatrix<f64>> = (0..n)
        .map(|k| {
            let (mut a, mut b) = (q.to_vec(), q.to_vec());
            a[k] += h;
            b[k] -= h;
            (crba(robot, &a) - crba(robot, &b)) / (2.0 * h)
        })
        .collect();
    DMatrix::from_fn(n, n, |i, j| {
        (0..n)
            .map(|k| 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * qd[k])
            .sum()
    })
}

/// Every field of `--fields all` agrees with the reference at random states of the PUMA
/// (with friction) and the KR500; JSON Lines and CSV carry the same numbers.
#[test]
fn every_field_agrees_with_the_reference() {
    let dir = scratch("eval_fields");
    for name in ["puma560.toml", "kuka_kr500_2mt.toml"] {
        let path = robot_file(name);
        let robot = dynsimp_codegen::robot::load(&path).unwrap();
        let n = robot.dof();
        let text = states_jsonl(&robot, 12, 7);
        let states: Vec<Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let file = write(&dir, &format!("{name}.jsonl"), &text);
        let args = ["eval", s(&path), "--states", s(&file), "--fields", "all"];
        let jsonl = ok(&[&args[..], &["--format", "jsonl"]].concat());
        let csv = ok(&[&args[..], &["--format", "csv"]].concat());
        let json: Vec<Value> = serde_json::from_str(&ok(&args)).unwrap();
        let lines: Vec<Value> = jsonl
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(json, lines, "{name}: the JSON list and JSON Lines differ");
        let mut csv = csv.lines();
        let header: Vec<&str> = csv.next().unwrap().split(',').collect();
        for (k, (state, r)) in states.iter().zip(&lines).enumerate() {
            let get = |f: &str| numbers(&state[f]);
            let (q, qd, qdd) = (get("q"), get("qd"), get("qdd"));
            let close = |field: &str, want: &[f64], tol: f64| {
                let got = numbers(&r[field]);
                assert_eq!(got.len(), want.len(), "{name} state {k} {field}");
                let d = relative_difference(&got, want);
                assert!(
                    d <= tol,
                    "{name} state {k} {field}: {d:e}\n{got:?}\n{want:?}"
                );
            };
            let m = crba(&robot, &q);
            let h = h_vector(&robot, &q, &qd);
            let g = gravity_vector(&robot, &q);
            let f = friction(&robot, &qd);
            close("M", &matrix_rows(&m), 1e-12);
            close("H", h.as_slice(), 1e-12);
            close("G", g.as_slice(), 1e-12);
            close("friction", f.as_slice(), 1e-15);
            let tau = rnea(&robot, &q, &qd, &qdd) + &f;
            close("tau", tau.as_slice(), 1e-12);
            close("J", &matrix_rows(&tool_jacobian(&robot, &q)), 1e-9);
            close("C", &matrix_rows(&christoffel(&robot, &q, &qd)), 1e-7);
            // C q̇ + G = H with eval's own C and G
            let c = DMatrix::from_row_slice(n, n, &numbers(&r["C"]));
            let own_g = DVector::from_vec(numbers(&r["G"]));
            close(
                "H",
                (c * DVector::from_vec(qd.clone()) + own_g).as_slice(),
                1e-12,
            );
            // W χ = τ
            let w = DMatrix::from_row_slice(n, numbers(&r["W_values"]).len(), &numbers(&r["W"]));
            close(
                "tau",
                (w * DVector::from_vec(numbers(&r["W_values"]))).as_slice(),
                1e-11,
            );
            assert_eq!(
                r["W_columns"].as_array().unwrap().len(),
                numbers(&r["W_values"]).len()
            );
            // the derivatives against the reference differentiated by dual numbers
            let (dq, dqd) = torque_derivatives(&robot, &q, &qd, &qdd);
            close("dtau_dq", &matrix_rows(&dq), 1e-12);
            close("dtau_dqd", &matrix_rows(&dqd), 1e-12);
            close(
                "dG_dq",
                &matrix_rows(&gravity_derivative(&robot, &q)),
                1e-12,
            );
            match state.get("tau") {
                Some(t) => {
                    let rhs = DVector::from_vec(numbers(t)) - &h - &f;
                    let qdd = m.clone().cholesky().unwrap().solve(&rhs);
                    close("forward_dynamics", qdd.as_slice(), 1e-10);
                    let (aq, aqd, m_inv) =
                        forward_dynamics_derivatives(&robot, &q, &qd, &numbers(t)).unwrap();
                    close("dqdd_dq", &matrix_rows(&aq), 1e-10);
                    close("dqdd_dqd", &matrix_rows(&aqd), 1e-10);
                    close("M_inv", &matrix_rows(&m_inv), 1e-10);
                }
                None => {
                    for field in ["forward_dynamics", "dqdd_dq", "dqdd_dqd", "M_inv"] {
                        assert!(r.get(field).is_none(), "{name} state {k} {field}");
                    }
                }
            }
            // CSV: the same numbers under one name per cell, empty cells for what is absent
            let row: Vec<&str> = csv.next().unwrap().split(',').collect();
            assert_eq!(row.len(), header.len());
            let cells = |prefix: &str| -> Vec<&str> {
                header
                    .iter()
                    .zip(&row)
                    .filter(|(h, _)| {
                        let rest = h.strip_prefix(prefix).and_then(|r| r.strip_prefix('_'));
                        rest.is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit()))
                    })
                    .map(|(_, c)| *c)
                    .collect()
            };
            for field in ["M", "H", "tau", "C", "J", "J_tool", "W", "W_values"] {
                let cells: Vec<f64> = cells(field).iter().map(|c| c.parse().unwrap()).collect();
                assert_eq!(cells, numbers(&r[field]), "{name} state {k} CSV {field}");
            }
            let fd = cells("forward_dynamics");
            assert_eq!(fd.len(), n);
            assert_eq!(
                fd.iter().all(|c| c.is_empty()),
                r.get("forward_dynamics").is_none()
            );
        }
    }
}

/// The default fields are what `--help` promises; `--help` lists every field.
#[test]
fn the_default_fields_are_m_h_and_tau() {
    let dir = scratch("eval_default");
    let path = robot_file("puma560.toml");
    let file = write(&dir, "s.jsonl", r#"{"q":[0.1,0.2,0.3,0.4,0.5,0.6]}"#);
    let out = ok(&["eval", s(&path), "--states", s(&file), "--format", "jsonl"]);
    let v: Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v.as_object().unwrap().len(), 3, "{out}");
    let at = |key: &str| out.find(&format!("\"{key}\":")).expect(key);
    assert!(at("M") < at("H") && at("H") < at("tau"), "{out}");
    let help = ok(&["eval", "--help"]);
    assert!(help.contains("[default: M,H,tau]"), "{help}");
    for field in [
        "friction",
        "G",
        "C",
        "J_tool",
        "forward_dynamics",
        "W_columns",
        "W_values",
    ] {
        assert!(help.contains(&format!("  {field}: ")), "{field}: {help}");
    }
    let o = dynsimp(&["eval", s(&path), "--states", s(&file), "--fields", "M,Hx"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("no field `Hx`") && err.contains("forward_dynamics"),
        "{err}"
    );
}

/// An error far into a file names the state and its line; the windows of states before its
/// window are written, nothing of its own.
#[test]
fn an_error_stops_at_the_state_it_names() {
    let dir = scratch("eval_error");
    let path = robot_file("puma560.toml");
    let robot = dynsimp_codegen::robot::load(&path).unwrap();
    let mut lines: Vec<String> = states_jsonl(&robot, 10_000, 3)
        .lines()
        .map(String::from)
        .collect();
    lines[9000] = r#"{"q":[0,0,0,0,0,0],"qd":[1,2]}"#.to_string();
    let file = write(&dir, "s.jsonl", &(lines.join("\n") + "\n"));
    let o = dynsimp(&["eval", s(&path), "--states", s(&file), "--format", "jsonl"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("s.jsonl: states[9000].qd: has 2 values"),
        "{err}"
    );
    let written = stdout(&o);
    let window = dynsimp_codegen::test_support::eval::WINDOW;
    assert_eq!(written.lines().count(), 9000 / window * window);
    assert!(written
        .lines()
        .all(|l| serde_json::from_str::<Value>(l).is_ok()));
    // a syntax error gives the file's line and column
    lines[9000] = r#"{"q":[0,0,0,0,0,x]}"#.to_string();
    let file = write(&dir, "s.jsonl", &(lines.join("\n") + "\n"));
    let o = dynsimp(&["eval", s(&path), "--states", s(&file)]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("states[9000]: line 9001, column 17"), "{err}");
}
