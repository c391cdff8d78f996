//! Section IV as a feature: trajectories (CSV and synthesized), RMS errors along them, and
//! the `report` and `trajectory` commands.

mod common;
use common::scratch;

use std::path::Path;
use std::process::Command;

use dynsimp_codegen::pipeline::load_base_model;
use dynsimp_codegen::robot::{Range, StateBox};
use dynsimp_codegen::simplify::{simplify, Thresholds};
use dynsimp_codegen::test_support::trajectory::{
    format_f64, header, synthesize, validation_box, FourierMotion, Synthesis, Trajectory,
};
use dynsimp_codegen::test_support::validate::{
    eval_forms, global_errors, pareto_front, rms_error_percent, validate, ErrorSums, Evaluation,
    Series,
};
use dynsimp_codegen::Error;

const KR500: &str = "../robots/kuka_kr500_2mt.toml";

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

// ---- RMS errors on hand-made series -------------------------------------------------------

#[test]
fn rms_error_of_hand_made_series() {
    // full = (3, 4), simplified = (3, 3): sqrt(0 + 1) / sqrt(9 + 16) = 1/5 = 20 %
    assert!(close(
        rms_error_percent(&[3.0, 4.0], &[3.0, 3.0]),
        20.0,
        1e-15
    ));
    // a constant offset of 1 % of a constant signal is 1 %
    let full = vec![2.0; 100];
    let simp = vec![1.98; 100];
    assert!(close(rms_error_percent(&full, &simp), 1.0, 1e-12));
    // a sine with its amplitude 10 % short is 10 %, whatever the sampling
    let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.0123).collect();
    let f: Vec<f64> = t.iter().map(|x| (1.7 * x).sin()).collect();
    let g: Vec<f64> = f.iter().map(|x| 0.9 * x).collect();
    assert!(close(rms_error_percent(&f, &g), 10.0, 1e-12));
    // an identically zero component has no error; equal series have none either
    assert_eq!(rms_error_percent(&[0.0; 5], &[0.0; 5]), 0.0);
    assert_eq!(rms_error_percent(&f, &f), 0.0);
    // a zero component given a non-zero value is infinitely wrong
    assert!(rms_error_percent(&[0.0, 0.0], &[0.0, 1.0]).is_infinite());
}

#[test]
fn global_rms_sums_over_components_and_counts_off_diagonals_twice() {
    let series = |name: &str, full: Vec<f64>, simplified: Vec<f64>| Series {
        name: name.to_string(),
        full,
        simplified,
    };
    // M11 = 3 (exact), M21 = 1 → 0, M22 = 1 (exact); ‖M‖_F² = 9 + 2·1 + 1 = 12, error² = 2
    let e = Evaluation {
        dof: 2,
        m: vec![
            series("M11", vec![3.0], vec![3.0]),
            series("M21", vec![1.0], vec![0.0]),
            series("M22", vec![1.0], vec![1.0]),
        ],
        // H: sqrt(1 + 4) / sqrt(9 + 16) over two samples of two components
        h: vec![
            series("H1", vec![3.0, 0.0], vec![2.0, 0.0]),
            series("H2", vec![0.0, 4.0], vec![0.0, 2.0]),
        ],
        tau: vec![
            series("tau1", vec![1.0], vec![1.0]),
            series("tau2", vec![0.0], vec![0.0]),
        ],
    };
    let g = global_errors(&e);
    assert!(close(g.m, 100.0 * (2.0f64 / 12.0).sqrt(), 1e-15), "{}", g.m);
    assert!(close(g.h, 100.0 * (5.0f64 / 25.0).sqrt(), 1e-15), "{}", g.h);
    assert_eq!(g.tau, 0.0);
    let mut s = ErrorSums::default();
    s.add(&[3.0], &[3.0], 1.0);
    s.add(&[1.0], &[0.0], 2.0);
    s.add(&[1.0], &[1.0], 1.0);
    assert!(close(s.percent(), g.m, 1e-15));
}

