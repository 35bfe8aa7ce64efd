//! The broad phase against a brute force on random moving meshes, and against the marked
//! pairs of the CCD simulation scenes (every pair that collides must be a candidate).

mod ccd_mesh;
#[path = "character_rig/mod.rs"]
mod character_rig;
mod test_rng;

use std::collections::HashMap;

use deltamush::ccd::broad::{
    Aabb, Candidates, ElementIncidence, SweptMesh, focused_candidates, focused_triangle_pairs,
    overlapping_triangle_pairs, shares_vertex, swept_candidates, triangle_edges,
};
use deltamush::ccd::diagonal::DiagonalBox;
use deltamush::ccd::focused::sorted_candidates;
use deltamush::ccd::laid_out::BroadLayout;
use deltamush::ccd::narrow::{CcdOptions, edge_edge_ccd, vertex_face_ccd};
use deltamush::settings::Settings;
use glam::DVec3;
use rayon::prelude::*;
use test_rng::Lcg;

/// A random triangle soup on shared vertices, moving by random displacements (some still).
fn random_motion(
    seed: u64,
    vertices: usize,
    triangles: usize,
) -> (Vec<DVec3>, Vec<DVec3>, Vec<[u32; 3]>) {
    let mut rng = Lcg(seed);
    let start: Vec<DVec3> = (0..vertices).map(|_| rng.point(10.0)).collect();
    let end: Vec<DVec3> = start
        .iter()
        .map(|&p| {
            if rng.unit() < 0.3 {
                p
            } else {
                p + rng.point(1.0) - DVec3::splat(0.5)
            }
        })
        .collect();
    let tris = (0..triangles)
        .map(|_| {
            let a = rng.below(vertices);
            // Triangles are local: corners near each other in index space, like a real mesh.
            let b = (a + 1 + rng.below(5)) % vertices as u32;
            let c = (b + 1 + rng.below(5)) % vertices as u32;
            [a, b, c]
        })
        .filter(|t| t[0] != t[2])
        .collect();
    (start, end, tris)
}

/// The box of the start and end positions of the vertices `ids`, inflated by `margin`.
fn swept_box(mesh: &SweptMesh<'_>, ids: &[u32], margin: f64) -> Aabb {
    let ends = |&v: &u32| [mesh.start[v as usize], mesh.end[v as usize]];
    Aabb::of_points(ids.iter().flat_map(ends)).inflated(margin)
}

/// The two bounds the broad phase tests for the element with vertices `ids`: its box and
/// its diagonal extents, both grown for `margin`.
fn swept_bounds(mesh: &SweptMesh<'_>, ids: &[u32], margin: f64) -> (Aabb, DiagonalBox) {
    (
        swept_box(mesh, ids, margin),
        mesh.swept_diagonal(ids, margin),
    )
}

/// Whether two elements with these [`swept_bounds`] may meet: both bounds overlap.
fn bounds_meet((a, ad): &(Aabb, DiagonalBox), (b, bd): &(Aabb, DiagonalBox)) -> bool {
    a.overlaps(b) && ad.overlaps(bd)
}

/// Whether the elements `a` and `b` may meet ([`bounds_meet`]).
fn may_meet(mesh: &SweptMesh<'_>, a: &[u32], b: &[u32], margin: f64) -> bool {
    bounds_meet(
        &swept_bounds(mesh, a, margin),
        &swept_bounds(mesh, b, margin),
    )
}

/// Whether one of the vertices `ids` moves.
fn any_moves(mesh: &SweptMesh<'_>, ids: &[u32]) -> bool {
    ids.iter()
        .any(|&v| mesh.start[v as usize] != mesh.end[v as usize])
}

