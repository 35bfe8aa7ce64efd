//! A filtered triangle-triangle test that agrees with the exact one ([`super::exact`]) on every
//! input, and decides most pairs in plain double precision.
//!
//! Each triangle's plane (a corner, the normal and the weights of an error bound) is computed
//! once. The side of a point is `n · (p − o)` evaluated in `f64`; with a forward error bound it
//! is *certain* when the value is farther from zero than the bound, and then it is the sign of
//! the exact `orient3d`. A pair is rejected when one triangle lies certainly strictly on one
//! side of the other's plane. When all six sides are certain and each triangle straddles the
//! other's plane, the two segments in which they cross each other's plane are compared along
//! the common line with two exact `orient3d` (Guigue and Devillers, "Fast and robust
//! triangle-triangle overlap test using orientation predicates", 2003). Anything else (a
//! corner within the bound of a plane: touching, coplanar, degenerate) goes to the exact test.
//!
//! The bound: every term of `n · (p − o)` expanded in the exact differences of the inputs
//! carries at most 8 rounding errors (three differences, two products, the subtraction in the
//! cross product, two sums), so without underflow the error is at most `γ₈ Σ|terms|` with
//! `γ₈ ≈ 8u` (`u = 2⁻⁵³`); `Σ|terms|` is `w · |p − o|` with `w` from the cross product's
//! partial products, and `RELATIVE_BOUND` (`32u`) covers `γ₈` and the rounding of the bound
//! itself with room to spare. Underflowed products add an absolute error of at most a few
//! `2⁻¹⁰⁷⁵` each, magnified by at most the largest difference: [`FilterScale`] adds
//! `2⁻¹⁰²⁰ (1 + M)` for coordinates of magnitude at most `M`, and turns the filter off when
//! `M > 10⁹⁰` (just under `2³⁰⁰`: products of three differences could overflow) or is not
//! finite.

use glam::DVec3;

use super::exact::{orient, triangles_intersect};
use crate::ccd::broad::Aabb;

/// Relative error bound of a side value: `16 ε = 32u`, four times `γ₈`.
const RELATIVE_BOUND: f64 = 16.0 * f64::EPSILON;

/// Largest coordinate magnitude for which the filter is used (above, everything is exact).
const LARGEST_FILTERED: f64 = 1e90; // just under 2³⁰⁰ ≈ 2.04e90

/// The absolute part of the side bound for one set of points, or the filter turned off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterScale {
    /// Added to every side bound (infinite: no side is ever certain).
    slack: f64,
}

impl FilterScale {
    /// The scale for triangles with corners in `bounds` (NaN corners are never certain).
    pub fn of_bounds(bounds: &Aabb) -> Self {
        Self::of_magnitude(bounds.min.abs().max(bounds.max.abs()).max_element())
    }

    /// The scale for coordinates of magnitude at most `largest`.
    fn of_magnitude(largest: f64) -> Self {
        // NaN fails the comparison too.
        let slack = if largest <= LARGEST_FILTERED {
            (1.0 + largest) * 2f64.powi(-1020)
        } else {
            f64::INFINITY
        };
        Self { slack }
    }
}

/// The plane of a triangle, with what bounds the error of a side value.
#[derive(Clone, Copy, Debug)]
pub struct Plane {
    /// The first corner.
    origin: DVec3,
    /// `(b − a) × (c − a)`, as computed.
    normal: DVec3,
    /// Per axis, the sum of the magnitudes of the two products of that normal component.
    weights: DVec3,
}

impl Plane {
    /// The plane of triangle `t`.
    pub fn new(t: &[DVec3; 3]) -> Self {
        let (e, f) = (t[1] - t[0], t[2] - t[0]);
        let products = |i: usize, j: usize| (e[i] * f[j]).abs() + (e[j] * f[i]).abs();
        Self {
            origin: t[0],
            normal: e.cross(f),
            weights: DVec3::new(products(1, 2), products(2, 0), products(0, 1)),
        }
    }

    /// The sign of the exact `orient3d` of the triangle's corners and `p` when the filter is
    /// sure of it (`1` or `-1`), else `0`.
    fn side(&self, p: DVec3, scale: FilterScale) -> i8 {
        let d = p - self.origin;
        // orient3d(a, b, c, p) = −(b − a) × (c − a) · (p − a).
        let value = -self.normal.dot(d);
        let bound = RELATIVE_BOUND * self.weights.dot(d.abs()) + scale.slack;
        if value > bound {
            1
        } else if value < -bound {
            -1
        } else {
            0
        }
    }

    /// The certain sides of the corners of `t` (see [`Plane::side`]).
    fn sides(&self, [a, b, c]: &[DVec3; 3], scale: FilterScale) -> [i8; 3] {
        [
            self.side(*a, scale),
            self.side(*b, scale),
            self.side(*c, scale),
        ]
    }
}

