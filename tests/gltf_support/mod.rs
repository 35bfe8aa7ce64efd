//! Shared helpers of the glTF and CLI tests: the data directory, a small synthetic skinned
//! glTF built by hand, and an independent linear blend skinning to compare against.
#![allow(dead_code)]

use std::path::PathBuf;

#[path = "../common/mod.rs"]
mod common;
pub use common::{data_dir, max_distance};

use deltamush::gltf_import::Character;
use glam::{Mat4, Vec3};
use serde_json::{Value, json};

/// Every asset of `shared/data/assets` with its manifest entry.
pub fn assets() -> Vec<(PathBuf, Value)> {
    let dir = data_dir().join("assets");
    let manifest: Value =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    manifest["assets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|entry| (dir.join(entry["file"].as_str().unwrap()), entry.clone()))
        .collect()
}

/// Plain linear blend skinning written independently of the library: each vertex is
/// `Σ w_k (bone_k * IBM_k) v / Σ w_k` over its influences.
pub fn reference_skinning(character: &Character, bones: &[Mat4]) -> Vec<Vec3> {
    let mesh = &character.mesh;
    let k = mesh.influences;
    mesh.positions
        .iter()
        .enumerate()
        .map(|(v, &p)| {
            let mut sum = Vec3::ZERO;
            let mut total = 0.0;
            for i in v * k..(v + 1) * k {
                let (j, w) = (mesh.joints[i] as usize, mesh.weights[i]);
                sum += w * (bones[j] * character.inverse_bind[j]).transform_point3(p);
                total += w;
            }
            sum / total
        })
        .collect()
}

/// Little-endian bytes of the binary chunk, with the views recorded as `(offset, length)`.
#[derive(Default)]
struct Blob {
    bytes: Vec<u8>,
    views: Vec<(usize, usize)>,
}

impl Blob {
    /// Appends raw bytes as a new buffer view (4-byte aligned); returns the view index.
    fn push(&mut self, data: &[u8]) -> usize {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        self.views.push((self.bytes.len(), data.len()));
        self.bytes.extend_from_slice(data);
        self.views.len() - 1
    }

    fn push_f32(&mut self, values: &[f32]) -> usize {
        let data: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.push(&data)
    }
}

/// The synthetic test file: JSON (with accessors into the blob) and the blob.
pub struct Synthetic {
    /// The glTF JSON, to edit before packing.
    pub json: Value,
    /// The binary buffer.
    pub bin: Vec<u8>,
}

/// The 90° rotation about z, stored negated (so a naive slerp from identity takes the long way).
pub const NEGATED_QUARTER_TURN_Z: [f32; 4] = [
    0.0,
    0.0,
    -std::f32::consts::FRAC_1_SQRT_2,
    -std::f32::consts::FRAC_1_SQRT_2,
];

/// A hand-built skinned glTF: a triangle skinned to two joints under a Z-up root with a
/// matrix, and an animation with a LINEAR translation (joint 0), a LINEAR rotation (joint 1,
/// stored with a negated quaternion), a STEP translation (node 4) and a CUBICSPLINE
/// translation (node 5). Joints are u8, weights normalised u8, indices u16.
pub fn synthetic() -> Synthetic {
    let mut blob = Blob::default();
    let positions = blob.push_f32(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0, 0.0]);
    let indices = blob.push(&[0, 0, 1, 0, 2, 0]);
    let joints = blob.push(&[0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0]);
    let weights = blob.push(&[255, 0, 0, 0, 128, 127, 0, 0, 0, 255, 0, 0]);
    let mut ibm = Mat4::IDENTITY.to_cols_array().to_vec();
    ibm.extend(Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0)).to_cols_array());
    let ibm = blob.push_f32(&ibm);
    let linear_in = blob.push_f32(&[0.0, 1.0]);
    let linear_out = blob.push_f32(&[0.0, 0.0, 0.0, 2.0, 4.0, 6.0]);
    let rotation_out = blob.push_f32(&[[0.0, 0.0, 0.0, 1.0], NEGATED_QUARTER_TURN_Z].concat());
    let step_in = blob.push_f32(&[0.0, 1.0, 2.0]);
    let step_out = blob.push_f32(&[1.0, 0.0, 0.0, 2.0, 0.0, 0.0, 3.0, 0.0, 0.0]);
    let cubic_in = blob.push_f32(&[0.0, 2.0]);
    // (in-tangent, value, out-tangent) per key: v0 = 0 with out-tangent (3,0,0); v1 = (1,0,0).
    let cubic_out = blob.push_f32(&[
        9.0, 9.0, 9.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, //
        0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 9.0, 9.0, 9.0,
    ]);
    let accessor = |view: usize, count: usize, component: u32, ty: &str| json!({"bufferView": view, "count": count, "componentType": component, "type": ty});
    let mut accessors = vec![
        accessor(positions, 3, 5126, "VEC3"),
        accessor(indices, 3, 5123, "SCALAR"),
        accessor(joints, 3, 5121, "VEC4"),
        accessor(weights, 3, 5121, "VEC4"),
        accessor(ibm, 2, 5126, "MAT4"),
        accessor(linear_in, 2, 5126, "SCALAR"),
        accessor(linear_out, 2, 5126, "VEC3"),
        accessor(rotation_out, 2, 5126, "VEC4"),
        accessor(step_in, 3, 5126, "SCALAR"),
        accessor(step_out, 3, 5126, "VEC3"),
        accessor(cubic_in, 2, 5126, "SCALAR"),
        accessor(cubic_out, 6, 5126, "VEC3"),
    ];
    accessors[0]["min"] = json!([0.0, 0.0, 0.0]);
    accessors[0]["max"] = json!([1.0, 2.0, 0.0]);
    accessors[3]["normalized"] = json!(true);
    for i in [5, 8, 10] {
        let times: Vec<f32> = match i {
            5 => vec![0.0, 1.0],
            8 => vec![0.0, 1.0, 2.0],
            _ => vec![0.0, 2.0],
        };
        accessors[i]["min"] = json!([times[0]]);
        accessors[i]["max"] = json!([times[times.len() - 1]]);
    }
    let views: Vec<Value> = blob
        .views
        .iter()
        .map(|&(offset, length)| json!({"buffer": 0, "byteOffset": offset, "byteLength": length}))
        .collect();
    let z_up = [
        1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ];
    let json = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 4, 5]}],
        "nodes": [
            {"name": "Z_UP", "matrix": z_up, "children": [1, 2]},
            {"name": "body", "mesh": 0, "skin": 0},
            {"name": "joint0", "children": [3]},
            {"name": "joint1", "translation": [0.0, 1.0, 0.0]},
            {"name": "stepper"},
            {"name": "spline"}
        ],
        "meshes": [{"primitives": [{
            "attributes": {"POSITION": 0, "JOINTS_0": 2, "WEIGHTS_0": 3},
            "indices": 1
        }]}],
        "skins": [{"joints": [2, 3], "inverseBindMatrices": 4}],
        "animations": [{
            "name": "test",
            "samplers": [
                {"input": 5, "output": 6, "interpolation": "LINEAR"},
                {"input": 5, "output": 7, "interpolation": "LINEAR"},
                {"input": 8, "output": 9, "interpolation": "STEP"},
                {"input": 10, "output": 11, "interpolation": "CUBICSPLINE"}
            ],
            "channels": [
                {"sampler": 0, "target": {"node": 2, "path": "translation"}},
                {"sampler": 1, "target": {"node": 3, "path": "rotation"}},
                {"sampler": 2, "target": {"node": 4, "path": "translation"}},
                {"sampler": 3, "target": {"node": 5, "path": "translation"}}
            ]
        }],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": blob.bytes.len()}]
    });
    Synthetic {
        json,
        bin: blob.bytes,
    }
}

impl Synthetic {
    /// The file as GLB bytes.
    pub fn glb(&self) -> Vec<u8> {
        let json = serde_json::to_vec(&self.json).unwrap();
        gltf::binary::Glb {
            header: gltf::binary::Header {
                magic: *b"glTF",
                version: 2,
                length: 0,
            },
            json: json.into(),
            bin: Some(self.bin.clone().into()),
        }
        .to_vec()
        .unwrap()
    }
}

/// Standard base64 with padding (to build `data:` URIs in tests).
pub fn base64_encode(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |n, (i, &b)| n | u32::from(b) << (16 - 8 * i));
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(DIGITS[(n >> (18 - 6 * i)) as usize & 63] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}
