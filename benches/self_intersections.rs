//! The full-mesh static self-intersection check on MakeHuman (53,514 welded vertices, about
//! 107k triangles) posed by plain Delta Mush at the fists pose (t = 9 s), on 1 and 2 threads:
//! the library's check against the old one (median-split f64 BVH, a root query per triangle,
//! every candidate decided with the exact predicates; `tests/intersection_reference`) in the
//! same run, and a table of each one's phases (medians of `DM_BENCH_RUNS` runs, default 9);
//! and the focused check (focus: the faces of every intersecting pair and their neighbours, or
//! of one pair in 100) against the old one (a hierarchy over the focus triangles queried by
//! every triangle).
//!
//! Then the reusable checker ([`SelfIntersectionChecker`], layout made once from the rest
//! pose, refitted per call) against the one-shot functions, interleaved run by run in the
//! same process, at the poses t = 9 s and t = 5 s (`DM_BENCH_POSES` to change): medians of
//! `DM_BENCH_RUNS` runs and their ratio, full and focused checks, 1 and 2 threads.
//!
//! Then the checker without its neighbour masks against the checker with them, interleaved
//! in the same way, and the time to make the checker.
//!
//! `cargo bench --bench self_intersections` (`DM_BENCH_FILE=... DM_BENCH_TIME=7` to change;
//! `-- none` skips the Criterion part).

mod bench_env;
#[path = "../tests/character_rig/mod.rs"]
mod character_rig;
#[path = "../tests/intersection_reference/mod.rs"]
mod intersection_reference;

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use deltamush::intersections::triangle_tree::{PosedMesh, TriangleTree};
use deltamush::intersections::{
    SelfIntersectionChecker, intersecting_face_pairs, intersecting_face_pairs_near,
};
use deltamush::settings::Settings;
use deltamush::topology::Topology;
use glam::{DVec3, Vec3};
use rayon::ThreadPool;

/// Welded positions at a time (s).
type Pose = (f64, Vec<DVec3>);

/// The topology and the welded positions of plain Delta Mush at the chosen pose, then at each
/// of `DM_BENCH_POSES` (default 9 and 5 s).
fn posed() -> (Topology, Vec<DVec3>, Vec<Pose>) {
    let file = bench_env::file();
    let time: f64 = bench_env::number("DM_BENCH_TIME", 9.0);
    let poses: Vec<f64> = bench_env::list("DM_BENCH_POSES", "9,5");
    let mut rig = character_rig::rig(&file, &Settings::default());
    let mut pose = |time: f64| -> Vec<DVec3> {
        let bones = rig.bones(0, time);
        let mut out = vec![Vec3::ZERO; rig.character.mesh.positions.len()];
        rig.plain.evaluate(&bones, &mut out).expect("evaluate");
        let welded = rig.plain.welded_positions();
        welded.iter().map(|p| p.as_dvec3()).collect()
    };
    let points = pose(time);
    let others = poses.iter().map(|&t| (t, pose(t))).collect();
    (rig.plain.topology().clone(), points, others)
}

/// Times `old` and `new` alternately `runs` times on `pool` (so both see the same load),
/// checks that they agree, and prints their medians and ratio as a table row.
fn interleaved(
    label: &str,
    runs: usize,
    pool: &ThreadPool,
    mut old: impl FnMut() -> Vec<[u32; 2]> + Send,
    mut new: impl FnMut() -> Vec<[u32; 2]> + Send,
) {
    let (mut t_old, mut t_new) = (Vec::new(), Vec::new());
    let mut pairs = 0;
    for _ in 0..runs {
        let clock = Instant::now();
        let a = pool.install(&mut old);
        t_old.push(ms(clock));
        let clock = Instant::now();
        let b = pool.install(&mut new);
        t_new.push(ms(clock));
        assert_eq!(a, b, "{label}: the checker disagrees");
        pairs = a.len();
    }
    let (old, new) = (bench_env::median(t_old), bench_env::median(t_new));
    println!(
        "| {label} | {} | {pairs} | {old:.2} | {new:.2} | {:.2} |",
        pool.current_num_threads(),
        new / old
    );
}

