//! The static self-intersection check of one mesh at many poses: the hierarchy's layout (the
//! Morton order of the triangles, the nodes) is made once from a reference pose, and each
//! check only refits its boxes to the new positions and traverses it. A deformed character
//! stays spatially coherent, so the reference order stays good; the answer does not depend on
//! the order at all (the traversal reports every pair of overlapping boxes, whatever the
//! layout). The layout and the topology being fixed, the triangle pairs of faces sharing a
//! welded vertex (most box-overlap candidates, and always skipped) are found once per pair
//! of leaves ([`NeighbourMasks`]), and the traversal drops them with one mask.

use glam::DVec3;
use rayon::prelude::*;

use super::neighbour_masks::NeighbourMasks;
use super::sorted_unique;
use super::triangle_tree::{Entry, PosedMesh, TriangleTree, decide};
use crate::ccd::box_tree::{Box32, BoxTree, Marks};
use crate::ccd::broad::Aabb;
use crate::topology::Topology;

/// Points per parallel task when the point boxes are made.
const POINTS_PER_TASK: usize = 2048;

/// The exact static self-intersection check of one topology, reused across poses (see the
/// module documentation): same answers as [`super::intersecting_face_pairs`] and
/// [`super::intersecting_face_pairs_near`].
#[derive(Clone, Debug, Default)]
pub struct SelfIntersectionChecker {
    /// Every triangle, in the reference pose's Morton order.
    tree: BoxTree,
    /// The triangles in leaf order.
    entries: Vec<Entry>,
    /// Storage for the point boxes, reused by every check.
    point_boxes: Vec<Box32>,
    /// The neighbouring triangle pairs of every pair of leaves (none: each candidate pair is
    /// tested instead).
    neighbours: Option<NeighbourMasks>,
}

impl SelfIntersectionChecker {
    /// The checker of `topology` with the layout of its rest pose.
    pub fn new(topology: &Topology) -> Self {
        let rest: Vec<DVec3> = topology
            .positions
            .par_iter()
            .map(|p| p.as_dvec3())
            .collect();
        Self::with_layout_of(topology, &rest)
    }

    /// The checker of `topology` with the layout of the pose `points` (one per welded vertex).
    pub fn with_layout_of(topology: &Topology, points: &[DVec3]) -> Self {
        let mesh = PosedMesh::new(topology, points);
        let all: Vec<u32> = (0..topology.triangles.len() as u32).collect();
        let (tree, entries) = TriangleTree::build(&mesh, &all).into_parts();
        let neighbours = NeighbourMasks::new(topology, tree.order());
        Self {
            tree,
            entries,
            point_boxes: mesh.into_point_boxes(),
            neighbours: Some(neighbours),
        }
    }

    /// This checker without the table of neighbouring triangle pairs per pair of leaves made
    /// at construction: less memory, and the same answers, each box-overlap candidate then
    /// being tested for a shared vertex as the one-shot check does (slower on a mesh whose
    /// candidates are mostly neighbours; kept to compare against).
    pub fn without_neighbour_masks(mut self) -> Self {
        self.neighbours = None;
        self
    }

    /// The intersecting face pairs of the topology at `points` (one per welded vertex):
    /// `[f, g]` with `f < g`, sorted, unique, faces sharing a welded vertex skipped.
    ///
    /// # Panics
    /// If `topology` is not the one the checker was made for (another triangle count) or
    /// `points` does not hold one point per welded vertex.
    pub fn intersecting_pairs(&mut self, topology: &Topology, points: &[DVec3]) -> Vec<[u32; 2]> {
        let mesh = self.refit(topology, points);
        let found = self.traverse(&mesh, None);
        self.point_boxes = mesh.into_point_boxes();
        sorted_unique(found)
    }

    /// The pairs of [`SelfIntersectionChecker::intersecting_pairs`] that involve a triangle
    /// with a vertex flagged in `focus` (one flag per welded vertex): the traversal only
    /// descends node pairs of which one holds such a triangle.
    ///
    /// # Panics
    /// As [`SelfIntersectionChecker::intersecting_pairs`], or if `focus` does not hold one
    /// flag per welded vertex.
    pub fn intersecting_pairs_near(
        &mut self,
        topology: &Topology,
        points: &[DVec3],
        focus: &[bool],
    ) -> Vec<[u32; 2]> {
        assert_eq!(
            focus.len(),
            points.len(),
            "one focus flag per welded vertex"
        );
        let mesh = self.refit(topology, points);
        let marks = self.tree.marks(|k| self.entries[k].touches(focus));
        let found = self.traverse(&mesh, Some(&marks));
        self.point_boxes = mesh.into_point_boxes();
        sorted_unique(found)
    }

    /// The intersecting face pairs (unsorted, maybe repeated) of the refitted hierarchy, with
    /// a marked triangle if `marks` is given. Pairs in the neighbour masks are dropped by the
    /// traversal; the rest are decided as by the one-shot check (shared vertex, then
    /// geometry), so a mask can only save work, never change an answer.
    fn traverse(&self, mesh: &PosedMesh<'_>, marks: Option<&Marks>) -> Vec<[u32; 2]> {
        let decide_pair = |out: &mut Vec<[u32; 2]>, i: u32, j: u32| {
            decide(
                mesh,
                &self.entries[i as usize],
                &self.entries[j as usize],
                out,
            );
        };
        let found = match (&self.neighbours, marks) {
            (Some(neighbours), _) => self.tree.self_overlaps_except(
                marks,
                |level, a, b| neighbours.wanted(level, a, b),
                Vec::new,
                decide_pair,
            ),
            (None, Some(marks)) => self.tree.marked_self_overlaps(marks, Vec::new, decide_pair),
            (None, None) => self.tree.self_overlaps(Vec::new, decide_pair),
        };
        found.concat()
    }

    /// The mesh at `points`, with the hierarchy's boxes refitted to it (the point boxes are
    /// this checker's storage, lent to the mesh until it is given back).
    fn refit<'a>(&mut self, topology: &'a Topology, points: &'a [DVec3]) -> PosedMesh<'a> {
        assert_eq!(
            topology.triangles.len(),
            self.entries.len(),
            "SelfIntersectionChecker: the topology it was made for"
        );
        assert_eq!(
            points.len(),
            topology.vertex_count(),
            "SelfIntersectionChecker: one position per welded vertex"
        );
        let mut point_boxes = std::mem::take(&mut self.point_boxes);
        point_boxes.resize(points.len(), Box32::outward(&Aabb::EMPTY));
        let bounds = fill_point_boxes(&mut point_boxes, points);
        let mesh = PosedMesh::from_point_boxes(topology, points, point_boxes, &bounds);
        let entries = &self.entries;
        self.tree.refit(|k| mesh.entry_box32(&entries[k]));
        mesh
    }
}

/// Sets `boxes[v]` to the single-precision box of `points[v]` ([`Box32::outward`]); returns
/// the box of all points.
fn fill_point_boxes(boxes: &mut [Box32], points: &[DVec3]) -> Aabb {
    boxes
        .par_iter_mut()
        .zip(points)
        .with_min_len(POINTS_PER_TASK)
        .fold(
            || Aabb::EMPTY,
            |bounds, (out, &p)| {
                let point = Aabb::of_points([p]);
                *out = Box32::outward(&point);
                bounds.union(&point)
            },
        )
        .reduce(|| Aabb::EMPTY, |a, b| a.union(&b))
}
