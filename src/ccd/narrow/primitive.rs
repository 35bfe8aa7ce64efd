//! The two kinds of CCD query and the function `F(t, u, v)` whose roots are their contacts.

use glam::DVec3;

/// Which pair of elements a query tests; fixes the meaning of the 4 points and of `(u, v)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Primitive {
    /// Points `[p, f0, f1, f2]`: `F = p - (f0 + u (f1 - f0) + v (f2 - f0))`, `u, v >= 0`,
    /// `u + v <= 1`.
    VertexFace,
    /// Points `[a0, a1, b0, b1]`: `F = (a0 + u (a1 - a0)) - (b0 + v (b1 - b0))`,
    /// `(u, v)` in `[0, 1]^2`.
    EdgeEdge,
}

impl Primitive {
    /// Whether the `(u, v)` domain is the triangle `u + v <= 1` (else the unit square).
    pub fn has_triangle_domain(self) -> bool {
        self == Primitive::VertexFace
    }

    /// `F` at the 4 corners `(u, v)` = (0,0), (1,0), (0,1), (1,1) of the unit square, for
    /// the 4 points `x` of one instant (in the order the variants describe).
    pub fn unit_square_corners(self, x: &[DVec3; 4]) -> [DVec3; 4] {
        match self {
            Primitive::VertexFace => {
                let [p, f0, f1, f2] = *x;
                [p - f0, p - f1, p - f2, p - (f1 + f2 - f0)]
            }
            Primitive::EdgeEdge => {
                let [a0, a1, b0, b1] = *x;
                [a0 - b0, a1 - b0, a0 - b1, a1 - b1]
            }
        }
    }
}
