//! The swept broad phase as the sweep uses it: the pairs of [`focused_candidates`] without
//! the static ones (`keep_static` false), found once per call from one swept box per vertex,
//! and returned sorted.
//!
//! Every element's box is the union of its vertices' boxes (the same bounds, bit for bit, as
//! the box of all its start and end positions inflated by the margin: rounding is monotone,
//! so the inflation commutes with the minimum and maximum). Which elements that do not touch
//! the focus may meet those that do is decided on [`Occupancy`] grids sharing one frame, from
//! the grid cells of each vertex box, found once: a few byte comparisons per element instead
//! of a box of its corners. A pair whose boxes overlap is kept only if its elements' extents
//! along the face diagonals overlap too ([`DiagonalBox`], computed per element from its
//! corners as [`SweptMesh::swept_diagonal`] does). Pairs come out as integer keys (first id
//! in the high bits), which a radix sort puts in the canonical order.
//!
//! [`focused_candidates`]: crate::ccd::broad::focused_candidates

use glam::DVec3;
use rayon::prelude::*;

use crate::ccd::box_tree::BoxTree;
use crate::ccd::broad::{Aabb, Candidates, SweptMesh, shares_vertex};
use crate::ccd::diagonal::DiagonalBox;
use crate::ccd::laid_out::laid_out_candidates;
use crate::ccd::occupancy::{CELLS_ABOVE, Occupancy};
use crate::ccd::radix::sort_chunks;

/// Flag of a vertex in the focus, or of an element with such a vertex.
pub(crate) const FOCUS: u8 = 1;

/// Flag of a moving vertex, or of an element with one.
pub(crate) const MOVES: u8 = 2;

/// The near elements are gathered from the mesh's incidence when the focus holds at most
/// this fraction (its inverse) of the vertices, else found by a scan of every element.
const GATHER_FRACTION: usize = 4;

/// Sorted pairs `[a, b]` stored as keys `(a << shift) | b`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct KeyList {
    /// The keys, ascending (so the pairs are in lexicographic order).
    pub keys: Vec<u64>,
    /// Bits of the second id.
    pub shift: u32,
}

impl KeyList {
    /// The pair of key `key`.
    #[inline]
    pub fn pair(&self, key: u64) -> [u32; 2] {
        let low = (1u64 << self.shift) - 1;
        [(key >> self.shift) as u32, (key & low) as u32]
    }

    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// Whether there is no pair.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// The pairs, in order.
    pub fn pairs(&self) -> Vec<[u32; 2]> {
        self.keys.par_iter().map(|&k| self.pair(k)).collect()
    }
}

/// The candidates of one motion, sorted: `[vertex, triangle]` and `[edge a, edge b]` keys.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SortedCandidates {
    /// Vertex-face pairs, by vertex then triangle.
    pub vertex_face: KeyList,
    /// Edge-edge pairs (`a < b`), by `a` then `b`.
    pub edge_edge: KeyList,
}

impl SortedCandidates {
    /// The pairs as [`Candidates`] (sorted, as [`Candidates::sort`] leaves them).
    pub fn to_candidates(&self) -> Candidates {
        Candidates {
            vertex_face: self.vertex_face.pairs(),
            edge_edge: self.edge_edge.pairs(),
        }
    }
}

/// The vertex-face and edge-edge pairs of `mesh` whose swept boxes, inflated by `margin`,
/// overlap, and their diagonal extents too, sharing no vertex, with a moving vertex and
/// (with a `focus`) a vertex in the focus: [`focused_candidates`] with `keep_static` false,
/// sorted.
///
/// [`focused_candidates`]: crate::ccd::broad::focused_candidates
pub fn sorted_candidates(
    mesh: &SweptMesh<'_>,
    margin: f64,
    focus: Option<&[bool]>,
) -> SortedCandidates {
    let vertices = VertexBoxes::new(mesh, margin, focus);
    if let Some(layout) = mesh.layout {
        assert!(layout.fits(mesh), "the broad layout of another mesh");
        return laid_out_candidates(mesh, layout, &vertices);
    }
    let near = ElementSets::near(mesh, &vertices);
    let far = ElementSets::far(mesh, &vertices, &near, focus.is_none());
    let (vertex_face, edge_edge) = rayon::join(
        || vertex_face_pairs(mesh, &near, &far),
        || edge_edge_pairs(mesh, &near, &far),
    );
    SortedCandidates {
        vertex_face,
        edge_edge,
    }
}

