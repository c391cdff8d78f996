//! The identification claims, on models whose parameters are known: a pendulum with
//! friction (1 joint) and a 2-joint toy, driven by smooth multi-sine motions and measured
//! by [`simulate`].

use std::f64::consts::PI;
use std::path::Path;

use super::*;

const PERIOD: f64 = 1.2e-3;

/// A motion of `dof` joints: joint `j` is `c_j + Σ a_k sin(2π f_k t + φ_k)` with exact
/// derivatives, sampled every `PERIOD` for `duration` seconds.
struct Motion {
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    qdd: Vec<Vec<f64>>,
}

/// `(offset, [(amplitude, frequency Hz, phase)])` per joint.
type Sines = Vec<(f64, Vec<(f64, f64, f64)>)>;

fn motion(joints: &Sines, duration: f64) -> Motion {
    let n = (duration / PERIOD).round() as usize + 1;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * PERIOD).collect();
    let eval = |order: u32| -> Vec<Vec<f64>> {
        t.iter()
            .map(|&t| {
                joints
                    .iter()
                    .map(|(c, sines)| {
                        let mut x = if order == 0 { *c } else { 0.0 };
                        for &(a, f, phi) in sines {
                            let w = 2.0 * PI * f;
                            let arg = w * t + phi;
                            x += a * match order {
                                0 => arg.sin(),
                                1 => w * arg.cos(),
                                _ => -w * w * arg.sin(),
                            };
                        }
                        x
                    })
                    .collect()
            })
            .collect()
    };
    Motion {
        q: eval(0),
        qd: eval(1),
        qdd: eval(2),
        t,
    }
}

fn pendulum_motion() -> Motion {
    motion(
        &vec![(
            0.2,
            vec![
                (0.9, 0.1, 0.0),
                (0.4, 0.35, 1.0),
                (0.15, 0.8, 2.0),
                (0.05, 1.6, 0.5),
            ],
        )],
        20.0,
    )
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// `Γ = J q̈ + m g l sin q + Fv q̇ + Fs sign q̇ + offset`.
fn pendulum_regressor(q: &[f64], qd: &[f64], qdd: &[f64], w: &mut [f64]) {
    w.copy_from_slice(&[qdd[0], q[0].sin(), qd[0], sign(qd[0]), 1.0]);
}

const PENDULUM: [f64; 5] = [0.35, 4.2, 0.8, 0.6, 0.15];

fn pendulum_names() -> Vec<String> {
    ["J", "mgl", "Fv", "Fs", "offset"]
        .map(String::from)
        .to_vec()
}

/// The torque of a linear-in-parameters model `regressor` with the parameters `truth`.
fn model_torque<'a>(
    regressor: &'a StateFunction<'a>,
    truth: &'a [f64],
) -> impl Fn(&[f64], &[f64], &[f64], &mut [f64]) + 'a {
    move |q, qd, qdd, out| {
        let nb = truth.len();
        let mut w = vec![0.0; out.len() * nb];
        regressor(q, qd, qdd, &mut w);
        for (j, o) in out.iter_mut().enumerate() {
            *o = (0..nb).map(|k| w[j * nb + k] * truth[k]).sum();
        }
    }
}

fn measure(
    m: &Motion,
    torque: &StateFunction<'_>,
    noise: Noise,
    with_velocities: bool,
) -> Measurements {
    simulate(&m.t, &m.q, &m.qd, &m.qdd, torque, &noise, with_velocities)
}

fn file() -> &'static Path {
    Path::new("measured.csv")
}

fn input_error(e: Error) -> (String, String) {
    match e {
        Error::Input { field, reason, .. } => (field, reason),
        e => panic!("not an input error: {e}"),
    }
}

#[test]
fn noise_free_pendulum_is_identified_exactly() {
    let m = pendulum_motion();
    let torque = model_torque(&pendulum_regressor, &PENDULUM);
    for with_velocities in [false, true] {
        let data = measure(&m, &torque, Noise::default(), with_velocities);
        let id = identify(
            &data,
            file(),
            &pendulum_regressor,
            &pendulum_names(),
            &FilterOptions::default(),
        )
        .unwrap();
        for (k, (&x, &truth)) in id.values.iter().zip(&PENDULUM).enumerate() {
            assert!(
                (x - truth).abs() < 1e-6 * truth.abs(),
                "velocities {with_velocities}, {}: {x} vs {truth}",
                id.names[k]
            );
        }
        // the defaults, as documented: 20 Hz, D = floor(833 / 200) = 4
        assert_eq!((id.cutoff_hz, id.decimation), (20.0, 4));
        assert!((id.sample_period - PERIOD).abs() < 1e-15);
        let edge = id.cutoff_hz.recip() * 5.0 / PERIOD;
        let expected = (data.len() - 2 * edge.ceil() as usize - 2 * 50).div_ceil(4);
        assert_eq!(id.samples_used, expected);
        assert!(id.residual_rms[0] < 1e-6, "{:?}", id.residual_rms);
    }
}

