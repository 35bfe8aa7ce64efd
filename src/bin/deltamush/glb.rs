//! Writing the baked animation into a copy of the input as a self-contained GLB.
//!
//! The corrected animation plays back as morph targets: each skinned primitive gets one
//! target per frame (the frame's positions minus the stored ones, in the mesh node's local
//! space) and a new animation drives the mesh weights one-hot, one key per frame, with LINEAR
//! interpolation (frame k at its time has weight 1 on target k; in between two neighbouring
//! frames blend linearly, which is what a vertex cache does). Primitives with normals also
//! get NORMAL targets: the stored normals carried by each vertex's skinning transform. Morph targets apply *before*
//! skinning in glTF, so the baked nodes are unskinned (their `skin` and JOINTS/WEIGHTS are
//! removed): the mesh then renders at its node's transform, which the targets already
//! account for. The new animation also carries the input animation's node channels, so the
//! skeleton (and anything attached to it) moves in step. Everything else of the input is
//! kept as it was (JSON edited as a value, unknown fields and extensions survive); buffers are
//! merged into the GLB binary chunk and external images embedded.

use std::path::Path;

use deltamush::gltf_import::{Character, GltfSource, PrimitiveRange};
use glam::{DMat3, DMat4, Mat4, Vec3};
use serde_json::{Value, json};

use crate::CliResult;
use crate::evaluate::Frame;

/// glTF component type FLOAT.
const FLOAT: u32 = 5126;
/// glTF bufferView target ARRAY_BUFFER.
const ARRAY_BUFFER: u32 = 34962;

/// The input file's JSON as an editable value.
pub fn input_json(bytes: &[u8]) -> CliResult<Value> {
    let json: std::borrow::Cow<'_, [u8]> = if bytes.starts_with(b"glTF") {
        gltf::binary::Glb::from_slice(bytes)
            .map_err(|e| format!("not a valid GLB: {e}"))?
            .json
    } else {
        bytes.into()
    };
    serde_json::from_slice(&json).map_err(|e| format!("invalid glTF JSON: {e}"))
}

/// Checks, before any work, that the baked animation can be written into `json`: every
/// baked mesh is instanced by exactly one node and has no morph targets of its own.
pub fn check_writable(json: &Value, character: &Character) -> CliResult<()> {
    for range in &character.mesh.primitives {
        let users = json["nodes"].as_array().map_or(0, |nodes| {
            nodes.iter().filter(|n| n["mesh"] == range.mesh).count()
        });
        if users != 1 {
            return Err(format!(
                "mesh {} is used by {users} nodes; baking into a shared mesh is not supported",
                range.mesh
            ));
        }
        if json["meshes"][range.mesh]["primitives"][range.primitive]
            .get("targets")
            .is_some()
        {
            return Err(format!(
                "mesh {} already has morph targets; baking on top of them is not supported",
                range.mesh
            ));
        }
    }
    Ok(())
}

/// The binary chunk being assembled, with the JSON's bufferViews and accessors.
struct Builder {
    json: Value,
    bin: Vec<u8>,
}

impl Builder {
    /// Appends `data` as a new bufferView of buffer 0; returns its index.
    fn push_view(&mut self, data: &[u8], target: Option<u32>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut view = json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": data.len()});
        if let Some(target) = target {
            view["target"] = json!(target);
        }
        self.bin.extend_from_slice(data);
        push(&mut self.json, "bufferViews", view)
    }

    /// Appends a FLOAT accessor of `count` elements of `ty` at `offset` in `view`.
    fn push_accessor(&mut self, view: usize, offset: usize, count: usize, ty: &str) -> usize {
        let accessor = json!({
            "bufferView": view, "byteOffset": offset, "count": count,
            "componentType": FLOAT, "type": ty
        });
        push(&mut self.json, "accessors", accessor)
    }
}

