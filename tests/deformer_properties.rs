//! Property tests of the Delta Mush guarantees (DESIGN section 2) on random tubes, weights,
//! settings and poses: the bind pose reproduces the rest mesh, a rigid motion of all bones
//! moves the result rigidly, zero iterations equal plain skinning, and host-skinned points
//! give the same result as bone matrices.

mod common;

use common::{Tube, bend, max_distance};
use deltamush::settings::{Settings, SkinningMethod, SmoothingWeights};
use deltamush::topology::bbox_diagonal;
use glam::{Mat4, Quat, Vec3};
use proptest::prelude::*;

/// Tubes fine enough for their smoothing: on a coarse tube (3 to 6 segments around) many
/// iterations shrink the mush onto the axis, its frames then come from a vanishing shape and
/// rounding dominates; Delta Mush is ill-conditioned there (see docs/core.md).
fn arb_tube() -> impl Strategy<Value = Tube> {
    (4u32..16, 8u32..16, 0.2f32..1.0, 0.0f32..0.8)
        .prop_map(|(rings, segments, radius, blend)| Tube::new(rings, segments, radius, blend))
}

fn arb_settings() -> impl Strategy<Value = Settings> {
    let weights = prop_oneof![
        Just(SmoothingWeights::Uniform),
        Just(SmoothingWeights::Cotangent),
        Just(SmoothingWeights::EdgeLength),
    ];
    let skinning = prop_oneof![
        Just(SkinningMethod::LinearBlend),
        Just(SkinningMethod::DualQuaternion)
    ];
    // Up to 10 iterations of step up to 0.8: beyond, cotangent weights on the long thin quads
    // of a 4-ring tube shrink each ring to a few thousandths of its radius (see `arb_tube`).
    (
        0u32..11,
        0.05f32..0.8,
        weights,
        any::<bool>(),
        skinning,
        0u32..3,
    )
        .prop_map(|(iterations, step, weights, pin, skinning, threads)| {
            let mut s = Settings::default();
            s.collisions.enabled = false;
            s.smoothing.iterations = iterations;
            s.smoothing.step = step;
            s.smoothing.weights = weights;
            s.smoothing.pin_boundaries = pin;
            s.skinning = skinning;
            s.thread_count = threads;
            s
        })
}

fn arb_rigid() -> impl Strategy<Value = Mat4> {
    (
        prop::array::uniform3(-1.0f32..1.0),
        0.0f32..std::f32::consts::PI,
        prop::array::uniform3(-5.0f32..5.0),
    )
        .prop_filter_map("axis too short", |(axis, angle, t)| {
            let axis = Vec3::from(axis).try_normalize()?;
            Some(Mat4::from_rotation_translation(
                Quat::from_axis_angle(axis, angle),
                Vec3::from(t),
            ))
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn identity_bones_reproduce_the_rest_mesh(tube in arb_tube(), s in arb_settings()) {
        let mut d = tube.deformer(&s);
        let mut out = vec![Vec3::NAN; tube.positions.len()];
        d.evaluate(&[Mat4::IDENTITY; 2], &mut out).unwrap();
        let err = max_distance(&out, &tube.positions) / bbox_diagonal(&tube.positions);
        prop_assert!(err < 1e-5, "relative error {err:e}, {} vertices, first {}, {s:?}", tube.positions.len(), tube.positions[0]);
    }

    #[test]
    fn a_rigid_motion_of_all_bones_moves_the_rest_mesh_rigidly(
        tube in arb_tube(), s in arb_settings(), m in arb_rigid()
    ) {
        let mut d = tube.deformer(&s);
        let mut out = vec![Vec3::NAN; tube.positions.len()];
        d.evaluate(&[m, m], &mut out).unwrap();
        let moved: Vec<Vec3> = tube.positions.iter().map(|&p| m.transform_point3(p)).collect();
        // Rounding grows with the size of the coordinates, which the translation increases.
        let scale = moved.iter().fold(bbox_diagonal(&tube.positions), |a, p| a.max(p.length()));
        let err = max_distance(&out, &moved) / scale;
        prop_assert!(err < 1e-5, "relative error {err:e}, {} vertices, first {}, {s:?}", tube.positions.len(), tube.positions[0]);
    }

    #[test]
    fn zero_iterations_equal_plain_skinning(
        tube in arb_tube(), mut s in arb_settings(), angle in -2.0f32..2.0
    ) {
        s.smoothing.iterations = 0;
        let mut d = tube.deformer(&s);
        let pose = bend(angle);
        let (mut out, mut plain) = (vec![Vec3::NAN; tube.positions.len()], vec![Vec3::NAN; tube.positions.len()]);
        d.evaluate(&pose, &mut out).unwrap();
        d.skin_only(s.skinning, &pose, &mut plain).unwrap();
        let err = max_distance(&out, &plain) / bbox_diagonal(&tube.positions);
        prop_assert!(err < 1e-5, "relative error {err:e}, {} vertices, first {}, {s:?}", tube.positions.len(), tube.positions[0]);
    }

    #[test]
    fn host_skinned_points_give_the_same_result_as_bone_matrices(
        tube in arb_tube(), s in arb_settings(), angle in -2.0f32..2.0
    ) {
        let mut d = tube.deformer(&s);
        let pose = bend(angle);
        let n = tube.positions.len();
        let (mut from_bones, mut from_points, mut skinned) = (vec![Vec3::NAN; n], vec![Vec3::NAN; n], vec![Vec3::NAN; n]);
        d.evaluate(&pose, &mut from_bones).unwrap();
        d.skin_only(s.skinning, &pose, &mut skinned).unwrap();
        d.evaluate_points(&skinned, &mut from_points).unwrap();
        prop_assert_eq!(from_bones, from_points);
    }
}
