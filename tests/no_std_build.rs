//! The root package builds as `no_std`, and the generated functions have no panicking path.
//!
//! How: a throw-away crate under `CARGO_TARGET_TMPDIR` compiles the root package's `src/lib.rs`
//! as its module `dynsimp` (with `OUT_DIR` pointing at the modules this test's own build script
//! run generated, so the generator is neither built nor run again), depends on `libm` as the
//! root package does, is itself `#![no_std]`, defines its own `#[panic_handler]`, and exports
//! one `#[no_mangle] extern "C"` wrapper per generated function (every `pub fn` of every
//! robot's module and submodules, read from the generated source). It is built in release as
//! an `rlib`:
//!
//! - `no_std`: were `std` anywhere in the dependency graph, the crate's `#[panic_handler]`
//!   would be a second `panic_impl` lang item and the build would fail;
//! - no panicking path: every panic in Rust goes through `core` (`core::panicking::*`,
//!   `panic_bounds_check`, `unwrap_failed`, `slice_*_fail`, …), which is not in the rlib, so a
//!   panicking path shows as a reference to such a symbol. `nm` lists the rlib's undefined
//!   symbols: none may be one. Then, from `objdump -t -r` of the probe's and libm's object
//!   files, the code reachable from the wrappers (the generated functions, libm's `sincos`,
//!   `rem_pio2`, …) is followed through its relocations: no reachable symbol may be a panic
//!   (libm has panicking paths, in functions the generated code does not call).
//!
//! An rlib needs no linking, so no `eh_personality`, target or linker setup: this works on
//! any host with binutils. The probe is built with `panic = "abort"` as firmware is (and so
//! that the C wrappers need no abort-on-unwind guard). The test prints the machine-code size
//! of each generated function: the code reachable from its wrapper, libm aside.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The probe crate's directory; its target dir is `<dir>/target`, apart from the workspace's
/// so that the build does not wait for the lock the running `cargo test` holds.
fn probe_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("no_std_probe")
}

/// One exported wrapper: its symbol, the generated function it calls, its source.
struct Wrapper {
    robot: String,
    /// `""` for the robot's top-level functions, else the submodule (`full`, `f32`, …).
    module: String,
    function: String,
    symbol: String,
    source: String,
}

/// The modules the build script generated: the `pub mod NAME {` lines of its `robots.rs`.
fn robots() -> Vec<String> {
    let path = Path::new(env!("OUT_DIR")).join("robots.rs");
    let index =
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    index
        .lines()
        .filter_map(|l| l.strip_prefix("pub mod ")?.strip_suffix(" {"))
        .map(str::to_string)
        .collect()
}

/// Every `pub fn` of a generated module, top level and one submodule deep, as
/// `(submodule, name, parameters, result type)`, read from the prettyplease-formatted source
/// (so that the probe covers whatever the emitter emits). The single file is the top level,
/// then `mod kernel { … }` and each `pub mod NAME { … }` in turn, each module's text (its
/// file in `generated/`) at the left margin.
fn signatures(code: &str) -> Vec<(String, String, String, String)> {
    let mut out = Vec::new();
    let mut module = String::new();
    let mut lines = code.lines();
    while let Some(line) = lines.next() {
        if line == "mod kernel {" {
            module = "kernel".to_string();
            continue;
        }
        if let Some(name) = line
            .strip_prefix("pub mod ")
            .and_then(|l| l.strip_suffix(" {"))
        {
            module = name.to_string();
            continue;
        }
        if module == "kernel" || !line.starts_with("pub fn ") {
            continue;
        }
        let trimmed = line;
        // a long signature spans lines: up to the body's `{`
        let mut signature = trimmed.to_string();
        while !signature.ends_with('{') {
            signature.push(' ');
            signature.push_str(lines.next().expect("the signature ends").trim());
        }
        let signature = signature
            .replace("( ", "(")
            .replace(", )", ")")
            .replace(",)", ")");
        let rest = &signature["pub fn ".len()..];
        let (name, rest) = rest.split_once('(').expect("pub fn name(");
        let (params, rest) = rest.split_once(") -> ").expect("a result");
        let result = rest.strip_suffix('{').expect("a body").trim();
        out.push((
            module.clone(),
            name.to_string(),
            params.to_string(),
            result.to_string(),
        ));
    }
    out
}