#[test]
fn pareto_front_of_hand_made_points() {
    // (cost, error): (1, 9) cheapest, (2, 5), (3, 5) dominated by (2, 5), (4, 1) best,
    // (5, 2) dominated by (4, 1), (2, 5) again: equal points do not dominate each other
    let pts = [
        (1.0, 9.0),
        (2.0, 5.0),
        (3.0, 5.0),
        (4.0, 1.0),
        (5.0, 2.0),
        (2.0, 5.0),
    ];
    assert_eq!(
        pareto_front(&pts),
        vec![true, true, false, true, false, true]
    );
}

// ---- CSV ------------------------------------------------------------------------------------

fn kr500_box(name: &str) -> StateBox {
    let (robot, _) = load_base_model(Path::new(KR500)).unwrap();
    robot.state_box(Some(name)).unwrap().clone()
}

#[test]
fn csv_written_and_read_back_is_bit_identical() {
    let spec = Synthesis {
        duration: 0.5,
        ..Synthesis::default()
    };
    let mut traj = synthesize(&kr500_box("fsw_test"), &spec, Path::new(KR500), "fsw_test").unwrap();
    // awkward values survive too
    traj.q[1][2] = 1e-300;
    traj.qd[2][0] = -0.0;
    traj.qdd[3][5] = 123456789012345680000.0;
    traj.q[4][0] = 5e-324;
    let dir = scratch("csv");
    let path = dir.join("traj.csv");
    traj.write_csv(&path).unwrap();
    let back = Trajectory::read_csv(&path, Some(6)).unwrap();
    assert_eq!(back.len(), traj.len());
    let bits = |t: &Trajectory| -> Vec<u64> {
        let mut v: Vec<u64> = t.t.iter().map(|x| x.to_bits()).collect();
        for rows in [&t.q, &t.qd, &t.qdd] {
            v.extend(rows.iter().flatten().map(|x| x.to_bits()));
        }
        v
    };
    assert_eq!(bits(&back), bits(&traj));
    assert!(std::fs::read_to_string(&path)
        .unwrap()
        .starts_with(&format!("{}\n", header(6))));
    assert_eq!(format_f64(0.1), "0.1");
    assert_eq!(format_f64(1e-300), "1e-300");
}

/// The message of parsing `text` as `bad.csv` for a 2-joint robot.
fn csv_error(text: &str) -> String {
    match Trajectory::parse_csv(text, Path::new("bad.csv"), Some(2)) {
        Err(e @ Error::Input { .. }) => e.to_string(),
        Err(e) => panic!("not an input error: {e}"),
        Ok(_) => panic!("accepted:\n{text}"),
    }
}

