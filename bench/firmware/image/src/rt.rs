//! The bare-metal start of the image: vector table, reset (FPU on, `.data` copied, `.bss`
//! zeroed), faults, and output and exit through Arm semihosting (`bkpt 0xab`), which QEMU
//! serves with `-semihosting-config enable=on,target=native`.

use core::arch::{asm, global_asm};

global_asm!(include_str!("../../start.S"));

const SYS_WRITE0: u32 = 0x04;
const SYS_EXIT: u32 = 0x18;
const ADP_STOPPED_APPLICATION_EXIT: u32 = 0x20026;
const ADP_STOPPED_RUN_TIME_ERROR: u32 = 0x20023;

fn semihosting(op: u32, arg: u32) {
    // SAFETY: the semihosting call reads r1 (a pointer to a NUL-terminated string, or the
    // exit reason) and writes r0; the emulator serves it, no memory of ours is changed.
    unsafe { asm!("bkpt 0xab", inout("r0") op => _, in("r1") arg, options(nostack)) };
}

/// Writes a NUL-terminated byte string to the host's standard output.
pub fn write0(text: &[u8]) {
    debug_assert_eq!(text.last(), Some(&0));
    semihosting(SYS_WRITE0, text.as_ptr() as u32);
}

/// Stops the emulator: status 0 when `ok`, else 1.
pub fn exit(ok: bool) -> ! {
    let reason = if ok {
        ADP_STOPPED_APPLICATION_EXIT
    } else {
        ADP_STOPPED_RUN_TIME_ERROR
    };
    semihosting(SYS_EXIT, reason);
    loop {
        core::hint::spin_loop();
    }
}

#[no_mangle]
extern "C" fn fault() -> ! {
    write0(b"fault\n\0");
    exit(false)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    write0(b"panic\n\0");
    exit(false)
}