/// The flags of every vertex, and its swept box on demand (computed the same way each time,
/// so every element's box is the same bits wherever it is taken).
pub(crate) struct VertexBoxes<'m> {
    start: &'m [DVec3],
    end: &'m [DVec3],
    margin: f64,
    flags: Vec<u8>,
}

impl<'m> VertexBoxes<'m> {
    /// Boxes inflated by `margin`; every vertex is in the focus without one.
    fn new(mesh: &SweptMesh<'m>, margin: f64, focus: Option<&[bool]>) -> Self {
        let flags = (0..mesh.start.len())
            .into_par_iter()
            .map(|v| {
                let in_focus = focus.is_none_or(|f| f[v]);
                (u8::from(in_focus) * FOCUS) | (u8::from(mesh.start[v] != mesh.end[v]) * MOVES)
            })
            .collect();
        Self {
            start: mesh.start,
            end: mesh.end,
            margin,
            flags,
        }
    }

    /// The swept box of vertex `v`, inflated by the margin.
    #[inline]
    pub(crate) fn vertex(&self, v: u32) -> Aabb {
        let (s, e) = (self.start[v as usize], self.end[v as usize]);
        Aabb {
            min: s.min(e),
            max: s.max(e),
        }
        .inflated(self.margin)
    }

    /// The diagonal extents swept by vertex `v`, grown for the margin (an element's are the
    /// union of its vertices', bit for bit: the rounding is monotone).
    #[inline]
    pub(crate) fn vertex_diagonal(&self, v: u32) -> DiagonalBox {
        let (s, e) = (self.start[v as usize], self.end[v as usize]);
        DiagonalBox::of_points([s, e]).inflated(self.margin)
    }

    /// The box of an element with vertices `ids`.
    #[inline]
    fn of<const K: usize>(&self, ids: [u32; K]) -> Aabb {
        ids.iter()
            .fold(Aabb::EMPTY, |b, &v| b.union(&self.vertex(v)))
    }

    /// The diagonal extents swept by an element with vertices `ids`, grown for the margin
    /// (the same bits as [`SweptMesh::swept_diagonal`]).
    #[inline]
    fn diagonal_of<const K: usize>(&self, ids: [u32; K]) -> DiagonalBox {
        let points = ids
            .iter()
            .flat_map(|&v| [self.start[v as usize], self.end[v as usize]]);
        DiagonalBox::of_points(points).inflated(self.margin)
    }

    /// The flags of an element with vertices `ids`.
    #[inline]
    pub(crate) fn flags<const K: usize>(&self, ids: [u32; K]) -> u8 {
        ids.iter().fold(0, |f, &v| f | self.flags[v as usize])
    }
}

/// Some elements of one kind (`K` vertices each) in a box tree, their ids, vertices, boxes,
/// diagonal extents and moving flags stored in the tree's leaf order (so a pair test reads
/// memory near the last one's rather than the mesh's element lists).
struct Side<const K: usize> {
    ids: Vec<u32>,
    corners: Vec<[u32; K]>,
    boxes: Vec<Aabb>,
    diagonals: Vec<DiagonalBox>,
    moves: Vec<bool>,
    tree: BoxTree,
}

/// One element of a [`Side`], as a pair test sees it.
#[derive(Clone, Copy)]
struct Item<'s, const K: usize> {
    id: u32,
    corners: &'s [u32; K],
    bounds: &'s Aabb,
    diagonal: &'s DiagonalBox,
    moves: bool,
}

impl<const K: usize> Item<'_, K> {
    /// Whether the pair of this element and `other` is one the sweep needs: no shared vertex,
    /// one of them moving, and boxes and diagonal extents that both overlap (they may come
    /// within the margin of each other). Most pairs the traversal reports are neighbours in
    /// the mesh, so the shared vertex is tested first.
    #[inline]
    fn pairs_with<const L: usize>(&self, other: &Item<'_, L>) -> bool {
        !shares_vertex(self.corners, other.corners)
            && (self.moves || other.moves)
            && self.bounds.overlaps(other.bounds)
            && diagonals_overlap(self.diagonal, other.diagonal)
    }
}

