//! Broad phase over swept element boxes: which vertex-face and edge-edge pairs of a moving
//! triangle mesh may touch at all, so the narrow phase only looks at those.
//!
//! Every element (a vertex path, an edge sweep, a triangle sweep) is bounded by the
//! axis-aligned box of its start and end positions, inflated by a margin (the minimum
//! separation). Because the motion is linear, every position an element takes lies in that
//! box, so two elements whose boxes are disjoint never come within the margin of each other.
//! Swept candidates must also overlap along the six face diagonals ([`crate::ccd::diagonal`]),
//! which cuts the many pairs whose boxes overlap only because they move diagonally. The
//! candidates come from [`BoxTree`]s of those boxes (one per subset of elements), traversed
//! against themselves or each other in parallel; so does the static mode
//! ([`overlapping_triangle_pairs`], [`focused_triangle_pairs`]), and the static
//! self-intersection check uses that tree directly ([`crate::intersections`]). The older
//! median-split [`Bvh`] stays public: the integration tests' reference self-intersection
//! check is built on it.

use glam::DVec3;
use rayon::prelude::*;

use crate::ccd::box_tree::BoxTree;
use crate::ccd::diagonal::DiagonalBox;
use crate::ccd::focus::FocusSplit;
use crate::ccd::laid_out::BroadLayout;
use crate::ccd::occupancy::Occupancy;
use crate::csr::{Csr, csr};

/// An axis-aligned box; `min > max` on an axis means empty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: DVec3,
    /// Upper corner.
    pub max: DVec3,
}

impl Aabb {
    /// The empty box (the identity of [`Aabb::union`]).
    pub const EMPTY: Self = Self {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    /// The smallest box holding every point of `points`.
    pub fn of_points(points: impl IntoIterator<Item = DVec3>) -> Self {
        points.into_iter().fold(Self::EMPTY, |b, p| Self {
            min: b.min.min(p),
            max: b.max.max(p),
        })
    }

    /// The smallest box holding both boxes.
    #[inline]
    pub fn union(&self, other: &Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The box grown by `margin` on every side.
    pub fn inflated(&self, margin: f64) -> Self {
        Self {
            min: self.min - DVec3::splat(margin),
            max: self.max + DVec3::splat(margin),
        }
    }

    /// Whether the two (closed) boxes share a point.
    #[inline]
    pub fn overlaps(&self, other: &Self) -> bool {
        self.min.cmple(other.max).all() && other.min.cmple(self.max).all()
    }

    /// The largest gap between the boxes along an axis: positive when some axis separates
    /// them by that much, zero or less when they overlap (touching counts).
    #[inline]
    pub fn gap(&self, other: &Self) -> f64 {
        (other.min - self.max)
            .max(self.min - other.max)
            .max_element()
    }

    /// The centre of the box.
    #[inline]
    pub fn center(&self) -> DVec3 {
        (self.min + self.max) * 0.5
    }
}

/// Items per leaf of a [`Bvh`].
const LEAF_SIZE: usize = 4;

/// Subtrees with more items than this are built in parallel.
const PARALLEL_BUILD_THRESHOLD: usize = 4096;

/// One node of a [`Bvh`]: a leaf when `count > 0` (items `order[first..first + count]`),
/// otherwise an inner node whose left child follows it and whose right child is `first`.
#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    first: u32,
    count: u32,
}

/// A bounding volume hierarchy over a list of boxes (median split on the longest axis of
/// the box centres). The layout is fixed by the item count alone, which lets the two
/// halves of every large node be built in parallel into disjoint parts of one node array.
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
    /// `boxes[order[k]]`, stored in leaf order so a leaf's items are tested where they lie.
    leaf_boxes: Vec<Aabb>,
}

/// Number of nodes of a subtree over `n > 0` items.
fn node_count(n: usize) -> usize {
    if n <= LEAF_SIZE {
        1
    } else {
        1 + node_count(n / 2) + node_count(n - n / 2)
    }
}

