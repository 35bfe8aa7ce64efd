//! The static self-intersection check against references: a brute force over every triangle
//! pair with the exact predicates on random and degenerate meshes (lattice points: coplanar,
//! touching, duplicated points; tiny, huge and offset coordinates; near-flat triangles; quads),
//! and the old implementation on real characters at posed frames; the reusable checker
//! (layout made once from the rest pose, refitted to each pose checked, with and without
//! its neighbour masks) against both.

mod character_rig;
mod intersection_reference;
mod test_rng;

use deltamush::intersections::{
    SelfIntersectionChecker, faces_intersect, find_self_intersections, intersecting_face_pairs,
    intersecting_face_pairs_near,
};
use deltamush::settings::Settings;
use deltamush::topology::{FaceList, Topology};
use glam::{DVec3, Vec3};
use intersection_reference as reference;
use test_rng::Lcg;

/// A random soup of triangles and some quads over `vertices` vertices, corners near each
/// other in index space (so faces share vertices, as in a real mesh). Welding is off: the
/// positions that matter are the ones passed to the check.
fn random_topology(seed: u64, vertices: usize, faces: usize) -> Topology {
    let mut rng = Lcg(seed);
    let (mut sizes, mut indices) = (Vec::new(), Vec::new());
    for _ in 0..faces {
        let size = if rng.unit() < 0.2 { 4 } else { 3 };
        let mut v = rng.below(vertices);
        for _ in 0..size {
            indices.push(v);
            v = (v + 1 + rng.below(6)) % vertices as u32;
        }
        sizes.push(size);
    }
    // Rest positions in general position, so that no face is flat (flat faces get no triangles).
    let rest: Vec<Vec3> = cube_points(&mut rng, vertices)
        .iter()
        .map(|p| p.as_vec3())
        .collect();
    let faces = FaceList {
        sizes: Some(&sizes),
        indices: &indices,
    };
    let topology = Topology::build(&rest, faces, -1.0).expect("topology");
    assert!(topology.triangles.len() >= faces.sizes.unwrap().len());
    topology
}

/// Points on the integer lattice `{0..side}³` (many exact coincidences and coplanarities).
fn lattice_points(rng: &mut Lcg, count: usize, side: usize) -> Vec<DVec3> {
    (0..count)
        .map(|_| {
            DVec3::new(
                rng.below(side).into(),
                rng.below(side).into(),
                rng.below(side).into(),
            )
        })
        .collect()
}

/// Uniform points in the unit cube.
fn cube_points(rng: &mut Lcg, count: usize) -> Vec<DVec3> {
    (0..count).map(|_| rng.point(1.0)).collect()
}

/// Points within `thickness` of the plane z = x / 3 + y / 7 (nearly coplanar triangles).
fn slab_points(rng: &mut Lcg, count: usize, thickness: f64) -> Vec<DVec3> {
    (0..count)
        .map(|_| {
            let (x, y) = (rng.unit(), rng.unit());
            DVec3::new(x, y, x / 3.0 + y / 7.0 + thickness * (rng.unit() - 0.5))
        })
        .collect()
}

/// Asserts that two sorted pair lists are equal, showing a few differences if not.
fn assert_same_pairs(found: &[[u32; 2]], expected: &[[u32; 2]], label: &str) {
    if found != expected {
        let extra: Vec<_> = found
            .iter()
            .filter(|p| expected.binary_search(p).is_err())
            .take(5)
            .collect();
        let missed: Vec<_> = expected
            .iter()
            .filter(|p| found.binary_search(p).is_err())
            .take(5)
            .collect();
        panic!(
            "{label}: {} pairs found, {} expected; extra {extra:?}, missed {missed:?}",
            found.len(),
            expected.len()
        );
    }
}

