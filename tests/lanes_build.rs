//! `mod lanes` of the 7-axis Panda, built for FMA and AVX2 (`-C target-feature=+fma,+avx2`):
//! each lane of `torque`, `mass_matrix_and_h_vector`, `gravity`, `torque_derivatives` and
//! `forward_dynamics` is bit for bit the top-level function at that state with the same
//! fused multiply-adds, the slice drivers included (tails shorter than `LANES`); and the
//! lane `torque` is packed code: at least one 256-bit fused multiply-add per fused pair of
//! the scalar body.
//!
//! How: the Panda is generated with `lanes(4)` into a throw-away crate under
//! `CARGO_TARGET_TMPDIR`, whose binary prints, per state and function, the bits of the lane
//! result and of the scalar one; this test compares them and reads the binary's machine code.
//! Skipped (with a message) on a host without FMA and AVX2.

use std::path::{Path, PathBuf};
use std::process::Command;

use dynsimp_codegen::Builder;

const LANES: usize = 4;
/// Groups of `LANES` states; the slice drivers get `3 · LANES + 1` more.
const GROUPS: usize = 150;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn host_has_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    let yes =
        std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    let yes = false;
    if !yes {
        eprintln!("skipped: this host has no x86-64 FMA and AVX2");
    }
    yes
}

/// The probe's `main.rs`: deterministic states in the box widened by half on each side, one
/// lane of every fifth group far outside every joint range.
const PROBE_MAIN: &str = r#"#![allow(dead_code)]
#[path = "../franka_panda/mod.rs"]
mod g;
use g::lanes::{self, LANES};
const N: usize = g::DOF;
type V = [f64; N];

struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn within(&mut self, r: &[[f64; 2]; N]) -> V {
        core::array::from_fn(|j| {
            let w = r[j][1] - r[j][0];
            r[j][0] - 0.5 * w + 2.0 * w * self.unit()
        })
    }
}

fn hex(v: &[f64]) -> String {
    v.iter().map(|x| format!("{:x}", x.to_bits())).collect::<Vec<_>>().join(" ")
}
fn flat(m: &[V; N]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}
fn lane(x: &[[f64; LANES]; N], l: usize) -> V {
    core::array::from_fn(|j| x[j][l])
}
fn lane_m(x: &[[[f64; LANES]; N]; N], l: usize) -> [V; N] {
    core::array::from_fn(|i| lane(&x[i], l))
}
fn soa(s: &[V; LANES]) -> [[f64; LANES]; N] {
    core::array::from_fn(|j| core::array::from_fn(|l| s[l][j]))
}

#[inline(never)]
fn probe_lanes_torque(q: &[[f64; LANES]; N], qd: &[[f64; LANES]; N], qdd: &[[f64; LANES]; N]) -> [[f64; LANES]; N] {
    lanes::torque(q, qd, qdd)
}

fn main() {
    let mut rng = Rng(7);
    for k in 0..GROUPS {
        let mut q: [V; LANES] = core::array::from_fn(|_| rng.within(&g::BOX_POSITION));
        let qd: [V; LANES] = core::array::from_fn(|_| rng.within(&g::BOX_VELOCITY));
        let qdd: [V; LANES] = core::array::from_fn(|_| rng.within(&g::BOX_ACCELERATION));
        if k % 5 == 4 {
            q[k % LANES][3] = 3.0e7;
        }
        let (lq, lqd, lqdd) = (soa(&q), soa(&qd), soa(&qdd));
        let t = probe_lanes_torque(&lq, &lqd, &lqdd);
        let (m, h) = lanes::mass_matrix_and_h_vector(&lq, &lqd);
        let gr = lanes::gravity(&lq);
        let (dq, dqd) = lanes::torque_derivatives(&lq, &lqd, &lqdd);
        let fd = lanes::forward_dynamics(&lq, &lqd, &t);
        for l in 0..LANES {
            let (sm, sh) = g::mass_matrix_and_h_vector(&q[l], &qd[l]);
            let (sdq, sdqd) = g::torque_derivatives(&q[l], &qd[l], &qdd[l]);
            let tau = lane(&t, l);
            let sfd = g::forward_dynamics(&q[l], &qd[l], &tau).map(|x| x.to_vec()).unwrap_or_default();
            let lfd = fd[l].map(|x| x.to_vec()).unwrap_or_default();
            println!("torque | {} | {}", hex(&tau), hex(&g::torque(&q[l], &qd[l], &qdd[l])));
            println!("mass_matrix | {} | {}", hex(&flat(&lane_m(&m, l))), hex(&flat(&sm)));
            println!("h_vector | {} | {}", hex(&lane(&h, l)), hex(&sh));
            println!("gravity | {} | {}", hex(&lane(&gr, l)), hex(&g::gravity(&q[l])));
            println!("torque_derivatives | {} {} | {} {}", hex(&flat(&lane_m(&dq, l))), hex(&flat(&lane_m(&dqd, l))), hex(&flat(&sdq)), hex(&flat(&sdqd)));
            println!("forward_dynamics | {} | {}", hex(&lfd), hex(&sfd));
        }
    }
    // the slice drivers, the last group short
    let count = 3 * LANES + 1;
    let q: Vec<V> = (0..count).map(|_| rng.within(&g::BOX_POSITION)).collect();
    let qd: Vec<V> = (0..count).map(|_| rng.within(&g::BOX_VELOCITY)).collect();
    let qdd: Vec<V> = (0..count).map(|_| rng.within(&g::BOX_ACCELERATION)).collect();
    let mut t = vec![[0.0; N]; count];
    let mut m = vec![[[0.0; N]; N]; count];
    let mut h = vec![[0.0; N]; count];
    println!("written {} {}", lanes::torque_batch(&q, &qd, &qdd, &mut t), lanes::mass_matrix_and_h_vector_batch(&q, &qd, &mut m, &mut h));
    for k in 0..count {
        let (sm, sh) = g::mass_matrix_and_h_vector(&q[k], &qd[k]);
        println!("torque_batch | {} | {}", hex(&t[k]), hex(&g::torque(&q[k], &qd[k], &qdd[k])));
        println!("mass_matrix_and_h_vector_batch | {} {} | {} {}", hex(&flat(&m[k])), hex(&h[k]), hex(&flat(&sm)), hex(&sh));
    }
}
"#;

