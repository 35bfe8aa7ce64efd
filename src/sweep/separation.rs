//! Cheap proofs that a candidate pair cannot come into contact (or not before some time),
//! used to skip or postpone its narrow phase.
//!
//! The distance bounds follow from points of an element being convex combinations of its
//! corners:
//! - [`provably_apart`]: moving every corner of an element by at most `r` moves every point
//!   of it by at most `r`, so the distance of two elements changes by at most the sum of the
//!   largest corner displacements. This holds for any motion whose corners stay within those
//!   distances of their starts (every later, partly frozen, motion of the sweep).
//! - [`contact_free_time`]: under one linear motion, the gap vector between a point of one
//!   element and a point of the other moves with a convex combination of the corners'
//!   *relative* displacements, so the distance shrinks at most by the largest relative
//!   displacement, and at most at that rate over time. A region moving nearly rigidly stays
//!   apart by this bound; it holds only for that motion, so a pair must be tested again when
//!   one of its vertices freezes. A separating axis ([`axis_separated`]) is tried as well.

use glam::DVec3;

use crate::sweep::CollisionKind;

/// Euclidean distance from `p` to the closed triangle `(a, b, c)`.
pub fn point_triangle_distance(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    (p - closest_on_triangle(p, a, b, c)).length()
}

/// The point of the closed triangle `(a, b, c)` closest to `p` (by its Voronoi regions).
pub fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return closest_on_segment(p, a, b);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return closest_on_segment(p, a, c);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return closest_on_segment(p, b, c);
    }
    let normal = ab.cross(ac);
    let area2 = normal.length_squared();
    if area2 == 0.0 {
        return [(a, b), (a, c), (b, c)]
            .map(|(x, y)| closest_on_segment(p, x, y))
            .into_iter()
            .min_by(|x, y| {
                (p - *x)
                    .length_squared()
                    .total_cmp(&(p - *y).length_squared())
            })
            .unwrap_or(a);
    }
    p - normal * (ap.dot(normal) / area2)
}

/// Euclidean distance from `p` to the closed segment `(a, b)`.
pub fn point_segment_distance(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    (closest_on_segment(p, a, b) - p).length()
}

/// The point of the closed segment `(a, b)` closest to `p`.
pub fn closest_on_segment(p: DVec3, a: DVec3, b: DVec3) -> DVec3 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + ab * t
}

/// Euclidean distance between the closed segments `(p0, p1)` and `(q0, q1)`.
pub fn segment_segment_distance(p0: DVec3, p1: DVec3, q0: DVec3, q1: DVec3) -> f64 {
    let (a, b) = closest_between_segments(p0, p1, q0, q1);
    (a - b).length()
}

/// The closest points of the closed segments `(p0, p1)` and `(q0, q1)`.
pub fn closest_between_segments(p0: DVec3, p1: DVec3, q0: DVec3, q1: DVec3) -> (DVec3, DVec3) {
    let (u, v, w) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, b, c) = (u.dot(u), u.dot(v), v.dot(v));
    let (d, e) = (u.dot(w), v.dot(w));
    let denom = a * c - b * b;
    let crossing = denom > 1e-12 * a * c;
    if !crossing {
        return closest_between_near_parallel(p0, p1, q0, q1);
    }
    // Closest points of the two lines, clamped to the first segment, then the second, then
    // the first again: exact for segments that are not (nearly) parallel.
    let s = ((b * e - c * d) / denom).clamp(0.0, 1.0);
    let t = ((b * s + e) / c).clamp(0.0, 1.0);
    let s = ((b * t - d) / a).clamp(0.0, 1.0);
    (p0 + u * s, q0 + v * t)
}

/// [`closest_between_segments`] for (nearly) parallel or degenerate segments: an endpoint
/// against the other segment is the answer; the best of all candidates is the closest.
fn closest_between_near_parallel(p0: DVec3, p1: DVec3, q0: DVec3, q1: DVec3) -> (DVec3, DVec3) {
    [
        (p0, closest_on_segment(p0, q0, q1)),
        (p1, closest_on_segment(p1, q0, q1)),
        (closest_on_segment(q0, p0, p1), q0),
        (closest_on_segment(q1, p0, p1), q1),
    ]
    .into_iter()
    .min_by(|x, y| {
        (x.0 - x.1)
            .length_squared()
            .total_cmp(&(y.0 - y.1).length_squared())
    })
    .unwrap_or((p0, q0))
}

/// The closest points of the two elements of a pair (`kind`, four corner positions): the
/// first element's, then the second's.
pub fn closest_points(kind: CollisionKind, x: &[DVec3; 4]) -> (DVec3, DVec3) {
    match kind {
        CollisionKind::VertexFace => (x[0], closest_on_triangle(x[0], x[1], x[2], x[3])),
        CollisionKind::EdgeEdge => closest_between_segments(x[0], x[1], x[2], x[3]),
    }
}

