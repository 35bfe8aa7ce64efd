//! The exact triangle-triangle test: Shewchuk's adaptive `orient3d` / `orient2d` (the
//! `robust` crate). Two closed triangles intersect iff an edge of one meets the other (when
//! they are not coplanar their intersection is a segment on the line where the planes meet,
//! and its ends lie on edges; when they are coplanar an edge crossing or a contained edge
//! shows it). Touching counts as intersecting.
//!
//! A triangle of zero area (three collinear corners, exactly) is the segment between its two
//! extreme corners, or a point: it is tested as such, since every point is "coplanar" with it
//! and the coplanar branch of the edge test would project sets that share no plane.

use glam::DVec3;
use robust::{Coord, Coord3D, orient2d, orient3d};

/// Whether the closed triangles `t` and `u` share a point (exact, degenerate triangles
/// included: one of zero area is the segment or point it spans).
pub fn triangles_intersect(t: [DVec3; 3], u: [DVec3; 3]) -> bool {
    // Valid for degenerate triangles too: a corner off a plane means that plane is proper.
    if strictly_one_side(&t, &u) || strictly_one_side(&u, &t) {
        return false;
    }
    match (span(&t), span(&u)) {
        (Span::Triangle, Span::Triangle) => proper_triangles_intersect(&t, &u),
        (Span::Segment(d, e), Span::Triangle) => segment_meets_proper_triangle(d, e, &u),
        (Span::Triangle, Span::Segment(d, e)) => segment_meets_proper_triangle(d, e, &t),
        (Span::Segment(a, b), Span::Segment(c, d)) => segments_meet(a, b, c, d),
    }
}

/// Whether two triangles of nonzero area share a point: an edge of one meets the other.
fn proper_triangles_intersect(t: &[DVec3; 3], u: &[DVec3; 3]) -> bool {
    (0..3).any(|i| {
        segment_meets_proper_triangle(t[i], t[(i + 1) % 3], u)
            || segment_meets_proper_triangle(u[i], u[(i + 1) % 3], t)
    })
}

/// The point set a closed triangle spans.
enum Span {
    /// Nonzero area.
    Triangle,
    /// Three collinear corners: the closed segment between the two extreme ones (equal ends
    /// when all three corners coincide).
    Segment(DVec3, DVec3),
}

/// What `t` spans, decided exactly: its corners are collinear iff all three coordinate
/// projections of it have zero orientation (the components of its exact normal).
fn span(t: &[DVec3; 3]) -> Span {
    let [a, b, c] = *t;
    if (0..3).any(|drop| orient_2d(a, b, c, drop) != 0.0) {
        return Span::Triangle;
    }
    // Collinear: along an axis in which the corners differ, the lowest and highest corners
    // are the ends of the segment.
    let Some(axis) = (0..3).find(|&k| a[k] != b[k] || a[k] != c[k]) else {
        return Span::Segment(a, a);
    };
    let mut sorted = *t;
    sorted.sort_by(|p, q| p[axis].total_cmp(&q[axis]));
    Span::Segment(sorted[0], sorted[2])
}

