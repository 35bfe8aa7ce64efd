//! The glTF importer on a small hand-built file: animation sampling (linear midpoint, step,
//! shortest-path slerp, cubic spline), bone matrices under a non-joint ancestor, buffer
//! sources (GLB blob, external .bin, data: URI) and the errors for bad input.
#![cfg(feature = "cli")]

mod gltf_support;

use deltamush::error::ErrorKind;
use deltamush::gltf_import::{Character, GltfSource, LocalTransform};
use glam::{DMat4, DQuat, DVec3, Mat4, Vec3};
use gltf_support::{Synthetic, base64_encode, max_distance, reference_skinning, synthetic};
use serde_json::json;

fn load(file: &Synthetic) -> deltamush::Result<Character> {
    let source = GltfSource::from_slice(&file.glb(), None)?;
    Character::load_first(&source)
}

fn trs(pose: &[LocalTransform], node: usize) -> (DVec3, DQuat, DVec3) {
    pose[node].to_trs()
}

#[test]
fn linear_translation_midpoint_is_the_average_of_its_keys() {
    let character = load(&synthetic()).unwrap();
    let (t, _, _) = trs(&character.pose(Some(0), 0.5), 2);
    assert!((t - DVec3::new(1.0, 2.0, 3.0)).length() < 1e-6, "{t}");
    let (t, _, _) = trs(&character.pose(Some(0), 0.25), 2);
    assert!((t - DVec3::new(0.5, 1.0, 1.5)).length() < 1e-6, "{t}");
}

#[test]
fn step_holds_each_key_until_the_next_and_the_last_after_the_end() {
    let character = load(&synthetic()).unwrap();
    let x_at = |time| trs(&character.pose(Some(0), time), 4).0.x;
    assert_eq!(x_at(-1.0), 1.0);
    assert_eq!(x_at(0.99), 1.0);
    assert_eq!(x_at(1.0), 2.0);
    assert_eq!(x_at(1.5), 2.0);
    assert_eq!(x_at(7.0), 3.0);
}

#[test]
fn rotation_slerp_takes_the_shortest_arc_and_stays_normalised() {
    let character = load(&synthetic()).unwrap();
    for (time, angle) in [(0.5, 45f64), (0.25, 22.5), (1.0, 90.0)] {
        let (_, r, _) = trs(&character.pose(Some(0), time), 3);
        let expected = DQuat::from_rotation_z(angle.to_radians());
        assert!((r.length() - 1.0).abs() < 1e-9);
        assert!(
            r.dot(expected).abs() > 1.0 - 1e-9,
            "t={time}: {r:?} vs {expected:?}"
        );
    }
}

#[test]
fn cubic_spline_follows_the_hermite_basis_with_scaled_tangents() {
    // Keys t = 0, 2: v0 = 0 with out-tangent b0 = 3, v1 = 1 with in-tangent a1 = 0.
    // At s = 1/2: h01 v1 + h10 * dt * b0 = 0.5 + 0.125 * 2 * 3 = 1.25.
    let character = load(&synthetic()).unwrap();
    let x_at = |time| trs(&character.pose(Some(0), time), 5).0.x;
    assert!((x_at(1.0) - 1.25).abs() < 1e-6, "{}", x_at(1.0));
    assert_eq!(x_at(0.0), 0.0);
    assert!((x_at(2.0) - 1.0).abs() < 1e-9);
    // s = 1/4: h01 = -2/64 + 3/16 = 0.15625, h10 = 1/64 - 2/16 + 1/4 = 0.140625 (times 6).
    assert!((x_at(0.5) - (0.15625 + 0.140625 * 6.0)).abs() < 1e-6);
}

#[test]
fn reads_normalised_u8_weights_and_u8_joints() {
    let character = load(&synthetic()).unwrap();
    let mesh = &character.mesh;
    assert_eq!(mesh.influences, 4);
    assert_eq!(&mesh.joints[4..6], &[0, 1]);
    assert!((mesh.weights[4] - 128.0 / 255.0).abs() < 1e-6);
    assert!((mesh.weights[5] - 127.0 / 255.0).abs() < 1e-6);
    assert_eq!(mesh.triangles, vec![0, 1, 2]);
    assert_eq!(mesh.primitives.len(), 1);
}

#[test]
fn bone_matrices_cancel_the_non_joint_root_of_the_mesh_node() {
    // The mesh node and the skeleton share the Z_UP root: bone = inverse(W_mesh) * J, so the
    // root's matrix cancels and the rest pose skins the stored positions unchanged.
    let character = load(&synthetic()).unwrap();
    let world = character.world_matrices(None, 0.0);
    assert!(world[3].abs_diff_eq(world[0] * DMat4::from_translation(DVec3::Y), 1e-12));
    let bones = character.bone_matrices(&world);
    assert!(bones[0].abs_diff_eq(Mat4::IDENTITY, 1e-6));
    assert!(bones[1].abs_diff_eq(Mat4::from_translation(Vec3::Y), 1e-6));
    let rest = reference_skinning(&character, &bones);
    assert!(max_distance(&rest, &character.mesh.positions) < 1e-6);
    let bind = reference_skinning(&character, &character.bind_pose_bone_matrices());
    assert!(max_distance(&bind, &character.mesh.positions) < 1e-6);
}

