//! A second thread that takes a share of a serial loop's small batches of independent work.
//!
//! A loop that is serial by nature (the sweep's event loop: each event depends on the ones
//! before it) still meets batches of independent items now and then (the pairs an event
//! touches, the bounds coming up together), each item taking from under a microsecond to a few
//! tens of microseconds. Handing such a batch to rayon wakes a sleeping pool thread each
//! time, and on a loaded machine that wake-up alone can cost more than the batch. A
//! [`Relay`] instead keeps one pool thread busy for the whole loop, polling for batches: a
//! batch is posted with a few atomic operations, both threads take items from it one at a
//! time, and the loop waits for an item the helper has taken only about as long as an item
//! takes it: after that (a descheduled helper, on a busy machine) it does the item again
//! itself (`work` must be a pure function of its item, so both answers are the same).
//!
//! The loop's thread never waits for the helper to *arrive*: when the helper has not started
//! (a one-thread pool, or a pool whose other threads are busy), every item runs on the loop's
//! thread, and the helper, when it does start, finds the loop finished and returns. Results
//! are put back in item order, so they never depend on which thread ran what.

use std::hint::spin_loop;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock, PoisonError};
use std::thread;
use std::time::{Duration, Instant};

/// Polls without finding a new batch after which the helper yields its core between polls.
const SPINS_BEFORE_YIELDING: u32 = 1 << 12;

/// The least time the loop's thread waits for an item the helper has taken.
const MIN_WAIT: Duration = Duration::from_micros(5);

/// The shared state of one loop and its helper, running `work` on items of type `T`.
pub struct Relay<'w, T, R> {
    work: &'w (dyn Fn(&T) -> R + Sync),
    /// The batch being worked on, if any.
    batch: Mutex<Option<Arc<Batch<T, R>>>>,
    /// Batches posted so far (the helper looks for a new batch when this changes).
    posted: AtomicU64,
    /// Set once the helper polls.
    helping: AtomicBool,
    /// Set when the loop is over (also when it unwinds): the helper returns.
    closed: AtomicBool,
}

/// One batch: its items, the next item to take, and the results as they come.
struct Batch<T, R> {
    items: Vec<T>,
    next: AtomicUsize,
    results: Vec<OnceLock<R>>,
}

impl<T, R> Batch<T, R> {
    /// Takes items until none is left, running `work` on each; returns how many it took.
    fn take_items(&self, work: &(dyn Fn(&T) -> R + Sync)) -> usize {
        let mut taken = 0;
        loop {
            let i = self.next.fetch_add(1, Ordering::Relaxed);
            let Some(item) = self.items.get(i) else {
                return taken;
            };
            taken += 1;
            // The loop's thread may have done this item already (it does not wait for the
            // helper's): then the same answer is there.
            let _ = self.results[i].set(work(item));
        }
    }
}

/// Closes the relay when dropped, so the helper returns even if the loop panics.
struct CloseOnDrop<'r, 'w, T, R>(&'r Relay<'w, T, R>);

impl<T, R> Drop for CloseOnDrop<'_, '_, T, R> {
    fn drop(&mut self) {
        self.0.closed.store(true, Ordering::Release);
    }
}