/// Pushes `value` onto the array `key` of `json` (created if missing); returns its index.
fn push(json: &mut Value, key: &str, value: Value) -> usize {
    let array = json
        .as_object_mut()
        .expect("glTF root is an object")
        .entry(key)
        .or_insert_with(|| json!([]))
        .as_array_mut()
        .expect("glTF arrays are arrays");
    array.push(value);
    array.len() - 1
}

/// Little-endian bytes of floats.
fn f32_bytes(values: impl IntoIterator<Item = f32>) -> Vec<u8> {
    values.into_iter().flat_map(f32::to_le_bytes).collect()
}

/// Per-component minimum and maximum of points (glTF requires them on POSITION accessors).
fn bounds(points: &[Vec3]) -> (Value, Value) {
    let lo = points.iter().copied().fold(Vec3::INFINITY, Vec3::min);
    let hi = points.iter().copied().fold(Vec3::NEG_INFINITY, Vec3::max);
    (json!(lo.to_array()), json!(hi.to_array()))
}

/// Moves every buffer into one binary chunk (buffer 0) and rebases the bufferViews.
fn merge_buffers(json: &mut Value, buffers: &[Vec<u8>]) -> Vec<u8> {
    let mut bin = Vec::new();
    let mut starts = Vec::with_capacity(buffers.len());
    for data in buffers {
        while !bin.len().is_multiple_of(8) {
            bin.push(0);
        }
        starts.push(bin.len());
        bin.extend_from_slice(data);
    }
    if let Some(views) = json["bufferViews"].as_array_mut() {
        for view in views {
            let buffer = view["buffer"].as_u64().unwrap_or(0) as usize;
            let offset = view["byteOffset"].as_u64().unwrap_or(0) as usize;
            view["buffer"] = json!(0);
            view["byteOffset"] = json!(starts.get(buffer).copied().unwrap_or(0) + offset);
        }
    }
    json["buffers"] = json!([{"byteLength": bin.len()}]);
    bin
}

/// Embeds images that a `.gltf` refers to by relative file name (a GLB must be self-contained
/// to be moved around); images that cannot be read keep their URI.
fn embed_external_images(builder: &mut Builder, base_dir: Option<&Path>) {
    let Some(dir) = base_dir else { return };
    let count = builder.json["images"].as_array().map_or(0, Vec::len);
    for i in 0..count {
        let Some(uri) = builder.json["images"][i]["uri"].as_str().map(str::to_owned) else {
            continue;
        };
        let mime = match Path::new(&uri).extension().and_then(|e| e.to_str()) {
            Some("png") => "image/png",
            Some("jpg" | "jpeg") => "image/jpeg",
            _ => continue,
        };
        if uri.starts_with("data:") {
            continue;
        }
        let Ok(data) = std::fs::read(dir.join(&uri)) else {
            continue;
        };
        let view = builder.push_view(&data, None);
        let image = &mut builder.json["images"][i];
        image.as_object_mut().map(|o| o.remove("uri"));
        image["bufferView"] = json!(view);
        image["mimeType"] = json!(mime);
    }
}

/// What [`write_glb`] needs to know about the bake.
pub struct Bake<'a> {
    /// The loaded input.
    pub source: &'a GltfSource,
    /// Its JSON (from [`input_json`]).
    pub json: Value,
    /// The baked character.
    pub character: &'a Character,
    /// The animation that was sampled, if any.
    pub animation: Option<usize>,
    /// The evaluated frames, in time order.
    pub frames: &'a [Frame],
    /// Name of the new animation.
    pub name: String,
}