/// Asserts that the check and its focused variant equal the brute force at `points`, both as
/// one-shot functions and through a checker laid out from the rest pose (the points are
/// another pose: the refit path), used twice (its storage reused) and for a second focus.
fn assert_equals_brute_force(topology: &Topology, points: &[DVec3], label: &str) -> usize {
    let expected = reference::brute_force(topology, points);
    assert_same_pairs(&intersecting_face_pairs(topology, points), &expected, label);
    let mut checker = SelfIntersectionChecker::new(topology);
    for round in 0..2 {
        let found = checker.intersecting_pairs(topology, points);
        assert_same_pairs(&found, &expected, &format!("{label}: checker {round}"));
    }
    // Without the neighbour masks: every candidate tested for a shared vertex.
    let mut plain = SelfIntersectionChecker::new(topology).without_neighbour_masks();
    let found = plain.intersecting_pairs(topology, points);
    assert_same_pairs(&found, &expected, &format!("{label}: plain checker"));
    for modulus in [5, 23] {
        let focus: Vec<bool> = (0..points.len()).map(|v| v % modulus == 0).collect();
        let near = reference::brute_force_near(topology, points, &focus);
        let found = intersecting_face_pairs_near(topology, points, &focus);
        assert_same_pairs(&found, &near, &format!("{label}: near {modulus}"));
        let found = checker.intersecting_pairs_near(topology, points, &focus);
        assert_same_pairs(&found, &near, &format!("{label}: checker near {modulus}"));
        let found = plain.intersecting_pairs_near(topology, points, &focus);
        assert_same_pairs(
            &found,
            &near,
            &format!("{label}: plain checker near {modulus}"),
        );
    }
    let nothing = vec![false; points.len()];
    assert!(
        checker
            .intersecting_pairs_near(topology, points, &nothing)
            .is_empty()
    );
    expected.len()
}

#[test]
fn random_meshes_equal_brute_force() {
    let mut found = 0;
    for seed in 0..6 {
        let topology = random_topology(seed, 150, 300);
        let mut rng = Lcg(100 + seed);
        let points = cube_points(&mut rng, 150);
        found += assert_equals_brute_force(&topology, &points, &format!("cube {seed}"));
        let flat = slab_points(&mut rng, 150, 1e-13);
        found += assert_equals_brute_force(&topology, &flat, &format!("slab {seed}"));
    }
    assert!(found > 1000, "{found}");
}

#[test]
fn single_face_pairs_are_decided_as_the_check_decides_them() {
    // Every face pair of random and degenerate poses: `faces_intersect` says true exactly for
    // the brute force's pairs (and false for a face with itself).
    let mut found = 0;
    for seed in 0..3 {
        let topology = random_topology(seed, 120, 240);
        let mut rng = Lcg(300 + seed);
        let poses = [cube_points(&mut rng, 120), lattice_points(&mut rng, 120, 4)];
        for points in &poses {
            let expected = reference::brute_force(&topology, points);
            let faces = topology.face_count() as u32;
            for f in 0..faces {
                assert!(!faces_intersect(&topology, points, f, f));
                for g in f + 1..faces {
                    let listed = expected.binary_search(&[f, g]).is_ok();
                    assert_eq!(faces_intersect(&topology, points, f, g), listed, "{f} {g}");
                    assert_eq!(faces_intersect(&topology, points, g, f), listed, "{g} {f}");
                    found += usize::from(listed);
                }
            }
        }
    }
    assert!(found > 300, "{found}");
}

#[test]
fn degenerate_meshes_equal_brute_force() {
    let mut found = 0;
    for seed in 0..6 {
        let topology = random_topology(seed, 120, 260);
        let mut rng = Lcg(200 + seed);
        // A 4³ lattice: coincident points, shared edges and planes, touching corners.
        let lattice = lattice_points(&mut rng, 120, 4);
        found += assert_equals_brute_force(&topology, &lattice, &format!("lattice {seed}"));
        // All in one plane.
        let mut flat = lattice.clone();
        flat.iter_mut().for_each(|p| p.z = 1.0);
        found += assert_equals_brute_force(&topology, &flat, &format!("plane {seed}"));
        // Everything on one line, and everything at one point.
        let line: Vec<DVec3> = lattice.iter().map(|p| DVec3::splat(p.x)).collect();
        found += assert_equals_brute_force(&topology, &line, &format!("line {seed}"));
        let point = vec![DVec3::ONE; lattice.len()];
        assert_equals_brute_force(&topology, &point, &format!("point {seed}"));
    }
    assert!(found > 1000, "{found}");
}