/// [`DiagonalBox::overlaps`], out of line: the box tree's traversal calls the pair test for
/// every pair of leaf items, and most fail on their boxes, so the rest of the test is kept
/// out of the inlined part.
#[inline(never)]
fn diagonals_overlap(a: &DiagonalBox, b: &DiagonalBox) -> bool {
    a.overlaps(b)
}

impl<const K: usize> Side<K> {
    /// The elements `ids`, element `i` having the vertices `corners(i)`.
    fn new(
        vertices: &VertexBoxes<'_>,
        ids: Vec<u32>,
        corners: impl Fn(u32) -> [u32; K] + Sync,
    ) -> Self {
        let boxes: Vec<Aabb> = ids.par_iter().map(|&i| vertices.of(corners(i))).collect();
        let tree = BoxTree::build(&boxes);
        let in_leaf_order = |k: &u32| ids[*k as usize];
        let ids: Vec<u32> = tree.order().par_iter().map(in_leaf_order).collect();
        let corners: Vec<[u32; K]> = ids.par_iter().map(|&i| corners(i)).collect();
        let boxes = tree
            .order()
            .par_iter()
            .map(|&k| boxes[k as usize])
            .collect();
        let moves = corners
            .par_iter()
            .map(|&c| vertices.flags(c) & MOVES != 0)
            .collect();
        let diagonals = corners
            .par_iter()
            .map(|&c| vertices.diagonal_of(c))
            .collect();
        Self {
            ids,
            corners,
            boxes,
            diagonals,
            moves,
            tree,
        }
    }

    /// The element at tree position `k`.
    #[inline]
    fn item(&self, k: u32) -> Item<'_, K> {
        let k = k as usize;
        Item {
            id: self.ids[k],
            corners: &self.corners[k],
            bounds: &self.boxes[k],
            diagonal: &self.diagonals[k],
            moves: self.moves[k],
        }
    }

    /// The boxes (in leaf order).
    fn boxes(&self) -> &[Aabb] {
        &self.boxes
    }
}

/// Some elements of each kind: the near ones (a vertex in the focus) or the far ones (no
/// vertex in the focus, but boxes that may meet a near element they can pair with: vertices
/// near triangles, triangles near vertices, edges near edges).
struct ElementSets {
    vertices: Side<1>,
    triangles: Side<3>,
    edges: Side<2>,
}

impl ElementSets {
    /// The [`Side`]s of the given vertex, triangle and edge ids, built in parallel.
    fn of(
        mesh: &SweptMesh<'_>,
        vertices: &VertexBoxes<'_>,
        (vertex_ids, triangle_ids, edge_ids): (Vec<u32>, Vec<u32>, Vec<u32>),
    ) -> Self {
        let ((vertex_side, triangle_side), edge_side) = rayon::join(
            || {
                rayon::join(
                    || Side::new(vertices, vertex_ids, |v| [v]),
                    || Side::new(vertices, triangle_ids, |t| mesh.triangles[t as usize]),
                )
            },
            || Side::new(vertices, edge_ids, |e| mesh.edges[e as usize]),
        );
        Self {
            vertices: vertex_side,
            triangles: triangle_side,
            edges: edge_side,
        }
    }

    /// The near elements of `mesh`.
    fn near(mesh: &SweptMesh<'_>, vertices: &VertexBoxes<'_>) -> Self {
        let near = |flags: u8| flags & FOCUS != 0;
        let vertex_ids = flagged_ids(mesh.start.len() as u32, |v| {
            near(vertices.flags[v as usize])
        });
        let (triangle_ids, edge_ids) = match mesh.incidence {
            // A small focus: its elements from the incidence, without a scan of the mesh.
            Some(incidence) if vertex_ids.len() * GATHER_FRACTION <= mesh.start.len() => {
                assert!(incidence.fits(mesh), "the incidence of another mesh");
                rayon::join(
                    || incidence.triangles_at(&vertex_ids),
                    || incidence.edges_at(&vertex_ids),
                )
            }
            _ => rayon::join(
                || {
                    flagged_ids(mesh.triangles.len() as u32, |t| {
                        near(vertices.flags(mesh.triangles[t as usize]))
                    })
                },
                || {
                    flagged_ids(mesh.edges.len() as u32, |e| {
                        near(vertices.flags(mesh.edges[e as usize]))
                    })
                },
            ),
        };
        Self::of(mesh, vertices, (vertex_ids, triangle_ids, edge_ids))
    }

