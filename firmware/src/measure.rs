//! Markers around each measured call, for instruction counts taken on the target: an
//! emulator or debugger counts what executes between the return of
//! `dynsimp_measure_begin(id)` and the call of `dynsimp_measure_end(id)`. The ids are
//! printed at the start of the report (`measure <id> <robot> <function>` lines).

/// Called just before the function `id` (never inlined, never removed: a breakpoint or
/// a plugin finds it by its symbol name).
#[inline(never)]
#[no_mangle]
pub extern "C" fn dynsimp_measure_begin(id: u32) {
    // a volatile store to a static of its own, so that the two markers keep distinct bodies
    // and the linker cannot fold them into one address
    // SAFETY: a plain store to a static that nothing else reads or writes concurrently
    unsafe { core::ptr::write_volatile(core::ptr::addr_of_mut!(BEGIN), id) };
}

static mut BEGIN: u32 = 0;
static mut END: u32 = 0;

/// Called just after the function `id` returned (its results are already in memory).
#[inline(never)]
#[no_mangle]
pub extern "C" fn dynsimp_measure_end(id: u32) {
    // SAFETY: as in `dynsimp_measure_begin`
    unsafe { core::ptr::write_volatile(core::ptr::addr_of_mut!(END), id) };
}

/// Evaluates `f` between the two markers. `black_box` on the way in and out keeps the
/// compiler from moving the (pure) computation across a marker.
#[inline(always)]
pub fn between_markers<T>(id: u32, f: impl FnOnce() -> T) -> T {
    dynsimp_measure_begin(id);
    let result = core::hint::black_box(f());
    dynsimp_measure_end(id);
    result
}
