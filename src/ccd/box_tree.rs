//! A hierarchy for finding every overlapping pair among many boxes that move every frame.
//!
//! Items are sorted along a Morton curve of their box centres ([`crate::ccd::morton`]), and a complete
//! 4-ary tree is laid over runs of [`WIDTH`] consecutive items: building is one sort and one
//! bottom-up pass, with no split search, which matters when the boxes are new every frame.
//! A node stores the boxes of its four children one per SIMD lane, so one child is tested
//! against all four children of another node at once. Boxes are stored in single precision,
//! rounded outward, so boxes that overlap in double precision always overlap here (the
//! hierarchy may only report more pairs, never fewer).
//!
//! Pairs are found by descending pairs of nodes of one tree against itself
//! ([`BoxTree::self_overlaps`]) or another tree ([`BoxTree::cross_overlaps`]): the node pairs
//! near the roots are expanded first, then descended in parallel.

use glam::{BVec4A, Mat4, Vec3A, Vec4};
use rayon::prelude::*;

use crate::ccd::broad::Aabb;
use crate::ccd::morton::{MortonGrid, order_by_code};

/// Children per node, and items per leaf: one SIMD lane each.
pub const WIDTH: usize = 4;

/// Every lane of a node, as a mask of lanes.
const ALL_LANES: u32 = (1 << WIDTH) - 1;

/// Node pairs expanded from the roots before the descent goes parallel.
const PARALLEL_PAIRS: usize = 256;

/// Most frontier node pairs one parallel task descends. The frontier is in tree order, so
/// the costly pairs (where many boxes overlap, or a check's triangles meet) lie together;
/// rayon's plain halving would leave them in a run of a hundred pairs or more that one
/// thread works through alone while the other has finished. At MakeHuman's fists both
/// threads were busy 82% of the full static check's time without this bound, 97.5% with it.
const PAIRS_PER_TASK: usize = 16;

/// A single-precision box; `min > max` on an axis means empty. A [`BoxTree`] takes its
/// items' boxes in this form: each must hold its item's double-precision box (see
/// [`Box32::outward`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Box32 {
    /// Lower corner.
    pub min: Vec3A,
    /// Upper corner.
    pub max: Vec3A,
}

impl Box32 {
    /// The smallest single-precision box holding `b` (every bound rounded outward).
    #[inline]
    pub fn outward(b: &Aabb) -> Self {
        let (lo, hi) = (b.min, b.max);
        Self {
            min: Vec3A::new(round_down(lo.x), round_down(lo.y), round_down(lo.z)),
            max: Vec3A::new(round_up(hi.x), round_up(hi.y), round_up(hi.z)),
        }
    }

    /// The smallest box holding both.
    #[inline]
    pub fn union(&self, other: &Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }
}

/// The largest `f32` not above `x` (NaN stays NaN). Branch-free: `as` rounds to nearest, so
/// the result is at most one step too high, and stepping is adding ±1 to the bits (towards
/// −∞ is −1 for a positive number, +1 for a negative one; a +0 never needs the step, as only
/// `x ≥ 0` rounds to +0).
#[inline]
fn round_down(x: f64) -> f32 {
    let y = x as f32;
    let bits = y.to_bits();
    let step = u32::from(f64::from(y) > x);
    let toward_minus = (bits >> 31).wrapping_mul(2).wrapping_sub(1); // +1 or −1
    f32::from_bits(bits.wrapping_add(toward_minus.wrapping_mul(step)))
}

/// The smallest `f32` not below `x` (NaN stays NaN); see [`round_down`].
#[inline]
fn round_up(x: f64) -> f32 {
    let y = x as f32;
    let bits = y.to_bits();
    let step = u32::from(f64::from(y) < x);
    let toward_plus = 1u32.wrapping_sub((bits >> 31).wrapping_mul(2)); // +1 or −1
    f32::from_bits(bits.wrapping_add(toward_plus.wrapping_mul(step)))
}

/// The boxes of the [`WIDTH`] children of a node (or items of a leaf), one per SIMD lane:
/// `min[axis]` holds the lower bounds of all four along `axis`. Missing children are empty.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    min: [Vec4; 3],
    max: [Vec4; 3],
}

impl Node {
    /// No child.
    const EMPTY: Self = Self {
        min: [Vec4::INFINITY; 3],
        max: [Vec4::NEG_INFINITY; 3],
    };

    /// The node whose children are `boxes` (at most [`WIDTH`]).
    fn of_boxes(boxes: impl IntoIterator<Item = Box32>) -> Self {
        let mut node = Self::EMPTY;
        for (lane, b) in boxes.into_iter().enumerate() {
            node.set(lane, b);
        }
        node
    }

    /// The node whose [`WIDTH`] children are `boxes`, by one transposition of their corners
    /// (a refit's nodes are nearly all full: lane-by-lane stores cost several times more).
    #[inline]
    fn of_full(boxes: [Box32; WIDTH]) -> Self {
        let lanes = |corner: fn(&Box32) -> Vec3A| {
            let [a, b, c, d] = boxes.map(|b| corner(&b).extend(0.0));
            let rows = Mat4::from_cols(a, b, c, d).transpose();
            [rows.x_axis, rows.y_axis, rows.z_axis]
        };
        Self {
            min: lanes(|b| b.min),
            max: lanes(|b| b.max),
        }
    }

