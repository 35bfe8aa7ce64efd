//! The sweep's broad phase (`candidate_pairs`) against the previous implementation (the
//! general `focused_candidates` / `swept_candidates`, a comparison sort, conversion to
//! pairs), timed alternately on the same inputs, on 1 and 2 threads: the motions of one
//! evaluation of MakeHuman at the worst poses (fists at t = 9 s, hug at t = 7 s). Checks
//! that both give the same pairs, then prints medians and their ratio.
//!
//! The inputs: the main sweep from the mush to the full Delta Mush result, focused on the
//! vertices within `FOCUS_RINGS` rings of the new intersections (as the resolver does), and a
//! quality-pass-like motion in which every third focus vertex moves halfway back to the
//! mush (focus: the moving vertices). `DM_BROAD_DUMPS=dir` reads real sweep inputs instead
//! (files `*.bin`: vertex count u64, margin f64, start then end positions as f64 triples, one
//! focus byte per vertex, 2 meaning no focus; all little-endian).
//!
//! `DM_BROAD_LAYOUT=1` gives the mesh the [`BroadLayout`] of its rest pose, as the resolver
//! does (the new search then runs over the trees laid out once; implies the incidence).
//!
//! `DM_BROAD_INCIDENCE=1` gives the mesh its [`ElementIncidence`], as the sweep does (the
//! focused search then gathers the elements around a small focus instead of scanning).
//!
//! `DM_BROAD_NEW_ONLY=1` times only the new search (after the same check).
//!
//! `cargo bench --bench broad_frames` (`DM_BENCH_TIMES=9,7`, `DM_BENCH_RUNS=15`).

mod bench_env;
#[path = "../tests/character_rig/mod.rs"]
mod character_rig;

use std::time::Instant;

use deltamush::ccd::broad::{
    ElementIncidence, SweptMesh, focused_candidates, swept_candidates, triangle_edges,
};
use deltamush::ccd::laid_out::BroadLayout;
use deltamush::intersections::intersecting_face_pairs;
use deltamush::settings::Settings;
use deltamush::sweep::pairs::{Pair, candidate_pairs};
use deltamush::sweep::{CollisionKind, FOCUS_RINGS};
use deltamush::topology::Topology;
use glam::DVec3;
use rayon::prelude::*;

/// One sweep's input.
struct Case {
    name: String,
    start: Vec<DVec3>,
    end: Vec<DVec3>,
    focus: Option<Vec<bool>>,
    margin: f64,
}

/// The previous `candidate_pairs`: the general focused search, sorted, then converted.
fn old_candidate_pairs(mesh: &SweptMesh<'_>, margin: f64, focus: Option<&[bool]>) -> Vec<Pair> {
    let mut found = match focus {
        Some(focus) => focused_candidates(mesh, margin, false, focus),
        None => swept_candidates(mesh, margin, false),
    };
    found.sort();
    let vertex_face = found.vertex_face.par_iter().map(|&[v, t]| {
        let [a, b, c] = mesh.triangles[t as usize];
        Pair {
            kind: CollisionKind::VertexFace,
            vertices: [v, a, b, c],
        }
    });
    let edge_edge = found.edge_edge.par_iter().map(|&[a, b]| {
        let (ea, eb) = (mesh.edges[a as usize], mesh.edges[b as usize]);
        Pair {
            kind: CollisionKind::EdgeEdge,
            vertices: [ea[0], ea[1], eb[0], eb[1]],
        }
    });
    vertex_face.chain(edge_edge).collect()
}

/// Vertices within `FOCUS_RINGS` rings of the faces of `pairs`.
fn region_around(topology: &Topology, pairs: &[[u32; 2]]) -> Vec<bool> {
    let mut region = vec![false; topology.vertex_count()];
    for &f in pairs.iter().flatten() {
        for &v in topology.face(f as usize) {
            region[v as usize] = true;
        }
    }
    for _ in 0..FOCUS_RINGS {
        let previous = region.clone();
        for (v, inside) in region.iter_mut().enumerate() {
            *inside |= topology
                .neighbors(v as u32)
                .iter()
                .any(|&n| previous[n as usize]);
        }
    }
    region
}