#[test]
fn scaled_and_offset_meshes_equal_brute_force() {
    let topology = random_topology(7, 120, 260);
    let mut rng = Lcg(300);
    let lattice = lattice_points(&mut rng, 120, 4);
    let cube = cube_points(&mut rng, 120);
    // 2^±k scales (2^320: beyond the floating-point filter's range), and small triangles far
    // from the origin.
    for k in [-300, -200, -100, -30, 30, 100, 200, 320] {
        let scale = 2f64.powi(k);
        for (name, points) in [("lattice", &lattice), ("cube", &cube)] {
            let scaled: Vec<DVec3> = points.iter().map(|&p| p * scale).collect();
            assert_equals_brute_force(&topology, &scaled, &format!("{name} 2^{k}"));
        }
    }
    for offset in [1e3, 1e8, 3e15] {
        let shifted: Vec<DVec3> = lattice
            .iter()
            .map(|&p| p + DVec3::new(offset, -offset, 0.5))
            .collect();
        assert_equals_brute_force(&topology, &shifted, &format!("lattice + {offset}"));
        let shifted: Vec<DVec3> = cube
            .iter()
            .map(|&p| p * 1e-3 + DVec3::splat(offset))
            .collect();
        assert_equals_brute_force(&topology, &shifted, &format!("cube + {offset}"));
    }
}

#[test]
fn single_precision_entry_point_agrees() {
    let topology = random_topology(3, 150, 300);
    let points: Vec<Vec3> = cube_points(&mut Lcg(9), 150)
        .iter()
        .map(|p| p.as_vec3())
        .collect();
    let doubles: Vec<DVec3> = points.iter().map(|p| p.as_dvec3()).collect();
    assert_eq!(
        find_self_intersections(&topology, &points),
        reference::brute_force(&topology, &doubles)
    );
}

/// Posed frames of real characters: `(file, animation, time)`.
const FRAMES: [(&str, usize, f64); 4] = [
    ("MakeHuman_female_game_engine_subdiv1.glb", 0, 9.0),
    ("MakeHuman_female_game_engine_subdiv1.glb", 0, 7.0),
    ("Fox.glb", 0, 1.71),
    ("BCN_Epileptic.glb", 0, 1.1),
];

#[test]
fn posed_characters_equal_the_old_check() {
    // One checker per character, laid out from the rest pose, checking every frame and the
    // mush in turn (refitted each time).
    let mut checkers: Vec<(&str, SelfIntersectionChecker)> = Vec::new();
    for (file, animation, time) in FRAMES {
        let mut rig = character_rig::rig(file, &Settings::default());
        let character_rig::PlainPose {
            topology,
            mush,
            full: posed,
        } = rig.plain_pose(animation, time);
        if checkers.last().is_none_or(|(f, _)| *f != file) {
            checkers.push((file, SelfIntersectionChecker::new(&topology)));
        }
        let checker = &mut checkers.last_mut().expect("a checker").1;
        for (name, points) in [("posed", &posed), ("mush", &mush)] {
            let label = format!("{file} t = {time} {name}");
            let old = reference::face_pairs(&topology, points);
            assert_same_pairs(&intersecting_face_pairs(&topology, points), &old, &label);
            let found = checker.intersecting_pairs(&topology, points);
            assert_same_pairs(&found, &old, &format!("{label}: checker"));
            // The focus: every vertex of a face in an old pair, and a scattering elsewhere.
            let mut focus: Vec<bool> = (0..points.len()).map(|v| v % 97 == 0).collect();
            for &f in old.iter().flatten() {
                focus[topology.face(f as usize)[0] as usize] = true;
            }
            let old_near = reference::face_pairs_near(&topology, points, &focus);
            let near = intersecting_face_pairs_near(&topology, points, &focus);
            assert_same_pairs(&near, &old_near, &format!("{label}: near"));
            let near = checker.intersecting_pairs_near(&topology, points, &focus);
            assert_same_pairs(&near, &old_near, &format!("{label}: checker near"));
            if file.starts_with("MakeHuman") {
                assert!(old.len() > 100, "{label}: {}", old.len());
            }
        }
    }
}

