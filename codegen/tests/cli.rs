//! The `dynsimp` binary: `model` (text, `--component`, `--json`), `eval`, and its errors.

mod common;

use std::path::PathBuf;

use common::*;

use dynsimp_codegen::params::BaseModel;
use dynsimp_codegen::pipeline::load_base_model;
use serde_json::Value;

fn kr500_path() -> PathBuf {
    robot_file("kuka_kr500_2mt.toml")
}

fn kr500() -> BaseModel {
    load_base_model(&kr500_path()).expect("the KR500 loads").1
}

/// Number of terms, `[[M11], [M21, M22], …]` and `[H1, …]`, from the library.
fn term_counts(base: &BaseModel) -> (Vec<Vec<usize>>, Vec<usize>) {
    let m = (0..base.model.dof())
        .map(|i| (0..=i).map(|j| base.model.m[i][j].len()).collect())
        .collect();
    let h = base.model.h.iter().map(|p| p.len()).collect();
    (m, h)
}

// ---------------------------------------------------------------------------------------
// model

#[test]
fn model_text_lists_the_base_parameters_and_the_term_matrices() {
    let base = kr500();
    let out = ok(&["model", s(&kr500_path())]);
    assert!(out.contains("robot: kuka_kr500_2mt"), "{out}");
    assert!(out.contains("degrees of freedom: 6"), "{out}");
    assert!(out.contains("base parameters (36;"), "{out}");
    assert_eq!(base.params.len(), 36);
    let lines: Vec<&str> = out.lines().collect();
    for p in &base.params {
        let row = lines
            .iter()
            .find(|l| l.split_whitespace().next() == Some(p.name.as_str()))
            .unwrap_or_else(|| panic!("no line for {}:\n{out}", p.name));
        assert!(row.contains(&format!("{} = ", p.name)), "{row}");
    }
    let xx5r = lines
        .iter()
        .find(|l| l.trim_start().starts_with("XX5R "))
        .unwrap();
    assert!(
        xx5r.ends_with("XX5R = XX5 - YY5 + YY6 - 0.47*MZ6 + 0.055225*M6"),
        "{xx5r}"
    );
    assert_eq!(xx5r.split_whitespace().nth(1), Some("-16.8"));

    // the lower-triangular block: row label, then M_i1 … M_ii, as the paper lays it out
    let (m, h) = term_counts(&base);
    let start = lines
        .iter()
        .position(|l| l.starts_with("M_ij, lower triangle"))
        .expect("the M block");
    let total_m: usize = m.iter().flatten().sum();
    assert!(
        lines[start].ends_with(&format!(": {total_m} terms")),
        "{}",
        lines[start]
    );
    assert_eq!(
        lines[start + 1].split_whitespace().collect::<Vec<_>>(),
        ["1", "2", "3", "4", "5", "6"]
    );
    for (i, row) in m.iter().enumerate() {
        let line = lines[start + 2 + i];
        let mut expected = vec![(i + 1).to_string()];
        expected.extend(row.iter().map(|c| c.to_string()));
        assert_eq!(
            line.split_whitespace().collect::<Vec<_>>(),
            expected,
            "{line}"
        );
    }
    // right-aligned columns: every entry of a column ends at the same place
    let ends: Vec<usize> = (0..6).map(|i| lines[start + 2 + i].len()).collect();
    assert!(ends.windows(2).all(|w| w[1] > w[0]), "{ends:?}");
    assert_eq!(m[5][5], 1, "M66 = ZZ6");

    let hstart = lines
        .iter()
        .position(|l| l.starts_with("H_i: "))
        .expect("the H block");
    for (i, c) in h.iter().enumerate() {
        let line = lines[hstart + 1 + i];
        assert_eq!(
            line.split_whitespace().collect::<Vec<_>>(),
            [(i + 1).to_string(), c.to_string()],
            "{line}"
        );
    }
    let total_h: usize = h.iter().sum();
    assert!(
        out.contains(&format!(
            "total: {} terms (M {total_m}, H {total_h})",
            total_m + total_h
        )),
        "{out}"
    );
}