#[test]
fn malformed_csv_gives_an_error_naming_file_line_and_column() {
    let h = "t,q1,q2,qd1,qd2,qdd1,qdd2\n";
    let ok = "0,0,0,0,0,0,0\n";
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            String::new(),
            vec!["bad.csv", "no header", "t,q1,q2,qd1,qd2,qdd1,qdd2"],
        ),
        (
            format!("time,q1,q2,qd1,qd2,qdd1,qdd2\n{ok}"),
            vec!["bad.csv: line 1", "column 1 is `time`, expected `t`"],
        ),
        (
            format!("t,q1,q2,qd1,qd2,qdd2,qdd1\n{ok}"),
            vec!["bad.csv: line 1", "column 6 is `qdd2`, expected `qdd1`"],
        ),
        (
            "t,q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3\n0,0,0,0,0,0,0,0,0,0\n".to_string(),
            vec![
                "bad.csv: line 1",
                "the trajectory has 3 joints, the robot has 2",
            ],
        ),
        (
            "t,q1,q2\n0,0,0\n".to_string(),
            vec!["bad.csv: line 1", "wrong header", "3 columns, expected 7"],
        ),
        (
            format!("{h}{ok}0.1,0,0,0,0,0\n"),
            vec!["bad.csv: line 3", "6 columns, the header has 7"],
        ),
        (
            format!("{h}{ok}0.1,0,0,0,0,0,0,0\n"),
            vec!["bad.csv: line 3", "8 columns, the header has 7"],
        ),
        (
            format!("{h}{ok}0.1,0,abc,0,0,0,0\n"),
            vec!["bad.csv: line 3, column 3 (q2)", "`abc` is not a number"],
        ),
        (
            format!("{h}{ok}0.1,0,0,0,,0,0\n"),
            vec!["bad.csv: line 3, column 5 (qd2)", "`` is not a number"],
        ),
        (
            format!("{h}{ok}0.1,0,0,0,0,NaN,0\n"),
            vec!["bad.csv: line 3, column 6 (qdd1)", "`NaN` is not finite"],
        ),
        (
            format!("{h}{ok}0.1,0,0,0,0,0,inf\n"),
            vec!["bad.csv: line 3, column 7 (qdd2)", "`inf` is not finite"],
        ),
        (
            format!("{h}{ok}0,0,0,0,0,0,0\n"),
            vec![
                "bad.csv: line 3, column 1 (t)",
                "time 0 is not after the previous sample's 0",
            ],
        ),
        (
            format!("{h}0.2,0,0,0,0,0,0\n# a comment\n\n0.1,0,0,0,0,0,0\n"),
            vec!["bad.csv: line 5, column 1 (t)", "not after"],
        ),
        (
            h.to_string(),
            vec!["bad.csv: line 1", "no samples after the header"],
        ),
    ];
    for (text, wants) in &cases {
        let msg = csv_error(text);
        for w in wants {
            assert!(msg.contains(w), "{msg:?} lacks {w:?} for\n{text}");
        }
    }
    // comments, blank lines, spaces and CRLF are fine
    let t = Trajectory::parse_csv(
        "# made by hand\r\nt, q1, q2, qd1, qd2, qdd1, qdd2\r\n\r\n0, 1, 2, 3, 4, 5, 6\r\n0.5,1,2,3,4,5,6\r\n",
        Path::new("ok.csv"),
        Some(2),
    )
    .unwrap();
    assert_eq!(t.t, vec![0.0, 0.5]);
    assert_eq!(t.q[0], vec![1.0, 2.0]);
    assert_eq!(t.qdd[1], vec![5.0, 6.0]);
    // without an expected number of joints, the header decides
    let t = Trajectory::parse_csv("t,q1,qd1,qdd1\n0,1,2,3\n", Path::new("x.csv"), None).unwrap();
    assert_eq!(t.dof(), 1);
    // a file that does not exist or is not text
    let e = Trajectory::read_csv(Path::new("/nonexistent/traj.csv"), None).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/traj.csv"), "{e}");
}

// ---- synthesized motion ---------------------------------------------------------------------

fn check_inside(traj: &Trajectory, b: &StateBox) {
    for i in 0..traj.len() {
        for (quantity, values, ranges) in [
            ("q", &traj.q[i], &b.position),
            ("qd", &traj.qd[i], &b.velocity),
            ("qdd", &traj.qdd[i], &b.acceleration),
        ] {
            for (j, (&x, r)) in values.iter().zip(ranges.iter()).enumerate() {
                assert!(
                    r.lo <= x && x <= r.hi,
                    "{quantity}{} = {x} outside [{}, {}] at t = {}",
                    j + 1,
                    r.lo,
                    r.hi,
                    traj.t[i]
                );
            }
        }
    }
    assert!(traj.inclusion(b).all_inside());
}

