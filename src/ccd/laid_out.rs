//! The sweep's broad phase over hierarchies laid out once, at bind time: one tree each over
//! all the vertices, all the triangles and all the edges of the mesh, in the split order of
//! the rest pose ([`split_order`], as the static check lays out its triangles). Each sweep
//! only refits the boxes and descends the trees with the elements touching the focus marked
//! ([`BoxTree::marked_self_overlaps`], [`BoxTree::marked_cross_overlaps`]): no per-sweep
//! sort, and no split into near and far elements, whose search scans the whole mesh. The
//! pairs, their test and their order are those of [`crate::ccd::focused::sorted_candidates`]
//! without a layout.

use glam::{DVec3, Vec3A};
use rayon::prelude::*;

use crate::ccd::box_tree::{Box32, BoxTree, Marks};
use crate::ccd::broad::{Aabb, SweptMesh, shares_vertex};
use crate::ccd::diagonal::DiagonalBox;
use crate::ccd::focused::{FOCUS, KeyList, MOVES, SortedCandidates, VertexBoxes, id_bits};
use crate::ccd::radix::sort_chunks;
use crate::ccd::split_order::split_order;

/// The leaf orders of one mesh's vertices, triangles and edges (see the module
/// documentation).
#[derive(Clone, Debug, Default)]
pub struct BroadLayout {
    vertices: Layout<1>,
    triangles: Layout<3>,
    edges: Layout<2>,
}

/// Elements of one kind in leaf order: their ids and their vertices.
#[derive(Clone, Debug, Default)]
struct Layout<const K: usize> {
    order: Vec<u32>,
    corners: Vec<[u32; K]>,
}

impl<const K: usize> Layout<K> {
    /// The split order of the elements' centres at `rest`.
    fn new(rest: &[DVec3], elements: &[[u32; K]]) -> Self {
        let centres: Vec<Vec3A> = elements
            .par_iter()
            .map(|ids| {
                let sum = ids.iter().fold(DVec3::ZERO, |s, &v| s + rest[v as usize]);
                (sum / K as f64).as_vec3a()
            })
            .collect();
        let order = split_order(&centres);
        let corners = order.iter().map(|&i| elements[i as usize]).collect();
        Self { order, corners }
    }

    /// The tree of these elements' swept boxes, and the marks of those touching the focus
    /// (out of line: called once a sweep, and then a part of its own in a profile).
    #[inline(never)]
    fn tree(&self, vertices: &VertexExtents<'_>) -> (BoxTree, Marks) {
        let mut tree = BoxTree::with_order(self.order.clone());
        tree.refit(|k| vertices.of32(&self.corners[k]));
        let flags = |k: usize| vertices.vertices.flags(self.corners[k]);
        let marks = tree.marks(|k| flags(k) & FOCUS != 0);
        (tree, marks)
    }

    /// Whether this is a layout of `elements`: as many, and the first in leaf order has the
    /// same vertices (a cheap guard against the layout of another mesh).
    fn fits(&self, elements: &[[u32; K]]) -> bool {
        self.order.len() == elements.len()
            && (self.order.first().zip(self.corners.first()))
                .is_none_or(|(&i, corners)| elements[i as usize] == *corners)
    }

    /// The element at leaf position `k`: its id and vertices.
    #[inline]
    fn at(&self, k: u32) -> (u32, [u32; K]) {
        (self.order[k as usize], self.corners[k as usize])
    }
}

impl BroadLayout {
    /// The layout of a mesh with the vertices `rest` (one per vertex, the pose whose order is
    /// kept), `triangles` and `edges`.
    pub fn new(rest: &[DVec3], triangles: &[[u32; 3]], edges: &[[u32; 2]]) -> Self {
        let vertices: Vec<[u32; 1]> = (0..rest.len() as u32).map(|v| [v]).collect();
        let ((vertices, triangles), edges) = rayon::join(
            || {
                rayon::join(
                    || Layout::new(rest, &vertices),
                    || Layout::new(rest, triangles),
                )
            },
            || Layout::new(rest, edges),
        );
        Self {
            vertices,
            triangles,
            edges,
        }
    }

    /// Whether this is a layout of `mesh`'s elements: their counts, and the vertices of the
    /// first triangle and edge in leaf order (a cheap guard against another mesh's layout).
    pub fn fits(&self, mesh: &SweptMesh<'_>) -> bool {
        self.vertices.order.len() == mesh.start.len()
            && self.triangles.fits(mesh.triangles)
            && self.edges.fits(mesh.edges)
    }
}

/// Every vertex's swept box and diagonal extents, grown for the margin, and its flags: what
/// the pair test reads (an element's are the union of its vertices').
struct VertexExtents<'v> {
    vertices: &'v VertexBoxes<'v>,
    boxes: Vec<Aabb>,
    /// The boxes rounded outward to single precision (an element's single-precision box is
    /// the union of its vertices', bit for bit: the rounding is monotone).
    boxes32: Vec<Box32>,
    diagonals: Vec<DiagonalBox>,
}