#[test]
fn model_json_has_every_field() {
    let base = kr500();
    let out = ok(&["model", s(&kr500_path()), "--json"]);
    let v: Value = serde_json::from_str(&out).expect("valid JSON");
    assert_eq!(v["robot"], "kuka_kr500_2mt");
    assert_eq!(v["dof"], 6);
    assert_eq!(v["gravity"], serde_json::json!([0.0, 0.0, -9.81]));

    // Table I as parsed, the tool frame included
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 7);
    let f = |k: usize, key: &str| joints[k][key].as_f64().unwrap();
    assert_eq!(joints[0]["name"], "1");
    assert_eq!(joints[0]["sigma"], 0);
    assert_eq!(f(0, "alpha"), std::f64::consts::PI);
    assert_eq!(f(0, "r"), -1.045);
    assert_eq!(f(1, "d"), 0.5);
    assert_eq!(f(2, "theta"), std::f64::consts::FRAC_PI_2);
    assert_eq!(f(3, "alpha"), -std::f64::consts::FRAC_PI_2);
    assert_eq!(f(3, "d"), -0.055);
    assert_eq!(f(5, "theta"), -std::f64::consts::FRAC_PI_2);
    assert_eq!(f(5, "r"), -0.235);
    assert_eq!(joints[6]["name"], "t");
    assert_eq!(joints[6]["sigma"], 2);
    assert_eq!(f(6, "r"), -0.435);

    // standard parameters: 10 per link, no rotor inertias (the file models none)
    let std_params = v["standard_parameters"].as_object().unwrap();
    assert_eq!(std_params.len(), 60);
    assert_eq!(std_params["XX1"], 176.0);
    assert_eq!(std_params["M1"], 600.0);
    assert_eq!(std_params["ZZ6"], 23.4);
    assert!(!std_params.contains_key("Ia1"));

    // base parameters, by name and in the model's order with relations
    let bp = v["base_parameters"].as_object().unwrap();
    assert_eq!(bp.len(), 36);
    assert_eq!(bp["ZZ4R"], 142.5);
    assert_eq!(bp["ZZ6"], 23.4);
    let rel = v["base_parameter_relations"].as_array().unwrap();
    let names: Vec<&str> = rel.iter().map(|r| r["name"].as_str().unwrap()).collect();
    let expected: Vec<&str> = base.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, expected);
    for (r, p) in rel.iter().zip(&base.params) {
        assert_eq!(
            r["value"].as_f64().unwrap(),
            p.value,
            "{} round-trips",
            p.name
        );
    }
    let zz4r = rel.iter().find(|r| r["name"] == "ZZ4R").unwrap();
    assert_eq!(zz4r["relation"], "ZZ4 + YY5");
    // the object keeps the model's order too
    let key_order = out
        .find("\"base_parameters\"")
        .map(|at| &out[at..])
        .unwrap();
    assert!(key_order.find("\"ZZ1R\"").unwrap() < key_order.find("\"XX2R\"").unwrap());

    let (m, h) = term_counts(&base);
    let m_json: Vec<Vec<usize>> = serde_json::from_value(v["terms"]["M"].clone()).unwrap();
    let h_json: Vec<usize> = serde_json::from_value(v["terms"]["H"].clone()).unwrap();
    assert_eq!(m_json, m);
    assert_eq!(h_json, h);
    assert!(v.get("component").is_none());
}

const EQ12_CANONICAL: &str = "ZZ4R + XX5R*s5^2 + 2*XY5*c5*s5 + XX6R*s5^2*s6^2 \
    + 2*XY6*c6*s5^2*s6 + 2*XZ6*c5*s5*s6 + 2*YZ6*c5*c6*s5 + ZZ6 - ZZ6*s5^2 \
    + 0.47*MX6*c5*s5*s6 + 0.47*MY6*c5*c6*s5";

#[test]
fn model_component_prints_the_expanded_expression() {
    // Eq. (12) in the canonical form (c5² = 1 − s5², 2·L5 = 0.47)
    let robot = kr500_path();
    let out = ok(&["model", s(&robot), "--component", "M44"]);
    assert_eq!(out, format!("M44 = {EQ12_CANONICAL}\n"));
    assert_eq!(ok(&["model", s(&robot), "--component", "M4,4"]), out);
    assert_eq!(
        ok(&["model", s(&robot), "--component", "M66"]),
        "M66 = ZZ6\n"
    );
    // an upper-triangle name is the symmetric entry
    let m45 = ok(&["model", s(&robot), "--component", "M45"]);
    let m54 = ok(&["model", s(&robot), "--component", "M54"]);
    assert_eq!(m45.strip_prefix("M45 = "), m54.strip_prefix("M54 = "));
    let h3 = ok(&["model", s(&robot), "--component", "H3"]);
    assert!(h3.starts_with("H3 = ") && h3.contains("qd"), "{h3}");

    let v: Value =
        serde_json::from_str(&ok(&["model", s(&robot), "--json", "--component", "M44"])).unwrap();
    assert_eq!(v["component"]["name"], "M44");
    assert_eq!(v["component"]["expression"], EQ12_CANONICAL);
    assert_eq!(v["component"]["terms"], 11);
    assert_eq!(v["dof"], 6);
}

// ---------------------------------------------------------------------------------------
// eval

