//! The inclusion function: the exact range of the multilinear `F(t, u, v)` over a box of
//! parameters from its 8 corners, evaluated in floating point in the fixed operation order the
//! numerical filter of [`super::filter`] was derived for (no FMA, no reordering).

use glam::{BVec3, DVec2, DVec3};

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
        let slices = Slices::new(self, b.lo.x, b.hi.x);
        let mut lo = DVec3::ZERO;
        let mut hi = DVec3::ZERO;
        for axis in 0..3 {
            (lo[axis], hi[axis]) = slices.axis_range(axis, b);
        }
        (lo, hi)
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

/// The per-axis quantities of the 4 points at the two ends `t0 < t1` of a time interval, in
/// lanes `(x, y) = (t0, t1)` so that both time slices go through the same (vectorisable)
/// operations: `q[axis]` holds, for vertex-face, `[p, f0, f1 - f0, f2 - f0]`, for edge-edge
/// `[a0, a1 - a0, b0, b1 - b0]`, each point evaluated as `d * t + x0` (the operation order of
/// [`Motion::at`]). Every lane runs the same IEEE operations in the same order as the
/// straightforward evaluation, so the corners are bit-identical to it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Slices {
    primitive: Primitive,
    /// Bits of `t0` and `t1`, the key of the cache in [`Inclusion`].
    t_bits: [u64; 2],
    q: [[DVec2; 4]; 3],
}

impl Slices {
    /// The quantities of `motion` at `t0` (lane x) and `t1` (lane y).
    #[inline(always)]
    fn new(motion: &Motion, t0: f64, t1: f64) -> Self {
        let t = DVec2::new(t0, t1);
        Self {
            primitive: motion.primitive,
            t_bits: [t0.to_bits(), t1.to_bits()],
            q: [
                Self::axis_quantities(motion, 0, t),
                Self::axis_quantities(motion, 1, t),
                Self::axis_quantities(motion, 2, t),
            ],
        }
    }

    /// The 4 quantities of coordinate `axis` at the two times `t`.
    #[inline(always)]
    fn axis_quantities(motion: &Motion, axis: usize, t: DVec2) -> [DVec2; 4] {
        let (x, d) = (&motion.start, &motion.displacement);
        let point = |k: usize| DVec2::splat(d[k][axis]) * t + DVec2::splat(x[k][axis]);
        let (x0, x1, x2, x3) = (point(0), point(1), point(2), point(3));
        match motion.primitive {
            Primitive::VertexFace => [x0, x1, x2 - x1, x3 - x1],
            Primitive::EdgeEdge => [x0, x1 - x0, x2, x3 - x2],
        }
    }

    /// Minimum and maximum of coordinate `axis` of `F` over the 8 corners of `b` (whose time
    /// interval must be the one of these slices), reduced in the order
    /// `min(min(min(a0, a1), min(a2, a3)), min(min(c0, c1), min(c2, c3)))` over the corners
    /// `a` at `t0` and `c` at `t1`.
    #[inline(always)]
    fn axis_range(&self, axis: usize, b: &ParamBox) -> (f64, f64) {
        let (u0, u1, v0, v1) = (
            DVec2::splat(b.lo.y),
            DVec2::splat(b.hi.y),
            DVec2::splat(b.lo.z),
            DVec2::splat(b.hi.z),
        );
        let [q0, q1, q2, q3] = self.q[axis];
        let corners = match self.primitive {
            Primitive::VertexFace => {
                // F = p - ((f1 - f0) u + (f2 - f0) v + f0).
                let (p, f0, e1, e2) = (q0, q1, q2, q3);
                let (eu0, eu1, ev0, ev1) = (e1 * u0, e1 * u1, e2 * v0, e2 * v1);
                [
                    p - (eu0 + ev0 + f0),
                    p - (eu1 + ev0 + f0),
                    p - (eu0 + ev1 + f0),
                    p - (eu1 + ev1 + f0),
                ]
            }
            Primitive::EdgeEdge => {
                // F = ((a1 - a0) u + a0) - ((b1 - b0) v + b0).
                let (a0, ea, b0, eb) = (q0, q1, q2, q3);
                let (va0, va1) = (ea * u0 + a0, ea * u1 + a0);
                let (vb0, vb1) = (eb * v0 + b0, eb * v1 + b0);
                [va0 - vb0, va1 - vb0, va0 - vb1, va1 - vb1]
            }
        };
        let [c0, c1, c2, c3] = corners;
        let lo = c0.min(c1).min(c2.min(c3));
        let hi = c0.max(c1).max(c2.max(c3));
        (lo.x.min(lo.y), hi.x.max(hi.y))
    }
}

