//! Independent jobs spread over the cores, their results in the order of the inputs: the
//! robots of one `generate` (or one build script) are generated side by side, and the output
//! stays the same as one after the other, since each robot's generation depends on nothing
//! but its own description.

use std::sync::atomic::{AtomicUsize, Ordering};

/// Stack of each worker: the derivation recurses over expressions, and a spawned thread's
/// default stack (2 MiB) is smaller than the main thread's.
const WORKER_STACK: usize = 64 << 20;

/// `items.iter().map(job).collect()`, with the jobs run on up to as many threads as the
/// machine has cores (the caller's among them) (taken in turn, so a long job does not hold up the short ones behind
/// it). A panicking job panics the caller, as the sequential map would.
pub fn map_in_order<T: Sync, R: Send>(items: &[T], job: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(items.len());
    if threads <= 1 {
        return items.iter().map(job).collect();
    }
    let next = AtomicUsize::new(0);
    let work = || {
        let mut mine = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(item) = items.get(i) else { break };
            mine.push((i, job(item)));
        }
        mine
    };
    let mut done: Vec<(usize, R)> = std::thread::scope(|scope| {
        // the calling thread is one of the workers; a helper that cannot start leaves its
        // share to the others
        let helpers: Vec<_> = (1..threads)
            .filter_map(|_| {
                std::thread::Builder::new()
                    .stack_size(WORKER_STACK)
                    .spawn_scoped(scope, work)
                    .ok()
            })
            .collect();
        let mut all = work();
        for h in helpers {
            match h.join() {
                Ok(results) => all.extend(results),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
        all
    });
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, r)| r).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_keep_the_order_of_the_inputs() {
        // uneven jobs, so that the threads finish out of order
        let items: Vec<u64> = (0..40).collect();
        let out = map_in_order(&items, |&i| {
            std::thread::sleep(std::time::Duration::from_millis((40 - i) % 7));
            i * i
        });
        assert_eq!(out, items.iter().map(|i| i * i).collect::<Vec<_>>());
        assert!(map_in_order(&[] as &[u8], |&x| x).is_empty());
    }
}