#[test]
fn noisy_pendulum_is_within_three_sigma_of_the_truth() {
    let m = pendulum_motion();
    let torque = model_torque(&pendulum_regressor, &PENDULUM);
    for seed in [1, 2, 3] {
        let noise = Noise {
            torque_fraction: 0.015,
            encoder_counts_per_rev: Some(65536.0),
            seed,
        };
        let data = measure(&m, &torque, noise, false);
        let id = identify(
            &data,
            file(),
            &pendulum_regressor,
            &pendulum_names(),
            &FilterOptions::default(),
        )
        .unwrap();
        for (k, &truth) in PENDULUM.iter().enumerate() {
            let (x, s) = (id.values[k], id.std_dev[k]);
            assert!(
                (x - truth).abs() < 3.0 * s,
                "seed {seed}, {}: {x} vs {truth}, σ {s}",
                id.names[k]
            );
            // the noise is small enough that every parameter is well determined
            assert!(
                id.relative_std_percent[k] < 5.0,
                "{:?}",
                id.relative_std_percent
            );
            assert!((id.relative_std_percent[k] - 100.0 * s / x.abs()).abs() < 1e-12);
        }
    }
}

#[test]
fn a_velocity_of_one_sign_does_not_separate_coulomb_friction_from_the_offset() {
    // q = t + 0.3 sin 2t: q̇ = 1 + 0.6 cos 2t > 0, so sign q̇ = 1 = the offset's column
    let t: Vec<f64> = (0..12_000).map(|i| i as f64 * PERIOD).collect();
    let q: Vec<Vec<f64>> = t.iter().map(|&t| vec![t + 0.3 * (2.0 * t).sin()]).collect();
    let qd: Vec<Vec<f64>> = t
        .iter()
        .map(|&t| vec![1.0 + 0.6 * (2.0 * t).cos()])
        .collect();
    let qdd: Vec<Vec<f64>> = t.iter().map(|&t| vec![-1.2 * (2.0 * t).sin()]).collect();
    let torque = model_torque(&pendulum_regressor, &PENDULUM);
    let data = simulate(&t, &q, &qd, &qdd, &torque, &Noise::default(), false);
    let e = identify(
        &data,
        file(),
        &pendulum_regressor,
        &pendulum_names(),
        &FilterOptions::default(),
    )
    .unwrap_err();
    let (field, reason) = input_error(e);
    assert_eq!(field, "excitation");
    assert!(
        reason.contains("parameters `Fs`, `offset` independently"),
        "{reason}"
    );
    assert!(reason.contains("0.707 Fs − 0.707 offset"), "{reason}");
}

#[test]
fn a_duplicated_column_names_both_parameters() {
    let m = pendulum_motion();
    let regressor = |q: &[f64], qd: &[f64], qdd: &[f64], w: &mut [f64]| {
        w.copy_from_slice(&[qdd[0], q[0].sin(), qd[0], qd[0], sign(qd[0]), 1.0]);
    };
    let names: Vec<String> = ["J", "mgl", "Fv", "Fv'", "Fs", "offset"]
        .map(String::from)
        .to_vec();
    let torque = model_torque(&pendulum_regressor, &PENDULUM);
    let data = measure(&m, &torque, Noise::default(), false);
    let e = identify(&data, file(), &regressor, &names, &FilterOptions::default()).unwrap_err();
    let (field, reason) = input_error(e);
    assert_eq!(field, "excitation");
    assert!(
        reason.contains("parameters `Fv`, `Fv'` independently"),
        "{reason}"
    );
}

/// Two joints sharing a parameter: `Γ₁ = p₀ q̈₁ + p₁ sin q₁ + p₂ q̇₂` and
/// `Γ₂ = p₂ q̈₂ + p₃ q̇₂ + p₄`.
fn toy_regressor(q: &[f64], qd: &[f64], qdd: &[f64], w: &mut [f64]) {
    w.copy_from_slice(&[
        qdd[0],
        q[0].sin(),
        qd[1],
        0.0,
        0.0, //
        0.0,
        0.0,
        qdd[1],
        qd[1],
        1.0,
    ]);
}

const TOY: [f64; 5] = [1.2, 3.0, 0.4, 0.7, -0.3];

fn toy_motion(duration: f64) -> Motion {
    motion(
        &vec![
            (
                0.0,
                vec![(1.0, 0.15, 0.0), (0.3, 0.7, 1.0), (0.1, 1.3, 0.2)],
            ),
            (
                0.5,
                vec![(0.8, 0.23, 2.0), (0.25, 0.55, 0.3), (0.08, 1.7, 1.1)],
            ),
        ],
        duration,
    )
}