/// The input with the baked animation, as GLB bytes.
pub fn write_glb(mut bake: Bake<'_>) -> CliResult<Vec<u8>> {
    let mut json = std::mem::take(&mut bake.json);
    let bin = merge_buffers(&mut json, &bake.source.buffers);
    let mut builder = Builder { json, bin };
    let base_dir = bake.source.path.as_deref().and_then(Path::parent);
    embed_external_images(&mut builder, base_dir);
    add_targets(&mut builder, &bake);
    add_animation(&mut builder, &bake);
    let json = serde_json::to_vec(&builder.json).map_err(|e| e.to_string())?;
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: 0,
        },
        json: json.into(),
        bin: Some(builder.bin.into()),
    };
    glb.to_vec().map_err(|e| format!("cannot encode GLB: {e}"))
}

/// The stored normals of a baked primitive, if it has any.
fn base_normals(source: &GltfSource, range: &PrimitiveRange) -> Option<Vec<Vec3>> {
    let mesh = source.document.meshes().nth(range.mesh)?;
    let primitive = mesh.primitives().nth(range.primitive)?;
    let reader = primitive.reader(|b| source.buffer_data(b));
    let normals: Vec<Vec3> = reader.read_normals()?.map(Vec3::from).collect();
    (normals.len() == range.vertex_count).then_some(normals)
}

/// Normals carried by the skinning of one frame: each vertex's blended skinning matrix, then
/// `to_node`, applied as an inverse transpose (Delta Mush changes of shape are not in them).
fn skinned_normals(
    character: &Character,
    bones: &[Mat4],
    to_node: DMat4,
    range: &PrimitiveRange,
    normals: &[Vec3],
) -> Vec<Vec3> {
    let mesh = &character.mesh;
    let k = mesh.influences;
    let linear = DMat3::from_mat4(to_node);
    normals
        .iter()
        .enumerate()
        .map(|(i, &n)| {
            let v = range.first_vertex + i;
            let influences = v * k..(v + 1) * k;
            let total: f32 = mesh.weights[influences.clone()].iter().sum();
            let mut blend = DMat3::ZERO;
            for slot in influences {
                let w = if total > 0.0 {
                    mesh.weights[slot] / total
                } else {
                    f32::from(slot == v * k)
                };
                let j = mesh.joints[slot] as usize;
                blend += DMat3::from_mat4((bones[j] * character.inverse_bind[j]).as_dmat4())
                    * f64::from(w);
            }
            let normal = (linear * blend).inverse().transpose() * n.as_dvec3();
            normal.normalize_or(n.as_dvec3()).as_vec3()
        })
        .collect()
}

/// Stages the accessors of one frame's target attribute; returns its bounds.
fn push_deltas(data: &mut Vec<u8>, deltas: &[Vec3]) -> (Value, Value) {
    data.extend(f32_bytes(deltas.iter().flat_map(|d| d.to_array())));
    bounds(deltas)
}

/// One morph target per frame on every baked primitive (POSITION, and NORMAL when the
/// primitive has normals); unskins the baked nodes.
fn add_targets(builder: &mut Builder, bake: &Bake<'_>) {
    let character = bake.character;
    let worlds: Vec<_> = bake
        .frames
        .iter()
        .map(|f| character.world_matrices(bake.animation, f.time))
        .collect();
    for range in &character.mesh.primitives {
        let vertices = range.first_vertex..range.first_vertex + range.vertex_count;
        let base = &character.mesh.positions[vertices.clone()];
        let normals = base_normals(bake.source, range);
        let mut data = Vec::with_capacity(bake.frames.len() * range.vertex_count * 24);
        let mut bounds = Vec::with_capacity(bake.frames.len());
        for (frame, world) in bake.frames.iter().zip(&worlds) {
            let to_node = character.bind_to_node(world, range.node);
            let deltas: Vec<Vec3> = frame.positions[vertices.clone()]
                .iter()
                .zip(base)
                .map(|(x, b)| to_node.transform_point3(x.as_dvec3()).as_vec3() - *b)
                .collect();
            let position_bounds = push_deltas(&mut data, &deltas);
            let normal_bounds = normals.as_ref().map(|n| {
                let bones = character.bone_matrices(world);
                let moved = skinned_normals(character, &bones, to_node, range, n);
                let deltas: Vec<Vec3> = moved.iter().zip(n).map(|(m, n)| *m - *n).collect();
                push_deltas(&mut data, &deltas)
            });
            bounds.push((position_bounds, normal_bounds));
        }
        let view = builder.push_view(&data, Some(ARRAY_BUFFER));
        let block = range.vertex_count * 12;
        let mut offset = 0;
        let mut targets = Vec::with_capacity(bounds.len());
        for (position_bounds, normal_bounds) in bounds {
            let mut target = json!({});
            for (name, b) in [
                ("POSITION", Some(position_bounds)),
                ("NORMAL", normal_bounds),
            ] {
                let Some((min, max)) = b else { continue };
                let a = builder.push_accessor(view, offset, range.vertex_count, "VEC3");
                offset += block;
                if name == "POSITION" {
                    builder.json["accessors"][a]["min"] = min;
                    builder.json["accessors"][a]["max"] = max;
                }
                target[name] = json!(a);
            }
            targets.push(target);
        }
        unskin(&mut builder.json, range, targets);
    }
}

