//! CCD narrow-phase throughput per data folder of `../shared/data/ccd-queries`: the default
//! method single thread and all threads, and plain Tight-Inclusion (no pre-filter,
//! breadth-first search) single thread as the baseline in the same run.
//!
//! Each folder is timed on an evenly spaced subset of at most 64 queries so one iteration
//! stays short; the false positives printed are over the whole folder. The full-folder table
//! is `cargo run --release --example ccd_throughput`.

#[path = "../tests/common_ccd/mod.rs"]
mod common_ccd;

use std::hint::black_box;
use std::time::Duration;

use common_ccd::{Query, all_query_files, by_folder};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use deltamush::ccd::narrow::{CcdOptions, Method, ccd};
use rayon::prelude::*;

const SUBSET: usize = 64;

/// Number of queries reported as hits (one thread, or all threads with `parallel`).
fn hits(queries: &[Query], method: Method, parallel: bool) -> usize {
    let o = CcdOptions::default();
    let hit = |q: &&Query| ccd(q.primitive, q.start, q.end, &o, method).hit;
    if parallel {
        queries.par_iter().filter(hit).count()
    } else {
        queries.iter().filter(hit).count()
    }
}

/// Non-colliding queries reported as hits.
fn false_positives(queries: &[Query], method: Method) -> usize {
    let negatives: Vec<Query> = queries.iter().filter(|q| !q.truth).copied().collect();
    hits(&negatives, method, true)
}

fn bench_folders(c: &mut Criterion) {
    for (folder, queries) in by_folder(all_query_files()) {
        eprintln!(
            "{folder}: {} queries, false positives: default {}, tight-inclusion {}",
            queries.len(),
            false_positives(&queries, Method::DEFAULT),
            false_positives(&queries, Method::TIGHT_INCLUSION)
        );
        let step = queries.len().div_ceil(SUBSET);
        let subset: Vec<Query> = queries.into_iter().step_by(step).collect();
        let mut group = c.benchmark_group(folder);
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(1))
            .throughput(Throughput::Elements(subset.len() as u64));
        group.bench_function("default/1-thread", |b| {
            b.iter(|| black_box(hits(&subset, Method::DEFAULT, false)))
        });
        group.bench_function("default/all-threads", |b| {
            b.iter(|| black_box(hits(&subset, Method::DEFAULT, true)))
        });
        group.bench_function("tight-inclusion/1-thread", |b| {
            b.iter(|| black_box(hits(&subset, Method::TIGHT_INCLUSION, false)))
        });
        group.finish();
    }
}

criterion_group!(benches, bench_folders);
criterion_main!(benches);
