//! One `extern "C"` wrapper per measured `f32` function, so that each shows in the
//! disassembly under its own symbol.
#![no_std]
#![allow(dead_code, clippy::all)]

include!(concat!(env!("OUT_DIR"), "/shim.rs"));

use robot::f32 as m;

type V = [f32; robot::DOF];

#[no_mangle]
pub extern "C" fn m4_torque(q: &V, qd: &V, qdd: &V, out: &mut V) {
    *out = m::torque(q, qd, qdd);
}

#[no_mangle]
pub extern "C" fn m4_mass_matrix(q: &V, out: &mut [V; robot::DOF]) {
    *out = m::mass_matrix(q);
}

#[no_mangle]
pub extern "C" fn m4_mass_matrix_and_h_vector(q: &V, qd: &V, m_out: &mut [V; robot::DOF], h_out: &mut V) {
    (*m_out, *h_out) = m::mass_matrix_and_h_vector(q, qd);
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