impl Bvh {
    /// Builds the hierarchy over `boxes` (item `i` is `boxes[i]`).
    pub fn build(boxes: &[Aabb]) -> Self {
        let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
        if boxes.is_empty() {
            return Self {
                nodes: Vec::new(),
                order,
                leaf_boxes: Vec::new(),
            };
        }
        let placeholder = Node {
            bounds: Aabb::EMPTY,
            first: 0,
            count: 0,
        };
        let mut nodes = vec![placeholder; node_count(boxes.len())];
        build_subtree(boxes, &mut nodes, &mut order, 0, 0);
        let leaf_boxes = order.par_iter().map(|&i| boxes[i as usize]).collect();
        Self {
            nodes,
            order,
            leaf_boxes,
        }
    }

    /// Number of items.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether the hierarchy holds no item.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// Calls `visit` with every item whose box overlaps `query`.
    pub fn query(&self, query: &Aabb, mut visit: impl FnMut(u32)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = Vec::with_capacity(64);
        stack.push(0usize);
        while let Some(index) = stack.pop() {
            let node = &self.nodes[index];
            if !node.bounds.overlaps(query) {
                continue;
            }
            if node.count > 0 {
                let range = node.first as usize..(node.first + node.count) as usize;
                for (item, bounds) in self.order[range.clone()]
                    .iter()
                    .zip(&self.leaf_boxes[range])
                {
                    if bounds.overlaps(query) {
                        visit(*item);
                    }
                }
            } else {
                stack.push(node.first as usize);
                stack.push(index + 1);
            }
        }
    }
}

/// Builds the subtree over `items` into `nodes` (its own slice of the node array, starting at
/// absolute index `node_base`); `item_base` is the absolute offset of `items` in the order.
fn build_subtree(
    boxes: &[Aabb],
    nodes: &mut [Node],
    items: &mut [u32],
    node_base: usize,
    item_base: usize,
) {
    let bounds = items
        .iter()
        .fold(Aabb::EMPTY, |b, &i| b.union(&boxes[i as usize]));
    if items.len() <= LEAF_SIZE {
        nodes[0] = Node {
            bounds,
            first: item_base as u32,
            count: items.len() as u32,
        };
        return;
    }
    let mid = items.len() / 2;
    let axis = longest_center_axis(boxes, items);
    items.select_nth_unstable_by(mid, |&a, &b| {
        let ca = boxes[a as usize].center()[axis];
        let cb = boxes[b as usize].center()[axis];
        ca.total_cmp(&cb)
    });
    let left_nodes = node_count(mid);
    let right_base = node_base + 1 + left_nodes;
    nodes[0] = Node {
        bounds,
        first: right_base as u32,
        count: 0,
    };
    let (left_tree, right_tree) = nodes[1..].split_at_mut(left_nodes);
    let (left_items, right_items) = items.split_at_mut(mid);
    let right_offset = item_base + mid;
    if mid > PARALLEL_BUILD_THRESHOLD {
        rayon::join(
            || build_subtree(boxes, left_tree, left_items, node_base + 1, item_base),
            || build_subtree(boxes, right_tree, right_items, right_base, right_offset),
        );
    } else {
        build_subtree(boxes, left_tree, left_items, node_base + 1, item_base);
        build_subtree(boxes, right_tree, right_items, right_base, right_offset);
    }
}

/// The axis along which the centres of `items` spread the most.
fn longest_center_axis(boxes: &[Aabb], items: &[u32]) -> usize {
    let spread = Aabb::of_points(items.iter().map(|&i| boxes[i as usize].center()));
    let extent = spread.max - spread.min;
    if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    }
}

/// A triangle mesh moving linearly from `start` to `end` (one position per vertex in each).
/// Pass the same slice twice for a mesh standing still.
#[derive(Clone, Copy, Debug)]
pub struct SweptMesh<'a> {
    /// Vertex positions at t = 0.
    pub start: &'a [DVec3],
    /// Vertex positions at t = 1.
    pub end: &'a [DVec3],
    /// Triangles (vertex ids).
    pub triangles: &'a [[u32; 3]],
    /// Edges (vertex ids) tested against each other, usually every edge of the triangles.
    pub edges: &'a [[u32; 2]],
    /// The triangles and edges at each vertex, if known ([`ElementIncidence::new`] of these
    /// triangles and edges): a focused broad phase then lists the elements around its focus
    /// without scanning the whole mesh.
    pub incidence: Option<&'a ElementIncidence>,
    /// Hierarchies laid out once for these elements, if made ([`BroadLayout::new`]): the
    /// sweep's broad phase then refits them instead of building trees of the elements
    /// around its focus.
    pub layout: Option<&'a BroadLayout>,
}