/// Distance between the two elements of a pair (`kind`, four corner positions).
pub fn element_distance(kind: CollisionKind, x: &[DVec3; 4]) -> f64 {
    let (p, q) = closest_points(kind, x);
    (p - q).length()
}

/// Whether a pair at `distance` whose corners travel at most `travel[k]` provably never
/// comes within `contact` (Euclidean) of touching; `slack` absorbs rounding of the distance.
pub fn provably_apart(
    kind: CollisionKind,
    distance: f64,
    travel: &[f64; 4],
    contact: f64,
    slack: f64,
) -> bool {
    let reach = match kind {
        CollisionKind::VertexFace => travel[0] + travel[1].max(travel[2]).max(travel[3]),
        CollisionKind::EdgeEdge => travel[0].max(travel[1]) + travel[2].max(travel[3]),
    };
    distance > reach + contact + slack
}

/// The largest displacement of a corner of one element relative to a corner of the other,
/// given each corner's displacement `travel`. The square root of the largest square is the
/// largest root (the root is correctly rounded, so monotone): one root instead of four.
fn relative_reach(kind: CollisionKind, travel: &[DVec3; 4]) -> f64 {
    let split = kind.first_corners();
    let mut reach_squared: f64 = 0.0;
    for a in &travel[..split] {
        for b in &travel[split..] {
            reach_squared = higher(reach_squared, (*a - *b).length_squared());
        }
    }
    reach_squared.sqrt()
}

/// The largest displacement of a corner of one element relative to a corner of the other
/// when each may stop anywhere on its way (`reach`: the [`relative_reach`] of the same
/// `travel`). With corners `a` and `b` stopped at fractions `s` and `u` of their travel, the
/// relative displacement `s d_a - u d_b` is convex in `(s, u)`, so it is largest at a corner
/// of the unit square: `d_a`, `d_b` or `d_a - d_b`. Until a time `t` of the motion the
/// fractions stay within `[0, t]`, and the displacement within `t` times this.
fn frozen_reach(reach: f64, travel: &[DVec3; 4]) -> f64 {
    let own = travel
        .iter()
        .fold(0.0, |longest: f64, d| higher(longest, d.length_squared()));
    higher(reach, own.sqrt())
}

/// A time in `[0, 1]` of the linear motion from `start` to `end` before which the pair
/// provably stays farther apart than `contact` (Euclidean; `slack` absorbs rounding): 0 when
/// it may already be in contact, 1 or more (infinity when no bound limits it) when it stays
/// apart throughout.
///
/// The bounds hold for this motion only: the distance shrinks at most at the largest
/// relative corner speed, and the gap along the direction between the closest points at the
/// start at most at the elements' closing speed along it; the later of the two times holds.
/// When both fall short of the whole motion, a separating axis ([`axis_separated`]) may
/// still prove it apart throughout. The closest points at the start are found once and
/// serve the distance, the direction and the axis.
pub fn contact_free_time(
    kind: CollisionKind,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    contact: f64,
    slack: f64,
) -> f64 {
    let (p, q) = closest_points(kind, start);
    contact_free_time_from(kind, start, end, p - q, contact, slack)
}

/// [`contact_free_time`] given `start_gap`, the first element's closest point minus the
/// second's at the start ([`closest_points`]).
pub fn contact_free_time_from(
    kind: CollisionKind,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    start_gap: DVec3,
    contact: f64,
    slack: f64,
) -> f64 {
    contact_free_bound(kind, start, end, start_gap, None, contact, slack).time
}

/// A time before which a pair provably stays apart ([`contact_free_bound`]), and whether it
/// holds however the corners stop on their segments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeBound {
    /// The time, a fraction of the motion, as [`contact_free_time_from`] gives it.
    pub time: f64,
    /// Whether the time holds for every later freezing as well (each corner stopping
    /// anywhere on its segment, at any time): the distance over the largest displacement
    /// one corner can make relative to the other element's does (`frozen_reach`: a corner
    /// that stops while the other goes on leaves the other's own travel between them, so
    /// elements moving together are not apart for good), and so does the gap along the
    /// start direction where neither element moves away along it; the axis test at the
    /// ends holds for this motion only.
    pub holds_when_frozen: bool,
}

