//! Measurement image: each generated function called once between the markers
//! `dynsimp_measure_begin(id)` and `dynsimp_measure_end(id)`, ids 0, 1, 2, … in the order of
//! the `case` lines it prints; then its outputs at a few states of the box, for the host to
//! compare with the CasADi C. bench/firmware/count.py counts the instructions between the
//! markers in QEMU's execution log.
#![no_std]
#![no_main]

mod cases;
mod out;
mod rt;
mod state;

/// One generated model, `OUT_DIR/<name>.rs` (written by build.rs), as the module `name`.
macro_rules! model {
    ($($name:ident),+) => {
        $(
            #[allow(clippy::all, dead_code, unused)]
            pub mod $name {
                include!(concat!(env!("OUT_DIR"), "/", stringify!($name), ".rs"));
            }
        )+
    };
}

model!(
    kr500,
    panda,
    kr500_budget_0_1,
    kr500_budget_1,
    kr500_budget_5,
    kr500_unsimplified
);

use core::sync::atomic::AtomicU32;

static BEGIN: AtomicU32 = AtomicU32::new(0);
static END: AtomicU32 = AtomicU32::new(0);

// The markers must stay two functions at two addresses: the stores are volatile (not removed
// as dead) and each body carries its own assembler comment (not merged as identical).

/// Start of measurement `id`: the counter starts at this function's entry.
#[no_mangle]
#[inline(never)]
pub extern "C" fn dynsimp_measure_begin(id: u32) {
    // SAFETY: a plain store to our own static; the comment emits no instruction.
    unsafe {
        core::ptr::write_volatile(BEGIN.as_ptr(), id);
        core::arch::asm!(
            "@ dynsimp_measure_begin",
            options(nomem, nostack, preserves_flags)
        );
    }
}

/// End of measurement `id`: the counter stops at this function's entry.
#[no_mangle]
#[inline(never)]
pub extern "C" fn dynsimp_measure_end(id: u32) {
    // SAFETY: as above.
    unsafe {
        core::ptr::write_volatile(END.as_ptr(), id);
        core::arch::asm!(
            "@ dynsimp_measure_end",
            options(nomem, nostack, preserves_flags)
        );
    }
}

#[no_mangle]
extern "C" fn main() -> ! {
    let ok = cases::run();
    rt::exit(ok)
}