/// Whether the closed triangles share a point, deciding the clear cases in floating point
/// (`scale` from [`FilterScale::of_bounds`] of a box holding the corners): the answer of
/// [`triangles_intersect`] on pairs whose boxes overlap, and false on the others (which
/// cannot share a point).
pub fn filtered_triangles_intersect(t: &[DVec3; 3], u: &[DVec3; 3], scale: FilterScale) -> bool {
    let of_u = Plane::new(t).sides(u, scale);
    if strictly_one_side(of_u) {
        return false;
    }
    // Most pairs are settled above: the second plane is made only when needed.
    let of_t = Plane::new(u).sides(t, scale);
    if strictly_one_side(of_t) {
        return false;
    }
    if of_t.contains(&0) || of_u.contains(&0) {
        let boxes_overlap = Aabb::of_points(*t).overlaps(&Aabb::of_points(*u));
        return boxes_overlap && triangles_intersect(*t, *u);
    }
    straddling_triangles_intersect(*t, of_t, *u, of_u)
}

/// Whether the three (certain) sides are one and the same.
fn strictly_one_side(s: [i8; 3]) -> bool {
    s[0] != 0 && s[0] == s[1] && s[1] == s[2]
}

/// The corner alone on its side (the sides are nonzero and not all equal).
fn lone_corner(s: [i8; 3]) -> usize {
    if s[0] == s[1] {
        2
    } else if s[0] == s[2] {
        1
    } else {
        0
    }
}

/// Guigue and Devillers' test for two triangles that each cross the other's plane, no corner
/// on a plane (`of_t`: the sides of `t`'s corners against `u`'s plane; `of_u` the converse).
/// With `p1` the corner of `t` alone on its side of `u`'s plane, above it, and `q1` that of
/// `u`, above `t`'s plane (cyclic rotations keep a plane's orientation, swapping the other two
/// corners flips it), the segments in which each triangle crosses the other's plane overlap
/// iff `orient3d(p1, p2, q1, q2) ≤ 0` and `orient3d(p1, p3, q3, q1) ≤ 0`.
fn straddling_triangles_intersect(
    t: [DVec3; 3],
    of_t: [i8; 3],
    u: [DVec3; 3],
    of_u: [i8; 3],
) -> bool {
    let (i, j) = (lone_corner(of_t), lone_corner(of_u));
    let (p1, mut p2, mut p3) = (t[i], t[(i + 1) % 3], t[(i + 2) % 3]);
    let (q1, mut q2, mut q3) = (u[j], u[(j + 1) % 3], u[(j + 2) % 3]);
    if of_t[i] < 0 {
        std::mem::swap(&mut q2, &mut q3);
    }
    if of_u[j] < 0 {
        std::mem::swap(&mut p2, &mut p3);
    }
    orient(p1, p2, q1, q2) <= 0.0 && orient(p1, p3, q3, q1) <= 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Lcg;

    fn agree(t: [DVec3; 3], u: [DVec3; 3], scale: FilterScale) -> bool {
        let fast = filtered_triangles_intersect(&t, &u, scale);
        let boxes_overlap = Aabb::of_points(t).overlaps(&Aabb::of_points(u));
        fast == (boxes_overlap && triangles_intersect(t, u))
    }

    #[test]
    fn certain_sides_are_the_exact_signs() {
        let t = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let plane = Plane::new(&t);
        let scale = FilterScale::of_magnitude(1.0);
        for z in [1.0, -1.0, 1e-300, -1e-300, 1e-310, 0.0] {
            let p = DVec3::new(0.3, 0.3, z);
            let exact = orient(t[0], t[1], t[2], p).signum();
            let side = plane.side(p, scale);
            assert!(side == 0 || f64::from(side) == exact, "z = {z}");
        }
        assert_eq!(plane.side(DVec3::new(0.3, 0.3, 1e-310), scale), 0);
        assert_ne!(plane.side(DVec3::new(0.3, 0.3, 1e-3), scale), 0);
    }

    #[test]
    fn huge_coordinates_turn_the_filter_off() {
        assert_eq!(FilterScale::of_magnitude(1e100).slack, f64::INFINITY);
        assert_eq!(FilterScale::of_magnitude(f64::NAN).slack, f64::INFINITY);
        assert!(FilterScale::of_magnitude(1e90).slack.is_finite());
    }

    #[test]
    fn agrees_with_the_exact_test_on_random_pairs() {
        let mut rng = Lcg(1);
        let mut unit = || rng.unit();
        let scale = FilterScale::of_magnitude(2.0);
        let mut hits = 0;
        for _ in 0..200_000 {
            let mut point = || DVec3::new(unit(), unit(), unit());
            let t = [point(), point(), point()];
            let u = [point(), point(), point()];
            assert!(agree(t, u, scale), "{t:?} {u:?}");
            hits += usize::from(triangles_intersect(t, u));
        }
        assert!(hits > 10_000, "{hits}");
    }
}