#[test]
fn eval_gives_the_models_values() {
    let base = kr500();
    let dir = scratch("eval");
    let states = [
        (
            vec![0.1, -0.7, 0.3, 1.2, -0.4, 2.5],
            Some(vec![0.3, -0.2, 0.5, 1.0, -1.1, 2.0]),
            Some(vec![1.0, 0.5, -0.5, 0.2, 0.1, -0.3]),
        ),
        (vec![0.0; 6], None, None),
        (
            vec![-3.0, 0.2, 2.0, -6.0, 2.0, 6.0],
            Some(vec![0.7; 6]),
            None,
        ),
        (
            vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
            None,
            Some(vec![-1.0; 6]),
        ),
    ];
    let json: Vec<Value> = states
        .iter()
        .map(|(q, qd, qdd)| {
            let mut o = serde_json::Map::new();
            o.insert("q".into(), serde_json::json!(q));
            if let Some(qd) = qd {
                o.insert("qd".into(), serde_json::json!(qd));
            }
            if let Some(qdd) = qdd {
                o.insert("qdd".into(), serde_json::json!(qdd));
            }
            Value::Object(o)
        })
        .collect();
    let file = write(&dir, "states.json", &serde_json::to_string(&json).unwrap());
    let out = ok(&["eval", s(&kr500_path()), "--states", s(&file)]);
    let results: Vec<Value> = serde_json::from_str(&out).expect("a JSON list");
    assert_eq!(results.len(), states.len());
    for (k, ((q, qd, qdd), r)) in states.iter().zip(&results).enumerate() {
        let zeros = vec![0.0; 6];
        let qd = qd.as_ref().unwrap_or(&zeros);
        let qdd = qdd.as_ref().unwrap_or(&zeros);
        let (m, h) = base.model.eval(q, qd, &base.values);
        let tau: Vec<f64> = (0..6)
            .map(|i| h[i] + (0..6).map(|j| m[i][j] * qdd[j]).sum::<f64>())
            .collect();
        let m_out: Vec<Vec<f64>> = serde_json::from_value(r["M"].clone()).unwrap();
        let h_out: Vec<f64> = serde_json::from_value(r["H"].clone()).unwrap();
        let tau_out: Vec<f64> = serde_json::from_value(r["tau"].clone()).unwrap();
        let close = |a: &[f64], b: &[f64], what: &str| {
            let scale = a.iter().map(|x| x.abs()).fold(1.0, f64::max);
            for (x, y) in a.iter().zip(b) {
                assert!(
                    (x - y).abs() <= 1e-12 * scale,
                    "state {k} {what}: {x} vs {y}"
                );
            }
            assert_eq!(a.len(), b.len());
        };
        assert_eq!(m_out.len(), 6);
        for (row, row_out) in m.iter().zip(&m_out) {
            close(row, row_out, "M");
        }
        close(&h, &h_out, "H");
        close(&tau, &tau_out, "tau");
    }
}

// ---------------------------------------------------------------------------------------
// Errors: exit code 1, the file and the field named, no panic.

