//! The `build.rs` API, in the style of prost-build: a builder, output in `OUT_DIR` written
//! atomically, `cargo:rerun-if-changed` for every input, typed errors.
//!
//! ```no_run
//! // in build.rs of a controller crate
//! if let Err(e) = dynsimp_codegen::Builder::new("robots/kuka_kr500_2mt.toml")
//!     .kt(0.03)
//!     .kp(0.01)
//!     .generate()
//! {
//!     eprintln!("error: {e}");
//!     std::process::exit(1);
//! }
//! ```
//! and in the crate: `include!(concat!(env!("OUT_DIR"), "/kuka_kr500_2mt.rs"));`

use std::path::{Path, PathBuf};

use crate::emit::{ErrorBudget, Form};
use crate::error::Error;
use crate::harmonic::Split;
pub use crate::pipeline::{Generated, Options, FULL_MODEL_TERM_LIMIT};
use crate::robot;
use crate::simplify::Reference;

/// Configures one generation: the [`Options`] (their defaults documented there) and where
/// the module goes.
#[derive(Debug, Clone)]
pub struct Builder {
    robot: PathBuf,
    options: Options,
    out_dir: Option<PathBuf>,
    cargo_metadata: bool,
}

impl Builder {
    /// The robot file at `robot` with the default [`Options`].
    pub fn new(robot: impl AsRef<Path>) -> Builder {
        Builder {
            robot: robot.as_ref().to_path_buf(),
            options: Options::default(),
            out_dir: None,
            cargo_metadata: true,
        }
    }

    /// All the options at once.
    pub fn options(mut self, options: Options) -> Builder {
        self.options = options;
        self
    }

    /// Step 2 threshold `k_t` (Eq. 16), a fraction: 0.03 is 3 %.
    pub fn kt(mut self, kt: f64) -> Builder {
        self.options.kt = kt;
        self
    }

    /// Step 3 threshold `k_p` (Eq. 17), a fraction.
    pub fn kp(mut self, kp: f64) -> Builder {
        self.options.kp = kp;
        self
    }

    /// The map `g` of Eq. (16) (default: max).
    pub fn g(mut self, g: Reference) -> Builder {
        self.options.g = g;
        self
    }

    /// What one term of `H` holds (see [`Split`]).
    pub fn split(mut self, split: Split) -> Builder {
        self.options.split = split;
        self
    }

    /// Simplify over a named box of the robot file instead of its workspace.
    pub fn state_box(mut self, name: impl Into<String>) -> Builder {
        self.options.box_name = Some(name.into());
        self
    }

    /// Also emit the full harmonic model (`mod full`) and `coriolis_matrix`; off by default.
    /// Even when asked for, it is left out of a model with more than
    /// [`FULL_MODEL_TERM_LIMIT`] terms: beyond that its code is too large to compile
    /// comfortably, and `mod exact` (recursive) is the exact model anyway.
    pub fn full_model(mut self, yes: bool) -> Builder {
        self.options.full = yes;
        self
    }

    /// Also emit single-precision functions (`mod f32`); on by default.
    pub fn single_precision(mut self, yes: bool) -> Builder {
        self.options.f32 = yes;
        self
    }

    /// Fused multiply-adds (default: on), in the recursive form and in the sine/cosine
    /// kernel, which then also works four joints at a time in AVX2 registers. They take
    /// effect only where the crate is built for FMA and AVX2 (`-C target-cpu=native`, or
    /// `-C target-feature=+fma,+avx2`, on x86-64), through intrinsics in `unsafe` blocks of
    /// the generated `kernel` module. Off, the module has no intrinsics and no `unsafe` (for
    /// a crate under `#![forbid(unsafe_code)]`), and its results are the same bits on every
    /// target.
    pub fn fma(mut self, yes: bool) -> Builder {
        self.options.fma = yes;
        self
    }

    /// Also emit `mod lanes`: the top level's recursive functions over `lanes` states at
    /// once (structure of arrays: `q[j][l]` is joint `j` of state `l`), each lane bit for bit
    /// the scalar function, and slice drivers (`torque_batch`, …); off by default. 4 fills an
    /// AVX2 register with `f64`, 8 an AVX-512 one.
    pub fn lanes(mut self, lanes: usize) -> Builder {
        self.options.lanes = Some(lanes);
        self
    }

    /// The form of the top-level functions (default: auto).
    pub fn form(mut self, form: Form) -> Builder {
        self.options.form = form;
        self
    }

