//! glTF 2.0 import of skinned characters and animation sampling (DESIGN section 6).
//!
//! [`GltfSource`] reads a `.glb` or `.gltf` file and resolves its buffers (the GLB blob, files
//! next to a `.gltf`, base64 `data:` URIs). [`Character::load`] gathers every skinned primitive
//! of one skin into a single [`SkinnedMesh`] (so collisions between separate meshes count),
//! reads the inverse bind matrices, the whole node hierarchy (non-joint ancestors included) and
//! every animation. [`Character::bone_matrices`] then gives, for any animation and time, the
//! matrices the [`crate::Deformer`] takes.
//!
//! Spaces: the deformer works in the *bind space*, the space the vertices are stored in.
//! glTF puts a skinned vertex `v` at world position `Σ w_j J_j IBM_j v` (`J_j` joint world
//! matrices; the mesh node's own transform cancels). [`Character::bind_to_world`] is the world
//! matrix of the bind space in the rest pose (`J_r IBM_r` of the root joint: the mesh node's
//! world matrix in a conventional file, but also right when a scaled armature sits beside an
//! unscaled mesh node), and the deformer gets bones `inverse(bind_to_world) * J_j`. So the rest
//! pose skins to the stored positions, skinning matrices stay near rigid (Delta Mush's deltas
//! keep their scale), and [`Character::bind_to_node`] maps results into any mesh node's space.
//!
//! [`GltfSource`]: crate::gltf_import::GltfSource
//! [`Character::load`]: crate::gltf_import::Character::load
//! [`SkinnedMesh`]: crate::gltf_import::SkinnedMesh
//! [`Character::bone_matrices`]: crate::gltf_import::Character::bone_matrices
//! [`Character::bind_to_world`]: crate::gltf_import::Character::bind_to_world
//! [`Character::bind_to_node`]: crate::gltf_import::Character::bind_to_node

mod animation;
mod base64;
mod character;
mod mesh;
mod nodes;
mod source;

pub use animation::{Animation, Channel, Interpolation, Property, Sampler, read_animations};
pub use character::Character;
pub use mesh::{PrimitiveRange, SkinnedMesh};
pub use nodes::{LocalTransform, NodeTree};
pub use source::GltfSource;

use crate::error::{Error, ErrorKind};

/// An [`ErrorKind::Io`] error: the file is unreadable, malformed or unsupported.
fn io_error(message: impl Into<String>) -> Error {
    Error::new(ErrorKind::Io, message)
}
