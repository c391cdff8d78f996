//! The root package builds as `no_std`, and the generated functions have no panicking path.
//!
//! How: a throw-away `#![no_std]` crate under `CARGO_TARGET_TMPDIR`, which defines its own
//! `#[panic_handler]` and exports one `#[no_mangle] extern "C"` wrapper per generated function
//! (every `pub fn` of every robot's module and submodules, read from the source this test's
//! own build script run generated), is compiled with `rustc` as an `rlib` against the root
//! package's rlib, the one cargo built for this test (so neither the generator nor the root
//! package is built again):
//!
//! - `no_std`: were `std` anywhere in the root package's dependency graph, the probe's
//!   `#[panic_handler]` would be a second `panic_impl` lang item and the build would fail;
//! - no panicking path: every panic in Rust goes through `core` (`core::panicking::*`,
//!   `panic_bounds_check`, `unwrap_failed`, `slice_*_fail`, …), which is in neither rlib, so
//!   a panicking path shows as a reference to such a symbol. `nm` lists the two rlibs'
//!   undefined symbols: none may be one. Then, from `objdump -t -r` of the probe's, the root
//!   package's and libm's object files, the code reachable from the wrappers (the generated
//!   functions, libm's `sincos`, `rem_pio2`, …) is followed through its relocations: no
//!   reachable symbol may be a panic (libm has panicking paths, in functions the generated
//!   code does not call).
//!
//! The generated functions are `#[inline]`, so their machine code is the probe's, compiled at
//! `opt-level = 1` as the workspace's release profile compiles the root package: a higher
//! level inlines and deletes more, which adds no panicking path to those this finds absent
//! (and compiles the 8 MB of generated source about twice as slowly).
//!
//! An rlib needs no linking, so no `eh_personality`, target or linker setup: this works on
//! any host with binutils. The probe is built with `panic = "abort"` as firmware is (and so
//! that the C wrappers need no abort-on-unwind guard). The test prints the machine-code size
//! of each generated function: the code reachable from its wrapper, libm aside.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The probe crate's directory (its source and its rlib).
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
                "#[no_mangle]\npub extern \"C\" fn {symbol}({}, probe_result: &mut {result}) {{\n    \
                 *probe_result = {module_path}::{function}({});\n}}\n",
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

/// The newest file of the test's own `deps` folder named `lib{crate_name}-<hash>.rlib`: the
/// rlib this test binary was linked with (cargo builds it before its tests, so no rlib of that
/// crate is older than the sources, and a newer one, from `cargo bench`, is built from them too).
fn workspace_rlib(crate_name: &str) -> PathBuf {
    workspace_rlibs(crate_name)
        .into_iter()
        .max_by_key(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok())
        .unwrap_or_else(|| panic!("no lib{crate_name}-*.rlib beside the test binary"))
}

/// Every `lib{crate_name}-<hash>.rlib` of the test's own `deps` folder.
fn workspace_rlibs(crate_name: &str) -> Vec<PathBuf> {
    let exe = std::env::current_exe().expect("the test binary's path");
    let deps = exe
        .parent()
        .expect("the test binary is in target/<profile>/deps");
    let prefix = format!("lib{crate_name}-");
    std::fs::read_dir(deps)
        .unwrap_or_else(|e| panic!("{}: {e}", deps.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.starts_with(&prefix) && name.ends_with(".rlib")
        })
        .collect()
}

