//! Unit tests of the deformer's error paths and basic guarantees, on a small closed box.

use super::*;
use crate::topology::DEFAULT_WELD_TOLERANCE;
use glam::Quat;

/// The box [0,1] x [0,1] x [0,2] with 2 x 2 quads across and 8 along z, split into two bones
/// (z < 1 and z >= 1), with each side's vertices duplicated as at UV seams.
fn boxy() -> (Vec<Vec3>, Vec<u32>, Vec<u32>) {
    let mut positions = Vec::new();
    let mut sizes = Vec::new();
    let mut indices = Vec::new();
    // Each side: origin, two axes, vertex counts along them.
    let z = Vec3::Z * 2.0;
    let sides = [
        (Vec3::ZERO, Vec3::Y, Vec3::X, 3, 3),
        (z, Vec3::X, Vec3::Y, 3, 3),
        (Vec3::ZERO, Vec3::X, z, 3, 9),
        (Vec3::new(1.0, 1.0, 0.0), -Vec3::X, z, 3, 9),
        (Vec3::Y, -Vec3::Y, z, 3, 9),
        (Vec3::X, Vec3::Y, z, 3, 9),
    ];
    for (origin, u, v, nu, nv) in sides {
        let base = positions.len() as u32;
        for j in 0..nv {
            for i in 0..nu {
                let (a, b) = (i as f32 / (nu - 1) as f32, j as f32 / (nv - 1) as f32);
                positions.push(origin + u * a + v * b);
            }
        }
        for j in 0..nv - 1 {
            for i in 0..nu - 1 {
                let c = base + j * nu + i;
                indices.extend([c, c + 1, c + nu + 1, c + nu]);
                sizes.push(4);
            }
        }
    }
    (positions, sizes, indices)
}

fn deformer(settings: &Settings) -> Deformer {
    let (positions, sizes, indices) = boxy();
    let faces = FaceList {
        sizes: Some(&sizes),
        indices: &indices,
    };
    let mut d = Deformer::new(&positions, faces, DEFAULT_WELD_TOLERANCE).unwrap();
    let bones: Vec<u32> = positions.iter().map(|p| u32::from(p.z >= 1.0)).collect();
    let n = bones.len();
    d.set_skin(Skin::new(n, 2, None, 1, bones, vec![1.0; n]).unwrap())
        .unwrap();
    d.bind(settings).unwrap();
    d
}

fn no_collisions() -> Settings {
    let mut s = Settings::default();
    s.collisions.enabled = false;
    s
}

#[test]
fn the_box_welds_its_seams() {
    let d = deformer(&no_collisions());
    // The surface points of a 3 x 3 x 9 lattice: all but the 7 inside ones.
    assert_eq!(d.topology().vertex_count(), 3 * 3 * 9 - 7);
    assert_eq!(d.topology().summary().boundary_edge_count, 0);
    assert_eq!(d.input_vertex_count(), 2 * 9 + 4 * 27);
}

#[test]
fn errors_come_in_their_own_kinds() {
    let (positions, sizes, indices) = boxy();
    let faces = FaceList {
        sizes: Some(&sizes),
        indices: &indices,
    };
    let mut d = Deformer::new(&positions, faces, DEFAULT_WELD_TOLERANCE).unwrap();
    let mut out = vec![Vec3::ZERO; positions.len()];
    let pose = [Mat4::IDENTITY; 2];
    let kind = |r: Result<()>| r.unwrap_err().kind;
    assert_eq!(kind(d.evaluate(&pose, &mut out)), ErrorKind::NotBound);
    assert_eq!(
        kind(d.evaluate_points(&positions, &mut out)),
        ErrorKind::NotBound
    );
    d.bind(&no_collisions()).unwrap();
    assert_eq!(kind(d.evaluate(&pose, &mut out)), ErrorKind::NoSkin);
    d.evaluate_points(&positions, &mut out).unwrap();
    let short = Skin::new(3, 2, None, 1, vec![0; 3], vec![1.0; 3]).unwrap();
    assert_eq!(kind(d.set_skin(short)), ErrorKind::CountMismatch);
    let n = positions.len();
    d.set_skin(Skin::new(n, 2, None, 1, vec![0; n], vec![1.0; n]).unwrap())
        .unwrap();
    assert!(!d.is_bound());
    d.bind(&no_collisions()).unwrap();
    assert_eq!(
        kind(d.evaluate(&pose[..1], &mut out)),
        ErrorKind::BoneCountMismatch
    );
    assert_eq!(
        kind(d.evaluate(&pose, &mut out[1..])),
        ErrorKind::CountMismatch
    );
    assert_eq!(
        kind(d.evaluate_points(&positions[1..], &mut out)),
        ErrorKind::CountMismatch
    );
    let bad = [
        Mat4::IDENTITY,
        Mat4::from_translation(Vec3::new(0.0, f32::INFINITY, 0.0)),
    ];
    assert_eq!(kind(d.evaluate(&bad, &mut out)), ErrorKind::NonFinite);
    let mut nan_points = positions.clone();
    nan_points[3].y = f32::NAN;
    assert_eq!(
        kind(d.evaluate_points(&nan_points, &mut out)),
        ErrorKind::NonFinite
    );
    let mut s = no_collisions();
    s.smoothing.step = 2.0;
    assert_eq!(kind(d.bind(&s)), ErrorKind::InvalidArgument);
    assert!(!d.is_bound());
}

