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
