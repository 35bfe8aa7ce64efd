//! Extents along the six face-diagonal directions, the second test of the broad phase.
//!
//! An axis-aligned box is loose around a segment that runs diagonally: a vertex path of
//! length `L` along `(1, 1, 0)` fills a box `L / sqrt(2)` wide on two axes. Fingers curling
//! into a fist move that way, and two such boxes overlap far more often than the paths come
//! near each other. The extents along `x + y`, `y + z`, `z + x`, `x - y`, `y - z` and `z - x`
//! (with the three axes, the 18-sided bounding volume of the elements' start and end
//! corners) cut those pairs for a few comparisons each. At MakeHuman's fists (subdiv1,
//! t = 9 s) they take the main sweep's candidates from 234,832 to 114,814, and its live
//! pairs (those the sweep's distance bounds could not prove apart for good) from 77,144 to
//! 64,795.
//!
//! Why it is sound for the broad phase's margin: every position an element takes during a
//! linear motion is a convex combination of its corners' start and end positions, so its
//! height along any fixed direction stays within theirs. Two points within an L-infinity
//! distance `s` of each other differ by at most `2 s` along a direction whose coordinates
//! are two of `±1` and a zero (its L1 norm is 2). So where the boxes are grown by `m` on every
//! side (two elements within `2 m`), the diagonal extents are grown by `2 m`.

use glam::DVec3;

use crate::ccd::broad::Aabb;

/// Relative outward rounding of a computed sum or difference: each is within half an ulp
/// of the exact value, which this covers with a margin of two.
const ROUNDING: f64 = f64::EPSILON;

/// The extents of some points along the six face diagonals: a box over the sums
/// `(x + y, y + z, z + x)` and one over the differences `(x - y, y - z, z - x)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiagonalBox {
    /// Extents of `(x + y, y + z, z + x)`.
    pub sums: Aabb,
    /// Extents of `(x - y, y - z, z - x)`.
    pub differences: Aabb,
}

impl DiagonalBox {
    /// The empty extents (the identity of [`DiagonalBox::union`]).
    pub const EMPTY: Self = Self {
        sums: Aabb::EMPTY,
        differences: Aabb::EMPTY,
    };

    /// The extents of `points` (so of their convex hull), rounded outward so that they hold
    /// the exact sums and differences. The rounding is monotone, so the extents of a union of
    /// point sets are the [`union`](Self::union) of theirs, bit for bit.
    #[inline]
    pub fn of_points(points: impl IntoIterator<Item = DVec3>) -> Self {
        let sums = |p: DVec3| DVec3::new(p.x + p.y, p.y + p.z, p.z + p.x);
        let differences = |p: DVec3| DVec3::new(p.x - p.y, p.y - p.z, p.z - p.x);
        let exact = points.into_iter().fold(Self::EMPTY, |d, p| Self {
            sums: d.sums.union(&Aabb::of_points([sums(p)])),
            differences: d.differences.union(&Aabb::of_points([differences(p)])),
        });
        Self {
            sums: outward(exact.sums),
            differences: outward(exact.differences),
        }
    }

    /// The extents grown to what two elements within an L-infinity distance of `2 margin`
    /// can share: by `2 margin` along each diagonal (see the module documentation).
    #[inline]
    pub fn inflated(&self, margin: f64) -> Self {
        Self {
            sums: self.sums.inflated(2.0 * margin),
            differences: self.differences.inflated(2.0 * margin),
        }
    }

    /// The smallest extents holding both.
    #[inline]
    pub fn union(&self, other: &Self) -> Self {
        Self {
            sums: self.sums.union(&other.sums),
            differences: self.differences.union(&other.differences),
        }
    }

    /// Whether the (closed) extents overlap along all six diagonals.
    #[inline]
    pub fn overlaps(&self, other: &Self) -> bool {
        self.sums.overlaps(&other.sums) && self.differences.overlaps(&other.differences)
    }
}

