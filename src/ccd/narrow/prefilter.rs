//! Cheap conservative tests that prove a query free of contact before the search.
//!
//! Both are exact up to rounding, and widen their comparisons by a bound on that rounding, so
//! they never reject a pair that touches: a rejection is a proof.
//!
//! - Swept boxes (vertex-face): the point stays in the box of its two positions and the
//!   triangle in the box of its six vertices; boxes apart by more than the minimum separation
//!   along one axis cannot meet. (For edge-edge the search's first box already gives the
//!   exact range of `F`, which is tighter.)
//! - Coplanarity (zero minimum separation): a contact needs the four points coplanar, i.e. a
//!   root in `[0, 1]` of the cubic `det(c1(t), c2(t), c3(t))` whose columns move linearly.
//!   Its Bernstein coefficients are sums of determinants of the start and end columns; when
//!   all have the same strict sign the cubic has no root.

use glam::DVec3;

use super::primitive::Primitive;

/// Relative bound on the rounding of a determinant of differences of the inputs and of a sum
/// of three of them (10 roundings, `10 * 2^-53 = 1.1e-15`), with a safety factor.
const DET_ROUNDING: f64 = 4e-15;

/// Absolute slack for products that underflow into subnormals.
const UNDERFLOW_SLACK: f64 = 1e-300;

/// Relative bound on the rounding of a difference of two coordinates, with a safety factor.
const DIFF_ROUNDING: f64 = 1e-15;

/// Which pre-filters run before the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Prefilters {
    /// Swept-box separation (vertex-face only).
    pub swept_boxes: bool,
    /// Coplanarity-cubic sign test (at zero minimum separation only).
    pub coplanarity: bool,
}

impl Prefilters {
    /// Every pre-filter (the default of [`super::vertex_face_ccd`] and
    /// [`super::edge_edge_ccd`]).
    pub const ALL: Self = Self {
        swept_boxes: true,
        coplanarity: true,
    };

    /// No pre-filter: plain Tight-Inclusion.
    pub const NONE: Self = Self {
        swept_boxes: false,
        coplanarity: false,
    };

    /// Whether an enabled filter proves the query free of contact within `min_separation`.
    pub fn separates(
        &self,
        primitive: Primitive,
        start: &[DVec3; 4],
        end: &[DVec3; 4],
        min_separation: f64,
    ) -> bool {
        (self.swept_boxes
            && primitive == Primitive::VertexFace
            && swept_boxes_apart(start, end, min_separation))
            || (self.coplanarity && min_separation == 0.0 && never_coplanar(start, end))
    }
}

/// Whether the swept box of the point and the one of the triangle are certainly more than
/// `min_separation` apart along some axis.
pub fn swept_boxes_apart(start: &[DVec3; 4], end: &[DVec3; 4], min_separation: f64) -> bool {
    let (point_lo, point_hi) = (start[0].min(end[0]), start[0].max(end[0]));
    let face = start[1..].iter().chain(&end[1..]);
    let face_lo = face.clone().fold(DVec3::INFINITY, |m, p| m.min(*p));
    let face_hi = face.fold(DVec3::NEG_INFINITY, |m, p| m.max(*p));
    (0..3).any(|i| {
        certainly_exceeds(point_lo[i], face_hi[i], min_separation)
            || certainly_exceeds(face_lo[i], point_hi[i], min_separation)
    })
}

/// Whether `a - b > gap` holds exactly, judged from the rounded difference.
fn certainly_exceeds(a: f64, b: f64, gap: f64) -> bool {
    a - b > gap + DIFF_ROUNDING * (a.abs() + b.abs() + gap)
}

/// Whether the four points are certainly never coplanar during `[0, 1]`.
pub fn never_coplanar(start: &[DVec3; 4], end: &[DVec3; 4]) -> bool {
    let (c, d) = (coplanarity_columns(start), coplanarity_columns(end));
    let coefficients = [
        det_sum(&[[c[0], c[1], c[2]]]),
        det_sum(&[[d[0], c[1], c[2]], [c[0], d[1], c[2]], [c[0], c[1], d[2]]]),
        det_sum(&[[c[0], d[1], d[2]], [d[0], c[1], d[2]], [d[0], d[1], c[2]]]),
        det_sum(&[[d[0], d[1], d[2]]]),
    ];
    let certain_sign = |(value, bound): (f64, f64)| {
        if value.abs() > bound {
            value.signum()
        } else {
            0.0
        }
    };
    let signs = coefficients.map(certain_sign);
    signs[0] != 0.0 && signs.iter().all(|&s| s == signs[0])
}

/// Three vectors whose determinant vanishes exactly when the four points are coplanar (for
/// both primitives: `f_k - p`, or `a1 - a0, b0 - a0, b1 - a0`).
fn coplanarity_columns(x: &[DVec3; 4]) -> [DVec3; 3] {
    [x[1] - x[0], x[2] - x[0], x[3] - x[0]]
}

/// The rounded sum of the determinants of `matrices` (as column triples) and a bound on its
/// distance from the exact sum for the exact columns.
fn det_sum(matrices: &[[DVec3; 3]]) -> (f64, f64) {
    let (value, permanent) = matrices.iter().fold((0.0, 0.0), |(v, p), [a, b, c]| {
        (
            v + a.dot(b.cross(*c)),
            p + a.abs().dot(abs_cross(b.abs(), c.abs())),
        )
    });
    (value, DET_ROUNDING * permanent + UNDERFLOW_SLACK)
}

/// The cross product with every minus turned into a plus (for non-negative inputs).
fn abs_cross(b: DVec3, c: DVec3) -> DVec3 {
    DVec3::new(
        b.y * c.z + b.z * c.y,
        b.z * c.x + b.x * c.z,
        b.x * c.y + b.y * c.x,
    )
}