/// Every pair the broad phase must return, by testing all pairs.
fn brute_force(mesh: &SweptMesh<'_>, margin: f64, keep_static: bool) -> Candidates {
    let moves = |ids: &[u32]| keep_static || any_moves(mesh, ids);
    let mut found = Candidates::default();
    for v in 0..mesh.start.len() as u32 {
        for (t, tri) in mesh.triangles.iter().enumerate() {
            let ids = [v, tri[0], tri[1], tri[2]];
            if !tri.contains(&v) && moves(&ids) && may_meet(mesh, &[v], tri, margin) {
                found.vertex_face.push([v, t as u32]);
            }
        }
    }
    for (a, ea) in mesh.edges.iter().enumerate() {
        for (b, eb) in mesh.edges.iter().enumerate().skip(a + 1) {
            let ids = [ea[0], ea[1], eb[0], eb[1]];
            if !shares_vertex(ea, eb) && moves(&ids) && may_meet(mesh, ea, eb, margin) {
                found.edge_edge.push([a as u32, b as u32]);
            }
        }
    }
    found
}

#[test]
fn bvh_equals_brute_force_on_random_meshes() {
    for (seed, vertices, triangles, margin) in
        [(1, 300, 500, 0.0), (2, 800, 1500, 0.05), (3, 60, 200, 0.5)]
    {
        let (start, end, tris) = random_motion(seed, vertices, triangles);
        let edges = triangle_edges(&tris);
        let mesh = SweptMesh {
            start: &start,
            end: &end,
            triangles: &tris,
            edges: &edges,
            incidence: None,
            layout: None,
        };
        for keep_static in [false, true] {
            let mut fast = swept_candidates(&mesh, margin, keep_static);
            fast.sort();
            let slow = brute_force(&mesh, margin, keep_static);
            assert!(!slow.is_empty(), "the test mesh has candidates");
            assert_eq!(
                fast, slow,
                "seed {seed}, margin {margin}, keep_static {keep_static}"
            );
        }
    }
}

#[test]
fn focused_candidates_are_the_pairs_touching_the_focus() {
    let (start, end, tris) = random_motion(4, 600, 1200);
    let edges = triangle_edges(&tris);
    let mesh = SweptMesh {
        start: &start,
        end: &end,
        triangles: &tris,
        edges: &edges,
        incidence: None,
        layout: None,
    };
    let focus: Vec<bool> = (0..start.len())
        .map(|v| v % 7 == 0 || (200..260).contains(&v))
        .collect();
    let mut fast = focused_candidates(&mesh, 0.02, false, &focus);
    fast.sort();
    let mut slow = brute_force(&mesh, 0.02, false);
    let touches = |ids: &[u32]| ids.iter().any(|&v| focus[v as usize]);
    slow.vertex_face
        .retain(|&[v, t]| focus[v as usize] || touches(&tris[t as usize]));
    slow.edge_edge
        .retain(|&[a, b]| touches(&edges[a as usize]) || touches(&edges[b as usize]));
    assert!(!slow.is_empty() && slow.len() < brute_force(&mesh, 0.02, false).len());
    assert_eq!(fast, slow);
    assert_eq!(
        sorted_candidates(&mesh, 0.02, Some(&focus)).to_candidates(),
        slow
    );
    let mut everywhere = brute_force(&mesh, 0.02, false);
    everywhere.sort();
    assert_eq!(
        sorted_candidates(&mesh, 0.02, None).to_candidates(),
        everywhere
    );
}

#[test]
fn static_triangle_pairs_equal_brute_force() {
    let (start, _, tris) = random_motion(9, 2000, 4000);
    let mut fast = overlapping_triangle_pairs(&start, &tris, 0.01);
    fast.sort_unstable();
    let bx = |t: &[u32; 3]| Aabb::of_points(t.iter().map(|&v| start[v as usize])).inflated(0.01);
    let mut slow = Vec::new();
    for a in 0..tris.len() {
        for b in a + 1..tris.len() {
            if !shares_vertex(&tris[a], &tris[b]) && bx(&tris[a]).overlaps(&bx(&tris[b])) {
                slow.push([a as u32, b as u32]);
            }
        }
    }
    assert!(!slow.is_empty());
    assert_eq!(fast, slow);
    let focus: Vec<bool> = (0..start.len()).map(|v| v % 11 == 0).collect();
    let mut focused = focused_triangle_pairs(&start, &tris, 0.01, &focus);
    focused.sort_unstable();
    let touches = |t: u32| tris[t as usize].iter().any(|&v| focus[v as usize]);
    slow.retain(|&[a, b]| touches(a) || touches(b));
    assert!(!slow.is_empty() && slow.len() < fast.len());
    assert_eq!(focused, slow);
}