/// The Panda with lanes and the probe crate: its directory, and the number of fused pairs
/// of the scalar `torque`.
fn write_probe() -> (PathBuf, usize) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("lanes_probe");
    let module = dir.join("franka_panda");
    std::fs::create_dir_all(dir.join("src")).expect("probe directory");
    std::fs::create_dir_all(&module).expect("module directory");
    let generated = Builder::new(root().join("robots/franka_panda.toml"))
        .lanes(LANES)
        .cargo_metadata(false)
        .generate_code()
        .expect("the Panda generates");
    for (name, text) in &generated.emitted.files.files {
        std::fs::write(module.join(name), text).expect("a module file");
    }
    let (kernel, text) = &generated.emitted.files.kernel;
    std::fs::write(dir.join(kernel), text).expect("the kernel");
    let lock = std::fs::read_to_string(root().join("Cargo.lock")).expect("Cargo.lock");
    let version = lock
        .split("[[package]]")
        .find(|p| p.contains("name = \"libm\""))
        .and_then(|p| p.lines().find_map(|l| l.strip_prefix("version = ")))
        .map(|v| v.trim_matches('"').to_string())
        .expect("libm in Cargo.lock");
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"lanes_probe\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
             [dependencies]\nlibm = \"={version}\"\n\n[workspace]\n"
        ),
    )
    .expect("probe Cargo.toml");
    let main = PROBE_MAIN.replace("GROUPS", &GROUPS.to_string());
    std::fs::write(dir.join("src/main.rs"), main).expect("probe main.rs");
    (dir, generated.emitted.simplified_ops().torque.fma)
}

fn build(dir: &Path) -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(&cargo)
        .args(["build", "--release", "--quiet"])
        .current_dir(dir)
        .env("RUSTFLAGS", "-C target-feature=+fma,+avx2")
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .status()
        .expect("cargo runs");
    assert!(status.success(), "the probe does not build");
    dir.join("target/release/lanes_probe")
}

/// The lines of the machine code of the function whose name holds `name`.
fn disassembly_of(exe: &Path, name: &str) -> Vec<String> {
    let out = Command::new("objdump")
        .args(["-d", "-C", "--no-show-raw-insn"])
        .arg(exe)
        .output()
        .expect("objdump runs");
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = Vec::new();
    let mut inside = false;
    for line in text.lines() {
        if line.ends_with(">:") {
            inside = line.contains(name);
        } else if inside {
            lines.push(line.to_string());
        }
    }
    lines
}

// a nested build of the Panda at opt-level 3 (about 14 minutes on 2 loaded cores): run it
// with `cargo test --release --test lanes_build -- --ignored`
#[test]
#[ignore = "heavy: a nested opt-level 3 build of the Panda with lanes"]
fn panda_lanes_are_the_scalar_bits_with_fma_and_packed() {
    if !host_has_fma() {
        return;
    }
    let (dir, pairs) = write_probe();
    let exe = build(&dir);
    let out = Command::new(&exe).output().expect("the probe runs");
    assert!(out.status.success(), "the probe failed");
    let stdout = String::from_utf8(out.stdout).expect("utf-8");
    let count = 3 * LANES + 1;
    assert!(
        stdout.contains(&format!("written {count} {count}\n")),
        "the slice drivers do not write every state"
    );
    let mut compared = 0;
    for line in stdout.lines().filter(|l| l.contains(" | ")) {
        let parts: Vec<&str> = line.split(" | ").collect();
        assert_eq!(parts.len(), 3, "probe line {line}");
        assert!(!parts[2].is_empty(), "{}: no scalar value", parts[0]);
        assert_eq!(
            parts[1], parts[2],
            "{}: a lane differs from the scalar bits",
            parts[0]
        );
        compared += 1;
    }
    assert_eq!(compared, GROUPS * LANES * 6 + 2 * count);
    // the fused pairs of the scalar body as packed fused multiply-adds on four lanes
    let code = disassembly_of(&exe, "probe_lanes_torque");
    let packed = code
        .iter()
        .filter(|l| {
            l.contains("vfmadd")
                || l.contains("vfmsub")
                || l.contains("vfnmadd")
                || l.contains("vfnmsub")
        })
        .filter(|l| l.contains("pd") && l.contains("ymm"))
        .count();
    assert!(
        packed >= pairs,
        "lanes::torque has {packed} packed fused multiply-adds for the scalar body's {pairs} pairs"
    );
}
