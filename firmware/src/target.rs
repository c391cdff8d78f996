//! What both images share: output over semihosting (the host's stdout under QEMU's
//! `-semihosting-config enable=on,target=native`), a line at a time, and the exit code.

use core::fmt::{self, Write};

use cortex_m_semihosting::debug::{self, EXIT_FAILURE, EXIT_SUCCESS};
use cortex_m_semihosting::hio::{self, HostStream};

/// Semihosting output, written a line at a time (one host call per line, not per byte).
struct LineWriter {
    out: HostStream,
    buffer: [u8; 1024],
    len: usize,
}

impl LineWriter {
    fn flush(&mut self) -> fmt::Result {
        let written = self.out.write_all(&self.buffer[..self.len]);
        self.len = 0;
        written.map_err(|_| fmt::Error)
    }
}

impl Write for LineWriter {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        for &b in s.as_bytes() {
            if self.len == self.buffer.len() {
                self.flush()?;
            }
            self.buffer[self.len] = b;
            self.len += 1;
            if b == b'\n' {
                self.flush()?;
            }
        }
        Ok(())
    }
}

/// Writes the report and exits QEMU: 0 when it was written, 1 if the output failed.
pub fn run(report: fn(&mut dyn Write) -> fmt::Result) -> ! {
    let status = match hio::hstdout() {
        Ok(out) => {
            let mut w = LineWriter {
                out,
                buffer: [0; 1024],
                len: 0,
            };
            match report(&mut w).and_then(|()| w.flush()) {
                Ok(()) => EXIT_SUCCESS,
                Err(_) => EXIT_FAILURE,
            }
        }
        Err(()) => EXIT_FAILURE,
    };
    debug::exit(status);
    loop {
        cortex_m::asm::wfi();
    }
}

/// A panic (none is expected: the generated code is panic-free) fails the run.
#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    if let Ok(mut out) = hio::hstderr() {
        let _ = writeln!(out, "panic: {info}");
    }
    debug::exit(EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
