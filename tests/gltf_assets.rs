//! The glTF importer on every character of `shared/data/assets`: counts agree with the data
//! set's manifest, and skinning with the importer's matrices reproduces the stored mesh
//! where the pose is the bind pose.
#![cfg(feature = "cli")]

mod gltf_support;

use deltamush::gltf_import::{Character, GltfSource};
use deltamush::topology::{FaceList, Topology};
use glam::Vec3;
use gltf_support::{assets, max_distance, reference_skinning};

fn load(path: &std::path::Path) -> Character {
    let source = GltfSource::open(path).unwrap();
    Character::load_first(&source).unwrap()
}

#[test]
fn counts_match_the_manifest() {
    for (path, entry) in assets() {
        let c = load(&path);
        let name = entry["file"].as_str().unwrap();
        let count = |key: &str| entry[key].as_u64().unwrap() as usize;
        assert_eq!(c.mesh.positions.len(), count("vertices"), "{name}");
        assert_eq!(c.mesh.triangle_count(), count("triangles"), "{name}");
        let faces = FaceList {
            sizes: None,
            indices: &c.mesh.triangles,
        };
        let welded = Topology::build(&c.mesh.positions, faces, 1e-6).unwrap();
        assert_eq!(welded.vertex_count(), count("unique_positions"), "{name}");
        assert_eq!(c.mesh.primitives.len(), count("primitives"), "{name}");
        assert_eq!(
            c.joints.len(),
            entry["joints"][0].as_u64().unwrap() as usize,
            "{name}"
        );
        assert_eq!(c.mesh.influences, 4 * count("weight_sets"), "{name}");
        let max_influences = c
            .mesh
            .weights
            .chunks(c.mesh.influences)
            .map(|w| w.iter().filter(|&&w| w > 0.0).count())
            .max()
            .unwrap();
        assert_eq!(max_influences, count("max_influences"), "{name}");
        let expected = entry["animations"].as_array().unwrap();
        assert_eq!(c.animations.len(), expected.len(), "{name}");
        for (a, e) in c.animations.iter().zip(expected) {
            assert_eq!(a.name.as_deref(), e["name"].as_str(), "{name}");
            assert_eq!(
                a.channels.len(),
                e["channels"].as_u64().unwrap() as usize,
                "{name}"
            );
            assert_eq!(
                a.max_keyframes(),
                e["max_keyframes"].as_u64().unwrap() as usize
            );
            // The manifest's duration is the last key time (CesiumMan starts at 1/24 s).
            let duration = e["duration_s"].as_f64().unwrap();
            assert!((a.end - duration).abs() < 1e-3, "{name}: {}", a.end);
        }
    }
}

#[test]
fn rest_pose_world_bounding_boxes_match_the_manifest() {
    // The manifest measures the skinned rest pose in world space (huesitos: a mesh node at
    // the root beside an armature scaled by 100, so 5.4 stored units show as 540).
    for (path, entry) in assets() {
        let c = load(&path);
        let world: Vec<Vec3> = reference_skinning(&c, &c.bone_matrices_at(None, 0.0))
            .iter()
            .map(|&p| c.bind_to_world.as_mat4().transform_point3(p))
            .collect();
        let lo = world.iter().copied().fold(Vec3::INFINITY, Vec3::min);
        let hi = world.iter().copied().fold(Vec3::NEG_INFINITY, Vec3::max);
        let extent = hi - lo;
        for axis in 0..3 {
            let expected = entry["bbox_extent"][axis].as_f64().unwrap() as f32;
            let err = (extent[axis] - expected).abs() / expected;
            assert!(
                err < 1e-3,
                "{}: axis {axis}: {} vs {expected}",
                path.display(),
                extent[axis]
            );
        }
    }
}

#[test]
fn the_bind_pose_reproduces_the_stored_mesh() {
    for (path, _) in assets() {
        let c = load(&path);
        let skinned = reference_skinning(&c, &c.bind_pose_bone_matrices());
        let error = max_distance(&skinned, &c.mesh.positions) / c.rest_diagonal();
        assert!(error < 1e-5, "{}: {error}", path.display());
    }
}

#[test]
fn the_node_rest_pose_is_the_bind_pose_of_every_asset() {
    // Through the whole hierarchy (CesiumMan's Z_UP and Armature matrices, huesitos' scaled
    // armature, Fox's separate skeleton root): the unanimated nodes skin to the stored mesh.
    for (path, _) in assets() {
        let c = load(&path);
        let rest = reference_skinning(&c, &c.bone_matrices_at(None, 0.0));
        let error = max_distance(&rest, &c.mesh.positions) / c.rest_diagonal();
        assert!(error < 5e-6, "{}: {error}", path.display());
    }
}

#[test]
fn the_makehuman_stress_poses_return_to_rest_at_every_even_second() {
    let path = gltf_support::data_dir().join("assets/MakeHuman_female_game_engine.glb");
    let c = load(&path);
    let animation = c.find_animation("stress_poses").unwrap();
    for second in (0..=12).step_by(2) {
        let posed = reference_skinning(&c, &c.bone_matrices_at(Some(animation), second as f64));
        let error = max_distance(&posed, &c.mesh.positions) / c.rest_diagonal();
        assert!(error < 5e-6, "t={second}: {error}");
    }
    // ... and the odd seconds are real poses, far from rest.
    let posed = reference_skinning(&c, &c.bone_matrices_at(Some(animation), 1.0));
    assert!(max_distance(&posed, &c.mesh.positions) / c.rest_diagonal() > 0.05);
}
