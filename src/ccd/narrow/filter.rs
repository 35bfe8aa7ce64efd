//! The numerical filter `eps` that widens every inclusion, and the per-parameter domain
//! tolerances derived from the co-domain tolerance (Tight-Inclusion sections 1.3 and 1.4).

use glam::DVec3;

use super::primitive::Primitive;

/// Constant `c` of the filter `eps_i = c * max(max_k |x_k,i|, 1)^3`: a bound on the rounding
/// error of the corner evaluation of [`super::inclusion`] for coordinates in `[-1, 1]`.
pub fn filter_constant(primitive: Primitive, with_min_separation: bool) -> f64 {
    match (primitive, with_min_separation) {
        (Primitive::EdgeEdge, false) => 6.217248937900877e-15,
        (Primitive::VertexFace, false) => 6.661338147750939e-15,
        (Primitive::EdgeEdge, true) => 7.105427357601002e-15,
        (Primitive::VertexFace, true) => 7.549516567451064e-15,
    }
}

/// Per-query numerical filter, per axis: `c * max(max |x_i|, 1)^3` over the 8 points.
///
/// This is the conservative form of the paper and of the original code; the `min(., 1)` of
/// later Tight-Inclusion versions underestimates the error for both large and small scenes.
pub fn numerical_error(
    primitive: Primitive,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    min_separation: f64,
) -> DVec3 {
    let largest = start
        .iter()
        .chain(end)
        .fold(DVec3::ZERO, |m, p| m.max(p.abs()));
    let delta = largest.max(DVec3::ONE);
    filter_constant(primitive, min_separation > 0.0) * delta * delta * delta
}

/// Domain tolerances `(tol_t, tol_u, tol_v) = tolerance / L` where `L_x` is 3 times the
/// largest change of `F` (infinity norm) along a unit-cube edge in direction `x`; `+inf`
/// when `F` does not depend on `x`.
pub fn parameter_tolerances(
    primitive: Primitive,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    tolerance: f64,
) -> DVec3 {
    let p0 = primitive.unit_square_corners(start);
    let p1 = primitive.unit_square_corners(end);
    let along_t = (0..4).map(|k| p1[k] - p0[k]);
    let along_u = [p0[1] - p0[0], p0[3] - p0[2], p1[1] - p1[0], p1[3] - p1[2]];
    let along_v = [p0[2] - p0[0], p0[3] - p0[1], p1[2] - p1[0], p1[3] - p1[1]];
    let lipschitz = DVec3::new(
        largest_change(along_t),
        largest_change(along_u),
        largest_change(along_v),
    );
    tolerance / lipschitz
}

/// `3 * max_k ||d_k||_inf` of the changes `d_k` along the cube edges of one direction.
fn largest_change(changes: impl IntoIterator<Item = DVec3>) -> f64 {
    3.0 * changes
        .into_iter()
        .fold(0.0_f64, |m, d| m.max(d.abs().max_element()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_grows_with_the_cube_of_large_coordinates_and_never_drops_below_c() {
        let c = filter_constant(Primitive::VertexFace, false);
        let small = [DVec3::splat(0.01); 4];
        let eps = numerical_error(Primitive::VertexFace, &small, &small, 0.0);
        assert_eq!(eps, DVec3::splat(c));
        let mut large = small;
        large[2] = DVec3::new(-100.0, 2.0, 0.5);
        let eps = numerical_error(Primitive::VertexFace, &small, &large, 0.0);
        assert_eq!(eps, DVec3::new(c * 1e6, c * 8.0, c));
    }

    #[test]
    fn tolerances_are_infinite_along_parameters_f_does_not_depend_on() {
        // Static edges: F does not depend on t.
        let x = [
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 2.0),
        ];
        let tol = parameter_tolerances(Primitive::EdgeEdge, &x, &x, 1e-6);
        assert_eq!(tol.x, f64::INFINITY);
        assert_eq!(tol.y, 1e-6 / 3.0);
        assert_eq!(tol.z, 1e-6 / 6.0);
    }
}