/// Sets the targets of a baked primitive, drops its JOINTS/WEIGHTS, names the targets and
/// removes the skin from its node.
fn unskin(json: &mut Value, range: &PrimitiveRange, targets: Vec<Value>) {
    let frames = targets.len();
    let primitive = &mut json["meshes"][range.mesh]["primitives"][range.primitive];
    primitive["targets"] = Value::Array(targets);
    if let Some(attributes) = primitive["attributes"].as_object_mut() {
        attributes.retain(|name, _| !name.starts_with("JOINTS_") && !name.starts_with("WEIGHTS_"));
    }
    let mesh = &mut json["meshes"][range.mesh];
    mesh["weights"] = json!(vec![0.0; frames]);
    let names: Vec<String> = (0..frames).map(|k| format!("frame_{k:04}")).collect();
    if !mesh["extras"].is_object() {
        mesh["extras"] = json!({});
    }
    mesh["extras"]["targetNames"] = json!(names);
    if let Some(node) = json["nodes"][range.node].as_object_mut() {
        node.remove("skin");
    }
}

/// The new animation: the input animation's node channels plus one-hot weights per frame.
fn add_animation(builder: &mut Builder, bake: &Bake<'_>) {
    let count = bake.frames.len();
    let times: Vec<f32> = bake.frames.iter().map(|f| f.time as f32).collect();
    let input_view = builder.push_view(&f32_bytes(times.iter().copied()), None);
    let input = builder.push_accessor(input_view, 0, count, "SCALAR");
    builder.json["accessors"][input]["min"] = json!([times[0]]);
    builder.json["accessors"][input]["max"] = json!([times[count - 1]]);
    let one_hot = (0..count).flat_map(|k| (0..count).map(move |t| if t == k { 1.0 } else { 0.0 }));
    let output_view = builder.push_view(&f32_bytes(one_hot), None);
    let output = builder.push_accessor(output_view, 0, count * count, "SCALAR");

    let mut animation = match bake.animation {
        Some(a) => {
            let original = &builder.json["animations"][a];
            json!({"samplers": original["samplers"].clone(), "channels": original["channels"].clone()})
        }
        None => json!({"samplers": [], "channels": []}),
    };
    animation["name"] = json!(bake.name);
    let mut nodes: Vec<usize> = bake
        .character
        .mesh
        .primitives
        .iter()
        .map(|r| r.node)
        .collect();
    nodes.dedup();
    for node in nodes {
        let sampler = push(
            &mut animation,
            "samplers",
            json!({"input": input, "output": output, "interpolation": "LINEAR"}),
        );
        push(
            &mut animation,
            "channels",
            json!({"sampler": sampler, "target": {"node": node, "path": "weights"}}),
        );
    }
    push(&mut builder.json, "animations", animation);
}
