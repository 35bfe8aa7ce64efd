//! Scale invariance: the numerical filter `c * max(|x|, 1)^3` is tuned to coordinates of
//! magnitude about 1. It is conservative at any scale, but for a character in centimetres
//! (|x| ~ 100) it is a million times wider than the rounding, and for a tiny scene it is fixed
//! at `c` while the geometry shrinks. Scaling every coordinate, the minimum separation and
//! the tolerance by the same power of two is exact in floating point and does not change the
//! geometry; scaling the query so its largest coordinate lies in `[1/2, 1)` makes the filter
//! proportional to the query's own size. The time of impact is unchanged by the scaling.

use glam::DVec3;

use super::{CcdOptions, CcdResult, Method, Primitive, ccd};

/// The power of two `2^k` that brings the largest absolute coordinate of the points into
/// `[1/2, 1)` (1 when the largest is 0, subnormal or not finite).
pub fn normalizing_scale(start: &[DVec3; 4], end: &[DVec3; 4]) -> f64 {
    let largest = start
        .iter()
        .chain(end)
        .fold(0.0_f64, |m, p| m.max(p.abs().max_element()));
    if !(largest.is_normal()) {
        return 1.0;
    }
    // largest = m * 2^e with m in [1/2, 1): e is the biased exponent minus 1022.
    let exponent = ((largest.to_bits() >> 52) & 0x7ff) as i32 - 1022;
    2.0_f64.powi(-exponent.clamp(-1000, 1000))
}

/// [`super::vertex_face_ccd`] on the query scaled by [`normalizing_scale`]; `min_separation`
/// and `tolerance` stay absolute distances in the caller's units (they are scaled with it).
pub fn vertex_face_ccd_scale_invariant(
    start: [DVec3; 4],
    end: [DVec3; 4],
    options: &CcdOptions,
) -> CcdResult {
    scaled_ccd(Primitive::VertexFace, start, end, options)
}

/// [`super::edge_edge_ccd`] on the query scaled by [`normalizing_scale`]; `min_separation`
/// and `tolerance` stay absolute distances in the caller's units (they are scaled with it).
pub fn edge_edge_ccd_scale_invariant(
    start: [DVec3; 4],
    end: [DVec3; 4],
    options: &CcdOptions,
) -> CcdResult {
    scaled_ccd(Primitive::EdgeEdge, start, end, options)
}

/// Scales, answers, and reports the co-domain precision back in the caller's units.
fn scaled_ccd(
    primitive: Primitive,
    start: [DVec3; 4],
    end: [DVec3; 4],
    options: &CcdOptions,
) -> CcdResult {
    let s = normalizing_scale(&start, &end);
    let scaled = CcdOptions {
        min_separation: options.min_separation * s,
        tolerance: options.tolerance * s,
        ..*options
    };
    let mut result = ccd(
        primitive,
        start.map(|p| p * s),
        end.map(|p| p * s),
        &scaled,
        Method::DEFAULT,
    );
    result.output_tolerance /= s;
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_brings_the_largest_coordinate_into_half_open_unit_range() {
        for largest in [1e-9, 0.3, 0.5, 1.0, 3.0, 1e7] {
            let p = [DVec3::new(0.0, -largest, 0.1 * largest); 4];
            let scaled = largest * normalizing_scale(&p, &p);
            assert!((0.5..1.0).contains(&scaled), "{largest} -> {scaled}");
        }
        assert_eq!(normalizing_scale(&[DVec3::ZERO; 4], &[DVec3::ZERO; 4]), 1.0);
    }
}