/// For every vertex, the triangles and the edges it is a corner of (ascending ids).
#[derive(Clone, Debug, Default)]
pub struct ElementIncidence {
    triangles: Csr,
    edges: Csr,
}

impl ElementIncidence {
    /// The incidence of `triangles` and `edges` over `vertex_count` vertices.
    pub fn new(vertex_count: usize, triangles: &[[u32; 3]], edges: &[[u32; 2]]) -> Self {
        let of_triangles = triangles
            .iter()
            .enumerate()
            .flat_map(|(t, c)| c.iter().map(move |&v| (v, t as u32)));
        let of_edges = edges
            .iter()
            .enumerate()
            .flat_map(|(e, c)| c.iter().map(move |&v| (v, e as u32)));
        Self {
            triangles: csr(vertex_count, of_triangles),
            edges: csr(vertex_count, of_edges),
        }
    }

    /// The triangles with a corner among `vertices`, ascending.
    pub fn triangles_at(&self, vertices: &[u32]) -> Vec<u32> {
        gathered(&self.triangles, vertices)
    }

    /// The edges with an end among `vertices`, ascending.
    pub fn edges_at(&self, vertices: &[u32]) -> Vec<u32> {
        gathered(&self.edges, vertices)
    }

    /// Whether this is the incidence of a mesh with these element counts (and vertex count).
    pub fn fits(&self, mesh: &SweptMesh<'_>) -> bool {
        // Every triangle is at three vertices and every edge at two.
        self.triangles.entries() == 3 * mesh.triangles.len()
            && self.edges.entries() == 2 * mesh.edges.len()
            && self.triangles.rows() == mesh.start.len()
    }
}

/// The values of the rows `rows` of `table`, ascending and unique: marked in a bit set (one
/// bit per value up to the largest, far cheaper than sorting the repeated values), then read
/// out in order.
fn gathered(table: &Csr, rows: &[u32]) -> Vec<u32> {
    let mut bits: Vec<u64> = Vec::new();
    let mut marked = 0;
    for &r in rows {
        for &id in table.row(r as usize) {
            let word = id as usize / 64;
            if word >= bits.len() {
                bits.resize(word + 1, 0);
            }
            let bit = 1u64 << (id % 64);
            marked += usize::from(bits[word] & bit == 0);
            bits[word] |= bit;
        }
    }
    let mut ids = Vec::with_capacity(marked);
    for (word, &set) in bits.iter().enumerate() {
        let mut set = set;
        while set != 0 {
            ids.push(64 * word as u32 + set.trailing_zeros());
            set &= set - 1;
        }
    }
    ids
}

impl<'a> SweptMesh<'a> {
    /// A mesh that does not move (start = end) and tests no edges: the static mode.
    pub fn at_rest(positions: &'a [DVec3], triangles: &'a [[u32; 3]]) -> Self {
        Self {
            start: positions,
            end: positions,
            triangles,
            edges: &[],
            incidence: None,
            layout: None,
        }
    }

    /// The box swept by the vertices `ids`, inflated by `margin`.
    fn swept_box(&self, ids: &[u32], margin: f64) -> Aabb {
        let points = ids
            .iter()
            .flat_map(|&v| [self.start[v as usize], self.end[v as usize]]);
        Aabb::of_points(points).inflated(margin)
    }

    /// The extents along the face diagonals swept by the vertices `ids`, grown for `margin`
    /// as [`DiagonalBox::inflated`] says.
    pub fn swept_diagonal(&self, ids: &[u32], margin: f64) -> DiagonalBox {
        let points = ids
            .iter()
            .flat_map(|&v| [self.start[v as usize], self.end[v as usize]]);
        DiagonalBox::of_points(points).inflated(margin)
    }

