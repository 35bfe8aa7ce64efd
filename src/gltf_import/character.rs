//! A skinned character: one skin's mesh, joints, inverse bind matrices, the node hierarchy and
//! the animations, with the bone matrices of any pose.

use glam::{DMat4, Mat4, Vec3};

use crate::error::{Error, Result};
use crate::skinning::Skin;

use super::animation::{Animation, read_animations};
use super::io_error;
use super::mesh::{SkinnedMesh, influence_sets};
use super::nodes::{LocalTransform, NodeTree};
use super::source::GltfSource;

/// Everything needed to deform one glTF skin over time.
#[derive(Clone, Debug, PartialEq)]
pub struct Character {
    /// Index of the skin in the document.
    pub skin: usize,
    /// Name of the skin, if any.
    pub name: Option<String>,
    /// Every primitive of every node using this skin.
    pub mesh: SkinnedMesh,
    /// Node index of each joint of the skin.
    pub joints: Vec<usize>,
    /// Inverse bind matrix of each joint (identity when the file has none).
    pub inverse_bind: Vec<Mat4>,
    /// The whole node hierarchy of the document.
    pub nodes: NodeTree,
    /// Every animation of the document.
    pub animations: Vec<Animation>,
    /// World matrix of the bind space (the space the vertices are stored in, and the
    /// deformer's space): `J_r * IBM_r` of the skin's root joint `r` in the rest pose.
    pub bind_to_world: DMat4,
}

impl Character {
    /// Loads skin `skin` of `source`.
    pub fn load(source: &GltfSource, skin: usize) -> Result<Self> {
        let document = &source.document;
        let gltf_skin = document.skins().nth(skin).ok_or_else(|| {
            Error::out_of_range(format!(
                "skin {skin} does not exist (the file has {} skins)",
                document.skins().len()
            ))
        })?;
        let joints: Vec<usize> = gltf_skin.joints().map(|j| j.index()).collect();
        if joints.is_empty() {
            return Err(io_error(format!("skin {skin} has no joints")));
        }
        let inverse_bind = read_inverse_bind(&gltf_skin, source, joints.len())?;
        let mesh = read_skinned_mesh(document, skin, &source.buffers, joints.len())?;
        let nodes = NodeTree::from_document(document)?;
        let root = root_joint(&nodes, &joints);
        let rest_world = nodes.world_matrices(&nodes.rest_pose());
        let bind_to_world = rest_world[joints[root]] * inverse_bind[root].as_dmat4();
        Ok(Self {
            skin,
            name: gltf_skin.name().map(str::to_owned),
            mesh,
            joints,
            inverse_bind,
            nodes,
            animations: read_animations(document, &source.buffers)?,
            bind_to_world,
        })
    }

    /// Loads the first skin; fails with a clear message when the file has none.
    pub fn load_first(source: &GltfSource) -> Result<Self> {
        if source.document.skins().len() == 0 {
            return Err(io_error(
                "the file has no skin: nothing to deform (the deformer needs a skinned mesh)",
            ));
        }
        Self::load(source, 0)
    }

    /// The library's [`Skin`] (weights validated and normalised).
    pub fn to_skin(&self) -> Result<Skin> {
        Skin::new(
            self.mesh.positions.len(),
            self.joints.len(),
            Some(self.inverse_bind.clone()),
            self.mesh.influences,
            self.mesh.joints.clone(),
            self.mesh.weights.clone(),
        )
    }

    /// Finds an animation by name, or by index when `key` is a number.
    pub fn find_animation(&self, key: &str) -> Result<usize> {
        let by_name = self
            .animations
            .iter()
            .position(|a| a.name.as_deref() == Some(key));
        by_name
            .or_else(|| {
                key.parse::<usize>()
                    .ok()
                    .filter(|&i| i < self.animations.len())
            })
            .ok_or_else(|| {
                let names: Vec<String> = self
                    .animations
                    .iter()
                    .enumerate()
                    .map(|(i, a)| format!("{i}: {}", a.name.as_deref().unwrap_or("(unnamed)")))
                    .collect();
                Error::invalid(format!(
                    "no animation {key:?}; the file has [{}]",
                    names.join(", ")
                ))
            })
    }

    /// Local transforms of every node at `time` of `animation` (the rest pose with `None`).
    pub fn pose(&self, animation: Option<usize>, time: f64) -> Vec<LocalTransform> {
        let mut pose = self.nodes.rest_pose();
        if let Some(a) = animation {
            self.animations[a].apply(time, &mut pose);
        }
        pose
    }