/// The one-shot functions against the reusable checker (made once from the rest pose) at
/// each pose: full check, and focused on the faces of the pairs and on one pair in 100.
fn checker_table(topology: &Topology, poses: &[Pose], pools: &[ThreadPool]) {
    let runs: usize = bench_env::number("DM_BENCH_RUNS", 9);
    let mut checker = SelfIntersectionChecker::new(topology);
    println!("one-shot (old) against the checker (new), interleaved; medians of {runs} runs, ms");
    println!("| check | threads | pairs | old | new | new / old |");
    println!("|---|---|---|---|---|---|");
    for (time, points) in poses {
        let pairs = intersecting_face_pairs(topology, points);
        let few: Vec<[u32; 2]> = pairs.iter().step_by(100).copied().collect();
        let foci = [
            ("near", focus_around(topology, &pairs)),
            ("near 1%", focus_around(topology, &few)),
        ];
        for pool in pools {
            interleaved(
                &format!("t = {time} full"),
                runs,
                pool,
                || intersecting_face_pairs(topology, points),
                || checker.intersecting_pairs(topology, points),
            );
            for (name, focus) in &foci {
                interleaved(
                    &format!("t = {time} {name}"),
                    runs,
                    pool,
                    || intersecting_face_pairs_near(topology, points, focus),
                    || checker.intersecting_pairs_near(topology, points, focus),
                );
            }
        }
    }
}

/// The checker without its neighbour masks (old: every box-overlap candidate tested for a
/// shared vertex) against the checker with them (new), interleaved at each pose; and the
/// time to make the checker.
fn mask_table(topology: &Topology, poses: &[Pose], pools: &[ThreadPool]) {
    let runs: usize = bench_env::number("DM_BENCH_RUNS", 9);
    for pool in pools {
        let times = (0..runs.min(5)).map(|_| {
            let clock = Instant::now();
            black_box(pool.install(|| SelfIntersectionChecker::new(topology)));
            ms(clock)
        });
        println!(
            "making the checker (layout and neighbour masks), {} threads: {:.2} ms",
            pool.current_num_threads(),
            bench_env::median(times.collect())
        );
    }
    let mut plain = SelfIntersectionChecker::new(topology).without_neighbour_masks();
    let mut masked = SelfIntersectionChecker::new(topology);
    println!(
        "checker without (old) against with (new) neighbour masks, interleaved; medians of {runs} runs, ms"
    );
    println!("| check | threads | pairs | old | new | new / old |");
    println!("|---|---|---|---|---|---|");
    for (time, points) in poses {
        let pairs = intersecting_face_pairs(topology, points);
        let focus = focus_around(topology, &pairs);
        for pool in pools {
            interleaved(
                &format!("t = {time} full"),
                runs,
                pool,
                || plain.intersecting_pairs(topology, points),
                || masked.intersecting_pairs(topology, points),
            );
            interleaved(
                &format!("t = {time} near"),
                runs,
                pool,
                || plain.intersecting_pairs_near(topology, points, &focus),
                || masked.intersecting_pairs_near(topology, points, &focus),
            );
        }
    }
}

/// The vertices of the faces of `pairs` and their neighbours (a focus like the resolver's).
fn focus_around(topology: &Topology, pairs: &[[u32; 2]]) -> Vec<bool> {
    let mut focus = vec![false; topology.vertex_count()];
    for &f in pairs.iter().flatten() {
        for &v in topology.face(f as usize) {
            focus[v as usize] = true;
            for &w in topology.neighbors(v) {
                focus[w as usize] = true;
            }
        }
    }
    focus
}

/// Milliseconds since `clock`.
fn ms(clock: Instant) -> f64 {
    clock.elapsed().as_secs_f64() * 1e3
}

/// Phase times (ms) and counts of one run of the old check.
fn old_phases(topology: &Topology, points: &[DVec3]) -> ([f64; 4], [usize; 2]) {
    use intersection_reference as old;
    let clock = Instant::now();
    let boxes = old::boxes(topology, points);
    let t_boxes = ms(clock);
    let clock = Instant::now();
    let tree = old::tree(&boxes);
    let t_tree = ms(clock);
    let clock = Instant::now();
    let candidates = old::candidates(topology, &boxes, &tree);
    let t_traverse = ms(clock);
    let clock = Instant::now();
    let pairs = old::decide_all(topology, points, &candidates);
    let t_decide = ms(clock);
    (
        [t_boxes, t_tree, t_traverse, t_decide],
        [candidates.len(), pairs.len()],
    )
}

