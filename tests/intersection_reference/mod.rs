//! The static self-intersection check as it was before the filtered fast path (median-split
//! BVH over f64 triangle boxes, one root query per triangle, every candidate decided with the
//! exact predicates), split into its phases, and a brute force over all triangle pairs. The
//! tests compare the library's check with them; `benches/self_intersections.rs` times them.
#![allow(dead_code)]

use deltamush::ccd::broad::{Aabb, Bvh, SweptMesh, shares_vertex};
use deltamush::intersections::triangles_intersect;
use deltamush::topology::Topology;
use glam::DVec3;
use rayon::prelude::*;

/// The welded corners of input face `f`.
fn face_corners(topology: &Topology, f: u32) -> &[u32] {
    let f = f as usize;
    &topology.face_vertices
        [topology.face_offsets[f] as usize..topology.face_offsets[f + 1] as usize]
}

/// The face pair of triangles `a` and `b` if they belong to distinct faces sharing no welded
/// vertex and intersect (exact predicates).
pub fn decide(topology: &Topology, points: &[DVec3], [a, b]: [u32; 2]) -> Option<[u32; 2]> {
    let (fa, fb) = (
        topology.triangle_faces[a as usize],
        topology.triangle_faces[b as usize],
    );
    if fa == fb || shares_vertex(face_corners(topology, fa), face_corners(topology, fb)) {
        return None;
    }
    let corners = |t: u32| topology.triangles[t as usize].map(|v| points[v as usize]);
    triangles_intersect(corners(a), corners(b)).then(|| [fa.min(fb), fa.max(fb)])
}

/// Phase 1: the f64 box of every triangle.
pub fn boxes(topology: &Topology, points: &[DVec3]) -> Vec<Aabb> {
    SweptMesh::at_rest(points, &topology.triangles).triangle_boxes(0.0)
}

/// Phase 2: the median-split hierarchy over the boxes.
pub fn tree(boxes: &[Aabb]) -> Bvh {
    Bvh::build(boxes)
}

/// Phase 3: every triangle queries the hierarchy from the root; pairs `a < b` sharing no
/// vertex whose boxes overlap.
pub fn candidates(topology: &Topology, boxes: &[Aabb], tree: &Bvh) -> Vec<[u32; 2]> {
    let triangles = &topology.triangles;
    (0..triangles.len() as u32)
        .into_par_iter()
        .fold(Vec::new, |mut out, a| {
            tree.query(&boxes[a as usize], |b| {
                if b > a && !shares_vertex(&triangles[a as usize], &triangles[b as usize]) {
                    out.push([a, b]);
                }
            });
            out
        })
        .reduce(Vec::new, |mut a, b| {
            a.extend(b);
            a
        })
}

/// Phase 4: the intersecting face pairs among `candidates` (sorted, unique).
pub fn decide_all(topology: &Topology, points: &[DVec3], candidates: &[[u32; 2]]) -> Vec<[u32; 2]> {
    let mut pairs: Vec<[u32; 2]> = candidates
        .par_iter()
        .filter_map(|&c| decide(topology, points, c))
        .collect();
    pairs.par_sort_unstable();
    pairs.dedup();
    pairs
}

/// The old check, whole.
pub fn face_pairs(topology: &Topology, points: &[DVec3]) -> Vec<[u32; 2]> {
    let boxes = boxes(topology, points);
    let tree = tree(&boxes);
    decide_all(topology, points, &candidates(topology, &boxes, &tree))
}

/// The old focused check: a hierarchy over the triangles touching `focus` only, queried by
/// every triangle (pairs of two focus triangles found from both sides, kept once).
pub fn face_pairs_near(topology: &Topology, points: &[DVec3], focus: &[bool]) -> Vec<[u32; 2]> {
    let triangles = &topology.triangles;
    let touches = |t: u32| triangles[t as usize].iter().any(|&v| focus[v as usize]);
    let boxes = boxes(topology, points);
    let ids: Vec<u32> = (0..triangles.len() as u32)
        .filter(|&t| touches(t))
        .collect();
    let subset: Vec<Aabb> = ids.iter().map(|&t| boxes[t as usize]).collect();
    let tree = Bvh::build(&subset);
    let near: Vec<[u32; 2]> = (0..triangles.len() as u32)
        .into_par_iter()
        .fold(Vec::new, |mut out, a| {
            let a_in_focus = touches(a);
            tree.query(&boxes[a as usize], |k| {
                let b = ids[k as usize];
                if (!a_in_focus || a < b)
                    && !shares_vertex(&triangles[a as usize], &triangles[b as usize])
                {
                    out.push([a.min(b), a.max(b)]);
                }
            });
            out
        })
        .reduce(Vec::new, |mut a, b| {
            a.extend(b);
            a
        });
    decide_all(topology, points, &near)
}

/// Every triangle pair whose boxes overlap, decided exactly, no hierarchy (small meshes only).
/// The box test stays: the old check only ever asked the exact test about such pairs. (The
/// exact test is exact for degenerate triangles too, so it only saves time.)
pub fn brute_force(topology: &Topology, points: &[DVec3]) -> Vec<[u32; 2]> {
    brute_force_near(topology, points, &vec![true; points.len()])
}

/// [`brute_force`] restricted to triangle pairs of which one has a vertex flagged in `focus`.
pub fn brute_force_near(topology: &Topology, points: &[DVec3], focus: &[bool]) -> Vec<[u32; 2]> {
    let touches = |t: u32| {
        topology.triangles[t as usize]
            .iter()
            .any(|&v| focus[v as usize])
    };
    let boxes = boxes(topology, points);
    let n = topology.triangles.len() as u32;
    let near: Vec<[u32; 2]> = (0..n)
        .flat_map(|a| (a + 1..n).map(move |b| [a, b]))
        .filter(|&[a, b]| touches(a) || touches(b))
        .filter(|&[a, b]| boxes[a as usize].overlaps(&boxes[b as usize]))
        .collect();
    decide_all(topology, points, &near)
}
