//! The benches' settings from the environment (`DM_BENCH_*`), shared by every bench that
//! reads them.

#![allow(dead_code)]

use std::fmt::Debug;
use std::str::FromStr;

/// The character file of `DM_BENCH_FILE`, or the 53k-vertex MakeHuman.
pub fn file() -> String {
    std::env::var("DM_BENCH_FILE")
        .unwrap_or_else(|_| "MakeHuman_female_game_engine_subdiv1.glb".into())
}

/// The value of `name` if it is set and parses.
pub fn optional<T: FromStr>(name: &str) -> Option<T> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

/// The value of `name`, or `default` when it is unset or does not parse.
pub fn number<T: FromStr>(name: &str, default: T) -> T {
    optional(name).unwrap_or(default)
}

/// The comma-separated values of `name`, or of `default` when it is unset.
///
/// # Panics
/// On a value that does not parse.
pub fn list<T: FromStr>(name: &str, default: &str) -> Vec<T>
where
    T::Err: Debug,
{
    std::env::var(name)
        .unwrap_or_else(|_| default.into())
        .split(',')
        .map(|v| {
            v.trim()
                .parse()
                .unwrap_or_else(|e| panic!("{name}: {v:?}: {e:?}"))
        })
        .collect()
}

/// The median of `values` (the upper one of the two middle values for an even count).
///
/// # Panics
/// If `values` is empty.
pub fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// How much faster a compute-bound kernel (no memory traffic, no shared state) runs on two
/// threads than on one, right now: the median of three alternating timings each. On a shared
/// machine the second core is not always free; a two-thread figure measured in the same run
/// should not be expected to gain more than this ratio over one thread (2 means both cores
/// were free).
pub fn two_thread_speedup() -> f64 {
    let kernel = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        let clock = std::time::Instant::now();
        let sum: f64 = pool.install(|| {
            use rayon::prelude::*;
            (0..512u64)
                .into_par_iter()
                .map(|task| {
                    (0..20_000u64)
                        .map(|i| ((task * 20_000 + i) as f64).sqrt().sin())
                        .sum::<f64>()
                })
                .sum()
        });
        std::hint::black_box(sum);
        clock.elapsed().as_secs_f64()
    };
    let (mut one, mut two) = (Vec::new(), Vec::new());
    for _ in 0..3 {
        one.push(kernel(1));
        two.push(kernel(2));
    }
    median(one) / median(two)
}