#[test]
fn synthesized_motion_stays_inside_its_box_and_uses_it() {
    let fsw = kr500_box("fsw_test");
    let spec = Synthesis::default();
    let traj = synthesize(&fsw, &spec, Path::new(KR500), "fsw_test").unwrap();
    // 10 s at 1.2 ms, both ends included
    assert_eq!(traj.len(), 8334);
    assert_eq!(traj.dof(), 6);
    assert!(close(traj.t[8333], 8333.0 * 0.0012, 1e-15));
    check_inside(&traj, &fsw);
    // every joint moves, and each fills one of its three limits to within 1 %
    let motion = FourierMotion::inside(&fsw, &spec, Path::new(KR500), "fsw_test").unwrap();
    for j in 0..6 {
        let [p, v, a] = motion.bounds(j);
        let half = 0.5 * (fsw.position[j].hi - fsw.position[j].lo);
        let sym = |r: &Range| (-r.lo).min(r.hi);
        let fill = (p / half)
            .max(v / sym(&fsw.velocity[j]))
            .max(a / sym(&fsw.acceleration[j]));
        assert!(fill > 0.99 && fill <= 1.0, "joint {}: {fill}", j + 1);
    }
    // deterministic: the same seed gives the same motion, another seed another one
    assert_eq!(
        traj,
        synthesize(&fsw, &spec, Path::new(KR500), "fsw_test").unwrap()
    );
    let other = Synthesis { seed: 7, ..spec };
    assert_ne!(
        traj.q,
        synthesize(&fsw, &other, Path::new(KR500), "fsw_test")
            .unwrap()
            .q
    );
    // the workspace box too, and a box around a non-zero centre
    let ws = kr500_box("workspace");
    check_inside(
        &synthesize(&ws, &spec, Path::new(KR500), "workspace").unwrap(),
        &ws,
    );
    let odd = StateBox {
        position: vec![
            Range {
                lo: 10.0,
                hi: 10.001
            };
            2
        ],
        velocity: vec![Range { lo: -0.1, hi: 5.0 }, Range { lo: 0.0, hi: 1.0 }],
        acceleration: vec![Range { lo: -1.0, hi: 1.0 }; 2],
    };
    let t = synthesize(&odd, &spec, Path::new("odd"), "odd").unwrap();
    check_inside(&t, &odd);
    // a velocity range with one sign only cannot hold a periodic motion
    let bad = StateBox {
        velocity: vec![Range { lo: 0.1, hi: 1.0 }; 2],
        ..odd.clone()
    };
    let e = synthesize(&bad, &spec, Path::new("robot.toml"), "bad").unwrap_err();
    assert!(e.to_string().contains("velocity of joint 1"), "{e}");
    assert!(e.to_string().contains("robot.toml"), "{e}");
}

#[test]
fn synthesized_velocities_and_accelerations_are_the_derivatives() {
    let fsw = kr500_box("fsw_test");
    let spec = Synthesis::default();
    let traj = synthesize(&fsw, &spec, Path::new(KR500), "fsw_test").unwrap();
    let h = spec.sample_period;
    // central differences: error ≤ h²/6 · max|third derivative| ≤ h²/6 · Σ k³ω³|a_k|
    let motion = FourierMotion::inside(&fsw, &spec, Path::new(KR500), "fsw_test").unwrap();
    for j in 0..6 {
        let [_, _, a] = motion.bounds(j);
        let w = 5.0 * motion.omega; // k ω ≤ 5 ω
        let tol_v = h * h / 6.0 * a * w + 1e-9;
        let tol_a = h * h / 6.0 * a * w * w + 1e-6;
        for i in 1..traj.len() - 1 {
            let v = (traj.q[i + 1][j] - traj.q[i - 1][j]) / (2.0 * h);
            let acc = (traj.qd[i + 1][j] - traj.qd[i - 1][j]) / (2.0 * h);
            assert!(
                (v - traj.qd[i][j]).abs() <= tol_v,
                "joint {} sample {i}: dq/dt {v} vs qd {}",
                j + 1,
                traj.qd[i][j]
            );
            assert!(
                (acc - traj.qdd[i][j]).abs() <= tol_a,
                "joint {} sample {i}: dqd/dt {acc} vs qdd {}",
                j + 1,
                traj.qdd[i][j]
            );
        }
    }
    // periodic: one base period later the state is the same
    let (q0, qd0, qdd0) = motion.state(0.0);
    let (q1, qd1, qdd1) = motion.state(spec.base_period);
    for j in 0..6 {
        assert!(close(q0[j], q1[j], 1e-12));
        assert!(close(qd0[j], qd1[j], 1e-12));
        assert!(close(qdd0[j], qdd1[j], 1e-12));
    }
}