/// The main sweep and a quality-pass-like motion at `time`.
fn pose_cases(rig: &mut character_rig::Rig, settings: &Settings, time: f64) -> Vec<Case> {
    let character_rig::PlainPose {
        topology,
        mush,
        full,
    } = rig.plain_pose(0, time);
    let mut fresh = intersecting_face_pairs(&topology, &full);
    let rest_points: Vec<DVec3> = topology.positions.iter().map(|p| p.as_dvec3()).collect();
    let mut rest = intersecting_face_pairs(&topology, &rest_points);
    rest.sort_unstable();
    fresh.retain(|p| rest.binary_search(p).is_err());
    let focus = region_around(&topology, &fresh);
    let margin = f64::from(settings.collisions.min_separation) * f64::from(rig.diagonal);
    let mut pass_end = full.clone();
    let mut rank = 0;
    for v in (0..full.len()).filter(|&v| focus[v]) {
        rank += 1;
        if rank % 3 == 0 {
            pass_end[v] = (mush[v] + full[v]) * 0.5;
        }
    }
    let moving = (0..full.len()).map(|v| full[v] != pass_end[v]).collect();
    vec![
        Case {
            name: format!("t={time} main"),
            start: mush,
            end: full.clone(),
            focus: Some(focus),
            margin,
        },
        Case {
            name: format!("t={time} pass"),
            start: full,
            end: pass_end,
            focus: Some(moving),
            margin,
        },
    ]
}

/// The sweep inputs stored in `dir` (see the module documentation).
fn dumped_cases(dir: &str) -> Vec<Case> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("dump directory")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "bin"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|path| {
            let bytes = std::fs::read(path).expect("dump");
            let word = |k: usize| <[u8; 8]>::try_from(&bytes[8 * k..8 * k + 8]).unwrap();
            let count = u64::from_le_bytes(word(0)) as usize;
            let real = |k: usize| f64::from_le_bytes(word(k));
            let point = |i: usize| DVec3::new(real(2 + 3 * i), real(3 + 3 * i), real(4 + 3 * i));
            let flags = &bytes[16 + 48 * count..];
            Case {
                name: path.file_stem().unwrap().to_string_lossy().into_owned(),
                start: (0..count).map(point).collect(),
                end: (count..2 * count).map(point).collect(),
                focus: (flags[0] != 2).then(|| flags.iter().map(|&f| f == 1).collect()),
                margin: real(1),
            }
        })
        .collect()
}

fn main() {
    let file = "MakeHuman_female_game_engine_subdiv1.glb";
    let times: Vec<f64> = bench_env::list("DM_BENCH_TIMES", "9,7");
    let runs: usize = bench_env::number("DM_BENCH_RUNS", 15);
    let settings = Settings::default();
    let mut rig = character_rig::rig(file, &settings);
    let cases: Vec<Case> = match std::env::var("DM_BROAD_DUMPS") {
        Ok(dir) => dumped_cases(&dir),
        Err(_) => times
            .iter()
            .flat_map(|&t| pose_cases(&mut rig, &settings, t))
            .collect(),
    };
    let new_only = std::env::var("DM_BROAD_NEW_ONLY").is_ok();
    let triangles = rig.plain.topology().triangles.clone();
    let edges = triangle_edges(&triangles);
    let layout = std::env::var("DM_BROAD_LAYOUT").is_ok().then(|| {
        let topology = rig.plain.topology();
        let rest: Vec<DVec3> = topology.positions.iter().map(|p| p.as_dvec3()).collect();
        BroadLayout::new(&rest, &triangles, &edges)
    });
    let incidence = (std::env::var("DM_BROAD_INCIDENCE").is_ok() || layout.is_some())
        .then(|| ElementIncidence::new(rig.plain.topology().vertex_count(), &triangles, &edges));
    println!("{file}, candidate_pairs, medians of {runs} alternating runs, milliseconds");
    println!("| case | threads | focus | moving | candidates | old | new | new / old |");
    println!("|---|---|---|---|---|---|---|---|");
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for case in &cases {
            let mesh = SweptMesh {
                start: &case.start,
                end: &case.end,
                triangles: &triangles,
                edges: &edges,
                incidence: incidence.as_ref(),
                layout: layout.as_ref(),
            };
            let focus = case.focus.as_deref();
            let time = |f: &(dyn Fn() -> Vec<Pair> + Sync)| {
                let clock = Instant::now();
                let pairs = pool.install(f);
                (clock.elapsed().as_secs_f64() * 1e3, pairs)
            };
            let old = || old_candidate_pairs(&mesh, case.margin, focus);
            let new = || candidate_pairs(&mesh, case.margin, focus);
            let (_, expected) = time(&old);
            let (_, found) = time(&new);
            assert!(found == expected, "{}: the pairs differ", case.name);
            let (mut old_ms, mut new_ms) = (Vec::new(), Vec::new());
            for _ in 0..runs {
                if !new_only {
                    old_ms.push(time(&old).0);
                }
                new_ms.push(time(&new).0);
            }
            let o = if new_only {
                f64::NAN
            } else {
                bench_env::median(old_ms)
            };
            let n = bench_env::median(new_ms);
            let moving = (0..case.start.len()).filter(|&v| case.start[v] != case.end[v]);
            let focus_count = focus.map_or(case.start.len(), |f| f.iter().filter(|&&x| x).count());
            println!(
                "| {} | {threads} | {focus_count} | {} | {} | {o:.2} | {n:.2} | {:.2} |",
                case.name,
                moving.count(),
                found.len(),
                n / o
            );
        }
    }
}
