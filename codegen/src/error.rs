//! The error type of the whole pipeline and of the command line: every stage's error, plus
//! the I/O and JSON errors of the files the tool reads, each naming its file.

use std::path::{Path, PathBuf};

use crate::params::ParamsError;
use crate::robot::RobotError;
use crate::symbolic::TooManyVariables;

/// Anything that can go wrong between a robot file and the tool's output.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The robot description is invalid (file, field, reason).
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The robot has too many joints for the symbolic engine.
    #[error("{}: {source}", file.display())]
    TooManyVariables {
        /// The robot file.
        file: PathBuf,
        /// The symbolic engine's error.
        #[source]
        source: TooManyVariables,
    },
    /// The base-parameter stage failed (unknown or missing base parameter, ungrouped
    /// dependency).
    #[error(transparent)]
    Params(#[from] ParamsError),
    /// A file could not be read or written.
    #[error("{}: cannot {action} the file: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// `"read"`, `"write"`, …
        action: &'static str,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// An input file is not valid JSON or does not have the expected shape.
    #[error("{}: {problem}: {detail}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// `"invalid JSON"` or `"unexpected JSON content"`.
        problem: &'static str,
        /// The parser's message, with line and column.
        detail: String,
    },
    /// An input file (other than a robot description) is well-formed but a value in it is
    /// wrong: the file, the field (`states[2].qd`) and the reason.
    #[error("{}: {field}: {reason}", file.display())]
    Input {
        /// The file.
        file: PathBuf,
        /// The field, a dotted path (`states[2].qd`).
        field: String,
        /// Why the value is wrong.
        reason: String,
    },
    /// A model component name that the robot does not have.
    #[error("{robot}: no component `{name}`; the components are {}", valid.join(", "))]
    UnknownComponent {
        /// The robot's name.
        robot: String,
        /// The name asked for.
        name: String,
        /// The robot's component names.
        valid: Vec<String>,
    },
    /// An option of the generation (a threshold, a budget) is out of its range: the option
    /// as the caller named it (`--kt`, `Builder::kt`) and the reason. Not the robot file's
    /// fault.
    #[error("option {option}: {reason}")]
    Option {
        /// The option as the caller named it.
        option: String,
        /// Why the value is out of range.
        reason: String,
    },
    /// The environment lacks what the call needs (`OUT_DIR` outside a build script).
    #[error("environment variable {variable}: {reason}")]
    Environment {
        /// The variable's name.
        variable: &'static str,
        /// What is missing or wrong.
        reason: String,
    },
    /// Writing the tool's output failed (standard output closed, disk full).
    #[error("cannot write the output: {0}")]
    Output(#[source] std::io::Error),
}

impl Error {
    /// A failure to read `path`.
    pub fn read(path: &Path, source: std::io::Error) -> Error {
        Error::Io {
            path: path.to_path_buf(),
            action: "read",
            source,
        }
    }

    /// A failure to write `path`.
    pub fn write(path: &Path, source: std::io::Error) -> Error {
        Error::Io {
            path: path.to_path_buf(),
            action: "write",
            source,
        }
    }

    /// A JSON parser's error on `path`; `content` tells a value of the wrong shape from text
    /// that is not JSON at all. (The JSON parser is the command line's: the library does not
    /// depend on it.)
    pub fn json(path: &Path, content: bool, detail: impl std::fmt::Display) -> Error {
        Error::Json {
            path: path.to_path_buf(),
            problem: if content {
                "unexpected JSON content"
            } else {
                "invalid JSON"
            },
            detail: detail.to_string(),
        }
    }

    /// An option out of its range: `option` as the caller named it, and why.
    pub fn option(option: impl Into<String>, reason: impl Into<String>) -> Error {
        Error::Option {
            option: option.into(),
            reason: reason.into(),
        }
    }

    /// A wrong value at `field` of the input `file`.
    pub fn input(file: &Path, field: impl Into<String>, reason: impl Into<String>) -> Error {
        Error::Input {
            file: file.to_path_buf(),
            field: field.into(),
            reason: reason.into(),
        }
    }
}
