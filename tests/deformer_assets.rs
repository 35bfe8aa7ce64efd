//! The deformer on the real characters of the shared data: the bind pose reproduces the rest
//! mesh, zero iterations equal plain skinning, and the result stays finite in a bent pose.

mod common;

use common::{ASSETS, load_glb, max_distance};
use deltamush::settings::{Settings, SkinningMethod, SmoothingWeights};
use deltamush::topology::bbox_diagonal;
use glam::{Mat4, Vec3};

fn settings(weights: SmoothingWeights, iterations: u32) -> Settings {
    let mut s = Settings::default();
    s.collisions.enabled = false;
    s.smoothing.weights = weights;
    s.smoothing.iterations = iterations;
    s
}

#[test]
fn bind_pose_reproduces_every_rest_mesh() {
    for name in ASSETS {
        let c = load_glb(name);
        let diag = bbox_diagonal(&c.positions);
        for weights in [SmoothingWeights::Uniform, SmoothingWeights::Cotangent] {
            let mut d = c.deformer(&settings(weights, 10));
            let mut out = vec![Vec3::NAN; c.positions.len()];
            d.evaluate(&c.bind_pose(), &mut out).unwrap();
            let err = max_distance(&out, &c.positions) / diag;
            assert!(err < 2e-6, "{name} {weights:?}: relative error {err:e}");
        }
    }
}

#[test]
fn zero_iterations_equal_plain_skinning_in_a_bent_pose() {
    for name in ["Fox.glb", "CesiumMan.glb", "BCN_Epileptic.glb"] {
        let c = load_glb(name);
        let diag = bbox_diagonal(&c.positions);
        let pose = c.bent_pose(0.3);
        let mut d = c.deformer(&settings(SmoothingWeights::Uniform, 0));
        let (mut mush, mut plain) = (
            vec![Vec3::NAN; c.positions.len()],
            vec![Vec3::NAN; c.positions.len()],
        );
        d.evaluate(&pose, &mut mush).unwrap();
        d.skin_only(SkinningMethod::LinearBlend, &pose, &mut plain)
            .unwrap();
        let err = max_distance(&mush, &plain) / diag;
        assert!(err < 1e-6, "{name}: {err:e}");
        // With smoothing the bent result differs from plain skinning but stays finite.
        let mut d = c.deformer(&settings(SmoothingWeights::Cotangent, 10));
        d.evaluate(&pose, &mut mush).unwrap();
        assert!(mush.iter().all(|p| p.is_finite()));
        assert!(
            max_distance(&mush, &plain) > 1e-4 * diag,
            "{name}: smoothing changed nothing"
        );
    }
}

#[test]
fn a_rigid_motion_of_the_whole_skeleton_moves_every_character_rigidly() {
    let m = Mat4::from_rotation_translation(
        glam::Quat::from_axis_angle(Vec3::new(0.2, 1.0, -0.4).normalize(), 2.2),
        Vec3::new(0.3, -0.2, 0.5),
    );
    for name in ASSETS {
        let c = load_glb(name);
        let diag = bbox_diagonal(&c.positions);
        let pose: Vec<Mat4> = c.bind_pose().iter().map(|b| m * *b).collect();
        let moved: Vec<Vec3> = c.positions.iter().map(|&p| m.transform_point3(p)).collect();
        for skinning in [SkinningMethod::LinearBlend, SkinningMethod::DualQuaternion] {
            let mut s = settings(SmoothingWeights::Cotangent, 10);
            s.skinning = skinning;
            let mut d = c.deformer(&s);
            let mut out = vec![Vec3::NAN; c.positions.len()];
            d.evaluate(&pose, &mut out).unwrap();
            let err = max_distance(&out, &moved) / diag;
            assert!(err < 1e-5, "{name} {skinning:?}: relative error {err:e}");
        }
    }
}