    /// Whether the elements with vertices `a` and `b` may come within `2 margin` of each
    /// other: their swept boxes, inflated by `margin`, overlap, and so do their diagonal
    /// extents ([`SweptMesh::swept_diagonal`]).
    pub fn may_meet(&self, a: &[u32], b: &[u32], margin: f64) -> bool {
        self.swept_box(a, margin)
            .overlaps(&self.swept_box(b, margin))
            && self
                .swept_diagonal(a, margin)
                .overlaps(&self.swept_diagonal(b, margin))
    }

    /// Swept boxes of every vertex path.
    pub fn vertex_boxes(&self, margin: f64) -> Vec<Aabb> {
        (0..self.start.len() as u32)
            .into_par_iter()
            .map(|v| self.swept_box(&[v], margin))
            .collect()
    }

    /// Swept boxes of every triangle.
    pub fn triangle_boxes(&self, margin: f64) -> Vec<Aabb> {
        self.triangles
            .par_iter()
            .map(|t| self.swept_box(t, margin))
            .collect()
    }

    /// Swept boxes of every edge.
    pub fn edge_boxes(&self, margin: f64) -> Vec<Aabb> {
        self.edges
            .par_iter()
            .map(|e| self.swept_box(e, margin))
            .collect()
    }

    /// Whether vertex `v` moves (its start and end differ).
    fn moves(&self, v: u32) -> bool {
        self.start[v as usize] != self.end[v as usize]
    }
}

/// Pairs that may touch during a motion, found by [`swept_candidates`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Candidates {
    /// `[vertex, triangle]`: the vertex is not a corner of the triangle.
    pub vertex_face: Vec<[u32; 2]>,
    /// `[edge a, edge b]` with `a < b` (indices into [`SweptMesh::edges`]), sharing no vertex.
    pub edge_edge: Vec<[u32; 2]>,
}

impl Candidates {
    /// Total number of pairs.
    pub fn len(&self) -> usize {
        self.vertex_face.len() + self.edge_edge.len()
    }

    /// Whether there is no pair at all.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Sorts both lists (the order the brute force produces), for comparisons.
    pub fn sort(&mut self) {
        self.vertex_face.par_sort_unstable();
        self.edge_edge.par_sort_unstable();
    }
}

/// Every vertex-face and edge-edge pair of `mesh` whose swept boxes, inflated by `margin`,
/// overlap, and their diagonal extents too ([`SweptMesh::may_meet`]); pairs sharing a vertex
/// are skipped. Pairs in which no vertex moves are skipped too (they cannot come into
/// contact during the motion unless they start in contact, which a static check finds),
/// unless `keep_static` is set. Unordered.
pub fn swept_candidates(mesh: &SweptMesh<'_>, margin: f64, keep_static: bool) -> Candidates {
    let everywhere = vec![true; mesh.start.len()];
    focused_candidates(mesh, margin, keep_static, &everywhere)
}

/// [`swept_candidates`] restricted to pairs with at least one vertex flagged in `focus`.
/// The elements touching the focus are "near"; the others whose boxes may meet a near one (by
/// an [`Occupancy`] grid of the near boxes) are "far"; box trees over those find the near
/// pairs and the near-far pairs, so past a few bit tests per element, the cost follows the
/// size of the focus region rather than the mesh.
pub fn focused_candidates(
    mesh: &SweptMesh<'_>,
    margin: f64,
    keep_static: bool,
    focus: &[bool],
) -> Candidates {
    let active = |ids: &[u32]| keep_static || ids.iter().any(|&v| mesh.moves(v));
    let (vertex_face, edge_edge) = rayon::join(
        || focused_vertex_face(mesh, margin, focus, &active),
        || focused_edge_edge(mesh, margin, focus, &active),
    );
    Candidates {
        vertex_face,
        edge_edge,
    }
}

