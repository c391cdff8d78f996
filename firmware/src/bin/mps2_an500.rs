//! The Cortex-M7 image (QEMU `mps2-an500`, double-precision FPU): the `f64` top level's
//! report over semihosting.
#![no_std]
#![no_main]

use dynsimp_firmware::report::report_f64;

#[path = "../target.rs"]
mod target;

#[cortex_m_rt::entry]
fn main() -> ! {
    target::run(report_f64)
}
