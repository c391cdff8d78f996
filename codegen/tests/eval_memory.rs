//! `dynsimp eval`'s memory does not grow with the number of states: the largest amount
//! allocated at once while ten times as many states stream through stays that of the
//! smaller run, though ten times as much is written.

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::{Read, Write};
use std::sync::atomic::{AtomicUsize, Ordering};

use dynsimp_codegen::test_support::eval::{Evaluation, Format, WINDOW};

/// The system allocator, counting the bytes in use and the most in use at once.
struct Counting;

static IN_USE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            let now = IN_USE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        System.dealloc(p, layout);
        IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// `count` states of six joints as JSON Lines, made as they are read.
struct States {
    left: usize,
    line: Vec<u8>,
    at: usize,
}

impl Read for States {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.at == self.line.len() {
            if self.left == 0 {
                return Ok(0);
            }
            self.left -= 1;
            let x = (self.left % 1000) as f64 * 1e-3;
            self.line = format!(
                "{{\"q\":[{x},0.2,-0.3,0.4,{x},0.6],\"qd\":[1,{x},3,-1,2,0.5],\"qdd\":[0,1,{x},0,1,2]}}\n"
            )
            .into_bytes();
            self.at = 0;
        }
        let n = buf.len().min(self.line.len() - self.at);
        buf[..n].copy_from_slice(&self.line[self.at..self.at + n]);
        self.at += n;
        Ok(n)
    }
}

/// Counts what is written, keeps nothing.
struct Sink(usize);

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0 += buf.len();
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The most bytes allocated at once while `count` states stream, and the bytes written.
fn peak_of(e: &Evaluation, count: usize) -> (usize, usize) {
    let states = States {
        left: count,
        line: Vec::new(),
        at: 0,
    };
    let mut sink = Sink(0);
    PEAK.store(IN_USE.load(Ordering::Relaxed), Ordering::Relaxed);
    let before = IN_USE.load(Ordering::Relaxed);
    e.stream(
        std::io::BufReader::new(states),
        std::path::Path::new("states.jsonl"),
        Format::Jsonl,
        &mut sink,
    )
    .unwrap();
    (PEAK.load(Ordering::Relaxed) - before, sink.0)
}

#[test]
fn memory_does_not_grow_with_the_number_of_states() {
    let robot =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/kuka_kr500_2mt.toml");
    let e = Evaluation::new(&robot, &[]).unwrap();
    let small = 3 * WINDOW;
    let (peak_small, written_small) = peak_of(&e, small);
    let (peak_large, written_large) = peak_of(&e, 10 * small);
    // ten times the states, ten times the output
    assert!(
        written_large >= 9 * written_small,
        "{written_small} {written_large}"
    );
    assert!(written_large > 50 << 20, "{written_large}");
    // and the same memory: a window's worth, not the output's
    assert!(
        peak_large <= peak_small + peak_small / 4,
        "{peak_small} bytes at once for {small} states, {peak_large} for ten times as many"
    );
    assert!(
        peak_large < written_large / 10,
        "{peak_large} {written_large}"
    );
}
