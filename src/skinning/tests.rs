//! Unit tests of skin validation, weight normalisation, LBS, DQS and rigid weights.

use super::*;
use crate::error::ErrorKind;

fn skin(indices: Vec<u32>, weights: Vec<f32>, k: usize, bones: usize) -> Result<Skin> {
    Skin::new(weights.len() / k, bones, None, k, indices, weights)
}

#[test]
fn weights_are_normalised_and_zero_rows_follow_their_first_bone() {
    let s = skin(vec![0, 1, 2, 1], vec![2.0, 6.0, 0.0, 0.0], 2, 3).unwrap();
    assert_eq!(s.bone_weights, vec![0.25, 0.75, 1.0, 0.0]);
    assert_eq!(s.inverse_bind, vec![Mat4::IDENTITY; 3]);
    let inf = s.influences_of(&[1, 0]);
    assert_eq!(inf.per_vertex, 2);
    assert_eq!(inf.bone_indices, vec![2, 2, 0, 1]);
    assert_eq!(inf.bone_weights, vec![1.0, 0.0, 0.25, 0.75]);
    // Only the vertex with one bone: rows shrink to one entry.
    assert_eq!(s.influences_of(&[1]).per_vertex, 1);
}

#[test]
fn invalid_skins_are_rejected_with_their_kind() {
    let kind = |r: Result<Skin>| r.unwrap_err().kind;
    assert_eq!(
        kind(skin(vec![0], vec![-1.0], 1, 1)),
        ErrorKind::InvalidArgument
    );
    assert_eq!(
        kind(skin(vec![0], vec![f32::NAN], 1, 1)),
        ErrorKind::NonFinite
    );
    assert_eq!(
        kind(skin(vec![3], vec![1.0], 1, 3)),
        ErrorKind::IndexOutOfRange
    );
    assert_eq!(
        kind(Skin::new(2, 1, None, 1, vec![0], vec![1.0])),
        ErrorKind::CountMismatch
    );
    assert_eq!(
        kind(Skin::new(
            1,
            2,
            Some(vec![Mat4::IDENTITY]),
            1,
            vec![0],
            vec![1.0]
        )),
        ErrorKind::CountMismatch
    );
    let nan = Mat4::from_translation(Vec3::new(f32::NAN, 0.0, 0.0));
    assert_eq!(
        kind(Skin::new(1, 1, Some(vec![nan]), 1, vec![0], vec![1.0])),
        ErrorKind::NonFinite
    );
    assert_eq!(
        kind(Skin::new(1, 1, None, 0, vec![], vec![])),
        ErrorKind::InvalidArgument
    );
}

fn sample_transform() -> Affine3A {
    Affine3A::from_rotation_translation(
        Quat::from_axis_angle(Vec3::new(1.0, 2.0, -0.5).normalize(), 2.3),
        Vec3::new(0.3, -1.2, 4.0),
    )
}

#[test]
fn dual_quaternion_equals_linear_blend_for_one_rigid_bone() {
    let m = sample_transform();
    let s = skin(vec![0, 0], vec![1.0, 1.0], 1, 1).unwrap();
    let inf = s.influences_of(&[0, 1]);
    let rest = [Vec3A::new(1.0, 2.0, 3.0), Vec3A::new(-0.5, 0.1, 7.0)];
    let (mut lbs, mut dqs) = ([Vec3A::ZERO; 2], [Vec3A::ZERO; 2]);
    inf.linear_blend(&[m], &rest, 0, &mut lbs);
    inf.dual_quaternion(&[DualQuat::from_affine(&m)], &rest, 0, &mut dqs);
    for i in 0..2 {
        assert!(lbs[i].distance(m.transform_point3a(rest[i])) < 1e-5);
        assert!(lbs[i].distance(dqs[i]) < 1e-5, "{} vs {}", lbs[i], dqs[i]);
    }
}

#[test]
fn dual_quaternion_blend_picks_the_near_hemisphere() {
    // The same transform twice, once with the quaternion negated: blending half and half
    // without the antipodality fix would give a zero quaternion.
    let q = DualQuat::from_affine(&sample_transform());
    let negated = DualQuat {
        real: -q.real,
        dual: -q.dual,
    };
    let s = skin(vec![0, 1], vec![0.5, 0.5], 2, 2).unwrap();
    let rest = [Vec3A::new(0.2, 0.4, -1.0)];
    let mut out = [Vec3A::ZERO];
    s.influences_of(&[0])
        .dual_quaternion(&[q, negated], &rest, 0, &mut out);
    assert!(out[0].distance(sample_transform().transform_point3a(rest[0])) < 1e-5);
}

#[test]
fn linear_blend_averages_translations_of_offset_rows() {
    let a = Affine3A::from_translation(Vec3::new(2.0, 0.0, 0.0));
    let b = Affine3A::from_translation(Vec3::new(0.0, 4.0, 0.0));
    let s = skin(vec![0, 1, 0, 1], vec![1.0, 0.0, 1.0, 3.0], 2, 2).unwrap();
    let inf = s.influences_of(&[0, 1]);
    let rest = [Vec3A::ZERO];
    let mut out = [Vec3A::ZERO];
    inf.linear_blend(&[a, b], &rest, 1, &mut out);
    assert_eq!(out[0], Vec3A::new(0.5, 3.0, 0.0));
}

#[test]
fn skinning_matrices_multiply_world_by_inverse_bind() {
    let world = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0));
    let ib = world.inverse();
    let mut out = [Affine3A::ZERO];
    skinning_matrices(&[world], &[ib], &mut out);
    assert!(out[0].abs_diff_eq(Affine3A::IDENTITY, 1e-6));
}

#[test]
fn rigid_weights_follow_the_nearest_bone() {
    let skeleton = Skeleton {
        joint_positions: vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0, Vec3::new(1.0, 1.0, 0.0)],
        parents: vec![-1, 0, 1, 1],
    };
    let points = [
        Vec3::new(0.5, 0.1, 0.0),
        Vec3::new(1.5, -0.1, 0.0),
        Vec3::new(3.0, 0.0, 0.0),
        Vec3::new(1.05, 0.9, 0.0),
        Vec3::new(-1.0, 0.0, 0.0),
    ];
    let (ids, ws) = rigid_weights(&points, &skeleton).unwrap();
    // Segment 0-1 moves with joint 0; 1-2 and 1-3 with joint 1; joints 2 and 3 are leaves.
    assert_eq!(ids, vec![0, 1, 2, 1, 0]);
    assert_eq!(ws, vec![1.0; 5]);
    let bad = Skeleton {
        joint_positions: vec![Vec3::ZERO, Vec3::X],
        parents: vec![-1, 1],
    };
    assert_eq!(
        rigid_weights(&points, &bad).unwrap_err().kind,
        ErrorKind::IndexOutOfRange
    );
    let empty = Skeleton {
        joint_positions: vec![],
        parents: vec![],
    };
    assert_eq!(
        rigid_weights(&points, &empty).unwrap_err().kind,
        ErrorKind::InvalidArgument
    );
}
