//! Queries per second and false negatives/positives of the CCD narrow phase on every folder of
//! `../shared/data/ccd-queries`, single thread and all threads.
//!
//! `cargo run --release --example ccd_throughput -- [--tolerance X] [--max-iterations N]
//! [--min-separation X] [--method default|tight-inclusion|prefilters-only|order-only]
//! [--repeat R] [--only FOLDER] [--tsv]`
//!
//! Single-thread throughput is measured in process CPU time, all-threads throughput in wall
//! time, each over at least `R` runs (default 3) and 0.3 s. `--tsv` prints tab-separated rows
//! for `benches/ipctk_compare.py`.

#[path = "../tests/common_ccd/mod.rs"]
mod common_ccd;

use std::time::Instant;

use common_ccd::{Query, all_query_files, by_folder};
use deltamush::ccd::narrow::{CcdOptions, Method, ccd};
use rayon::prelude::*;

/// Command-line settings.
struct Args {
    options: CcdOptions,
    method: Method,
    repeat: usize,
    tsv: bool,
    only: Option<String>,
}

fn parse_args() -> Args {
    let mut args = Args {
        options: CcdOptions::default(),
        method: Method::DEFAULT,
        repeat: 3,
        tsv: false,
        only: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().unwrap_or_else(|| panic!("{flag} needs a value"));
        match flag.as_str() {
            "--tolerance" => args.options.tolerance = value().parse().unwrap(),
            "--max-iterations" => args.options.max_iterations = value().parse().unwrap(),
            "--min-separation" => args.options.min_separation = value().parse().unwrap(),
            "--repeat" => args.repeat = value().parse().unwrap(),
            "--method" => {
                args.method = method(&value());
            }
            "--tsv" => args.tsv = true,
            "--only" => args.only = Some(value()),
            other => panic!("unknown argument {other}"),
        }
    }
    args.options.validate().expect("invalid CCD options");
    args
}

/// The method named on the command line: `default`, `tight-inclusion`, or one of them with
/// only the pre-filters (`prefilters-only`) or only the earliest-first order (`order-only`).
fn method(name: &str) -> Method {
    let (ti, fast) = (Method::TIGHT_INCLUSION, Method::DEFAULT);
    match name {
        "default" => fast,
        "tight-inclusion" => ti,
        "prefilters-only" => Method {
            prefilters: fast.prefilters,
            ..ti
        },
        "order-only" => Method {
            order: fast.order,
            ..ti
        },
        other => {
            panic!("unknown method {other} (default|tight-inclusion|prefilters-only|order-only)")
        }
    }
}

/// The answers of one folder and how long they took.
struct Measured {
    folder: String,
    queries: usize,
    false_negatives: usize,
    false_positives: usize,
    single_qps: f64,
    parallel_qps: f64,
}

fn answer(q: &Query, args: &Args) -> bool {
    ccd(q.primitive, q.start, q.end, &args.options, args.method).hit
}

/// User plus system CPU seconds of this process so far (from `/proc/self/stat`, 10 ms
/// ticks), or `None` where that file does not exist.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Seconds per call of `f`, over at least `repeat` calls and at least 0.3 s. With `cpu`, the
/// process CPU time (insensitive to waiting for a shared machine's cores; only meaningful
/// single-threaded), else the wall time.
fn seconds_per_call(repeat: usize, cpu: bool, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    let clock = || {
        let cpu_time = if cpu { process_cpu_seconds() } else { None };
        cpu_time.unwrap_or_else(|| start.elapsed().as_secs_f64())
    };
    let t0 = clock();
    let mut calls = 0;
    while calls < repeat.max(1) || clock() - t0 < 0.3 {
        f();
        calls += 1;
    }
    (clock() - t0) / calls as f64
}

fn measure(folder: &str, queries: &[Query], args: &Args) -> Measured {
    let hits: Vec<bool> = queries.iter().map(|q| answer(q, args)).collect();
    let single = seconds_per_call(args.repeat, true, || {
        std::hint::black_box(queries.iter().filter(|q| answer(q, args)).count());
    });
    let parallel = seconds_per_call(args.repeat, false, || {
        std::hint::black_box(queries.par_iter().filter(|q| answer(q, args)).count());
    });
    let n = queries.len();
    Measured {
        folder: folder.to_string(),
        queries: n,
        false_negatives: (0..n).filter(|&i| queries[i].truth && !hits[i]).count(),
        false_positives: (0..n).filter(|&i| !queries[i].truth && hits[i]).count(),
        single_qps: n as f64 / single,
        parallel_qps: n as f64 / parallel,
    }
}

fn main() {
    let args = parse_args();
    let mut groups = by_folder(all_query_files());
    if let Some(only) = &args.only {
        groups.retain(|(folder, _)| folder == only);
    }
    if !args.tsv {
        println!(
            "options: {:?}, method: {:?}, threads: {}, at least {} runs",
            args.options,
            args.method,
            rayon::current_num_threads(),
            args.repeat
        );
        println!(
            "{:<52} {:>7} {:>4} {:>5} {:>12} {:>12}",
            "folder", "queries", "FN", "FP", "q/s 1 thread", "q/s all"
        );
    }
    let mut total = (0, 0, 0, 0.0, 0.0);
    for (folder, queries) in &groups {
        let m = measure(folder, queries, &args);
        total.0 += m.queries;
        total.1 += m.false_negatives;
        total.2 += m.false_positives;
        total.3 += m.queries as f64 / m.single_qps;
        total.4 += m.queries as f64 / m.parallel_qps;
        print_row(&m, args.tsv);
    }
    let all = Measured {
        folder: "all".into(),
        queries: total.0,
        false_negatives: total.1,
        false_positives: total.2,
        single_qps: total.0 as f64 / total.3,
        parallel_qps: total.0 as f64 / total.4,
    };
    print_row(&all, args.tsv);
}

fn print_row(m: &Measured, tsv: bool) {
    if tsv {
        println!(
            "{}\t{}\t{}\t{}\t{:.1}\t{:.1}",
            m.folder, m.queries, m.false_negatives, m.false_positives, m.single_qps, m.parallel_qps
        );
    } else {
        println!(
            "{:<52} {:>7} {:>4} {:>5} {:>12.0} {:>12.0}",
            m.folder, m.queries, m.false_negatives, m.false_positives, m.single_qps, m.parallel_qps
        );
    }
}