    /// The node whose children hold the children of `nodes` ([`WIDTH`] of them): child `i`
    /// is the [`Node::bounds`] of `nodes[i]`, by one transposition of each bound's lanes
    /// and three lane-wise minima or maxima.
    #[inline]
    fn of_children(nodes: &[Node]) -> Self {
        let [a, b, c, d] = nodes else {
            unreachable!("a full node has {WIDTH} children")
        };
        let across = |pick: fn(&Node) -> &[Vec4; 3], axis: usize, fold: fn(Vec4, Vec4) -> Vec4| {
            let [w, x, y, z] = [a, b, c, d].map(|n| pick(n)[axis]);
            let rows = Mat4::from_cols(w, x, y, z).transpose();
            fold(
                fold(rows.x_axis, rows.y_axis),
                fold(rows.z_axis, rows.w_axis),
            )
        };
        Self {
            min: std::array::from_fn(|axis| across(|n| &n.min, axis, Vec4::min)),
            max: std::array::from_fn(|axis| across(|n| &n.max, axis, Vec4::max)),
        }
    }

    /// Sets the box of child `lane`.
    #[inline]
    fn set(&mut self, lane: usize, b: Box32) {
        for axis in 0..3 {
            self.min[axis][lane] = b.min[axis];
            self.max[axis][lane] = b.max[axis];
        }
    }

    /// The box of child `lane`.
    #[inline]
    fn child(&self, lane: usize) -> Box32 {
        let [x, y, z] = &self.min;
        let [u, v, w] = &self.max;
        Box32 {
            min: Vec3A::new(x[lane], y[lane], z[lane]),
            max: Vec3A::new(u[lane], v[lane], w[lane]),
        }
    }

    /// The box holding every child.
    fn bounds(&self) -> Box32 {
        let [x, y, z] = &self.min;
        let [u, v, w] = &self.max;
        Box32 {
            min: Vec3A::new(x.min_element(), y.min_element(), z.min_element()),
            max: Vec3A::new(u.max_element(), v.max_element(), w.max_element()),
        }
    }

    /// Bit `k` set iff child `k` overlaps the closed box `b` (empty children never do).
    #[inline]
    fn overlapping(&self, b: &Box32) -> u32 {
        let mut mask = BVec4A::splat(true);
        for axis in 0..3 {
            mask &= self.min[axis].cmple(Vec4::splat(b.max[axis]));
            mask &= Vec4::splat(b.min[axis]).cmple(self.max[axis]);
        }
        mask.bitmask()
    }
}

/// Child pairs `(i, j)` with `j > i`, as bits `4i + j`: a leaf's item pairs, each once.
const ABOVE_DIAGONAL: u32 = 0b0000_1000_1100_1110;

/// Child pairs with `j ≥ i`: a node against itself also descends each child against itself.
const ON_OR_ABOVE_DIAGONAL: u32 = 0b1000_1100_1110_1111;

/// Per node of a [`BoxTree`], the children (bits) holding a marked item (see
/// [`BoxTree::marks`]).
#[derive(Clone, Debug, Default)]
pub struct Marks {
    /// By level, as the tree's levels.
    levels: Vec<Vec<u8>>,
    /// The node above the root: bit 0 iff some item is marked.
    above_root: u8,
}

impl Marks {
    /// The child pairs (bits `4i + j`) of nodes `a` and `b` of `level` with child `i` of `a`
    /// or child `j` of `b` marked.
    #[inline(always)]
    fn child_pairs(&self, level: u32, a: u32, b: u32) -> u32 {
        marked_child_pairs(self.node(level, a), self.node(level, b))
    }

    /// The marks of node `index` of `level` (above the root: of the node holding the root).
    #[inline(always)]
    fn node(&self, level: u32, index: u32) -> u8 {
        match self.levels.get(level as usize) {
            Some(nodes) => nodes[index as usize],
            None => self.above_root,
        }
    }
}

/// The child pairs (bits `4i + j`) with child `i` marked in `a` or child `j` marked in `b`.
#[inline(always)]
fn marked_child_pairs(a: u8, b: u8) -> u32 {
    // Bit i of `a` spread to the four bits 4i..4i + 4 (a table: `a` has four bits); bit j of
    // `b` to bits j, j + 4, ...
    MARKED_ROWS[usize::from(a) & ALL_LANES as usize] | (u32::from(b) * 0x1111)
}

/// For each set of marked children `a` of a first node (bits), the child pairs they take part
/// in: bit `i` of `a` spread to bits `4i..4i + 4`.
const MARKED_ROWS: [u32; 1 << WIDTH] = {
    let mut rows = [0; 1 << WIDTH];
    let mut a = 0;
    while a < rows.len() {
        let mut i = 0;
        while i < WIDTH {
            if a >> i & 1 != 0 {
                rows[a] |= ALL_LANES << (WIDTH * i);
            }
            i += 1;
        }
        a += 1;
    }
    rows
};

/// Two nodes on one level to descend together: `a` of the first tree, `b` of the second (or
/// the same).
#[derive(Clone, Copy, Debug)]
struct NodePair {
    level: u32,
    a: u32,
    b: u32,
}

