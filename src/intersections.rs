//! Static self-intersection check: pairs of faces whose triangles intersect, skipping pairs
//! that share a (welded) vertex, decided with exact predicates.
//!
//! OWNER: sweep helper (issue 4). Interface fixed by the skeleton.

use glam::Vec3;

use crate::topology::Topology;

/// Pairs `[f, g]` (`f < g`, input face indices, sorted, unique) of faces of `topology` that
/// intersect when its welded vertices are at `positions`. Faces sharing a welded vertex are
/// skipped.
pub fn find_self_intersections(topology: &Topology, positions: &[Vec3]) -> Vec<[u32; 2]> {
    let _ = (topology, positions);
    todo!("sweep helper")
}
