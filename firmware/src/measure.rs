//! Markers around each measured call, for instruction counts taken on the target: an
//! emulator or debugger counts what executes between the return of
//! `dynsimp_measure_begin(id)` and the call of `dynsimp_measure_end(id)`. The ids are
//! printed at the start of the report (`measure <id> <robot> <function>` lines).

/// Called just before the function `id` (never inlined, never removed: a breakpoint or
/// a plugin finds it by its symbol name).
#[inline(never)]
#[no_mangle]
pub extern "C" fn dynsimp_measure_begin(id: u32) {
    core::hint::black_box(id);
}

/// Called just after the function `id` returned (its results are already in memory).
#[inline(never)]
#[no_mangle]
pub extern "C" fn dynsimp_measure_end(id: u32) {
    core::hint::black_box(id);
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