/// [`contact_free_time_from`] for a pair whose start axes (`start_gap` and the plane normals
/// at both ends, [`plane_normals`]) [`axis_proof`] may have tried at the same `contact` and
/// `slack`: `tried` is what it found (short of [`AxisProof::Hull`], which needs no time),
/// and then, of the axis test, only the direction between the closest points at the end is
/// left to try (`None` tries them all); telling as well whether the time holds when corners
/// stop early.
pub fn contact_free_bound(
    kind: CollisionKind,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    start_gap: DVec3,
    tried: Option<AxisProof>,
    contact: f64,
    slack: f64,
) -> FreeBound {
    let bound = |time, holds_when_frozen| FreeBound {
        time,
        holds_when_frozen,
    };
    let margin = start_gap.length() - contact - slack;
    if margin <= 0.0 {
        // No axis separates the elements by more than their distance: nothing to prove.
        return bound(0.0, false);
    }
    let travel: [DVec3; 4] = std::array::from_fn(|k| end[k] - start[k]);
    let reach = relative_reach(kind, &travel);
    let reach_when_frozen = frozen_reach(reach, &travel);
    if reach < margin {
        return bound(f64::INFINITY, reach_when_frozen < margin);
    }
    let axis = start_gap / start_gap.length();
    let along_gap = by_split(
        kind,
        || closing_along::<1>(axis, start, &travel),
        || closing_along::<2>(axis, start, &travel),
    );
    let by_reach = margin / reach;
    let by_gap = along_gap.free_time(contact + slack);
    let free = by_reach.max(by_gap);
    // The axis test costs the closest points at the end: only when the bounds fall short.
    if free < 1.0 && separated_at_ends(kind, start, end, start_gap, tried, contact + slack) {
        bound(f64::INFINITY, false)
    } else {
        let holds =
            margin / reach_when_frozen >= free || (by_gap >= free && along_gap.holds_when_frozen);
        bound(free, holds)
    }
}

/// The gap between a pair's elements along a fixed unit axis (the first element's lowest
/// point minus the second's highest) at the start of a linear motion, and the most it can
/// shrink over the motion.
#[derive(Clone, Copy, Debug)]
struct AxisGap {
    start: f64,
    closing: f64,
    /// Whether the bound holds however the corners stop on their segments: a stopped corner
    /// rises less than its whole rise over the motion, which the closing rate already
    /// allows for only when the first element's lowest rise is not above 0 and the
    /// second's highest not below.
    holds_when_frozen: bool,
}

impl AxisGap {
    /// A time before which the gap provably stays above `contact`: the gap is the minimum
    /// of the first element's corners' linear paths minus the maximum of the second's, so
    /// it shrinks at most at the rate `closing`. 0 if it is not above `contact` at the
    /// start.
    fn free_time(self, contact: f64) -> f64 {
        let margin = self.start - contact;
        if margin <= 0.0 {
            0.0
        } else if self.closing <= 0.0 {
            f64::INFINITY
        } else {
            margin / self.closing
        }
    }
}

/// The [`AxisGap`] of the pair along unit `axis` under the motion from `start` by
/// `travel` (each corner's displacement). Along the direction between the closest points
/// at the start, the gap at the start is the distance itself (for convex elements that
/// direction separates them), and the closing rate counts only motion along it, never more
/// than the relative reach: a pair sliding past is not slowed down.
fn closing_along<const SPLIT: usize>(
    axis: DVec3,
    start: &[DVec3; 4],
    travel: &[DVec3; 4],
) -> AxisGap {
    let [first, second] = spans::<SPLIT>(heights(axis, start));
    let [rise_first, rise_second] = spans::<SPLIT>(heights(axis, travel));
    AxisGap {
        start: first.0 - second.1,
        closing: rise_second.1 - rise_first.0,
        holds_when_frozen: rise_first.0 <= 0.0 && rise_second.1 >= 0.0,
    }
}

/// The heights of four points along `axis`: `axis.dot(x[k])`, the same arithmetic.
#[inline]
fn heights(axis: DVec3, x: &[DVec3; 4]) -> [f64; 4] {
    let [a, b, c, d] = x;
    [axis.dot(*a), axis.dot(*b), axis.dot(*c), axis.dot(*d)]
}

/// `lo.min(value)` for a `lo` that is not NaN, by one comparison: a NaN `value` leaves
/// `lo`, as `f64::min` does (a zero's sign may differ, which no gap tested here sees).
#[inline]
fn lower(lo: f64, value: f64) -> f64 {
    if value < lo { value } else { lo }
}

/// `hi.max(value)` for a `hi` that is not NaN, as [`lower`] does for the minimum.
#[inline]
fn higher(hi: f64, value: f64) -> f64 {
    if value > hi { value } else { hi }
}

/// The lowest and highest of `values`, NaN ones ignored (infinite bounds when none is
/// left), as folding with `f64::min` and `f64::max` gives them.
#[inline]
fn span(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lower(lo, v), higher(hi, v))
        })
}

/// The [`span`]s of the first `SPLIT` of four heights (the first element's corners) and of
/// the rest (the second's).
#[inline]
fn spans<const SPLIT: usize>(heights: [f64; 4]) -> [(f64, f64); 2] {
    [span(&heights[..SPLIT]), span(&heights[SPLIT..])]
}

/// The elements' [`spans`] along `axis` at `start` and at `end` (spelled out: an array's
/// `map` is not always inlined).
#[inline]
fn end_spans<const SPLIT: usize>(
    axis: DVec3,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
) -> [[(f64, f64); 2]; 2] {
    [
        spans::<SPLIT>(heights(axis, start)),
        spans::<SPLIT>(heights(axis, end)),
    ]
}

