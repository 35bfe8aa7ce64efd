//! The sweep's broad phase over hierarchies laid out once, at bind time: one tree each over
//! all the vertices, all the triangles and all the edges of the mesh, in the split order of
//! the rest pose ([`split_order`], as the static check lays out its triangles). Each sweep
//! only refits the boxes and descends the trees with the elements touching the focus marked
//! ([`BoxTree::marked_self_overlaps`], [`BoxTree::marked_cross_overlaps`]): no per-sweep
//! sort, and no split into near and far elements, whose search scans the whole mesh. The
//! vertices' extents are laid out in the vertex tree's order too, and the triangles and
//! edges name their corners by position in it, so the pair tests of a subtree read nearby
//! memory. The pairs, their test and their order are those of
//! [`crate::ccd::focused::sorted_candidates`] without a layout.

use glam::{DVec3, Vec3A};
use rayon::prelude::*;

use crate::ccd::box_tree::{Box32, BoxTree, Marks};
use crate::ccd::broad::{Aabb, SweptMesh, shares_vertex};
use crate::ccd::diagonal::DiagonalBox;
use crate::ccd::focused::{FOCUS, KeyList, MOVES, SortedCandidates, VertexBoxes, id_bits};
use crate::ccd::radix::sort_chunks;
use crate::ccd::split_order::split_order;

/// The leaf orders of one mesh's vertices, triangles and edges (see the module
/// documentation). Every element's corners are stored as the vertices' positions in the
/// vertex order (their ranks), and each sweep lays the vertices' extents out in that order:
/// elements close together in a tree then read extents close together in memory, where the
/// mesh's own vertex numbering would scatter them.
#[derive(Clone, Debug, Default)]
pub struct BroadLayout {
    vertices: Layout<1>,
    triangles: Layout<3>,
    edges: Layout<2>,
}

/// Elements of one kind in leaf order: their ids and their corners' ranks.
#[derive(Clone, Debug, Default)]
struct Layout<const K: usize> {
    order: Vec<u32>,
    corners: Vec<[u32; K]>,
}

impl<const K: usize> Layout<K> {
    /// The split order of the elements' centres at `rest`, corners given as `rank`s.
    fn new(rest: &[DVec3], elements: &[[u32; K]], rank: &[u32]) -> Self {
        let order = split_order(&centres(rest, elements));
        let corners = (order.par_iter())
            .map(|&i| elements[i as usize].map(|v| rank[v as usize]))
            .collect();
        Self { order, corners }
    }

    /// The tree of these elements' swept boxes, and the marks of those touching the focus
    /// (out of line: called once a sweep, and then a part of its own in a profile).
    #[inline(never)]
    fn tree(&self, vertices: &VertexExtents) -> (BoxTree, Marks) {
        let tree = BoxTree::fitted(self.order.clone(), |k| vertices.of32(&self.corners[k]));
        let marks = tree.marks(|k| vertices.flags(&self.corners[k]) & FOCUS != 0);
        (tree, marks)
    }

    /// Whether this is a layout of `elements`: as many, and the first in leaf order has the
    /// same vertices (a cheap guard against the layout of another mesh).
    fn fits(&self, elements: &[[u32; K]], vertex_order: &[u32]) -> bool {
        self.order.len() == elements.len()
            && (self.order.first().zip(self.corners.first())).is_none_or(|(&i, ranks)| {
                let ids = ranks.map(|r| vertex_order.get(r as usize).copied());
                elements[i as usize].map(Some) == ids
            })
    }

    /// The element at leaf position `k`: its id and its corners' ranks.
    #[inline]
    fn at(&self, k: u32) -> (u32, [u32; K]) {
        (self.order[k as usize], self.corners[k as usize])
    }
}

/// The centres of `elements` at `rest`, in single precision.
fn centres<const K: usize>(rest: &[DVec3], elements: &[[u32; K]]) -> Vec<Vec3A> {
    elements
        .par_iter()
        .map(|ids| {
            let sum = ids.iter().fold(DVec3::ZERO, |s, &v| s + rest[v as usize]);
            (sum / K as f64).as_vec3a()
        })
        .collect()
}