/// The vertex-face pairs of [`focused_candidates`]: focus vertices against the triangles that
/// touch the focus or may meet it, and the other vertices that may meet it against the
/// triangles touching it.
fn focused_vertex_face(
    mesh: &SweptMesh<'_>,
    margin: f64,
    focus: &[bool],
    active: &(impl Fn(&[u32]) -> bool + Sync),
) -> Vec<[u32; 2]> {
    let vertex_box = |v: u32| mesh.swept_box(&[v], margin);
    let triangle_box = |t: u32| mesh.swept_box(&mesh.triangles[t as usize], margin);
    let vertex_near = |v: u32| focus[v as usize];
    let triangle_near = |t: u32| {
        mesh.triangles[t as usize]
            .iter()
            .any(|&v| focus[v as usize])
    };
    let (vertex_count, triangle_count) = (mesh.start.len() as u32, mesh.triangles.len() as u32);
    let near_vertices = Subset::new(flagged_ids(vertex_count, vertex_near), vertex_box);
    let near_triangles = Subset::new(flagged_ids(triangle_count, triangle_near), triangle_box);
    let grid = Occupancy::new(&[near_vertices.boxes(), near_triangles.boxes()].concat());
    let far_vertices = flagged_ids(vertex_count, |v| {
        !vertex_near(v) && grid.may_overlap(&vertex_box(v))
    });
    let far_triangles = flagged_ids(triangle_count, |t| {
        !triangle_near(t) && grid.may_overlap(&triangle_box(t))
    });
    let far_vertices = Subset::new(far_vertices, vertex_box);
    let far_triangles = Subset::new(far_triangles, triangle_box);
    let accept = |v: u32, t: u32| {
        let tri = &mesh.triangles[t as usize];
        let fresh = !tri.contains(&v) && active(&[v, tri[0], tri[1], tri[2]]);
        (fresh && mesh.may_meet(&[v], tri, margin)).then_some([v, t])
    };
    let mut pairs = overlapping_items(&near_vertices, Some(&near_triangles), accept);
    pairs.extend(overlapping_items(
        &near_vertices,
        Some(&far_triangles),
        accept,
    ));
    pairs.extend(overlapping_items(
        &far_vertices,
        Some(&near_triangles),
        accept,
    ));
    pairs
}

/// The edge-edge pairs of [`focused_candidates`]: edges touching the focus against each other
/// and against the other edges that may meet them.
fn focused_edge_edge(
    mesh: &SweptMesh<'_>,
    margin: f64,
    focus: &[bool],
    active: &(impl Fn(&[u32]) -> bool + Sync),
) -> Vec<[u32; 2]> {
    let edge_box = |e: u32| mesh.swept_box(&mesh.edges[e as usize], margin);
    let near = |e: u32| mesh.edges[e as usize].iter().any(|&v| focus[v as usize]);
    let count = mesh.edges.len() as u32;
    let near_edges = Subset::new(flagged_ids(count, near), edge_box);
    let grid = Occupancy::new(near_edges.boxes());
    let far = flagged_ids(count, |e| !near(e) && grid.may_overlap(&edge_box(e)));
    let far_edges = Subset::new(far, edge_box);
    let accept = |a: u32, b: u32| {
        let (ea, eb) = (mesh.edges[a as usize], mesh.edges[b as usize]);
        let fresh = !shares_vertex(&ea, &eb) && active(&[ea[0], ea[1], eb[0], eb[1]]);
        (fresh && mesh.may_meet(&ea, &eb, margin)).then_some([a.min(b), a.max(b)])
    };
    let mut pairs = overlapping_items(&near_edges, None, accept);
    pairs.extend(overlapping_items(&near_edges, Some(&far_edges), accept));
    pairs
}

/// The ids `i < count` with `flagged(i)`, in order.
fn flagged_ids(count: u32, flagged: impl Fn(u32) -> bool + Sync) -> Vec<u32> {
    (0..count).into_par_iter().filter(|&i| flagged(i)).collect()
}

/// A box tree over some elements, with the element id and box of each of its items.
struct Subset {
    ids: Vec<u32>,
    boxes: Vec<Aabb>,
    tree: BoxTree,
}

impl Subset {
    /// The tree over the elements `ids`, element `i` having the box `item_box(i)`.
    fn new(ids: Vec<u32>, item_box: impl Fn(u32) -> Aabb + Sync) -> Self {
        let boxes = ids.par_iter().map(|&i| item_box(i)).collect();
        Self::with_boxes(ids, boxes)
    }