/// The elements' spans over each corner's segment, from their [`spans`] at its two ends
/// ([`end_spans`]): every point of an element is a convex combination of its corners'
/// segment ends, so these bound the element's however its corners stop on their segments.
#[inline]
fn hull_spans([[s0, s1], [e0, e1]]: [[(f64, f64); 2]; 2]) -> [(f64, f64); 2] {
    let join = |(a_lo, a_hi): (f64, f64), (b_lo, b_hi): (f64, f64)| {
        (lower(a_lo, b_lo), higher(a_hi, b_hi))
    };
    [join(s0, e0), join(s1, e1)]
}

/// `run::<SPLIT>()` with `SPLIT` the number of the first element's corners of `kind`
/// ([`CollisionKind::first_corners`]), so fixed-size loops unroll.
#[inline]
fn by_split<R>(kind: CollisionKind, run1: impl FnOnce() -> R, run2: impl FnOnce() -> R) -> R {
    match kind {
        CollisionKind::VertexFace => run1(),
        CollisionKind::EdgeEdge => run2(),
    }
}

/// The gap to beat along a fixed direction, not normalised. Extents along the raw axis are
/// `|axis|` times the true ones, so a gap `g` is beaten when `d > g |axis|`; compared in
/// squares, that needs no square root nor division.
struct Gauge {
    /// `(g |axis|)^2`.
    gap_squared: f64,
}

impl Gauge {
    /// The gauge of `axis` for gap `gap >= 0`; `None` for a zero or non-finite axis, or one so
    /// short that the squared gap underflows (no side can be decided along it).
    #[inline]
    fn new(axis: DVec3, gap: f64) -> Option<Self> {
        let length_squared = axis.length_squared();
        let gap_squared = gap * gap * length_squared;
        let usable =
            length_squared > 0.0 && length_squared.is_finite() && (gap_squared > 0.0 || gap == 0.0);
        usable.then_some(Self { gap_squared })
    }

    /// Whether the extent `first` (lowest, highest) lies above `second` by more than the
    /// gap, and whether below. Both hold only for empty extents (all heights NaN), where
    /// above wins, as it comes first. Without branches: which one holds is unpredictable.
    #[inline]
    fn beaten(&self, [(a_lo, a_hi), (b_lo, b_hi)]: [(f64, f64); 2]) -> [bool; 2] {
        let beats = |d: f64| (d > 0.0) & (d * d > self.gap_squared);
        [beats(a_lo - b_hi), beats(b_lo - a_hi)]
    }

    /// Whether the extents lie apart by more than the gap, either way.
    #[inline]
    fn apart(&self, spans: [(f64, f64); 2]) -> bool {
        let [above, below] = self.beaten(spans);
        above | below
    }

    /// Whether the elements' spans at the start and at the end (`[start, end]`) lie apart
    /// by more than the gap on the same side (above at both, or below and not above at both).
    #[inline]
    fn same_side(&self, [start, end]: [[(f64, f64); 2]; 2]) -> bool {
        let ([start_above, start_below], [end_above, end_below]) =
            (self.beaten(start), self.beaten(end));
        (start_above & end_above) | (!start_above & start_below & !end_above & end_below)
    }
}

/// Whether one of `axes` separates the pair by more than `contact` (Euclidean; `slack`
/// absorbs rounding) wherever each corner is on its segment from `start` to `end`: a proof
/// that holds for every motion that keeps the corners on those segments, so for every later
/// freezing of the sweep, unlike [`axis_separated`]. Zero axes are skipped.
pub fn hull_separated(
    kind: CollisionKind,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    axes: &[DVec3],
    contact: f64,
    slack: f64,
) -> bool {
    axis_proof(kind, start, end, axes, contact, slack) == AxisProof::Hull
}

/// The strongest separation one of a set of axes proves ([`axis_proof`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum AxisProof {
    /// None of the axes separates the pair at both ends of the motion.
    None,
    /// One separates it on the same side at both ends of the linear motion (as
    /// [`axis_separated`] tests): apart throughout that motion only.
    Ends,
    /// One separates it wherever each corner stops on its segment ([`hull_separated`]).
    /// The extents at either end lie within those over the segments, so this implies
    /// `Ends`.
    Hull,
}

/// [`hull_separated`], telling as well whether the axes separate the pair at both ends
/// of the motion when they do not along the whole segments: the axis test
/// ([`axis_separated`]) along the same axes, from the same corner heights.
pub fn axis_proof(
    kind: CollisionKind,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    axes: &[DVec3],
    contact: f64,
    slack: f64,
) -> AxisProof {
    by_split(
        kind,
        || axis_proof_split::<1>(start, end, axes, contact + slack),
        || axis_proof_split::<2>(start, end, axes, contact + slack),
    )
}

