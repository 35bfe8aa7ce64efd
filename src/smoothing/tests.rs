//! Unit tests of the smoothing operator: weights, pinning, masks, ping-pong and threads.

use super::*;
use crate::error::ErrorKind;
use crate::topology::{DEFAULT_WELD_TOLERANCE, FaceList};
use glam::Vec3;

/// An `n x n` vertex grid of unit quads in the xy plane, with a bump at `bump`.
fn grid(n: u32, bump: u32) -> Topology {
    crate::topology::quad_grid(n, |i| if i == bump { 1.0 } else { 0.0 })
}

fn settings(weights: SmoothingWeights, step: f32) -> SmoothingSettings {
    SmoothingSettings {
        weights,
        step,
        ..Default::default()
    }
}

fn points(t: &Topology) -> Vec<Vec3A> {
    t.positions.iter().map(|&p| p.into()).collect()
}

#[test]
fn uniform_step_one_moves_a_vertex_to_its_neighbour_average() {
    let t = grid(3, 4);
    let op = SmoothingOperator::new(&t, &settings(SmoothingWeights::Uniform, 1.0)).unwrap();
    let src = points(&t);
    let mut dst = vec![Vec3A::ZERO; 9];
    op.iterate(&src, &mut dst, false);
    assert_eq!(dst[4], Vec3A::new(1.0, 1.0, 0.0));
    // Corner 0 averages 1 and 3; vertex 1 averages 0, 2 and the raised 4.
    assert_eq!(dst[0], Vec3A::new(0.5, 0.5, 0.0));
    assert!((dst[1] - Vec3A::new(1.0, 1.0 / 3.0, 1.0 / 3.0)).length() < 1e-6);
}

#[test]
fn cotangent_weights_are_uniform_inside_a_square_grid() {
    let t = grid(4, 99);
    let op = SmoothingOperator::new(&t, &settings(SmoothingWeights::Cotangent, 0.5)).unwrap();
    let (cols, ws) = op.row(5);
    assert_eq!(cols, &[1, 4, 6, 9]);
    for &w in ws {
        assert!((w - 0.25).abs() < 1e-6, "{ws:?}");
    }
    for v in 0..t.vertex_count() {
        let sum: f32 = op.row(v).1.iter().sum();
        assert!((sum - 1.0).abs() < 1e-5);
        assert!(op.row(v).1.iter().all(|&w| w >= 0.0));
    }
}

#[test]
fn obtuse_corners_are_clamped_and_empty_rows_become_uniform() {
    // An obtuse triangle (angle at 2 is 2 * atan(1 / 0.1) > 90 degrees): edge 0-1 gets 0.
    let p = [
        Vec3::ZERO,
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(1.0, 0.1, 0.0),
    ];
    let faces = FaceList {
        sizes: None,
        indices: &[0, 1, 2],
    };
    let t = Topology::build(&p, faces, -1.0).unwrap();
    let op = SmoothingOperator::new(&t, &settings(SmoothingWeights::Cotangent, 0.5)).unwrap();
    assert_eq!(op.row(0), (&[1u32, 2][..], &[0.0f32, 1.0][..]));
    // A flat triangle has no triangles, so no cotangents: every row falls back to uniform.
    let flat = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
    let t = Topology::build(&flat, faces, -1.0).unwrap();
    let op = SmoothingOperator::new(&t, &settings(SmoothingWeights::Cotangent, 0.5)).unwrap();
    assert_eq!(op.row(2).1, &[0.5, 0.5]);
}

#[test]
fn edge_length_weights_follow_rest_lengths() {
    let p = [Vec3::ZERO, Vec3::X, Vec3::new(0.0, 3.0, 0.0)];
    let faces = FaceList {
        sizes: None,
        indices: &[0, 1, 2],
    };
    let t = Topology::build(&p, faces, -1.0).unwrap();
    let op = SmoothingOperator::new(&t, &settings(SmoothingWeights::EdgeLength, 0.5)).unwrap();
    assert_eq!(op.row(0), (&[1u32, 2][..], &[0.25f32, 0.75][..]));
}

#[test]
fn pinned_boundaries_and_masked_vertices_stay_put() {
    let t = grid(4, 5);
    let mut s = settings(SmoothingWeights::Uniform, 0.5);
    s.pin_boundaries = true;
    let op = SmoothingOperator::new(&t, &s).unwrap();
    let src = points(&t);
    let mut dst = vec![Vec3A::ZERO; src.len()];
    op.iterate(&src, &mut dst, false);
    for v in [0, 1, 2, 3, 4, 7, 8, 11, 12, 13, 14, 15] {
        assert_eq!(dst[v], src[v]);
    }
    assert_ne!(dst[5], src[5]);
    let mut mask = vec![1.0; 16];
    mask[5] = 0.0;
    mask[6] = 7.0; // clamped to 1
    s.pin_boundaries = false;
    s.mask = Some(mask);
    let op = SmoothingOperator::new(&t, &s).unwrap();
    assert_eq!((op.step(5), op.step(6)), (0.0, 0.5));
}