#[test]
fn identity_bones_reproduce_the_rest_pose_in_every_mode() {
    let (positions, _, _) = boxy();
    for weights in [
        crate::settings::SmoothingWeights::Uniform,
        crate::settings::SmoothingWeights::Cotangent,
        crate::settings::SmoothingWeights::EdgeLength,
    ] {
        for (skinning, threads) in [
            (SkinningMethod::LinearBlend, 1),
            (SkinningMethod::DualQuaternion, 2),
        ] {
            let mut s = no_collisions();
            s.smoothing.weights = weights;
            s.skinning = skinning;
            s.thread_count = threads;
            let mut d = deformer(&s);
            let mut out = vec![Vec3::NAN; positions.len()];
            d.evaluate(&[Mat4::IDENTITY; 2], &mut out).unwrap();
            for (o, p) in out.iter().zip(&positions) {
                assert!(
                    o.distance(*p) < 1e-5,
                    "{weights:?} {skinning:?}: {o} vs {p}"
                );
            }
        }
    }
}

#[test]
fn bending_one_bone_moves_only_its_side_far_from_the_joint() {
    let mut d = deformer(&no_collisions());
    let (positions, _, _) = boxy();
    let joint = Vec3::new(0.5, 0.5, 1.0);
    let bend = Mat4::from_translation(joint)
        * Mat4::from_quat(Quat::from_rotation_x(0.8))
        * Mat4::from_translation(-joint);
    let mut out = vec![Vec3::ZERO; positions.len()];
    d.evaluate(&[Mat4::IDENTITY, bend], &mut out).unwrap();
    let mut plain = vec![Vec3::ZERO; positions.len()];
    d.skin_only(
        SkinningMethod::LinearBlend,
        &[Mat4::IDENTITY, bend],
        &mut plain,
    )
    .unwrap();
    for (i, p) in positions.iter().enumerate() {
        assert!(out[i].is_finite());
        if p.z >= 1.0 {
            assert!(plain[i].distance(bend.transform_point3(*p)) < 1e-5);
        } else {
            assert_eq!(plain[i], *p);
        }
    }
    // The bottom cap is far from the bend: Delta Mush moves it far less than the top cap.
    let moved = |z: f32| -> f32 {
        let cap = out.iter().zip(&positions).filter(|(_, p)| p.z == z);
        cap.map(|(o, p)| o.distance(*p)).fold(0.0, f32::max)
    };
    assert!(
        moved(0.0) < 0.1 * moved(2.0),
        "{} vs {}",
        moved(0.0),
        moved(2.0)
    );
    // Welded duplicates come out identical.
    let t = d.topology();
    for (i, &w) in t.weld_map.iter().enumerate() {
        assert_eq!(out[i], out[t.representatives[w as usize] as usize]);
    }
    assert!(d.report().skinning_ms >= 0.0 && d.report().smoothing_ms > 0.0);
    assert_eq!(d.welded_positions().len(), t.vertex_count());
    assert_eq!(d.delta_scales(), vec![1.0; t.vertex_count()].as_slice());
    assert!(d.collisions().is_empty());
}

