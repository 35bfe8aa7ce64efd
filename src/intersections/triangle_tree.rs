//! Triangles of a mesh in a [`BoxTree`], with their corner and face ids in leaf order, and the
//! face pairs of those that intersect: candidates are decided as the traversal finds them
//! (faces sharing a welded vertex first, then the filtered exact test, whose planes are made
//! per candidate), so no candidate list is ever stored.

use glam::DVec3;
use rayon::prelude::*;

use super::filter::{FilterScale, filtered_triangles_intersect};
use crate::ccd::box_tree::{Box32, BoxTree};
use crate::ccd::broad::{Aabb, shares_vertex};
use crate::ccd::morton::MortonGrid;
use crate::topology::Topology;

/// A mesh at some positions, with what every check on it shares.
#[derive(Clone, Debug)]
pub struct PosedMesh<'a> {
    /// The topology (triangles, faces).
    pub topology: &'a Topology,
    /// One position per welded vertex.
    pub points: &'a [DVec3],
    /// Each position's single-precision box (the point rounded outward), from which a
    /// triangle's box is three minima and maxima.
    point_boxes: Vec<Box32>,
    /// The Morton grid over the box of all positions.
    grid: MortonGrid,
    /// The floating-point filter's scale for these positions.
    scale: FilterScale,
}

impl<'a> PosedMesh<'a> {
    /// The mesh `topology` with its welded vertices at `points`.
    pub fn new(topology: &'a Topology, points: &'a [DVec3]) -> Self {
        let bounds = points
            .par_iter()
            .map(|&p| Aabb::of_points([p]))
            .reduce(|| Aabb::EMPTY, |a, b| a.union(&b));
        let point_boxes = points
            .par_iter()
            .map(|&p| Box32::outward(&Aabb::of_points([p])))
            .collect();
        Self::from_point_boxes(topology, points, point_boxes, &bounds)
    }

    /// The mesh `topology` with its welded vertices at `points`, given each point's box
    /// ([`Box32::outward`]) and the box of all points.
    pub(crate) fn from_point_boxes(
        topology: &'a Topology,
        points: &'a [DVec3],
        point_boxes: Vec<Box32>,
        bounds: &Aabb,
    ) -> Self {
        Self {
            topology,
            points,
            point_boxes,
            grid: MortonGrid::new(bounds),
            scale: FilterScale::of_bounds(bounds),
        }
    }

    /// The point boxes, to reuse their storage.
    pub(crate) fn into_point_boxes(self) -> Vec<Box32> {
        self.point_boxes
    }

    /// The corners of triangle `t`.
    #[inline]
    pub fn corners(&self, t: u32) -> [DVec3; 3] {
        self.corners_of(self.topology.triangles[t as usize])
    }

    /// The positions of three welded vertices.
    #[inline]
    fn corners_of(&self, [a, b, c]: [u32; 3]) -> [DVec3; 3] {
        let p = self.points;
        [p[a as usize], p[b as usize], p[c as usize]]
    }

    /// The bounding box of triangle `t`.
    #[inline]
    pub fn triangle_box(&self, t: u32) -> Aabb {
        Aabb::of_points(self.corners(t))
    }

    /// A single-precision box holding triangle `t` (the union of its corners' boxes: rounding
    /// outward commutes with minima and maxima).
    #[inline]
    pub fn triangle_box32(&self, t: u32) -> Box32 {
        self.corners_box32(self.topology.triangles[t as usize])
    }

    /// A single-precision box holding the triangle of three welded vertices.
    #[inline]
    fn corners_box32(&self, vertices: [u32; 3]) -> Box32 {
        let [a, b, c] = vertices.map(|v| &self.point_boxes[v as usize]);
        a.union(b).union(c)
    }

    /// A single-precision box holding the triangle of `entry`.
    #[inline]
    pub(crate) fn entry_box32(&self, entry: &Entry) -> Box32 {
        self.corners_box32(entry.vertices)
    }

    /// The welded corners of input face `f`.
    fn face_corners(&self, f: u32) -> &[u32] {
        let offsets = &self.topology.face_offsets;
        let f = f as usize;
        &self.topology.face_vertices[offsets[f] as usize..offsets[f + 1] as usize]
    }

    /// Whether two triangles are skipped by the check: same face, or faces with a welded
    /// vertex in common (integer tests only).
    #[inline(always)]
    fn related(&self, a: &Entry, b: &Entry) -> bool {
        // `|` rather than `||`: one branch instead of one per corner pair.
        let [p, q, r] = b.vertices;
        let corner = |v: u32| (v == p) | (v == q) | (v == r) | (v == b.extra);
        let [x, y, z] = a.vertices;
        (a.face == b.face) | corner(x) | corner(y) | corner(z) | corner(a.extra)
            || ((a.large | b.large)
                && shares_vertex(self.face_corners(a.face), self.face_corners(b.face)))
    }
}