    /// Prune the recursive form to an error budget over the box: `torque` becomes the
    /// cheapest code found whose bound is proven within it, per joint (and `mass_matrix`,
    /// `h_vector` too where the budget gives theirs). E.g. `"1%".parse()?`: 1 % of each
    /// joint's largest |Γ_i| over the box; `"20"`: 20 N·m (N) at every joint.
    pub fn error_budget(mut self, budget: impl Into<ErrorBudget>) -> Builder {
        self.options.budget = Some(budget.into());
        self
    }

    /// Where to write (default: `$OUT_DIR`).
    pub fn out_dir(mut self, dir: impl AsRef<Path>) -> Builder {
        self.out_dir = Some(dir.as_ref().to_path_buf());
        self
    }

    /// Whether to print `cargo:rerun-if-changed` lines (on by default; off outside build
    /// scripts).
    pub fn cargo_metadata(mut self, yes: bool) -> Builder {
        self.cargo_metadata = yes;
        self
    }

    /// Runs the pipeline and returns the module's source without writing it.
    pub fn generate_code(&self) -> Result<Generated, Error> {
        crate::pipeline::generate(
            &self.robot,
            &self.options,
            crate::pipeline::ThresholdNames::BUILDER,
        )
    }

    /// Generates `<out_dir>/<robot name>.rs`, written to a temporary file and renamed so
    /// that no reader sees half a file; returns its path.
    pub fn generate(&self) -> Result<PathBuf, Error> {
        if self.cargo_metadata {
            println!("cargo:rerun-if-changed={}", self.robot.display());
        }
        let dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or_else(|| Error::Environment {
                    variable: "OUT_DIR",
                    reason: "not set: call from a build script or give Builder::out_dir".into(),
                })?,
        };
        let generated = self.generate_code()?;
        if self.cargo_metadata {
            for line in self.cargo_directives(&generated) {
                println!("{line}");
            }
        }
        let path = dir.join(format!("{}.rs", generated.name));
        crate::output::write_file(&path, generated.emitted.code.as_bytes())?;
        Ok(path)
    }

    /// What cargo is told after a generation: the URDF a robot file references is an input
    /// too, and each plausibility warning is shown as `warning: <file>: <field>: <text>`
    /// (cargo writes the `warning:` itself, so the note's own kind is left out).
    fn cargo_directives(&self, generated: &Generated) -> Vec<String> {
        let inputs = generated.inputs.iter().skip(1);
        let reruns = inputs.map(|input| format!("cargo:rerun-if-changed={}", input.path.display()));
        let warnings = generated
            .notes
            .iter()
            .filter(|n| n.kind == robot::NoteKind::Warning)
            .map(|n| {
                format!(
                    "cargo:warning={}: {}: {}",
                    self.robot.display(),
                    n.field,
                    n.text
                )
            });
        reruns.chain(warnings).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A PUMA 560 whose gravity is in cm/s², which the loader warns about.
    fn robot_with_a_warning(dir: &Path) -> PathBuf {
        let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/puma560.toml");
        let text = std::fs::read_to_string(source).expect("the PUMA 560 file");
        let line = "gravity = [0.0, 0.0, -9.81]";
        assert!(text.contains(line));
        let path = dir.join("puma560.toml");
        std::fs::write(&path, text.replace(line, "gravity = [0.0, 0.0, -981.0]")).unwrap();
        path
    }

    #[test]
    fn a_warning_reaches_cargo_once_with_its_file_and_field() {
        let dir = std::env::temp_dir().join(format!("dynsimp-builder-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let robot = robot_with_a_warning(&dir);
        let builder = Builder::new(&robot)
            .full_model(false)
            .single_precision(false);
        let generated = builder.generate_code().expect("the robot generates");
        let lines = builder.cargo_directives(&generated);
        std::fs::remove_dir_all(&dir).unwrap();

        let warnings: Vec<&String> = lines
            .iter()
            .filter(|l| l.starts_with("cargo:warning="))
            .collect();
        let notes: Vec<_> = generated
            .notes
            .iter()
            .filter(|n| n.kind == robot::NoteKind::Warning && n.field == "gravity")
            .collect();
        assert_eq!(notes.len(), 1, "{:?}", generated.notes);
        assert_eq!(warnings.len(), 1, "{lines:?}");
        let shown = warnings[0].trim_start_matches("cargo:warning=");
        // cargo prints `warning: ` before this text: it must not say so a second time
        assert!(!shown.contains("warning"), "{shown}");
        let file = robot.display().to_string();
        assert!(shown.starts_with(&format!("{file}: gravity: ")), "{shown}");
        assert!(shown.ends_with(&notes[0].text), "{shown}");
        assert!(notes[0].text.contains("981"), "{}", notes[0].text);
    }
}