impl<'v> VertexExtents<'v> {
    /// The extents of every vertex of `vertices` (out of line, as [`Layout::tree`]).
    #[inline(never)]
    fn new(vertices: &'v VertexBoxes<'v>) -> Self {
        let ((boxes, boxes32), diagonals) = (0..vertices.len() as u32)
            .into_par_iter()
            .map(|v| {
                let b = vertices.vertex(v);
                ((b, Box32::outward(&b)), vertices.vertex_diagonal(v))
            })
            .unzip();
        Self {
            vertices,
            boxes,
            boxes32,
            diagonals,
        }
    }

    /// The box of the element with vertices `ids`.
    #[inline]
    fn of<const K: usize>(&self, ids: &[u32; K]) -> Aabb {
        ids.iter()
            .fold(Aabb::EMPTY, |b, &v| b.union(&self.boxes[v as usize]))
    }

    /// The single-precision box of the element with vertices `ids`.
    #[inline]
    fn of32<const K: usize>(&self, ids: &[u32; K]) -> Box32 {
        let first = self.boxes32[ids[0] as usize];
        ids[1..]
            .iter()
            .fold(first, |b, &v| b.union(&self.boxes32[v as usize]))
    }

    /// The diagonal extents of the element with vertices `ids`.
    #[inline]
    fn diagonal_of<const K: usize>(&self, ids: &[u32; K]) -> DiagonalBox {
        ids.iter().fold(DiagonalBox::EMPTY, |d, &v| {
            d.union(&self.diagonals[v as usize])
        })
    }
}

/// [`crate::ccd::focused::sorted_candidates`] over `layout` (which must fit `mesh`).
pub(crate) fn laid_out_candidates(
    mesh: &SweptMesh<'_>,
    layout: &BroadLayout,
    vertices: &VertexBoxes<'_>,
) -> SortedCandidates {
    let vertices = &VertexExtents::new(vertices);
    let ((vertex_tree, triangle_tree), edge_tree) = rayon::join(
        || {
            rayon::join(
                || layout.vertices.tree(vertices),
                || layout.triangles.tree(vertices),
            )
        },
        || layout.edges.tree(vertices),
    );
    let (vertex_face, edge_edge) = rayon::join(
        || {
            let shift = id_bits(mesh.triangles.len());
            let (vertex_tree, vertex_marks) = &vertex_tree;
            let (triangle_tree, triangle_marks) = &triangle_tree;
            let chunks = vertex_tree.marked_cross_overlaps(
                triangle_tree,
                (vertex_marks, triangle_marks),
                Vec::new,
                |out: &mut Vec<u64>, i, j| {
                    let (v, a) = layout.vertices.at(i);
                    let (t, b) = layout.triangles.at(j);
                    if pairs_with(vertices, &a, &b) {
                        out.push((u64::from(v) << shift) | u64::from(t));
                    }
                },
            );
            KeyList {
                keys: sort_chunks(&chunks, shift + id_bits(mesh.start.len())),
                shift,
            }
        },
        || {
            let shift = id_bits(mesh.edges.len());
            let (edge_tree, edge_marks) = &edge_tree;
            let chunks =
                edge_tree.marked_self_overlaps(edge_marks, Vec::new, |out: &mut Vec<u64>, i, j| {
                    let (e, a) = layout.edges.at(i);
                    let (f, b) = layout.edges.at(j);
                    if pairs_with(vertices, &a, &b) {
                        let (lo, hi) = (e.min(f), e.max(f));
                        out.push((u64::from(lo) << shift) | u64::from(hi));
                    }
                });
            KeyList {
                keys: sort_chunks(&chunks, 2 * shift),
                shift,
            }
        },
    );
    SortedCandidates {
        vertex_face,
        edge_edge,
    }
}

/// Whether the elements with vertices `a` and `b`, whose single-precision boxes overlap, are
/// a pair the sweep needs: no shared vertex, one of them moving, and double-precision boxes
/// and diagonal extents that overlap.
#[inline]
fn pairs_with<const K: usize, const L: usize>(
    vertices: &VertexExtents<'_>,
    a: &[u32; K],
    b: &[u32; L],
) -> bool {
    !shares_vertex(a, b)
        && (vertices.vertices.flags(*a) | vertices.vertices.flags(*b)) & MOVES != 0
        && vertices.of(a).overlaps(&vertices.of(b))
        && diagonals_overlap(vertices, a, b)
}

/// The diagonal test of [`pairs_with`], out of line (most pairs stop before it).
#[inline(never)]
fn diagonals_overlap<const K: usize, const L: usize>(
    vertices: &VertexExtents<'_>,
    a: &[u32; K],
    b: &[u32; L],
) -> bool {
    vertices.diagonal_of(a).overlaps(&vertices.diagonal_of(b))
}