#[test]
fn kr500_default_validation_motion_is_inside_fsw_test_and_the_workspace() {
    let (robot, _) = load_base_model(Path::new(KR500)).unwrap();
    let (label, b) = validation_box(&robot, &robot.workspace, "workspace");
    assert_eq!(label, "fsw_test ∩ workspace");
    let traj = synthesize(&b, &Synthesis::default(), &robot.source, &label).unwrap();
    check_inside(&traj, robot.state_box(Some("fsw_test")).unwrap());
    check_inside(&traj, &robot.workspace);
    // simplified over fsw_test itself, the motion fills fsw_test
    let (label, b) = validation_box(
        &robot,
        robot.state_box(Some("fsw_test")).unwrap(),
        "fsw_test",
    );
    assert_eq!(label, "fsw_test");
    assert_eq!(&b, robot.state_box(Some("fsw_test")).unwrap());
}

// ---- validation on the KR500 ----------------------------------------------------------------

#[test]
fn compiled_evaluation_equals_the_harmonic_forms() {
    let (robot, base) = load_base_model(Path::new(KR500)).unwrap();
    let s = simplify(
        &base,
        &robot.workspace,
        "workspace",
        Thresholds::paper(0.03, 0.01),
    );
    let spec = Synthesis {
        duration: 0.05,
        ..Synthesis::default()
    };
    let traj = synthesize(&robot.workspace, &spec, &robot.source, "workspace").unwrap();
    let forms: Vec<_> = s
        .components()
        .flat_map(|c| [&c.compressed, &c.simplified])
        .collect();
    let values = eval_forms(&base, &forms, &traj);
    for (i, (q, qd)) in traj.q.iter().zip(&traj.qd).enumerate() {
        let slots = base.model.chain.slot_values(q, qd);
        for (c, f) in forms.iter().enumerate() {
            let want = f.eval(q, &slots, &base.values);
            assert!(
                close(values[c][i], want, 1e-11),
                "form {c} sample {i}: {} vs {want}",
                values[c][i]
            );
        }
    }
}

#[test]
fn kr500_errors_along_the_validation_motion_respect_the_bounds() {
    let (robot, base) = load_base_model(Path::new(KR500)).unwrap();
    let s = simplify(
        &base,
        &robot.workspace,
        "workspace",
        Thresholds::paper(0.03, 0.01),
    );
    let (label, b) = validation_box(&robot, &robot.workspace, "workspace");
    let traj = synthesize(&b, &Synthesis::default(), &robot.source, &label).unwrap();
    let (e, v) = validate(&base, &s, &robot.workspace, &traj);
    assert_eq!(v.samples, 8334);
    assert_eq!(v.m.len(), 21);
    assert_eq!(v.h.len(), 6);
    assert_eq!(v.tau.len(), 6);
    for c in v.m.iter().chain(&v.h).chain(&v.tau) {
        assert_eq!(
            c.within_bound,
            Some(true),
            "{}: {} > {}",
            c.name,
            c.max_error,
            c.bound
        );
        assert!(c.rms_error_percent.is_finite(), "{}", c.name);
    }
    // Γ = M q̈ + H, entry by entry
    let i = 1234;
    for r in 0..6 {
        let mut want = e.h[r].full[i];
        for c in 0..6 {
            want += s.m_entry(r, c).compressed.eval(
                &traj.q[i],
                &base.model.chain.slot_values(&traj.q[i], &traj.qd[i]),
                &base.values,
            ) * traj.qdd[i][c];
        }
        assert!(close(e.tau[r].full[i], want, 1e-9));
    }
    // the global errors are of the order the paper reports (a few percent), not noise
    assert!(v.global.m > 0.01 && v.global.m < 10.0, "{:?}", v.global);
    assert!(v.global.tau > 0.01 && v.global.tau < 30.0, "{:?}", v.global);
}