/// Maps a set of triangle corners (in any order) to the triangle's index.
fn triangle_index(triangles: &[[u32; 3]]) -> HashMap<[u32; 3], u32> {
    triangles
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let mut key = *t;
            key.sort_unstable();
            (key, i as u32)
        })
        .collect()
}

/// The pairs marked colliding in `pairs` that `ccd` (with default options) does not report.
fn missed_by_narrow_phase(
    scene: &ccd_mesh::SceneFrames,
    pairs: &[([u32; 4], bool)],
    ccd: fn([DVec3; 4], [DVec3; 4], &CcdOptions) -> deltamush::ccd::narrow::CcdResult,
) -> usize {
    let options = CcdOptions::default();
    let corners = |q: &[u32; 4], frame: &[DVec3]| q.map(|v| frame[v as usize]);
    pairs
        .par_iter()
        .filter(|(q, hit)| {
            *hit && !ccd(corners(q, &scene.start), corners(q, &scene.end), &options).hit
        })
        .count()
}

/// Every pair marked as colliding in the scene's `pairs_*.csv` is a broad-phase candidate,
/// and the narrow phase reports it.
#[test]
fn every_colliding_simulation_pair_is_a_candidate() {
    for name in ccd_mesh::SCENES {
        let scene = ccd_mesh::load_scene(name);
        let edges = triangle_edges(&scene.triangles);
        let mesh = scene.swept(&edges);
        let mut found = swept_candidates(&mesh, 0.0, false);
        found.sort();
        let tri_of = triangle_index(&scene.triangles);
        let edge_of = |a: u32, b: u32| {
            edges
                .binary_search(&[a.min(b), a.max(b)])
                .expect("an edge of the mesh") as u32
        };
        let mut checked = 0;
        for &(q, hit) in scene.vertex_face.iter().filter(|(_, hit)| *hit) {
            let mut key = [q[1], q[2], q[3]];
            key.sort_unstable();
            let pair = [q[0], tri_of[&key]];
            assert!(
                hit && found.vertex_face.binary_search(&pair).is_ok(),
                "{name}: vf {q:?} missed"
            );
            checked += 1;
        }
        for &(q, _) in scene.edge_edge.iter().filter(|(_, hit)| *hit) {
            let (a, b) = (edge_of(q[0], q[1]), edge_of(q[2], q[3]));
            let pair = [a.min(b), a.max(b)];
            assert!(
                found.edge_edge.binary_search(&pair).is_ok(),
                "{name}: ee {q:?} missed"
            );
            checked += 1;
        }
        assert!(checked > 4000, "{name}: {checked} marked pairs checked");
        // ... and the narrow phase, on the queries built from the frames, reports each one.
        let missed_vf = missed_by_narrow_phase(&scene, &scene.vertex_face, vertex_face_ccd);
        let missed_ee = missed_by_narrow_phase(&scene, &scene.edge_edge, edge_edge_ccd);
        assert_eq!(
            (missed_vf, missed_ee),
            (0, 0),
            "{name}: colliding pairs the narrow phase missed"
        );
    }
}