    /// The far elements of `mesh` against `near` (none when every vertex is in the focus).
    fn far(
        mesh: &SweptMesh<'_>,
        vertices: &VertexBoxes<'_>,
        near: &ElementSets,
        everywhere: bool,
    ) -> Self {
        let ids = if everywhere {
            (Vec::new(), Vec::new(), Vec::new())
        } else {
            let g = FarGrids::new(vertices, near);
            (
                flagged_ids(mesh.start.len() as u32, |v| g.far(&g.near_triangles, [v])),
                flagged_ids(mesh.triangles.len() as u32, |t| {
                    g.far(&g.near_vertices, mesh.triangles[t as usize])
                }),
                flagged_ids(mesh.edges.len() as u32, |e| {
                    g.far(&g.near_edges, mesh.edges[e as usize])
                }),
            )
        };
        Self::of(mesh, vertices, ids)
    }
}

/// Lanes of a vertex's [`FarGrids`] word: the cells of its box's corners, then its mark (the
/// last lane is unused).
const LO: usize = 0;
/// First lane of the upper corner's cell, stored as `!cell` (so that one lane-wise minimum
/// over an element's vertices gives the minimum lower and the maximum upper cell).
const HI: usize = 3;
/// Lane of the mark: bits `0..3` set when the box lies wholly below the grid along axis `k`,
/// bits `3..6` wholly above, [`MARK_FOCUS`] in the focus. An element lies wholly below (above)
/// the grid along an axis when all its vertices do: the bitwise and of their marks.
const MARK: usize = 6;

/// Bit of a vertex's mark: in the focus.
const MARK_FOCUS: u8 = 1 << 6;

/// Occupancy grids of the near elements of each kind, on one frame, and for every vertex its
/// box's cell range on it and its mark, packed in one word.
struct FarGrids {
    near_vertices: Occupancy,
    near_triangles: Occupancy,
    near_edges: Occupancy,
    words: Vec<[u8; 8]>,
}

impl FarGrids {
    /// The grids of `near`. The vertices' cells (which need only the frame) are found while
    /// the grids are filled.
    fn new(vertices: &VertexBoxes<'_>, near: &ElementSets) -> Self {
        let bounds = [
            near.vertices.boxes(),
            near.triangles.boxes(),
            near.edges.boxes(),
        ]
        .iter()
        .flat_map(|boxes| boxes.iter())
        .fold(Aabb::EMPTY, |u, b| u.union(b));
        let grid = |boxes: &[Aabb]| Occupancy::over(bounds, boxes);
        let frame = Occupancy::over(bounds, &[]);
        let (((near_vertices, near_triangles), near_edges), words) = rayon::join(
            || {
                rayon::join(
                    || {
                        rayon::join(
                            || grid(near.vertices.boxes()),
                            || grid(near.triangles.boxes()),
                        )
                    },
                    || grid(near.edges.boxes()),
                )
            },
            || vertex_words(vertices, &frame),
        );
        Self {
            near_vertices,
            near_triangles,
            near_edges,
            words,
        }
    }

    /// Whether the element with vertices `ids` has no vertex in the focus and may meet a box
    /// of `grid` (one of this frame's). Its box's cell range is that of its vertices' boxes;
    /// their marks reject most elements before the range is taken.
    #[inline]
    fn far<const K: usize>(&self, grid: &Occupancy, ids: [u32; K]) -> bool {
        let words = ids.map(|v| self.words[v as usize]);
        let all = words.iter().fold(u8::MAX, |m, w| m & w[MARK]);
        let any = words.iter().fold(0, |m, w| m | w[MARK]);
        if all & !MARK_FOCUS != 0 || any & MARK_FOCUS != 0 {
            return false;
        }
        let mut word = words[0];
        for other in &words[1..] {
            for k in 0..8 {
                word[k] = word[k].min(other[k]);
            }
        }
        let lo = [word[LO], word[LO + 1], word[LO + 2]];
        let hi = [!word[HI], !word[HI + 1], !word[HI + 2]];
        grid.may_overlap_cells(lo, hi)
    }
}

