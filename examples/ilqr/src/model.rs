//! The KR500's model as `build.rs` generated it (`no_std`, needs only `libm`). This crate
//! uses part of it, and a library warns of every item it leaves unused.
#![allow(dead_code)]

include!(concat!(env!("OUT_DIR"), "/kuka_kr500_2mt.rs"));