/// Whether the closed segments (or points, with equal ends) `a b` and `c d` share a point
/// (exact): they must be coplanar, and then they are tested in a coordinate plane onto which
/// the affine hull of the four ends projects one to one.
fn segments_meet(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> bool {
    if orient(a, b, c, d) != 0.0 {
        return false;
    }
    let drop = one_to_one_drop_axis(&[a, b, c, d]);
    let p = |q: DVec3| project(q, drop);
    segments_meet_2d(p(a), p(b), p(c), p(d))
}

/// The coordinate axis to drop so that the affine hull of the (coplanar) `points` projects
/// one to one (exact): one in which some three of them keep a nonzero orientation when they
/// span a plane, else one in which two of them stay apart when they span a line.
fn one_to_one_drop_axis(points: &[DVec3; 4]) -> usize {
    let [a, b, c, d] = *points;
    let spans_plane = |drop| {
        [[a, b, c], [a, b, d], [a, c, d], [b, c, d]]
            .iter()
            .any(|&[p, q, r]| orient_2d(p, q, r, drop) != 0.0)
    };
    let separates = |drop| {
        let at = |q: DVec3| {
            let p = project(q, drop);
            (p.x, p.y)
        };
        points.iter().any(|&q| at(q) != at(a))
    };
    (0..3)
        .find(|&drop| spans_plane(drop))
        .or_else(|| (0..3).find(|&drop| separates(drop)))
        .unwrap_or(0)
}

/// Whether every corner of `u` lies strictly on the same side of the plane of `t`.
fn strictly_one_side(t: &[DVec3; 3], u: &[DVec3; 3]) -> bool {
    let s = u.map(|p| orient(t[0], t[1], t[2], p));
    s.iter().all(|&x| x > 0.0) || s.iter().all(|&x| x < 0.0)
}

/// Exact sign of the orientation of `d` against the plane through `a`, `b`, `c`.
pub(crate) fn orient(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> f64 {
    let c3 = |p: DVec3| Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    };
    orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Whether the closed segment `d e` meets the closed triangle `t` (exact, degenerate
/// segments and triangles included).
pub fn segment_meets_triangle(d: DVec3, e: DVec3, t: &[DVec3; 3]) -> bool {
    match span(t) {
        Span::Triangle => segment_meets_proper_triangle(d, e, t),
        Span::Segment(a, b) => segments_meet(d, e, a, b),
    }
}

/// Whether the closed segment `d e` meets the closed triangle `t` of nonzero area (exact).
fn segment_meets_proper_triangle(d: DVec3, e: DVec3, t: &[DVec3; 3]) -> bool {
    let od = orient(t[0], t[1], t[2], d);
    let oe = orient(t[0], t[1], t[2], e);
    if (od > 0.0 && oe > 0.0) || (od < 0.0 && oe < 0.0) {
        return false;
    }
    if od == 0.0 && oe == 0.0 {
        return coplanar_segment_meets_triangle(d, e, t);
    }
    // The segment meets the plane in one point; the line through it passes through the
    // triangle iff it sees the three edges turning the same way (zero = on an edge).
    let s = [
        orient(d, e, t[0], t[1]),
        orient(d, e, t[1], t[2]),
        orient(d, e, t[2], t[0]),
    ];
    s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0)
}

/// A point of the plane in which a coplanar segment and triangle are tested.
type Point2 = Coord<f64>;

/// `q` in the coordinate plane without axis `drop` (the other two axes in cyclic order, so
/// that orientations there are components of the 3D normal).
fn project(q: DVec3, drop: usize) -> Point2 {
    let (x, y) = match drop {
        0 => (q.y, q.z),
        1 => (q.z, q.x),
        _ => (q.x, q.y),
    };
    Coord { x, y }
}

/// Exact orientation of `a b c` projected without axis `drop`.
fn orient_2d(a: DVec3, b: DVec3, c: DVec3, drop: usize) -> f64 {
    orient2d(project(a, drop), project(b, drop), project(c, drop))
}

/// The segment and triangle (all in one plane) meet: tested exactly in a coordinate plane
/// onto which their common plane projects one to one.
fn coplanar_segment_meets_triangle(d: DVec3, e: DVec3, t: &[DVec3; 3]) -> bool {
    let drop = projection_axis(d, e, t);
    let p = |q: DVec3| project(q, drop);
    let (d, e, t) = (p(d), p(e), t.map(p));
    let edges_cross = (0..3).any(|i| segments_meet_2d(d, e, t[i], t[(i + 1) % 3]));
    edges_cross || (orient2d(t[0], t[1], t[2]) != 0.0 && point_in_triangle_2d(d, &t))
}

/// The coordinate axis to drop so that the plane of the (coplanar) segment and triangle
/// projects one to one: the largest component of a normal of that plane.
fn projection_axis(d: DVec3, e: DVec3, t: &[DVec3; 3]) -> usize {
    let longest_edge = (0..3)
        .map(|i| t[(i + 1) % 3] - t[i])
        .max_by(|a, b| a.length_squared().total_cmp(&b.length_squared()))
        .unwrap_or(DVec3::X);
    let along = e - d;
    let normals = [
        (t[1] - t[0]).cross(t[2] - t[0]),
        along.cross(longest_edge),
        along.cross(t[0] - d),
        along.cross(t[1] - d),
        along.cross(t[2] - d),
    ];
    let normal = normals.into_iter().find(|n| *n != DVec3::ZERO);
    match normal {
        Some(n) => n.abs().max_position(),
        // Everything is collinear: drop the axis along which the points spread least.
        None => {
            let spread = along.abs() + longest_edge.abs();
            spread.min_position()
        }
    }
}

/// Whether the closed 2D segments `a b` and `c d` share a point (exact).
fn segments_meet_2d(a: Point2, b: Point2, c: Point2, d: Point2) -> bool {
    let d1 = orient2d(c, d, a);
    let d2 = orient2d(c, d, b);
    let d3 = orient2d(a, b, c);
    let d4 = orient2d(a, b, d);
    if opposite(d1, d2) && opposite(d3, d4) {
        return true;
    }
    (d1 == 0.0 && within_box(c, d, a))
        || (d2 == 0.0 && within_box(c, d, b))
        || (d3 == 0.0 && within_box(a, b, c))
        || (d4 == 0.0 && within_box(a, b, d))
}

/// Whether `x` and `y` have strictly opposite signs (compared, not multiplied: a product of
/// two tiny orientations can underflow to zero).
fn opposite(x: f64, y: f64) -> bool {
    (x < 0.0 && y > 0.0) || (x > 0.0 && y < 0.0)
}

/// Whether `p` (collinear with `a b`) lies in the bounding box of `a b`, i.e. on the segment.
fn within_box(a: Point2, b: Point2, p: Point2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Whether `p` lies in the closed non-degenerate 2D triangle `t` (exact).
fn point_in_triangle_2d(p: Point2, t: &[Point2; 3]) -> bool {
    let s = [
        orient2d(t[0], t[1], p),
        orient2d(t[1], t[2], p),
        orient2d(t[2], t[0], p),
    ];
    s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Lcg;

    fn tri(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [DVec3; 3] {
        [a, b, c].map(DVec3::from_array)
    }

    #[test]
    fn piercing_triangles_intersect() {
        let t = tri([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]);
        let u = tri([0.5, 0.5, -1.0], [0.5, 0.5, 1.0], [3.0, 3.0, 0.0]);
        assert!(triangles_intersect(t, u));
        assert!(triangles_intersect(u, t));
    }

    #[test]
    fn parallel_and_separated_triangles_do_not() {
        let t = tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let lifted = t.map(|p| p + DVec3::Z * 1e-300);
        assert!(!triangles_intersect(t, lifted));
        let beside = tri([1.0, 1.0, -1.0], [1.0, 1.0, 1.0], [2.0, 2.0, 0.0]);
        assert!(!triangles_intersect(t, beside));
    }

    #[test]
    fn touching_at_a_vertex_counts() {
        let t = tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let u = tri([0.25, 0.25, 0.0], [0.25, 0.25, 1.0], [1.0, 1.0, 1.0]);
        assert!(triangles_intersect(t, u));
        let u_off = u.map(|p| p + DVec3::Z * f64::EPSILON);
        assert!(!triangles_intersect(t, u_off));
    }

    #[test]
    fn coplanar_cases() {
        let t = tri([0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0]);
        let inside = tri([0.5, 0.5, 0.0], [1.0, 0.5, 0.0], [0.5, 1.0, 0.0]);
        assert!(triangles_intersect(t, inside));
        assert!(triangles_intersect(inside, t));
        let crossing = tri([-1.0, 1.0, 0.0], [5.0, 1.0, 0.0], [-1.0, 2.0, 0.0]);
        assert!(triangles_intersect(t, crossing));
        let apart = tri([3.0, 3.0, 0.0], [5.0, 3.0, 0.0], [3.0, 5.0, 0.0]);
        assert!(!triangles_intersect(t, apart));
        // A slanted plane: the same configuration rotated out of the coordinate planes.
        let slant = |p: DVec3| DVec3::new(p.x, p.y, p.x + 2.0 * p.y);
        assert!(triangles_intersect(t.map(slant), inside.map(slant)));
        assert!(!triangles_intersect(t.map(slant), apart.map(slant)));
    }

    #[test]
    fn edge_lying_in_the_other_plane() {
        let t = tri([0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0]);
        let through = tri([1.0, -1.0, 0.0], [1.0, 5.0, 0.0], [1.0, 2.0, 3.0]);
        assert!(triangles_intersect(t, through));
        let outside = tri([5.0, -1.0, 0.0], [5.0, 5.0, 0.0], [5.0, 2.0, 3.0]);
        assert!(!triangles_intersect(t, outside));
    }

    #[test]
    fn needle_far_from_a_triangle_does_not_touch_it() {
        // Two equal corners: every point is "coplanar" with the needle. It crosses the plane
        // of `t` outside `t`, but its shadow on that plane starts inside `t`.
        let needle = tri([0.2, 0.2, 1.0], [3.0, 3.0, -1.0], [3.0, 3.0, -1.0]);
        let t = tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert!(!triangles_intersect(needle, t));
        assert!(!triangles_intersect(t, needle));
    }

    #[test]
    fn needles_meeting_a_triangle() {
        let t = tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let both = |u: [DVec3; 3]| {
            let (a, b) = (triangles_intersect(t, u), triangles_intersect(u, t));
            assert_eq!(a, b, "{u:?}");
            a
        };
        // Through the interior, ending on a corner, ending inside.
        assert!(both(tri(
            [0.2, 0.2, -1.0],
            [0.2, 0.2, 1.0],
            [0.2, 0.2, 1.0]
        )));
        assert!(both(tri([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0])));
        assert!(both(tri([0.2, 0.2, 0.0], [0.2, 0.2, 1.0], [0.2, 0.2, 0.5])));
        assert!(!both(tri(
            [0.2, 0.2, 1e-300],
            [0.2, 0.2, 1.0],
            [0.2, 0.2, 0.5]
        )));
        // In the plane, across an edge (the middle corner first), and beside the triangle.
        assert!(both(tri(
            [0.5, 0.25, 0.0],
            [-1.0, 0.25, 0.0],
            [2.0, 0.25, 0.0]
        )));
        assert!(!both(tri(
            [1.5, 0.25, 0.0],
            [1.0, 0.25, 0.0],
            [2.0, 0.25, 0.0]
        )));
        // Points: inside, on an edge, on a corner, just off the plane, beside.
        let point = |p: [f64; 3]| tri(p, p, p);
        assert!(both(point([0.25, 0.25, 0.0])));
        assert!(both(point([0.5, 0.5, 0.0])));
        assert!(both(point([1.0, 0.0, 0.0])));
        assert!(!both(point([0.25, 0.25, 1e-300])));
        assert!(!both(point([0.75, 0.75, 0.0])));
    }

    #[test]
    fn needles_and_points_against_each_other() {
        let needle = |a: [f64; 3], b: [f64; 3]| tri(a, b, b);
        let both = |t: [DVec3; 3], u: [DVec3; 3]| {
            let (a, b) = (triangles_intersect(t, u), triangles_intersect(u, t));
            assert_eq!(a, b, "{t:?} {u:?}");
            a
        };
        // Collinear, the extreme corners not listed first: overlapping, touching, apart.
        let diagonal = tri([1.0, 1.0, 1.0], [0.0, 0.0, 0.0], [2.0, 2.0, 2.0]);
        assert!(both(diagonal, needle([1.5, 1.5, 1.5], [3.0, 3.0, 3.0])));
        assert!(both(diagonal, needle([2.0, 2.0, 2.0], [3.0, 3.0, 3.0])));
        assert!(!both(diagonal, needle([2.5, 2.5, 2.5], [3.0, 3.0, 3.0])));
        // Coplanar and crossing; skew.
        assert!(both(diagonal, needle([0.0, 2.0, 0.0], [2.0, 0.0, 2.0])));
        assert!(!both(diagonal, needle([0.0, 2.0, 0.5], [2.0, 0.0, 2.5])));
        // Parallel lines, one plane, shadows overlapping on every coordinate plane but one.
        assert!(!both(diagonal, needle([0.0, 0.0, 1.0], [2.0, 2.0, 3.0])));
        // Points on, off and at the end of a needle; points on points.
        let point = |p: [f64; 3]| tri(p, p, p);
        assert!(both(diagonal, point([0.5, 0.5, 0.5])));
        assert!(both(diagonal, point([2.0, 2.0, 2.0])));
        assert!(!both(diagonal, point([0.5, 0.5, 0.6])));
        assert!(!both(diagonal, point([3.0, 3.0, 3.0])));
        assert!(both(point([1.0, 2.0, 3.0]), point([1.0, 2.0, 3.0])));
        assert!(!both(point([1.0, 2.0, 3.0]), point([1.0, 2.0, 3.5])));
    }

    #[test]
    fn segment_against_a_degenerate_triangle() {
        // The needle crosses z = 0 at (1.25, 1.25, 0); its shadow crosses the segment's.
        let needle = tri([0.25, 0.25, 1.0], [2.25, 2.25, -1.0], [2.25, 2.25, -1.0]);
        let (d, e) = (DVec3::new(0.0, 0.5, 0.0), DVec3::new(1.0, 0.5, 0.0));
        assert!(!segment_meets_triangle(d, e, &needle));
        assert!(segment_meets_triangle(
            DVec3::new(1.25, 1.25, 0.0),
            e,
            &needle
        ));
    }

    #[test]
    fn tiny_coplanar_crossings_are_not_lost_to_underflow() {
        // Orientations near 1e-169: their products underflow to zero.
        let tiny = |p: DVec3| p * 2f64.powi(-280);
        let t = tri([0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0]);
        let crossing = tri([-1.0, 1.0, 0.0], [5.0, 1.0, 0.0], [-1.0, 2.0, 0.0]);
        assert!(triangles_intersect(t.map(tiny), crossing.map(tiny)));
    }

    /// The exact reference: integer grid points, `i128` arithmetic, and a formulation that
    /// shares nothing with the test above. Two closed triangles (of any shape) meet iff the
    /// origin lies in the convex hull of the nine differences of their corners, hence
    /// (Carathéodory) in the simplex of some affinely independent one to four of them.
    mod reference {
        pub type I3 = [i128; 3];

        fn sub(a: I3, b: I3) -> I3 {
            [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
        }

        fn dot(a: I3, b: I3) -> i128 {
            a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
        }

        fn cross(a: I3, b: I3) -> I3 {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        }

        /// Six times the signed volume of the tetrahedron `a b c d`.
        fn volume(a: I3, b: I3, c: I3, d: I3) -> i128 {
            dot(sub(b, a), cross(sub(c, a), sub(d, a)))
        }

        /// Whether the origin lies in the simplex `v`; `None` if `v` is affinely dependent.
        fn origin_in_simplex(v: &[I3]) -> Option<bool> {
            const O: I3 = [0; 3];
            match *v {
                [a] => Some(a == O),
                [a, b] => (a != b).then(|| cross(a, b) == O && dot(a, b) <= 0),
                [a, b, c] => {
                    // Barycentric weights of the origin, times |n|² > 0.
                    let n = cross(sub(b, a), sub(c, a));
                    let w = [cross(b, c), cross(c, a), cross(a, b)].map(|x| dot(n, x));
                    (n != O).then(|| dot(n, a) == 0 && w.iter().all(|&x| x >= 0))
                }
                [a, b, c, d] => {
                    let full = volume(a, b, c, d);
                    let w = [
                        volume(O, b, c, d),
                        volume(a, O, c, d),
                        volume(a, b, O, d),
                        volume(a, b, c, O),
                    ];
                    (full != 0).then(|| w.iter().all(|&x| x * full.signum() >= 0))
                }
                _ => None,
            }
        }

        /// Whether the closed triangles `t` and `u` share a point.
        pub fn triangles_meet(t: [I3; 3], u: [I3; 3]) -> bool {
            let diffs: Vec<I3> = t.iter().flat_map(|&p| u.map(|q| sub(p, q))).collect();
            (1u32..1 << diffs.len())
                .filter(|mask| mask.count_ones() <= 4)
                .any(|mask| {
                    let v: Vec<I3> = (0..diffs.len())
                        .filter(|i| mask & (1 << i) != 0)
                        .map(|i| diffs[i])
                        .collect();
                    origin_in_simplex(&v) == Some(true)
                })
        }
    }

    /// Random grid points and triangles from the shared generator.
    trait Cases {
        /// A grid point with coordinates in -2..=2.
        fn point(&mut self) -> reference::I3;
        /// A random triangle, degenerate more often than not.
        fn triangle(&mut self) -> [reference::I3; 3];
    }

    impl Cases for Lcg {
        /// A grid point with coordinates in -2..=2.
        fn point(&mut self) -> reference::I3 {
            [0; 3].map(|_| self.below(5) as i128 - 2)
        }

        /// A random triangle, degenerate more often than not: general, two equal corners,
        /// three collinear distinct corners, or one point; corners in random order.
        fn triangle(&mut self) -> [reference::I3; 3] {
            let (a, b) = (self.point(), self.point());
            let step = [0; 3].map(|_| self.below(3) as i128 - 1);
            let along = |k: i128| [0, 1, 2].map(|i| a[i] + k * step[i]);
            let mut t = match self.below(5) {
                0 | 1 => [a, b, self.point()],
                2 => [a, b, b],
                3 => [along(0), along(1), along(self.below(3) as i128 + 2)],
                _ => [a, a, a],
            };
            let turn = self.below(3) as usize;
            t.rotate_left(turn);
            if self.below(2) == 0 {
                t.swap(0, 1);
            }
            t
        }
    }

    #[test]
    fn agrees_with_an_exact_integer_reference() {
        let mut rng = Lcg(7);
        // Exact in f64: scaling by a power of two and shifting by a small integer.
        let frames = [
            (1.0, 0.0),
            (0.125, 3.0),
            (2f64.powi(-40), -1.0),
            (1024.0, 0.5),
        ];
        let (mut hits, mut degenerate_hits) = (0, 0);
        for pair in 0..60_000 {
            let (t, u) = (rng.triangle(), rng.triangle());
            let expected = reference::triangles_meet(t, u);
            let (scale, shift) = frames[pair % frames.len()];
            let f = |t: [reference::I3; 3]| {
                t.map(|p| DVec3::from_array(p.map(|x| x as f64 * scale + shift)))
            };
            let (ft, fu) = (f(t), f(u));
            assert_eq!(triangles_intersect(ft, fu), expected, "{t:?} {u:?}");
            assert_eq!(triangles_intersect(fu, ft), expected, "{u:?} {t:?}");
            // A segment is the triangle with a repeated corner.
            let (d, e) = (ft[0], ft[1]);
            let segment = reference::triangles_meet([t[0], t[1], t[1]], u);
            assert_eq!(segment_meets_triangle(d, e, &fu), segment, "{t:?} {u:?}");
            hits += usize::from(expected);
            let flat = |t: &[DVec3; 3]| matches!(span(t), Span::Segment(..));
            degenerate_hits += usize::from(expected && (flat(&ft) || flat(&fu)));
        }
        assert!(
            hits > 5_000 && degenerate_hits > 2_500,
            "{hits} {degenerate_hits}"
        );
    }
}
