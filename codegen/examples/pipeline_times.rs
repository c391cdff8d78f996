//! Pipeline time probes (they measure, they check nothing): the time of each stage — load,
//! model, base parameters, simplification, emission — with term counts and module sizes.
//!
//! ```text
//! cargo run --release -p dynsimp-codegen --example pipeline_times -- stages   # every robot of robots/
//! cargo run --release -p dynsimp-codegen --example pipeline_times -- scale    # chains of 3..7 and 10 joints
//! cargo run --release -p dynsimp-codegen --example pipeline_times -- load     # load + derive + base parameters
//! ```
//!
//! The figures go to `docs/benchmarks.md` with the date, commit and machine.

use std::time::{Duration, Instant};

#[path = "../tests/common/robots.rs"]
mod robots;

use dynsimp_codegen::model::Model;
use dynsimp_codegen::params::base_model;
use dynsimp_codegen::robot::load;
use dynsimp_codegen::simplify::{simplify, Thresholds};
use dynsimp_codegen::Builder;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use robots::{robot_files, robots_dir, with_large_stack};

fn main() {
    let probe = std::env::args().nth(1).unwrap_or_default();
    match probe.as_str() {
        "stages" => stages(),
        "scale" => scale(),
        "load" => load_derive_base_parameters(),
        _ => {
            eprintln!("usage: pipeline_times stages|scale|load");
            std::process::exit(2);
        }
    }
}

struct Times {
    model: Duration,
    params: Duration,
    simplify: Duration,
}

/// Pipeline time of every robot, stage by stage, and of `Builder::generate_code` (load,
/// model, base parameters, simplification, emission); term counts and module size.
fn stages() {
    with_large_stack(|| {
        for file in robot_files() {
            let t = Instant::now();
            let robot = load(&file).unwrap();
            let model = Model::derive(&robot).unwrap();
            let mut times = Times {
                model: t.elapsed(),
                params: Duration::ZERO,
                simplify: Duration::ZERO,
            };
            let t = Instant::now();
            let base = base_model(&robot, model).unwrap();
            times.params = t.elapsed();
            let t = Instant::now();
            let s = simplify(
                &base,
                &robot.workspace,
                "workspace",
                Thresholds::paper(0.03, 0.01),
            );
            times.simplify = t.elapsed();
            let before: usize = s.components().map(|c| c.compressed.len()).sum();
            let after: usize = s.components().map(|c| c.simplified.len()).sum();
            let expanded: usize = base.model.components().iter().map(|(_, p)| p.len()).sum();
            let t = Instant::now();
            let g = Builder::new(&file)
                .cargo_metadata(false)
                .generate_code()
                .unwrap();
            let all = t.elapsed();
            let t = Instant::now();
            let small = Builder::new(&file)
                .cargo_metadata(false)
                .full_model(false)
                .generate_code()
                .unwrap();
            let without_full = t.elapsed();
            eprintln!(
                "{:22} dof {} base {:2} expanded {:6} harmonic {:6} -> {:5} | model {:7.3?} \
                 params {:7.3?} simplify {:7.3?} | generate_code {:7.3?} ({} lines) | without \
                 full {:7.3?} ({} lines)",
                robot.name,
                robot.dof(),
                base.params.len(),
                expanded,
                before,
                after,
                times.model,
                times.params,
                times.simplify,
                all,
                g.emitted.code.lines().count(),
                without_full,
                small.emitted.code.lines().count(),
            );
        }
    });
}

/// How the pipeline grows with the number of joints: chains of 3 to 7 and 10 revolute
/// joints with quarter-turn twists (as industrial arms have), lengths and offsets at every
/// joint, and full inertias; the time of each stage and the terms before and after the
/// simplification.
fn scale() {
    with_large_stack(|| {
        let scratch = tempfile::tempdir().expect("a scratch directory");
        let dir = scratch.path();
        for n in [3usize, 4, 5, 6, 7, 10] {
            let mut rng = StdRng::seed_from_u64(n as u64);
            let mut text = format!(
                "name = \"chain{n}\"\nangle_unit = \"deg\"\nlength_unit = \"m\"\n\
                 gravity = [0.0, 0.0, -9.81]\n"
            );
            for j in 0..n {
                let alpha = [0.0, 90.0, -90.0][if j == 0 { 0 } else { rng.gen_range(0..3) }];
                text += &format!(
                    "\n[[frames]]\nname = \"{}\"\ntype = \"revolute\"\nalpha = {alpha}\n\
                     d = {:.3}\nr = {:.3}\n",
                    j + 1,
                    if j == 0 {
                        0.0
                    } else {
                        rng.gen_range(0.05..0.5)
                    },
                    rng.gen_range(0.05..0.5)
                );
            }
            text += &format!(
                "\n[workspace]\nposition = [{}]\nvelocity = [{}]\nacceleration = [{}]\n",
                vec!["[-170, 170]"; n].join(", "),
                vec!["120"; n].join(", "),
                vec!["300"; n].join(", ")
            );
            for _ in 0..n {
                let m: f64 = rng.gen_range(1.0..10.0);
                let c: Vec<String> = (0..3)
                    .map(|_| format!("{:.3}", rng.gen_range(-0.1..0.1)))
                    .collect();
                let (a, b) = (rng.gen_range(0.01..0.05), rng.gen_range(0.01..0.05));
                text += &format!(
                    "\n[[links]]\nmass = {m:.3}\ncom = [{}]\ninertia_com = {{ xx = {a:.4}, yy = {b:.4}, \
                     zz = {:.4}, xy = 0.001, xz = -0.0005, yz = 0.0002 }}\n",
                    c.join(", "),
                    (a + b) * 0.9
                );
            }
            let file = dir.join(format!("chain{n}.toml"));
            std::fs::write(&file, text).unwrap();
            let t = Instant::now();
            let robot = load(&file).unwrap();
            let model = Model::derive(&robot).unwrap();
            let t_model = t.elapsed();
            let t = Instant::now();
            let base = base_model(&robot, model).unwrap();
            let t_params = t.elapsed();
            let t = Instant::now();
            let s = simplify(
                &base,
                &robot.workspace,
                "workspace",
                Thresholds::paper(0.03, 0.01),
            );
            let t_simplify = t.elapsed();
            let before: usize = s.components().map(|c| c.compressed.len()).sum();
            let after: usize = s.components().map(|c| c.simplified.len()).sum();
            let t = Instant::now();
            let g = Builder::new(&file)
                .cargo_metadata(false)
                .full_model(false)
                .generate_code()
                .unwrap();
            let t_generate = t.elapsed();
            eprintln!(
                "n = {n:2}: base {:3} terms {:7} -> {:5} | model {:7.3?} params {:7.3?} simplify \
                 {:7.3?} | generate_code without full {:7.3?} ({} lines)",
                base.params.len(),
                before,
                after,
                t_model,
                t_params,
                t_simplify,
                t_generate,
                g.emitted.code.lines().count()
            );
        }
    });
}

/// Load, derivation and base parameters of the KR500 and the PUMA, five runs each.
fn load_derive_base_parameters() {
    for file in ["kuka_kr500_2mt.toml", "puma560.toml"] {
        let path = robots_dir().join(file);
        let runs = 5;
        let start = Instant::now();
        for _ in 0..runs {
            let robot = load(&path).unwrap();
            let model = Model::derive(&robot).unwrap();
            std::hint::black_box(base_model(&robot, model).unwrap());
        }
        eprintln!(
            "{file}: load + derive + base parameters {:?} per run",
            start.elapsed() / runs
        );
    }
}