    /// The tree over the elements `ids` whose boxes are `boxes` (one each, in order).
    fn with_boxes(ids: Vec<u32>, boxes: Vec<Aabb>) -> Self {
        let tree = BoxTree::build(&boxes);
        Self { ids, boxes, tree }
    }

    /// The boxes of the elements, in the order of their ids.
    fn boxes(&self) -> &[Aabb] {
        &self.boxes
    }

    /// The element id of tree position `k`.
    fn id(&self, k: u32) -> u32 {
        self.ids[self.tree.order()[k as usize] as usize]
    }
}

/// The pairs `accept(a, b)` keeps among the elements `a` of `first` and `b` of `second`
/// (`None`: of `first` too, each unordered pair once) whose tree boxes overlap.
fn overlapping_items(
    first: &Subset,
    second: Option<&Subset>,
    accept: impl Fn(u32, u32) -> Option<[u32; 2]> + Sync,
) -> Vec<[u32; 2]> {
    let keep = |out: &mut Vec<[u32; 2]>, a: u32, b: u32| out.extend(accept(a, b));
    let found = match second {
        None => first
            .tree
            .self_overlaps(Vec::new, |out, i, j| keep(out, first.id(i), first.id(j))),
        Some(second) => first
            .tree
            .cross_overlaps(&second.tree, Vec::new, |out, i, j| {
                keep(out, first.id(i), second.id(j))
            }),
    };
    found.concat()
}

/// Pairs `[a, b]` (`a < b`) of triangles sharing no vertex whose boxes, inflated by `margin`,
/// overlap at the positions `positions` (the static mode of the broad phase: a [`BoxTree`]
/// traversed against itself). Unordered.
pub fn overlapping_triangle_pairs(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    margin: f64,
) -> Vec<[u32; 2]> {
    let mesh = SweptMesh::at_rest(positions, triangles);
    let item_box = |t: u32| mesh.swept_box(&triangles[t as usize], margin);
    let all = Subset::new((0..triangles.len() as u32).collect(), item_box);
    overlapping_items(&all, None, separate_triangles(triangles, item_box))
}

/// [`overlapping_triangle_pairs`] restricted to pairs in which a triangle has a vertex
/// flagged in `focus` (see [`FocusSplit`]).
pub fn focused_triangle_pairs(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    margin: f64,
    focus: &[bool],
) -> Vec<[u32; 2]> {
    let mesh = SweptMesh::at_rest(positions, triangles);
    let item_box = |t: u32| mesh.swept_box(&triangles[t as usize], margin);
    let in_focus = |t: u32| triangles[t as usize].iter().any(|&v| focus[v as usize]);
    let may_meet = |grid: &Occupancy, _: &(), t: u32| grid.may_overlap(&item_box(t));
    let split = FocusSplit::new(triangles.len() as u32, in_focus, item_box, |_| (), may_meet);
    let near = Subset::with_boxes(split.near, split.near_boxes);
    let far = Subset::new(split.far, item_box);
    let accept = separate_triangles(triangles, item_box);
    let mut pairs = overlapping_items(&near, None, &accept);
    pairs.extend(overlapping_items(&near, Some(&far), &accept));
    pairs
}

/// The test of a pair of triangles `[a, b]`: kept as `[min, max]` when they share no vertex
/// and their double-precision boxes overlap (the trees' single-precision boxes are rounded
/// outward, so they may overlap when these do not).
fn separate_triangles(
    triangles: &[[u32; 3]],
    item_box: impl Fn(u32) -> Aabb + Sync,
) -> impl Fn(u32, u32) -> Option<[u32; 2]> + Sync {
    move |a, b| {
        let apart = !shares_vertex(&triangles[a as usize], &triangles[b as usize]);
        (apart && item_box(a).overlaps(&item_box(b))).then_some([a.min(b), a.max(b)])
    }
}

/// Whether two elements (vertex lists) have a vertex in common.
pub fn shares_vertex(a: &[u32], b: &[u32]) -> bool {
    a.iter().any(|v| b.contains(v))
}