/// Qualifies the names a signature uses: `&Params` → `&dynsimp::robot::module::Params`,
/// `[f32; DOF]` → `[f32; dynsimp::robot::module::DOF]`, `super::DOF` → `dynsimp::robot::DOF`;
/// the prelude's `Option` stays as it is.
fn qualify(ty: &str, robot: &str, module_path: &str) -> String {
    let ty = ty.replace("super::", &format!("dynsimp::{robot}::"));
    let mut out = String::new();
    let mut previous = ' ';
    for (i, c) in ty.char_indices() {
        let in_path = previous.is_alphanumeric() || previous == '_' || previous == ':';
        let prelude = ty[i..].starts_with("Option<");
        if c.is_ascii_uppercase() && !in_path && !prelude {
            out.push_str(module_path);
            out.push_str("::");
        }
        out.push(c);
        previous = c;
    }
    out
}

fn wrappers() -> Vec<Wrapper> {
    let mut out = Vec::new();
    for robot in robots() {
        let path = Path::new(env!("OUT_DIR")).join(format!("{robot}.rs"));
        let code =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for (module, function, params, result) in signatures(&code) {
            let module_path = if module.is_empty() {
                format!("dynsimp::{robot}")
            } else {
                format!("dynsimp::{robot}::{module}")
            };
            let names: Vec<&str> = params
                .split(", ")
                .map(|p| p.split_once(':').expect("name: type").0.trim())
                .collect();
            let decl: Vec<String> = params
                .split(", ")
                .map(|p| {
                    let (name, ty) = p.split_once(':').unwrap();
                    format!(
                        "{}: {}",
                        name.trim(),
                        qualify(ty.trim(), &robot, &module_path)
                    )
                })
                .collect();
            let result = qualify(&result, &robot, &module_path);
            let variant = if module.is_empty() {
                "top"
            } else {
                module.as_str()
            };
            let symbol = format!("probe_{robot}_{variant}_{function}");
            let source = format!(
                "#[no_mangle]\npub extern \"C\" fn {symbol}({}, out: &mut {result}) {{\n    \
                 *out = {module_path}::{function}({});\n}}\n",
                decl.join(", "),
                names.join(", ")
            );
            out.push(Wrapper {
                robot: robot.clone(),
                module,
                function,
                symbol,
                source,
            });
        }
    }
    out
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

/// Writes the probe crate and builds it in release; returns its rlib and libm's.
fn build_probe() -> Probe {
    let dir = probe_dir();
    let manifest = String::from(
        r#"# written by tests/no_std_build.rs
[package]
name = "no-std-probe"
version = "0.0.0"
edition = "2021"
publish = false

[lib]
path = "lib.rs"
crate-type = ["rlib"]

[dependencies]
# the root package's only dependency
libm = "0.2"

[profile.release]
debug = false
# as firmware is built; and so that the C wrappers need no abort-on-unwind guard
# (`panic_cannot_unwind`) around the Rust calls they make
panic = "abort"

[workspace]
"#,
    );
    let mut lib = String::from(
        "//! Written by tests/no_std_build.rs: the generated functions behind C symbols.\n\
         #![no_std]\n\n\
         // Would be a duplicate `panic_impl` lang item if std were linked in.\n\
         #[panic_handler]\nfn on_panic(_: &core::panic::PanicInfo) -> ! {\n    loop {}\n}\n\n",
    );
    // the root package's library, as a module: its `#![no_std]` is the probe's own
    lib.push_str(&format!(
        "#[path = {:?}]\n#[allow(unused_attributes, clippy::all)]\npub mod dynsimp;\n\n",
        root().join("src/lib.rs").display().to_string()
    ));
    for w in wrappers() {
        lib.push_str(&w.source);
        lib.push('\n');
    }
    write(&dir.join("Cargo.toml"), &manifest);
    write(&dir.join("lib.rs"), &lib);
    // the workspace's lock file: the same dependency versions, nothing to resolve anew
    std::fs::copy(root().join("Cargo.lock"), dir.join("Cargo.lock")).expect("Cargo.lock copied");

    let start = Instant::now();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(cargo)
        .args([
            "build",
            "--release",
            "--lib",
            "--message-format=json-render-diagnostics",
            "--manifest-path",
        ])
        .arg(dir.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(dir.join("target"))
        .env_remove("CARGO_TARGET_DIR")
        // read by `src/lib.rs`'s `include!(concat!(env!("OUT_DIR"), …))`
        .env("OUT_DIR", env!("OUT_DIR"))
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .output()
        .expect("cargo runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "the no_std probe crate does not build:\n{stderr}"
    );
    eprintln!(
        "no_std probe built in {:.1} s",
        start.elapsed().as_secs_f64()
    );
    let messages = String::from_utf8_lossy(&output.stdout);
    let rlib = |package: &str| -> PathBuf {
        artifact(&messages, package)
            .unwrap_or_else(|| panic!("no rlib of {package} among cargo's artifacts:\n{messages}"))
    };
    Probe {
        probe: rlib("no-std-probe"),
        libm: rlib("libm"),
    }
}

/// The rlib cargo reports for `package` (`--message-format=json`), read without a JSON
/// library: the `compiler-artifact` line of the package, its file ending in `.rlib`.
fn artifact(messages: &str, package: &str) -> Option<PathBuf> {
    messages
        .lines()
        .filter(|l| l.contains("\"reason\":\"compiler-artifact\""))
        .filter(|l| {
            l.contains(&format!("\"name\":\"{}\"", package.replace('-', "_")))
                || l.contains(&format!("\"name\":\"{package}\""))
        })
        .find_map(|l| {
            let end = l.find(".rlib\"")? + ".rlib".len();
            let start = l[..end].rfind('"')? + 1;
            Some(PathBuf::from(&l[start..end]))
        })
}

struct Probe {
    probe: PathBuf,
    libm: PathBuf,
}

/// The code of the object files of some rlibs, as a graph: one node per code section (with
/// `-ffunction-sections`, one per function; functions LLVM merged are aliases in one section),
/// its edges the symbols its relocations name (calls, addresses taken), read from
/// `objdump -t` (which section defines a symbol) and `objdump -r` (relocations by section).
#[derive(Default)]
struct Code {
    /// code section → the sections or undefined symbols it refers to
    edges: BTreeMap<String, BTreeSet<String>>,
    /// defined symbol → its section
    section_of: BTreeMap<String, String>,
    /// code section → its size in bytes (that of the function it holds)
    size: BTreeMap<String, u64>,
}

impl Code {
    fn add(&mut self, rlib: &Path) {
        let objdump = |flags: &str| {
            let output = Command::new("objdump")
                .arg(flags)
                .arg(rlib)
                .output()
                .expect("`objdump` (binutils) runs");
            String::from_utf8_lossy(&output.stdout).into_owned()
        };
        // `0000000000000000 g     F .text.probe_x\t00000000000000aa [.hidden] probe_y`
        for line in objdump("-t").lines() {
            let Some((left, right)) = line.split_once('\t') else {
                continue;
            };
            let (Some(section), Some(name)) = (
                left.split_whitespace().last(),
                right.split_whitespace().last(),
            ) else {
                continue;
            };
            if section != "*UND*" {
                self.section_of
                    .insert(name.to_string(), section.to_string());
                let bytes = right
                    .split_whitespace()
                    .next()
                    .and_then(|h| u64::from_str_radix(h, 16).ok());
                let entry = self.size.entry(section.to_string()).or_default();
                *entry = (*entry).max(bytes.unwrap_or(0));
            }
        }
        // the relocation records of each code section (`objdump -r`: what `-dr` would show
        // between the instructions, without disassembling megabytes of code)
        let mut current: Option<String> = None;
        for line in objdump("-r").lines() {
            // `RELOCATION RECORDS FOR [.text._ZN4libm4math6sincos6sincos17h…E]:`
            if let Some(section) = line
                .strip_prefix("RELOCATION RECORDS FOR [")
                .and_then(|l| l.strip_suffix("]:"))
            {
                current = section.starts_with(".text").then(|| section.to_string());
                if let Some(section) = &current {
                    self.edges.entry(section.clone()).or_default();
                }
                continue;
            }
            // `0000000000000013 R_X86_64_PLT32    _ZN4libm…E-0x0000000000000004`
            let mut tokens = line.split_whitespace();
            let (Some(offset), Some(kind), Some(target)) =
                (tokens.next(), tokens.next(), tokens.next())
            else {
                continue;
            };
            if !offset.chars().all(|c| c.is_ascii_hexdigit()) || !kind.starts_with("R_") {
                continue;
            }
            let target = target.split(['+', '-']).next().unwrap_or(target);
            if let Some(section) = &current {
                self.edges
                    .get_mut(section)
                    .unwrap()
                    .insert(target.to_string());
            }
        }
    }

    /// The node a symbol or section name stands for.
    fn node(&self, name: &str) -> String {
        self.section_of
            .get(name)
            .cloned()
            .unwrap_or_else(|| name.to_string())
    }

    /// Every node reachable from the sections of `roots`.
    fn reachable(&self, roots: &[String]) -> BTreeSet<String> {
        let mut reached = BTreeSet::new();
        let mut todo: Vec<String> = roots.iter().map(|r| self.node(r)).collect();
        while let Some(node) = todo.pop() {
            if reached.insert(node.clone()) {
                for target in self.edges.get(&node).into_iter().flatten() {
                    todo.push(self.node(target));
                }
            }
        }
        reached
    }
}

/// `nm` on the rlib's object files (the `lib.rmeta` member is not one: its complaint on
/// stderr is ignored).
fn nm(rlib: &Path, args: &[&str]) -> String {
    let output = Command::new("nm")
        .args(args)
        .arg(rlib)
        .output()
        .expect("`nm` (binutils) runs");
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn is_panic(symbol: &str) -> bool {
    let s = symbol.to_ascii_lowercase();
    [
        "panic",
        "unwind",
        "unwrap_failed",
        "expect_failed",
        "_fail",
        "begin_unwind",
        "abort",
    ]
    .iter()
    .any(|p| s.contains(p))
}

#[test]
fn root_package_is_no_std_and_generated_code_cannot_panic() {
    let Probe { probe: rlib, libm } = build_probe();

    // every wrapper is there, as code, and no panicking function is compiled in
    let defined = nm(&rlib, &["--defined-only", "--print-size", "--demangle"]);
    let mut size: BTreeMap<String, u64> = BTreeMap::new();
    for line in defined.lines() {
        let fields: Vec<&str> = line.splitn(4, ' ').collect();
        let [_, hex, _kind, name] = fields[..] else {
            continue;
        };
        let Ok(bytes) = u64::from_str_radix(hex, 16) else {
            continue;
        };
        // `dynsimp::puma560::full::torque::h0123…` → `dynsimp::puma560::full::torque`
        let name = match name.rsplit_once("::h") {
            Some((path, hash)) if hash.chars().all(|c| c.is_ascii_hexdigit()) => path,
            _ => name,
        };
        *size.entry(name.to_string()).or_default() += bytes;
        // the panic handler itself is ours (`rust_begin_unwind`), nothing else may be
        if !name.ends_with("rust_begin_unwind") && name != "on_panic" {
            assert!(
                !is_panic(name),
                "a panicking function is compiled in: {name}"
            );
        }
    }
    for w in wrappers() {
        assert!(
            size.contains_key(&w.symbol),
            "{} not in the rlib:\n{defined}",
            w.symbol
        );
    }

    // no reference to anything that panics, and nothing from std
    let undefined = nm(&rlib, &["--undefined-only"]);
    let demangled = nm(&rlib, &["--undefined-only", "--demangle"]);
    let referenced: Vec<&str> = undefined.lines().chain(demangled.lines()).collect();
    for line in &referenced {
        if line.ends_with(':') {
            continue; // the name of an archive member
        }
        let name = line.split_whitespace().last().unwrap_or("");
        assert!(
            !is_panic(name),
            "a panicking path: the generated code references {name}"
        );
        assert!(
            !name.contains("std::") && !name.contains("3std"),
            "std is referenced: {name}"
        );
    }
    eprintln!(
        "undefined symbols of the probe: {}",
        demangled
            .lines()
            .filter(|l| !l.ends_with(':'))
            .filter_map(|l| l.split_whitespace().last())
            .collect::<Vec<_>>()
            .join(", ")
    );

    // libm's sin/cos included: nothing reachable from a wrapper, in the probe's code or in
    // libm's, refers to a panicking function (libm has some, in functions we do not call)
    let mut code = Code::default();
    code.add(&rlib);
    code.add(&libm);
    let roots: Vec<String> = wrappers().into_iter().map(|w| w.symbol).collect();
    for root in &roots {
        assert!(code.section_of.contains_key(root), "objdump sees {root}");
    }
    let reached = code.reachable(&roots);
    for node in &reached {
        // a section is named after its function (`.text._ZN…`), an undefined symbol is itself;
        // the symbols defined in a reached section (aliases included) are checked too
        let aliases = code
            .section_of
            .iter()
            .filter(|(_, s)| *s == node)
            .map(|(n, _)| n);
        for name in std::iter::once(node).chain(aliases) {
            assert!(
                !is_panic(name),
                "a panicking path: {name} is reachable from the generated code"
            );
        }
    }
    let functions: Vec<&str> = reached
        .iter()
        .filter_map(|n| n.strip_prefix(".text."))
        .filter(|n| !n.starts_with("probe_"))
        .collect();
    let libm_functions: Vec<&str> = functions
        .iter()
        .copied()
        .filter(|f| f.contains("4libm"))
        .collect();
    let external: Vec<&String> = reached
        .iter()
        .filter(|n| !code.edges.contains_key(*n) && !n.starts_with('.'))
        .collect();
    eprintln!(
        "reachable from the {} wrappers: {} functions, of which libm's {}; and {external:?}",
        roots.len(),
        functions.len(),
        libm_functions.join(", ")
    );
    assert!(
        libm_functions.iter().any(|f| f.contains("sincos")),
        "libm's sincos is among them: the reachability analysis saw the calls"
    );

    // machine-code size of each generated function: the code reachable from its wrapper,
    // libm aside (the wrapper, the function if it was not inlined into it, …)
    eprintln!("machine code (bytes, libm's sincos not counted):");
    let mut table: BTreeMap<(String, String), Vec<String>> = BTreeMap::new();
    for w in wrappers() {
        let bytes: u64 = code
            .reachable(std::slice::from_ref(&w.symbol))
            .iter()
            .filter(|n| n.starts_with(".text.") && !n.contains("4libm"))
            .map(|n| code.size.get(n).copied().unwrap_or(0))
            .sum();
        table
            .entry((w.robot.clone(), w.module.clone()))
            .or_default()
            .push(format!("{} {bytes}", w.function));
    }
    for ((robot, module), sizes) in table {
        let module = if module.is_empty() {
            "(top level)".to_string()
        } else {
            module
        };
        eprintln!("  {robot} {module:<12} {}", sizes.join(", "));
    }
    let rest: Vec<String> = size
        .iter()
        .filter(|(name, _)| !name.starts_with("probe_") && !name.starts_with("dynsimp::"))
        .map(|(name, bytes)| format!("{name} ({bytes})"))
        .collect();
    eprintln!("  other symbols: {}", rest.join(", "));
}
