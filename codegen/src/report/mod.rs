//! Reports on any stage: the paper's matrix layout, and the structured (JSON) results of the
//! simplification that the command line prints and other tools read.

pub mod budget_sweep;
pub mod eq1;
pub mod explain;
pub mod forms;
pub mod layout;
pub mod markdown;
#[cfg(feature = "plots")]
pub mod plots;
pub mod summary;
