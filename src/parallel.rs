//! Splitting work over rayon's threads: per-vertex chunks (or the whole slice in place on one
//! thread), and whole items started costliest first.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

/// Vertices per parallel task: large enough to amortise scheduling, small enough to balance.
pub(crate) const CHUNK: usize = 4096;

/// Calls `f(first, chunk)` over consecutive chunks of `data` (`first` is the index of the
/// chunk's first element): in parallel on the current rayon pool when `parallel` is set,
/// otherwise once over the whole slice on the calling thread.
pub(crate) fn for_each_chunk<T: Send>(
    parallel: bool,
    data: &mut [T],
    f: impl Fn(usize, &mut [T]) + Sync,
) {
    if parallel && data.len() > CHUNK {
        data.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(i, chunk)| f(i * CHUNK, chunk));
    } else {
        f(0, data);
    }
}

/// `work` applied to every item of `items` on the current rayon pool, each item whole on one
/// thread, the items started in their order by whichever thread is free; the results in item
/// order. Given items by decreasing cost, the costliest start at once, side by side: a
/// parallel iterator halves the list instead, and a thread may take the second costliest
/// only after working through a half of small ones.
pub(crate) fn map_costliest_first<T: Send, R: Send>(
    items: Vec<T>,
    work: impl Fn(T) -> R + Sync,
) -> Vec<R> {
    let count = items.len();
    let items: Vec<Mutex<Option<T>>> = items.into_iter().map(|t| Mutex::new(Some(t))).collect();
    let results: Vec<Mutex<Option<R>>> = (0..count).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let worker = || loop {
        let i = next.fetch_add(1, Ordering::Relaxed);
        let taken = (i < count).then(|| items[i].lock().expect("an unpoisoned item").take());
        let Some(item) = taken.flatten() else {
            break;
        };
        let result = work(item);
        *results[i].lock().expect("an unpoisoned result") = Some(result);
    };
    rayon::scope(|scope| {
        for _ in 0..rayon::current_num_threads().min(count) {
            scope.spawn(|_| worker());
        }
    });
    results
        .into_iter()
        .map(|r| {
            r.into_inner()
                .ok()
                .flatten()
                .expect("every item was worked on")
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicBool;

    #[test]
    fn costliest_first_keeps_item_order_and_runs_every_item_once() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let runs = AtomicUsize::new(0);
        let squares = pool.install(|| {
            map_costliest_first((0..50u64).rev().collect(), |x| {
                runs.fetch_add(1, Ordering::Relaxed);
                x * x
            })
        });
        let expected: Vec<u64> = (0..50u64).rev().map(|x| x * x).collect();
        assert_eq!(squares, expected);
        assert_eq!(runs.load(Ordering::Relaxed), 50);
        assert!(map_costliest_first(Vec::<u8>::new(), |x| x).is_empty());
    }

    #[test]
    fn the_two_costliest_items_start_before_the_small_ones_on_two_threads() {
        // Item 0 runs until item 1 has started; a small item (2..) that starts before item 1
        // is noted. Taken in order by two threads, item 1 starts while item 0 runs, and the
        // small ones only after it (a halving of the list would give one thread 4..8 first).
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let started = AtomicBool::new(false);
        let small_too_early = AtomicBool::new(false);
        let order = pool.install(|| {
            map_costliest_first((0..8).collect(), |i: usize| {
                match i {
                    0 => {
                        let clock = std::time::Instant::now();
                        while !started.load(Ordering::Acquire) && clock.elapsed().as_secs() < 10 {
                            std::hint::spin_loop();
                        }
                    }
                    1 => started.store(true, Ordering::Release),
                    _ if !started.load(Ordering::Acquire) => {
                        small_too_early.store(true, Ordering::Relaxed)
                    }
                    _ => {}
                }
                i
            })
        });
        assert_eq!(order, (0..8).collect::<Vec<_>>());
        assert!(started.load(Ordering::Relaxed));
        assert!(!small_too_early.load(Ordering::Relaxed));
    }
}