#[test]
fn joint_weights_follow_each_joints_noise() {
    // white noise of known σ per joint, 40 times larger on joint 2; after the decimation
    // filter, the residual σ is the noise's σ times the filter's noise gain
    let m = toy_motion(20.0);
    let torque = model_torque(&toy_regressor, &TOY);
    let mut data = measure(&m, &torque, Noise::default(), false);
    let sigma = [0.005, 0.2];
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(11);
    let unit = rand_distr::Normal::new(0.0, 1.0).unwrap();
    for v in &mut data.tau {
        for (x, s) in v.iter_mut().zip(sigma) {
            *x += s * rand_distr::Distribution::sample(&unit, &mut rng);
        }
    }
    let names: Vec<String> = (0..5).map(|k| format!("p{k}")).collect();
    let id = identify(
        &data,
        file(),
        &toy_regressor,
        &names,
        &FilterOptions::default(),
    )
    .unwrap();
    let rate = 1.0 / PERIOD;
    let gain = Decimation::new(id.decimation, rate)
        .unwrap()
        .filter()
        .unwrap()
        .noise_gain();
    for (j, s) in sigma.iter().enumerate() {
        let expected = s * gain;
        let ratio = id.joint_sigma[j] / expected;
        assert!(
            (ratio - 1.0).abs() < 0.2,
            "joint {}: σ {} vs {expected}",
            j + 1,
            id.joint_sigma[j]
        );
    }
    for (k, truth) in TOY.iter().enumerate() {
        assert!(
            (id.values[k] - truth).abs() < 3.0 * id.std_dev[k],
            "{k}: {:?}",
            id.values
        );
    }
}

#[test]
fn too_few_samples_states_both_numbers() {
    let m = pendulum_motion();
    let torque = model_torque(&pendulum_regressor, &PENDULUM);
    let data = measure(&m, &torque, Noise::default(), false);
    let first = |n: usize| Measurements {
        t: data.t[..n].to_vec(),
        q: data.q[..n].to_vec(),
        qd: None,
        tau: data.tau[..n].to_vec(),
    };
    // 20 Hz at 833 Hz: ceil(5 × 41.67) = 209 dropped at each end; D = 4: ceil(12.5 × 4) = 50
    let options = FilterOptions {
        cutoff_hz: None,
        decimation: Some(4),
    };
    let e = identify(
        &first(500),
        file(),
        &pendulum_regressor,
        &pendulum_names(),
        &options,
    )
    .unwrap_err();
    let (field, reason) = input_error(e);
    assert_eq!(field, "samples");
    assert!(
        reason.starts_with("500 samples, where the filters need at least 519: 209 dropped"),
        "{reason}"
    );
    // D = 8 drops 100 at each end: 630 − 418 − 200 = 12 samples, every 8th kept: 2 < 5
    let options = FilterOptions {
        cutoff_hz: None,
        decimation: Some(8),
    };
    let e = identify(
        &first(630),
        file(),
        &pendulum_regressor,
        &pendulum_names(),
        &options,
    )
    .unwrap_err();
    let (field, reason) = input_error(e);
    assert_eq!(field, "samples");
    assert!(
        reason.starts_with("2 samples × 1 joints = 2 equations after filtering and decimation (D = 8), fewer than the 5 parameters"),
        "{reason}"
    );
    // the default decimation lowers D for short data instead: 700 samples identify
    let id = identify(
        &first(700),
        file(),
        &pendulum_regressor,
        &pendulum_names(),
        &FilterOptions::default(),
    )
    .unwrap();
    assert!(id.decimation < 4, "{}", id.decimation);
    assert!(id.samples_used >= 50, "{}", id.samples_used);
}

#[test]
fn options_and_measurements_are_checked() {
    let m = pendulum_motion();
    let torque = model_torque(&pendulum_regressor, &PENDULUM);
    let data = measure(&m, &torque, Noise::default(), false);
    let run = |data: &Measurements, options: FilterOptions| {
        identify(
            data,
            file(),
            &pendulum_regressor,
            &pendulum_names(),
            &options,
        )
    };
    let e = run(
        &data,
        FilterOptions {
            cutoff_hz: Some(500.0),
            decimation: None,
        },
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::Option { ref option, .. } if option == "cutoff_hz"),
        "{e}"
    );
    let e = run(
        &data,
        FilterOptions {
            cutoff_hz: None,
            decimation: Some(0),
        },
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::Option { ref option, .. } if option == "decimation"),
        "{e}"
    );
    let mut bad = data.clone();
    bad.tau[7] = vec![];
    assert_eq!(
        input_error(run(&bad, FilterOptions::default()).unwrap_err()).0,
        "sample 8"
    );
    let mut bad = data.clone();
    bad.q[9][0] = f64::NAN;
    assert_eq!(
        input_error(run(&bad, FilterOptions::default()).unwrap_err()).0,
        "sample 10, column q1"
    );
    let mut bad = data.clone();
    bad.t[30] += 1e-5;
    assert_eq!(
        input_error(run(&bad, FilterOptions::default()).unwrap_err()).0,
        "sample 31, column t"
    );
    // a regressor that is not finite somewhere in the kept samples
    let log = |q: &[f64], qd: &[f64], qdd: &[f64], w: &mut [f64]| {
        pendulum_regressor(q, qd, qdd, w);
        w[1] = if q[0] > 1.3 { f64::NAN } else { w[1] };
    };
    let e = identify(
        &data,
        file(),
        &log,
        &pendulum_names(),
        &FilterOptions::default(),
    )
    .unwrap_err();
    let (field, reason) = input_error(e);
    assert!(field.starts_with("sample "), "{field}");
    assert!(reason.contains("joint 1, parameter `mgl`"), "{reason}");
}
