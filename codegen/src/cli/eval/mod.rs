//! `dynsimp eval ROBOT --states FILE`: the full model (in base parameters) at given states,
//! from the compiled graphs the generated code is lowered from: `M`, `H` and `τ` by
//! default, gravity, the Coriolis matrix, the tool Jacobian, the regressor `W` of `Γ = W χ`
//! and forward dynamics on request (`--fields`). The interface other tools cross-check the
//! model through.
//!
//! The states are read, evaluated and written a window at a time ([`WINDOW`] states), the
//! window's states spread over the cores and written in the order of the file: memory does
//! not grow with the number of states. An error stops the run at the state it names; the
//! windows before that state's have been written, nothing of its own (so a file of fewer
//! than [`WINDOW`] states gives all or nothing).

mod fields;
mod input;
mod records;

use std::io::{BufReader, Write};
use std::path::{Path, PathBuf};

use crate::pipeline::load_base_model;
use crate::Error;

use crate::emit::graph::Tape;
pub use fields::{Field, FIELDS};
use fields::{Model, Prepared, Shared};
use input::{Reader, Span};
pub use records::Format;
use records::Layout;

/// States per window.
pub const WINDOW: usize = 4096;
/// States per job inside a window: enough to keep a thread busy, few enough to share.
const JOB: usize = 128;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot description (TOML; see docs/robot-format.md).
    pub robot: PathBuf,
    /// The states: a JSON list `[{"q": […], "qd": […], "qdd": […], "tau": […]}, …]` or JSON
    /// Lines (one such object a line), radians (metres for prismatic joints), one value per
    /// joint; `qd` and `qdd` default to zeros, `tau` (for forward dynamics) to none.
    #[arg(long, value_name = "FILE")]
    pub states: PathBuf,
    #[arg(long, value_delimiter = ',', value_parser = field_name, help = fields::help())]
    pub fields: Vec<String>,
    /// The output: a JSON list (one state a line), JSON Lines, or CSV with a header.
    #[arg(long, value_enum, default_value = "json")]
    pub format: Format,
}

fn field_name(s: &str) -> Result<String, String> {
    if s == "all" || fields::field(s).is_some() {
        return Ok(s.to_string());
    }
    let known: Vec<&str> = FIELDS.iter().map(|f| f.name).collect();
    Err(format!(
        "no field `{s}`; the fields are {}, or `all`",
        known.join(", ")
    ))
}

/// The fields named, in that order without repeats; `all` stands for every field, no name
/// for the defaults.
fn chosen(names: &[String]) -> Vec<&'static Field> {
    let mut out: Vec<&'static Field> = Vec::new();
    let defaults = fields::defaults();
    let names = if names.is_empty() { &defaults } else { names };
    for name in names {
        let add: Vec<&'static Field> = if name == "all" {
            FIELDS.iter().collect()
        } else {
            fields::field(name).into_iter().collect()
        };
        for f in add {
            if !out.iter().any(|o| o.name == f.name) {
                out.push(f);
            }
        }
    }
    out
}

/// The model prepared for evaluating the chosen fields at many states.
pub struct Evaluation {
    dof: usize,
    fields: Vec<(&'static Field, Prepared)>,
    /// The shared graph's tape (see [`fields::Shared`]).
    shared: Tape,
}

impl Evaluation {
    /// Loads `robot` and prepares `names` (field names or `all`; an unknown one is an error).
    pub fn new(robot: &Path, names: &[String]) -> Result<Evaluation, Error> {
        if let Some(bad) = names.iter().find(|n| field_name(n).is_err()) {
            return Err(Error::Output(std::io::Error::other(
                field_name(bad).unwrap_err(),
            )));
        }
        let (robot_file, base) = load_base_model(robot)?;
        super::print_warnings(robot, &robot_file.notes);
        let model = Model {
            robot: &robot_file,
            base: &base,
        };
        let mut shared = Shared::new(&model);
        let fields = chosen(names)
            .into_iter()
            .map(|f| (f, (f.prepare)(&model, &mut shared)))
            .collect();
        Ok(Evaluation {
            dof: robot_file.dof(),
            fields,
            shared: shared.tape(),
        })
    }

