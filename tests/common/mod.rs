//! Helpers shared by the integration tests and the benchmarks: where the shared data lives,
//! the shared characters as flat arrays (read with `deltamush::gltf_import`), and a generated
//! tube with two bones.
#![allow(dead_code)]

use std::path::PathBuf;

use deltamush::Deformer;
use deltamush::gltf_import::GltfSource;
use deltamush::settings::Settings;
use deltamush::skinning::Skin;
use deltamush::topology::{DEFAULT_WELD_TOLERANCE, FaceList};
use glam::{Mat4, Quat, Vec3};

/// The shared data directory (`<crate>/../shared/data`).
pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data")
}

/// The path of asset `name` in the shared data.
pub fn asset(name: &str) -> PathBuf {
    data_dir().join("assets").join(name)
}

/// The skinned glb characters of the shared data, smallest first.
pub const ASSETS: [&str; 6] = [
    "huesitos.glb",
    "Fox.glb",
    "CesiumMan.glb",
    "BCN_Epileptic.glb",
    "MakeHuman_female_game_engine.glb",
    "MakeHuman_female_game_engine_subdiv1.glb",
];

/// A rest mesh with its skin, as read from a glb file.
#[derive(Clone, Debug)]
pub struct Character {
    /// Rest positions of every vertex of every skinned primitive, concatenated.
    pub positions: Vec<Vec3>,
    /// Triangle corners (indices into `positions`).
    pub indices: Vec<u32>,
    /// Four joint indices per vertex (JOINTS_0).
    pub joints: Vec<u32>,
    /// Four weights per vertex (WEIGHTS_0).
    pub weights: Vec<f32>,
    /// Inverse bind matrix of each joint of the skin.
    pub inverse_bind: Vec<Mat4>,
}

impl Character {
    /// The joint world matrices of the bind pose (every skinning matrix is the identity).
    pub fn bind_pose(&self) -> Vec<Mat4> {
        self.inverse_bind.iter().map(|m| m.inverse()).collect()
    }

    /// A pose far from the bind pose: every other joint turned by `angle` about its own y axis.
    pub fn bent_pose(&self, angle: f32) -> Vec<Mat4> {
        let bind = self.bind_pose();
        let turn = |j: usize| Mat4::from_rotation_y(angle * (j % 2) as f32);
        bind.iter().enumerate().map(|(j, m)| *m * turn(j)).collect()
    }

    /// The skin of this character.
    pub fn skin(&self) -> Skin {
        Skin::new(
            self.positions.len(),
            self.inverse_bind.len(),
            Some(self.inverse_bind.clone()),
            4,
            self.joints.clone(),
            self.weights.clone(),
        )
        .expect("valid skin")
    }

    /// A deformer with this character's mesh and skin, bound with `settings`.
    pub fn deformer(&self, settings: &Settings) -> Deformer {
        let faces = FaceList {
            sizes: None,
            indices: &self.indices,
        };
        let mut d = Deformer::new(&self.positions, faces, DEFAULT_WELD_TOLERANCE).expect("mesh");
        d.set_skin(self.skin()).expect("skin");
        d.bind(settings).expect("bind");
        d
    }
}

/// Reads every primitive of the nodes that use the file's first skin, with the library's
/// importer; the bind pose is where the mesh is stored (every skinning matrix the identity).
pub fn load_glb(name: &str) -> Character {
    let source = GltfSource::open(&asset(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let c = deltamush::gltf_import::Character::load_first(&source)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(
        c.mesh.influences, 4,
        "{name}: the tests expect one JOINTS_0/WEIGHTS_0 set"
    );
    Character {
        positions: c.mesh.positions.clone(),
        indices: c.mesh.triangles.clone(),
        joints: c.mesh.joints.clone(),
        weights: c.mesh.weights.clone(),
        inverse_bind: c.inverse_bind.clone(),
    }
}

/// An open tube along z (radius `radius`, height 2, `rings x segments` vertices, quads)
/// skinned to two bones meeting at z = 1, blended over `blend` on either side of the joint
/// (0 = rigid). The vertex count is `rings * segments`, like the peers' benchmark scene.
#[derive(Clone, Debug)]
pub struct Tube {
    /// Vertex positions, ring after ring.
    pub positions: Vec<Vec3>,
    /// Four corners per quad.
    pub sizes: Vec<u32>,
    /// Quad corners.
    pub indices: Vec<u32>,
    /// Two bones per vertex (0 and 1).
    pub joints: Vec<u32>,
    /// Weights of bones 0 and 1.
    pub weights: Vec<f32>,
}

impl Tube {
    /// Generates the tube.
    pub fn new(rings: u32, segments: u32, radius: f32, blend: f32) -> Self {
        let mut positions = Vec::with_capacity((rings * segments) as usize);
        let (mut joints, mut weights) = (Vec::new(), Vec::new());
        for r in 0..rings {
            let z = 2.0 * r as f32 / (rings - 1) as f32;
            let w1 = if blend > 0.0 {
                ((z - 1.0) / (2.0 * blend) + 0.5).clamp(0.0, 1.0)
            } else {
                f32::from(u8::from(z >= 1.0))
            };
            for s in 0..segments {
                let a = s as f32 * std::f32::consts::TAU / segments as f32;
                positions.push(Vec3::new(radius * a.cos(), radius * a.sin(), z));
                joints.extend([0, 1]);
                weights.extend([1.0 - w1, w1]);
            }
        }
        let mut indices = Vec::with_capacity(4 * (rings * segments) as usize);
        for r in 0..rings - 1 {
            for s in 0..segments {
                let (a, b) = (r * segments + s, r * segments + (s + 1) % segments);
                indices.extend([a, b, b + segments, a + segments]);
            }
        }
        let sizes = vec![4; indices.len() / 4];
        Tube {
            positions,
            sizes,
            indices,
            joints,
            weights,
        }
    }

    /// The faces of the tube.
    pub fn faces(&self) -> FaceList<'_> {
        FaceList {
            sizes: Some(&self.sizes),
            indices: &self.indices,
        }
    }

    /// The two-bone skin (identity inverse bind matrices).
    pub fn skin(&self) -> Skin {
        let n = self.positions.len();
        Skin::new(n, 2, None, 2, self.joints.clone(), self.weights.clone()).expect("skin")
    }

    /// A deformer for this tube, bound with `settings`.
    pub fn deformer(&self, settings: &Settings) -> Deformer {
        let mut d =
            Deformer::new(&self.positions, self.faces(), DEFAULT_WELD_TOLERANCE).expect("mesh");
        d.set_skin(self.skin()).expect("skin");
        d.bind(settings).expect("bind");
        d
    }
}

/// Bone matrices bending the upper bone of a [`Tube`] by `angle` about the x axis through the
/// joint at z = 1.
pub fn bend(angle: f32) -> [Mat4; 2] {
    let joint = Vec3::Z;
    [
        Mat4::IDENTITY,
        Mat4::from_translation(joint)
            * Mat4::from_quat(Quat::from_rotation_x(angle))
            * Mat4::from_translation(-joint),
    ]
}

/// The largest distance between corresponding points.
pub fn max_distance(a: &[Vec3], b: &[Vec3]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0, f32::max)
}