/// The pairs of `mesh` with a vertex in `focus` and a moving vertex that may meet (boxes
/// and diagonal extents overlap), by testing every focus element against every element.
fn brute_force_focused(mesh: &SweptMesh<'_>, margin: f64, focus: &[bool]) -> Candidates {
    let bounds = |ids: &[u32]| swept_bounds(mesh, ids, margin);
    let moves = |ids: &[u32]| any_moves(mesh, ids);
    let touches = |ids: &[u32]| ids.iter().any(|&v| focus[v as usize]);
    let tri_boxes: Vec<_> = mesh.triangles.iter().map(|t| bounds(t)).collect();
    let edge_boxes: Vec<_> = mesh.edges.iter().map(|e| bounds(e)).collect();
    let vertex_face = (0..mesh.start.len() as u32)
        .into_par_iter()
        .flat_map_iter(|v| {
            let (tri_boxes, vb) = (&tri_boxes, bounds(&[v]));
            mesh.triangles
                .iter()
                .enumerate()
                .filter_map(move |(t, tri)| {
                    let ids = [v, tri[0], tri[1], tri[2]];
                    let keep = touches(&ids) && moves(&ids) && !tri.contains(&v);
                    (keep && bounds_meet(&vb, &tri_boxes[t])).then_some([v, t as u32])
                })
        })
        .collect();
    let near_edges: Vec<u32> = (0..mesh.edges.len() as u32)
        .filter(|&e| touches(&mesh.edges[e as usize]))
        .collect();
    let mut edge_edge: Vec<[u32; 2]> = near_edges
        .par_iter()
        .flat_map_iter(|&a| {
            let (ea, edge_boxes) = (mesh.edges[a as usize], &edge_boxes);
            mesh.edges.iter().enumerate().filter_map(move |(b, eb)| {
                let ids = [ea[0], ea[1], eb[0], eb[1]];
                let keep = moves(&ids) && !shares_vertex(&ea, eb);
                let overlap = keep && bounds_meet(&edge_boxes[a as usize], &edge_boxes[b]);
                overlap.then_some([a.min(b as u32), a.max(b as u32)])
            })
        })
        .collect();
    edge_edge.par_sort_unstable();
    edge_edge.dedup();
    Candidates {
        vertex_face,
        edge_edge,
    }
}

/// The sweep's sorted candidates equal the general search's on a posed character: the main
/// sweep (mush to full result, most vertices moving) with a focus region and without one, and
/// quality-pass-like motions of a few vertices focused on them (with a brute force too), one
/// of them with a focus wider than the moving vertices.
#[test]
fn sorted_candidates_equal_the_general_search_on_a_posed_character() {
    let mut rig = character_rig::rig("MakeHuman_female_game_engine.glb", &Settings::default());
    let character_rig::PlainPose {
        topology,
        mush,
        full,
    } = rig.plain_pose(0, 9.0);
    let edges = triangle_edges(&topology.triangles);
    let incidence = ElementIncidence::new(full.len(), &topology.triangles, &edges);
    // Laid out from the rest pose, as the resolver does.
    let rest: Vec<DVec3> = topology.positions.iter().map(|p| p.as_dvec3()).collect();
    let layout = BroadLayout::new(&rest, &topology.triangles, &edges);
    let margin = 1e-4 * f64::from(rig.diagonal);
    // The main sweep's focus: a slab of the body; the passes move a few of its vertices.
    let height = |p: &DVec3| p.y;
    let (low, high) = full
        .iter()
        .map(height)
        .fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(y), b.max(y)));
    let region: Vec<bool> = full
        .iter()
        .map(|p| (height(p) - low) / (high - low) > 0.45 && (height(p) - low) / (high - low) < 0.6)
        .collect();
    let mut pass_end = full.clone();
    for v in (0..full.len()).filter(|&v| region[v] && v % 13 == 0) {
        pass_end[v] = (mush[v] + full[v]) * 0.5;
    }
    let moving: Vec<bool> = (0..full.len()).map(|v| full[v] != pass_end[v]).collect();
    let main = SweptMesh {
        start: &mush,
        end: &full,
        triangles: &topology.triangles,
        edges: &edges,
        incidence: None,
        layout: None,
    };
    let pass = SweptMesh {
        start: &full,
        end: &pass_end,
        ..main
    };
    let general = |mesh: &SweptMesh<'_>, focus: Option<&[bool]>| {
        let mut found = match focus {
            Some(focus) => focused_candidates(mesh, margin, false, focus),
            None => swept_candidates(mesh, margin, false),
        };
        found.sort();
        found
    };
    for (name, mesh, focus) in [
        ("main, focused", &main, Some(&region[..])),
        ("main, everywhere", &main, None),
        ("pass", &pass, Some(&moving[..])),
        ("pass, wider focus", &pass, Some(&region[..])),
    ] {
        let found = sorted_candidates(mesh, margin, focus).to_candidates();
        assert!(!found.is_empty(), "{name}: no candidate");
        assert_eq!(found, general(mesh, focus), "{name}");
        // The near elements gathered from the incidence instead of a scan: the same pairs.
        let gathered = SweptMesh {
            incidence: Some(&incidence),
            layout: None,
            ..*mesh
        };
        let with_incidence = sorted_candidates(&gathered, margin, focus).to_candidates();
        assert_eq!(with_incidence, found, "{name}: with the incidence");
        // Over the hierarchies laid out once: the same pairs.
        let laid_out = SweptMesh {
            layout: Some(&layout),
            ..gathered
        };
        let with_layout = sorted_candidates(&laid_out, margin, focus).to_candidates();
        assert_eq!(with_layout, found, "{name}: with the layout");
        if name.starts_with("pass") {
            let focus = focus.expect("a focus");
            assert_eq!(
                found,
                brute_force_focused(mesh, margin, focus),
                "{name}: brute force"
            );
        }
    }
    // Every pair of the wider focus has a moving vertex: the static pairs are left out.
    let wide = sorted_candidates(&pass, margin, Some(&region)).to_candidates();
    let narrow = sorted_candidates(&pass, margin, Some(&moving)).to_candidates();
    assert_eq!(wide, narrow, "a pair without a moving vertex was kept");
}

