//! Static self-intersection check: pairs of faces whose triangles intersect, skipping pairs
//! that share a (welded) vertex, decided exactly.
//!
//! - [`checker`]: the same check of one mesh at many poses, the hierarchy's layout made once.
//! - [`exact`]: the exact triangle-triangle test (Shewchuk's adaptive predicates).
//! - `neighbour_masks`: per pair of leaves of a fixed layout, the triangle pairs of faces
//!   sharing a welded vertex, for the checker to skip.
//! - [`filter`]: the same answer, with the clear cases decided in floating point under a
//!   rigorous error bound.
//! - [`triangle_tree`]: triangles in a Morton-ordered box hierarchy
//!   ([`crate::ccd::box_tree`]), whose overlapping pairs are decided as they are found.
//!
//! Touching counts as intersecting. The answer is the same as deciding every triangle pair
//! whose boxes overlap with [`triangles_intersect`] (the old check): the hierarchy only skips
//! pairs whose boxes are disjoint, and the filter only answers where it is certain.
//!
//! [`checker`]: crate::intersections::checker
//! [`exact`]: crate::intersections::exact
//! [`filter`]: crate::intersections::filter
//! [`triangle_tree`]: crate::intersections::triangle_tree
//! [`triangles_intersect`]: crate::intersections::triangles_intersect

pub mod checker;
pub mod exact;
pub mod filter;
mod neighbour_masks;
pub mod triangle_tree;

use glam::{DVec3, Vec3};
use rayon::prelude::*;

pub use checker::SelfIntersectionChecker;
pub use exact::{segment_meets_triangle, triangles_intersect};
use triangle_tree::{PosedMesh, TriangleTree};

use crate::ccd::focus::FocusSplit;
use crate::ccd::occupancy::{Cell, Occupancy};
use crate::topology::Topology;

/// Pairs `[f, g]` (`f < g`, input face indices, sorted, unique) of faces of `topology` that
/// intersect when its welded vertices are at `positions`. Faces sharing a welded vertex are
/// skipped.
///
/// # Panics
/// If `positions` does not hold one point per welded vertex.
pub fn find_self_intersections(topology: &Topology, positions: &[Vec3]) -> Vec<[u32; 2]> {
    assert_eq!(
        positions.len(),
        topology.vertex_count(),
        "find_self_intersections: one position per welded vertex"
    );
    let points: Vec<DVec3> = positions.par_iter().map(|p| p.as_dvec3()).collect();
    intersecting_face_pairs(topology, &points)
}

/// Whether faces `f` and `g` of `topology` intersect when its welded vertices are at `points`
/// (exactly, by their triangles), counted as [`find_self_intersections`] counts them: false
/// when they share a welded vertex. Deciding a few known pairs this way costs no hierarchy.
///
/// # Panics
/// If a face index is out of range or `points` misses a welded vertex of them.
pub fn faces_intersect(topology: &Topology, points: &[DVec3], f: u32, g: u32) -> bool {
    let (f, g) = (f as usize, g as usize);
    if f == g
        || topology
            .face(f)
            .iter()
            .any(|v| topology.face(g).contains(v))
    {
        return false;
    }
    let corners = |t: &[u32; 3]| t.map(|v| points[v as usize]);
    topology.face_triangles(f).iter().any(|t| {
        topology
            .face_triangles(g)
            .iter()
            .any(|u| triangles_intersect(corners(t), corners(u)))
    })
}

/// [`find_self_intersections`] on double-precision positions.
pub fn intersecting_face_pairs(topology: &Topology, points: &[DVec3]) -> Vec<[u32; 2]> {
    let mesh = PosedMesh::new(topology, points);
    let all: Vec<u32> = (0..topology.triangles.len() as u32).collect();
    sorted_unique(TriangleTree::build(&mesh, &all).intersecting_pairs(&mesh))
}

/// The intersecting face pairs at `points` that involve a triangle with a vertex flagged in
/// `focus` (the pairs that can differ from another state in which only those vertices were
/// elsewhere).
///
/// The triangles touching the focus go into one hierarchy, the other triangles that may meet
/// them into a second ([`FocusSplit`]); the first is traversed against itself and the
/// second, so the cost follows the size of the focus region.
pub fn intersecting_face_pairs_near(
    topology: &Topology,
    points: &[DVec3],
    focus: &[bool],
) -> Vec<[u32; 2]> {
    let mesh = PosedMesh::new(topology, points);
    let touches = |t: u32| {
        topology.triangles[t as usize]
            .iter()
            .any(|&v| focus[v as usize])
    };
    let count = topology.triangles.len() as u32;
    // A triangle's cell range is that of its corners' cells: one cell per point, made once.
    let point_cells =
        |grid: &Occupancy| -> Vec<Cell> { points.par_iter().map(|&p| grid.cell_of(p)).collect() };
    let may_meet = |grid: &Occupancy, cells: &Vec<Cell>, t: u32| {
        grid.may_overlap_points(&topology.triangles[t as usize].map(|v| cells[v as usize]))
    };
    let split = FocusSplit::new(
        count,
        touches,
        |t| mesh.triangle_box(t),
        point_cells,
        may_meet,
    );
    let near_tree = TriangleTree::build(&mesh, &split.near);
    let far_tree = TriangleTree::build(&mesh, &split.far);
    let (mut pairs, across) = rayon::join(
        || near_tree.intersecting_pairs(&mesh),
        || near_tree.intersecting_pairs_with(&far_tree, &mesh),
    );
    pairs.extend(across);
    sorted_unique(pairs)
}

/// `pairs` sorted, without repeats.
fn sorted_unique(mut pairs: Vec<[u32; 2]>) -> Vec<[u32; 2]> {
    pairs.par_sort_unstable();
    pairs.dedup();
    pairs
}
