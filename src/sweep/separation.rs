//! A cheap proof that a candidate pair cannot come into contact: the distance between its
//! two elements at the start, minus how far their vertices travel, stays above the contact
//! distance. Used to skip the narrow phase for pairs whose vertices barely move.
//!
//! Moving every vertex of an element by at most `r` moves every point of it by at most `r`
//! (points are convex combinations), so the distance of two elements changes by at most
//! the sum of the largest displacements of their vertices.

use glam::DVec3;

use crate::sweep::CollisionKind;

/// Euclidean distance from `p` to the closed triangle `(a, b, c)` (closest-point regions).
pub fn point_triangle_distance(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return point_segment_distance(p, a, b);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return point_segment_distance(p, a, c);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return point_segment_distance(p, b, c);
    }
    let normal = ab.cross(ac);
    let area2 = normal.length();
    if area2 == 0.0 {
        return point_segment_distance(p, a, b)
            .min(point_segment_distance(p, a, c))
            .min(point_segment_distance(p, b, c));
    }
    ap.dot(normal).abs() / area2
}

/// Euclidean distance from `p` to the closed segment `(a, b)`.
pub fn point_segment_distance(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).length()
}

/// Euclidean distance between the closed segments `(p0, p1)` and `(q0, q1)`.
pub fn segment_segment_distance(p0: DVec3, p1: DVec3, q0: DVec3, q1: DVec3) -> f64 {
    let (u, v, w) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, b, c) = (u.dot(u), u.dot(v), v.dot(v));
    let (d, e) = (u.dot(w), v.dot(w));
    let denom = a * c - b * b;
    // Closest points of the two lines, clamped to the first segment, then the second.
    let s = if denom > 1e-12 * a * c {
        ((b * e - c * d) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let t = if c > 0.0 {
        ((b * s + e) / c).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = if a > 0.0 {
        ((b * t - d) / a).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let clamped = (p0 + u * s - (q0 + v * t)).length();
    // The alternating clamp above is exact except for (near-)parallel segments, where the
    // endpoint distances below bound the true one from above; the minimum is the distance.
    clamped
        .min(point_segment_distance(p0, q0, q1))
        .min(point_segment_distance(p1, q0, q1))
        .min(point_segment_distance(q0, p0, p1))
        .min(point_segment_distance(q1, p0, p1))
}

/// Distance between the two elements of a pair (`kind`, four corner positions).
pub fn element_distance(kind: CollisionKind, x: &[DVec3; 4]) -> f64 {
    match kind {
        CollisionKind::VertexFace => point_triangle_distance(x[0], x[1], x[2], x[3]),
        CollisionKind::EdgeEdge => segment_segment_distance(x[0], x[1], x[2], x[3]),
    }
}

/// Whether a pair at `start` whose corners travel at most `travel[k]` provably never comes
/// within `contact` (Euclidean) of touching; `slack` absorbs rounding of the distance.
pub fn provably_apart(
    kind: CollisionKind,
    start: &[DVec3; 4],
    travel: &[f64; 4],
    contact: f64,
    slack: f64,
) -> bool {
    let reach = match kind {
        CollisionKind::VertexFace => travel[0] + travel[1].max(travel[2]).max(travel[3]),
        CollisionKind::EdgeEdge => travel[0].max(travel[1]) + travel[2].max(travel[3]),
    };
    element_distance(kind, start) > reach + contact + slack
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn distances_agree_with_sampling() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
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