#[test]
fn tiny_meshes() {
    for faces in [0, 1, 2, 5] {
        let topology = random_topology(11 + faces as u64, 12, faces);
        let points = cube_points(&mut Lcg(faces as u64), 12);
        assert_equals_brute_force(&topology, &points, &format!("{faces} faces"));
    }
}

/// `base` with the vertices `moves(v)` at `other`.
fn mixed(base: &[DVec3], other: &[DVec3], moves: impl Fn(usize) -> bool) -> Vec<DVec3> {
    (0..base.len())
        .map(|v| if moves(v) { other[v] } else { base[v] })
        .collect()
}

#[test]
fn checker_refits_partial_changes_as_a_fresh_check() {
    // One checker, each state a partial change of the last (one vertex, a scattering, a share
    // of the vertices, a region, the resolver's own result, all but one, none), through the full
    // and the near check in turn: each must equal the one-shot checks of that state.
    let file = "MakeHuman_female_game_engine_subdiv1.glb";
    let mut rig = character_rig::rig(file, &Settings::default());
    let character_rig::PlainPose {
        topology,
        mush,
        full,
    } = rig.plain_pose(0, 9.0);
    let mut out = vec![Vec3::ZERO; rig.character.mesh.positions.len()];
    let bones = rig.bones(0, 9.0);
    rig.ours.evaluate(&bones, &mut out).expect("evaluate");
    let resolved: Vec<DVec3> = rig
        .ours
        .welded_positions()
        .iter()
        .map(|p| p.as_dvec3())
        .collect();
    let n = full.len();
    let mut rng = Lcg(41);
    let scattered: Vec<bool> = (0..n).map(|_| rng.unit() < 0.01).collect();
    let share: Vec<bool> = (0..n).map(|_| rng.unit() < 0.2).collect();
    let region = |p: DVec3| p.distance(full[1234]) < 0.15 * f64::from(rig.diagonal);
    let mut checker = SelfIntersectionChecker::new(&topology);
    let mut state = full.clone();
    let steps: Vec<(&str, Vec<DVec3>)> = vec![
        ("full", full.clone()),
        ("one vertex", mixed(&full, &mush, |v| v == 777)),
        ("1% scattered", mixed(&full, &mush, |v| scattered[v])),
        ("20% scattered", mixed(&full, &mush, |v| share[v])),
        ("a region", mixed(&full, &mush, |v| region(full[v]))),
        ("resolved", resolved.clone()),
        ("all but one", mixed(&mush, &full, |v| v == 5)),
        ("unchanged", mixed(&mush, &full, |v| v == 5)),
        ("back", full.clone()),
    ];
    for (round, (name, next)) in steps.into_iter().enumerate() {
        let moved = state.iter().zip(&next).filter(|(a, b)| a != b).count();
        let label = format!("{name} ({moved} moved)");
        // The focus of the resolver's near check: every vertex of a face with a moved one.
        let mut focus = vec![false; n];
        for f in 0..topology.face_count() {
            let corners = topology.face(f);
            if corners
                .iter()
                .any(|&v| state[v as usize] != next[v as usize])
            {
                corners.iter().for_each(|&v| focus[v as usize] = true);
            }
        }
        let expected = intersecting_face_pairs_near(&topology, &next, &focus);
        let near = checker.intersecting_pairs_near(&topology, &next, &focus);
        assert_same_pairs(&near, &expected, &format!("{label}: near"));
        if round % 2 == 0 {
            let expected = intersecting_face_pairs(&topology, &next);
            let found = checker.intersecting_pairs(&topology, &next);
            assert_same_pairs(&found, &expected, &format!("{label}: full"));
        }
        state = next;
    }
}

#[test]
#[should_panic(expected = "one position per welded vertex")]
fn checker_refuses_points_of_another_mesh() {
    let topology = random_topology(5, 150, 300);
    let mut checker = SelfIntersectionChecker::new(&topology);
    let points = cube_points(&mut Lcg(1), 149);
    checker.intersecting_pairs(&topology, &points);
}
