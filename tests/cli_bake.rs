//! The `deltamush` command end to end: every shared asset bakes; the OBJ frames are what the
//! library computes; the GLB passes the glTF reader and its morph targets play back the baked
//! positions; the report has the fixed fields and its counts agree with the library's check;
//! bad input fails clearly and writes nothing.
#![cfg(feature = "cli")]

mod gltf_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use deltamush::Deformer;
use deltamush::gltf_import::{Character, GltfSource, NodeTree, read_animations};
use deltamush::intersections::find_self_intersections;
use deltamush::settings::Settings;
use deltamush::topology::{FaceList, Topology};
use glam::Vec3;
use gltf_support::{assets, data_dir, synthetic};
use serde_json::Value;

/// Runs the command with `args`.
fn deltamush(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_deltamush"))
        .args(args)
        .output()
        .expect("the deltamush binary runs")
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dm_cli_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Positions of an OBJ file's `v` lines.
fn read_obj(path: &Path) -> (Vec<Vec3>, Vec<u32>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let c: Vec<f32> = words.map(|w| w.parse().unwrap()).collect();
                positions.push(Vec3::new(c[0], c[1], c[2]));
            }
            Some("f") => faces.extend(words.map(|w| w.parse::<u32>().unwrap() - 1)),
            _ => {}
        }
    }
    (positions, faces)
}

fn load(path: &Path) -> Character {
    Character::load_first(&GltfSource::open(path).unwrap()).unwrap()
}