/// What the decision needs of a triangle, stored in leaf order.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    /// Welded corners.
    vertices: [u32; 3],
    /// The corner of the face that is not one of the triangle's (a quad's fourth corner), or
    /// the first corner again: with `vertices`, the face's corners unless `large`.
    extra: u32,
    /// Input face.
    face: u32,
    /// Whether the face has two or more corners besides the triangle's.
    large: bool,
}

impl Entry {
    /// Triangle `t` of `topology`.
    pub(crate) fn of(topology: &Topology, t: u32) -> Self {
        let vertices = topology.triangles[t as usize];
        let face = topology.triangle_faces[t as usize];
        let mut others = topology
            .face(face as usize)
            .iter()
            .copied()
            .filter(|v| !vertices.contains(v));
        let extra = others.next().unwrap_or(vertices[0]);
        Self {
            vertices,
            extra,
            face,
            large: others.any(|v| v != extra),
        }
    }

    /// The welded corners.
    pub(crate) fn corners(&self) -> [u32; 3] {
        self.vertices
    }
}

/// Triangles of a [`PosedMesh`] in a [`BoxTree`], with their corner and face ids in leaf
/// order.
#[derive(Clone, Debug)]
pub struct TriangleTree {
    tree: BoxTree,
    entries: Vec<Entry>,
}

impl TriangleTree {
    /// The triangles `ids` of `mesh`.
    pub fn build(mesh: &PosedMesh<'_>, ids: &[u32]) -> Self {
        let boxes: Vec<Box32> = ids.par_iter().map(|&t| mesh.triangle_box32(t)).collect();
        let tree = BoxTree::build_on(&mesh.grid, &boxes);
        let entries = tree
            .order()
            .par_iter()
            .map(|&k| Entry::of(mesh.topology, ids[k as usize]))
            .collect();
        Self { tree, entries }
    }

    /// The hierarchy (for counting the box-overlap candidates).
    pub fn box_tree(&self) -> &BoxTree {
        &self.tree
    }

    /// Face pairs `[f, g]` (`f < g`, unsorted, maybe repeated) of intersecting triangles of
    /// this tree, skipping faces that share a welded vertex.
    pub fn intersecting_pairs(&self, mesh: &PosedMesh<'_>) -> Vec<[u32; 2]> {
        let found = self.tree.self_overlaps(Vec::new, |out, i, j| {
            self.decide(self, mesh, i, j, out);
        });
        found.concat()
    }

    /// The pairs of [`TriangleTree::intersecting_pairs`] between a triangle of this tree and
    /// one of `other`.
    pub fn intersecting_pairs_with(&self, other: &Self, mesh: &PosedMesh<'_>) -> Vec<[u32; 2]> {
        let found = self
            .tree
            .cross_overlaps(&other.tree, Vec::new, |out, i, j| {
                self.decide(other, mesh, i, j, out);
            });
        found.concat()
    }

    /// Pushes the face pair of position `i` of this tree and `j` of `other` if they count and
    /// intersect ([`decide`]).
    #[inline(always)]
    fn decide(&self, other: &Self, mesh: &PosedMesh<'_>, i: u32, j: u32, out: &mut Vec<[u32; 2]>) {
        decide(
            mesh,
            &self.entries[i as usize],
            &other.entries[j as usize],
            out,
        );
    }
}

/// Pushes the face pair of two triangles if they count and intersect. Most candidates are
/// neighbours sharing a vertex: that test is inlined into the traversal, the geometry is not.
#[inline(always)]
pub(crate) fn decide(mesh: &PosedMesh<'_>, a: &Entry, b: &Entry, out: &mut Vec<[u32; 2]>) {
    if !mesh.related(a, b) && intersect(mesh, a, b) {
        out.push([a.face.min(b.face), a.face.max(b.face)]);
    }
}

/// Whether the triangles of two entries intersect (exactly; see
/// [`filtered_triangles_intersect`], which also answers false, as the check always did, on
/// the pairs whose double-precision boxes are disjoint that the rounded boxes let through).
#[inline(never)]
fn intersect(mesh: &PosedMesh<'_>, a: &Entry, b: &Entry) -> bool {
    let (t, u) = (mesh.corners_of(a.vertices), mesh.corners_of(b.vertices));
    filtered_triangles_intersect(&t, &u, mesh.scale)
}