/// Writes the probe crate and compiles it with `rustc` against the root package's rlib as
/// cargo built it for this test (the generated code is not compiled a second time); returns
/// the probe's rlib, the root package's and libm's.
fn build_probe() -> Probe {
    let dir = probe_dir();
    let dynsimp = workspace_rlib("dynsimp");
    let deps = dynsimp.parent().unwrap().to_path_buf();
    let mut lib = String::from(
        "//! Written by tests/no_std_build.rs: the generated functions behind C symbols.\n\
         #![no_std]\n\n\
         // The root package, as cargo built it: were std in its dependency graph, the panic\n\
         // handler below would be a duplicate `panic_impl` lang item.\n\
         extern crate dynsimp;\n\n\
         #[panic_handler]\nfn on_panic(_: &core::panic::PanicInfo) -> ! {\n    loop {}\n}\n\n",
    );
    for w in wrappers() {
        lib.push_str(&w.source);
        lib.push('\n');
    }
    write(&dir.join("lib.rs"), &lib);

    let start = Instant::now();
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let probe = dir.join("libno_std_probe.rlib");
    let output = Command::new(rustc)
        .args(["--edition", "2021", "--crate-type", "rlib"])
        .args(["--crate-name", "no_std_probe"])
        // as firmware is built; and so that the C wrappers need no abort-on-unwind guard
        // (`panic_cannot_unwind`) around the Rust calls they make
        .args(["-C", "panic=abort", "-C", "opt-level=1"])
        // machine code only, as cargo builds an rlib: binutils cannot read LLVM's bitcode
        .args(["-C", "embed-bitcode=no"])
        .arg("--extern")
        .arg(format!("dynsimp={}", dynsimp.display()))
        .arg("-L")
        .arg(format!("dependency={}", deps.display()))
        .arg("-o")
        .arg(&probe)
        .arg(dir.join("lib.rs"))
        .output()
        .expect("rustc runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "the no_std probe crate does not build:\n{stderr}"
    );
    eprintln!(
        "no_std probe built in {:.1} s against {}",
        start.elapsed().as_secs_f64(),
        dynsimp.display()
    );
    Probe {
        probe,
        dynsimp,
        libm: workspace_rlibs("libm"),
    }
}

struct Probe {
    probe: PathBuf,
    dynsimp: PathBuf,
    /// every build of libm beside the root package's rlib (the one it links is among them)
    libm: Vec<PathBuf>,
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

/// `nm` on the rlibs' object files (the `lib.rmeta` member is not one: its complaint on
/// stderr is ignored).
fn nm(rlibs: &[&Path], args: &[&str]) -> String {
    let output = Command::new("nm")
        .args(args)
        .args(rlibs)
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
    let Probe {
        probe,
        dynsimp,
        libm,
    } = build_probe();
    // the wrappers and the generated code they call
    let rlibs = [probe.as_path(), dynsimp.as_path()];

    // every wrapper is there, as code, and no panicking function is compiled in
    let defined = nm(&rlibs, &["--defined-only", "--print-size", "--demangle"]);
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

    // no reference to anything that panics, and nothing from std; what one object file of
    // the two rlibs takes from another is not looked at twice
    let defined_raw = nm(&rlibs, &["--defined-only"]);
    let own: BTreeSet<&str> = defined_raw
        .lines()
        .filter_map(|l| l.split_whitespace().last())
        .collect();
    let undefined = nm(&rlibs, &["--undefined-only"]);
    let demangled = nm(&rlibs, &["--undefined-only", "--demangle"]);
    let mut referenced: BTreeSet<String> = BTreeSet::new();
    for (raw, readable) in undefined.lines().zip(demangled.lines()) {
        if raw.ends_with(':') || raw.trim().is_empty() {
            continue; // the name of an archive member
        }
        let raw = raw.split_whitespace().last().unwrap_or("");
        if own.contains(raw) {
            continue;
        }
        let name = readable.split_whitespace().last().unwrap_or("");
        for name in [raw, name] {
            assert!(
                !is_panic(name),
                "a panicking path: the generated code references {name}"
            );
            assert!(
                !name.contains("std::") && !name.contains("3std"),
                "std is referenced: {name}"
            );
        }
        referenced.insert(name.to_string());
    }
    eprintln!(
        "undefined symbols of the probe and the root package: {}",
        referenced.into_iter().collect::<Vec<_>>().join(", ")
    );

    // libm's sin/cos included: nothing reachable from a wrapper, in the probe's code, the
    // root package's or libm's, refers to a panicking function (libm has some, in functions
    // we do not call)
    let mut code = Code::default();
    for rlib in rlibs
        .iter()
        .copied()
        .chain(libm.iter().map(PathBuf::as_path))
    {
        code.add(rlib);
    }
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