#[test]
fn animated_bones_move_the_skinned_vertices() {
    // At t = 1 joint 0 is translated by (2, 4, 6): vertex 0 (all joint 0) moves with it.
    let character = load(&synthetic()).unwrap();
    let bones = character.bone_matrices_at(Some(0), 1.0);
    let skinned = reference_skinning(&character, &bones);
    assert!(
        (skinned[0] - Vec3::new(2.0, 4.0, 6.0)).length() < 1e-5,
        "{}",
        skinned[0]
    );
    // Vertex 2 follows joint 1: rotated by 90° about z around (2, 5, 6): (0,2,0) -> (1, 5, 6).
    assert!(
        (skinned[2] - Vec3::new(1.0, 5.0, 6.0)).length() < 1e-5,
        "{}",
        skinned[2]
    );
}

#[test]
fn frame_times_cover_the_animation_at_any_rate() {
    let character = load(&synthetic()).unwrap();
    let animation = &character.animations[0];
    assert_eq!((animation.start, animation.end), (0.0, 2.0));
    assert_eq!(animation.frame_times(2.0), vec![0.0, 0.5, 1.0, 1.5, 2.0]);
    // 7 fps: 14 steps of 1/7 s end exactly at 2 s, no extra frame.
    let times = animation.frame_times(7.0);
    assert_eq!(times.len(), 15);
    assert!((times[14] - 2.0).abs() < 1e-12);
    // 0.8 fps: keys at 0 and 1.25 s, then the end is appended so the loop closes.
    assert_eq!(animation.frame_times(0.8), vec![0.0, 1.25, 2.0]);
}

#[test]
fn finds_animations_by_name_or_index() {
    let character = load(&synthetic()).unwrap();
    assert_eq!(character.find_animation("test").unwrap(), 0);
    assert_eq!(character.find_animation("0").unwrap(), 0);
    let error = character.find_animation("walk").unwrap_err();
    assert!(error.message.contains("0: test"), "{}", error.message);
}

#[test]
fn external_bin_files_and_data_uris_are_read() {
    let mut file = synthetic();
    let dir = std::env::temp_dir().join(format!("dm_gltf_import_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("my data.bin"), &file.bin).unwrap();
    file.json["buffers"][0]["uri"] = json!("my%20data.bin");
    let gltf_path = dir.join("tri.gltf");
    std::fs::write(&gltf_path, serde_json::to_vec(&file.json).unwrap()).unwrap();
    let external = Character::load_first(&GltfSource::open(&gltf_path).unwrap()).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();

    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64_encode(&file.bin)
    );
    file.json["buffers"][0]["uri"] = json!(uri);
    let text = serde_json::to_vec(&file.json).unwrap();
    let embedded = Character::load_first(&GltfSource::from_slice(&text, None).unwrap()).unwrap();
    let blob = load(&synthetic()).unwrap();
    assert_eq!(external, blob);
    assert_eq!(embedded, blob);
}

fn error_of(edit: impl FnOnce(&mut serde_json::Value)) -> deltamush::Error {
    let mut file = synthetic();
    edit(&mut file.json);
    load(&file).unwrap_err()
}

#[test]
fn a_file_without_a_skin_is_refused_clearly() {
    let error = error_of(|json| {
        json.as_object_mut().unwrap().remove("skins");
        json["nodes"][1].as_object_mut().unwrap().remove("skin");
    });
    assert_eq!(error.kind, ErrorKind::Io);
    assert!(error.message.contains("no skin"), "{}", error.message);
}

#[test]
fn missing_weights_are_refused_clearly() {
    let error = error_of(|json| {
        let attributes = json["meshes"][0]["primitives"][0]["attributes"].as_object_mut();
        attributes.unwrap().remove("WEIGHTS_0");
    });
    assert!(error.message.contains("WEIGHTS_0"), "{}", error.message);
    let error = error_of(|json| {
        let attributes = json["meshes"][0]["primitives"][0]["attributes"].as_object_mut();
        let attributes = attributes.unwrap();
        attributes.remove("WEIGHTS_0");
        attributes.remove("JOINTS_0");
    });
    assert!(error.message.contains("JOINTS_0"), "{}", error.message);
}

#[test]
fn out_of_range_joints_are_refused_clearly() {
    let error = error_of(|json| {
        json["skins"][0]["joints"] = json!([2]);
        json["accessors"][4]["count"] = json!(1);
    });
    assert_eq!(error.kind, ErrorKind::IndexOutOfRange);
    assert!(error.message.contains("joint 1"), "{}", error.message);
    assert!(error.message.contains("1 joints"), "{}", error.message);
}

#[test]
fn not_gltf_at_all_is_an_io_error() {
    let error = GltfSource::from_slice(b"hello", None).unwrap_err();
    assert_eq!(error.kind, ErrorKind::Io);
    assert!(
        error.message.contains("not a valid glTF"),
        "{}",
        error.message
    );
}

#[test]
fn without_animation_the_rest_pose_holds_at_any_time() {
    let mut file = synthetic();
    file.json.as_object_mut().unwrap().remove("animations");
    let character = load(&file).unwrap();
    assert!(character.animations.is_empty());
    let rest = character.bone_matrices_at(None, 0.0);
    let skinned = reference_skinning(&character, &rest);
    assert!(max_distance(&skinned, &character.mesh.positions) < 1e-6);
}