/// Bakes `input` for a few frames with every output; returns (report, obj frames).
fn bake(input: &Path, dir: &Path, extra: &[&str]) -> (Value, Vec<Vec<Vec3>>) {
    let out = dir.join("out.glb");
    let obj = dir.join("obj");
    let report = dir.join("report.json");
    let mut args = vec!["bake", s(input), "--out", s(&out), "--obj-dir", s(&obj)];
    args.extend(["--report", s(&report)]);
    args.extend(extra);
    let output = deltamush(&args);
    assert!(
        output.status.success(),
        "{}: {}",
        input.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    let report: Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    let frames = report["frames"].as_array().unwrap().len();
    let objs = (0..frames)
        .map(|k| read_obj(&obj.join(format!("frame_{k:04}.obj"))).0)
        .collect();
    (report, objs)
}

/// The library's own result at `time`: a deformer bound with the default settings, with
/// collisions resolved or not.
fn library_frame(
    character: &Character,
    animation: Option<usize>,
    time: f64,
    collisions: bool,
) -> (Vec<Vec3>, Topology, Deformer) {
    let mut settings = Settings::default();
    settings.collisions.enabled = collisions;
    library_frame_with(character, animation, time, &settings)
}

/// The library's own result at `time` with `settings` (and the CLI's weld tolerance).
fn library_frame_with(
    character: &Character,
    animation: Option<usize>,
    time: f64,
    settings: &Settings,
) -> (Vec<Vec3>, Topology, Deformer) {
    let faces = FaceList {
        sizes: None,
        indices: &character.mesh.triangles,
    };
    let mut deformer = Deformer::new(&character.mesh.positions, faces, 1e-6).unwrap();
    deformer.set_skin(character.to_skin().unwrap()).unwrap();
    deformer.bind(settings).unwrap();
    let mut out = vec![Vec3::ZERO; character.mesh.positions.len()];
    deformer
        .evaluate(&character.bone_matrices_at(animation, time), &mut out)
        .unwrap();
    (out, deformer.topology().clone(), deformer)
}

/// The welded topology of `character`'s rest mesh at the command's default weld tolerance.
fn rest_topology(character: &Character) -> Topology {
    let faces = FaceList {
        sizes: None,
        indices: &character.mesh.triangles,
    };
    Topology::build(&character.mesh.positions, faces, 1e-6).unwrap()
}

fn welded(topology: &Topology, positions: &[Vec3]) -> Vec<Vec3> {
    topology
        .representatives
        .iter()
        .map(|&r| positions[r as usize])
        .collect()
}

/// Checks the output GLB: valid for the gltf crate, baked nodes unskinned, one-hot weights
/// keyed at the frame times, and base + target k at the node's world matrix equal to frame
/// k's positions in world space.
fn check_glb_plays_back(glb: &Path, input: &Character, report: &Value, objs: &[Vec<Vec3>]) {
    let out = GltfSource::open(glb).expect("the output passes the glTF reader");
    let nodes = NodeTree::from_document(&out.document).unwrap();
    let animations = read_animations(&out.document, &out.buffers).unwrap();
    let baked = animations.len() - 1;
    let frames = objs.len();
    let times: Vec<f64> = report["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["time"].as_f64().unwrap())
        .collect();
    let to_world = input.bind_to_world.as_mat4();
    let scale = to_world
        .transform_vector3(Vec3::splat(input.rest_diagonal()))
        .length();
    for range in &input.mesh.primitives {
        let node = out.document.nodes().nth(range.node).unwrap();
        assert!(
            node.skin().is_none(),
            "baked node {} is still skinned",
            range.node
        );
        let mesh = out.document.meshes().nth(range.mesh).unwrap();
        let primitive = mesh.primitives().nth(range.primitive).unwrap();
        let reader = primitive.reader(|b| out.buffer_data(b));
        let base: Vec<Vec3> = reader.read_positions().unwrap().map(Vec3::from).collect();
        let targets: Vec<Vec<Vec3>> = reader
            .read_morph_targets()
            .map(|(p, _, _)| p.unwrap().map(Vec3::from).collect())
            .collect();
        assert_eq!(targets.len(), frames);
        check_weights(&out, range.node, &times);
        for (k, &time) in times.iter().enumerate() {
            let mut pose = nodes.rest_pose();
            animations[baked].apply(time, &mut pose);
            let world = nodes.world_matrices(&pose)[range.node].as_mat4();
            for v in 0..range.vertex_count {
                let shown = world.transform_point3(base[v] + targets[k][v]);
                let expected = to_world.transform_point3(objs[k][range.first_vertex + v]);
                assert!(
                    shown.distance(expected) < 1e-5 * scale,
                    "frame {k} vertex {v}: {shown} vs {expected}"
                );
            }
        }
    }
}

/// The weights channel of `node` in the last animation: keyed at `times`, one-hot.
fn check_weights(out: &GltfSource, node: usize, times: &[f64]) {
    use gltf::animation::util::ReadOutputs;
    let animation = out.document.animations().last().unwrap();
    let channel = animation
        .channels()
        .find(|c| {
            c.target().node().index() == node
                && c.target().property() == gltf::animation::Property::MorphTargetWeights
        })
        .expect("a weights channel for every baked node");
    let reader = channel.reader(|b| out.buffer_data(b));
    let inputs: Vec<f32> = reader.read_inputs().unwrap().collect();
    let expected: Vec<f32> = times.iter().map(|&t| t as f32).collect();
    assert_eq!(inputs, expected);
    let Some(ReadOutputs::MorphTargetWeights(weights)) = reader.read_outputs() else {
        panic!()
    };
    let weights: Vec<f32> = weights.into_f32().collect();
    let n = times.len();
    for k in 0..n {
        for t in 0..n {
            assert_eq!(weights[k * n + t], if t == k { 1.0 } else { 0.0 });
        }
    }
}

#[test]
fn every_shared_asset_bakes_and_plays_back() {
    for (path, _) in assets() {
        let name = path.file_stem().unwrap().to_str().unwrap().to_owned();
        let dir = scratch(&name);
        let (report, objs) = bake(&path, &dir, &["--max-frames", "3", "--fps", "10"]);
        let character = load(&path);
        assert_eq!(objs.len(), 3, "{name}");
        assert_eq!(
            report["vertices"].as_u64().unwrap() as usize,
            character.mesh.positions.len()
        );
        check_glb_plays_back(&dir.join("out.glb"), &character, &report, &objs);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn obj_frames_and_report_counts_agree_with_the_library() {
    let path = data_dir().join("assets/CesiumMan.glb");
    let dir = scratch("cesium_library");
    let (report, objs) = bake(&path, &dir, &["--pose", "0.5,1.0"]);
    let character = load(&path);
    let (_, faces) = read_obj(&dir.join("obj/frame_0000.obj"));
    assert_eq!(
        faces, character.mesh.triangles,
        "faces are the input triangles in order"
    );
    let frames = report["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 2);
    for (frame, obj) in frames.iter().zip(&objs) {
        for key in ["time", "intersections", "events", "milliseconds"] {
            assert!(frame.get(key).is_some(), "frame lacks {key}");
        }
        let time = frame["time"].as_f64().unwrap();
        let (library, topology, _) = library_frame(&character, Some(0), time, true);
        let error = gltf_support::max_distance(obj, &library) / character.rest_diagonal();
        assert!(
            error < 1e-6,
            "t={time}: OBJ differs from the library by {error}"
        );
        let counted = find_self_intersections(&topology, &welded(&topology, obj)).len();
        let reported = &frame["intersections"];
        assert_eq!(
            reported["result"].as_u64().unwrap() as usize,
            counted,
            "t={time}"
        );
        let count = |positions: &[Vec3]| {
            find_self_intersections(&topology, &welded(&topology, positions)).len()
        };
        let (mush, _, mut plain) = library_frame(&character, Some(0), time, false);
        assert_eq!(
            reported["delta_mush"].as_u64().unwrap() as usize,
            count(&mush),
            "t={time}"
        );
        let mut skinned = vec![Vec3::ZERO; mush.len()];
        let bones = character.bone_matrices_at(Some(0), time);
        plain
            .skin_only(Default::default(), &bones, &mut skinned)
            .unwrap();
        assert_eq!(
            reported["skinning"].as_u64().unwrap() as usize,
            count(&skinned),
            "t={time}"
        );
    }
    let rest = rest_topology(&character);
    let rest_pairs =
        find_self_intersections(&rest, &welded(&rest, &character.mesh.positions)).len();
    assert_eq!(
        report["rest_intersections"].as_u64().unwrap() as usize,
        rest_pairs
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_minimum_separation_reaches_the_library_and_the_report() {
    // huesitos at t = 0.78 needs resolving (5 events at the default separation).
    let path = data_dir().join("assets/huesitos.glb");
    let character = load(&path);
    let time = 0.78;
    let mut frames = Vec::new();
    for separation in ["1e-4", "1e-2"] {
        let dir = scratch(&format!("huesitos_separation_{separation}"));
        let (report, objs) = bake(
            &path,
            &dir,
            &["--pose", "0.78", "--min-separation", separation],
        );
        let value: f32 = separation.parse().unwrap();
        let reported = report["settings"]["min_separation"].as_f64();
        assert_eq!(reported.map(|v| v as f32), Some(value));
        let frame = &report["frames"][0];
        assert!(frame["events"].as_u64().unwrap() > 0, "{frame}");
        assert_eq!(
            frame["intersections"]["result_new"].as_u64(),
            Some(0),
            "{frame}"
        );
        let mut settings = Settings::default();
        settings.collisions.min_separation = value;
        let (library, _, _) = library_frame_with(&character, Some(0), time, &settings);
        let error = gltf_support::max_distance(&objs[0], &library) / character.rest_diagonal();
        assert!(
            error < 1e-6,
            "separation {separation}: OBJ differs from the library by {error}"
        );
        frames.push(objs[0].clone());
        std::fs::remove_dir_all(&dir).unwrap();
    }
    // The larger gap stops the colliding vertices elsewhere.
    assert!(gltf_support::max_distance(&frames[0], &frames[1]) > 0.0);
}

#[test]
fn a_separation_above_the_median_edge_is_warned_about_and_still_baked() {
    // huesitos' median edge is about 0.12 of its diagonal (asserted below, from the library).
    let path = data_dir().join("assets/huesitos.glb");
    let character = load(&path);
    let rest = rest_topology(&character);
    let median = rest.median_edge_length();
    assert!((0.1..0.15).contains(&median), "median edge {median}");
    let dir = scratch("separation_warning");
    let (out, report) = (dir.join("out.glb"), dir.join("report.json"));
    let warned = |separation: &str| {
        let args = ["bake", s(&path), "--out", s(&out), "--pose", "0.78"];
        let more = ["--report", s(&report), "--min-separation", separation];
        let output = deltamush(&[&args[..], &more[..]].concat());
        assert!(output.status.success(), "{output:?}");
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        stderr.contains("is above the mesh's median edge length")
    };
    assert!(warned("0.2"));
    let report: Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    let reported = report["median_edge_length"].as_f64().map(|v| v as f32);
    assert_eq!(reported, Some(median));
    assert_eq!(report["frames"][0]["intersections"]["result_new"], 0);
    assert!(!warned("0.1"));
    assert!(!warned("1e-4"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn without_animation_the_rest_pose_and_pose_times_bake() {
    let dir = scratch("no_animation");
    let mut file = synthetic();
    file.json.as_object_mut().unwrap().remove("animations");
    let input = dir.join("still.glb");
    std::fs::write(&input, file.glb()).unwrap();
    let (report, objs) = bake(&input, &dir, &[]);
    assert_eq!(objs.len(), 1);
    assert!(report["animation"].is_null());
    let character = load(&input);
    assert!(gltf_support::max_distance(&objs[0], &character.mesh.positions) < 1e-6);
    let (report, objs) = bake(&input, &dir, &["--pose", "2,1,2"]);
    assert_eq!(objs.len(), 2, "times are sorted and deduplicated");
    assert_eq!(report["frames"][1]["time"].as_f64(), Some(2.0));
    check_glb_plays_back(&dir.join("out.glb"), &character, &report, &objs);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An edit of the synthetic file's JSON.
type JsonEdit = fn(&mut Value);

/// Runs a bake that must fail; checks the message and that nothing was written.
fn assert_refused(input: &Path, extra: &[&str], expected: &str) {
    let dir = input.parent().unwrap().join("outputs");
    let out = dir.join("out.glb");
    let obj = dir.join("obj");
    let mut args = vec!["bake", s(input), "--out", s(&out), "--obj-dir", s(&obj)];
    args.extend(extra);
    let output = deltamush(&args);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "{} was accepted", input.display());
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(
        stderr.contains(expected),
        "expected {expected:?} in {stderr}"
    );
    assert!(
        !dir.exists(),
        "{} was created for a failed bake",
        dir.display()
    );
}

#[test]
fn bad_inputs_fail_clearly_and_write_nothing() {
    let dir = scratch("bad_inputs");
    assert_refused(&dir.join("missing.glb"), &[], "cannot read");
    let text = dir.join("text.glb");
    std::fs::write(&text, "not a glTF file").unwrap();
    assert_refused(&text, &[], "not a valid glTF");
    let variants: [(&str, JsonEdit, &str); 3] = [
        (
            "unskinned",
            |j| {
                j.as_object_mut().unwrap().remove("skins");
                j["nodes"][1].as_object_mut().unwrap().remove("skin");
            },
            "no skin",
        ),
        (
            "no_weights",
            |j| {
                j["meshes"][0]["primitives"][0]["attributes"]
                    .as_object_mut()
                    .unwrap()
                    .remove("WEIGHTS_0");
            },
            "WEIGHTS_0",
        ),
        (
            "bad_joint",
            |j| {
                j["skins"][0]["joints"] = serde_json::json!([2]);
                j["accessors"][4]["count"] = serde_json::json!(1);
            },
            "joint 1",
        ),
    ];
    for (name, edit, expected) in variants {
        let mut file = synthetic();
        edit(&mut file.json);
        let path = dir.join(format!("{name}.glb"));
        std::fs::write(&path, file.glb()).unwrap();
        assert_refused(&path, &[], expected);
    }
    let good = dir.join("good.glb");
    std::fs::write(&good, synthetic().glb()).unwrap();
    assert_refused(&good, &["--animation", "dance"], "no animation \"dance\"");
    assert_refused(&good, &["--fps", "0"], "--fps must be a positive number");
    assert_refused(
        &good,
        &["--min-separation", "-1"],
        "'--min-separation <MIN_SEPARATION>': must be a finite number >= 0",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn demo_runs_on_the_bundled_character() {
    let dir = scratch("demo");
    let out = dir.join("out");
    let output = deltamush(&["demo", "--out-dir", s(&out), "--max-frames", "2"]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("stress_poses"), "{stdout}");
    for file in [
        "MakeHuman_deltamush.glb",
        "report.json",
        "obj/frame_0001.obj",
    ] {
        assert!(out.join(file).exists(), "demo did not write {file}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn info_describes_topology_and_rest_intersections() {
    let path = data_dir().join("assets/BCN_Epileptic.glb");
    let output = deltamush(&["info", s(&path)]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    // The data set's README: 3 primitives, 54 joints, 3014 vertices, 2632 unique positions.
    for expected in [
        "54 joints",
        "3 primitives",
        "3014 vertices",
        "2632 vertices",
        "Epileptisch",
    ] {
        assert!(
            stdout.contains(expected),
            "{expected:?} missing from:\n{stdout}"
        );
    }
    // Rest intersections as the library counts them (the README's 244 come from a
    // segment-triangle test; the library also counts touching pairs).
    let c = load(&path);
    let rest = rest_topology(&c);
    let pairs = find_self_intersections(&rest, &welded(&rest, &c.mesh.positions)).len();
    assert!((240..=250).contains(&pairs), "{pairs}");
    let line = format!("rest pose: {pairs} intersecting face pairs");
    assert!(stdout.contains(&line), "{line:?} missing from:\n{stdout}");
    let line = format!(
        "median edge: {:.2e} of the diagonal",
        rest.median_edge_length()
    );
    assert!(stdout.contains(&line), "{line:?} missing from:\n{stdout}");
}

#[test]
fn plain_skinning_counts_match_the_data_sets_independent_baseline() {
    // The manifest's LBS self-intersection counts were made with numpy skinning and a
    // segment-triangle test: agreement checks the whole import chain (hierarchy, sampling,
    // bind space). Touching pairs are counted differently, hence a small tolerance.
    // The manifest prints times to 3 digits; most are quarters of the animation's range
    // (Run's "0.29" is 1.158 / 4 = 0.2895), which are snapped back to the exact time.
    let dir = scratch("baseline");
    for (path, entry) in assets() {
        let character = load(&path);
        let baselines = entry["lbs_self_intersections"].as_array().unwrap();
        for (index, baseline) in baselines.iter().enumerate() {
            let animation = &character.animations[index];
            let snap = |t: f64| {
                (0..=4)
                    .map(|i| animation.start + i as f64 * animation.duration() / 4.0)
                    .find(|q| (q - t).abs() < 2e-3)
                    .unwrap_or(t)
            };
            let mut expected: Vec<(f64, u64)> = baseline["samples"]
                .as_array()
                .unwrap()
                .iter()
                .filter_map(|s| {
                    let t: f64 = s["at"].as_str()?.strip_prefix("t=")?.parse().ok()?;
                    Some((snap(t), s["pairs"].as_u64()?))
                })
                .collect();
            expected.sort_by(|a, b| a.0.total_cmp(&b.0));
            expected.dedup_by(|a, b| a.0 == b.0);
            let times: Vec<String> = expected.iter().map(|(t, _)| format!("{t:?}")).collect();
            let index = index.to_string();
            let extra = [
                "--animation",
                &index,
                "--pose",
                &times.join(","),
                "--no-mush",
            ];
            let (report, _) = bake(&path, &dir, &extra);
            let frames = report["frames"].as_array().unwrap();
            assert_eq!(frames.len(), expected.len());
            for (frame, (time, pairs)) in frames.iter().zip(expected) {
                let counted = frame["intersections"]["skinning"].as_u64().unwrap();
                let tolerance = 2.max(pairs / 50);
                let name = path.file_name().unwrap().to_string_lossy();
                eprintln!("{name} t={time:.4}: {counted} pairs, baseline {pairs}");
                assert!(
                    counted.abs_diff(pairs) <= tolerance,
                    "{}: t={time}: {counted} pairs, baseline {pairs}",
                    path.display()
                );
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn normal_targets_follow_the_skinning_and_vanish_at_rest() {
    let path = data_dir().join("assets/MakeHuman_female_game_engine.glb");
    let dir = scratch("normals");
    bake(
        &path,
        &dir,
        &["--pose", "0,1", "--no-collisions", "--iterations", "0"],
    );
    let out = GltfSource::open(&dir.join("out.glb")).unwrap();
    let primitive = out
        .document
        .meshes()
        .next()
        .unwrap()
        .primitives()
        .next()
        .unwrap();
    let reader = primitive.reader(|b| out.buffer_data(b));
    let base: Vec<Vec3> = reader.read_normals().unwrap().map(Vec3::from).collect();
    let targets: Vec<Vec<Vec3>> = reader
        .read_morph_targets()
        .map(|(_, n, _)| n.expect("NORMAL targets").map(Vec3::from).collect())
        .collect();
    let largest = |k: usize| targets[k].iter().map(|d| d.length()).fold(0.0, f32::max);
    assert!(
        largest(0) < 1e-4,
        "the rest pose moves normals by {}",
        largest(0)
    );
    assert!(
        largest(1) > 0.5,
        "the elbow flex should turn forearm normals"
    );
    for (n, d) in base.iter().zip(&targets[1]) {
        assert!(((*n + *d).length() - 1.0).abs() < 1e-3);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
