//! # deltamush
//!
//! An embeddable Delta Mush deformer that keeps a character's skin from passing through
//! itself. The pipeline (see the README, section "Architecture"):
//!
//! 1. [`topology`]: weld the input mesh by position, build adjacency and report odd topology.
//! 2. [`smoothing`]: a precomputed Laplacian smoothing operator (uniform, cotangent, edge length).
//! 3. [`frames`]: per-vertex frames on the smoothed mesh and the delta vectors stored in them.
//! 4. [`skinning`]: linear blend / dual quaternion skinning, and rigid weights from a skeleton.
//! 5. [`deformer`]: binds a rest pose and evaluates poses, reusing its buffers.
//! 6. [`ccd`]: conservative continuous collision detection (narrow and broad phase).
//! 7. [`sweep`]: the event-driven sweep that scales deltas so the surface never self-intersects.
//! 8. [`intersections`]: static triangle-triangle self-intersection checks with exact predicates.
//!
//! [`gltf_import`] reads skinned glTF characters; [`capi`] is the stable C ABI.
#![deny(unsafe_code)]
#![warn(missing_docs)]

// Only `capi` is read by cbindgen: the other modules carry `cbindgen:ignore` so none of the
// Rust API's public constants or types leak into include/deltamush.h.
pub mod capi;
/// cbindgen:ignore
pub mod ccd;
/// cbindgen:ignore
mod csr;
/// cbindgen:ignore
pub mod deformer;
/// cbindgen:ignore
pub mod error;
/// cbindgen:ignore
pub mod frames;
/// cbindgen:ignore
pub mod gltf_import;
/// cbindgen:ignore
pub mod intersections;
/// cbindgen:ignore
mod parallel;
/// cbindgen:ignore
pub mod settings;
/// cbindgen:ignore
pub mod skinning;
/// cbindgen:ignore
pub mod smoothing;
/// cbindgen:ignore
pub mod sweep;
/// cbindgen:ignore
pub mod topology;

#[cfg(test)]
mod test_rng;

pub use deformer::Deformer;
pub use error::{Error, Result};
pub use settings::Settings;
