//! Per-frame time of the whole evaluation with collision resolution, split into skinning,
//! smoothing (mush and deltas), static checks, broad phase, narrow phase and events, at the
//! worst poses of MakeHuman (fists at t = 9 s, hug at t = 7 s), on 1 and 2 threads. Prints a
//! markdown table of medians over `DM_BENCH_RUNS` runs (default 3).
//!
//! `cargo bench --bench sweep_frames` (`DM_BENCH_FILE=... DM_BENCH_TIMES=9,7` to change;
//! `DM_BENCH_TOLERANCE`, `DM_BENCH_MAX_ITER`, `DM_BENCH_MIN_SEPARATION` override the CCD
//! settings and `DM_BENCH_SCALE_SMOOTHING`, `DM_BENCH_TANGENTIAL_SMOOTHING` the quality
//! passes' iterations (0 turns a pass off), `DM_BENCH_STATS=1`
//! prints the main sweep's counts and a digest of the resolved positions and delta scales (to
//! check that a change leaves every result bit for bit as it was), `DM_BENCH_THREADS=1` picks the thread counts,
//! `DM_BENCH_CPU=1` prints each resolution's CPU time on the calling thread: on one thread,
//! a figure that other processes on a shared machine disturb far less than wall time).
//! The first line after the file name says how much a second thread could give right now (a
//! compute-bound kernel's speed-up; the machine is shared). Not criterion: one frame takes
//! far longer than criterion's minimum sample count allows.

mod bench_env;
#[path = "../tests/character_rig/mod.rs"]
mod character_rig;

use deltamush::deformer::EvaluationReport;
use deltamush::settings::Settings;
use deltamush::sweep::{CollisionResolver, ResolveTimings};
use glam::Vec3;

fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}
/// A hash of the bits of every resolved position and delta scale.
fn result_digest(positions: &[Vec3], scales: &[f32]) -> u64 {
    use std::hash::{DefaultHasher, Hasher};
    let mut hasher = DefaultHasher::new();
    let coordinates = positions.iter().flat_map(|p| p.to_array());
    for value in coordinates.chain(scales.iter().copied()) {
        hasher.write_u32(value.to_bits());
    }
    hasher.finish()
}

/// One run's figures: skinning, smoothing, resolution timings, whole evaluation, events.
struct Run {
    skinning: f64,
    smoothing: f64,
    timings: ResolveTimings,
    whole: f64,
    events: u64,
}

fn run_once(rig: &mut character_rig::Rig, resolver: &mut CollisionResolver, time: f64) -> Run {
    let bones = rig.bones(0, time);
    let mut out = vec![Vec3::ZERO; rig.character.mesh.positions.len()];
    rig.plain.evaluate(&bones, &mut out).expect("evaluate");
    let plain = *rig.plain.report();
    let topology = rig.plain.topology().clone();
    let mush: Vec<Vec3> = rig.plain.welded_mush().iter().map(|&p| p.into()).collect();
    let mut positions = rig.plain.welded_positions().to_vec();
    let mut report = EvaluationReport::default();
    let cpu0 = thread_cpu_ns();
    resolver.resolve(&topology, &mush, &mut positions, &mut report);
    if std::env::var("DM_BENCH_CPU").is_ok() {
        let cpu_ms = (thread_cpu_ns() - cpu0) as f64 * 1e-6;
        eprintln!("t={time}: resolve CPU time of the calling thread {cpu_ms:.1} ms");
    }
    if std::env::var("DM_BENCH_STATS").is_ok() {
        eprintln!("{:?}", resolver.last_sweep());
        let digest = result_digest(&positions, resolver.delta_scales());
        eprintln!("t={time}: digest of the resolved positions and delta scales {digest:016x}");
    }
    let whole = rig.evaluate_ours(&bones);
    Run {
        skinning: plain.skinning_ms,
        smoothing: plain.smoothing_ms,
        timings: *resolver.timings(),
        whole,
        events: report.event_count,
    }
}

fn main() {
    let file = bench_env::file();
    let times: Vec<f64> = bench_env::list("DM_BENCH_TIMES", "9,7");
    let runs: usize = bench_env::number("DM_BENCH_RUNS", 3);
    println!("{file}, medians of {runs} runs, milliseconds");
    println!(
        "machine check: a compute-bound kernel ran {:.2}x faster on 2 threads than on 1 just now (2 = both cores free)",
        bench_env::two_thread_speedup()
    );
    println!(
        "| t | threads | skinning | smoothing | checks | broad | narrow | events | quality | resolve total | whole evaluation | events | focus vertices | swept again |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let thread_counts: Vec<usize> = bench_env::list("DM_BENCH_THREADS", "1,2");
    for threads in thread_counts {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut settings = Settings {
            thread_count: threads as u32,
            ..Settings::default()
        };
        if let Some(t) = bench_env::optional("DM_BENCH_TOLERANCE") {
            settings.collisions.ccd_tolerance = t;
        }
        if let Some(n) = bench_env::optional("DM_BENCH_MAX_ITER") {
            settings.collisions.ccd_max_iterations = n;
        }
        if let Some(n) = bench_env::optional("DM_BENCH_SCALE_SMOOTHING") {
            settings.collisions.scale_smoothing_iterations = n;
        }
        if let Some(n) = bench_env::optional("DM_BENCH_TANGENTIAL_SMOOTHING") {
            settings.collisions.tangential_smoothing_iterations = n;
        }
        if let Some(s) = bench_env::optional("DM_BENCH_MIN_SEPARATION") {
            settings.collisions.min_separation = s;
        }
        let mut rig = character_rig::rig(&file, &settings);
        let mut resolver =
            CollisionResolver::new(rig.plain.topology(), &settings.collisions).expect("resolver");
        for &time in &times {
            let results: Vec<Run> = (0..runs)
                .map(|_| pool.install(|| run_once(&mut rig, &mut resolver, time)))
                .collect();
            let m = |f: &dyn Fn(&Run) -> f64| bench_env::median(results.iter().map(f).collect());
            let last = &results[results.len() - 1];
            println!(
                "| {time} | {threads} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {} | {} | {} |",
                m(&|r| r.skinning),
                m(&|r| r.smoothing),
                m(&|r| r.timings.check_ms),
                m(&|r| r.timings.broad_ms),
                m(&|r| r.timings.narrow_ms),
                m(&|r| r.timings.event_ms),
                m(&|r| r.timings.quality_ms),
                m(&|r| r.timings.total_ms),
                m(&|r| r.whole),
                last.events,
                last.timings.focus_vertex_count,
                match (last.timings.refocused, last.timings.widened) {
                    (_, true) => "everywhere",
                    (true, false) => "grown focus",
                    (false, false) => "no",
                }
            );
        }
    }
}
