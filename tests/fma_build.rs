//! The fused multiply-add path of the generated code (the kernel's `mul_add`, and `sincos_all`
//! four lanes at a time, compiled only when the build targets FMA and AVX2, as with
//! `-C target-cpu=native`): built, used, and equal to the default build's results.
//!
//! How: a throw-away binary under `CARGO_TARGET_TMPDIR` reads `generated/puma560/` as a module
//! (byte-identical to what the build script writes, see `generated_fresh`) and is built with
//! `RUSTFLAGS="-C target-feature=+fma,+avx2"`. Its machine code must contain FMA instructions,
//! scalar and 256-bit, and the values it prints for every function of the top level and of
//! `mod exact` at fixed states must equal this test process's (built without FMA) to
//! rounding: a product fused into the sum that reads it rounds once instead of twice. It also
//! prints the kernel's `sincos_all` and scalar `sincos` of the same angles: the lanes must be
//! the scalar form's bits, and both within an ulp of std's sin and cos. Skipped (with a
//! message) on a host without FMA and AVX2.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn probe_dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(name)
}

const STATES: usize = 200;
/// Sets of seven angles for the kernel check (two lanes of four, the second one short).
const ANGLE_SETS: usize = 20_000;

/// The same deterministic states in the probe and here.
mod here {
    include!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/common/fma_state.rs"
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

/// The probe crate `name`: `generated` included as `g`, printing the values of `values` at
/// every state; with `kernel_check`, also the kernel's source as `kernel` and its lines for
/// `check_kernel`, and without, `#![forbid(unsafe_code)]` on top.
fn write_probe(name: &str, generated: &Path, kernel_check: bool) -> PathBuf {
    let dir = probe_dir(name);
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
            "[package]\nname = \"{name}\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
             [dependencies]\nlibm = \"={version}\"\n\n[workspace]\n"
        ),
    )
    .expect("probe Cargo.toml");
    let state = root().join("tests/common/fma_state.rs");
    let kernel = root().join("codegen/src/emit/sincos_kernel.rs");
    let (header, kernel_mod, kernel_lines) = if kernel_check {
        (
            String::new(),
            format!("#[path = {kernel:?}]\nmod kernel;"),
            format!(
                r#"    for k in 0..{ANGLE_SETS} {{
        let x = angles(k);
        let (s, c) = kernel::sincos_all(x);
        let scalar: Vec<String> = x.iter().map(|&v| {{ let (s, c) = kernel::sincos(v); format!("{{:x}} {{:x}}", s.to_bits(), c.to_bits()) }}).collect();
        let all: Vec<String> = s.iter().zip(&c).map(|(s, c)| format!("{{:x}} {{:x}}", s.to_bits(), c.to_bits())).collect();
        println!("kernel {{}} | {{}}", all.join(" "), scalar.join(" "));
        let x = x.map(|v| v as f32);
        let (s, c) = kernel::sincosf_all(x);
        let scalar: Vec<String> = x.iter().map(|&v| {{ let (s, c) = kernel::sincosf(v); format!("{{:x}} {{:x}}", s.to_bits(), c.to_bits()) }}).collect();
        let all: Vec<String> = s.iter().zip(&c).map(|(s, c)| format!("{{:x}} {{:x}}", s.to_bits(), c.to_bits())).collect();
        println!("kernelf {{}} | {{}}", all.join(" "), scalar.join(" "));
    }}"#
            ),
        )
    } else {
        (
            "#![forbid(unsafe_code)]".to_string(),
            String::new(),
            String::new(),
        )
    };
    let main = format!(
        r#"{header}
#![allow(dead_code, unused_imports)]
#[path = {generated:?}]
mod g;
{kernel_mod}
include!({state:?});
fn main() {{
{kernel_lines}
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

/// The probe built for FMA and AVX2, in its own target directory: its executable.
fn build_probe(dir: PathBuf) -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(&cargo)
        .args(["build", "--release", "--quiet"])
        .current_dir(&dir)
        .env("RUSTFLAGS", "-C target-feature=+fma,+avx2")
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .status()
        .expect("cargo runs");
    let name = dir.file_name().expect("a name").to_owned();
    assert!(status.success(), "the probe {name:?} does not build");
    dir.join("target/release").join(name)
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

/// The probe's lines of model values, parsed.
fn probe_values(exe: &Path) -> (Vec<Vec<f64>>, String) {
    let out = Command::new(exe).output().expect("the probe runs");
    assert!(out.status.success(), "the probe failed");
    let stdout = String::from_utf8(out.stdout).expect("utf-8");
    let values = stdout
        .lines()
        .filter(|l| !l.starts_with("kernel"))
        .map(|l| l.split(' ').map(|x| x.parse().expect("a number")).collect())
        .collect();
    (values, stdout)
}

#[test]
fn fma_build_uses_fma_and_agrees() {
    if !host_has_fma() {
        return;
    }
    let exe = build_probe(write_probe(
        "fma_probe",
        &root().join("generated/puma560/mod.rs"),
        true,
    ));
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
    let wide = text
        .lines()
        .filter(|l| l.contains("vfmadd") && l.contains("%ymm"))
        .count();
    assert!(
        wide > 0,
        "no 256-bit FMA instruction: sincos_all did not take its AVX2 form"
    );
    let (lines, stdout) = probe_values(&exe);
    let kernel_lines: Vec<&str> = stdout.lines().filter(|l| l.starts_with("kernel")).collect();
    check_kernel(&kernel_lines);
    assert_eq!(lines.len(), STATES);
    let mut worst = 0.0f64;
    let mut differing = 0usize;
    for (k, fma) in lines.iter().enumerate() {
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

/// `Builder::fma(false)` output built for FMA and AVX2 under `#![forbid(unsafe_code)]`: it
/// compiles (no `unsafe` left, intrinsics or not), and every value is the default build's,
/// bit for bit (nothing fused, the portable kernel).
#[test]
fn no_fma_output_is_safe_and_the_same_bits_in_an_fma_build() {
    if !host_has_fma() {
        return;
    }
    let generated = dynsimp_codegen::Builder::new(root().join("robots/puma560.toml"))
        .cargo_metadata(false)
        .fma(false)
        .generate_code()
        .expect("puma560 generates");
    let dir = probe_dir("no_fma_probe");
    std::fs::create_dir_all(&dir).expect("probe directory");
    let file = dir.join("puma560_no_fma.rs");
    std::fs::write(&file, &generated.emitted.code).expect("generated file");
    let exe = build_probe(write_probe("no_fma_probe", &file, false));
    let (lines, _) = probe_values(&exe);
    assert_eq!(lines.len(), STATES);
    for (k, line) in lines.iter().enumerate() {
        let plain = values(k);
        assert_eq!(line.len(), plain.len());
        for (a, b) in line.iter().zip(&plain) {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "state {k}: {a:e} against the default {b:e}"
            );
        }
    }
}

/// The probe's `sincos_all` and `sincosf_all` lanes against its scalar `sincos` and
/// `sincosf` (the same bits) and against std (within one ulp of the reference plus the
/// reduction's absolute term, as in `codegen/tests/sincos_kernel.rs`; in `f32` the reference
/// is std's `f64` value rounded to `f32`).
fn check_kernel(lines: &[&str]) {
    assert_eq!(lines.len(), 2 * ANGLE_SETS);
    let ulp = |v: f64, f32: bool| {
        if f32 {
            let a = (v as f32).abs().max(f32::MIN_POSITIVE);
            f64::from(f32::from_bits(a.to_bits() + 1) - a)
        } else {
            let a = v.abs().max(f64::MIN_POSITIVE);
            f64::from_bits(a.to_bits() + 1) - a
        }
    };
    let mut worst = [0.0f64; 2];
    for (n, line) in lines.iter().enumerate() {
        let k = n / 2;
        let f32 = line.starts_with("kernelf ");
        let (all, scalar) = line
            .split_once(' ')
            .and_then(|(_, rest)| rest.split_once(" | "))
            .expect("two halves");
        assert_eq!(
            all, scalar,
            "set {k}: the array form differs from the scalar form"
        );
        let value = |w: &str| {
            let b = u64::from_str_radix(w, 16).expect("hex bits");
            if f32 {
                f64::from(f32::from_bits(b as u32))
            } else {
                f64::from_bits(b)
            }
        };
        let words: Vec<f64> = all.split(' ').map(value).collect();
        for (&x, sc) in here::angles(k).iter().zip(words.chunks(2)) {
            let (x, tiny) = if f32 {
                (f64::from(x as f32), 1e-9)
            } else {
                (x, 1e-25)
            };
            for (got, exact) in [(sc[0], x.sin()), (sc[1], x.cos())] {
                let want = if f32 { f64::from(exact as f32) } else { exact };
                let err = (got - want).abs();
                let w = &mut worst[usize::from(f32)];
                *w = w.max(err / ulp(want, f32));
                assert!(
                    err <= ulp(want, f32) + tiny,
                    "sin/cos of {x:e} (f32: {f32}): {got:e} against std {want:e}"
                );
            }
        }
    }
    eprintln!(
        "FMA build kernel: {ANGLE_SETS} × 7 angles, worst {:.3} ulp (f64), {:.3} ulp (f32) against std",
        worst[0], worst[1]
    );
}