#[test]
fn mask_values_of_welded_duplicates_are_averaged() {
    let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::ZERO];
    let faces = FaceList {
        sizes: None,
        indices: &[0, 1, 2, 3, 1, 2],
    };
    let t = Topology::build(&p, faces, DEFAULT_WELD_TOLERANCE).unwrap();
    assert_eq!(
        welded_mask(&t, &[1.0, 0.2, 0.3, 0.0]).unwrap(),
        vec![0.5, 0.2, 0.3]
    );
    let kind = |m: &[f32]| welded_mask(&t, m).unwrap_err().kind;
    assert_eq!(kind(&[1.0]), ErrorKind::CountMismatch);
    assert_eq!(kind(&[1.0, f32::NAN, 0.0, 0.0]), ErrorKind::NonFinite);
}

#[test]
fn bad_steps_are_rejected() {
    let t = grid(3, 0);
    let kind = |step| {
        SmoothingOperator::new(&t, &settings(SmoothingWeights::Uniform, step))
            .unwrap_err()
            .kind
    };
    assert_eq!(kind(1.5), ErrorKind::InvalidArgument);
    assert_eq!(kind(-0.1), ErrorKind::InvalidArgument);
    assert_eq!(kind(f32::INFINITY), ErrorKind::NonFinite);
}

#[test]
fn smooth_equals_repeated_iterations_serial_and_parallel() {
    let t = grid(90, 4000);
    let op = SmoothingOperator::new(&t, &settings(SmoothingWeights::Cotangent, 0.7)).unwrap();
    let src = points(&t);
    let n = src.len();
    for iterations in 0..4u32 {
        let mut expected = src.clone();
        let mut tmp = vec![Vec3A::ZERO; n];
        for _ in 0..iterations {
            op.iterate(&expected, &mut tmp, false);
            std::mem::swap(&mut expected, &mut tmp);
        }
        for parallel in [false, true] {
            let (mut out, mut scratch) = (vec![Vec3A::NAN; n], vec![Vec3A::NAN; n]);
            op.smooth(&src, &mut out, &mut scratch, iterations, parallel);
            assert_eq!(
                out, expected,
                "iterations {iterations}, parallel {parallel}"
            );
        }
    }
}

#[test]
fn isolated_vertices_do_not_move() {
    let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(5.0, 5.0, 5.0)];
    let faces = FaceList {
        sizes: None,
        indices: &[0, 1, 2],
    };
    let t = Topology::build(&p, faces, -1.0).unwrap();
    let op = SmoothingOperator::new(&t, &settings(SmoothingWeights::Cotangent, 1.0)).unwrap();
    let src = points(&t);
    let mut dst = vec![Vec3A::ZERO; 4];
    op.iterate(&src, &mut dst, false);
    assert_eq!(dst[3], src[3]);
}

/// Wheels of 3 to 12 triangles around a centre (its row has that many neighbours, the rim
/// vertices' rows 3), their points off the plane; a lone triangle (rows of 2); and an
/// isolated vertex (an empty row). No row has 1 neighbour: every polygon corner gives its
/// vertex two.
fn wheels() -> Topology {
    let (mut positions, mut indices) = (Vec::new(), Vec::new());
    for spokes in 3..=12u32 {
        let centre = positions.len() as u32;
        let at = Vec3::new(spokes as f32 * 3.0, 0.0, 0.0);
        positions.push(at + Vec3::Z * 0.3);
        for k in 0..spokes {
            let angle = k as f32 * std::f32::consts::TAU / spokes as f32;
            let wobble = ((k * 7 + spokes) % 5) as f32 * 0.05;
            positions.push(at + Vec3::new(angle.cos(), angle.sin(), wobble));
            indices.extend([centre, centre + 1 + k, centre + 1 + (k + 1) % spokes]);
        }
    }
    let lone = positions.len() as u32;
    positions.extend([
        Vec3::new(-3.0, 0.0, 0.0),
        Vec3::new(-2.0, 0.5, 0.1),
        Vec3::Y * 2.0,
    ]);
    indices.extend([lone, lone + 1, lone + 2]);
    positions.push(Vec3::new(-5.0, 1.0, 2.0));
    let faces = FaceList {
        sizes: None,
        indices: &indices,
    };
    Topology::build(&positions, faces, DEFAULT_WELD_TOLERANCE).unwrap()
}

#[test]
fn every_row_length_gives_the_plain_loops_result_bit_for_bit() {
    let t = wheels();
    let lengths: Vec<usize> = (0..t.vertex_count() as u32)
        .map(|v| t.neighbors(v).len())
        .collect();
    assert!((0..=12).all(|n| n == 1 || lengths.contains(&n)));
    let src = points(&t);
    for weights in [
        SmoothingWeights::Uniform,
        SmoothingWeights::Cotangent,
        SmoothingWeights::EdgeLength,
    ] {
        let op = SmoothingOperator::new(&t, &settings(weights, 0.7)).unwrap();
        let mut dst = vec![Vec3A::NAN; src.len()];
        op.iterate(&src, &mut dst, false);
        for (v, &p) in src.iter().enumerate() {
            let (columns, row_weights) = op.row(v);
            let average = if weights == SmoothingWeights::Uniform {
                let sum = (columns.iter()).fold(Vec3A::ZERO, |s, &c| s + src[c as usize]);
                sum * (1.0 / columns.len().max(1) as f32)
            } else {
                let terms = columns.iter().zip(row_weights);
                terms.fold(Vec3A::ZERO, |s, (&c, &w)| s + w * src[c as usize])
            };
            let expected = p + op.step(v) * (average - p);
            let bits = |x: Vec3A| x.to_array().map(f32::to_bits);
            assert_eq!(bits(dst[v]), bits(expected), "{weights:?}, vertex {v}");
        }
    }
}
