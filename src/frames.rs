//! Per-vertex frames (normal, tangent, bitangent) on a smoothed mesh, the delta vectors of the
//! rest mesh in those frames, and their restoration on a deformed mush.
//!
//! OWNER: core helper.