/// The inclusion test of one search: [`Motion::test`] with the time slices of the last box
/// kept, since consecutive boxes often share their time interval (every split along `u` or
/// `v`), and with the axes tested one at a time so that a box excluded by one coordinate does
/// not evaluate the others. Its answers are those of [`Motion::test`].
#[derive(Clone, Copy, Debug)]
pub(super) struct Inclusion {
    motion: Motion,
    slices: Slices,
}

impl Inclusion {
    /// The test of `motion` (starting with the slices of the unit time interval).
    pub(super) fn new(motion: Motion) -> Self {
        Self {
            slices: Slices::new(&motion, 0.0, 1.0),
            motion,
        }
    }

    /// [`Motion::test`] of `b`, or `None` when its range excludes 0 (then `box_in` and
    /// `true_tol` are not computed).
    #[inline]
    pub(super) fn test(&mut self, b: &ParamBox, slack: DVec3) -> Option<BoxTest> {
        let t_bits = [b.lo.x.to_bits(), b.hi.x.to_bits()];
        if self.slices.t_bits != t_bits {
            self.slices = Slices::new(&self.motion, b.lo.x, b.hi.x);
        }
        let mut lo = DVec3::ZERO;
        let mut hi = DVec3::ZERO;
        for axis in 0..3 {
            let (l, h) = self.slices.axis_range(axis, b);
            if l > slack[axis] || h < -slack[axis] {
                return None;
            }
            (lo[axis], hi[axis]) = (l, h);
        }
        Some(BoxTest {
            zero_in: true,
            box_in: (lo.cmpge(-slack) & hi.cmple(slack)).all(),
            true_tol: hi - lo,
        })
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
    use crate::test_rng::Lcg;

    /// The straightforward evaluation the filter was derived for (the code before the
    /// vectorised one): the corners of each time slice from `Motion::at`, as `DVec3`s.
    fn reference_corners(m: &Motion, t: f64, b: &ParamBox) -> [DVec3; 4] {
        let [x0, x1, x2, x3] = m.at(t);
        let (u0, u1, v0, v1) = (b.lo.y, b.hi.y, b.lo.z, b.hi.z);
        match m.primitive {
            Primitive::VertexFace => {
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
                let (ea, eb) = (x1 - x0, x3 - x2);
                let (va0, va1) = (ea * u0 + x0, ea * u1 + x0);
                let (vb0, vb1) = (eb * v0 + x2, eb * v1 + x2);
                [va0 - vb0, va1 - vb0, va0 - vb1, va1 - vb1]
            }
        }
    }

    fn reference_range(m: &Motion, b: &ParamBox) -> (DVec3, DVec3) {
        let a = reference_corners(m, b.lo.x, b);
        let c = reference_corners(m, b.hi.x, b);
        let lo = a[0].min(a[1]).min(a[2].min(a[3]));
        let lo = lo.min(c[0].min(c[1]).min(c[2].min(c[3])));
        let hi = a[0].max(a[1]).max(a[2].max(a[3]));
        let hi = hi.max(c[0].max(c[1]).max(c[2].max(c[3])));
        (lo, hi)
    }

    fn reference_test(m: &Motion, b: &ParamBox, slack: DVec3) -> BoxTest {
        let (lo, hi) = reference_range(m, b);
        BoxTest {
            zero_in: !(lo.cmpgt(slack) | hi.cmplt(-slack)).any(),
            box_in: (lo.cmpge(-slack) & hi.cmple(slack)).all(),
            true_tol: hi - lo,
        }
    }

    /// Same bits (any NaN equals any NaN: no answer depends on a NaN's payload).
    fn same_bits(a: DVec3, b: DVec3) -> bool {
        (0..3).all(|i| a[i].to_bits() == b[i].to_bits() || (a[i].is_nan() && b[i].is_nan()))
    }

    /// A coordinate of one of several magnitudes, sometimes exactly 0 or a huge value that
    /// overflows in the evaluation.
    fn coordinate(rng: &mut Lcg) -> f64 {
        let scale = [1.0, 1e-3, 1e3, 1e-12, 1e150, 1e308][rng.below(6) as usize];
        match rng.below(16) {
            0 => 0.0,
            1 => -scale,
            _ => (2.0 * rng.unit() - 1.0) * scale,
        }
    }

    fn random_motion(rng: &mut Lcg) -> Motion {
        let primitive = [Primitive::VertexFace, Primitive::EdgeEdge][rng.below(2) as usize];
        let mut point = || DVec3::new(coordinate(rng), coordinate(rng), coordinate(rng));
        let start: [DVec3; 4] = std::array::from_fn(|_| point());
        let end: [DVec3; 4] = std::array::from_fn(|_| point());
        Motion::new(primitive, &start, &end)
    }

    /// A box reached by random bisections of the unit box (dyadic ends, as in the search).
    fn random_box(rng: &mut Lcg) -> ParamBox {
        let mut b = ParamBox::UNIT;
        for _ in 0..rng.below(40) {
            let Some((low, high)) = b.bisect(rng.below(3) as usize) else {
                break;
            };
            b = if rng.below(2) == 0 { low } else { high };
        }
        b
    }

    #[test]
    fn vectorised_range_and_cached_test_have_the_bits_of_the_reference() {
        let mut rng = Lcg(0x5eed_1c0de);
        for _ in 0..3000 {
            let m = random_motion(&mut rng);
            let mut inclusion = Inclusion::new(m);
            let mut b = random_box(&mut rng);
            for _ in 0..20 {
                // Often the same time interval as the previous box (the cache's case).
                if rng.below(2) == 0 {
                    let next = random_box(&mut rng);
                    b.lo.y = next.lo.y;
                    b.hi.y = next.hi.y;
                    b.lo.z = next.lo.z;
                    b.hi.z = next.hi.z;
                } else {
                    b = random_box(&mut rng);
                }
                let (lo, hi) = m.range(&b);
                let (ref_lo, ref_hi) = reference_range(&m, &b);
                assert!(
                    same_bits(lo, ref_lo) && same_bits(hi, ref_hi),
                    "{m:?} {b:?}"
                );
                let slack = DVec3::splat([0.0, 1e-15, 1e-4, 1.0][rng.below(4) as usize]);
                let reference = reference_test(&m, &b, slack);
                let public = m.test(&b, slack);
                assert_eq!(public.zero_in, reference.zero_in);
                assert_eq!(public.box_in, reference.box_in);
                assert!(same_bits(public.true_tol, reference.true_tol));
                match inclusion.test(&b, slack) {
                    None => assert!(!reference.zero_in, "{m:?} {b:?}"),
                    Some(test) => {
                        assert!(reference.zero_in && test.zero_in, "{m:?} {b:?}");
                        assert_eq!(test.box_in, reference.box_in, "{m:?} {b:?}");
                        assert!(same_bits(test.true_tol, reference.true_tol));
                    }
                }
            }
        }
    }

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