/// Every distinct edge of `triangles`, `[a, b]` with `a < b`, sorted.
pub fn triangle_edges(triangles: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let mut edges: Vec<[u32; 2]> = triangles
        .iter()
        .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
        .map(|[a, b]| [a.min(b), a.max(b)])
        .collect();
    edges.par_sort_unstable();
    edges.dedup();
    edges
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box(at: DVec3) -> Aabb {
        Aabb {
            min: at,
            max: at + DVec3::ONE,
        }
    }

    #[test]
    fn incidence_gathers_each_element_once_in_order() {
        // A strip of triangles [i, i + 1, i + 2]: ids beyond one word of the bit set.
        let triangles: Vec<[u32; 3]> = (0..200).map(|i| [i, i + 1, i + 2]).collect();
        let edges = triangle_edges(&triangles);
        let incidence = ElementIncidence::new(202, &triangles, &edges);
        for vertices in [
            vec![],
            vec![0],
            vec![150, 3, 150, 64, 201],
            (0..202).collect(),
        ] {
            let mut expected: Vec<u32> = (0..triangles.len() as u32)
                .filter(|&t| triangles[t as usize].iter().any(|v| vertices.contains(v)))
                .collect();
            assert_eq!(incidence.triangles_at(&vertices), expected, "{vertices:?}");
            expected = (0..edges.len() as u32)
                .filter(|&e| edges[e as usize].iter().any(|v| vertices.contains(v)))
                .collect();
            assert_eq!(incidence.edges_at(&vertices), expected, "{vertices:?}");
        }
    }

    #[test]
    fn the_gap_is_the_widest_separating_axis() {
        let a = unit_box(DVec3::ZERO);
        assert_eq!(a.gap(&unit_box(DVec3::new(3.0, 0.5, -1.5))), 2.0);
        assert_eq!(unit_box(DVec3::new(0.0, -4.0, 0.0)).gap(&a), 3.0);
        // Touching boxes have no gap; overlapping ones a negative one.
        assert_eq!(a.gap(&unit_box(DVec3::X)), 0.0);
        assert!(a.gap(&unit_box(DVec3::splat(0.5))) < 0.0);
    }

    #[test]
    fn node_count_matches_the_built_tree() {
        for n in [1, 3, 4, 5, 17, 100, 9000] {
            let boxes: Vec<Aabb> = (0..n).map(|i| unit_box(DVec3::splat(i as f64))).collect();
            let tree = Bvh::build(&boxes);
            assert_eq!(tree.nodes.len(), node_count(n));
            let mut sorted = tree.order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..n as u32).collect::<Vec<_>>());
        }
    }

    #[test]
    fn query_finds_touching_boxes_only() {
        let boxes: Vec<Aabb> = (0..50)
            .map(|i| unit_box(DVec3::new(2.0 * i as f64, 0.0, 0.0)))
            .collect();
        let tree = Bvh::build(&boxes);
        let mut hits = Vec::new();
        tree.query(&unit_box(DVec3::new(9.0, 0.5, 0.5)), |i| hits.push(i));
        hits.sort_unstable();
        // [9, 10] touches box 4 ([8, 9]) at x = 9 and box 5 ([10, 11]) at x = 10.
        assert_eq!(hits, vec![4, 5]);
    }

    #[test]
    fn moving_vertex_finds_the_triangle_it_crosses() {
        let start = [DVec3::new(0.2, 0.2, 1.0), DVec3::ZERO, DVec3::X, DVec3::Y];
        let mut end = start;
        end[0].z = -1.0;
        let triangles = [[1, 2, 3]];
        let edges = triangle_edges(&triangles);
        let mesh = SweptMesh {
            start: &start,
            end: &end,
            triangles: &triangles,
            edges: &edges,
            incidence: None,
            layout: None,
        };
        let found = swept_candidates(&mesh, 0.0, false);
        assert_eq!(found.vertex_face, vec![[0, 0]]);
        let still = SweptMesh {
            end: &start,
            ..mesh
        };
        assert!(swept_candidates(&still, 0.0, false).is_empty());
    }
}
