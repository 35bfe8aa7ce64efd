//! The inclusion function: the exact range of the multilinear `F(t, u, v)` over a box of
//! parameters from its 8 corners, evaluated in floating point in the fixed operation order the
//! numerical filter of [`super::filter`] was derived for (no FMA, no reordering).

use glam::{BVec3, DVec3};

use super::primitive::Primitive;

/// A closed box `[t] x [u] x [v]` of parameters, each interval `[lo, hi]` with dyadic ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamBox {
    /// Lower corner `(t, u, v)`.
    pub lo: DVec3,
    /// Upper corner `(t, u, v)`.
    pub hi: DVec3,
}

impl ParamBox {
    /// The whole domain `[0, 1]^3`.
    pub const UNIT: Self = Self {
        lo: DVec3::ZERO,
        hi: DVec3::ONE,
    };

    /// Widths of the three intervals (exact for dyadic ends).
    pub fn widths(&self) -> DVec3 {
        self.hi - self.lo
    }

    /// Lower end of the time interval.
    pub fn t_lower(&self) -> f64 {
        self.lo.x
    }

    /// The two halves along `axis` (0 = t, 1 = u, 2 = v), lower half first; `None` when the
    /// midpoint is no longer strictly inside (the interval cannot be bisected in f64).
    pub fn bisect(&self, axis: usize) -> Option<(Self, Self)> {
        let (lo, hi) = (self.lo[axis], self.hi[axis]);
        let mid = 0.5 * (lo + hi);
        if !(lo < mid && mid < hi) {
            return None;
        }
        let (mut low, mut high) = (*self, *self);
        low.hi[axis] = mid;
        high.lo[axis] = mid;
        Some((low, high))
    }
}

/// The 8 points of a query with their displacements precomputed: `x(t) = d * t + x0`, the
/// operation order of the filter's error analysis (`d = x1 - x0` is the same for every `t`).
#[derive(Clone, Copy, Debug)]
pub struct Motion {
    /// Which function `F` the points define.
    pub primitive: Primitive,
    start: [DVec3; 4],
    displacement: [DVec3; 4],
}

impl Motion {
    /// The motion from `start` (t = 0) to `end` (t = 1).
    pub fn new(primitive: Primitive, start: &[DVec3; 4], end: &[DVec3; 4]) -> Self {
        Self {
            primitive,
            start: *start,
            displacement: std::array::from_fn(|k| end[k] - start[k]),
        }
    }

    /// The 4 points at time `t`.
    #[inline]
    pub fn at(&self, t: f64) -> [DVec3; 4] {
        let (x, d) = (&self.start, &self.displacement);
        [
            d[0] * t + x[0],
            d[1] * t + x[1],
            d[2] * t + x[2],
            d[3] * t + x[3],
        ]
    }

    /// Componentwise minimum and maximum of `F` over the 8 corners of `b`: the exact range of
    /// `F` over `b` up to the rounding bounded by the filter.
    #[inline]
    pub fn range(&self, b: &ParamBox) -> (DVec3, DVec3) {
        let a = self.corners_at(b.lo.x, b);
        let c = self.corners_at(b.hi.x, b);
        let lo = a[0].min(a[1]).min(a[2].min(a[3]));
        let lo = lo.min(c[0].min(c[1]).min(c[2].min(c[3])));
        let hi = a[0].max(a[1]).max(a[2].max(a[3]));
        let hi = hi.max(c[0].max(c[1]).max(c[2].max(c[3])));
        (lo, hi)
    }