    /// Reads the states of `input` (named `path` in errors), writes their values to `out`.
    /// One thread cuts the input into windows while the window before is evaluated.
    pub fn stream(
        &self,
        input: impl std::io::BufRead + Send,
        path: &Path,
        format: Format,
        out: &mut dyn Write,
    ) -> Result<(), Error> {
        let layout = Layout {
            fields: self
                .fields
                .iter()
                .map(|(f, p)| (f.name, &p.shape))
                .collect(),
            format,
        };
        let mut reader = Reader::new(input, path);
        let count = std::thread::scope(|scope| {
            // one window waiting while one is read and one evaluated: three at most
            let (sender, windows) = std::sync::mpsc::sync_channel::<Result<Window, Error>>(1);
            scope.spawn(move || loop {
                let mut w = Window::default();
                let read = reader.window(WINDOW, &mut w.text, &mut w.spans);
                let last = read.is_err() || w.spans.len() < WINDOW;
                // a send fails when the evaluation stopped at an error: nothing more to read
                if sender.send(read.map(|()| w)).is_err() || last {
                    break;
                }
            });
            let mut count = 0;
            for window in windows {
                let w = window?;
                self.window(path, &layout, count, &w, out)?;
                count += w.spans.len();
            }
            Ok::<usize, Error>(count)
        })?;
        if count == 0 {
            out.write_all(&layout.head()).map_err(Error::Output)?;
        }
        out.write_all(layout.tail(count)).map_err(Error::Output)
    }

    /// Evaluates and writes one window, whose first state is state `first`.
    fn window(
        &self,
        path: &Path,
        layout: &Layout,
        first: usize,
        w: &Window,
        out: &mut dyn Write,
    ) -> Result<(), Error> {
        let jobs: Vec<(usize, &[Span])> = w
            .spans
            .chunks(JOB)
            .enumerate()
            .map(|(j, job)| (first + j * JOB, job))
            .collect();
        let mut done = crate::parallel::map_in_order(&jobs, |&(first, job)| {
            self.job(path, layout, first, job, &w.text)
        });
        // a window is written whole or not at all
        if let Some(e) = done.iter_mut().find_map(|(_, e)| e.take()) {
            return Err(e);
        }
        if first == 0 {
            out.write_all(&layout.head()).map_err(Error::Output)?;
        }
        for (bytes, _) in done {
            out.write_all(&bytes).map_err(Error::Output)?;
        }
        Ok(())
    }

    /// The lines of the states `spans` (the first is state `first`), up to the first error.
    fn job(
        &self,
        path: &Path,
        layout: &Layout,
        first: usize,
        spans: &[Span],
        text: &[u8],
    ) -> (Vec<u8>, Option<Error>) {
        let mut out = Vec::new();
        let mut work = Vec::new();
        let mut shared = vec![0.0; self.shared.outputs()];
        let mut values: Vec<Vec<f64>> = self
            .fields
            .iter()
            .map(|(_, p)| vec![0.0; p.shape.len()])
            .collect();
        let mut present = vec![false; self.fields.len()];
        for (k, span) in spans.iter().enumerate() {
            let index = first + k;
            let state = match input::parse(path, index, span, &text[span.start..span.end], self.dof)
            {
                Ok(s) => s,
                Err(e) => return (out, Some(e)),
            };
            self.shared
                .eval_into(&state.q, &state.qd, &state.qdd, &mut work, &mut shared);
            for (f, (field, prepared)) in self.fields.iter().enumerate() {
                present[f] = prepared.eval.at(&state, &shared, &mut work, &mut values[f]);
                if present[f] && !values[f].iter().all(|x| x.is_finite()) {
                    let e = Error::input(
                        path,
                        format!("states[{index}]"),
                        format!(
                            "the model overflows at this state ({} is not finite)",
                            field.name
                        ),
                    );
                    return (out, Some(e));
                }
            }
            let row: Vec<Option<&[f64]>> = values
                .iter()
                .zip(&present)
                .map(|(v, &p)| p.then_some(v.as_slice()))
                .collect();
            layout.record(&mut out, index, &row);
        }
        (out, None)
    }
}

/// The text of a window of states and where each state sits in it.
#[derive(Default)]
struct Window {
    text: Vec<u8>,
    spans: Vec<Span>,
}

/// Opens the states file: a regular file (a FIFO or a directory is refused before the
/// robot's derivation starts).
fn open_states(path: &Path) -> Result<std::fs::File, Error> {
    crate::robot::regular_file(path, "file")?;
    std::fs::File::open(path)
        .map_err(|e| Error::input(path, "file", format!("cannot read the file: {e}")))
}

pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), Error> {
    // a missing or special states file should not wait for the derivation
    let file = open_states(&args.states)?;
    let evaluation = Evaluation::new(&args.robot, &args.fields)?;
    let input = BufReader::with_capacity(1 << 16, file);
    let mut writer = std::io::BufWriter::with_capacity(1 << 16, out);
    evaluation.stream(input, &args.states, args.format, &mut writer)?;
    writer.flush().map_err(Error::Output)
}
