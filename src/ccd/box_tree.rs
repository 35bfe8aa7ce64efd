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

use glam::{BVec4A, Vec3A, Vec4};
use rayon::prelude::*;

use crate::ccd::broad::Aabb;
use crate::ccd::morton::{MortonGrid, order_by_code};

/// Children per node, and items per leaf: one SIMD lane each.
pub const WIDTH: usize = 4;

/// Node pairs expanded from the roots before the descent goes parallel.
const PARALLEL_PAIRS: usize = 256;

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
#[derive(Clone, Copy, Debug)]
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
            for axis in 0..3 {
                node.min[axis][lane] = b.min[axis];
                node.max[axis][lane] = b.max[axis];
            }
        }
        node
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
        if order.is_empty() {
            return Self {
                order,
                levels: Vec::new(),
                above_root: Node::EMPTY,
            };
        }
        let leaves = order
            .par_chunks(WIDTH)
            .map(|ids| Node::of_boxes(ids.iter().map(|&i| boxes[i as usize])))
            .collect();
        let mut levels: Vec<Vec<Node>> = vec![leaves];
        while levels[levels.len() - 1].len() > 1 {
            let below = &levels[levels.len() - 1];
            let level = below
                .par_chunks(WIDTH)
                .map(|nodes| Node::of_boxes(nodes.iter().map(Node::bounds)))
                .collect();
            levels.push(level);
        }
        let above_root = Node::of_boxes([levels[levels.len() - 1][0].bounds()]);
        Self {
            order,
            levels,
            above_root,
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
        self.overlaps(self, true, new, visit)
    }

    /// For every position `i` of this tree and `j` of `other` whose item boxes overlap, calls
    /// `visit(accumulator, i, j)`, in parallel (accumulators as in [`BoxTree::self_overlaps`]).
    pub fn cross_overlaps<A: Send>(
        &self,
        other: &Self,
        new: impl Fn() -> A + Sync + Send,
        visit: impl Fn(&mut A, u32, u32) + Sync + Send,
    ) -> Vec<A> {
        self.overlaps(other, false, new, visit)
    }

    /// The traversal behind both public ones (`same`: `other` is this tree, report `i < j`).
    fn overlaps<A: Send>(
        &self,
        other: &Self,
        same: bool,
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
        };
        // One level above the higher root: its single child pair is the two roots.
        let level = self.levels.len().max(other.levels.len()) as u32;
        walk.frontier(NodePair { level, a: 0, b: 0 })
            .into_par_iter()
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

/// One traversal: tree `a` against tree `b` (the same tree when `same`).
struct Walk<'t> {
    a: &'t BoxTree,
    b: &'t BoxTree,
    same: bool,
}

impl Walk<'_> {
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
    use glam::DVec3;

    fn cube(at: DVec3, size: f64) -> Aabb {
        Aabb {
            min: at,
            max: at + DVec3::splat(size),
        }
    }

    /// Random-ish boxes from a small generator.
    fn boxes(n: usize, seed: u64) -> Vec<Aabb> {
        let mut s = seed;
        let mut unit = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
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
}