/// [`axis_proof`] with gap `gap` for a pair whose first element has `SPLIT` corners; it
/// stops at the first axis that proves [`AxisProof::Hull`].
fn axis_proof_split<const SPLIT: usize>(
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    axes: &[DVec3],
    gap: f64,
) -> AxisProof {
    let mut proof = AxisProof::None;
    for &axis in axes {
        let Some(gauge) = Gauge::new(axis, gap) else {
            continue;
        };
        let ends = end_spans::<SPLIT>(axis, start, end);
        if gauge.apart(hull_spans(ends)) {
            return AxisProof::Hull;
        }
        if proof == AxisProof::None && gauge.same_side(ends) {
            proof = AxisProof::Ends;
        }
    }
    proof
}

/// The plane normals of the pair at the start and the end of a motion ([`hull_separated`]'s
/// axes that need no closest points).
pub fn plane_normals(kind: CollisionKind, start: &[DVec3; 4], end: &[DVec3; 4]) -> [DVec3; 2] {
    [plane_normal(kind, start), plane_normal(kind, end)]
}

/// The plane normal of the pair at `x`: the triangle's, or the cross product of the edges.
fn plane_normal(kind: CollisionKind, x: &[DVec3; 4]) -> DVec3 {
    match kind {
        CollisionKind::VertexFace => (x[2] - x[1]).cross(x[3] - x[1]),
        CollisionKind::EdgeEdge => (x[1] - x[0]).cross(x[3] - x[2]),
    }
}

/// Whether some fixed axis separates the pair by more than `contact` at both ends of one
/// linear motion, which proves it separated throughout: along a fixed axis, the lowest point
/// of an element is the minimum of its corners' linear paths (concave in time) and the
/// highest the maximum (convex), so the gap between the elements is concave in time and
/// stays above its smaller end value. The axes tried are the plane normals and the
/// directions between the closest points at both ends; `start_gap` is the latter at the
/// start (first element's closest point minus the second's).
pub fn axis_separated(
    kind: CollisionKind,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    start_gap: DVec3,
    contact: f64,
    slack: f64,
) -> bool {
    separated_at_ends(kind, start, end, start_gap, None, contact + slack)
}

/// [`axis_separated`] with gap `gap`, given what [`axis_proof`] found along the start axes
/// (`start_gap` and the plane normals) if it tried them at that gap. The closest points at
/// the end cost most: their direction comes last.
fn separated_at_ends(
    kind: CollisionKind,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    start_gap: DVec3,
    tried: Option<AxisProof>,
    gap: f64,
) -> bool {
    let separates = |axis: DVec3| {
        by_split(
            kind,
            || separates_at_both_ends::<1>(axis, start, end, gap),
            || separates_at_both_ends::<2>(axis, start, end, gap),
        )
    };
    let by_start_axes = tried.map_or_else(
        || {
            separates(plane_normal(kind, start))
                || separates(start_gap)
                || separates(plane_normal(kind, end))
        },
        |proof| proof != AxisProof::None,
    );
    by_start_axes || {
        let (p, q) = closest_points(kind, end);
        separates(p - q)
    }
}