/// A Morton-ordered hierarchy over a list of boxes (see the module documentation).
#[derive(Clone, Debug)]
pub struct BoxTree {
    /// Item ids (indices into the boxes it was built from) in leaf order.
    order: Vec<u32>,
    /// Nodes by level: `levels[0]` holds the item boxes ([`WIDTH`] a leaf), the last level
    /// the single root.
    levels: Vec<Vec<Node>>,
    /// A node whose only child is the root: every level above the root holds it, so that
    /// two trees of different heights can be descended level with each other.
    above_root: Node,
}

impl Default for BoxTree {
    /// The hierarchy over no item.
    fn default() -> Self {
        Self::with_order(Vec::new())
    }
}

impl BoxTree {
    /// Builds the hierarchy over `boxes` (item `i` is `boxes[i]`), rounded outward to single
    /// precision.
    pub fn build(boxes: &[Aabb]) -> Self {
        let bounds = boxes
            .par_iter()
            .copied()
            .reduce(|| Aabb::EMPTY, |a, b| a.union(&b));
        let boxes: Vec<Box32> = boxes.par_iter().map(Box32::outward).collect();
        Self::build_on(&MortonGrid::new(&bounds), &boxes)
    }

    /// Builds the hierarchy over `boxes` (item `i` is `boxes[i]`), sorted by the Morton code
    /// of their centres on `grid` (ties by id).
    pub fn build_on(grid: &MortonGrid, boxes: &[Box32]) -> Self {
        let order = order_by_code(boxes.par_iter().map(|b| grid.code((b.min + b.max) * 0.5)));
        let (levels, above_root) = fitted_levels(order.len(), |k| boxes[order[k] as usize]);
        Self {
            order,
            levels,
            above_root,
        }
    }

    /// The hierarchy over items in leaf order `order` (a permutation of the item ids) with
    /// every box set: `item_box(k)` is the box of the item at leaf position `k`. The tree
    /// [`BoxTree::with_order`] and [`BoxTree::refit`] make, each node written once instead
    /// of filled empty first (a tree made afresh each sweep: at MakeHuman's 320k elements
    /// about 8 MB less to write).
    pub fn fitted(order: Vec<u32>, item_box: impl Fn(usize) -> Box32 + Sync) -> Self {
        let (levels, above_root) = fitted_levels(order.len(), item_box);
        Self {
            order,
            levels,
            above_root,
        }
    }

    /// The hierarchy over items in leaf order `order` (a permutation of the item ids), with
    /// every box empty until [`BoxTree::refit`] sets them: the layout, made once, for items
    /// that move every frame.
    pub fn with_order(order: Vec<u32>) -> Self {
        Self {
            levels: empty_levels(order.len()),
            order,
            above_root: Node::EMPTY,
        }
    }

    /// Sets every box, bottom-up and in parallel, keeping the layout: `item_box(k)` is the
    /// box of the item at leaf position `k` (an index into [`BoxTree::order`]).
    pub fn refit(&mut self, item_box: impl Fn(usize) -> Box32 + Sync) {
        self.above_root = refit_levels(&mut self.levels, self.order.len(), item_box);
    }

    /// Sets the boxes of the items marked in `marks` (made by [`BoxTree::marks`] on this
    /// tree) and of the nodes above them, keeping every other box: when only the marked
    /// items' boxes changed since the last refit, the tree ends as [`BoxTree::refit`] would
    /// leave it, for work in proportion to the marked items.
    ///
    /// # Panics
    /// If `marks` was not made on a tree of this shape.
    pub fn refit_marked(&mut self, marks: &Marks, item_box: impl Fn(usize) -> Box32 + Sync) {
        let same_shape = marks.levels.len() == self.levels.len()
            && (marks.levels.iter().zip(&self.levels)).all(|(m, n)| m.len() == n.len());
        assert!(
            same_shape,
            "BoxTree::refit_marked: marks of a tree of this shape"
        );
        let lanes = |level: usize, node: usize| u32::from(marks.levels[level][node]);
        self.above_root = refit_lanes(&mut self.levels, lanes, item_box);
    }

    /// Number of items.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether the hierarchy holds no item.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// Item ids in leaf order: the positions the traversals report are indices into this.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// For every pair of positions `i < j` (indices into [`BoxTree::order`]) whose item boxes
    /// overlap, calls `visit(accumulator, i, j)`, in parallel; `new` makes an accumulator for
    /// each parallel task, and every accumulator is returned.
    pub fn self_overlaps<A: Send>(
        &self,
        new: impl Fn() -> A + Sync + Send,
        visit: impl Fn(&mut A, u32, u32) + Sync + Send,
    ) -> Vec<A> {
        self.overlaps(self, true, &|_, _, _| u32::MAX, new, visit)
    }

    /// The pairs of [`BoxTree::self_overlaps`] (with at least one item marked in `marks`, if
    /// given, as [`BoxTree::marked_self_overlaps`]) that `wanted` lets through:
    /// `wanted(level, a, b)`, for nodes `a ≤ b` of `level` (0: the leaves) whose boxes
    /// overlap, gives the child pairs that may be descended, as bits `4i + j` (child `i` of
    /// `a`, at index `4a + i` of the level below or, on the leaves, the item at position
    /// `4a + i`; child `j` of `b`). It is called only for node pairs with some overlapping
    /// child pair, so it may cost more than a box test: a table made once for a fixed layout
    /// (of the pairs never wanted) skips those pairs before any per-pair work.
    pub fn self_overlaps_except<A: Send>(
        &self,
        marks: Option<&Marks>,
        wanted: impl Fn(u32, u32, u32) -> u32 + Sync,
        new: impl Fn() -> A + Sync + Send,
        visit: impl Fn(&mut A, u32, u32) + Sync + Send,
    ) -> Vec<A> {
        let allowed = |level: u32, a: u32, b: u32| {
            let marked = marks.map_or(u32::MAX, |marks| marks.child_pairs(level, a, b));
            if marked != 0 {
                marked & wanted(level, a, b)
            } else {
                0
            }
        };
        self.overlaps(self, true, &allowed, new, visit)
    }