#[test]
fn missing_robot_file_is_an_error() {
    let dir = scratch("missing");
    let robot = dir.join("no_such_robot.toml");
    let err = fails(&["model", s(&robot)]);
    assert!(err.contains("no_such_robot.toml"), "{err}");
    let states = write(&dir, "states.json", r#"[{"q": [0, 0, 0, 0, 0, 0]}]"#);
    let err = fails(&["eval", s(&robot), "--states", s(&states)]);
    assert!(err.contains("no_such_robot.toml"), "{err}");
    let err = fails(&[
        "eval",
        s(&kr500_path()),
        "--states",
        s(&dir.join("no_states.json")),
    ]);
    assert!(err.contains("no_states.json"), "{err}");
}

#[test]
fn invalid_robot_file_names_the_field() {
    let dir = scratch("invalid_robot");
    let text = std::fs::read_to_string(kr500_path()).unwrap();
    let bad = text.replace("M = 600.0", "M = -600.0");
    assert_ne!(bad, text);
    let robot = write(&dir, "bad_mass.toml", &bad);
    let err = fails(&["model", s(&robot)]);
    assert!(
        err.contains("bad_mass.toml") && err.contains("links[0]"),
        "{err}"
    );
    let robot = write(&dir, "not_toml.toml", "name = [\n");
    let err = fails(&["model", s(&robot), "--json"]);
    assert!(err.contains("not_toml.toml"), "{err}");
}

#[test]
fn malformed_states_file_is_an_error() {
    let dir = scratch("malformed");
    for (name, text, needle) in [
        (
            "truncated.json",
            r#"[{"q": [0, 0"#,
            "ends inside this state",
        ),
        (
            "unclosed.json",
            r#"[{"q": [0, 0, 0, 0, 0, 0]}"#,
            "before the list's `]`",
        ),
        ("number.json", "[1]", "expected a state `{…}`"),
        (
            "unknown_key.json",
            r#"[{"q": [0, 0, 0, 0, 0, 0], "qdot": [0, 0, 0, 0, 0, 0]}]"#,
            "qdot",
        ),
        (
            "text.json",
            r#"[{"q": ["a", 0, 0, 0, 0, 0]}]"#,
            "invalid type",
        ),
        ("no_q.json", r#"[{"qd": [0, 0, 0, 0, 0, 0]}]"#, "`q`"),
    ] {
        let file = write(&dir, name, text);
        let err = fails(&["eval", s(&kr500_path()), "--states", s(&file)]);
        assert!(err.contains(name), "{err}");
        assert!(err.contains(needle), "{name}: {err}");
    }
}

#[test]
fn wrong_vector_length_names_the_state_and_field() {
    let dir = scratch("length");
    let file = write(
        &dir,
        "states.json",
        r#"[{"q": [0, 0, 0, 0, 0, 0]}, {"q": [0, 0, 0, 0, 0, 0], "qd": [1, 2, 3]}]"#,
    );
    let err = fails(&["eval", s(&kr500_path()), "--states", s(&file)]);
    assert!(err.contains("states.json"), "{err}");
    assert!(err.contains("states[1].qd"), "{err}");
    assert!(
        err.contains("has 3 values") && err.contains("6 joints"),
        "{err}"
    );
    let file = write(&dir, "short_q.json", r#"[{"q": [0, 0, 0, 0, 0, 0, 0]}]"#);
    let err = fails(&["eval", s(&kr500_path()), "--states", s(&file)]);
    assert!(err.contains("states[0].q:"), "{err}");
}

#[test]
fn unknown_component_lists_the_valid_names() {
    for bad in ["M77", "M4", "H0", "X11", "M4,9", "Mé"] {
        let err = fails(&["model", s(&kr500_path()), "--component", bad]);
        assert!(err.contains(&format!("`{bad}`")), "{err}");
        assert!(
            err.contains("M11, M21, M22") && err.contains("M66, H1") && err.contains("H6"),
            "{err}"
        );
    }
}

#[test]
fn usage_errors_exit_with_2() {
    for args in [
        &["model"][..],
        &["eval", "robot.toml"],
        &["frobnicate"],
        &["model", "a.toml", "--bogus"],
    ] {
        let o = dynsimp(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(!stderr(&o).contains("panicked"));
    }
    assert!(ok(&["--help"]).contains("model"));
}

// ---------------------------------------------------------------------------------------
// `generate` takes robot TOML files; a bare URDF is refused with the TOML to write instead.

#[test]
fn generate_help_names_the_robot_toml_and_no_bare_urdf() {
    let help = ok(&["generate", "--help"]);
    assert!(help.contains("robot TOML"), "{help}");
    assert!(help.contains("[urdf]"), "{help}");
    assert!(!help.contains("TOML or URDF"), "{help}");
}

#[test]
fn a_bare_urdf_is_refused_with_a_robot_toml_that_loads() {
    let dir = scratch("bare_urdf");
    let urdf = dir.join("ur5.urdf");
    std::fs::copy(robot_file("ur5.urdf"), &urdf).unwrap();
    let out = dir.join("out");
    let err = fails(&["generate", s(&urdf), "--out-dir", s(&out)]);
    assert!(err.contains("ur5.urdf"), "{err}");
    assert!(err.contains("acceleration"), "{err}");
    assert!(!out.exists(), "nothing written");
    // the advice, indented in the message, is a robot file once the accelerations are given
    let toml: String = err
        .lines()
        .filter_map(|l| l.strip_prefix("    "))
        .map(|l| match l.starts_with("acceleration") {
            true => "acceleration = [8.0, 8.0, 8.0, 12.0, 12.0, 12.0]\n".to_string(),
            false => format!("{l}\n"),
        })
        .collect();
    assert!(toml.contains("file = \"ur5.urdf\""), "{err}");
    let robot = write(&dir, "ur5.toml", &toml);
    // the same model as the bundled UR5 file, which has the same accelerations; only the
    // first line, which names the file, differs
    let model = ok(&["model", s(&robot)]);
    let bundled = ok(&["model", s(&robot_file("ur5.toml"))]);
    let after_first_line = |text: &str| text.split_once('\n').map(|(_, rest)| rest.to_string());
    assert!(model.contains("XX2R"), "{model}");
    assert_eq!(after_first_line(&model), after_first_line(&bundled));
}
