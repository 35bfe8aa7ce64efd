//! The reusable static check ([`SelfIntersectionChecker`]) in the pattern of
//! `CollisionResolver::resolve`, on MakeHuman (53,514 welded vertices, about 107k triangles):
//! a full check of the full Delta Mush result, then a near check of the resolved positions
//! (which differ from it at the vertices the sweep moved), focused on every corner of a face
//! with a moved vertex, as `new_intersections_left` asks it.
//!
//! Per pose of `DM_BENCH_POSES` (default 9, 7, 11 and 1 s: those with new pairs) and per
//! pool of `DM_BENCH_THREADS` threads (default 1 and 2), run by run: after a refit to the rest
//! pose, the near check (`near cold`: nothing of the last refit carries over); after another
//! such refit, the full check (`full`) and the near check again (`near`: the checker last saw
//! the full result, as in the resolver). Medians of `DM_BENCH_RUNS` runs
//! (default 15) of the wall time and, on 1 thread, the mean of the pool thread's CPU time
//! (from `/proc/thread-self/schedstat`, steadier on a shared machine; the kernel updates it
//! once a tick, so a single run's figure is off by up to a tick but the mean is not), in ms.
//!
//! `cargo bench --bench checker_resolve` (`DM_BENCH_FILE=...` for another character).

mod bench_env;
#[path = "../tests/character_rig/mod.rs"]
mod character_rig;

use std::time::Instant;

use deltamush::intersections::SelfIntersectionChecker;
use deltamush::settings::Settings;
use deltamush::topology::Topology;
use glam::{DVec3, Vec3};
use rayon::ThreadPool;

/// One pose: its time, the full Delta Mush result, the resolved positions and the focus of
/// the near check.
struct Pose {
    time: f64,
    full: Vec<DVec3>,
    current: Vec<DVec3>,
    changed: Vec<bool>,
}

/// The topology and the poses of `DM_BENCH_POSES`.
fn poses() -> (Topology, Vec<Pose>) {
    let file = bench_env::file();
    let times: Vec<f64> = bench_env::list("DM_BENCH_POSES", "9,7,11,1");
    let mut rig = character_rig::rig(&file, &Settings::default());
    let topology = rig.plain.topology().clone();
    let mut out = vec![Vec3::ZERO; rig.character.mesh.positions.len()];
    let poses = times
        .into_iter()
        .map(|time| {
            let bones = rig.bones(0, time);
            rig.plain.evaluate(&bones, &mut out).expect("evaluate");
            rig.ours.evaluate(&bones, &mut out).expect("evaluate");
            let welded = |p: &[Vec3]| -> Vec<DVec3> { p.iter().map(|p| p.as_dvec3()).collect() };
            let full = welded(rig.plain.welded_positions());
            let current = welded(rig.ours.welded_positions());
            let changed = corners_of_changed_faces(&topology, &full, &current);
            Pose {
                time,
                full,
                current,
                changed,
            }
        })
        .collect();
    (topology, poses)
}

/// Every corner of a face with a vertex where `a` and `b` differ (the resolver's focus).
fn corners_of_changed_faces(topology: &Topology, a: &[DVec3], b: &[DVec3]) -> Vec<bool> {
    let mut changed = vec![false; a.len()];
    for f in 0..topology.face_count() {
        let corners = topology.face(f);
        if corners.iter().any(|&v| a[v as usize] != b[v as usize]) {
            for &v in corners {
                changed[v as usize] = true;
            }
        }
    }
    changed
}

/// CPU time of the calling thread, ms.
fn thread_cpu_ms() -> f64 {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
    let ns: f64 = text
        .split_whitespace()
        .next()
        .and_then(|t| t.parse().ok())
        .unwrap_or(f64::NAN);
    ns * 1e-6
}

/// Wall and thread CPU time (ms) of `f` on `pool`, with its result.
fn timed<T: Send>(pool: &ThreadPool, f: impl FnOnce() -> T + Send) -> (f64, f64, T) {
    let clock = Instant::now();
    let (cpu, out) = pool.install(|| {
        let start = thread_cpu_ms();
        let out = f();
        (thread_cpu_ms() - start, out)
    });
    (clock.elapsed().as_secs_f64() * 1e3, cpu, out)
}

/// Mean of `values`.
fn mean(values: Vec<f64>) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

fn main() {
    let runs: usize = bench_env::number("DM_BENCH_RUNS", 15);
    let (topology, poses) = poses();
    let pools: Vec<ThreadPool> = bench_env::list::<usize>("DM_BENCH_THREADS", "1,2")
        .into_iter()
        .map(|n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .expect("pool")
        })
        .collect();
    let mut checker = SelfIntersectionChecker::new(&topology);
    // A near check of no vertex: only the refit, to make the checker forget a pose.
    let nowhere = vec![false; topology.vertex_count()];
    println!(
        "{} welded vertices, {} triangles; medians of {runs} runs, ms (cpu: the pool thread's CPU time)",
        topology.vertex_count(),
        topology.triangles.len()
    );
    println!(
        "| pose | threads | moved | focus | pairs full / near | full | full cpu | near | near cpu | near cold | near cold cpu | near / cold |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let rest: Vec<DVec3> = topology.positions.iter().map(|p| p.as_dvec3()).collect();
    for pose in &poses {
        let moved = pose
            .full
            .iter()
            .zip(&pose.current)
            .filter(|(a, b)| a != b)
            .count();
        let focus = pose.changed.iter().filter(|&&c| c).count();
        for pool in &pools {
            let mut rows: [Vec<f64>; 6] = Default::default();
            let mut counts = (0, 0);
            for _ in 0..runs {
                // Each check as the resolver meets it: the full check of a new frame's result
                // after another state, the near check right after it; and the near check after
                // another state (nothing of the last refit carries over).
                pool.install(|| checker.intersecting_pairs_near(&topology, &rest, &nowhere));
                let (wall, cpu, near_cold) = timed(pool, || {
                    checker.intersecting_pairs_near(&topology, &pose.current, &pose.changed)
                });
                rows[4].push(wall);
                rows[5].push(cpu);
                pool.install(|| checker.intersecting_pairs_near(&topology, &rest, &nowhere));
                let (wall, cpu, full) =
                    timed(pool, || checker.intersecting_pairs(&topology, &pose.full));
                rows[0].push(wall);
                rows[1].push(cpu);
                let (wall, cpu, near) = timed(pool, || {
                    checker.intersecting_pairs_near(&topology, &pose.current, &pose.changed)
                });
                rows[2].push(wall);
                rows[3].push(cpu);
                assert_eq!(near, near_cold, "the near checks disagree");
                counts = (full.len(), near.len());
            }
            let [a, b, c, d, e, f] = rows;
            let m = [
                bench_env::median(a),
                mean(b),
                bench_env::median(c),
                mean(d),
                bench_env::median(e),
                mean(f),
            ];
            let threads = pool.current_num_threads();
            let cpu = |x: f64| {
                if threads == 1 {
                    format!("{x:.2}")
                } else {
                    "-".into()
                }
            };
            println!(
                "| t = {} | {threads} | {moved} | {focus} | {} / {} | {:.2} | {} | {:.2} | {} | {:.2} | {} | {:.2} |",
                pose.time,
                counts.0,
                counts.1,
                m[0],
                cpu(m[1]),
                m[2],
                cpu(m[3]),
                m[4],
                cpu(m[5]),
                m[2] / m[4],
            );
        }
    }
}