/// Whether `axis` separates the pair (first element of `SPLIT` corners) by more than `gap`
/// on the same side at `start` and at `end`.
#[inline]
fn separates_at_both_ends<const SPLIT: usize>(
    axis: DVec3,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    gap: f64,
) -> bool {
    Gauge::new(axis, gap).is_some_and(|gauge| gauge.same_side(end_spans::<SPLIT>(axis, start, end)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Lcg;

    /// Distance by dense sampling of both elements (an upper bound converging to it).
    fn sampled(kind: CollisionKind, x: &[DVec3; 4]) -> f64 {
        let n = 60;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            for j in 0..=n - if kind == CollisionKind::VertexFace {
                i
            } else {
                0
            } {
                let (s, t) = (i as f64 / n as f64, j as f64 / n as f64);
                let d = match kind {
                    CollisionKind::VertexFace => {
                        let q = x[1] + (x[2] - x[1]) * s + (x[3] - x[1]) * t;
                        (x[0] - q).length()
                    }
                    CollisionKind::EdgeEdge => {
                        let p = x[0].lerp(x[1], s);
                        let q = x[2].lerp(x[3], t);
                        (p - q).length()
                    }
                };
                best = best.min(d);
            }
        }
        best
    }

    /// Four corners in the cube [-1, 1)^3 from `next`, and each moved by a vector in the
    /// cube scaled by `travel`.
    fn random_motion(next: &mut impl FnMut() -> f64, travel: f64) -> ([DVec3; 4], [DVec3; 4]) {
        let start = [(); 4].map(|_| DVec3::new(next(), next(), next()));
        let end = std::array::from_fn(|k| start[k] + DVec3::new(next(), next(), next()) * travel);
        (start, end)
    }

    /// A deterministic stream of numbers in [-1, 1) (a 64-bit linear congruential generator).
    fn uniform_in_unit_cube_coordinates(seed: u64) -> impl FnMut() -> f64 {
        let mut rng = Lcg(seed);
        move || rng.unit() * 2.0 - 1.0
    }

    #[test]
    fn distances_agree_with_sampling() {
        let mut next = uniform_in_unit_cube_coordinates(7);
        for _ in 0..300 {
            let x = [(); 4].map(|_| DVec3::new(next(), next(), next()));
            for kind in [CollisionKind::VertexFace, CollisionKind::EdgeEdge] {
                let exact = element_distance(kind, &x);
                let approx = sampled(kind, &x);
                assert!(exact <= approx + 1e-12, "{kind:?} {exact} > {approx}");
                assert!(approx - exact < 0.05, "{kind:?} {exact} vs {approx}");
            }
        }
    }

    #[test]
    fn a_rigidly_moving_pair_is_apart_however_far_it_goes() {
        let start = [DVec3::Z, DVec3::ZERO, DVec3::X, DVec3::Y];
        let far = start.map(|p| p + DVec3::new(100.0, -50.0, 3.0));
        let kind = CollisionKind::VertexFace;
        assert_eq!(
            contact_free_time(kind, &start, &far, 0.1, 1e-12),
            f64::INFINITY
        );
        let distance = element_distance(kind, &start);
        assert!(!provably_apart(kind, distance, &[112.0; 4], 0.1, 1e-12));
        let mut through = start;
        through[0].z = -1.0;
        // Through the triangle at t = 0.5 and a relative speed of 2: apart until (1 - 0.1) / 2.
        let free = contact_free_time(kind, &start, &through, 0.1, 1e-12);
        assert!((free - 0.45).abs() < 1e-9, "{free}");
        let gap = |x: &[DVec3; 4]| {
            let (p, q) = closest_points(kind, x);
            p - q
        };
        assert!(!axis_separated(
            kind,
            &start,
            &through,
            gap(&start),
            0.1,
            1e-12
        ));
        assert!(axis_separated(kind, &start, &far, gap(&start), 0.1, 1e-12));
    }

    #[test]
    fn separating_axis_agrees_with_sampled_distances() {
        // Random linear motions: whenever the axis test claims separation, the distance
        // sampled along the motion stays above the contact distance.
        let mut next = uniform_in_unit_cube_coordinates(11);
        let mut claimed = 0;
        for _ in 0..2000 {
            let (start, end) = random_motion(&mut next, 0.5);
            for kind in [CollisionKind::VertexFace, CollisionKind::EdgeEdge] {
                let free = contact_free_time(kind, &start, &end, 0.05, 0.0);
                if free == 0.0 {
                    continue;
                }
                claimed += 1;
                for step in 0..=100 {
                    let t = step as f64 / 100.0 * free.min(1.0);
                    let x: [DVec3; 4] = std::array::from_fn(|k| start[k].lerp(end[k], t));
                    assert!(element_distance(kind, &x) > 0.05, "{kind:?} t={t}");
                }
            }
        }
        assert!(claimed > 500, "{claimed} pairs proved apart");
    }

    #[test]
    fn a_bound_said_to_hold_when_frozen_holds_however_the_corners_stop() {
        // Random motions; whenever the free time is said to hold for every freezing, each
        // corner stopping at its own random time (or never) keeps the elements farther apart
        // than the contact distance until that time, sampled along the motion.
        // Half the motions carry all four corners along one displacement, as neighbouring
        // elements of a deforming surface move, with a little of their own.
        let mut next = uniform_in_unit_cube_coordinates(31);
        let contact = 0.05;
        let mut claimed = [0usize; 2];
        for round in 0..6000 {
            let (start, mut end) = random_motion(&mut next, 0.5);
            if round % 2 == 1 {
                let common = DVec3::new(next(), next(), next()) * 2.0;
                end = std::array::from_fn(|k| start[k] + common + (end[k] - start[k]) * 0.1);
            }
            for kind in [CollisionKind::VertexFace, CollisionKind::EdgeEdge] {
                let (p, q) = closest_points(kind, &start);
                let bound = contact_free_bound(kind, &start, &end, p - q, None, contact, 0.0);
                if !bound.holds_when_frozen || bound.time == 0.0 {
                    continue;
                }
                claimed[usize::from(bound.time >= 1.0)] += 1;
                for _ in 0..20 {
                    // A stop time per corner, some beyond the motion (never stopping).
                    let stops = [(); 4].map(|_| next().abs() * 1.5);
                    for step in 0..=50 {
                        let t = step as f64 / 50.0 * bound.time.min(1.0);
                        let x: [DVec3; 4] =
                            std::array::from_fn(|k| start[k].lerp(end[k], t.min(stops[k])));
                        assert!(element_distance(kind, &x) > contact, "{kind:?} t={t}");
                    }
                }
            }
        }
        // Both kinds of claim occur: apart until a time, and apart throughout.
        assert!(claimed.iter().all(|&n| n > 100), "{claimed:?}");
    }

    #[test]
    fn elements_moving_together_are_not_apart_for_good_when_one_may_stop() {
        // A vertex above a triangle, all four carried up by ten times their distance: under
        // this motion they never get closer, but if the vertex stops while the triangle
        // goes on, the triangle runs into it. Their relative travel is zero; each corner's
        // own travel is what a stopped corner can leave between them.
        let (height, lift) = (0.1, DVec3::new(0.0, 0.0, 1.0));
        let start = [
            DVec3::new(0.2, 0.2, height),
            DVec3::ZERO,
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let end = start.map(|x| x + lift);
        let contact = 0.01;
        let kind = CollisionKind::VertexFace;
        let (p, q) = closest_points(kind, &start);
        let bound = contact_free_bound(kind, &start, &end, p - q, None, contact, 0.0);
        assert!(bound.time >= 1.0, "apart under this motion: {bound:?}");
        assert!(!bound.holds_when_frozen, "{bound:?}");
        // The freezing that the claim would have missed: the vertex stopped at the start.
        let stopped = [start[0], end[1], end[2], end[3]];
        let a_tenth_in: [DVec3; 4] = std::array::from_fn(|k| start[k].lerp(stopped[k], 0.1));
        assert!(element_distance(kind, &a_tenth_in) <= contact);
    }

    #[test]
    fn hull_separation_holds_however_the_corners_stop() {
        // Random motions; whenever the hull test claims separation, every corner stopping
        // anywhere along its segment (sampled: random stops, then each corner at its start
        // or end) leaves the elements farther apart than the contact distance.
        let mut next = uniform_in_unit_cube_coordinates(23);
        let contact = 0.05;
        let mut claimed = 0;
        for _ in 0..3000 {
            let (start, end) = random_motion(&mut next, 0.4);
            for kind in [CollisionKind::VertexFace, CollisionKind::EdgeEdge] {
                let (p, q) = closest_points(kind, &start);
                let [n0, n1] = plane_normals(kind, &start, &end);
                if !hull_separated(kind, &start, &end, &[p - q, n0, n1], contact, 0.0) {
                    continue;
                }
                claimed += 1;
                let mut stops: Vec<[f64; 4]> = (0..16u32)
                    .map(|mask| std::array::from_fn(|k| f64::from((mask >> k) & 1)))
                    .collect();
                stops.extend((0..40).map(|_| [(); 4].map(|_| (next() + 1.0) / 2.0)));
                for stop in stops {
                    let x: [DVec3; 4] = std::array::from_fn(|k| start[k].lerp(end[k], stop[k]));
                    assert!(element_distance(kind, &x) > contact, "{kind:?} {stop:?}");
                }
            }
        }
        assert!(claimed > 300, "{claimed} pairs proved apart");
    }

    /// The lowest and highest of `points` along `axis`, folded with `f64::min` and `f64::max`
    /// (the formula the one-comparison [`span`] replaces).
    fn plain_extent(axis: DVec3, points: &[DVec3]) -> (f64, f64) {
        points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(axis.dot(*p)), hi.max(axis.dot(*p)))
            })
    }

    /// The side along `axis` by more than `gap` of the first element's points `a` from the
    /// second's `b` (each element's points listed plainly): +1 above, -1 below, 0 neither.
    fn plain_side(axis: DVec3, gap: f64, a: &[DVec3], b: &[DVec3]) -> i32 {
        let ((a_lo, a_hi), (b_lo, b_hi)) = (plain_extent(axis, a), plain_extent(axis, b));
        Gauge::new(axis, gap).map_or(0, |gauge| {
            let beats = |d: f64| d > 0.0 && d * d > gauge.gap_squared;
            if beats(a_lo - b_hi) {
                1
            } else if beats(b_lo - a_hi) {
                -1
            } else {
                0
            }
        })
    }

    /// [`axis_proof`] along one axis by the plain formulas: extents over the corners' segment
    /// ends, then at each end.
    fn plain_proof(kind: CollisionKind, x: [&[DVec3; 4]; 2], axis: DVec3, gap: f64) -> AxisProof {
        let split = kind.first_corners();
        let ends = x.map(|x| plain_side(axis, gap, &x[..split], &x[split..]));
        let [start, end] = x;
        let first: Vec<DVec3> = [&start[..split], &end[..split]].concat();
        let second: Vec<DVec3> = [&start[split..], &end[split..]].concat();
        if plain_side(axis, gap, &first, &second) != 0 {
            AxisProof::Hull
        } else if ends[0] != 0 && ends[0] == ends[1] {
            AxisProof::Ends
        } else {
            AxisProof::None
        }
    }

    #[test]
    fn rewritten_bounds_match_the_plain_formulas() {
        // Random motions (some with a corner at rest), along the axes the sweep tries and
        // random ones, with gaps near the separation along each so that decisions go both
        // ways: the one-comparison extents, the shared heights and the single root give the
        // decisions and values of the plain formulas, bit for bit.
        let mut next = uniform_in_unit_cube_coordinates(41);
        let mut decided = [0; 3];
        for round in 0..3000 {
            let (start, mut end) = random_motion(&mut next, 0.5);
            end[round % 5 % 4] = start[round % 5 % 4];
            let travel: [DVec3; 4] = std::array::from_fn(|k| end[k] - start[k]);
            for kind in [CollisionKind::VertexFace, CollisionKind::EdgeEdge] {
                let split = kind.first_corners();
                let plain_reach = (0..split)
                    .flat_map(|a| (split..4).map(move |b| (a, b)))
                    .fold(0.0, |r: f64, (a, b)| {
                        r.max((travel[a] - travel[b]).length())
                    });
                assert_eq!(
                    relative_reach(kind, &travel).to_bits(),
                    plain_reach.to_bits()
                );
                let (p, q) = closest_points(kind, &start);
                let [n0, n1] = plane_normals(kind, &start, &end);
                let random = DVec3::new(next(), next(), next());
                for axis in [p - q, n0, n1, random, DVec3::ZERO] {
                    let reach = plain_proof(kind, [&start, &end], axis, 0.0);
                    let (a, b) = (&start[..split], &start[split..]);
                    let ((a_lo, a_hi), (b_lo, b_hi)) =
                        (plain_extent(axis, a), plain_extent(axis, b));
                    let apart = (a_lo - b_hi).max(b_lo - a_hi) / axis.length();
                    let gap = if reach == AxisProof::None {
                        next().abs()
                    } else {
                        apart.abs() * (1.0 + 0.2 * next())
                    };
                    let expected = plain_proof(kind, [&start, &end], axis, gap);
                    decided[expected as usize] += 1;
                    assert_eq!(
                        axis_proof(kind, &start, &end, &[axis], gap, 0.0),
                        expected,
                        "{round} {kind:?} {axis}"
                    );
                    let unit = axis / axis.length();
                    if unit.is_finite() {
                        let along = by_split(
                            kind,
                            || closing_along::<1>(unit, &start, &travel),
                            || closing_along::<2>(unit, &start, &travel),
                        );
                        let (lo, hi) = (plain_extent(unit, a).0, plain_extent(unit, b).1);
                        let rises = travel.map(|u| unit.dot(u));
                        let slowest = rises[..split].iter().fold(f64::INFINITY, |m, &r| m.min(r));
                        let fastest = rises[split..]
                            .iter()
                            .fold(f64::NEG_INFINITY, |m, &r| m.max(r));
                        assert_eq!(along.start, lo - hi);
                        assert_eq!(along.closing, fastest - slowest);
                    }
                }
                // The free time after a shared hull test is the one found from scratch.
                let contact = (p - q).length() * (0.2 + 0.2 * next().abs());
                let tried = axis_proof(kind, &start, &end, &[p - q, n0, n1], contact, 0.0);
                if tried != AxisProof::Hull {
                    let after =
                        contact_free_bound(kind, &start, &end, p - q, Some(tried), contact, 0.0)
                            .time;
                    let from = contact_free_time_from(kind, &start, &end, p - q, contact, 0.0);
                    assert_eq!(after.to_bits(), from.to_bits(), "{round} {kind:?}");
                }
            }
        }
        assert!(decided.iter().all(|&n| n > 500), "{decided:?}");
    }

    #[test]
    fn segment_distance_is_the_minimum_over_the_first_segment() {
        // For random and nearly parallel segment pairs, the distance equals a dense search
        // over points of the first segment, each against its exact closest point on the
        // second (the distance to a segment is convex along the first: the dense minimum is
        // within a step's reach of the true one).
        let mut next = uniform_in_unit_cube_coordinates(31);
        for round in 0..400 {
            let [p0, p1, q0] = [(); 3].map(|_| DVec3::new(next(), next(), next()));
            let q1 = if round % 4 == 0 {
                // Nearly parallel to the first segment.
                q0 + (p1 - p0) * next() + DVec3::splat(1e-9 * next())
            } else {
                DVec3::new(next(), next(), next())
            };
            let found = segment_segment_distance(p0, p1, q0, q1);
            let steps = 4000;
            let dense = (0..=steps)
                .map(|i| point_segment_distance(p0.lerp(p1, i as f64 / steps as f64), q0, q1))
                .fold(f64::INFINITY, f64::min);
            let reach = (p1 - p0).length() / steps as f64;
            assert!(found <= dense + 1e-12, "{round}: {found} > {dense}");
            assert!(dense - found <= reach + 1e-12, "{round}: {found} < {dense}");
        }
    }

    #[test]
    fn parallel_segments() {
        let d = segment_segment_distance(
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(0.5, 1.0, 0.0),
            DVec3::new(3.0, 1.0, 0.0),
        );
        assert!((d - 1.0).abs() < 1e-15);
    }
}
