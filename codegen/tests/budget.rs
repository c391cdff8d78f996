//! Error budgets: the pruned recursive form against the exact one.

use dynsimp_codegen::emit::{Amount, ErrorBudget};
use dynsimp_codegen::Builder;

const KR500: &str = "../robots/kuka_kr500_2mt.toml";

fn generate(budget: &str) -> dynsimp_codegen::emit::Emitted {
    let b: ErrorBudget = budget.parse().unwrap();
    Builder::new(KR500)
        .cargo_metadata(false)
        .full_model(false)
        .single_precision(false)
        .error_budget(b)
        .generate_code()
        .unwrap()
        .emitted
}

#[test]
#[ignore]
fn looseness() {
    let _ = Amount::Fraction(0.0);
    let robot = dynsimp_codegen::robot::load(std::path::Path::new(KR500)).unwrap();
    for budget in ["1%"] {
        let e = generate(budget);
        let top = e.top_graphs[2].clone().unwrap();
        let exact = e.exact_graphs[2].clone().unwrap();
        let bx = &robot.workspace;
        let mut worst = vec![0.0f64; 6];
        let mut x = 12345u64;
        let mut u = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        for k in 0..20000 {
            let mut d = |r: &dynsimp_codegen::robot::Range| {
                let t = u();
                if k % 4 == 0 {
                    if t < 0.5 {
                        r.lo
                    } else {
                        r.hi
                    }
                } else {
                    r.lo + (r.hi - r.lo) * t
                }
            };
            let q: Vec<f64> = bx.position.iter().map(&mut d).collect();
            let qd: Vec<f64> = bx.velocity.iter().map(&mut d).collect();
            let qdd: Vec<f64> = bx.acceleration.iter().map(&mut d).collect();
            let a = top.eval(&q, &qd, &qdd);
            let b = exact.eval(&q, &qd, &qdd);
            for i in 0..6 {
                worst[i] = worst[i].max((a[i] - b[i]).abs());
            }
        }
        eprintln!("{budget}: {:?}", e.budget);
        eprintln!("seen {worst:?}");
    }
}