impl BroadLayout {
    /// The layout of a mesh with the vertices `rest` (one per vertex, the pose whose order is
    /// kept), `triangles` and `edges`.
    pub fn new(rest: &[DVec3], triangles: &[[u32; 3]], edges: &[[u32; 2]]) -> Self {
        let singles: Vec<[u32; 1]> = (0..rest.len() as u32).map(|v| [v]).collect();
        let vertex_order = split_order(&centres(rest, &singles));
        let mut rank = vec![0; rest.len()];
        for (r, &v) in vertex_order.iter().enumerate() {
            rank[v as usize] = r as u32;
        }
        let (triangles, edges) = rayon::join(
            || Layout::new(rest, triangles, &rank),
            || Layout::new(rest, edges, &rank),
        );
        let vertices = Layout {
            corners: (0..rest.len() as u32).map(|r| [r]).collect(),
            order: vertex_order,
        };
        Self {
            vertices,
            triangles,
            edges,
        }
    }

    /// Whether this is a layout of `mesh`'s elements: their counts, and the vertices of the
    /// first triangle and edge in leaf order (a cheap guard against another mesh's layout).
    pub fn fits(&self, mesh: &SweptMesh<'_>) -> bool {
        let vertex_order = &self.vertices.order;
        vertex_order.len() == mesh.start.len()
            && self.triangles.fits(mesh.triangles, vertex_order)
            && self.edges.fits(mesh.edges, vertex_order)
    }
}

/// Every vertex's swept box and diagonal extents, grown for the margin, and its flags, by
/// rank (position in the layout's vertex order): what the pair test reads (an element's are
/// the union of its vertices').
struct VertexExtents {
    boxes: Vec<Aabb>,
    /// The boxes rounded outward to single precision (an element's single-precision box is
    /// the union of its vertices', bit for bit: the rounding is monotone).
    boxes32: Vec<Box32>,
    diagonals: Vec<DiagonalBox>,
    flags: Vec<u8>,
}

impl VertexExtents {
    /// The extents of the vertices of `vertices` in the order `order` (out of line, as
    /// [`Layout::tree`]).
    #[inline(never)]
    fn new(vertices: &VertexBoxes<'_>, order: &[u32]) -> Self {
        let (((boxes, boxes32), diagonals), flags) = order
            .par_iter()
            .map(|&v| {
                let b = vertices.vertex(v);
                (
                    ((b, Box32::outward(&b)), vertices.vertex_diagonal(v)),
                    vertices.flags([v]),
                )
            })
            .unzip();
        Self {
            boxes,
            boxes32,
            diagonals,
            flags,
        }
    }

    /// The box of the element with vertices of ranks `ranks`.
    #[inline]
    fn of<const K: usize>(&self, ranks: &[u32; K]) -> Aabb {
        ranks
            .iter()
            .fold(Aabb::EMPTY, |b, &r| b.union(&self.boxes[r as usize]))
    }

    /// The single-precision box of the element with vertices of ranks `ranks`.
    #[inline]
    fn of32<const K: usize>(&self, ranks: &[u32; K]) -> Box32 {
        let first = self.boxes32[ranks[0] as usize];
        ranks[1..]
            .iter()
            .fold(first, |b, &r| b.union(&self.boxes32[r as usize]))
    }

    /// The diagonal extents of the element with vertices of ranks `ranks`.
    #[inline]
    fn diagonal_of<const K: usize>(&self, ranks: &[u32; K]) -> DiagonalBox {
        ranks.iter().fold(DiagonalBox::EMPTY, |d, &r| {
            d.union(&self.diagonals[r as usize])
        })
    }

    /// The flags of the element with vertices of ranks `ranks`.
    #[inline]
    fn flags<const K: usize>(&self, ranks: &[u32; K]) -> u8 {
        ranks.iter().fold(0, |f, &r| f | self.flags[r as usize])
    }
}

/// [`crate::ccd::focused::sorted_candidates`] over `layout` (which must fit `mesh`).
pub(crate) fn laid_out_candidates(
    mesh: &SweptMesh<'_>,
    layout: &BroadLayout,
    vertices: &VertexBoxes<'_>,
) -> SortedCandidates {
    let vertices = &VertexExtents::new(vertices, &layout.vertices.order);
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
    vertices: &VertexExtents,
    a: &[u32; K],
    b: &[u32; L],
) -> bool {
    !shares_vertex(a, b)
        && (vertices.flags(a) | vertices.flags(b)) & MOVES != 0
        && vertices.of(a).overlaps(&vertices.of(b))
        && diagonals_overlap(vertices, a, b)
}

/// The diagonal test of [`pairs_with`], out of line (most pairs stop before it).
#[inline(never)]
fn diagonals_overlap<const K: usize, const L: usize>(
    vertices: &VertexExtents,
    a: &[u32; K],
    b: &[u32; L],
) -> bool {
    vertices.diagonal_of(a).overlaps(&vertices.diagonal_of(b))
}