    /// The pairs of [`BoxTree::self_overlaps`] with at least one item marked in `marks` (made
    /// by [`BoxTree::marks`] on this tree); subtrees without a marked item are only descended
    /// against marked ones.
    pub fn marked_self_overlaps<A: Send>(
        &self,
        marks: &Marks,
        new: impl Fn() -> A + Sync + Send,
        visit: impl Fn(&mut A, u32, u32) + Sync + Send,
    ) -> Vec<A> {
        let allowed = |level: u32, a: u32, b: u32| marks.child_pairs(level, a, b);
        self.overlaps(self, true, &allowed, new, visit)
    }

    /// Per node, which of its children hold an item with `marked(k)` (`k`: leaf position),
    /// for [`BoxTree::marked_self_overlaps`].
    pub fn marks(&self, marked: impl Fn(usize) -> bool + Sync) -> Marks {
        let count = self.order.len();
        let leaves = (0..self.levels.first().map_or(0, Vec::len))
            .into_par_iter()
            .with_min_len(256)
            .map(|i| {
                let items = i * WIDTH..(i * WIDTH + WIDTH).min(count);
                items.fold(0u8, |m, k| m | u8::from(marked(k)) << (k - i * WIDTH))
            })
            .collect();
        self.marks_above(leaves)
    }

    /// The marks of [`BoxTree::marks`] with the items at leaf positions `positions` marked
    /// (repeats allowed): work in proportion to their number rather than to the tree's.
    ///
    /// # Panics
    /// If a position is not one of this tree's.
    pub fn marks_at(&self, positions: impl IntoIterator<Item = usize>) -> Marks {
        let mut leaves = vec![0u8; self.levels.first().map_or(0, Vec::len)];
        for k in positions {
            assert!(k < self.order.len(), "BoxTree::marks_at: a leaf position");
            leaves[k / WIDTH] |= 1 << (k % WIDTH);
        }
        self.marks_above(leaves)
    }

    /// The marks of every level from those of the leaves.
    fn marks_above(&self, leaves: Vec<u8>) -> Marks {
        let mut levels: Vec<Vec<u8>> = Vec::with_capacity(self.levels.len());
        if !leaves.is_empty() {
            levels.push(leaves);
        }
        while levels.len() < self.levels.len() {
            let below = &levels[levels.len() - 1];
            let level = below
                .chunks(WIDTH)
                .map(|nodes| {
                    let any = nodes.iter().enumerate();
                    any.fold(0u8, |m, (c, &n)| m | u8::from(n != 0) << c)
                })
                .collect();
            levels.push(level);
        }
        let above_root = levels.last().map_or(0, |root| u8::from(root[0] != 0));
        Marks { levels, above_root }
    }

    /// The pairs of [`BoxTree::cross_overlaps`] whose item of this tree is marked in `marks`
    /// or whose item of `other` is marked in `other_marks` (each made by [`BoxTree::marks`]
    /// on its tree); subtrees without a marked item are only descended against marked ones.
    pub fn marked_cross_overlaps<A: Send>(
        &self,
        other: &Self,
        (marks, other_marks): (&Marks, &Marks),
        new: impl Fn() -> A + Sync + Send,
        visit: impl Fn(&mut A, u32, u32) + Sync + Send,
    ) -> Vec<A> {
        let allowed = |level: u32, a: u32, b: u32| {
            marked_child_pairs(marks.node(level, a), other_marks.node(level, b))
        };
        self.overlaps(other, false, &allowed, new, visit)
    }

    /// For every position `i` of this tree and `j` of `other` whose item boxes overlap, calls
    /// `visit(accumulator, i, j)`, in parallel (accumulators as in [`BoxTree::self_overlaps`]).
    pub fn cross_overlaps<A: Send>(
        &self,
        other: &Self,
        new: impl Fn() -> A + Sync + Send,
        visit: impl Fn(&mut A, u32, u32) + Sync + Send,
    ) -> Vec<A> {
        self.overlaps(other, false, &|_, _, _| u32::MAX, new, visit)
    }

    /// The traversal behind the public ones (`same`: `other` is this tree, report `i < j`;
    /// `allowed(level, a, b)`: the child pairs of nodes `a`, `b` of `level` that may be
    /// descended, as bits `4i + j`).
    fn overlaps<A: Send>(
        &self,
        other: &Self,
        same: bool,
        allowed: &(impl Fn(u32, u32, u32) -> u32 + Sync),
        new: impl Fn() -> A + Sync + Send,
        visit: impl Fn(&mut A, u32, u32) + Sync + Send,
    ) -> Vec<A> {
        if self.is_empty() || other.is_empty() {
            return Vec::new();
        }
        let walk = Walk {
            a: self,
            b: other,
            same,
            allowed,
        };
        // One level above the higher root: its single child pair is the two roots.
        let level = self.levels.len().max(other.levels.len()) as u32;
        walk.frontier(NodePair { level, a: 0, b: 0 })
            .into_par_iter()
            .with_max_len(PAIRS_PER_TASK)
            .fold(new, |mut acc, pair| {
                walk.descend(pair, &mut |i, j| visit(&mut acc, i, j));
                acc
            })
            .collect()
    }

