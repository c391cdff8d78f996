//! `form = auto` never picks a function whose guaranteed bound exceeds what the thresholds
//! asked for (the harmonic form's bound), and picks the cheaper form.

use dynsimp_codegen::emit::{Form, FunctionForm};
use dynsimp_codegen::Builder;

#[test]
fn auto_never_exceeds_the_requested_bound() {
    for robot in ["../robots/kuka_kr500_2mt.toml", "../robots/puma560.toml"] {
        for (kt, kp) in [(0.01, 0.01), (0.03, 0.01), (0.05, 0.05), (0.10, 0.10)] {
            let g = Builder::new(robot)
                .kt(kt)
                .kp(kp)
                .full_model(false)
                .single_precision(false)
                .cargo_metadata(false)
                .generate_code()
                .unwrap();
            let e = &g.emitted;
            for f in 0..3 {
                for (b, r) in e.bounds()[f].iter().zip(&e.harmonic_bounds()[f]) {
                    assert!(
                        b <= r,
                        "{robot} kt={kt} kp={kp}: function {f} bound {b} > requested {r}"
                    );
                }
            }
            let ops = [
                e.simplified_ops().mass_matrix,
                e.simplified_ops().h_vector,
                e.simplified_ops().torque,
            ];
            let harmonic = Builder::new(robot)
                .kt(kt)
                .kp(kp)
                .form(Form::Harmonic)
                .full_model(false)
                .single_precision(false)
                .cargo_metadata(false)
                .generate_code()
                .unwrap();
            let hops = [
                harmonic.emitted.simplified_ops().mass_matrix,
                harmonic.emitted.simplified_ops().h_vector,
                harmonic.emitted.simplified_ops().torque,
            ];
            for f in 0..3 {
                assert!(
                    ops[f].total() <= hops[f].total(),
                    "auto is never costlier than harmonic"
                );
            }
            assert_eq!(harmonic.emitted.forms(), [FunctionForm::Harmonic; 3]);
        }
    }
}

#[test]
fn recursive_form_is_reported_in_the_header() {
    let g = Builder::new("../robots/kuka_kr500_2mt.toml")
        .form(Form::Recursive)
        .cargo_metadata(false)
        .generate_code()
        .unwrap();
    assert_eq!(g.emitted.forms(), [FunctionForm::Recursive; 3]);
    assert!(g.emitted.code.contains("(recursive form)"));
    // the exact recursive torque is one Newton–Euler pass: cheaper than M q̈ + H from M and H
    let e = &g.emitted.exact_ops();
    assert!(e.torque.total() < e.mass_matrix.total() + e.h_vector.total());
}
