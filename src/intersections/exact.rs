//! The exact triangle-triangle test: Shewchuk's adaptive `orient3d` / `orient2d` (the
//! `robust` crate). Two closed triangles intersect iff an edge of one meets the other (when
//! they are not coplanar their intersection is a segment on the line where the planes meet,
//! and its ends lie on edges; when they are coplanar an edge crossing or a contained edge
//! shows it). Touching counts as intersecting.

use glam::DVec3;
use robust::{Coord, Coord3D, orient2d, orient3d};

/// Whether the closed triangles `t` and `u` share a point (exact).
pub fn triangles_intersect(t: [DVec3; 3], u: [DVec3; 3]) -> bool {
    if strictly_one_side(&t, &u) || strictly_one_side(&u, &t) {
        return false;
    }
    (0..3).any(|i| {
        segment_meets_triangle(t[i], t[(i + 1) % 3], &u)
            || segment_meets_triangle(u[i], u[(i + 1) % 3], &t)
    })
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

/// Whether the closed segment `d e` meets the closed triangle `t` (exact).
pub fn segment_meets_triangle(d: DVec3, e: DVec3, t: &[DVec3; 3]) -> bool {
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

/// The segment and triangle (all in one plane) meet: tested exactly in a coordinate plane
/// onto which their common plane projects one to one.
fn coplanar_segment_meets_triangle(d: DVec3, e: DVec3, t: &[DVec3; 3]) -> bool {
    let drop = projection_axis(d, e, t);
    let p = |q: DVec3| {
        let (x, y) = match drop {
            0 => (q.y, q.z),
            1 => (q.z, q.x),
            _ => (q.x, q.y),
        };
        Coord { x, y }
    };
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
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    (d1 == 0.0 && within_box(c, d, a))
        || (d2 == 0.0 && within_box(c, d, b))
        || (d3 == 0.0 && within_box(a, b, c))
        || (d4 == 0.0 && within_box(a, b, d))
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
}
