//! Continuous collision detection for linearly moving points, edges and triangles.
//!
//! - [`narrow`]: conservative vertex-face and edge-edge CCD (Tight-Inclusion, from its
//!   mathematics): never misses a contact, returns a time of impact never later than the true one.
//! - [`broad`]: swept-box broad phase (BVH) built and queried in parallel.
//! - [`box_tree`]: a Morton-ordered 4-wide box tree for every overlapping pair of boxes
//!   that move every frame (the static mode and the static self-intersection check).
//! - [`occupancy`]: a coarse bit grid of boxes, to keep only what may meet a focus region.

pub mod box_tree;
pub mod broad;
pub mod narrow;
pub mod occupancy;