/// For every vertex, its [`FarGrids`] word: its box's cells on the frame of `frame` and its
/// mark.
fn vertex_words(vertices: &VertexBoxes<'_>, frame: &Occupancy) -> Vec<[u8; 8]> {
    (0..vertices.flags.len() as u32)
        .into_par_iter()
        .map(|v| {
            let b = vertices.vertex(v);
            let (lo, hi) = (frame.cell_of(b.min), frame.cell_of(b.max));
            let flags = vertices.flags[v as usize];
            let mut mark = if flags & FOCUS != 0 { MARK_FOCUS } else { 0 };
            for k in 0..3 {
                mark |= (u8::from(hi[k] == 0) << k) | (u8::from(lo[k] == CELLS_ABOVE) << (3 + k));
            }
            let [l0, l1, l2] = lo;
            let [h0, h1, h2] = hi.map(|c| !c);
            [l0, l1, l2, h0, h1, h2, mark, 0]
        })
        .collect()
}

/// Ids per parallel task of [`flagged_ids`].
const SCAN_CHUNK: u32 = 8192;

/// The ids `i < count` with `flagged(i)`, in order: runs of [`SCAN_CHUNK`] ids scanned by
/// plain loops in parallel, then joined.
fn flagged_ids(count: u32, flagged: impl Fn(u32) -> bool + Sync) -> Vec<u32> {
    let runs: Vec<Vec<u32>> = (0..count.div_ceil(SCAN_CHUNK))
        .into_par_iter()
        .map(|run| {
            let ids = run * SCAN_CHUNK..(run * SCAN_CHUNK + SCAN_CHUNK).min(count);
            ids.filter(|&i| flagged(i)).collect()
        })
        .collect();
    runs.concat()
}

/// Bits needed for the ids `0..count`.
pub(crate) fn id_bits(count: usize) -> u32 {
    usize::BITS - count.saturating_sub(1).leading_zeros()
}

/// The overlapping item pairs of `a` against `b` that `key` keeps, as keys, one list per
/// parallel task.
fn overlapping_keys<const K: usize, const L: usize>(
    a: &Side<K>,
    b: &Side<L>,
    key: impl Fn(Item<'_, K>, Item<'_, L>) -> Option<u64> + Sync,
) -> Vec<Vec<u64>> {
    let keep = |out: &mut Vec<u64>, x, y| out.extend(key(x, y));
    a.tree.cross_overlaps(&b.tree, Vec::new, |out, i, j| {
        keep(out, a.item(i), b.item(j))
    })
}

/// The overlapping item pairs of `side` against itself, each unordered pair once, that `key`
/// keeps, as keys, one list per parallel task.
fn self_overlapping_keys<const K: usize>(
    side: &Side<K>,
    key: impl Fn(Item<'_, K>, Item<'_, K>) -> Option<u64> + Sync,
) -> Vec<Vec<u64>> {
    side.tree.self_overlaps(Vec::new, |out, i, j| {
        out.extend(key(side.item(i), side.item(j)))
    })
}

/// The vertex-face pairs: near vertices against near and far triangles, far vertices against
/// near triangles.
fn vertex_face_pairs(mesh: &SweptMesh<'_>, near: &ElementSets, far: &ElementSets) -> KeyList {
    let shift = id_bits(mesh.triangles.len());
    let key = |vertex: Item<'_, 1>, triangle: Item<'_, 3>| {
        let (v, t) = (vertex.id, triangle.id);
        vertex
            .pairs_with(&triangle)
            .then_some((u64::from(v) << shift) | u64::from(t))
    };
    let mut chunks = overlapping_keys(&near.vertices, &near.triangles, key);
    chunks.extend(overlapping_keys(&near.vertices, &far.triangles, key));
    chunks.extend(overlapping_keys(&far.vertices, &near.triangles, key));
    let bits = shift + id_bits(mesh.start.len());
    KeyList {
        keys: sort_chunks(&chunks, bits),
        shift,
    }
}

/// The edge-edge pairs: near edges against each other and against far edges.
fn edge_edge_pairs(mesh: &SweptMesh<'_>, near: &ElementSets, far: &ElementSets) -> KeyList {
    let shift = id_bits(mesh.edges.len());
    let key = |first: Item<'_, 2>, second: Item<'_, 2>| {
        let (a, b) = (first.id, second.id);
        let (lo, hi) = (a.min(b), a.max(b));
        first
            .pairs_with(&second)
            .then_some((u64::from(lo) << shift) | u64::from(hi))
    };
    let mut chunks = self_overlapping_keys(&near.edges, key);
    chunks.extend(overlapping_keys(&near.edges, &far.edges, key));
    KeyList {
        keys: sort_chunks(&chunks, 2 * shift),
        shift,
    }
}
