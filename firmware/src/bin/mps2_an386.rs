//! The Cortex-M4F image (QEMU `mps2-an386`): the `f32` module's report over semihosting.
#![no_std]
#![no_main]

use dynsimp_firmware::report::report_f32;

#[path = "../target.rs"]
mod target;

#[cortex_m_rt::entry]
fn main() -> ! {
    target::run(report_f32)
}