#[test]
fn collision_resolution_is_called_when_enabled() {
    let mut d = deformer(&Settings::default());
    let (positions, _, _) = boxy();
    let mut out = vec![Vec3::ZERO; positions.len()];
    d.evaluate(&[Mat4::IDENTITY; 2], &mut out).unwrap();
    assert_eq!(d.delta_scales().len(), d.topology().vertex_count());
    assert!(d.report().collision_ms >= 0.0);
    assert_eq!(d.report().min_delta_scale, 1.0);
}

#[test]
fn an_empty_mesh_binds_and_evaluates_to_nothing() {
    let faces = FaceList {
        sizes: None,
        indices: &[],
    };
    let mut d = Deformer::new(&[], faces, DEFAULT_WELD_TOLERANCE).unwrap();
    d.set_skin(Skin::new(0, 1, None, 4, vec![], vec![]).unwrap())
        .unwrap();
    d.bind(&Settings::default()).unwrap();
    d.evaluate(&[Mat4::IDENTITY], &mut []).unwrap();
    d.evaluate_points(&[], &mut []).unwrap();
    assert_eq!(d.bbox_diagonal(), 0.0);
    assert!(d.welded_positions().is_empty());
}

#[test]
fn a_pose_too_large_for_single_precision_is_an_error_and_writes_nothing() {
    for collisions in [false, true] {
        let mut settings = Settings::default();
        settings.collisions.enabled = collisions;
        let mut d = deformer(&settings);
        let sentinel = Vec3::splat(7.0);
        let mut out = vec![sentinel; d.input_vertex_count()];
        // Finite matrices whose skinned points overflow: 3e38 times coordinates up to 2.
        let huge = [Mat4::IDENTITY, Mat4::from_scale(Vec3::splat(3e38))];
        let error = d.evaluate(&huge, &mut out).unwrap_err();
        assert_eq!(error.kind, ErrorKind::NonFinite, "{}", error.message);
        assert!(out.iter().all(|&p| p == sentinel));
        // Large but representable: scanned (the bound cannot rule out overflow), finite, Ok.
        let large = [Mat4::IDENTITY, Mat4::from_scale(Vec3::splat(1e30))];
        assert!(pose_may_overflow(
            &[Affine3A::from_mat4(large[1])],
            (2.0, 1.0)
        ));
        d.evaluate(&large, &mut out).unwrap();
        assert!(out.iter().all(|p| p.is_finite()));
        // Finite host points whose neighbour sums overflow in the smoothing.
        let points: Vec<Vec3> = (0..out.len())
            .map(|i| Vec3::splat(if i % 2 == 0 { 3e38 } else { -3e38 }))
            .collect();
        out.fill(sentinel);
        let error = d.evaluate_points(&points, &mut out).unwrap_err();
        assert_eq!(error.kind, ErrorKind::NonFinite, "{}", error.message);
        assert!(out.iter().all(|&p| p == sentinel));
        // The deformer still evaluates ordinary poses afterwards.
        d.evaluate(&[Mat4::IDENTITY; 2], &mut out).unwrap();
        assert!(out.iter().all(|p| p.is_finite()));
    }
}

#[test]
fn ordinary_poses_are_not_scanned_and_extreme_ones_are() {
    let rest_reach = (2.0, 0.5);
    let posed = Affine3A::from_scale_rotation_translation(
        Vec3::splat(1.5),
        Quat::from_rotation_y(1.0),
        Vec3::new(100.0, -40.0, 3.0),
    );
    assert!(!pose_may_overflow(&[Affine3A::IDENTITY, posed], rest_reach));
    // A translation so far that a dual-quaternion blend could reach the limit.
    let far = Affine3A::from_translation(Vec3::new(1e25, 0.0, 0.0));
    assert!(pose_may_overflow(&[Affine3A::IDENTITY, far], rest_reach));
    let stretched = Affine3A::from_scale(Vec3::splat(1e30));
    assert!(pose_may_overflow(&[stretched], rest_reach));
    // A rest mesh already beyond the limit is always scanned, with or without bones.
    assert!(pose_may_overflow(&[Affine3A::IDENTITY], (2e30, 0.0)));
    assert!(pose_may_overflow(&[], (2e30, 0.0)));
    // An overflowing norm times a zero rest length is NaN: scanned, not taken for small.
    assert!(pose_may_overflow(
        &[Affine3A::from_scale(Vec3::splat(3e38))],
        (0.0, 0.0)
    ));
}
