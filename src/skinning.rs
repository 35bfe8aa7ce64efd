//! Skinning: linear blend and dual quaternion skinning with K influences per vertex, and the
//! simple rigid (nearest bone) weights the paper relies on, computed from a skeleton.
//!
//! OWNER: core helper. Interface fixed by the skeleton; fill in the bodies.

use glam::{Mat4, Vec3};

use crate::error::Result;

/// Bone influences of every input vertex, validated and normalised.
#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    /// Number of bones; bone indices are below it.
    pub bone_count: usize,
    /// Inverse bind matrix of each bone (identity when the caller gave none).
    pub inverse_bind: Vec<Mat4>,
    /// Influences per vertex, K >= 1.
    pub influences: usize,
    /// `vertex * K + k` -> bone index.
    pub bone_indices: Vec<u32>,
    /// `vertex * K + k` -> weight; each vertex's weights sum to 1 (a vertex with all-zero
    /// weights follows bone `bone_indices[vertex * K]` rigidly).
    pub bone_weights: Vec<f32>,
}

impl Skin {
    /// Validates (finite, non-negative weights; bone indices in range; lengths agree with
    /// `vertex_count * influences`) and normalises the weights.
    pub fn new(
        vertex_count: usize,
        bone_count: usize,
        inverse_bind: Option<Vec<Mat4>>,
        influences: usize,
        bone_indices: Vec<u32>,
        bone_weights: Vec<f32>,
    ) -> Result<Self> {
        let _ = (
            vertex_count,
            bone_count,
            inverse_bind,
            influences,
            bone_indices,
            bone_weights,
        );
        todo!("core helper")
    }
}

/// A skeleton for [`rigid_weights`]: joint positions in the rest pose and parent indices
/// (`-1` for roots).
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    /// Rest position of each joint.
    pub joint_positions: Vec<Vec3>,
    /// Parent joint of each joint, `-1` for a root.
    pub parents: Vec<i32>,
}

/// Rigid (one influence, weight 1) skin weights: each vertex follows the joint whose transform
/// moves the bone segment nearest to it, i.e. the *parent* end of the segment from a joint's
/// parent to the joint (glTF semantics: joint p rotates the segment p -> child). A joint
/// without children also counts as a point influencing itself. Returns `(bone_indices,
/// bone_weights)`, one per vertex. Fails on parents out of range or non-finite input.
pub fn rigid_weights(rest_positions: &[Vec3], skeleton: &Skeleton) -> Result<(Vec<u32>, Vec<f32>)> {
    let _ = (rest_positions, skeleton);
    todo!("core helper")
}
