//! Robot descriptions: the TOML file format (a DH table, or a URDF it references), its
//! validation, and the validated [`Robot`].

mod error;
mod file;
pub(crate) mod friction;
mod limits;
mod near_miss;
mod plausibility;
mod types;
mod urdf;
mod validate;

pub use error::RobotError;
pub use file::{inputs, load, load_urdf, load_urdf_with, parse_str, UrdfOptions};
#[cfg(feature = "identify")]
pub(crate) use limits::{read_text, regular_file, MAX_DATA_BYTES};
pub use limits::{MAX_DESCRIPTION_BYTES, MAX_JOINTS};
pub use types::*;
