//! The emitted regressors as a controller or an identification tool calls them
//! (`dynsimp::<robot>::regressor…`): `W χ` with `χ = REGRESSOR_PARAMETER_VALUES` is the
//! exact model's torque (friction included) and the independent reference's; the reduced
//! regressor is `W` without the columns of the negligible parameters; the stacked forms fill
//! exactly the blocks they say.

mod common;

use std::path::Path;

use common::{random_state, reference, relative_difference};
use rand::rngs::StdRng;
use rand::SeedableRng;

macro_rules! regressor_checks {
    ($test:ident, $module:ident, $file:expr) => {
        #[test]
        fn $test() {
            use dynsimp::$module as m;
            const N: usize = m::DOF;
            const NB: usize = m::REGRESSOR_PARAMETER_NAMES.len();
            const NR: usize = m::REDUCED_REGRESSOR_COLUMNS.len();
            let robot = dynsimp_codegen::robot::load(Path::new($file)).expect("robot file");
            let mut rng = StdRng::seed_from_u64(1414);
            let array = |v: &[f64]| -> [f64; N] { v.try_into().expect("DOF entries") };
            let samples = 50;
            let (mut qs, mut qds, mut qdds) = (Vec::new(), Vec::new(), Vec::new());
            let (mut worst_exact, mut worst_reference, mut worst_reduced) =
                (0.0f64, 0.0f64, 0.0f64);
            for _ in 0..samples {
                let (q, qd, qdd) = random_state(&robot, &mut rng);
                let (q, qd, qdd) = (array(&q), array(&qd), array(&qdd));
                let w: [[f64; NB]; N] = m::regressor(&q, &qd, &qdd);
                let tau: Vec<f64> = w
                    .iter()
                    .map(|row| {
                        row.iter()
                            .zip(m::REGRESSOR_PARAMETER_VALUES)
                            .map(|(a, b)| a * b)
                            .sum()
                    })
                    .collect();
                let exact = m::exact::torque(&q, &qd, &qdd);
                worst_exact = worst_exact.max(relative_difference(&tau, &exact));
                let want = reference::torque(&robot, &q, &qd, &qdd);
                worst_reference = worst_reference.max(relative_difference(&tau, want.as_slice()));
                let r: [[f64; NR]; N] = m::regressor_reduced(&q, &qd, &qdd);
                for i in 0..N {
                    let kept: Vec<f64> = m::REDUCED_REGRESSOR_COLUMNS
                        .iter()
                        .map(|&c| w[i][c])
                        .collect();
                    worst_reduced = worst_reduced.max(relative_difference(&r[i], &kept));
                }
                qs.push(q);
                qds.push(qd);
                qdds.push(qdd);
            }
            assert!(
                worst_exact < 1e-12,
                "W χ against exact::torque: {worst_exact:e}"
            );
            assert!(
                worst_reference < 1e-12,
                "W χ against the reference: {worst_reference:e}"
            );
            assert!(
                worst_reduced < 1e-12,
                "reduced against W's columns: {worst_reduced:e}"
            );
            for (k, &c) in m::REDUCED_REGRESSOR_COLUMNS.iter().enumerate() {
                assert_eq!(
                    m::REDUCED_REGRESSOR_PARAMETER_NAMES[k],
                    m::REGRESSOR_PARAMETER_NAMES[c]
                );
            }

            // stacked: room for 7 of 50 samples, then as many samples as states
            let mut blocks = vec![[[f64::NAN; NB]; N]; 7];
            assert_eq!(m::regressor_stacked(&qs, &qds, &qdds, &mut blocks), 7);
            for s in 0..7 {
                assert_eq!(
                    blocks[s],
                    m::regressor(&qs[s], &qds[s], &qdds[s]),
                    "sample {s}"
                );
            }
            let mut blocks = vec![[[0.0; NR]; N]; samples];
            assert_eq!(
                m::regressor_reduced_stacked(&qs[..3], &qds, &qdds, &mut blocks),
                3
            );
            assert_eq!(blocks[2], m::regressor_reduced(&qs[2], &qds[2], &qdds[2]));
            assert!(blocks[3..].iter().flatten().flatten().all(|&x| x == 0.0));
            // the blocks are the stacked matrix, row-major: sample k's row i is row k·DOF + i
            let flat: &[[f64; NR]] = blocks.as_flattened();
            assert_eq!(flat[2 * N + 1], blocks[2][1]);
        }
    };
}

regressor_checks!(
    kr500_regressor,
    kuka_kr500_2mt,
    "robots/kuka_kr500_2mt.toml"
);
regressor_checks!(puma560_regressor, puma560, "robots/puma560.toml");
regressor_checks!(
    kr500_track_regressor,
    kuka_kr500_2mt_track,
    "robots/kuka_kr500_2mt_track.toml"
);
regressor_checks!(ur5_regressor, ur5, "robots/ur5.toml");