    /// Node `index` of `level` (above the root: the node holding the root).
    #[inline]
    fn node(&self, level: u32, index: u32) -> &Node {
        match self.levels.get(level as usize) {
            Some(nodes) => &nodes[index as usize],
            None => &self.above_root,
        }
    }
}

/// The levels over `count` items, every box empty: [`WIDTH`] items a leaf, [`WIDTH`] nodes a
/// parent, up to a single root (none without items).
fn empty_levels(count: usize) -> Vec<Vec<Node>> {
    let mut levels = Vec::new();
    let mut nodes = count;
    while nodes > 0 {
        nodes = nodes.div_ceil(WIDTH);
        levels.push(vec![Node::EMPTY; nodes]);
        if nodes == 1 {
            break;
        }
    }
    levels
}

/// The levels of a tree over `count` items in leaf order, every node made once, in parallel,
/// from `item_box(k)` (the item at leaf position `k`) or the level below; and the node above
/// the root. The nodes of [`empty_levels`] refitted by [`refit_levels`], bit for bit.
fn fitted_levels(count: usize, item_box: impl Fn(usize) -> Box32 + Sync) -> (Vec<Vec<Node>>, Node) {
    if count == 0 {
        return (Vec::new(), Node::EMPTY);
    }
    let leaf = |i: usize| {
        let items = i * WIDTH..(i * WIDTH + WIDTH).min(count);
        if items.len() == WIDTH {
            Node::of_full(std::array::from_fn(|lane| item_box(i * WIDTH + lane)))
        } else {
            Node::of_boxes(items.map(&item_box))
        }
    };
    let leaves = (0..count.div_ceil(WIDTH)).into_par_iter().with_min_len(256);
    let mut levels: Vec<Vec<Node>> = vec![leaves.map(leaf).collect()];
    while levels[levels.len() - 1].len() > 1 {
        let below = &levels[levels.len() - 1];
        let parent = |i: usize| match &below[i * WIDTH..(i * WIDTH + WIDTH).min(below.len())] {
            full @ [_, _, _, _] => Node::of_children(full),
            part => Node::of_boxes(part.iter().map(Node::bounds)),
        };
        let parents = (0..below.len().div_ceil(WIDTH))
            .into_par_iter()
            .with_min_len(64);
        let level = parents.map(parent).collect();
        levels.push(level);
    }
    let root = Node::of_boxes([levels[levels.len() - 1][0].bounds()]);
    (levels, root)
}

/// Sets the boxes of `levels` (a layout of [`BoxTree::with_order`] over `count` items) from
/// `item_box(k)` for leaf position `k`, bottom-up and in parallel; returns the node above the
/// root (empty when there are no items).
fn refit_levels(
    levels: &mut [Vec<Node>],
    count: usize,
    item_box: impl Fn(usize) -> Box32 + Sync,
) -> Node {
    // Every child a node has: all WIDTH lanes but in the last node of a level.
    let sizes: Vec<usize> = std::iter::once(count)
        .chain(levels.iter().map(Vec::len))
        .collect();
    let present = |level: usize, node: usize| {
        let children = (sizes[level] - node * WIDTH).min(WIDTH);
        (1u32 << children) - 1
    };
    refit_lanes(levels, present, item_box)
}

/// Sets, bottom-up and in parallel, the boxes of the children `lanes(level, node)` (bits) of
/// every node of `levels`, keeping the others: on the leaves from `item_box(k)` for leaf
/// position `k`, above them from the boxes of the nodes below. Returns the node above the
/// root (empty when there are no items).
fn refit_lanes(
    levels: &mut [Vec<Node>],
    lanes: impl Fn(usize, usize) -> u32 + Sync,
    item_box: impl Fn(usize) -> Box32 + Sync,
) -> Node {
    let Some(leaves) = levels.first_mut() else {
        return Node::EMPTY;
    };
    let full_leaf =
        |i: usize| Node::of_full(std::array::from_fn(|lane| item_box(i * WIDTH + lane)));
    refit_level(leaves, 256, |i| lanes(0, i), (&item_box, &full_leaf));
    for level in 1..levels.len() {
        let (below, above) = levels.split_at_mut(level);
        let below = &below[level - 1];
        let child_box = |k: usize| below[k].bounds();
        let full_parent = |i: usize| Node::of_children(&below[i * WIDTH..i * WIDTH + WIDTH]);
        refit_level(
            &mut above[0],
            64,
            |i| lanes(level, i),
            (&child_box, &full_parent),
        );
    }
    Node::of_boxes([levels[levels.len() - 1][0].bounds()])
}

