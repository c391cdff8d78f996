//! What the root package's tests share: the generator's independent numeric reference (the
//! file of dynsimp-codegen's tests, included by path so that both packages check against the
//! same code), random states of the workspace box, scratch directories, and the deterministic states of `fma_build`.
#![allow(dead_code, unused_imports)]

#[path = "../../codegen/tests/common/reference.rs"]
pub mod reference;
#[path = "../../codegen/tests/common/scratch.rs"]
pub mod scratch;
#[path = "../../codegen/tests/common/states.rs"]
pub mod states;

pub use reference::relative_difference;
pub use scratch::{scratch, write, Scratch};
pub use states::{random_state, State};