/// A box of computed coordinates, each bound moved outward by its rounding bound.
#[inline]
fn outward(b: Aabb) -> Aabb {
    Aabb {
        min: b.min - b.min.abs() * ROUNDING,
        max: b.max + b.max.abs() * ROUNDING,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Lcg;

    /// The extents of a segment, grown as the broad phase grows them.
    fn swept(start: DVec3, end: DVec3, margin: f64) -> DiagonalBox {
        DiagonalBox::of_points([start, end]).inflated(margin)
    }

    #[test]
    fn points_within_twice_the_margin_always_overlap() {
        let mut rng = Lcg(11);
        let mut in_unit_cube = || DVec3::new(rng.unit(), rng.unit(), rng.unit());
        for _ in 0..20_000 {
            let margin = in_unit_cube().x * 0.1;
            let p = in_unit_cube() * 20.0 - DVec3::splat(10.0);
            // A point at L-infinity distance at most 2 * margin, often exactly on a corner.
            let offset = (in_unit_cube() * 2.0 - DVec3::ONE)
                .map(|c| if c.abs() > 0.5 { c.signum() } else { c });
            let q = p + offset * 2.0 * margin;
            if (q - p).abs().max_element() > 2.0 * margin {
                continue; // rounded beyond the margin
            }
            assert!(
                swept(p, p, margin).overlaps(&swept(q, q, margin)),
                "{p} {q} {margin}"
            );
        }
    }

    #[test]
    fn moving_elements_that_come_within_twice_the_margin_overlap() {
        // A moving triangle and a moving segment (each corner on its own straight path);
        // whenever sampled points of the two, at a sampled time, are within an L-infinity
        // distance of 2 margin, the swept extents must overlap.
        let mut rng = Lcg(5);
        let mut unit = move || rng.unit();
        let (mut close_calls, mut cut) = (0, 0);
        for _ in 0..3000 {
            let margin = 0.02 + 0.1 * unit();
            let mut point = |scale: f64| (DVec3::new(unit(), unit(), unit()) - 0.5) * scale;
            // Small elements a little apart, each moving by up to its own size.
            let (centre, shift) = (point(1.0), point(0.6));
            let mut corner = |at: DVec3| {
                let start = at + point(0.3);
                [start, start + shift + point(0.3)]
            };
            let triangle: [[DVec3; 2]; 3] = std::array::from_fn(|_| corner(DVec3::ZERO));
            let segment: [[DVec3; 2]; 2] = std::array::from_fn(|_| corner(centre));
            let swept = |corners: &[[DVec3; 2]]| {
                DiagonalBox::of_points(corners.iter().flatten().copied()).inflated(margin)
            };
            let overlap = swept(&triangle).overlaps(&swept(&segment));
            cut += usize::from(!overlap);
            let at = |[a, b]: [DVec3; 2], t: f64| a.lerp(b, t);
            for step in 0..=8 {
                let t = f64::from(step) / 8.0;
                for (u, v, w) in [(0.2, 0.3, 0.7), (0.6, 0.1, 0.0), (1.0, 0.0, 0.5)] {
                    let on_triangle = at(triangle[0], t) * (1.0 - u - v)
                        + at(triangle[1], t) * u
                        + at(triangle[2], t) * v;
                    let on_segment = at(segment[0], t).lerp(at(segment[1], t), w);
                    let near = (on_triangle - on_segment).abs().max_element() <= 2.0 * margin;
                    close_calls += usize::from(near);
                    assert!(!near || overlap, "a close pair cut at t = {t}");
                }
            }
        }
        // Both kinds of case occur: close samples, and pairs the extents cut.
        assert!(
            close_calls > 1000 && cut > 1000,
            "{close_calls} close, {cut} cut"
        );
    }

    #[test]
    fn parallel_diagonal_paths_are_apart_though_their_boxes_overlap() {
        // Two paths along (1, 1, 0), 0.5 apart across the diagonal.
        let (a0, a1) = (DVec3::ZERO, DVec3::new(1.0, 1.0, 0.0));
        let shift = DVec3::new(0.5, -0.5, 0.0) / 2f64.sqrt();
        let (b0, b1) = (a0 + shift, a1 + shift);
        let margin = 0.05;
        let boxes = [Aabb::of_points([a0, a1]), Aabb::of_points([b0, b1])];
        assert!(
            boxes[0]
                .inflated(margin)
                .overlaps(&boxes[1].inflated(margin))
        );
        assert!(!swept(a0, a1, margin).overlaps(&swept(b0, b1, margin)));
        // At a distance of 2 margin across the diagonal (L-infinity sqrt(2) margin), they
        // overlap again.
        let near = shift * (2.0 * margin / 0.5);
        assert!(swept(a0, a1, margin).overlaps(&swept(a0 + near, a1 + near, margin)));
    }

    #[test]
    fn a_union_holds_both_and_the_rounding_holds_the_exact_value() {
        let points = [
            DVec3::new(0.1, 0.2, 0.3),
            DVec3::new(1.0, -2.0, 0.5),
            DVec3::new(-3.0, 0.7, 0.3),
            DVec3::new(0.1, 0.1, 0.1),
        ];
        let a = DiagonalBox::of_points(points[..2].iter().copied());
        let b = DiagonalBox::of_points(points[2..].iter().copied());
        assert_eq!(a.union(&b), DiagonalBox::of_points(points));
        // 0.1 + 0.2 rounds up to 0.30000000000000004; the exact sum of the two doubles is
        // below that, and the lower bound is below both.
        let p = DiagonalBox::of_points([DVec3::new(0.1, 0.2, 0.0)]);
        assert!(p.sums.min.x < 0.1 + 0.2 && p.sums.max.x >= 0.1 + 0.2);
        assert!(DiagonalBox::EMPTY.union(&a) == a);
    }
}