    /// World matrices of every node at `time` of `animation`.
    pub fn world_matrices(&self, animation: Option<usize>, time: f64) -> Vec<DMat4> {
        self.nodes.world_matrices(&self.pose(animation, time))
    }

    /// The deformer's bone matrices for node world matrices `world`:
    /// `inverse(bind_to_world) * J_j`. Skinned in bind space with them, a vertex lands at
    /// `inverse(bind_to_world) * Σ w_j J_j IBM_j v`: the glTF skinned world position, seen
    /// from the bind space.
    pub fn bone_matrices(&self, world: &[DMat4]) -> Vec<Mat4> {
        let to_bind = self.bind_to_world.inverse();
        self.joints
            .iter()
            .map(|&j| (to_bind * world[j]).as_mat4())
            .collect()
    }

    /// Bone matrices at `time` of `animation` (the rest pose with `None`).
    pub fn bone_matrices_at(&self, animation: Option<usize>, time: f64) -> Vec<Mat4> {
        self.bone_matrices(&self.world_matrices(animation, time))
    }

    /// The bind pose: every bone at the inverse of its inverse bind matrix, so every skinning
    /// matrix is the identity and the stored positions come out unchanged.
    pub fn bind_pose_bone_matrices(&self) -> Vec<Mat4> {
        self.inverse_bind
            .iter()
            .map(|m| m.as_dmat4().inverse().as_mat4())
            .collect()
    }

    /// Matrix taking bind space (the deformer's output) to the local space of mesh node
    /// `node` posed by `world`, where an unskinned mesh's vertices live.
    pub fn bind_to_node(&self, world: &[DMat4], node: usize) -> DMat4 {
        world[node].inverse() * self.bind_to_world
    }

    /// Bounding-box diagonal of the rest mesh (the length scale of the character).
    pub fn rest_diagonal(&self) -> f32 {
        let (lo, hi) = self.mesh.positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        if lo.x <= hi.x {
            (hi - lo).length()
        } else {
            0.0
        }
    }
}

/// Index (into `joints`) of the first joint with no joint among its ancestors.
fn root_joint(nodes: &NodeTree, joints: &[usize]) -> usize {
    let is_joint = |n: &usize| joints.contains(n);
    joints
        .iter()
        .position(|&j| !nodes.ancestors(j).iter().skip(1).any(is_joint))
        .unwrap_or(0)
}

/// Inverse bind matrices of a skin (identity without an accessor), one per joint.
fn read_inverse_bind(
    skin: &gltf::Skin<'_>,
    source: &GltfSource,
    joint_count: usize,
) -> Result<Vec<Mat4>> {
    let reader = skin.reader(|b| source.buffer_data(b));
    let Some(matrices) = reader.read_inverse_bind_matrices() else {
        return Ok(vec![Mat4::IDENTITY; joint_count]);
    };
    let matrices: Vec<Mat4> = matrices.map(|m| Mat4::from_cols_array_2d(&m)).collect();
    if matrices.len() < joint_count {
        return Err(Error::count_mismatch(format!(
            "skin {} has {joint_count} joints but {} inverse bind matrices",
            skin.index(),
            matrices.len()
        )));
    }
    if matrices.iter().any(|m| !m.is_finite()) {
        return Err(Error::non_finite(format!(
            "skin {} has a non-finite inverse bind matrix",
            skin.index()
        )));
    }
    Ok(matrices[..joint_count].to_vec())
}

/// Every primitive of every node that uses skin `skin`, concatenated.
fn read_skinned_mesh(
    document: &gltf::Document,
    skin: usize,
    buffers: &[Vec<u8>],
    joint_count: usize,
) -> Result<SkinnedMesh> {
    let skinned: Vec<(usize, gltf::Mesh<'_>)> = document
        .nodes()
        .filter(|n| n.skin().is_some_and(|s| s.index() == skin))
        .filter_map(|n| n.mesh().map(|m| (n.index(), m)))
        .collect();
    if skinned.is_empty() {
        return Err(io_error(format!("no node uses skin {skin} with a mesh")));
    }
    let sets = skinned
        .iter()
        .flat_map(|(_, m)| m.primitives().map(|p| influence_sets(&p)))
        .max()
        .unwrap_or(0);
    let mut mesh = SkinnedMesh {
        influences: 4 * sets.max(1),
        ..SkinnedMesh::default()
    };
    for (node, gltf_mesh) in &skinned {
        for primitive in gltf_mesh.primitives() {
            mesh.push_primitive((*node, gltf_mesh.index()), &primitive, buffers, joint_count)?;
        }
    }
    Ok(mesh)
}
