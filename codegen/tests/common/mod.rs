//! What the generator's tests share: the independent numeric reference ([`reference`]),
//! random robots and states ([`chains`], [`states`]), the KR500 with friction
//! ([`kr500_friction`]), the robot files ([`robots`]), running the `dynsimp` binary ([`cli`])
//! and scratch directories ([`scratch`]).
//!
//! Every test file declares `mod common;` and uses a part of it.
#![allow(dead_code, unused_imports)]

pub mod chains;
pub mod cli;
pub mod kr500_friction;
pub mod reference;
pub mod robots;
pub mod scratch;
pub mod states;

pub use cli::{dynsimp, fails, ok, robot_file, s, stderr, stdout};
pub use reference::relative_difference;
pub use scratch::{scratch, write, Scratch};
pub use states::{random_state, State};