    /// `F` at the 4 `(u, v)` corners `(lo, lo), (hi, lo), (lo, hi), (hi, hi)` of `b` at time
    /// `t`, in the operation order of the filter's error analysis.
    #[inline]
    fn corners_at(&self, t: f64, b: &ParamBox) -> [DVec3; 4] {
        let [x0, x1, x2, x3] = self.at(t);
        let (u0, u1, v0, v1) = (b.lo.y, b.hi.y, b.lo.z, b.hi.z);
        match self.primitive {
            Primitive::VertexFace => {
                // x0 = p, x1..x3 = f0..f2: F = p - ((f1 - f0) u + (f2 - f0) v + f0).
                let (e1, e2) = (x2 - x1, x3 - x1);
                let (eu0, eu1, ev0, ev1) = (e1 * u0, e1 * u1, e2 * v0, e2 * v1);
                [
                    x0 - (eu0 + ev0 + x1),
                    x0 - (eu1 + ev0 + x1),
                    x0 - (eu0 + ev1 + x1),
                    x0 - (eu1 + ev1 + x1),
                ]
            }
            Primitive::EdgeEdge => {
                // F = ((a1 - a0) u + a0) - ((b1 - b0) v + b0).
                let (ea, eb) = (x1 - x0, x3 - x2);
                let (va0, va1) = (ea * u0 + x0, ea * u1 + x0);
                let (vb0, vb1) = (eb * v0 + x2, eb * v1 + x2);
                [va0 - vb0, va1 - vb0, va0 - vb1, va1 - vb1]
            }
        }
    }

    /// The inclusion test of `b` with per-axis slack `slack = eps + min_separation`.
    #[inline]
    pub fn test(&self, b: &ParamBox, slack: DVec3) -> BoxTest {
        let (lo, hi) = self.range(b);
        BoxTest {
            zero_in: !(lo.cmpgt(slack) | hi.cmplt(-slack)).any(),
            box_in: (lo.cmpge(-slack) & hi.cmple(slack)).all(),
            true_tol: hi - lo,
        }
    }
}

/// Outcome of the inclusion test of one box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxTest {
    /// The widened range of every coordinate of `F` contains 0: the box may hold a contact.
    pub zero_in: bool,
    /// The whole widened range lies within the slack: every point of the box is a contact.
    pub box_in: bool,
    /// Co-domain widths `max - min` per coordinate.
    pub true_tol: DVec3,
}

impl BoxTest {
    /// Whether every co-domain width is at most `tolerance`.
    pub fn within(&self, tolerance: f64) -> bool {
        self.true_tol.cmple(DVec3::splat(tolerance)).all()
    }
}

/// Whether every component of `a` is at most the one of `b`.
pub fn all_le(a: DVec3, b: DVec3) -> bool {
    a.cmple(b) == BVec3::TRUE
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motion() -> Motion {
        let start = [DVec3::new(0.2, 0.3, 1.0), DVec3::ZERO, DVec3::X, DVec3::Y];
        let mut end = start;
        end[0].z = -1.0;
        Motion::new(Primitive::VertexFace, &start, &end)
    }

    #[test]
    fn range_contains_f_at_interior_points() {
        let m = motion();
        let b = ParamBox {
            lo: DVec3::new(0.25, 0.0, 0.5),
            hi: DVec3::new(0.75, 0.5, 1.0),
        };
        let (lo, hi) = m.range(&b);
        for (t, u, v) in [(0.3, 0.1, 0.6), (0.5, 0.25, 0.75), (0.7, 0.4, 0.9)] {
            let [p, f0, f1, f2] = m.at(t);
            let f = p - (f0 + u * (f1 - f0) + v * (f2 - f0));
            assert!(all_le(lo, f) && all_le(f, hi), "{f} not in [{lo}, {hi}]");
        }
    }

    #[test]
    fn a_box_around_the_contact_contains_zero_and_a_far_one_does_not() {
        let m = motion();
        let slack = DVec3::splat(1e-15);
        let near = ParamBox {
            lo: DVec3::new(0.5, 0.0, 0.25),
            hi: DVec3::new(0.5625, 0.25, 0.5),
        };
        assert!(m.test(&near, slack).zero_in);
        let early = ParamBox {
            lo: DVec3::ZERO,
            hi: DVec3::new(0.25, 1.0, 1.0),
        };
        assert!(!m.test(&early, slack).zero_in);
    }

    #[test]
    fn bisection_is_exact_and_stops_when_the_interval_is_one_ulp_wide() {
        let (a, b) = ParamBox::UNIT.bisect(1).unwrap();
        assert_eq!((a.hi.y, b.lo.y), (0.5, 0.5));
        let mut thin = ParamBox::UNIT;
        thin.lo.x = 1.0 - f64::EPSILON / 2.0;
        assert!(thin.bisect(0).is_none());
    }
}