// ---- the commands ---------------------------------------------------------------------------

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_dynsimp"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn report_runs_end_to_end_and_agrees_with_the_library() {
    let dir = scratch("report");
    let out = dir.join("report");
    let (code, stdout, stderr) = run(&["report", KR500, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("global e_RMS"), "{stdout}");
    assert!(stderr.contains("sweep"), "no progress on stderr: {stderr}");
    for f in [
        "report.md",
        "report.json",
        "m.svg",
        "h.svg",
        "tau.svg",
        "top_m.svg",
        "top_h.svg",
        "top_tau.svg",
        "tradeoff.svg",
        "budget_tradeoff.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // no temporary file left behind
    for entry in std::fs::read_dir(&out).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        assert!(!name.contains(".tmp"), "{name} left behind");
    }
    // the plots carry their labels as text (no font needed) and both curves
    let m_svg = std::fs::read_to_string(out.join("m.svg")).unwrap();
    for label in [
        "M11",
        "M65",
        "t (s)",
        "kg·m²",
        "full model",
        "simplified model",
    ] {
        assert!(m_svg.contains(label), "m.svg lacks {label}");
    }
    assert!(m_svg.contains("<polyline") || m_svg.contains("<path"));
    let tau_svg = std::fs::read_to_string(out.join("tau.svg")).unwrap();
    assert!(tau_svg.contains("Γ6") && tau_svg.contains("N·m"));
    let trade = std::fs::read_to_string(out.join("tradeoff.svg")).unwrap();
    assert!(trade.contains("global e_RMS(Γ) (%)") && trade.contains("Pareto front"));

    // the library's numbers, computed here
    let (robot, base) = load_base_model(Path::new(KR500)).unwrap();
    let s = simplify(
        &base,
        &robot.workspace,
        "workspace",
        Thresholds::paper(0.03, 0.01),
    );
    let (label, b) = validation_box(&robot, &robot.workspace, "workspace");
    let traj = synthesize(&b, &Synthesis::default(), &robot.source, &label).unwrap();
    let (_, v) = validate(&base, &s, &robot.workspace, &traj);

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let num = |x: &serde_json::Value| x.as_f64().unwrap();

    // the top level's trade-off: budget 0 is the exact recursion (same operations, no
    // error), a larger budget never costs more, and every error stays within its bound
    let sweep = &json["budget_sweep"];
    let points = sweep["points"].as_array().expect("budget sweep points");
    let budgets: Vec<&str> = points
        .iter()
        .map(|p| p["budget"].as_str().unwrap())
        .collect();
    assert_eq!(budgets, ["0%", "0.1%", "0.5%", "1%", "2%", "5%"]);
    let ops: Vec<f64> = points.iter().map(|p| num(&p["operations"])).collect();
    assert_eq!(ops[0], num(&sweep["exact_operations"]), "budget 0 is exact");
    assert!(num(&points[0]["e_rms_percent"]) < 1e-9);
    assert!(ops.windows(2).all(|w| w[1] <= w[0]), "{ops:?}");
    assert!(ops[3] < ops[0], "1 % saves operations: {ops:?}");
    for p in points {
        for r in p["error_over_bound"].as_array().unwrap() {
            assert!(
                num(r) <= 1.0 + 1e-9,
                "{}: error over bound {r}",
                p["budget"]
            );
        }
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Choosing an error budget: the top level's trade-off"));
    let budget_svg = std::fs::read_to_string(out.join("budget_tradeoff.svg")).unwrap();
    assert!(budget_svg.contains("exact recursive form") && budget_svg.contains("0.5%"));
    let g = &json["validation"]["global"];
    assert_eq!(num(&g["M"]), v.global.m);
    assert_eq!(num(&g["H"]), v.global.h);
    assert_eq!(num(&g["tau"]), v.global.tau);
    for (part, cs) in [("M", &v.m), ("H", &v.h), ("tau", &v.tau)] {
        let arr = json["validation"][part].as_array().unwrap();
        assert_eq!(arr.len(), cs.len());
        for (j, c) in arr.iter().zip(cs.iter()) {
            assert_eq!(j["name"], c.name.as_str());
            assert_eq!(num(&j["rms_error_percent"]), c.rms_error_percent);
            assert_eq!(num(&j["max_error"]), c.max_error);
            assert_eq!(num(&j["bound"]), c.bound);
        }
    }
    assert_eq!(
        json["summary"]["terms"]["totals"]["M"]["after"],
        s.m.iter().map(|c| c.simplified.len()).sum::<usize>()
    );
    assert_eq!(json["trajectory"]["samples"], 8334);
    let points = json["sweep"]["points"].as_array().unwrap();
    assert_eq!(points.len(), 15);
    assert!(points.iter().any(|p| p["pareto"] == true));
    // the sweep's point at the report's thresholds is the report's validation
    let same = points
        .iter()
        .find(|p| num(&p["kt"]) == 0.03 && num(&p["kp"]) == 0.01)
        .unwrap();
    assert_eq!(num(&same["global"]["tau"]), v.global.tau);

    // every emitted form, the top level first: the forms and operations of the module the
    // builder emits, exact at rounding level, every bound holding along the motion
    let emitted = dynsimp_codegen::Builder::new(KR500)
        .cargo_metadata(false)
        .generate_code()
        .unwrap()
        .emitted;
    let forms = json["forms"].as_array().unwrap();
    let names: Vec<&str> = forms.iter().map(|f| f["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["top level", "exact", "harmonic"]);
    assert_eq!(
        forms[0]["forms"],
        serde_json::json!(emitted.forms().map(|f| f.to_string()))
    );
    assert_eq!(
        forms[0]["ops"][2],
        emitted.simplified_ops().torque.total(),
        "top-level torque operations"
    );
    for f in forms {
        for part in ["M", "H", "tau"] {
            for c in f["validation"][part].as_array().unwrap() {
                let (e, b, x) = (num(&c["max_error"]), num(&c["bound"]), num(&c["max_value"]));
                assert!(e <= b + 1e-9 * x, "{}: {}: {e} > {b}", f["name"], c["name"]);
                if f["name"] == "exact" {
                    assert!(e <= 1e-12 * x.max(1.0), "exact {}: {e}", c["name"]);
                }
            }
        }
    }
    // the top level (negligible parameters dropped from the recursive form) is closer than
    // the harmonic form on this motion, as its bounds say
    assert!(
        num(&forms[0]["validation"]["global"]["tau"])
            < num(&forms[2]["validation"]["global"]["tau"])
    );

    // the rest of Eq. (1): every largest error within the bound the top level states, the
    // gravity's bound the module's constant, forward dynamics proven at every sample
    let eq1 = &json["eq1"];
    let list = |key: &str| -> Vec<f64> { eq1[key].as_array().unwrap().iter().map(num).collect() };
    assert_eq!(list("gravity_bound"), emitted.gravity_bound());
    assert_eq!(eq1["gravity_ops"], emitted.gravity_ops().total());
    for (error, bound) in [
        ("gravity_max_error", "gravity_bound"),
        ("forward_max_error", "forward_max_bound"),
        ("wrench_max_error", "wrench_max_bound"),
    ] {
        for (e, b) in list(error).iter().zip(list(bound)) {
            assert!(*e <= b * (1.0 + 1e-9) + 1e-9, "{error}: {e} > {bound} {b}");
        }
    }
    assert_eq!(
        eq1["forward_proven"], 8334,
        "the forward-dynamics bound is finite everywhere"
    );
    assert!(eq1["wrench_regular"].as_u64().unwrap() > 8000);
    assert!(
        list("forward_max_error").iter().any(|&e| e > 0.0),
        "a real error is measured"
    );

    // and report.md prints those numbers
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("| form | recursive | recursive | recursive |"),
        "at a glance: the top level's form"
    );
    let p = dynsimp_codegen::test_support::report::percent;
    assert!(
        md.contains(&format!(
            "Global: **M {} %, H {} %, Γ {} %**",
            p(v.global.m),
            p(v.global.h),
            p(v.global.tau)
        )),
        "report.md lacks the global errors"
    );
    for section in [
        "## Terms before ⇒ after simplification",
        "## Negligible inertial parameters (Table V)",
        "## RMS errors along the trajectory",
        "## Largest error on the trajectory next to the guaranteed bound",
        "## Choosing k_t and k_p: the trade-off",
        "## Formulas",
        "## Every emitted form along the trajectory",
        "## The rest of Eq. (1): gravity, forward dynamics, the wrench",
        "](top_tau.svg)",
        "](m.svg)",
        "](tradeoff.svg)",
        "paper",
    ] {
        assert!(md.contains(section), "report.md lacks {section}");
    }
}

#[test]
fn report_reads_a_trajectory_and_trajectory_writes_one() {
    let dir = scratch("traj");
    let csv = dir.join("motion.csv");
    let (code, _, stderr) = run(&[
        "trajectory",
        KR500,
        "--box",
        "fsw_test",
        "--duration",
        "2",
        "--period",
        "0.01",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let traj = Trajectory::read_csv(&csv, Some(6)).unwrap();
    assert_eq!(traj.len(), 201);
    check_inside(&traj, &kr500_box("fsw_test"));

    let out = dir.join("r");
    let (code, stdout, stderr) = run(&[
        "report",
        KR500,
        "--box",
        "fsw_test",
        "--trajectory",
        csv.to_str().unwrap(),
        "--no-sweep",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("motion.csv"), "{stdout}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("motion.csv") && md.contains("201 samples"));
    assert!(!out.join("tradeoff.svg").exists());
    // a motion that is too fast for the box somewhere: the bounds of H and Γ do not apply
    // along it, and the report says so
    let mut fast = traj.clone();
    fast.qd[100][0] = 2.0;
    let fast_csv = dir.join("fast.csv");
    fast.write_csv(&fast_csv).unwrap();
    let out3 = dir.join("r3");
    let (code, _, stderr) = run(&[
        "report",
        KR500,
        "--trajectory",
        fast_csv.to_str().unwrap(),
        "--no-sweep",
        "--out",
        out3.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let md = std::fs::read_to_string(out3.join("report.md")).unwrap();
    assert!(
        md.contains("- positions: inside the box at every sample"),
        "{md}"
    );
    assert!(
        md.contains("- velocities: **leaves the box** first at t = 1.000 s, joint 1: 2.000"),
        "{md}"
    );
    assert!(md.contains("| n/a |"), "{md}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out3.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["validation"]["M"][0]["bound_applies"], true);
    assert_eq!(json["validation"]["tau"][0]["bound_applies"], false);
    assert!(json["validation"]["tau"][0]["within_bound"].is_null());

    // a malformed trajectory is refused with its file and line, and nothing is written
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, format!("{}\n0,1,2\n", header(6))).unwrap();
    let out2 = dir.join("r2");
    let (code, _, stderr) = run(&[
        "report",
        KR500,
        "--trajectory",
        bad.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(stderr.contains("bad.csv: line 2"), "{stderr}");
    assert!(!out2.exists());
    // a trajectory of another robot
    std::fs::write(&bad, "t,q1,qd1,qdd1\n0,0,0,0\n").unwrap();
    let (code, _, stderr) = run(&["report", KR500, "--trajectory", bad.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(
        stderr.contains("the trajectory has 1 joints, the robot has 6"),
        "{stderr}"
    );
    // bad flags
    let (code, _, stderr) = run(&["trajectory", KR500, "--period", "0"]);
    assert_eq!(code, 1);
    assert!(stderr.contains("--period"), "{stderr}");
    let (code, _, stderr) = run(&["trajectory", KR500, "--box", "nope"]);
    assert_eq!(code, 1);
    assert!(stderr.contains("no box named `nope`"), "{stderr}");
}