impl<'w, T: Sync + Send, R: Clone + Send + Sync> Relay<'w, T, R> {
    /// Runs `main` with a relay whose batches run `work`; with `assisted` and more than one
    /// thread in the current rayon pool, one pool thread helps with them while `main` runs.
    pub fn run<Out: Send>(
        work: &'w (dyn Fn(&T) -> R + Sync),
        assisted: bool,
        main: impl FnOnce(&Relay<'w, T, R>) -> Out + Send,
    ) -> Out {
        let relay = Relay {
            work,
            batch: Mutex::new(None),
            posted: AtomicU64::new(0),
            helping: AtomicBool::new(false),
            closed: AtomicBool::new(false),
        };
        if !assisted || rayon::current_num_threads() < 2 {
            return main(&relay);
        }
        let (out, ()) = rayon::join(
            || {
                let _close = CloseOnDrop(&relay);
                main(&relay)
            },
            || relay.help(),
        );
        out
    }

    /// `work` of every item, in order: shared with the helper when it is there and there is
    /// more than one item, else on the calling thread.
    pub fn map(&self, items: Vec<T>) -> Vec<R> {
        if items.len() < 2 || !self.helping.load(Ordering::Acquire) {
            return items.iter().map(self.work).collect();
        }
        let batch = Arc::new(Batch {
            results: (0..items.len()).map(|_| OnceLock::new()).collect(),
            items,
            next: AtomicUsize::new(0),
        });
        *self.slot() = Some(Arc::clone(&batch));
        self.posted.fetch_add(1, Ordering::Release);
        let clock = Instant::now();
        let taken = batch.take_items(self.work);
        *self.slot() = None;
        // The helper's unfinished items are waited for about as long as this thread took per
        // item, then done again here: a descheduled helper must not stall the loop, and both
        // answers are the same.
        let per_item = clock.elapsed() / taken.max(1) as u32;
        let deadline = Instant::now() + (2 * per_item).max(MIN_WAIT);
        batch
            .items
            .iter()
            .zip(&batch.results)
            .map(|(item, cell)| {
                while cell.get().is_none() && Instant::now() < deadline {
                    spin_loop();
                }
                cell.get_or_init(|| (self.work)(item)).clone()
            })
            .collect()
    }

    /// The helper's loop: takes items of each new batch until the relay closes.
    fn help(&self) {
        self.helping.store(true, Ordering::Release);
        let mut seen = 0;
        let mut idle = 0u32;
        while !self.closed.load(Ordering::Acquire) {
            let posted = self.posted.load(Ordering::Acquire);
            if posted == seen {
                idle = idle.saturating_add(1);
                if idle < SPINS_BEFORE_YIELDING {
                    spin_loop();
                } else {
                    thread::yield_now();
                }
                continue;
            }
            seen = posted;
            idle = 0;
            let batch = self.slot().clone();
            if let Some(batch) = batch {
                batch.take_items(self.work);
            }
        }
    }

    /// The batch slot (a panic elsewhere cannot leave it inconsistent: it is only replaced).
    fn slot(&self) -> std::sync::MutexGuard<'_, Option<Arc<Batch<T, R>>>> {
        self.batch.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: &u64) -> u64 {
        // Some work, so that both threads take items.
        (0..200).fold(*x, |a, _| std::hint::black_box(a)) * x
    }

    #[test]
    fn results_come_back_in_item_order_with_and_without_a_helper() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        for assisted in [false, true] {
            let out = pool.install(|| {
                Relay::run(&square, assisted, |relay| {
                    (0..200u64)
                        .map(|n| relay.map((0..n).collect()))
                        .collect::<Vec<_>>()
                })
            });
            for (n, results) in out.iter().enumerate() {
                let expected: Vec<u64> = (0..n as u64).map(|x| x * x).collect();
                assert_eq!(results, &expected);
            }
        }
    }

    #[test]
    fn the_helper_takes_items_once_it_polls() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let slow = |_: &u32| {
            std::thread::sleep(std::time::Duration::from_millis(2));
            thread::current().id()
        };
        let threads = pool.install(|| {
            Relay::run(&slow, true, |relay| {
                while !relay.helping.load(Ordering::Acquire) {
                    thread::yield_now();
                }
                relay.map(vec![0; 16])
            })
        });
        let first = threads[0];
        assert!(
            threads.iter().any(|&t| t != first),
            "one thread ran all items"
        );
    }

    #[test]
    fn a_one_thread_pool_runs_everything_on_the_loop_thread() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let out = pool.install(|| Relay::run(&square, true, |relay| relay.map(vec![2, 3, 4])));
        assert_eq!(out, vec![4, 9, 16]);
    }

    #[test]
    fn a_panicking_loop_releases_the_helper() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| {
                Relay::run(&square, true, |relay| {
                    let _ = relay.map(vec![1, 2, 3]);
                    panic!("loop failed");
                })
            })
        }));
        assert!(
            caught.is_err(),
            "the panic reaches the caller instead of hanging"
        );
    }
}