/// Phase times (ms) and counts of one run of the library's check: the posed mesh (bounds of
/// the points, the filter's scale), the tree (triangle boxes made on the fly, Morton order,
/// levels, entries), the traversal with the decisions, sorting; and apart (not in the
/// total) a traversal that only counts the box-overlap candidates.
fn new_phases(topology: &Topology, points: &[DVec3]) -> ([f64; 5], [usize; 2]) {
    let clock = Instant::now();
    let mesh = PosedMesh::new(topology, points);
    let all: Vec<u32> = (0..topology.triangles.len() as u32).collect();
    let t_mesh = ms(clock);
    let clock = Instant::now();
    let tree = TriangleTree::build(&mesh, &all);
    let t_tree = ms(clock);
    let clock = Instant::now();
    let mut pairs = tree.intersecting_pairs(&mesh);
    let t_decide = ms(clock);
    let clock = Instant::now();
    pairs.sort_unstable();
    pairs.dedup();
    let t_sort = ms(clock);
    let clock = Instant::now();
    let counts = tree.box_tree().self_overlaps(|| 0usize, |n, _, _| *n += 1);
    let t_count = ms(clock);
    (
        [t_mesh, t_tree, t_decide, t_sort, t_count],
        [counts.iter().sum(), pairs.len()],
    )
}

/// Prints the phase medians of `runs` runs of `phases` as a table row.
fn phase_row<const N: usize, const TIMED: usize>(
    label: &str,
    runs: usize,
    pool: &ThreadPool,
    phases: impl Fn() -> ([f64; N], [usize; 2]) + Sync,
) {
    let results: Vec<([f64; N], [usize; 2])> = (0..runs).map(|_| pool.install(&phases)).collect();
    let cells: Vec<String> = (0..N)
        .map(|k| {
            format!(
                "{:.2}",
                bench_env::median(results.iter().map(|r| r.0[k]).collect())
            )
        })
        .collect();
    let total = bench_env::median(results.iter().map(|r| r.0[..TIMED].iter().sum()).collect());
    let [candidates, pairs] = results[0].1;
    println!(
        "| {label} | {} | {} | {total:.2} | {} {candidates} | {pairs} |",
        pool.current_num_threads(),
        cells[..TIMED].join(" | "),
        cells[TIMED..]
            .iter()
            .map(|c| format!("{c} |"))
            .collect::<String>()
    );
}

fn self_intersections(c: &mut Criterion) {
    let (topology, points, poses) = posed();
    let runs: usize = bench_env::number("DM_BENCH_RUNS", 9);
    let pools: Vec<ThreadPool> = [1, 2]
        .map(|n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
        })
        .into();
    checker_table(&topology, &poses, &pools);
    mask_table(&topology, &poses, &pools);
    println!(
        "{} welded vertices, {} triangles; phase medians of {runs} runs, ms",
        points.len(),
        topology.triangles.len()
    );
    println!(
        "| check | threads | boxes | tree | traversal | decisions | total | candidates | pairs |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for pool in &pools {
        phase_row::<4, 4>("old", runs, pool, || old_phases(&topology, &points));
    }
    println!(
        "| check | threads | mesh | tree | traversal + decisions | sort | total | counting traversal | candidates | pairs |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for pool in &pools {
        phase_row::<5, 4>("new", runs, pool, || new_phases(&topology, &points));
    }
    let pairs = intersection_reference::face_pairs(&topology, &points);
    // Every pair's faces, and one pair in 100 (more like the resolver's focus after a sweep).
    let few: Vec<[u32; 2]> = pairs.iter().step_by(100).copied().collect();
    let foci = [
        ("near", focus_around(&topology, &pairs)),
        ("near 1%", focus_around(&topology, &few)),
    ];
    for (name, focus) in &foci {
        let count = focus.iter().filter(|&&f| f).count();
        println!(
            "\"{name}\": {count} of {} vertices in the focus",
            focus.len()
        );
    }
    let mut group = c.benchmark_group("self_intersections");
    group.sample_size(10);
    for pool in &pools {
        let threads = pool.current_num_threads();
        group.bench_function(format!("old/{threads}t"), |b| {
            b.iter(|| {
                pool.install(|| intersection_reference::face_pairs(&topology, black_box(&points)))
            })
        });
        group.bench_function(format!("new/{threads}t"), |b| {
            b.iter(|| pool.install(|| intersecting_face_pairs(&topology, black_box(&points))))
        });
        for (name, focus) in &foci {
            let old = |points: &[DVec3]| {
                intersection_reference::face_pairs_near(&topology, points, focus)
            };
            let new = |points: &[DVec3]| intersecting_face_pairs_near(&topology, points, focus);
            group.bench_function(format!("old {name}/{threads}t"), |b| {
                b.iter(|| pool.install(|| old(black_box(&points))))
            });
            group.bench_function(format!("new {name}/{threads}t"), |b| {
                b.iter(|| pool.install(|| new(black_box(&points))))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, self_intersections);
criterion_main!(benches);
