//! The static self-intersection check of one mesh at many poses: the hierarchy's layout (the
//! order of the triangles, the nodes) is made once from a reference pose, and each check only
//! refits its boxes to the new positions and traverses it. Made once, the order can afford
//! recursive median splits ([`split_order`]) rather than the per-frame trees' Morton order:
//! tighter nodes, about half the node pairs to test on MakeHuman. A deformed character
//! stays spatially coherent, so the reference order stays good; the answer does not depend on
//! the order at all (the traversal reports every pair of overlapping boxes, whatever the
//! layout). The layout and the topology being fixed, the triangle pairs of faces sharing a
//! welded vertex (most box-overlap candidates, and always skipped) are found once per pair
//! of leaves (`NeighbourMasks`), and the traversal drops them with one mask.
//!
//! The checker keeps the points its boxes were last fitted to, and each check compares the
//! new points with them bit for bit: when few moved (the resolver's near check of a state that
//! differs from the last full check at the vertices a sweep moved), only the triangles with a
//! moved corner and the nodes above them are refitted. The caller promises nothing, so a
//! stale box cannot happen: a point that differs in any bit counts as moved.

use glam::{DVec3, Vec3A};
use rayon::prelude::*;

use super::neighbour_masks::NeighbourMasks;
use super::sorted_unique;
use super::triangle_tree::{Entry, PosedMesh, decide};
use crate::ccd::box_tree::{Box32, BoxTree, Marks};
use crate::ccd::broad::Aabb;
use crate::ccd::split_order::split_order;
use crate::csr::{Csr, csr};
use crate::topology::Topology;

/// Points per parallel task when the point boxes are made.
const POINTS_PER_TASK: usize = 2048;

/// Above one moved point in this many, every box is refitted (the marks of the triangles to
/// refit then cost more than they save).
const FULL_REFIT_SHARE: usize = 4;

/// The exact static self-intersection check of one topology, reused across poses (see the
/// module documentation): same answers as [`super::intersecting_face_pairs`] and
/// [`super::intersecting_face_pairs_near`].
#[derive(Clone, Debug, Default)]
pub struct SelfIntersectionChecker {
    /// Every triangle, in the split order of the reference pose.
    tree: BoxTree,
    /// The triangles in leaf order.
    entries: Vec<Entry>,
    /// Per welded vertex, the leaf positions of the triangles with that corner.
    corner_positions: Csr,
    /// The points the boxes were last fitted to, one per welded vertex.
    fitted: Vec<DVec3>,
    /// The box of each of `fitted` ([`Box32::outward`]), reused by every check.
    point_boxes: Vec<Box32>,
    /// Storage for the flags of the points that moved since the last fit.
    moved: Vec<bool>,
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
        let centres: Vec<Vec3A> = (0..topology.triangles.len() as u32)
            .into_par_iter()
            .map(|t| {
                let b = mesh.triangle_box32(t);
                (b.min + b.max) * 0.5
            })
            .collect();
        let mut tree = BoxTree::with_order(split_order(&centres));
        let entries: Vec<Entry> = (tree.order().par_iter())
            .map(|&t| Entry::of(topology, t))
            .collect();
        tree.refit(|k| mesh.entry_box32(&entries[k]));
        let neighbours = NeighbourMasks::new(topology, tree.order());
        let corners = entries
            .iter()
            .enumerate()
            .flat_map(|(k, entry)| entry.corners().map(|v| (v, k as u32)));
        Self {
            tree,
            corner_positions: csr(points.len(), corners),
            entries,
            fitted: points.to_vec(),
            point_boxes: mesh.into_point_boxes(),
            moved: vec![false; points.len()],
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
        let marks = self.marks_of(focus);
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

    /// The mesh at `points`, with the hierarchy's boxes refitted to it: only the triangles
    /// with a corner that moved since the last fit, and the nodes above them, unless many
    /// moved (the point boxes are this checker's storage, lent to the mesh until it is given
    /// back).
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
        assert_eq!(
            points.len(),
            self.fitted.len(),
            "SelfIntersectionChecker: the vertex count it was made for"
        );
        let (bounds, moved) = self.move_points(points);
        let mesh = PosedMesh::from_point_boxes(
            topology,
            points,
            std::mem::take(&mut self.point_boxes),
            &bounds,
        );
        let entries = &self.entries;
        let entry_box = |k: usize| mesh.entry_box32(&entries[k]);
        if moved * FULL_REFIT_SHARE > points.len() {
            self.tree.refit(entry_box);
        } else if moved > 0 {
            let marks = self.marks_of(&self.moved);
            self.tree.refit_marked(&marks, entry_box);
        }
        mesh
    }

    /// The marks ([`BoxTree::marks`]) of the triangles with a corner flagged in `flags` (one
    /// per welded vertex), in time proportional to the flagged vertices' triangles.
    fn marks_of(&self, flags: &[bool]) -> Marks {
        let flagged = (flags.iter().enumerate()).filter_map(|(v, &flag)| flag.then_some(v));
        let positions = flagged.flat_map(|v| self.corner_positions.row(v));
        self.tree.marks_at(positions.map(|&k| k as usize))
    }

    /// Sets the fitted points that differ from `points` in any bit (and their boxes) to them,
    /// flagging them in `moved`; returns the box of all points and how many moved.
    fn move_points(&mut self, points: &[DVec3]) -> (Aabb, usize) {
        let size = POINTS_PER_TASK;
        self.fitted
            .par_chunks_mut(size)
            .zip(self.point_boxes.par_chunks_mut(size))
            .zip(self.moved.par_chunks_mut(size))
            .zip(points.par_chunks(size))
            .map(|(((fitted, boxes), moved), points)| move_chunk(fitted, boxes, moved, points))
            .reduce(|| (Aabb::EMPTY, 0), |a, b| (a.0.union(&b.0), a.1 + b.1))
    }
}

/// [`SelfIntersectionChecker::move_points`] on one run of points: `fitted[v]` and `boxes[v]`
/// set to `points[v]` and its box where it differs in any bit, `moved[v]` whether it did;
/// returns the box of `points` and how many moved.
fn move_chunk(
    fitted: &mut [DVec3],
    boxes: &mut [Box32],
    moved: &mut [bool],
    points: &[DVec3],
) -> (Aabb, usize) {
    let bits = |p: &DVec3| p.to_array().map(f64::to_bits);
    let (mut bounds, mut count) = (Aabb::EMPTY, 0);
    for (((fitted, point_box), flag), p) in fitted.iter_mut().zip(boxes).zip(moved).zip(points) {
        let point = Aabb::of_points([*p]);
        bounds = bounds.union(&point);
        *flag = bits(fitted) != bits(p);
        if *flag {
            *fitted = *p;
            *point_box = Box32::outward(&point);
            count += 1;
        }
    }
    (bounds, count)
}
