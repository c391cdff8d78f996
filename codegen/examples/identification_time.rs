//! How long identification takes at a realistic size (a probe: it measures, it checks
//! nothing): 10⁵ samples at 1 kHz of six joints moving along sums of sines, 54 parameters, 1 %
//! torque noise and a 2^18-count encoder, identified by IDIM-WLS; it prints the total time, the
//! part the regressor takes, the decimation, the samples used, the condition numbers and the
//! largest error in standard deviations.
//!
//! `cargo run --release -p dynsimp-codegen --example identification_time`

use std::f64::consts::PI;
use std::path::Path;

use dynsimp_codegen::test_support::identify::{identify, simulate, FilterOptions, Noise};

/// Per joint: the offset and `(amplitude, frequency, phase)` of each sine.
type Sines = Vec<(f64, Vec<(f64, f64, f64)>)>;

/// −1, 0 or 1 (Coulomb friction's column).
fn sign(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x.signum()
    }
}

/// Six joints, 54 parameters: 9 kinds of column for each joint `a`, present in the
/// equations of joints `0..=a` (as a serial chain's parameters are).
fn chain_regressor(q: &[f64], qd: &[f64], qdd: &[f64], w: &mut [f64]) {
    const DOF: usize = 6;
    for j in 0..DOF {
        for a in 0..DOF {
            let b = (a + 1) % DOF;
            let kinds = [
                qdd[a],
                qd[a],
                sign(qd[a]),
                1.0,
                q[a].sin(),
                q[a].cos(),
                qdd[a] * q[b].cos(),
                qd[a] * qd[b],
                (q[a] + q[b]).sin(),
            ];
            for (m, &x) in kinds.iter().enumerate() {
                w[j * 54 + m * DOF + a] = if j <= a { x } else { 0.0 };
            }
        }
    }
}

fn main() {
    let joints: Sines = (0..6)
        .map(|j| {
            let j = j as f64;
            (
                0.1 * j,
                vec![
                    (0.8, 0.05 + 0.011 * j, j),
                    (0.3, 0.21 + 0.037 * j, 2.0 * j),
                    (0.1, 0.63 + 0.05 * j, 0.5),
                ],
            )
        })
        .collect();
    // 10⁵ samples at 1 kHz
    let n = 100_000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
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
    let (q, qd, qdd) = (eval(0), eval(1), eval(2));
    let truth: Vec<f64> = (0..54).map(|k| 0.5 + 0.1 * (k % 7) as f64).collect();
    // the torque of the parameters `truth`: Γ = W(q, q̇, q̈) truth
    let torque = |q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]| {
        let mut w = vec![0.0; 6 * 54];
        chain_regressor(q, qd, qdd, &mut w);
        for (j, o) in out.iter_mut().enumerate() {
            *o = (0..54).map(|k| w[j * 54 + k] * truth[k]).sum();
        }
    };
    let noise = Noise {
        torque_fraction: 0.01,
        encoder_counts_per_rev: Some(262_144.0),
        seed: 5,
    };
    let data = simulate(&t, &q, &qd, &qdd, &torque, &noise, false);
    let names: Vec<String> = (0..54).map(|k| format!("p{k}")).collect();
    // the regressor's own cost, about: once per sample (the identification evaluates it at
    // slightly fewer), on whatever state, since it costs the same everywhere
    let start = std::time::Instant::now();
    let mut w = vec![0.0; 6 * 54];
    for i in 0..n {
        chain_regressor(&data.q[i], &qd[i], &qdd[i], &mut w);
        std::hint::black_box(&w);
    }
    let regressor_time = start.elapsed();
    let start = std::time::Instant::now();
    let id = identify(
        &data,
        Path::new("simulated.csv"),
        &chain_regressor,
        &names,
        &FilterOptions::default(),
    )
    .unwrap();
    let total = start.elapsed();
    eprintln!(
        "10^5 samples x 6 joints x 54 parameters: {:.3} s in all, {:.3} s of it the regressor \
         (about), {:.3} s the rest; D = {}, {} samples used, cond {:.1} (scaled {:.1})",
        total.as_secs_f64(),
        regressor_time.as_secs_f64(),
        (total - regressor_time.min(total)).as_secs_f64(),
        id.decimation,
        id.samples_used,
        id.condition_number,
        id.condition_number_scaled
    );
    let worst = (0..54)
        .map(|k| ((id.values[k] - truth[k]) / id.std_dev[k]).abs())
        .fold(0.0, f64::max);
    eprintln!("largest |error| / σ: {worst:.2}");
}