/// A few moving vertices in the focus and large far triangles (none of their corners in the
/// focus, every corner's box away from the near elements' boxes, some still, some moving)
/// spanning the near region: the far selection finds them from their corners' cell ranges,
/// and the pairs equal a brute force's.
#[test]
fn large_far_triangles_across_the_focus_are_found() {
    for seed in 0..6u64 {
        let (mut start, mut end, mut triangles) = random_motion(seed, 400, 700);
        let focus: Vec<bool> = (0..start.len()).map(|v| v % 17 == 0).collect();
        // Only focus vertices move, as in a quality pass; the far triangles decide the rest.
        for v in 0..start.len() {
            if !focus[v] {
                end[v] = start[v];
            }
        }
        let mut rng = Lcg(seed + 100);
        for k in 0..8u32 {
            let base = start.len() as u32;
            // Corners far outside the soup's [0, 10] cube on opposite sides of one axis.
            let axis = (k % 3) as usize;
            let mut corner = |sign: f64| {
                let mut p = rng.point(10.0);
                p[axis] = 5.0 + sign * 40.0;
                p
            };
            let points = [corner(-1.0), corner(1.0), corner(1.0)];
            for p in points {
                start.push(p);
                end.push(if k % 2 == 0 {
                    p
                } else {
                    p + DVec3::splat(0.25)
                });
            }
            triangles.push([base, base + 1, base + 2]);
        }
        let focus: Vec<bool> = (0..start.len())
            .map(|v| v < focus.len() && focus[v])
            .collect();
        let edges = triangle_edges(&triangles);
        let mesh = SweptMesh {
            start: &start,
            end: &end,
            triangles: &triangles,
            edges: &edges,
            incidence: None,
            layout: None,
        };
        for margin in [0.0, 0.05] {
            let found = sorted_candidates(&mesh, margin, Some(&focus)).to_candidates();
            let expected = brute_force_focused(&mesh, margin, &focus);
            let large = (triangles.len() - 8) as u32;
            assert!(
                found.vertex_face.iter().any(|&[_, t]| t >= large),
                "seed {seed}: no large triangle met"
            );
            assert_eq!(found, expected, "seed {seed}, margin {margin}");
            let incidence = ElementIncidence::new(start.len(), &triangles, &edges);
            let gathered = SweptMesh {
                incidence: Some(&incidence),
                layout: None,
                ..mesh
            };
            let with_incidence = sorted_candidates(&gathered, margin, Some(&focus));
            assert_eq!(
                with_incidence.to_candidates(),
                expected,
                "seed {seed}: incidence"
            );
            // Laid out from the start positions (any pose gives a valid layout).
            let layout = BroadLayout::new(&start, &triangles, &edges);
            let laid_out = SweptMesh {
                layout: Some(&layout),
                ..mesh
            };
            let with_layout = sorted_candidates(&laid_out, margin, Some(&focus));
            assert_eq!(with_layout.to_candidates(), expected, "seed {seed}: layout");
        }
    }
}
