//! The fused multiply-add path of the generated code (`kernel::mul_add`, compiled only when
//! the build targets FMA, as with `-C target-cpu=native`): built, used, and equal to the
//! default build's results.
//!
//! How: a throw-away binary under `CARGO_TARGET_TMPDIR` `include!`s `generated/puma560.rs`
//! (byte-identical to what the build script writes, see `generated_fresh`) and is built with
//! `RUSTFLAGS="-C target-feature=+fma"`. Its machine code must contain FMA instructions, and
//! the values it prints for every function of the top level and of `mod exact` at fixed
//! states must equal this test process's (built without FMA) to rounding: a product fused
//! into the sum that reads it rounds once instead of twice. Skipped (with a message) on a
//! host without FMA.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn probe_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("fma_probe")
}

const STATES: usize = 200;

/// The same deterministic states in the probe and here.
mod here {
    include!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fma_build_state.rs"
    ));
}

/// Every value the probe prints for state `k`, in its order.
fn values(k: usize) -> Vec<f64> {
    use dynsimp::puma560 as g;
    let (q, qd, qdd) = here::state(k);
    let mut out = Vec::new();
    for (m, h, t, (fm, fh)) in [
        (
            g::mass_matrix(&q),
            g::h_vector(&q, &qd),
            g::torque(&q, &qd, &qdd),
            g::mass_matrix_and_h_vector(&q, &qd),
        ),
        (
            g::exact::mass_matrix(&q),
            g::exact::h_vector(&q, &qd),
            g::exact::torque(&q, &qd, &qdd),
            g::exact::mass_matrix_and_h_vector(&q, &qd),
        ),
    ] {
        out.extend(m.iter().flatten());
        out.extend(h);
        out.extend(t);
        out.extend(fm.iter().flatten());
        out.extend(fh);
    }
    out
}

fn write_probe() -> PathBuf {
    let dir = probe_dir();
    std::fs::create_dir_all(dir.join("src")).expect("probe directory");
    let lock = std::fs::read_to_string(root().join("Cargo.lock")).expect("Cargo.lock");
    // the workspace's libm, so that the probe builds from the same sources
    let version = lock
        .split("[[package]]")
        .find(|p| p.contains("name = \"libm\""))
        .and_then(|p| p.lines().find_map(|l| l.strip_prefix("version = ")))
        .map(|v| v.trim_matches('"').to_string())
        .expect("libm in Cargo.lock");
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"fma_probe\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
             [dependencies]\nlibm = \"={version}\"\n\n[workspace]\n"
        ),
    )
    .expect("probe Cargo.toml");
    let generated = root().join("generated/puma560.rs");
    let state = root().join("tests/fma_build_state.rs");
    let main = format!(
        r#"#![allow(dead_code, unused_imports)]
mod g {{ include!({generated:?}); }}
include!({state:?});
fn main() {{
    for k in 0..{STATES} {{
        let (q, qd, qdd) = state(k);
        let mut out: Vec<f64> = Vec::new();
        for (m, h, t, (fm, fh)) in [
            (g::mass_matrix(&q), g::h_vector(&q, &qd), g::torque(&q, &qd, &qdd), g::mass_matrix_and_h_vector(&q, &qd)),
            (g::exact::mass_matrix(&q), g::exact::h_vector(&q, &qd), g::exact::torque(&q, &qd, &qdd), g::exact::mass_matrix_and_h_vector(&q, &qd)),
        ] {{
            out.extend(m.iter().flatten());
            out.extend(h);
            out.extend(t);
            out.extend(fm.iter().flatten());
            out.extend(fh);
        }}
        let line: Vec<String> = out.iter().map(|x| format!("{{:e}}", x)).collect();
        println!("{{}}", line.join(" "));
    }}
}}
"#
    );
    std::fs::write(dir.join("src/main.rs"), main).expect("probe main.rs");
    dir
}

#[test]
fn fma_build_uses_fma_and_agrees() {
    #[cfg(target_arch = "x86_64")]
    let has_fma = std::arch::is_x86_feature_detected!("fma");
    #[cfg(not(target_arch = "x86_64"))]
    let has_fma = false;
    if !has_fma {
        eprintln!("skipped: this host has no x86-64 FMA");
        return;
    }
    let dir = write_probe();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(&cargo)
        .args(["build", "--release", "--quiet"])
        .current_dir(&dir)
        .env("RUSTFLAGS", "-C target-feature=+fma")
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .status()
        .expect("cargo runs");
    assert!(status.success(), "the FMA probe does not build");
    let exe = dir.join("target/release/fma_probe");
    let asm = Command::new("objdump")
        .args(["-d", "--no-show-raw-insn"])
        .arg(&exe)
        .output()
        .expect("objdump runs");
    let text = String::from_utf8_lossy(&asm.stdout);
    let fmas = text
        .lines()
        .filter(|l| l.contains("vfmadd") || l.contains("vfmsub") || l.contains("vfnm"))
        .count();
    eprintln!("FMA instructions in the probe: {fmas}");
    assert!(
        fmas > 100,
        "only {fmas} FMA instructions: mul_add did not compile to FMA"
    );
    let out = Command::new(&exe).output().expect("the probe runs");
    assert!(out.status.success(), "the probe failed");
    let stdout = String::from_utf8(out.stdout).expect("utf-8");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), STATES);
    let mut worst = 0.0f64;
    let mut differing = 0usize;
    for (k, line) in lines.iter().enumerate() {
        let fma: Vec<f64> = line
            .split(' ')
            .map(|x| x.parse().expect("a number"))
            .collect();
        let plain = values(k);
        assert_eq!(fma.len(), plain.len());
        let scale = plain.iter().fold(1.0f64, |a, x| a.max(x.abs()));
        for (a, b) in fma.iter().zip(&plain) {
            let d = (a - b).abs() / scale;
            worst = worst.max(d);
            differing += usize::from(a != b);
            assert!(d <= 1e-13, "state {k}: FMA build {a} vs default build {b}");
        }
    }
    eprintln!("FMA vs default build: {differing} values differ, worst {worst:.2e} relative");
    // with ~60 % of the products fused, some results must round differently
    assert!(differing > 0, "no value differs: the probe did not use FMA");
}
