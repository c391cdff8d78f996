//! The error of a robot description that fails to load or validate.

use std::path::PathBuf;

/// What is wrong with a robot description: the file, the field (a dotted path such as
/// `frames[3].alpha` or `links[2].inertia`), and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {field}: {reason}", file.display())]
#[non_exhaustive]
pub struct RobotError {
    /// The description file.
    pub file: PathBuf,
    /// The field, a dotted path (`frames[3].alpha`).
    pub field: String,
    /// Why the value is wrong.
    pub reason: String,
}

impl RobotError {
    /// An error at `field` of `file`.
    pub fn new(
        file: impl Into<PathBuf>,
        field: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        RobotError {
            file: file.into(),
            field: field.into(),
            reason: reason.into(),
        }
    }
}