/// Sets child `lane` of node `i` of `nodes` to `child_box(WIDTH * i + lane)` for the lanes of
/// `lanes(i)`, in parallel tasks of at least `min_len` nodes; a node whose every lane is set
/// becomes `full_node(i)`, the same boxes made at once.
fn refit_level(
    nodes: &mut [Node],
    min_len: usize,
    lanes: impl Fn(usize) -> u32 + Sync,
    (child_box, full_node): (
        &(impl Fn(usize) -> Box32 + Sync),
        &(impl Fn(usize) -> Node + Sync),
    ),
) {
    nodes
        .par_iter_mut()
        .with_min_len(min_len)
        .enumerate()
        .for_each(|(i, node)| {
            let mut mask = lanes(i);
            if mask == ALL_LANES {
                *node = full_node(i);
                return;
            }
            while mask != 0 {
                let lane = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                node.set(lane, child_box(i * WIDTH + lane));
            }
        });
}

/// One traversal: tree `a` against tree `b` (the same tree when `same`).
struct Walk<'t, F> {
    a: &'t BoxTree,
    b: &'t BoxTree,
    same: bool,
    /// The child pairs that may be descended (see [`BoxTree::overlaps`]).
    allowed: &'t F,
}

impl<F: Fn(u32, u32, u32) -> u32> Walk<'_, F> {
    /// Tests the children of `pair.a` against those of `pair.b`. On the leaf level calls
    /// `items(i, j)` for the overlapping item pairs; above it calls `child` with the
    /// overlapping child pairs. A node against itself (only in a self traversal) yields each
    /// unordered pair of its children once, and each child against itself above the leaves.
    #[inline(always)]
    fn expand(
        &self,
        pair: NodePair,
        items: &mut impl FnMut(u32, u32),
        child: &mut impl FnMut(NodePair),
    ) {
        let (na, nb) = (
            self.a.node(pair.level, pair.a),
            self.b.node(pair.level, pair.b),
        );
        let mut mask = (0..WIDTH).fold(0, |m, i| m | nb.overlapping(&na.child(i)) << (WIDTH * i));
        if mask == 0 {
            return;
        }
        mask &= (self.allowed)(pair.level, pair.a, pair.b);
        if self.same && pair.a == pair.b {
            mask &= if pair.level == 0 {
                ABOVE_DIAGONAL
            } else {
                ON_OR_ABOVE_DIAGONAL
            };
        }
        let (first_a, first_b) = (pair.a * WIDTH as u32, pair.b * WIDTH as u32);
        // One loop over the overlapping child pairs (bit 4i + j: child i of a, j of b).
        while mask != 0 {
            let bit = mask.trailing_zeros();
            mask &= mask - 1;
            let (ca, cb) = (first_a + bit / WIDTH as u32, first_b + bit % WIDTH as u32);
            if pair.level == 0 {
                items(ca, cb);
            } else {
                child(NodePair {
                    level: pair.level - 1,
                    a: ca,
                    b: cb,
                });
            }
        }
    }

    /// The node pairs reached by expanding from `root` breadth-first (level by level) until
    /// there are enough to share out, or the next step would reach the items.
    fn frontier(&self, root: NodePair) -> Vec<NodePair> {
        let mut pairs = vec![root];
        while pairs.len() < PARALLEL_PAIRS && pairs[0].level > 0 {
            let mut next = Vec::with_capacity(pairs.len() * WIDTH);
            for pair in pairs {
                self.expand(pair, &mut |_, _| {}, &mut |c| next.push(c));
            }
            if next.is_empty() {
                return next;
            }
            pairs = next;
        }
        pairs
    }

    /// Descends `pair` to the items, calling `visit(i, j)` for every overlapping item pair.
    /// The leaf pairs under a level-1 pair are gathered and expanded in one loop rather than
    /// by recursion: they are most of the pairs, and `visit` is then inlined in one place.
    fn descend(&self, pair: NodePair, visit: &mut impl FnMut(u32, u32)) {
        if pair.level > 1 {
            self.expand(pair, &mut |_, _| {}, &mut |c| self.descend(c, visit));
            return;
        }
        let mut leaf_pairs = [pair; WIDTH * WIDTH];
        let mut count = 1;
        if pair.level == 1 {
            count = 0;
            self.expand(pair, &mut |_, _| {}, &mut |c| {
                leaf_pairs[count] = c;
                count += 1;
            });
        }
        for &leaf_pair in &leaf_pairs[..count] {
            self.expand(leaf_pair, visit, &mut |_| {});
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Lcg;
    use glam::DVec3;

    fn cube(at: DVec3, size: f64) -> Aabb {
        Aabb {
            min: at,
            max: at + DVec3::splat(size),
        }
    }

    /// Random-ish boxes from a small generator.
    fn boxes(n: usize, seed: u64) -> Vec<Aabb> {
        let mut rng = Lcg(seed);
        let mut unit = || rng.unit();
        (0..n)
            .map(|_| {
                let at = DVec3::new(unit(), unit(), unit()) * 10.0;
                cube(at, unit() * 0.5)
            })
            .collect()
    }

    fn brute(a: &[Aabb], b: &[Aabb], same: bool) -> Vec<[u32; 2]> {
        let mut out = Vec::new();
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                if (!same || i < j) && x.overlaps(y) {
                    out.push([i as u32, j as u32]);
                }
            }
        }
        out
    }

    fn pairs_of(found: Vec<Vec<[u32; 2]>>, a: &BoxTree, b: &BoxTree, same: bool) -> Vec<[u32; 2]> {
        let mut out: Vec<[u32; 2]> = found
            .concat()
            .into_iter()
            .map(|[i, j]| {
                let (x, y) = (a.order[i as usize], b.order[j as usize]);
                if same { [x.min(y), x.max(y)] } else { [x, y] }
            })
            .collect();
        out.sort_unstable();
        out
    }

    #[test]
    fn a_fitted_tree_is_the_empty_layout_refitted_bit_for_bit() {
        for (n, seed) in [
            (0, 1),
            (1, 2),
            (3, 3),
            (4, 4),
            (5, 5),
            (17, 6),
            (64, 7),
            (65, 8),
            (1001, 9),
        ] {
            let boxes: Vec<Box32> = boxes(n, seed).iter().map(Box32::outward).collect();
            let order: Vec<u32> = (0..n as u32).rev().collect();
            let item_box = |k: usize| boxes[order[k] as usize];
            let fitted = BoxTree::fitted(order.clone(), item_box);
            let mut refitted = BoxTree::with_order(order.clone());
            refitted.refit(item_box);
            assert_eq!(fitted.levels, refitted.levels, "{n} items");
            assert_eq!(fitted.above_root, refitted.above_root, "{n} items");
            assert_eq!(fitted.order, order);
        }
    }

    #[test]
    fn self_and_cross_overlaps_equal_brute_force() {
        for n in [0, 1, 3, 4, 5, 9, 100, 2000] {
            let a = boxes(n, n as u64);
            let b = boxes(n / 2 + 1, 7 + n as u64);
            let (ta, tb) = (BoxTree::build(&a), BoxTree::build(&b));
            let found = ta.self_overlaps(Vec::new, |out, i, j| out.push([i, j]));
            assert_eq!(
                pairs_of(found, &ta, &ta, true),
                brute(&a, &a, true),
                "self, n = {n}"
            );
            let found = ta.cross_overlaps(&tb, Vec::new, |out, i, j| out.push([i, j]));
            assert_eq!(
                pairs_of(found, &ta, &tb, false),
                brute(&a, &b, false),
                "cross, n = {n}"
            );
        }
    }

    #[test]
    fn refitted_and_marked_overlaps_equal_brute_force() {
        for n in [0, 1, 3, 4, 5, 17, 100, 2000] {
            // Laid out for one set of boxes, refitted to another of the same count.
            let (first, second) = (boxes(n, 1 + n as u64), boxes(n, 99 + n as u64));
            let mut tree = BoxTree::build(&first);
            let order = tree.order().to_vec();
            let fitted: Vec<Box32> = second.iter().map(Box32::outward).collect();
            tree.refit(|k| fitted[order[k] as usize]);
            let found = tree.self_overlaps(Vec::new, |out, i, j| out.push([i, j]));
            let expected = brute(&second, &second, true);
            assert_eq!(pairs_of(found, &tree, &tree, true), expected, "n = {n}");
            let marked = |id: u32| id % 7 == 3;
            let marks = tree.marks(|k| marked(order[k]));
            let found = tree.marked_self_overlaps(&marks, Vec::new, |out, i, j| out.push([i, j]));
            let expected: Vec<[u32; 2]> = expected
                .into_iter()
                .filter(|&[i, j]| marked(i) || marked(j))
                .collect();
            assert_eq!(
                pairs_of(found, &tree, &tree, true),
                expected,
                "marked, n = {n}"
            );
        }
    }

    #[test]
    fn marked_cross_overlaps_equal_brute_force() {
        // Trees of different heights, marks on either side or both.
        for (n, m) in [(0, 5), (1, 1), (5, 100), (100, 7), (2000, 300), (300, 2000)] {
            let (a, b) = (boxes(n, 5 + n as u64), boxes(m, 50 + m as u64));
            let (ta, tb) = (BoxTree::build(&a), BoxTree::build(&b));
            for (ma, mb) in [(3, 1000), (1000, 5), (7, 11)] {
                let marked_a = |id: u32| id % ma == 1;
                let marked_b = |id: u32| id % mb == 2;
                let marks_a = ta.marks(|k| marked_a(ta.order[k]));
                let marks_b = tb.marks(|k| marked_b(tb.order[k]));
                let found = ta.marked_cross_overlaps(&tb, (&marks_a, &marks_b), Vec::new, {
                    |out: &mut Vec<[u32; 2]>, i, j| out.push([i, j])
                });
                let expected: Vec<[u32; 2]> = brute(&a, &b, false)
                    .into_iter()
                    .filter(|&[i, j]| marked_a(i) || marked_b(j))
                    .collect();
                assert!(n * m < 10_000 || !expected.is_empty(), "{n} x {m}: none");
                assert_eq!(
                    pairs_of(found, &ta, &tb, false),
                    expected,
                    "{n} x {m}, {ma} {mb}"
                );
            }
        }
    }

    /// Every bound of every node of `tree`, as bits (so that -0 and 0 differ).
    fn node_bits(tree: &BoxTree) -> Vec<u32> {
        let nodes = tree.levels.iter().flatten().chain([&tree.above_root]);
        nodes
            .flat_map(|n| n.min.iter().chain(&n.max).flat_map(|v| v.to_array()))
            .map(f32::to_bits)
            .collect()
    }

    #[test]
    fn marked_refit_equals_full_refit() {
        for n in [0, 1, 3, 4, 5, 17, 100, 2000] {
            let (first, second) = (boxes(n, 3 + n as u64), boxes(n, 77 + n as u64));
            let tree = BoxTree::build(&first);
            let order = tree.order().to_vec();
            for modulus in [1, 2, 7, 50, 5000] {
                // Items whose id is a multiple of `modulus` move to their second box.
                let moves = |id: u32| (id as usize).is_multiple_of(modulus);
                let fitted: Vec<Box32> = (0..n)
                    .map(|i| if moves(i as u32) { second[i] } else { first[i] })
                    .map(|b| Box32::outward(&b))
                    .collect();
                let item_box = |k: usize| fitted[order[k] as usize];
                let mut full = tree.clone();
                full.refit(item_box);
                let moved: Vec<usize> = (0..n).filter(|&k| moves(order[k])).collect();
                let marks = tree.marks_at(moved.iter().copied().chain(moved.first().copied()));
                let by_flag = tree.marks(|k| moves(order[k]));
                assert_eq!(marks.levels, by_flag.levels, "n = {n}, modulus {modulus}");
                assert_eq!(marks.above_root, by_flag.above_root);
                let mut marked = tree.clone();
                marked.refit_marked(&marks, item_box);
                assert_eq!(node_bits(&marked), node_bits(&full), "n = {n}, {modulus}");
                // And back: only the same items move again.
                let back = |k: usize| Box32::outward(&first[order[k] as usize]);
                marked.refit_marked(&marks, back);
                assert_eq!(
                    node_bits(&marked),
                    node_bits(&tree),
                    "n = {n}, {modulus} back"
                );
            }
        }
    }

    #[test]
    #[should_panic(expected = "marks of a tree of this shape")]
    fn marked_refit_refuses_marks_of_another_shape() {
        let mut tree = BoxTree::build(&boxes(100, 1));
        let other = BoxTree::build(&boxes(20, 2));
        let marks = other.marks_at([3]);
        tree.refit_marked(&marks, |_| Box32::outward(&Aabb::EMPTY));
    }

    #[test]
    fn touching_boxes_overlap_after_rounding() {
        // 0.1 is not a float: boxes meeting at x = 0.1 must still meet after rounding.
        let left = Aabb {
            min: DVec3::ZERO,
            max: DVec3::new(0.1, 1.0, 1.0),
        };
        let right = Aabb {
            min: DVec3::new(0.1, 0.0, 0.0),
            max: DVec3::ONE,
        };
        let tree = BoxTree::build(&[left, right]);
        let found = tree.self_overlaps(|| 0, |n, _, _| *n += 1);
        assert_eq!(found.iter().sum::<i32>(), 1);
        assert!(round_down(0.1) < round_up(0.1));
        // Against the library's steps, over signs, magnitudes, zeros and infinities.
        let mut values = vec![0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY, 1e-320, -1e-320];
        values.extend(
            (-1100..1100)
                .step_by(7)
                .map(|e| 1.3f64.powi(e) * if e % 2 == 0 { 1.0 } else { -1.0 }),
        );
        values.extend([
            f64::from(f32::MAX) * 1.5,
            -f64::from(f32::MAX) * 1.5,
            0.1,
            -0.1,
        ]);
        for x in values {
            let y = x as f32;
            let down = if f64::from(y) > x { y.next_down() } else { y };
            let up = if f64::from(y) < x { y.next_up() } else { y };
            assert_eq!(round_down(x).to_bits(), down.to_bits(), "{x}");
            assert_eq!(round_up(x).to_bits(), up.to_bits(), "{x}");
        }
        assert_eq!(round_down(0.5), 0.5);
        assert_eq!(round_up(1e300), f32::INFINITY);
    }

    #[test]
    fn full_nodes_equal_nodes_set_lane_by_lane() {
        let boxes: Vec<Box32> = boxes(8, 5).iter().map(Box32::outward).collect();
        for four in boxes.chunks(WIDTH) {
            let four: [Box32; WIDTH] = four.try_into().expect("four boxes");
            let (full, by_lanes) = (Node::of_full(four), Node::of_boxes(four));
            for (lane, b) in four.iter().enumerate() {
                assert_eq!(full.child(lane), *b);
                assert_eq!(full.child(lane), by_lanes.child(lane));
            }
        }
    }

    #[test]
    fn parents_made_at_once_hold_their_childrens_bounds() {
        let boxes: Vec<Box32> = boxes(14, 9).iter().map(Box32::outward).collect();
        // Four children, the last two only partly filled (empty lanes hold no box).
        let children: Vec<Node> = [&boxes[..4], &boxes[4..8], &boxes[8..11], &boxes[11..]]
            .map(|some| Node::of_boxes(some.iter().copied()))
            .to_vec();
        let parent = Node::of_children(&children);
        for (lane, child) in children.iter().enumerate() {
            assert_eq!(parent.child(lane), child.bounds());
        }
    }

    #[test]
    fn marked_child_pairs_are_the_rows_and_columns_of_marked_children() {
        for a in 0..1u8 << WIDTH {
            for b in 0..1u8 << WIDTH {
                let pairs = marked_child_pairs(a, b);
                for (i, j) in (0..WIDTH).flat_map(|i| (0..WIDTH).map(move |j| (i, j))) {
                    let expected = a >> i & 1 != 0 || b >> j & 1 != 0;
                    assert_eq!(pairs >> (WIDTH * i + j) & 1 != 0, expected, "{a:b} {b:b}");
                }
            }
        }
    }
}
