//! # deltamush
//!
//! An embeddable Delta Mush deformer that keeps a character's skin from passing through
//! itself. The pipeline (see `ARCHITECTURE.md` and the README):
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

pub mod capi;
pub mod ccd;
pub mod deformer;
pub mod error;
pub mod frames;
pub mod gltf_import;
pub mod intersections;
mod parallel;
pub mod settings;
pub mod skinning;
pub mod smoothing;
pub mod sweep;
pub mod topology;

pub use deformer::Deformer;
pub use error::{Error, Result};
pub use settings::Settings;
